"""The ``[[zones]]``, ``[geofence]`` and ``[[rally]]`` sections: explicit no-fly zones, the
fence, and the rally points a ground station may divert to."""

from __future__ import annotations

import re
from typing import Annotated, Literal

import numpy as np
from pydantic import AfterValidator, Field, model_validator

from vastpath.scenario.base import Finite, NonNegative, Point2, Positive, Strict, Vertices
from vastpath.scenario.geo import LatLon, LatLonVertices


def simple_ring(vertices: list[Point2]) -> list[Point2]:
    """``vertices`` unchanged when they outline a valid polygon (closed implicitly; fewer
    than 3 are left to :func:`check_ring`), else a ValueError naming the first problem and
    where it is (``self-intersects at (x, y)``), in the vertices' own coordinates."""
    if len(vertices) < 3:
        return vertices
    import shapely  # here: a scenario without zones or a fence needs no shapely

    with np.errstate(all="ignore"):  # coordinates near the float limits overflow in GEOS
        polygon = shapely.Polygon(vertices)
        if polygon.convex_hull.area == 0:
            raise ValueError("encloses no area: its vertices lie on one line")
        reason = shapely.is_valid_reason(polygon)
    if reason == "Valid Geometry":
        return vertices
    found = re.fullmatch(r"(.*?)\[(\S+) (\S+)\]", reason)
    what, at = (
        (found[1], f" at ({float(found[2]):g}, {float(found[3]):g})") if found else (reason, "")
    )
    if "self-intersection" in what.lower():
        raise ValueError(f"self-intersects{at}")
    raise ValueError(f"is not a valid polygon: {what.lower()}{at}")


Ring = Annotated[Vertices, AfterValidator(simple_ring)]
LatLonRing = Annotated[LatLonVertices, AfterValidator(simple_ring)]
"""A vertex ring of a zone or the fence: a simple polygon (shapely's validity)."""


def check_ring(what: str, km: list | None, latlon: list | None) -> None:
    """A vertex ring is given exactly once (local km or lat/lon) and has 3 vertices or more."""
    if (km is None) == (latlon is None):
        raise ValueError(f"{what} needs exactly one of vertices_km and vertices_latlon")
    if len(km if km is not None else latlon) < 3:
        raise ValueError(f"{what} needs at least 3 vertices")


class Zone(Strict):
    """An explicit obstacle or no-fly zone: a ``cylinder`` (centre, ``radius_m``) or a
    ``polygon`` (vertex ring), as lat/lon (the scenario must be geo-referenced) or local km.
    ``floor_m`` / ``ceiling_m`` (m above sea level) bound it in altitude (default: from the
    ground, without top); ``margin_m`` is its own safety distance (default: uav.safety_distance_m).
    """

    name: str = ""
    kind: Literal["cylinder", "polygon"] = "cylinder"
    center_km: Point2 | None = None
    center_latlon: LatLon | None = None
    radius_m: Positive | None = None
    vertices_km: Ring | None = None
    vertices_latlon: LatLonRing | None = None
    floor_m: Finite | None = None
    ceiling_m: Finite | None = None
    margin_m: NonNegative | None = None

    @model_validator(mode="after")
    def _check(self) -> Zone:
        if self.kind == "cylinder":
            if (self.center_km is None) == (self.center_latlon is None):
                raise ValueError("a cylinder needs exactly one of center_km and center_latlon")
            if self.radius_m is None:
                raise ValueError("a cylinder needs radius_m")
        else:
            check_ring("a polygon", self.vertices_km, self.vertices_latlon)
        if self.floor_m is not None and self.ceiling_m is not None:
            if self.ceiling_m <= self.floor_m:
                raise ValueError("ceiling_m must exceed floor_m")
        return self


class GeofenceSettings(Strict):
    """The polygon the whole route must stay inside (lat/lon or local km)."""

    vertices_km: Ring | None = None
    vertices_latlon: LatLonRing | None = None

    @model_validator(mode="after")
    def _check(self) -> GeofenceSettings:
        check_ring("a geofence", self.vertices_km, self.vertices_latlon)
        return self


class RallyPoint(Strict):
    """A rally point (a safe place to divert to), as ``lat`` / ``lon`` (the scenario must be
    geo-referenced) or local ``x_km`` / ``y_km``; ``alt_m`` (m above sea level, default: the
    start's altitude)."""

    lat: Annotated[float, Field(strict=True, ge=-90, le=90, allow_inf_nan=False)] | None = None
    lon: Finite | None = None
    x_km: Finite | None = None
    y_km: Finite | None = None
    alt_m: Finite | None = None

    @model_validator(mode="after")
    def _check(self) -> RallyPoint:
        geo, local = (self.lat, self.lon), (self.x_km, self.y_km)
        if any(v is None for v in geo) and any(v is None for v in local):
            raise ValueError("a rally point needs lat and lon, or x_km and y_km")
        if all(v is not None for v in geo) and any(v is not None for v in local):
            raise ValueError("a rally point needs lat/lon or x_km/y_km, not both")
        return self
