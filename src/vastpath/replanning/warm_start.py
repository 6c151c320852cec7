"""Layer-2 warm start: the remaining route searched with a population seeded around the old
one, repaired, and compared with the old route bent around the new obstacles."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from vastpath.env.environment import Environment
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.stage import CorridorPlan
from vastpath.layer2.constraints import Limits, check_route
from vastpath.layer2.cost import RouteCost, RouteProblem
from vastpath.layer2.encoding import CorridorEncoding
from vastpath.layer2.repair import follow_terrain, repair_route, round_turns, steer_clear
from vastpath.optim import minimize

WARM_FRACTION = 10
"""The warm start runs ``iterations // WARM_FRACTION`` layer-2 iterations (a tenth), at least
:data:`WARM_MIN` (or the whole budget when it is smaller)."""

WARM_MIN = 10

JITTER = 0.05
"""Standard deviation of the seeded population around the remaining route (unit box)."""

EXPLORE = 0.2
"""Share of the seeded population drawn uniformly instead (keeps the search global)."""

CENTRE = 0.2
"""Share of the seeded population around the corridor's centre line."""

MAX_BENT_NODES = 64
"""The bent old route is a candidate only up to this many waypoints (it traces every obstacle)."""


def _densify(route: np.ndarray, n: int = 2048) -> np.ndarray:
    """``n`` points evenly spaced (horizontally) along the polyline ``route (M, 3)``."""
    seg = np.hypot(*np.diff(route[:, :2], axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.linspace(0.0, s[-1], n)
    return np.stack([np.interp(t, s, route[:, k]) for k in range(3)], axis=-1)


def seed_vector(encoding: CorridorEncoding, remaining: np.ndarray) -> np.ndarray:
    """The decision vector whose waypoints lie on ``remaining`` (the old route from the current
    position on) where it crosses the middle of each waypoint's slice; where that crossing
    lies outside the slice's sector (the corridor changed), the sector's middle, not its edge
    (next to the sub-region that was given up); altitudes at the old route's altitude,
    clipped into the band."""
    s = encoding.slices
    mid = 0.5 * (s[:, 0] + s[:, 1])
    pts = _densify(remaining)
    rho = np.minimum.accumulate(np.hypot(pts[:, 0], pts[:, 1]))  # non-increasing
    idx = np.minimum(np.searchsorted(-rho, -mid, side="left"), len(pts) - 1)
    p = pts[idx]
    width = s[:, 3] - s[:, 2]
    d = np.mod(np.arctan2(p[:, 1], p[:, 0]) - s[:, 2], 2 * np.pi)
    u1 = np.where(d <= width, d / width, 0.5)  # outside the new sector: its middle
    depth = s[:, 1] - s[:, 0]  # zero for a slice that starts on the position's ring edge
    rel = np.divide(np.hypot(p[:, 0], p[:, 1]) - s[:, 0], depth, out=np.full(len(s), 0.5),
                    where=np.abs(depth) > 1e-12)  # fmt: skip
    u0 = np.clip(rel, 0.0, 1.0)
    U = np.stack([u0, u1, np.zeros_like(u0)], axis=-1)
    xy = encoding.decode(U.ravel()[None])[0, :, :2]
    lo, hi = encoding.band.limits(encoding.terrain(xy[:, 0], xy[:, 1]))
    span = np.where(hi > lo, hi - lo, 1.0)
    U[:, 2] = np.clip((p[:, 2] - lo) / span, 0.0, 1.0)
    return U.ravel()


def seeded_population(
    seed: np.ndarray, size: int, rng: np.random.Generator, jitter: float = JITTER
) -> np.ndarray:
    """``size`` vectors: ``seed`` itself and Gaussian jitter around it, a :data:`CENTRE` share
    around the corridor's centre line (every waypoint mid-slice, ``seed``'s altitudes) and an
    :data:`EXPLORE` share of uniform samples, all in the unit box."""
    centre = seed.reshape(-1, 3).copy()
    centre[:, :2] = 0.5
    X = np.clip(seed + rng.normal(0.0, jitter, (size, len(seed))), 0.0, 1.0)
    n_uniform, n_centre = int(EXPLORE * size), int(CENTRE * size)
    rows = slice(size - n_uniform - n_centre, size - n_uniform)
    X[rows] = np.clip(centre.ravel() + rng.normal(0.0, jitter, (n_centre, len(seed))), 0, 1)
    if n_uniform:
        X[size - n_uniform :] = rng.random((n_uniform, len(seed)))
    X[0] = seed
    return X


def warm_iterations(budget: int) -> int:
    """The warm start's iterations of a layer-2 ``budget``: a tenth, at least ``WARM_MIN``."""
    return max(min(WARM_MIN, budget), budget // WARM_FRACTION)


def lead_out(
    route: np.ndarray, prev: np.ndarray, limits: Limits, max_rounds: int = 8
) -> np.ndarray:
    """``route (N, 3)`` from the current position with waypoints inserted after it while the turn
    there, from the flown heading ``prev -> route[0]``, exceeds the yaw limit (Eq. 27): each
    waypoint lies on the heading turned by 0.9 of the limit toward the next waypoint, a third of the
    way to it, at the altitude of the straight segment; then the later turns are rounded
    (:func:`round_turns`, which keeps the first segment's heading) and the altitudes follow
    the terrain (:func:`follow_terrain`)."""
    route = np.asarray(route, dtype=float)
    heading_in = route[0, :2] - prev[:2]
    i = 0
    for _ in range(max_rounds):
        if i + 1 >= len(route) or np.hypot(*heading_in) < 1e-9:
            break
        out = route[i + 1, :2] - route[i, :2]
        a_in, a_out = np.arctan2(heading_in[1], heading_in[0]), np.arctan2(out[1], out[0])
        turn = np.angle(np.exp(1j * (a_out - a_in)))
        if abs(turn) <= limits.max_yaw_rad:
            break
        a = a_in + np.sign(turn) * 0.9 * limits.max_yaw_rad
        d = np.hypot(*out) / 3.0
        q_xy = route[i, :2] + d * np.array([np.cos(a), np.sin(a)])
        q = np.array([*q_xy, route[i, 2] + (route[i + 1, 2] - route[i, 2]) / 3.0])
        route = np.insert(route, i + 1, q, axis=0)
        heading_in = q_xy - route[i, :2]
        i += 1
    if i:
        route = round_turns(route, limits.max_yaw_rad)
    return follow_terrain(route, limits)


def warm_route(
    env: Environment,
    corridor_plan: CorridorPlan,
    remaining_old: np.ndarray,
    rng: np.random.Generator,
    iterations: int | None = None,
    prev: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, Any, RouteCost, Limits]:
    """Layer 2 from ``env.start`` as :func:`vastpath.pipeline.plan_route` builds it, with the
    population seeded around ``remaining_old``: ``(route, searched, result, cost, final)``.
    ``prev`` (the flown waypoint before the current position) puts the turn at the current
    position into the searched cost, and :func:`lead_out` fixes it after the repair."""
    settings, veh = env.scenario.planner.route, env.vehicle
    corridor: Corridor = corridor_plan.corridor
    encoding = CorridorEncoding.of(env, corridor)
    lo, hi = corridor.box(env.start)
    # the zones and the geofence too, as plan_route (they were left out before)
    limits = Limits.of(env, env.cylinders.near_box(lo, hi, margin_km=veh.safety_km))
    problem = RouteProblem(encoding, RouteCost.of(env.start, env.target, limits, settings))
    objective = problem
    if prev is not None:
        prefixed = dataclasses.replace(problem.cost, start=prev)

        def objective(X: np.ndarray) -> np.ndarray:
            routes = problem.routes(X)
            head = np.broadcast_to(prev, (len(routes), 1, 3))
            return prefixed(np.concatenate([head, routes], axis=1))

    n_iter = iterations or warm_iterations(settings.iterations)
    final = dataclasses.replace(limits, cylinders=env.cylinders)
    around = steer_clear(remaining_old, final)  # the old route bent around new obstacles
    init = seeded_population(seed_vector(encoding, around), settings.population, rng)
    result = minimize(objective, settings.method, bounds=problem.bounds,
                      pop_size=settings.population, max_iter=n_iter, rng=rng,
                      init=init)  # fmt: skip
    searched = problem.routes(result.x[None])[0]
    cost = dataclasses.replace(problem.cost, limits=final)

    def repaired(r: np.ndarray, pruned: bool = True) -> np.ndarray:
        r = repair_route(r, final, cost if pruned else None)
        return r if prev is None else lead_out(r, prev, final)

    def rank(r: np.ndarray) -> tuple[int, float]:
        """Violations from the current position on (its turn included), then F."""
        head = r if prev is None else np.vstack([prev[None], r])
        n = sum(v.segment >= (0 if prev is None else 1) for v in check_route(head, final))
        return n, float(cost.terms(r[None])["F"][0])

    route = repaired(searched)
    best = rank(route)
    if best[0] and len(around) <= MAX_BENT_NODES:  # not safe: the bent old route may be
        other = repaired(around, pruned=False)  # (no pruning: O(waypoints^2) costings)
        if rank(other) < best:
            route = other
    return route, searched, result, cost, final
