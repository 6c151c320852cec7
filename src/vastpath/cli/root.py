"""The root of the ``vastpath`` command: the typer ``app`` every sub-command registers on, the
global options (``--version``, ``-v``, ``-q``; accepted before or after the sub-command,
:func:`hoist_global_options`), the stderr console, :func:`shown` (every text printed from user
input goes through it) and the shared ``--out`` check. Command modules import this module;
nothing here imports them."""

import logging
import re
from pathlib import Path
from typing import Annotated

import click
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


GLOBAL_FLAG = re.compile(r"-q|--quiet|-v+|--verbose")
"""The global options without a value, moved before the sub-command wherever they are given."""


def hoist_global_options(args: list[str]) -> list[str]:
    """``args`` with the global flags (``-q``, ``-v``, ``-vv``, long forms) moved to the front,
    so ``vastpath plan m1 -q`` is ``vastpath -q plan m1``; nothing after ``--`` moves."""
    cut = args.index("--") if "--" in args else len(args)
    flags = [a for a in args[:cut] if GLOBAL_FLAG.fullmatch(a)]
    rest = [a for a in args[:cut] if not GLOBAL_FLAG.fullmatch(a)]
    return flags + rest + args[cut:]


_TERMINAL_ESCAPE = re.compile(
    r"\x1b\[[0-?]*[ -/]*[@-~]"  # CSI: colours, cursor moves
    r"|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?"  # OSC: titles, links
    r"|\x9b[0-?]*[ -/]*[@-~]"  # the one-byte CSI
)
_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f]")


def printable(text: object) -> str:
    """``text`` without terminal escape sequences (ANSI CSI / OSC) and with every other
    control character but tab and newline as ``?``: a scenario, zone or file name cannot
    move the cursor or recolour the terminal."""
    return _CONTROL.sub("?", _TERMINAL_ESCAPE.sub("", str(text)))


def shown(text: object) -> str:
    """``text`` for the rich consoles: :func:`printable`, rich markup escaped."""
    return escape(printable(text))


def warn(text: object) -> None:
    """One ``warning:`` line on stderr (also with ``-q``)."""
    console.print(f"[bold yellow]warning:[/] {shown(text)}", highlight=False, soft_wrap=True)


def results_console() -> Console:
    """The stdout console of a command's results: silent with ``-q`` (errors and warnings
    still go to stderr)."""
    return Console(quiet=verbosity < 0)


def real_metavars(command: click.Command) -> None:
    """Give every option and argument of ``command`` (and its sub-commands) a metavar of its
    own name (``--out OUT``), and flags none, instead of typer's ``<str>`` / ``<bool>``."""
    help_option = command.get_help_option(click.Context(command))  # cached by click
    for param in [*command.params, *([help_option] if help_option else [])]:
        flag = param is help_option or (isinstance(param, click.Option) and param.is_flag)
        if flag or getattr(param, "count", False):
            param.metavar = ""
        elif param.metavar is None:
            param.metavar = (param.name or "value").upper()
        if param.param_type_name == "argument":  # its name column shows the metavar already
            param.display_type_rich = lambda ctx: None  # type: ignore[attr-defined]
    for sub in getattr(command, "commands", {}).values():
        real_metavars(sub)


def check_output_folder(out: Path) -> None:
    """Refuse ``--out`` up front when it exists and is not a folder (before any long work)."""
    if out.exists() and not out.is_dir():
        raise InputError("--out", f"{out} exists and is not a folder")
