"""Mission exports of a plan: GeoJSON, KML, QGroundControl ``.plan`` and ``QGC WPL 110``."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from vastpath.atomic import write_text
from vastpath.errors import InputError
from vastpath.export.geojson import to_geojson
from vastpath.export.kml import to_kml
from vastpath.export.mission import ALTITUDE_FRAMES, AltitudeFrame, Mission, mission_from_plan
from vastpath.export.qgc import to_qgc_plan, to_wpl

SUFFIXES = {"geojson": ".geojson", "kml": ".kml", "qgc": ".plan", "wpl": ".waypoints"}
"""Export format -> file suffix."""


def render(mission: Mission, fmt: str, altitude: AltitudeFrame = "amsl") -> str:
    """The mission as text in ``fmt``; GeoJSON and KML are always above mean sea level."""
    if fmt == "geojson":
        return json.dumps(to_geojson(mission), indent=1) + "\n"
    if fmt == "kml":
        return to_kml(mission)
    if fmt == "qgc":
        return json.dumps(to_qgc_plan(mission, altitude), indent=1) + "\n"
    if fmt == "wpl":
        return to_wpl(mission, altitude)
    raise InputError("--format", f"unknown format {fmt!r} (known: {', '.join(SUFFIXES)})")


def export_plan(
    plan: dict[str, Any],
    fmt: str,
    path: str | os.PathLike[str],
    *,
    altitude: AltitudeFrame = "amsl",
    origin: tuple[float, float] | None = None,
    home_alt_m: float | None = None,
) -> Path:
    """Write ``plan`` (a plan.json dict) as ``fmt`` to ``path``, atomically."""
    if altitude not in ALTITUDE_FRAMES:
        raise InputError("--altitude", f"{altitude!r} is not one of {', '.join(ALTITUDE_FRAMES)}")
    if fmt in ("geojson", "kml") and altitude != "amsl":
        raise InputError("--altitude", f"{fmt} altitudes are above mean sea level only")
    mission = mission_from_plan(plan, origin=origin, home_alt_m=home_alt_m)
    return write_text(path, render(mission, fmt, altitude))
