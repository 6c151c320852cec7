"""The ``[[zones]]`` and ``[geofence]`` sections: explicit no-fly zones and the fence."""

from __future__ import annotations

from typing import Literal

from pydantic import model_validator

from vastpath.scenario.base import Finite, NonNegative, Point2, Positive, Strict, Vertices
from vastpath.scenario.geo import LatLon, LatLonVertices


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
    vertices_km: Vertices | None = None
    vertices_latlon: LatLonVertices | None = None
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

    vertices_km: Vertices | None = None
    vertices_latlon: LatLonVertices | None = None

    @model_validator(mode="after")
    def _check(self) -> GeofenceSettings:
        check_ring("a geofence", self.vertices_km, self.vertices_latlon)
        return self
