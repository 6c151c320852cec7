"""The root of the ``vastpath`` command: the typer ``app`` every sub-command registers on, the
global options (``--version``, ``-v``, ``-q``), the stderr console and the shared ``--out``
check. Command modules import this module; nothing here imports them."""

import logging
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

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
