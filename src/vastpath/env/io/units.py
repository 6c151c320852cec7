"""Units of a raster's values (pint): the file's tag or the scenario's, converted to the
kind's base unit, and checked against a plausible range."""

from __future__ import annotations

import functools
import math
import re
from typing import Any

import numpy as np
import xarray as xr

from vastpath.errors import InputError
from vastpath.scenario import RasterField

BASE_UNITS = {"elevation": "m", "visibility": "km", "wind": "m/s"}
BASE_NAMES = {"elevation": "metres", "visibility": "kilometres", "wind": "metres per second"}
DIMENSIONS = {"elevation": "[length]", "visibility": "[length]", "wind": "[length] / [time]"}

UNIT_ALIASES = {
    "metre": "m", "metres": "m", "meter": "m", "meters": "m",
    "kilometre": "km", "kilometres": "km", "kilometer": "km", "kilometers": "km",
    "ft": "foot", "feet": "foot", "international_foot": "foot", "international foot": "foot",
    "ft_i": "foot",
    "us survey foot": "survey_foot", "us survey feet": "survey_foot",
    "us_survey_foot": "survey_foot", "us-ft": "survey_foot", "us ft": "survey_foot",
    "ftus": "survey_foot", "us_ft": "survey_foot", "foot_us": "survey_foot",
    "survey foot": "survey_foot", "us foot": "survey_foot",
    "m s-1": "m/s", "m s**-1": "m/s", "m s^-1": "m/s", "m.s-1": "m/s", "ms-1": "m/s",
    "mps": "m/s", "m/sec": "m/s", "meter/second": "m/s", "meters/second": "m/s",
    "km h-1": "km/h", "km h**-1": "km/h", "kmh": "km/h", "kph": "km/h", "km/hr": "km/h",
    "kt": "knot", "knots": "knot", "kn": "knot", "kts": "knot",
}  # fmt: skip
"""Spellings seen in raster files (lower case) -> a pint unit expression."""

_LENGTHS = ("m", "km", "ft", "US survey foot")
EXAMPLES = {"elevation": _LENGTHS, "visibility": _LENGTHS, "wind": ("m/s", "km/h", "kt")}
"""Units of each kind that an error message offers as examples."""

_UNIT_TEXT = re.compile(r"[A-Za-z_ /.-]{1,40}")
"""What a unit may look like before pint parses it: no digits or operators, so no expression
that pint would have to evaluate (``10**10**10`` would take minutes)."""

PLAUSIBLE = {"elevation": (-11000.0, 9000.0), "visibility": (0.0, 500.0), "wind": (0.0, 150.0)}
"""Value range of each kind in its base unit; data outside it has the wrong unit."""


@functools.cache
def _registry() -> Any:  # pint.UnitRegistry; pint is imported only when a file is read
    import pint

    return pint.UnitRegistry()


def parse_unit(text: object, kind: str, field: str, where: str) -> tuple[str, float] | None:
    """``(name, factor to the base unit)`` of a unit tag or scenario ``units``; None if empty.

    Known spellings (:data:`UNIT_ALIASES`) first, then pint; a unit pint does not know, or
    of another dimension than the kind's, is an error that starts with ``where``.
    """
    if text is None or not str(text).strip():
        return None
    raw = " ".join(str(text).strip().split())
    expr = UNIT_ALIASES.get(raw.lower(), raw)
    known = ", ".join(EXAMPLES[kind])
    article = "an" if kind[0] in "aeiou" else "a"
    problem = f"{where} {raw[:40]!r} is not {article} {kind} unit (e.g. {known})"
    if not _UNIT_TEXT.fullmatch(expr):
        raise InputError(field, problem)
    if expr == BASE_UNITS[kind]:
        return raw, 1.0  # the base unit itself: no conversion, and no pint import (~1 s)
    import pint

    ureg = _registry()
    try:
        quantity = ureg.Quantity(1.0, ureg.parse_units(expr))
        if not quantity.check(DIMENSIONS[kind]):
            raise pint.DimensionalityError(quantity.units, DIMENSIONS[kind])
        factor = float(quantity.to(BASE_UNITS[kind].replace("m/s", "m / s")).magnitude)
    except (pint.errors.PintError, AttributeError, TypeError, ValueError, KeyError):
        raise InputError(field, problem) from None
    return raw, factor


def unit_factor(
    da: xr.DataArray, src: RasterField, kind: str, field: str
) -> tuple[str, float, bool]:
    """(unit name, factor to the base unit, assumed?) from the file's tag or the scenario;
    neither: the base unit, assumed."""
    file_unit = parse_unit(da.attrs.get("units"), kind, field, f"{src.path}: unit tag")
    user_unit = parse_unit(src.units, kind, field, "units")
    if file_unit and user_unit and not math.isclose(file_unit[1], user_unit[1], rel_tol=1e-9):
        raise InputError(
            field, f"units {src.units!r} contradicts the file's {file_unit[0]!r} ({src.path})"
        )
    chosen = user_unit or file_unit
    if chosen is None:
        return BASE_UNITS[kind], 1.0, True
    return chosen[0], chosen[1], False


def check_range(values: np.ndarray, kind: str, unit: str, field: str, path: object = "") -> None:
    """Error if valid ``values`` (base unit) leave the plausible range of the kind."""
    valid = values[np.isfinite(values)]
    if valid.size == 0:
        return
    lo, hi = PLAUSIBLE[kind]
    vmin, vmax = float(valid.min()), float(valid.max())
    if vmin < lo or vmax > hi:
        base = BASE_UNITS[kind]
        raise InputError(
            field,
            f"{path}: values span {vmin:.6g}..{vmax:.6g} {base} when read as {unit!r}, outside the "
            f"plausible {lo:g}..{hi:g} {base}: the unit is wrong (set units = ...)",
        )
