"""Route repair after the search: altitude-envelope waypoints and corner cuts.

The optimiser places the decision waypoints inside the Eq. 28 band, but a straight segment
between two of them can cut into a ridge, clip a terrain obstacle below its top, or stay high
over the valley behind a ridge. Along the ground track the feasible altitudes form an envelope:
at least the band's floor and, within S (plus one sample step) of a terrain cylinder, above its
top (Eq. 25's clearance is infinite there) or, where the band's top does not reach that high,
above the tops of the cylinders the point is (within a step) inside; at most the band's top.
The band and the obstacles are hard limits, the clearance S is scored (Eq. 25).

:func:`follow_terrain` inserts a waypoint at the sample that leaves the envelope the most, moved
just inside it, and repeats until no segment leaves it. Inserted waypoints lie on the segment's
ground track, so they change no heading (yaw) and only bend the altitude profile. Where the
envelope is empty (a weather cylinder, whose top is infinite, or an obstacle higher than the
band allows) nothing can be done by altitude, and the exact checks report it.

:func:`steer_clear` bends a segment that passes closer than S to an obstacle out around it;
:func:`steer_inside` bends a segment that leaves the geofence back inside it;
:func:`steer_covered` bends a segment over ground outside the data back over covered cells;
:func:`round_turns` cuts corners sharper than the Eq. 27 yaw limit; :func:`prune_waypoints`
drops waypoints while the cost F falls (shortcutting); :func:`repair_route` tries the
combinations and keeps the one the exact checks, then F, find best.
"""

from __future__ import annotations

import numpy as np

from vastpath.env.obstacles import segment_clearance_km
from vastpath.layer2.band import band_profile
from vastpath.layer2.constraints import Limits, check_route, count_kinds
from vastpath.layer2.cost import RouteCost
from vastpath.layer2.geometry import (
    DEGENERATE_KM,
    horizontal_lengths_km,
    sample_segments,
    yaw_angles,
)

MARGIN_M = 50.0
"""How far inside the envelope an inserted waypoint sits (capped at a quarter of its width)."""

CLEAR_MARGIN = 0.02
"""How far beyond ``radius + S`` (as a fraction of it) :func:`steer_clear` places a waypoint."""

CUT_KM = 2.0
"""How far back along each segment :func:`round_turns` cuts a sharp corner (at most a quarter
of the shorter segment)."""


