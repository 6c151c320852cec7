"""The one table from the library's argument and field names to the command-line options.

The library raises :class:`~vastpath.errors.InputError` naming its own arguments (``fmt``,
``position``) and scenario fields (``uav.cruise_speed_ms``); a command runs inside
:func:`in_flags` so that the user reads the option they typed (``--format``, ``--from``).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from vastpath.cli.scenario_build import DEFAULT_VEHICLE, VEHICLES
from vastpath.errors import InputError

FLAGS: dict[str, dict[str, str]] = {
    "export": {
        "fmt": "--format", "path": "--out", "altitude": "--altitude", "home_alt_m": "--home-alt",
        "origin": "--origin", "vehicle": "--vehicle", "firmware": "--firmware",
        "cruise_speed_ms": "--cruise-speed", "hover_speed_ms": "--hover-speed", "end": "--end",
    },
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


@contextlib.contextmanager
def in_flags(command: str) -> Iterator[None]:
    """Re-raise an InputError of the block naming the option of ``command`` it stands for."""
    try:
        yield
    except InputError as err:
        flag = flag_of(command, err.field, err.problem)
        if flag == err.field:
            raise
        raise InputError(flag, err.problem) from None
