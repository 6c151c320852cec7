"""The ``vastpath`` command: ``main`` runs the typer ``app`` of :mod:`vastpath.cli.root`, on which
each sub-command module registers when imported here."""

import signal
import sys
import warnings

import typer

from vastpath.cli import (
    batch_cmd,  # noqa: F401  (registers its command)
    experiment_cmd,  # noqa: F401
    export_cmd,  # noqa: F401
    map_cmd,  # noqa: F401
    plan_cmd,  # noqa: F401
    replan_cmd,  # noqa: F401
    scenario_cmd,  # noqa: F401
    scenario_new,  # noqa: F401
)
from vastpath.cli.root import app, console, hoist_global_options, real_metavars, shown
from vastpath.errors import InputError

__all__ = ["app", "main"]


def _warn_one_line(message, category, filename, lineno, file=None, line=None) -> None:
    console.print(f"[bold yellow]warning:[/] {shown(message)}", highlight=False, soft_wrap=True)


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # unwinds the atomic writers' context managers


def main() -> None:
    """Entry point: bad input (or an OS error such as an output folder that is a file) prints
    one line ``error: field: problem`` and exits with 2; warnings print as one line
    ``warning: message``."""
    warnings.showwarning = _warn_one_line
    # the libraries' notes to their own callers (deprecations) are not the user's business
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    warnings.filterwarnings("ignore", category=PendingDeprecationWarning)
    signal.signal(signal.SIGTERM, _terminate)  # clean up temporaries as on Ctrl-C
    try:
        command = typer.main.get_command(app)
        real_metavars(command)
        # not standalone: click returns typer.Exit's code
        code = command.main(args=hoist_global_options(sys.argv[1:]), prog_name="vastpath",
                            standalone_mode=False)  # fmt: skip
        if code == 130:  # Ctrl-C
            raise KeyboardInterrupt
        if isinstance(code, int) and code:
            sys.exit(code)
    except InputError as err:
        console.print(f"[bold red]error:[/] {shown(str(err))}", highlight=False, soft_wrap=True)
        sys.exit(2)
    except OSError as err:  # an output folder that is a file, no permission, disk full, ...
        where = f"{err.filename}: " if err.filename else ""
        console.print(f"[bold red]error:[/] {shown(f'{where}{err.strerror or err}')}",
                      highlight=False, soft_wrap=True)  # fmt: skip
        sys.exit(2)
    except (typer.Abort, KeyboardInterrupt):
        console.print("aborted")
        sys.exit(130)
    except typer.Exit as err:
        sys.exit(err.exit_code)
    except Exception as err:
        if hasattr(err, "show") and hasattr(err, "exit_code"):  # click's usage errors: exit 2
            err.show()
            sys.exit(err.exit_code)
        raise
