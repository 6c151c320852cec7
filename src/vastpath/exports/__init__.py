"""GeoRoute exports of a plan: GeoJSON, KML, QGroundControl ``.plan`` and ``QGC WPL 110``.

Safety: ``export_plan`` (``allow_violations=False`` by default, as ``vastpath export`` without
``--allow-violations``) refuses a plan whose status is not ``safe`` with :class:`ExportRefused`
(exit 3). An ``infeasible`` plan has no route and is always refused. With violations allowed,
the export is marked: GeoJSON ``status`` / ``status_reason`` / ``violations`` properties on
the route, a KML document name ending in ``[UNSAFE]`` and a description that starts with
``UNSAFE ROUTE``, a QGC ``.plan`` top-level ``vastpath`` object (QGroundControl ignores
unknown keys). ``QGC WPL 110`` has no field for a comment (QGroundControl rejects extra lines),
and a mark in the file name would not survive a rename, so a WPL export of a plan that is not
safe is refused even with violations allowed: export ``qgc`` instead.

Synthetic terrain: a plan of a scenario whose elevation is synthetic (plan.json ``"terrain":
"synthetic"``) is marked in every format that can hold it (GeoJSON ``terrain`` /
``terrain_warning``, a KML name ending in ``[SYNTHETIC TERRAIN]``, the ``.plan``'s ``vastpath``
object); its WPL export is refused unless ``allow_synthetic`` (``--allow-synthetic``).

File names: the default export is named after the input, ``<input stem><suffix>`` beside
it (:func:`default_path`); an output name without a suffix gets the format's.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

from vastpath.atomic import json_text, write_text
from vastpath.errors import InputError
from vastpath.exports.geojson import to_geojson
from vastpath.exports.georoute import (
    ALTITUDE_FRAMES,
    AltitudeFrame,
    ExportWarning,
    GeoRoute,
    check_home_alt,
    georoute_from_plan,
    plan_status,
)
from vastpath.exports.kml import to_kml
from vastpath.exports.qgc import (
    ENDS,
    FIRMWARES,
    VEHICLES,
    VehicleOptions,
    format_notes,
    to_qgc_plan,
    to_wpl,
)

__all__ = [
    "ALTITUDE_FRAMES",
    "ENDS",
    "FIRMWARES",
    "SUFFIXES",
    "VEHICLES",
    "ExportRefused",
    "ExportWarning",
    "VehicleOptions",
    "default_path",
    "export_plan",
    "render",
]

SUFFIXES = {"geojson": ".geojson", "kml": ".kml", "qgc": ".plan", "wpl": ".waypoints"}
"""Export format -> file suffix."""


class ExportRefused(InputError):
    """The plan is not safe and may not be exported so (``vastpath export`` exits 3)."""

    def __init__(self, problem: str, field: str = "plan.status") -> None:
        super().__init__(field, problem)


def default_path(plan_path: str | os.PathLike[str], fmt: str) -> Path:
    """The export of ``fmt`` named after the plan file: ``<stem><suffix>`` beside it."""
    if fmt not in SUFFIXES:
        raise InputError("fmt", f"unknown format {fmt!r} (known: {', '.join(SUFFIXES)})")
    return Path(plan_path).with_suffix(SUFFIXES[fmt])


def with_suffix(path: str | os.PathLike[str], fmt: str) -> Path:
    """``path`` with the suffix of ``fmt`` added when it has none; another format's suffix is
    an error (a ``.plan`` that holds WPL text would not load)."""
    p = Path(path)
    if not p.name or p.is_dir():  # refused by the caller
        return p
    if not p.suffix:
        return p.with_name(p.name + SUFFIXES[fmt])
    other = {v: k for k, v in SUFFIXES.items()}.get(p.suffix.lower())
    if other is not None and other != fmt:
        raise InputError(
            "path", f"{p.name} has the suffix of {other}, not of {fmt} ({SUFFIXES[fmt]})"
        )
    return p


def render(
    geo: GeoRoute,
    fmt: str,
    altitude: AltitudeFrame = "amsl",
    options: VehicleOptions | None = None,
) -> str:
    """The route as text in ``fmt``; GeoJSON and KML are always above mean sea level."""
    if fmt == "geojson":
        return json_text(to_geojson(geo))
    if fmt == "kml":
        return to_kml(geo)
    if fmt == "qgc":
        return json_text(to_qgc_plan(geo, altitude, options))
    if fmt == "wpl":
        return to_wpl(geo, altitude, options)
    raise InputError("fmt", f"unknown format {fmt!r} (known: {', '.join(SUFFIXES)})")


def export_plan(
    plan: dict[str, Any],
    fmt: str,
    path: str | os.PathLike[str],
    *,
    altitude: AltitudeFrame = "amsl",
    origin: tuple[float, float] | None = None,
    home_alt_m: float | None = None,
    allow_violations: bool = False,
    allow_synthetic: bool = False,
    vehicle: str = "fixed-wing",
    firmware: str = "generic",
    cruise_speed_ms: float | None = None,
    hover_speed_ms: float = 5.0,
    end: str = "return",
) -> Path:
    """Write ``plan`` (a plan.json dict) as ``fmt`` to ``path``, atomically.

    A plan that is not safe is written marked when ``allow_violations``, else refused; a WPL of
    a plan over synthetic terrain only when ``allow_synthetic`` (see the module docstring);
    nothing is written when anything is refused. Home is the plan's ground under the start
    unless ``home_alt_m`` (m AMSL) is given. ``vehicle`` (:data:`VEHICLES`), ``firmware``
    (:data:`FIRMWARES`) and the speeds (m/s; cruise None: the plan's ``vehicle``) go into a
    ``.plan``, the end item (:data:`ENDS`) into both MAVLink formats. A relative export that
    descends below home warns (:class:`ExportWarning`), and so does what the format cannot
    carry (:func:`~vastpath.exports.qgc.format_notes`: zone floors and ceilings in a ``.plan``,
    noted in the file too; zones, fence and rally points in a WPL).
    """
    if fmt not in SUFFIXES:
        raise InputError("fmt", f"unknown format {fmt!r} (known: {', '.join(SUFFIXES)})")
    if altitude not in ALTITUDE_FRAMES:
        raise InputError("altitude", f"{altitude!r} is not one of {', '.join(ALTITUDE_FRAMES)}")
    if fmt in ("geojson", "kml") and altitude != "amsl":
        raise InputError("altitude", f"{fmt} altitudes are above mean sea level only")
    options = VehicleOptions(vehicle, firmware, cruise_speed_ms, hover_speed_ms, end)
    if home_alt_m is not None:
        check_home_alt(home_alt_m)
    status = plan_status(plan)
    if status.status == "infeasible":
        raise ExportRefused(f"the plan has {status.describe()}: there is no route to export")
    if not status.safe and not allow_violations:
        raise ExportRefused(
            f"the plan has {status.describe()}: not exported (`allow_violations` exports it, "
            "marked as unsafe)"
        )
    if not status.safe and fmt == "wpl":
        raise ExportRefused(
            f"the plan has {status.describe()}: QGC WPL 110 cannot carry the unsafe mark: "
            "export `fmt` qgc instead"
        )
    geo = georoute_from_plan(plan, origin=origin, home_alt_m=home_alt_m)
    if fmt == "wpl" and geo.synthetic and not allow_synthetic:
        raise ExportRefused(
            "the plan is over synthetic terrain and QGC WPL 110 cannot carry that mark: "
            "`allow_synthetic` exports it anyway, or export `fmt` qgc",
            "plan.terrain",
        )
    text = render(geo, fmt, altitude, options)
    for note in format_notes(geo, fmt):
        warnings.warn(note, ExportWarning, stacklevel=2)
    return write_text(path, text)