def altitude_envelope(points: np.ndarray, limits: Limits) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest feasible altitude (m) over points ``(P, 3)``: the Eq. 28 band, raised
    above the top of every cylinder within ``S + step_km``; where that leaves nothing of the
    band, above the tops within ``step_km`` only (closer than S, but not inside); empty
    (lo > hi) where even that does not fit."""
    lo, hi = limits.band.limits(limits.terrain(points[:, 0], points[:, 1]))
    cyl = limits.cylinders
    if len(cyl):
        d = np.hypot(points[:, None, 0] - cyl.xy_km[:, 0], points[:, None, 1] - cyl.xy_km[:, 1])
        d -= cyl.radius_km + limits.step_km
        safe = np.where(d < limits.safety_km, cyl.top_m, -np.inf).max(axis=1) + MARGIN_M
        outside = np.where(d < 0.0, cyl.top_m, -np.inf).max(axis=1) + MARGIN_M
        lo = np.maximum(lo, np.where(safe <= hi, safe, outside))
    return lo, hi


def _envelope_candidates(route: np.ndarray, limits: Limits) -> tuple[np.ndarray, ...]:
    """Points ``(P, 3)`` where a segment may leave the envelope, with their segment and ``t``:
    samples every ``step_km`` (for the cylinder tops) and the exact worst point of every
    terrain piece that leaves the band (:func:`band_profile`)."""
    s = sample_segments(route[None], limits.step_km)
    prof = band_profile(route[None], limits.terrain, limits.band)
    bad = prof.excess_m > 0
    seg = prof.pieces.segment[bad]
    t = np.where(prof.below_m >= prof.above_m, prof.t_below, prof.t_above)[bad]
    worst = route[seg] + t[:, None] * (route[seg + 1] - route[seg])
    return (np.concatenate([s.points, worst]), np.concatenate([s.segment, seg]),
            np.concatenate([s.t, t]))  # fmt: skip


def follow_terrain(route: np.ndarray, limits: Limits, max_nodes: int = 2000) -> np.ndarray:
    """``route (N, 3)`` with waypoints inserted until no segment leaves the altitude envelope where
    the envelope is not empty. Stops after ``max_nodes`` insertions; the exact checks report
    what is left."""
    route = np.asarray(route, dtype=float)
    inserted = 0
    while inserted < max_nodes:
        points, segment, t = _envelope_candidates(route, limits)
        lo, hi = altitude_envelope(points, limits)
        alt = points[:, 2]
        inner = (t > 0) & (t < 1) & (lo <= hi)  # waypoints stay; empty envelope cannot be fixed
        excess = np.where(inner, np.maximum(np.maximum(lo - alt, alt - hi), 0.0), 0.0)
        order = np.lexsort((-excess, segment))  # per segment, the largest excess first
        segs, first = np.unique(segment[order], return_index=True)
        worst_i = order[first]
        keep = excess[worst_i] > 0
        bad, worst_i = segs[keep][: max_nodes - inserted], worst_i[keep][: max_nodes - inserted]
        if len(bad) == 0:
            break
        worst = points[worst_i]
        margin = np.minimum(MARGIN_M, 0.25 * (hi[worst_i] - lo[worst_i]))
        worst[:, 2] = np.clip(worst[:, 2], lo[worst_i] + margin, hi[worst_i] - margin)
        route = np.insert(route, bad + 1, worst, axis=0)
        inserted += len(bad)
    return route


def drop_stacked(route: np.ndarray) -> np.ndarray:
    """``route (N, 3)`` without inner waypoints stacked on the waypoint before them (no horizontal
    extent between them); a waypoint stacked on the target gives way to the target."""
    route = np.asarray(route, dtype=float)
    flat = horizontal_lengths_km(route[None])[0] <= DEGENERATE_KM
    keep = np.concatenate([[True], ~flat])
    if flat[-1] and len(route) > 2:  # the target stays; the waypoint stacked before it goes
        keep[-2], keep[-1] = False, True
    keep[0] = True
    return route[keep]


def steer_clear(route: np.ndarray, limits: Limits, max_rounds: int = 12) -> np.ndarray:
    """``route (N, 3)`` with a waypoint inserted beside every segment that passes closer than S to
    a cylinder it does not overfly (the closest cylinder of each such segment), at the point
    of closest approach pushed out radially to ``radius + S`` (plus ``CLEAR_MARGIN``), until no
    segment passes that close or after ``max_rounds`` (waypoints around a cylinder then trace its
    grown circle). The inserted waypoint keeps the segment's altitude there."""
    route = np.asarray(route, dtype=float)
    cyl = limits.cylinders
    if len(cyl) == 0:
        return route
    for _ in range(max_rounds):
        d = segment_clearance_km(route[:-1], route[1:], cyl)  # (N - 1, m)
        margins = cyl.margins(limits.safety_km)
        seg = np.flatnonzero((d < margins).any(axis=1))
        if len(seg) == 0:
            break
        k = np.argmin(d[seg] - margins, axis=1)  # the cylinder passed the most too close
        a, b = route[seg], route[seg + 1]
        axis = cyl.xy_km[k]
        u = b[:, :2] - a[:, :2]
        uu = np.einsum("ij,ij->i", u, u)
        t = np.clip(np.einsum("ij,ij->i", axis - a[:, :2], u) / np.maximum(uu, 1e-24), 0, 1)
        foot = a + t[:, None] * (b - a)
        out = foot[:, :2] - axis
        norm = np.hypot(out[:, 0], out[:, 1])
        side = np.stack([-u[:, 1], u[:, 0]], axis=-1)  # through the axis: step aside
        out = np.where((norm > 1e-9)[:, None], out, side)
        out /= np.hypot(out[:, 0], out[:, 1])[:, None]
        reach = (cyl.radius_km[k] + margins[k]) * (1 + CLEAR_MARGIN)
        waypoint = np.column_stack([axis + reach[:, None] * out, foot[:, 2]])
        route = np.insert(route, seg + 1, waypoint, axis=0)
    return route


