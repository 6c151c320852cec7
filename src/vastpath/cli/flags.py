"""The one table from the library's argument and field names to the command-line options.

The library raises :class:`~vastpath.errors.InputError` naming its own arguments (``fmt``,
``position``) and scenario fields (``uav.cruise_speed_ms``), and its messages cite arguments
in backticks (``give `home_alt_m```); a command runs inside :func:`in_flags` so that the user
reads the options they typed (``--format``, ``--from``, ``give --home-alt``), in errors and in
warnings alike.
"""

from __future__ import annotations

import contextlib
import contextvars
import re
from collections.abc import Iterator

from vastpath.cli.scenario_build import DEFAULT_VEHICLE, VEHICLES
from vastpath.errors import InputError

FLAGS: dict[str, dict[str, str]] = {
    "export": {
        "fmt": "--format", "path": "--out", "altitude": "--altitude", "home_alt_m": "--home-alt",
        "origin": "--origin", "vehicle": "--vehicle", "firmware": "--firmware",
        "cruise_speed_ms": "--cruise-speed", "hover_speed_ms": "--hover-speed", "end": "--end",
        "allow_violations": "--allow-violations", "allow_synthetic": "--allow-synthetic",
    },
    "plan-batch": {"executor": "--executor", "scheduler": "--scheduler"},
    "experiment": {"executor": "--executor", "scheduler": "--scheduler"},
    "plan": {"origin": "--origin"},
    "replan": {"position": "--from", "updates": "--update"},
    "scenario new": {
        **{f"uav.{k}": "--" + k.replace("_", "-") for k in VEHICLES[DEFAULT_VEHICLE]},
        "uav.approach_radius_m": "--approach-radius-m",
        "airspace.start_agl_m": "--start-agl-m",
        "airspace.target_agl_m": "--target-agl-m",
        "environment.elevation.units": "--dem-units",
        "environment.wind.units": "--wind-units",
        "environment.visibility.units": "--visibility-units",
    },
}  # fmt: skip
"""Per command: library argument or scenario field -> the option that sets it."""


def flag_of(command: str, field: str, problem: str = "") -> str:
    """The option of ``command`` that sets ``field`` (else ``field``); a raster's unit problem
    (``environment.wind``: ``units ...``) names its ``--...-units`` option."""
    table = FLAGS[command]
    if problem.startswith("units") and f"{field}.units" in table:
        return table[f"{field}.units"]
    return table.get(field, field)


_CITED = re.compile(r"`([a-z_][a-z0-9_.]*)`")
_COMMAND: contextvars.ContextVar[str | None] = contextvars.ContextVar("command", default=None)


def in_cli_words(text: str, command: str | None = None) -> str:
    """``text`` with every argument it cites in backticks that ``command`` (default: the command
    running inside :func:`in_flags`, else none) has an option for, as that option."""
    table = FLAGS.get(command or _COMMAND.get() or "", {})
    return _CITED.sub(lambda m: table.get(m[1], m[0]), text)


@contextlib.contextmanager
def in_flags(command: str) -> Iterator[None]:
    """Run the block as ``command``: an InputError of it is re-raised naming the option it
    stands for, in words of the command line (:func:`in_cli_words`), as are warnings."""
    token = _COMMAND.set(command)
    try:
        yield
    except InputError as err:
        flag, problem = flag_of(command, err.field, err.problem), in_cli_words(err.problem)
        if (flag, problem) == (err.field, err.problem):
            raise
        raise InputError(flag, problem) from None
    finally:
        _COMMAND.reset(token)
