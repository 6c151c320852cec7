"""The ``vastpath`` command. Each sub-command lives in its own module and registers on ``app``."""

import logging
import signal
import sys
import warnings
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape

from vastpath.errors import InputError

app = typer.Typer(
    name="vastpath",
    help="Two-layer UAV route planning over vast airspace.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
console = Console(stderr=True)

verbosity = 0
"""-1 with ``-q`` (warnings and errors only, no progress), 0 by default, 1 / 2 with ``-v`` /
``-vv`` (INFO / DEBUG log records on stderr)."""


def _version(value: bool) -> None:
    if value:
        from vastpath import __version__

        typer.echo(f"vastpath {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
    verbose: Annotated[
        int, typer.Option("--verbose", "-v", count=True, help="More log output (-vv: debug).")
    ] = 0,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="Only warnings and errors; no progress.")
    ] = False,
) -> None:
    """Two-layer UAV route planning over vast airspace."""
    from rich.logging import RichHandler

    global verbosity
    if quiet and verbose:
        raise InputError("--quiet", "cannot be combined with --verbose")
    verbosity = -1 if quiet else min(verbose, 2)
    level = {-1: logging.WARNING, 0: logging.WARNING, 1: logging.INFO, 2: logging.DEBUG}[verbosity]
    log = logging.getLogger("vastpath")
    log.handlers = [RichHandler(console=console, show_time=False, show_path=False, markup=False)]
    log.setLevel(level)
    log.propagate = False


def check_output_folder(out: Path) -> None:
    """Refuse ``--out`` up front when it exists and is not a folder (before any long work)."""
    if out.exists() and not out.is_dir():
        raise InputError("--out", f"{out} exists and is not a folder")


# Sub-command modules register themselves on ``app`` when imported.
from vastpath.cli import (  # noqa: E402
    batch_cmd,  # noqa: F401
    experiment_cmd,  # noqa: F401
    export_cmd,  # noqa: F401
    map_cmd,  # noqa: F401
    plan_cmd,  # noqa: F401
    replan_cmd,  # noqa: F401
    scenario_cmd,  # noqa: F401
    scenario_new,  # noqa: F401
)


def _warn_one_line(message, category, filename, lineno, file=None, line=None) -> None:
    console.print(f"[bold yellow]warning:[/] {escape(str(message))}", highlight=False,
                  soft_wrap=True)  # fmt: skip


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
        code = app(standalone_mode=False)  # not standalone: typer returns typer.Exit's code
        if code == 130:  # Ctrl-C
            raise KeyboardInterrupt
        if isinstance(code, int) and code:
            sys.exit(code)
    except InputError as err:
        console.print(f"[bold red]error:[/] {escape(str(err))}", highlight=False, soft_wrap=True)
        sys.exit(2)
    except OSError as err:  # an output folder that is a file, no permission, disk full, ...
        where = f"{err.filename}: " if err.filename else ""
        console.print(f"[bold red]error:[/] {escape(f'{where}{err.strerror or err}')}",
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