def steer_inside(route: np.ndarray, limits: Limits, max_rounds: int = 8) -> np.ndarray:
    """``route (N, 3)`` back inside the geofence: every inner waypoint outside it moved to the
    nearest point of its boundary, half a cell inside; then a waypoint inserted on every segment
    that still leaves the fence, from the middle of its longest stretch outside, pulled inside
    the same way; repeated until no segment leaves or after ``max_rounds``. Waypoints keep the
    altitude they had (or the segment's there): :func:`follow_terrain` then fixes the band."""
    route = np.array(route, dtype=float)
    fence = limits.geofence
    if fence is None:
        return route
    step = 0.5 * limits.step_km
    for i in np.flatnonzero(~fence.contains(route[1:-1, :2])) + 1:
        p = fence.pulled_inside(route[i, :2], step)
        if p is not None:
            route[i, :2] = p
    for _ in range(max_rounds):
        inserted = []
        for i in np.flatnonzero(fence.excursion_km(route[:-1], route[1:]) > 0):
            t, m = fence.deepest_outside(route[i, :2], route[i + 1, :2])
            p = fence.pulled_inside(m, step)
            if p is not None:
                inserted.append((i + 1, [*p, route[i, 2] + t * (route[i + 1, 2] - route[i, 2])]))
        if not inserted:
            break
        at, waypoints = zip(*inserted, strict=True)
        route = np.insert(route, list(at), waypoints, axis=0)
    return route


def steer_covered(route: np.ndarray, limits: Limits, max_rounds: int = 8) -> np.ndarray:
    """``route (N, 3)`` back over covered ground: every inner waypoint outside the keep-in
    region moved into it (:meth:`KeepIn.project`, a cell inside its edge); then a waypoint
    inserted on every segment still over uncovered cells, at the middle of the stretch that
    touches them, projected the same way; repeated until every segment is covered or after
    ``max_rounds``. Waypoints keep their altitude (or the segment's there)."""
    route = np.array(route, dtype=float)
    coverage, keep_in = limits.coverage, limits.keep_in
    if coverage is None or keep_in is None:
        return route
    route[1:-1, :2] = keep_in.project(route[1:-1, :2])
    for _ in range(max_rounds):
        _, first, last = coverage.uncovered(route[:-1], route[1:])
        seg = np.flatnonzero(first <= last)
        if len(seg) == 0:
            break
        t = 0.5 * (first[seg] + last[seg])
        mid = route[seg] + t[:, None] * (route[seg + 1] - route[seg])
        moved = keep_in.project(mid[:, :2])
        fresh = np.hypot(*(moved - mid[:, :2]).T) > 0  # a point already kept cannot help
        if not fresh.any():
            break
        mid[:, :2] = moved
        route = np.insert(route, seg[fresh] + 1, mid[fresh], axis=0)
    return route


