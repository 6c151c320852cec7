"""The constraint set of a plan: its zones (the scenario's and every replan update's) and its
geofence, written exactly and rebuilt as the objects the exact checks use.

A cylinder zone is written in the scenario's units (``radius_m``, ``margin_m``) and read back
as ``radius_m / 1000`` km, which gives the environment's radius bit for bit (it was computed
so from the scenario's metres); a null ``floor_m`` / ``ceiling_m`` is a zone from the ground /
without top, a null ``margin_m`` the planner's safety distance S. JSON floats survive the round trip
exactly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from pydantic import Field, model_validator

from vastpath.env.obstacles import Cylinders
from vastpath.env.zones import Geofence, Prisms
from vastpath.scenario.base import Finite, NonNegative, Point2, Positive, Strict
from vastpath.scenario.zones import Ring

if TYPE_CHECKING:
    from vastpath.env.environment import Environment
    from vastpath.planfile.model import PlanFile

ZONE = "zone"
"""``Cylinders.cause`` of a scenario's cylinder zone."""


class ZoneRecord(Strict):
    """A scenario zone as planned: a ``cylinder`` (``center_km``, ``radius_m``) or a
    ``polygon`` (``vertices_km``), its altitude slab (``floor_m``, ``ceiling_m``, m above sea
    level, null: none) and its own safety distance (``margin_m``, null: S)."""

    name: str = Field("", max_length=1000)
    kind: Literal["cylinder", "polygon"]
    center_km: Point2 | None = None
    radius_m: Positive | None = None
    vertices_km: Ring | None = None
    floor_m: Finite | None = None
    ceiling_m: Finite | None = None
    margin_m: NonNegative | None = None

    @model_validator(mode="after")
    def _shape(self) -> ZoneRecord:
        if self.kind == "cylinder":
            if self.center_km is None or self.radius_m is None or self.vertices_km is not None:
                raise ValueError("a cylinder needs center_km and radius_m, and no vertices_km")
        elif self.vertices_km is None or len(self.vertices_km) < 3 or self.radius_m is not None:
            raise ValueError("a polygon needs at least 3 vertices_km, and no radius_m")
        return self


class NoFlyRecord(Strict):
    """A ``[[no_fly]]`` zone as older replanned plans recorded their updates: a cylinder from
    the ground up to ``top_m`` (null: the whole column); read, never written."""

    center_km: Point2
    radius_km: Positive
    top_m: Finite | None = None
    name: str = Field("", max_length=1000)


@dataclass(frozen=True)
class Constraints:
    """A plan's explicit constraints as check objects: the zone cylinders (cause ``zone``), the
    polygonal prisms and the geofence."""

    cylinders: Cylinders
    prisms: Prisms
    geofence: Geofence | None


def _or_none(value: float, scale: float = 1.0) -> float | None:
    """``value * scale`` as JSON: None when not finite (no floor, no top, margin S)."""
    return float(value * scale) if math.isfinite(value) else None


def _points(points: np.ndarray) -> list[list[float]]:
    return [[float(x), float(y)] for x, y in points]


def constraint_records(env: Environment) -> dict[str, Any]:
    """``zones`` and ``geofence_km`` of ``env`` as ``plan.json`` data, each only
    when there is one (the exports turn them into a ground station's fence)."""
    cyl, prisms = env.cylinders, env.prisms
    zones: list[dict[str, Any]] = []
    for k in np.flatnonzero(cyl.cause == ZONE):
        zones.append({"name": str(cyl.name[k]), "kind": "cylinder",
                      "center_km": [float(v) for v in cyl.xy_km[k]],
                      "radius_m": float(cyl.radius_km[k] * 1e3),
                      "floor_m": _or_none(cyl.bottom_m[k]), "ceiling_m": _or_none(cyl.top_m[k]),
                      "margin_m": _or_none(cyl.margin_km[k], 1e3)})  # fmt: skip
    for k in range(len(prisms)):
        zones.append({"name": str(prisms.name[k]), "kind": "polygon",
                      "vertices_km": _points(prisms.edges[prisms.owner == k][:, 0]),
                      "floor_m": _or_none(prisms.bottom_m[k]),
                      "ceiling_m": _or_none(prisms.top_m[k]),
                      "margin_m": _or_none(prisms.margin_km[k], 1e3)})  # fmt: skip
    out: dict[str, Any] = {}
    if zones:
        out["zones"] = zones
    if env.geofence is not None:
        out["geofence_km"] = _points(env.geofence.prism.edges[:, 0])
    return out


def _value(v: float | None, default: float, per: float = 1.0) -> float:
    """``v / per`` (metres to km: ``per`` 1000, as the environment divides), ``default`` for
    None."""
    return default if v is None else v / per


def constraints(plan: PlanFile) -> Constraints:
    """The check objects of ``plan``'s zones and geofence, as the plan says."""
    cyl = [z for z in plan.zones or [] if z.kind == "cylinder"]
    polygons = [z for z in plan.zones or [] if z.kind == "polygon"]
    n = len(cyl)
    cylinders = Cylinders(
        np.array([z.center_km for z in cyl], float).reshape(n, 2),
        np.array([_value(z.radius_m, np.nan, 1e3) for z in cyl]),
        np.array([_value(z.ceiling_m, np.inf) for z in cyl], float),
        np.array([ZONE] * n, dtype=str),
        np.array([_value(z.floor_m, -np.inf) for z in cyl], float),
        np.array([_value(z.margin_m, np.nan, 1e3) for z in cyl], float),
        np.array([z.name for z in cyl], dtype=str),
    )  # fmt: skip
    prisms = Prisms.from_polygons(
        [np.asarray(z.vertices_km, dtype=float) for z in polygons],
        [_value(z.floor_m, -np.inf) for z in polygons],
        [_value(z.ceiling_m, np.inf) for z in polygons],
        [_value(z.margin_m, np.nan, 1e3) for z in polygons],
        [z.name for z in polygons],
    )
    fence = None if plan.geofence_km is None else Geofence.from_vertices(np.array(plan.geofence_km))
    return Constraints(cylinders, prisms, fence)
