"""The ``plan.json`` layout as a validated model: every field typed, bounded and named.

Version 2 (``format_version``) is what :func:`vastpath.planfile.plan_document` writes: version
1's fields, each zone with all its fields (a replan's added zones among them). A file without
``format_version`` is version 1 (written before the field existed); older files and
hand-written plans lack fields, so only ``waypoints`` (and, in a record, what identifies it) is
required, and a version-2 file must also hold :data:`REQUIRED` (checked by the reader). Extra
fields are errors, except in the name-keyed maps (``cost_terms``, ``timings_s``, the terms of
``heading``, ``searched_route_violations``) and a replan update's ``scenario`` overrides.
Numbers are finite (JSON has no NaN or infinity; a non-finite value is written as null where
the field allows null), counts and indices are non-negative integers, lists are bounded.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, get_args

import numpy as np
from pydantic import AfterValidator, AliasChoices, Field, ValidationInfo, field_validator

from vastpath.planfile.zones import NoFlyRecord, ZoneRecord
from vastpath.scenario.base import Finite, Point2, Seed, Strict
from vastpath.scenario.zones import Zone, simple_ring

FORMAT_VERSION = 2
"""The ``format_version`` this vastpath writes; 1 is a file without the field."""

MAX_WAYPOINTS = 100_000
"""Most waypoints (and searched-route points) a plan may hold."""

MAX_ITEMS = 1_000_000
"""Most entries of the other lists (violations, history, sub-regions)."""

MAX_INDEX = 10**9
"""Largest sub-region index (the scenario limits cap a map's sub-regions far below)."""

Status = Literal["safe", "unsafe", "infeasible", "invalid"]
STATUSES = get_args(Status)
"""``status``: no violation, violations, no route; ``invalid`` is a plan-batch mission whose
scenario was refused."""

Count = Annotated[int, Field(strict=True, ge=0, le=2**63 - 1)]
Index = Annotated[int, Field(strict=True, ge=0, le=MAX_INDEX)]
Number = Finite | None
"""A finite number, or null where the value was not finite (an infinite cost)."""
Text = Annotated[str, Field(max_length=100_000)]
Point3 = tuple[Finite, Finite, Finite]
Indices = Annotated[list[Index], Field(max_length=MAX_ITEMS)]
Named = Annotated[dict[Text, Number], Field(max_length=10_000)]


class Waypoint(Strict):
    """A route point: local ``x_km``, ``y_km``, ``alt_m`` (above sea level); the terrain under
    it (``ground_m``), its height above it (``agl_m``) and, geo-referenced, ``lat`` / ``lon``."""

    x_km: Finite
    y_km: Finite
    alt_m: Finite
    ground_m: Finite | None = None
    agl_m: Finite | None = None
    lat: Annotated[float, Field(strict=True, ge=-90, le=90, allow_inf_nan=False)] | None = None
    lon: Finite | None = None


class VehicleRecord(Strict):
    """What the exports need of the vehicle: the scenario's ``uav.cruise_speed_ms`` (null:
    not set)."""

    cruise_speed_ms: Annotated[float, Field(strict=True, gt=0, allow_inf_nan=False)] | None = None


class RallyRecord(Strict):
    """A scenario rally point: local ``x_km`` / ``y_km``, ``lat`` / ``lon`` when
    geo-referenced, ``alt_m`` above sea level (null: the start's altitude)."""

    x_km: Finite
    y_km: Finite
    lat: Annotated[float, Field(strict=True, ge=-90, le=90, allow_inf_nan=False)] | None = None
    lon: Finite | None = None
    alt_m: Finite | None = None


class Metrics(Strict):
    """Table 6 of the route (``T`` in ``T_unit``) and its cost F."""

    L_km: Number = None
    H_m: Number = None
    T: Number = None
    Df_km: Number = None
    cost: Number = None
    T_unit: Literal["rad"] = "rad"


class ViolationRecord(Strict):
    """One violation of the exact checks (:class:`vastpath.layer2.constraints.Violation`)."""

    kind: Text
    segment: Count | None = None
    value: Number = None
    limit: Number = None
    unit: Text = ""
    detail: Text = ""
    text: Text = ""


class History(Strict):
    """The optimiser's convergence: best cost and evaluations after every iteration."""

    best_cost: Annotated[list[Number], Field(max_length=MAX_ITEMS)]
    evaluations: Annotated[list[Count], Field(max_length=MAX_ITEMS)]
    iterations: Count
    nfev: Count
    best_f: Number


class Heading(Strict):
    """Layer 1's plan: the heading sequence, its J and terms, the impassable sub-regions
    (``blocked_impassable`` in older files), whether the corridor passes, the adaptation."""

    method: Text = ""
    sequence: Annotated[list[Index], Field(min_length=1, max_length=MAX_ITEMS)]
    J: Number = None
    terms: Named = Field(default_factory=dict)
    evaluations: Count = 0
    impassable: Indices = Field(
        default_factory=list, validation_alias=AliasChoices("impassable", "blocked_impassable")
    )
    passable: bool | None = None
    adaptation: Text = ""


class Subregion(Strict):
    """One sub-region of the corridor (:meth:`vastpath.layer1.corridor.Corridor.to_json_dict`)."""

    index: Index
    ring: Index
    sector: Index
    r_inner_km: Finite
    r_outer_km: Finite
    phi0_rad: Finite
    phi1_rad: Finite
    P: Finite
    centroid_km: Point2


class CorridorRecord(Strict):
    """The corridor layer 2 searched: the start and the sub-regions, outermost first."""

    start_km: Point2
    subregions: Annotated[list[Subregion], Field(max_length=MAX_ITEMS)]


class Refine(Strict):
    """What the refine stage (:mod:`vastpath.refine`) did: whether it was on, whether it
    changed the route, and where the route comes from (``layer 2``, ``complete finder``)."""

    on: bool
    changed: bool
    route_from: Text = "layer 2"


class UpdateRecord(Strict):
    """One update a replan applied: its file and what it changed (an earlier update of a
    replanned plan may hold its ``source`` only)."""

    source: Text
    fields: Annotated[list[Text], Field(max_length=100)] = Field(default_factory=list)
    zones: Annotated[list[Zone], Field(max_length=MAX_ITEMS)] = Field(default_factory=list)
    no_fly: Annotated[list[NoFlyRecord], Field(max_length=MAX_ITEMS)] = Field(default_factory=list)
    """The ``[[no_fly]]`` zones of an older replanned plan's update (read, not written)."""
    scenario: dict[str, Any] = Field(default_factory=dict)


class Replan(Strict):
    """What a replan changed (:class:`vastpath.replanning.ReplanResult`); a replan reads the
    ``updates`` only (the files to apply again), the rest is a record."""

    flown_waypoints: Count | None = None
    position: Point3 | None = None
    updates: Annotated[list[UpdateRecord], Field(max_length=10_000)]
    changed_subregions: Indices | None = None
    layer1: Text = ""
    layer2: Text = ""
    old_remaining_sequence: Indices | None = None
    new_sequence: Indices | None = None
    remaining_cost_terms: Named | None = None


class FlightLeg(Strict):
    """One leg's wind triangle (:func:`vastpath.flight.flight_legs`): ground and air speed,
    heading to fly (deg clockwise from north), the leg's mean wind (m/s east, north), time,
    energy; null speeds, heading and time where the wind lets the leg make no way."""

    ground_speed_ms: Number = None
    air_speed_ms: Number = None
    heading_deg: Number = None
    wind_u_ms: Number = None
    wind_v_ms: Number = None
    time_s: Number = None
    energy_wh: Number = None


class FlightTotal(Strict):
    """The route's time and energy, and the energy left beyond the budget's use (``reserve_wh``:
    usable less used; null without ``uav.usable_energy_wh``)."""

    time_s: Number = None
    energy_wh: Number = None
    reserve_wh: Number = None


class FlightRecord(Strict):
    """Time, energy and wind along the route (:mod:`vastpath.flight`): the power model's
    ``profile``, the cruise air speed, every leg and the total."""

    profile: Literal["fixed-wing", "multirotor"]
    cruise_air_speed_ms: Finite
    legs: Annotated[list[FlightLeg], Field(max_length=MAX_WAYPOINTS)]
    total: FlightTotal


REQUIRED = ("status", "status_reason", "scenario", "method", "seed", "violations")
"""Fields a version-2 file must hold beside ``waypoints`` (checked by the reader)."""


class PlanFile(Strict):
    """A ``plan.json``: the route's waypoints (start and target included), its status and
    why, the exact checks' violations, the constraints it was checked against (``zones``,
    ``geofence_km``), the vehicle's cruise speed (``vehicle``), the scenario's ``rally``
    points, what the refine stage did (``refine``), layer 1's ``heading`` and ``corridor``,
    the search's ``history``, a replan's ``replan`` section and the time, energy and wind
    along the route (``flight``)."""

    format_version: Literal[1, 2] = 1
    status: Status | None = None
    status_reason: Text = ""
    scenario: Text = ""
    terrain: Literal["synthetic", "raster"] | None = None
    method: Text = ""
    optimiser: Text = ""
    seed: Seed | None = None
    frame: Text = ""
    waypoints: Annotated[list[Waypoint], Field(max_length=MAX_WAYPOINTS)]
    decision_waypoints: Count | None = None
    searched_route: Annotated[list[Point3], Field(max_length=MAX_WAYPOINTS)] | None = None
    metrics: Metrics | None = None
    cost_terms: Named | None = None
    violations: Annotated[list[ViolationRecord], Field(max_length=MAX_ITEMS)] | None = None
    searched_route_violations: Annotated[dict[Text, Count], Field(max_length=100)] | None = None
    timings_s: Named | None = None
    history: History | None = None
    zones: Annotated[list[ZoneRecord], Field(max_length=MAX_ITEMS)] | None = None
    geofence_km: (
        Annotated[list[Point2], Field(min_length=3, max_length=MAX_ITEMS),
                  AfterValidator(simple_ring)] | None
    ) = None  # fmt: skip
    refine: Refine | None = None
    vehicle: VehicleRecord | None = None
    rally: Annotated[list[RallyRecord], Field(max_length=1000)] | None = None
    heading: Heading | None = None
    corridor: CorridorRecord | None = None
    replan: Replan | None = None
    flight: FlightRecord | None = None

    @field_validator("waypoints")
    @classmethod
    def _a_route(cls, waypoints: list[Waypoint], info: ValidationInfo) -> list[Waypoint]:
        status = info.data.get("status")
        if status in ("safe", "unsafe") and len(waypoints) < 2:
            held = f"{len(waypoints)} waypoint" if waypoints else "no waypoints"
            raise ValueError(f"{held}: a {status} plan needs at least two")
        return waypoints

    def to_json_dict(self) -> dict[str, Any]:
        """The plan as JSON-ready data: the fields it holds, in the layout's order."""
        return self.model_dump(mode="json", exclude_unset=True, by_alias=False)

    def route(self) -> np.ndarray:
        """The waypoints as an ``(N, 3)`` array ``(x_km, y_km, alt_m)``."""
        points = [(w.x_km, w.y_km, w.alt_m) for w in self.waypoints]
        return np.array(points, dtype=float).reshape(-1, 3)