def round_turns(route: np.ndarray, max_yaw_rad: float, max_rounds: int = 8) -> np.ndarray:
    """``route (N, 3)`` with every inner waypoint that turns by more than ``max_yaw_rad`` (Eq. 27)
    replaced by two waypoints on its two segments, ``CUT_KM`` from it (a symmetric chamfer halves
    the turn), repeated until no waypoint turns too sharply or after ``max_rounds``."""
    route = drop_stacked(route)
    for _ in range(max_rounds):
        yaw = yaw_angles(route[None])[0]
        sharp = np.flatnonzero(yaw > max_yaw_rad) + 1  # waypoint indices
        if len(sharp) == 0:
            break
        length = horizontal_lengths_km(route[None])[0]
        cut = np.minimum(CUT_KM, 0.25 * np.minimum(length[sharp - 1], length[sharp]))
        waypoint = route[sharp]
        before = waypoint + (cut / length[sharp - 1])[:, None] * (route[sharp - 1] - waypoint)
        after = waypoint + (cut / length[sharp])[:, None] * (route[sharp + 1] - waypoint)
        counts = np.ones(len(route), dtype=np.int64)
        counts[sharp] = 2
        first = np.cumsum(counts) - counts
        route = np.repeat(route, counts, axis=0)
        route[first[sharp]], route[first[sharp] + 1] = before, after
        route = drop_stacked(route)  # a reversal's two cuts coincide
    return route


def prune_waypoints(route: np.ndarray, cost: RouteCost) -> np.ndarray:
    """Greedy shortcutting: drop the inner waypoint whose removal lowers the cost F (Eq. 20 with
    penalties) the most, as long as F falls. Each round costs every single-waypoint removal as one
    population."""
    route = np.asarray(route, dtype=float)
    f = cost.terms(route[None])["F"][0]
    while len(route) > 2:
        inner = np.arange(1, len(route) - 1)
        keep = np.arange(len(route))[None, :] != inner[:, None]
        candidates = np.broadcast_to(route, (len(inner), *route.shape))[keep].reshape(
            len(inner), len(route) - 1, 3
        )
        fc = cost.terms(candidates)["F"]
        k = int(np.argmin(fc))
        if not fc[k] < f:
            break
        route, f = candidates[k], fc[k]
    return route


def _severity(route: np.ndarray, limits: Limits) -> tuple[int, int, int, int]:
    n = count_kinds(check_route(route, limits))
    hard = n["penetration"] + n["band"] + n["geofence"] + n["coverage"]
    return hard, n["clearance"], n["yaw"], n["pitch"]


def repair_route(route: np.ndarray, limits: Limits, cost: RouteCost | None = None) -> np.ndarray:
    """The best repair of ``route`` (stacked waypoints dropped first, :func:`drop_stacked`):
    starting from the route as searched and, given ``cost``,
    from its :func:`prune_waypoints` shortcut, each with and without :func:`round_turns`, then
    :func:`follow_terrain`, and each of these once more after :func:`steer_clear` (and, with a
    geofence, each once more after :func:`steer_inside`; with uncovered ground, each once more
    after :func:`steer_covered`); ranked by the exact checks (penetrations + band violations +
    geofence exits + coverage records, then clearance, yaw, pitch records), then
    by F; ties keep the earlier (less changed) route."""
    route = drop_stacked(route)
    starts = [route] if cost is None else [route, prune_waypoints(route, cost)]
    variants: list[np.ndarray] = []
    for r in (r for start in starts for r in (start, round_turns(start, limits.max_yaw_rad))):
        if not any(np.array_equal(r, v) for v in variants):  # an unchanged variant: once
            variants.append(r)
    candidates = [follow_terrain(r, limits) for r in variants]
    candidates += [follow_terrain(steer_clear(r, limits), limits) for r in candidates]
    if limits.geofence is not None:
        candidates += [follow_terrain(steer_inside(r, limits), limits) for r in candidates]
    if limits.coverage is not None:
        candidates += [follow_terrain(steer_covered(r, limits), limits) for r in candidates]

    def rank(r: np.ndarray) -> tuple[tuple[int, int, int, int], float]:
        f = 0.0 if cost is None else float(cost.terms(r[None])["F"][0])
        return _severity(r, limits), f

    return min(candidates, key=rank)
