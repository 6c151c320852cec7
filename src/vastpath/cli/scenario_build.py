"""The scenario ``vastpath scenario new`` writes: the target-centred frame at the target, the
rasters as field sources, a vehicle profile, ring widths and resolution scaled to the radius."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from vastpath.errors import InputError

if TYPE_CHECKING:
    from vastpath import scenario as sc

CELLS_ACROSS = 400
"""Grid cells across the airspace diameter that the default resolution aims at."""

PAPER_RADIUS_KM, PAPER_MIN_RING_KM, PAPER_MAX_RING_KM = 700.0, 60.0, 200.0
"""Ring widths scale with the airspace as in the paper's scene (Sec. 4.3)."""

_PROFILE_FIELDS = ("altitude_min_m", "altitude_max_m", "ceiling_m", "max_pitch_deg",
                   "max_yaw_deg", "safety_distance_m", "cruise_speed_ms")  # fmt: skip

VEHICLES: dict[str, dict[str, float]] = {
    name: dict(zip(_PROFILE_FIELDS, values, strict=True))
    for name, values in {
        # band (m above ground) min, max, ceiling (m), pitch, yaw (deg), S (m), cruise (m/s)
        # the paper's vehicle (Sec. 4.1): 200-3000 m band, 30 deg pitch, 60 deg yaw, S = 800 m
        "fixed-wing-long-range": (200.0, 3000.0, 9000.0, 30.0, 60.0, 800.0, 25.0),
        # a small survey fixed-wing (1-3 m span): low band, gentle climbs, tighter turns
        "fixed-wing-small": (60.0, 400.0, 4000.0, 20.0, 75.0, 100.0, 18.0),
        # a VTOL fixed-wing hybrid: hovers at the ends, cruises as a plane
        "vtol": (50.0, 400.0, 4000.0, 30.0, 90.0, 50.0, 22.0),
        # a small multirotor under the common 120 m above-ground limit: climbs steeply, turns
        # freely
        "small-multirotor": (20.0, 120.0, 3000.0, 45.0, 180.0, 20.0, 10.0),
    }.items()
}
"""Vehicle profiles of ``scenario new --vehicle``: ``uav`` fields (Eq. 25-28 limits, m and
degrees; cruise ground speed m/s). The default profile is the paper's (first)."""

DEFAULT_VEHICLE = "fixed-wing-long-range"

DEFAULT_SAFETY_SHARE = 0.05
"""Without ``--safety-distance-m`` the profile's S is capped at this share of the radius."""


def _round2(value: float) -> float:
    """``value`` to two significant digits."""
    return float(f"{value:.2g}")


def new_scenario(
    target: tuple[float, float],
    start: tuple[float, float],
    dem: Path,
    wind: Path | None = None,
    visibility: Path | None = None,
    name: str = "scenario",
    radius_km: float | None = None,
    resolution_km: float | None = None,
    vehicle: str = DEFAULT_VEHICLE,
    uav: dict[str, float] | None = None,
    airspace: dict[str, float] | None = None,
    units: dict[str, str] | None = None,
    zones: list[sc.Zone] | None = None,
    fence: sc.GeofenceSettings | None = None,
) -> sc.Scenario:
    """A scenario with the target-centred frame at ``target``; missing weather is constant
    (:data:`vastpath.env.io.DEFAULTS`). Ring widths and resolution scale with the radius.

    ``vehicle`` names a :data:`VEHICLES` profile; ``uav`` overrides its fields (given ones are
    taken as they are). Unless given, the safety distance is capped at
    :data:`DEFAULT_SAFETY_SHARE` of the radius. ``airspace`` adds fields such as
    ``start_agl_m``; ``units`` maps a field kind to the unit of its raster (``{"elevation":
    "ft"}``); ``zones`` and ``fence`` (:mod:`vastpath.scenario.zone_files`) are the
    scenario's ``[[zones]]`` and ``[geofence]``."""
    import numpy as np

    from vastpath import scenario as sc
    from vastpath.env.frame import Frame

    frame = Frame(*target)
    x, y = frame.from_latlon(np.array(start[0]), np.array(start[1]))
    distance = float(np.hypot(x, y))
    radius = radius_km or math.ceil(distance * 10) / 10
    if radius < distance:
        raise InputError("--radius-km", f"{radius:g} km is less than the start distance "
                         f"{distance:.1f} km")  # fmt: skip
    if vehicle not in VEHICLES:
        raise InputError("--vehicle", f"unknown profile {vehicle!r} (known: {', '.join(VEHICLES)})")
    fields = _fields(dem, wind, visibility, units or {})
    limits = _uav_limits(vehicle, uav or {}, radius)
    scale = radius / PAPER_RADIUS_KM
    return sc.from_dict(
        {
            "name": name,
            "description": f"From {dem.name}: start {start} to target {target}, {distance:.1f} km.",
            "airspace": {
                "target_latlon": target,
                "start_latlon": start,
                "radius_km": radius,
                **{k: v for k, v in (airspace or {}).items() if v is not None},
            },
            "uav": limits,
            "environment": {
                "resolution_km": resolution_km or _round2(2 * radius / CELLS_ACROSS),
                **fields,
            },
            "decomposition": {
                "min_ring_km": _round2(PAPER_MIN_RING_KM * scale),
                "max_ring_km": _round2(PAPER_MAX_RING_KM * scale),
            },
            "zones": [z.model_dump(mode="json", exclude_none=True) for z in zones or []],
            "geofence": None if fence is None else fence.model_dump(mode="json", exclude_none=True),
        }
    )


def _fields(
    dem: Path, wind: Path | None, visibility: Path | None, units: dict[str, str]
) -> dict[str, dict]:
    """The ``[environment]`` field sources: the DEM, weather files or constant defaults, with
    the given raster units."""
    from vastpath.env.io import DEFAULTS

    fields: dict[str, dict] = {"elevation": {"source": "file", "path": str(dem.resolve())}}
    for kind, path in (("visibility", visibility), ("wind", wind)):
        if path is None:
            if kind in units:
                raise InputError(f"--{kind}-units", f"needs --{kind} (a file to read)")
            fields[kind] = {"source": "synthetic", "mean": DEFAULTS[kind], "std": 0.0}
        else:
            fields[kind] = {"source": "file", "path": str(path.resolve())}
    for kind, unit in units.items():
        fields[kind]["units"] = unit
    return fields


def _uav_limits(vehicle: str, uav: dict[str, float | None], radius: float) -> dict[str, float]:
    """The profile's ``uav`` fields with the given ones over them; an S not given is capped at
    :data:`DEFAULT_SAFETY_SHARE` of the radius (km)."""
    given = {k: v for k, v in uav.items() if v is not None}
    limits = {**VEHICLES[vehicle], **given}
    if "safety_distance_m" not in given:
        cap = _round2(DEFAULT_SAFETY_SHARE * radius * 1e3)
        limits["safety_distance_m"] = min(limits["safety_distance_m"], cap)
    return limits
