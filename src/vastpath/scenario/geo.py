"""Latitude / longitude as the user writes them: in range, and not likely swapped."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Annotated

import numpy as np
from pydantic import AfterValidator, Field

from vastpath.errors import InputError
from vastpath.scenario.base import Point2

if TYPE_CHECKING:
    from vastpath.scenario.model import Scenario
    from vastpath.scenario.zones import Zone

EARTH_RADIUS_KM = 6371.0088
"""Mean Earth radius (IUGG), for the great-circle distances of :func:`check_latlon`."""
FARTHEST_KM = EARTH_RADIUS_KM * math.pi / 2
"""The farthest a point may lie from the target: a quarter of a great circle (farther, the
target-centred frame turns a small polygon into a ring around the whole airspace)."""


def _in_range(point: tuple[float, float]) -> tuple[float, float]:
    lat, lon = point
    if -90 <= lat <= 90 and -180 <= lon <= 180:
        return point
    hint = ""
    if -90 <= lon <= 90 and -180 <= lat <= 180:
        hint = f"; swapped? [{lon:g}, {lat:g}] would be one"
    raise ValueError(
        f"[{lat:g}, {lon:g}] is not a (lat, lon) in degrees: latitude in [-90, 90], "
        f"longitude in [-180, 180]{hint}"
    )


LatLon = Annotated[Point2, AfterValidator(_in_range)]
"""A (lat, lon) pair in degrees, each in its range."""
LatLonVertices = Annotated[list[LatLon], Field(max_length=100_000)]
"""A vertex ring in (lat, lon) degrees."""


def distance_km(lat0: float, lon0: float, lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """Great-circle (haversine) distances from ``(lat0, lon0)`` to each point, km."""
    p0, p, dlon = np.radians(lat0), np.radians(lat), np.radians(np.asarray(lon) - lon0)
    h = np.sin((p - p0) / 2) ** 2 + np.cos(p0) * np.cos(p) * np.sin(dlon / 2) ** 2
    return 2 * EARTH_RADIUS_KM * np.arcsin(np.sqrt(np.clip(h, 0.0, 1.0)))


def zone_points(zones: Sequence[Zone], field: str = "zones") -> list[tuple[str, list]]:
    """Every lat/lon list of ``zones`` (written under ``field``), with its field name."""
    out = []
    for i, z in enumerate(zones):
        if z.center_latlon is not None:
            out.append((f"{field}[{i}].center_latlon", [z.center_latlon]))
        if z.vertices_latlon is not None:
            out.append((f"{field}[{i}].vertices_latlon", z.vertices_latlon))
    return out


def _written(scenario: Scenario) -> list[tuple[str, list]]:
    """Every lat/lon list the scenario holds besides the target, with its field name."""
    out = []
    if scenario.airspace.start_latlon is not None:
        out.append(("airspace.start_latlon", [scenario.airspace.start_latlon]))
    out += zone_points(scenario.zones)
    if scenario.geofence is not None and scenario.geofence.vertices_latlon is not None:
        out.append(("geofence.vertices_latlon", scenario.geofence.vertices_latlon))
    return out


def check_latlon(scenario: Scenario, points: list[tuple[str, list]] | None = None) -> None:
    """Refuse a lat/lon point outside the airspace whose swap (lon, lat) lies inside it (the
    airspace: ``radius_km`` about the target, else the start's distance), and one farther
    than :data:`FARTHEST_KM` from the target. ``points``: the field names and lat/lon lists
    to check (default: every one the scenario holds; a replan's update gives its zones')."""
    air = scenario.airspace
    if air.target_latlon is None:
        return
    lat0, lon0 = air.target_latlon
    if air.radius_km is not None:
        reach = air.radius_km
    elif air.start_km is not None:
        reach = math.hypot(*air.start_km)
    else:
        s = air.start_latlon
        reach = float(distance_km(lat0, lon0, np.array(s[0]), np.array(s[1])))
    for field, written in _written(scenario) if points is None else points:
        ll = np.asarray(written, dtype=float).reshape(-1, 2)
        swapped = np.abs(ll[:, 1]) <= 90
        d = distance_km(lat0, lon0, ll[:, 0], ll[:, 1])
        ds = distance_km(lat0, lon0, np.where(swapped, ll[:, 1], 0.0), ll[:, 0])
        swap = (d > reach) & swapped & (ds <= reach)
        bad = np.flatnonzero(swap | (d > FARTHEST_KM))
        if bad.size:
            k = int(bad[0])
            name = f"{field}[{k}]" if field.endswith("vertices_latlon") else field
            lat, lon = ll[k]
            where = f"[{lat:g}, {lon:g}] lies {d[k]:,.0f} km from the target"
            if swap[k]:
                raise InputError(name, f"{where}, outside the airspace, but [{lon:g}, {lat:g}] "
                                 "lies inside it: latitude and longitude swapped?")  # fmt: skip
            raise InputError(name, f"{where}, more than {FARTHEST_KM:,.0f} km")
