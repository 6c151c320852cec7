"""Eq. 25-28 constraints: vectorised violation measures for the cost, exact checks for a route.

The measures work on whole populations and feed the penalties of :mod:`vastpath.layer2.cost`;
:func:`check_route` runs the same checks on one route and lists every violation as a readable
:class:`Violation` record (the plan's constraint report).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from vastpath.env.coverage import Coverage
from vastpath.env.environment import Environment
from vastpath.env.keep_in import KeepIn
from vastpath.env.obstacles import Cylinders, segment_clearance_km
from vastpath.env.terrain import TerrainGrid
from vastpath.env.zones import Geofence, Prisms
from vastpath.flight import Flight, flight_legs
from vastpath.layer2.band import band_profile
from vastpath.layer2.geometry import pitch_angles, yaw_angles
from vastpath.layer2.kernels import near_clearance_km
from vastpath.vehicle import AltitudeBand


@dataclass(frozen=True)
class Limits:
    """Everything a route is checked against (angles in radians, lengths in km)."""

    terrain: TerrainGrid
    band: AltitudeBand
    cylinders: Cylinders
    safety_km: float
    max_pitch_rad: float
    max_yaw_rad: float
    step_km: float
    prisms: Prisms | None = None
    geofence: Geofence | None = None
    coverage: Coverage | None = None
    keep_in: KeepIn | None = None
    """Where the repair moves waypoints back to (not a check itself)."""
    flight: Flight | None = None
    """The wind, the power model and the energy budget (:mod:`vastpath.flight`): the endurance
    check runs when the budget is set; the time and energy cost terms read it."""

    @classmethod
    def of(cls, env: Environment, cylinders: Cylinders | None = None) -> Limits:
        """The limits of an environment (its vehicle, terrain, zones, geofence and coverage),
        against ``cylinders`` (default: all of the environment's)."""
        veh = env.vehicle
        uav = env.scenario.uav
        flight = Flight.of(env.dataset, uav)
        return cls(
            terrain=env.terrain,
            band=veh.band,
            cylinders=env.cylinders if cylinders is None else cylinders,
            safety_km=veh.safety_km,
            max_pitch_rad=veh.max_pitch_rad,
            max_yaw_rad=veh.max_yaw_rad,
            step_km=env.resolution_km,
            prisms=env.prisms.with_margins(veh.safety_km),
            geofence=env.geofence,
            coverage=env.coverage,
            keep_in=env.keep_in,
            flight=flight,
        )


# --------------------------------------------------------------------------- population measures


def zone_clearance_km(routes: np.ndarray, prisms: Prisms | None) -> np.ndarray:
    """Eq. 25's d_k for polygonal no-fly zones: clearance of every route to every prism, min
    over its segments, ``(n, k)`` (:meth:`Prisms.clearance_km`). Eq. 25 sees only clearances
    below a margin: when every margin is set (:meth:`Limits.of` sets the unset ones to S),
    a clearance beyond the largest reads ``+inf``, so only the edges that near are looked at."""
    n, N = routes.shape[:2]
    if prisms is None or len(prisms) == 0:
        return np.full((n, 0), np.inf)
    within = None if np.isnan(prisms.margin_km).any() else float(prisms.margin_km.max())
    d = prisms.clearance_km(routes[:, :-1].reshape(-1, 3), routes[:, 1:].reshape(-1, 3), within)
    return d.reshape(n, N - 1, -1).min(axis=1)


def geofence_excursion_km(routes: np.ndarray, geofence: Geofence | None) -> np.ndarray:
    """How far every route leaves the geofence, summed over its segments (km), ``(n,)``."""
    n, N = routes.shape[:2]
    if geofence is None:
        return np.zeros(n)
    e = geofence.excursion_km(routes[:, :-1].reshape(-1, 3), routes[:, 1:].reshape(-1, 3))
    return e.reshape(n, N - 1).sum(axis=1)


def uncovered_km(routes: np.ndarray, coverage: Coverage | None) -> np.ndarray:
    """How far every route flies over ground outside the data, summed over its segments (km),
    ``(n,)`` (:meth:`Coverage.uncovered_km`)."""
    n, N = routes.shape[:2]
    if coverage is None:
        return np.zeros(n)
    e = coverage.uncovered_km(routes[:, :-1].reshape(-1, 3), routes[:, 1:].reshape(-1, 3))
    return e.reshape(n, N - 1).sum(axis=1)


def obstacle_clearance_km(
    routes: np.ndarray, cylinders: Cylinders, within_km: float | None = None
) -> np.ndarray:
    """d_k of Eq. 25: clearance of every route to every cylinder, min over its segments.

    Shape ``(n, m)``; negative inside a cylinder, ``+inf`` where the route passes above its top.
    With ``within_km`` only the segment-cylinder pairs that may come that close are computed
    (:func:`~vastpath.layer2.kernels.near_clearance_km`); the others read ``+inf``, so every
    clearance below ``within_km`` is exact and Eq. 25 (which only sees clearances below S) is
    unchanged.
    """
    n, m = len(routes), len(cylinders)
    if m == 0:
        return np.full((n, 0), np.inf)
    if within_km is None:
        return segment_clearance_km(routes[:, :-1], routes[:, 1:], cylinders).min(axis=1)
    return near_clearance_km(routes, cylinders, within_km)


def pitch_excess(pitch_rad: np.ndarray, max_pitch_rad: float) -> np.ndarray:
    """Eq. 26 violation from the segments' pitch angles ``(n, N - 1)``
    (:func:`~vastpath.layer2.geometry.pitch_angles`): sum of ``max(0, |pitch| - pitch_max)``
    (rad), ``(n,)``.

    The paper's ``0 <= pitch <= pitch_max`` is read as a limit on the magnitude, so a route may
    descend as steeply as it may climb.
    """
    return np.maximum(np.abs(pitch_rad) - max_pitch_rad, 0.0).sum(axis=-1)


def yaw_excess(yaw_rad: np.ndarray, max_yaw_rad: float) -> np.ndarray:
    """Eq. 27 violation from the turn angles ``(n, N - 2)``
    (:func:`~vastpath.layer2.geometry.yaw_angles`): sum of ``max(0, yaw - yaw_max)`` (rad); the
    array form of what F computes in :func:`~vastpath.layer2.kernels.eq20_sums`."""
    return np.maximum(yaw_rad - max_yaw_rad, 0.0).sum(axis=-1)


# --------------------------------------------------------------------------- exact report


@dataclass(frozen=True)
class Violation:
    """One violated constraint of one route.

    ``kind`` is ``penetration`` (inside a cylinder: ``value`` the depth in m; inside a polygonal
    zone: the length in m the segment runs inside it), ``clearance`` (closer than S), ``band``
    (outside Eq. 28 somewhere on a segment), ``geofence`` (leaves the fence), ``coverage``
    (touches a cell outside the data), ``pitch`` (Eq. 26), ``yaw`` (Eq. 27) or ``endurance``
    (a leg the wind lets make no way, or the route's energy eating into the reserve);
    ``segment`` numbers the segment (or, for yaw, the waypoint) from 0 at the start.
    """

    kind: str
    segment: int
    value: float
    limit: float
    unit: str
    detail: str

    def __str__(self) -> str:
        limit = "" if self.kind == "penetration" else f"(limit {self.limit:.4g}) "
        return (
            f"{self.kind} at segment {self.segment}: {self.value:.4g} {self.unit} {limit}"
            f"{self.detail}"
        ).rstrip()

    def to_json_dict(self) -> dict[str, Any]:
        return asdict(self) | {"text": str(self)}


def _obstacle_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    cyl = limits.cylinders
    if len(cyl.radius_km) == 0:
        return []
    d = segment_clearance_km(route[:-1], route[1:], cyl)  # (N - 1, m)
    records = []
    margins = cyl.margins(limits.safety_km)
    for seg, k in zip(*np.nonzero(d < margins), strict=True):
        if d[seg, k] <= 0:  # the depth inside: the radius minus the distance to the axis
            named = f"{cyl.cause[k]} '{cyl.name[k]}'" if cyl.name[k] else f"obstacle {int(k)} "
            detail = f"into {named}" + ("" if cyl.name[k] else f"({cyl.cause[k]})")
            records.append(Violation("penetration", int(seg), float(-d[seg, k] * 1e3), 0.0,
                                     "m", detail))  # fmt: skip
            continue
        records.append(
            Violation(
                kind="clearance",
                segment=int(seg),
                value=float(d[seg, k]),
                limit=float(margins[k]),
                unit="km",
                detail=f"obstacle {int(k)} ({cyl.label(k)})",
            )
        )
    return records


def _band_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    """One record per stretch of contiguous pieces outside the band, per side."""
    prof = band_profile(route[None], limits.terrain, limits.band)
    pc = prof.pieces
    joined = (pc.segment[1:] == pc.segment[:-1]) & (pc.t0[1:] == pc.t1[:-1])
    records = []
    for side, excess, t_worst in (
        ("below", prof.below_m, prof.t_below),
        ("above", prof.above_m, prof.t_above),
    ):
        bad = np.flatnonzero(excess > 0)
        if len(bad) == 0:
            continue
        breaks = np.flatnonzero((np.diff(bad) != 1) | ~joined[bad[:-1]]) + 1
        for run in np.split(bad, breaks):
            k = int(pc.segment[run[0]])
            worst = run[np.argmax(excess[run])]
            length = prof.segment_km[k]
            records.append(
                Violation(
                    kind="band",
                    segment=k,
                    value=float(excess[worst]),
                    limit=0.0,
                    unit="m",
                    detail=f"{side} the altitude band from {pc.t0[run[0]] * length:.3f} to "
                    f"{pc.t1[run[-1]] * length:.3f} km along the segment "
                    f"(worst at {t_worst[worst] * length:.3f} km)",
                )
            )
    return sorted(records, key=lambda r: r.segment)


def _angle_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    records = []
    pitch = np.abs(pitch_angles(route[None])[0])
    for seg in np.flatnonzero(pitch > limits.max_pitch_rad):
        records.append(
            Violation("pitch", int(seg), float(np.degrees(pitch[seg])),
                      float(np.degrees(limits.max_pitch_rad)), "deg", "")
        )  # fmt: skip
    yaw = yaw_angles(route[None])[0]
    for waypoint in np.flatnonzero(yaw > limits.max_yaw_rad):
        records.append(
            Violation("yaw", int(waypoint) + 1, float(np.degrees(yaw[waypoint])),
                      float(np.degrees(limits.max_yaw_rad)), "deg", "turn at the segment's start")
        )  # fmt: skip
    return records


def _endurance_records(route: np.ndarray, flight: Flight | None) -> list[Violation]:
    """Legs that make no way against the wind; the first leg at which the energy used passes
    the budget (usable less reserve), with the route's total (:mod:`vastpath.flight`)."""
    if flight is None or flight.usable_wh is None or len(route) < 2:
        return []
    legs = flight_legs(route[None], flight)
    air = flight.power.air_speed_ms
    no_way = "the wind exceeds the air speed: cannot make way"
    records = [
        Violation("endurance", int(seg), float(legs.worst_wind_ms[0, seg]), air, "m/s", no_way)
        for seg in np.flatnonzero(np.isinf(legs.time_s[0]))
    ]
    used = np.cumsum(legs.energy_wh[0])
    budget = flight.budget_wh
    if not records and used[-1] > budget:
        seg = int(np.argmax(used > budget))
        records.append(Violation(
            "endurance", seg, float(used[-1]), float(budget), "Wh",
            f"the route needs {used[-1]:.4g} Wh of {flight.usable_wh:.4g} Wh usable: "
            f"{flight.usable_wh - used[-1]:.4g} Wh left, reserve {flight.reserve_wh:.4g} Wh",
        ))  # fmt: skip
    return records


KINDS = ("penetration", "clearance", "geofence", "coverage", "band", "pitch", "yaw", "endurance")
"""Every kind of :class:`Violation`, in report order."""


def count_kinds(violations: list[Violation]) -> dict[str, int]:
    """Number of violations of each kind in :data:`KINDS` (zeros included)."""
    kinds = [v.kind for v in violations]
    return {k: kinds.count(k) for k in KINDS}


def check_route(route: np.ndarray, limits: Limits) -> list[Violation]:
    """Every violation of one route ``(N, 3)`` by the exact checks, all in closed form: each
    segment against each cylinder, the band along each segment on the bilinear terrain
    (:func:`band_profile`), pitch of each segment and the turn at each waypoint (segments of no
    horizontal extent skipped, :func:`~vastpath.layer2.geometry.yaw_angles`); each segment
    against each polygonal zone and the geofence (:mod:`vastpath.env.zones`); each segment's
    cells (its supercover) against the data coverage (:mod:`vastpath.env.coverage`); with an
    energy budget, every leg's wind triangle and the route's energy (:mod:`vastpath.flight`)."""
    route = np.asarray(route, dtype=float)
    return (
        _obstacle_records(route, limits)
        + _zone_records(route, limits)
        + _band_records(route, limits)
        + _angle_records(route, limits)
        + _endurance_records(route, limits.flight)
    )


def _zone_records(route: np.ndarray, limits: Limits) -> list[Violation]:
    """Polygonal no-fly zones entered or passed closer than their margin; geofence exits;
    segments over ground outside the data."""
    records = []
    prisms = limits.prisms
    if prisms is not None and len(prisms):
        margins = prisms.margins(limits.safety_km)
        d = prisms.clearance_km(route[:-1], route[1:], float(margins.max()))
        for seg, k in zip(*np.nonzero(d < margins), strict=True):
            if d[seg, k] <= 0:  # how far the segment runs inside
                run_m = prisms.inside_length_km(route[seg], route[seg + 1], int(k)) * 1e3
                records.append(Violation("penetration", int(seg), run_m, 0.0, "m",
                                         f"along the segment inside no-fly zone "
                                         f"'{prisms.name[k]}'"))  # fmt: skip
                continue
            records.append(Violation("clearance", int(seg), float(d[seg, k]), float(margins[k]),
                                     "km", f"no-fly zone '{prisms.name[k]}'"))  # fmt: skip
    if limits.geofence is not None:
        e = limits.geofence.excursion_km(route[:-1], route[1:])
        for seg in np.flatnonzero(e > 0):
            records.append(Violation("geofence", int(seg), float(e[seg]), 0.0, "km",
                                     "leaves the geofence"))  # fmt: skip
    if limits.coverage is not None:
        e = limits.coverage.uncovered_km(route[:-1], route[1:])
        for seg in np.flatnonzero(e > 0):
            records.append(Violation("coverage", int(seg), float(e[seg]), 0.0, "km",
                                     "over ground outside the data"))  # fmt: skip
    return records
