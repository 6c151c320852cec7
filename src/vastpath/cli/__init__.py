"""The ``vastpath`` command: ``main`` runs the typer ``app`` of :mod:`vastpath.cli.root`, on which
each sub-command module registers when imported (:func:`load_app`). ``main`` takes SIGTERM
before it imports them, so a SIGTERM at any moment but the interpreter's first tenth of a
second ends the command with ``aborted`` and exit 130."""

import gc
import os
import signal
import sys
import warnings

__all__ = ["BLAS_THREADS", "IMPORT_GC_THRESHOLD", "app", "command_environment", "imported",
           "load_app", "main"]  # fmt: skip


def load_app():  # -> typer.Typer (typer is imported here, not at the module's import)
    """The typer app with every sub-command registered."""
    from vastpath.cli import (  # noqa: F401  (each registers its command)
        batch_cmd,
        experiment_cmd,
        export_cmd,
        map_cmd,
        plan_cmd,
        replan_cmd,
        scenario_cmd,
        scenario_new,
    )
    from vastpath.cli.root import app

    return app


def __getattr__(name: str):
    if name == "app":
        return load_app()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _warn_one_line(message, category, filename, lineno, file=None, line=None) -> None:
    from vastpath.cli.flags import in_cli_words
    from vastpath.cli.root import console, shown

    text = shown(in_cli_words(str(message)))
    console.print(f"[bold yellow]warning:[/] {text}", highlight=False, soft_wrap=True)


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt  # unwinds the atomic writers' context managers


BLAS_THREADS = "1"
"""OpenBLAS threads of a command (``OPENBLAS_NUM_THREADS`` where the user has not set it): its
arrays are a population or a block of raster rows, too small for threads, and OpenBLAS's pool
costs 0.05 s of CPU to start and more to spin after each call (0.2 s of a default plan); the
parallel runs are processes, which would each start a pool of as many threads as cores."""


IMPORT_GC_THRESHOLD = (1_000_000, 100, 100)
"""The collector's thresholds while a command imports its modules (:func:`imported` restores
Python's): an import makes objects that live, and each collection during the imports walks
all of them so far (about 0.05-0.1 s of a plan's 0.6 s of imports). The commands that run long
(plan, map, replan, plan-batch, experiment) say :func:`imported` once their modules are; the
others end soon after their imports, and collect there too, rarely."""
_PYTHON_THRESHOLDS = gc.get_threshold()


def command_environment() -> None:
    """What a command sets in its process before numpy is imported: :data:`BLAS_THREADS`, and
    :data:`IMPORT_GC_THRESHOLD` until :func:`imported`."""
    os.environ.setdefault("OPENBLAS_NUM_THREADS", BLAS_THREADS)
    gc.set_threshold(*IMPORT_GC_THRESHOLD)


def imported() -> None:
    """The command's modules are imported: freeze them (no collection walks them again, in this
    process or a forked worker) and collect at Python's thresholds again."""
    gc.freeze()
    if gc.get_threshold() == IMPORT_GC_THRESHOLD:
        gc.set_threshold(*_PYTHON_THRESHOLDS)


def main() -> None:
    """Entry point: bad input (or an OS error such as an output folder that is a file) prints
    one line ``error: field: problem`` and exits with 2; warnings print as one line
    ``warning: message``. Runs :func:`command_environment` first."""
    command_environment()
    warnings.showwarning = _warn_one_line
    # the libraries' notes to their own callers (deprecations) are not the user's business
    warnings.filterwarnings("ignore", category=DeprecationWarning)
    warnings.filterwarnings("ignore", category=PendingDeprecationWarning)
    signal.signal(signal.SIGTERM, _terminate)  # clean up temporaries as on Ctrl-C
    try:
        app = load_app()
    except KeyboardInterrupt:
        _aborted()
    try:
        _run(app)
    finally:  # done: a SIGTERM during the interpreter's teardown (default handlers) is moot
        signal.signal(signal.SIGTERM, signal.SIG_IGN)


def _aborted() -> None:
    sys.stderr.write("aborted\n")
    sys.exit(130)


def _run(app) -> None:
    import typer

    from vastpath.cli.root import console, hoist_global_options, real_metavars, shown
    from vastpath.errors import InputError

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
        _aborted()
    except typer.Exit as err:
        sys.exit(err.exit_code)
    except Exception as err:
        if hasattr(err, "show") and hasattr(err, "exit_code"):  # click's usage errors: exit 2
            err.show()
            sys.exit(err.exit_code)
        raise
