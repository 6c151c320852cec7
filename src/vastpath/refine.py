"""The refine stage after a planner: the route pulled taut, in plan and in profile, while every
exact check still holds.

A planner's route (layer 2's search, a direct baseline, the complete finder's grid path) bends
where its waypoints happen to lie, not only where the airspace asks it to. The stage has two
steps, then the exact checks decide:

1. **Ground track** (:func:`taut_track`): the track is cut into pieces of at most a spacing,
   and from each kept point the farthest later point that one straight 2D segment reaches
   clear of everything no altitude of the band can clear (:func:`ground_blockers`: cylinders
   whose top the Eq. 28 band cannot overfly, every polygon zone over its whole column, the
   geofence; each kept at its margin, Eq. 25, in closed form) is kept next, as long as the turn
   there stays within the Eq. 27 yaw limit; rounds repeat on the shorter track, the spacing
   halved, until it stops shortening; then its corners are spread over circular fillets of
   short chords where those stay clear (:func:`fillet_track`: the same turn, in steps of at
   most a quarter of the yaw limit).
2. **Profile** (:func:`taut_profile`): along that track the feasible altitudes form an envelope
   (the band, raised over the overflown cylinders it passes within S of,
   :func:`~vastpath.layer2.repair.altitude_envelope`, and over the polygon zones it passes
   within their margin of, :func:`overflown_prisms`), narrowed so that the Eq. 26 pitch limit
   can follow it; the shortest altitude profile inside it from the start's altitude to the
   target's (a taut string in the (distance, altitude) plane) gives the climbs and descents as
   waypoints on the track, which change no heading. :func:`~vastpath.layer2.repair.follow_terrain`
   then settles what the sampled envelope missed between samples.

:func:`refine_route` keeps the refined route only when the exact checks
(:func:`~vastpath.layer2.constraints.check_route`) find no more violations of any kind than on
the route it was given, it is not longer and its cost F (Eq. 20, the objective the search
minimised) is not higher, so the stage never makes a route worse (a vastpath
addition, not in the paper; ``planner.route.refine = false`` and ``--no-refine`` skip it).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from vastpath.env.obstacles import Cylinders
from vastpath.layer2.constraints import (
    Limits,
    check_route,
    count_kinds,
    geofence_excursion_km,
    obstacle_clearance_km,
    zone_clearance_km,
)
from vastpath.layer2.cost import RouteCost
from vastpath.layer2.geometry import DEGENERATE_KM, horizontal_lengths_km, route_length_km
from vastpath.layer2.repair import MARGIN_M, altitude_envelope, follow_terrain

PIECES = 120
"""Pieces the first round of :func:`taut_track` cuts the track into."""

ROUNDS = 8
"""Most rounds of :func:`taut_track`."""

SPREAD = 0.25
"""Largest turn at one point of a fillet (:func:`fillet_track`), as a share of the yaw limit."""

CUT_STEPS = 4.0
"""How far a fillet cuts back along each leg at most, in grid steps."""


@dataclasses.dataclass(frozen=True)
class GroundBlockers:
    """What a ground track must keep its margin from at every altitude of the band: cylinders
    (``top`` at infinity, ``bottom`` at minus infinity) and polygon zones over their whole
    column, plus the geofence (:func:`ground_blockers`)."""

    limits: Limits

    def clear(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """``(M,)`` bool: whether each 2D segment ``a -> b`` ``(M, 2+)`` keeps every margin."""
        lim = self.limits
        routes = np.zeros((len(a), 2, 3))
        routes[:, 0, :2], routes[:, 1, :2] = a[:, :2], b[:, :2]
        ok = np.ones(len(a), dtype=bool)
        cyl = lim.cylinders
        if len(cyl):
            margins = cyl.margins(lim.safety_km)
            d = obstacle_clearance_km(routes, cyl, within_km=float(margins.max()))
            ok &= (d >= margins).all(axis=1)
        if lim.prisms is not None and len(lim.prisms):
            ok &= (zone_clearance_km(routes, lim.prisms) >= lim.prisms.margins(lim.safety_km)).all(
                axis=1
            )
        return ok & (geofence_excursion_km(routes, lim.geofence) == 0)


def overflown(limits: Limits) -> np.ndarray:
    """``(m,)`` bool: the cylinders the band can overfly: a top (plus the repair's margin) below
    the band's top at the axis and on a ring of 16 points at radius + margin, no floor."""
    cyl = limits.cylinders
    if len(cyl) == 0:
        return np.zeros(0, dtype=bool)
    margins = cyl.margins(limits.safety_km)
    angle = np.linspace(0.0, 2 * np.pi, 16, endpoint=False)
    reach = (cyl.radius_km + margins)[:, None]
    xs = np.concatenate([cyl.xy_km[:, :1], cyl.xy_km[:, :1] + reach * np.cos(angle)], axis=1)
    ys = np.concatenate([cyl.xy_km[:, 1:], cyl.xy_km[:, 1:] + reach * np.sin(angle)], axis=1)
    _, hi = limits.band.limits(limits.terrain(xs.ravel(), ys.ravel()))
    lowest_top = hi.reshape(xs.shape).min(axis=1)
    return (cyl.top_m + MARGIN_M < lowest_top) & (cyl.bottom_m == -np.inf)


def overflown_prisms(limits: Limits) -> np.ndarray:
    """``(k,)`` bool: the polygon zones the band can overfly: a ceiling (plus the repair's
    margin) below the band's top on a 9 x 9 lattice over the zone's box grown by its margin,
    no floor."""
    prisms = limits.prisms
    if prisms is None or len(prisms) == 0:
        return np.zeros(0, dtype=bool)
    margins = prisms.margins(limits.safety_km)
    out = np.zeros(len(prisms), dtype=bool)
    u = np.linspace(0.0, 1.0, 9)
    for k in range(len(prisms)):
        edges = prisms.edges[prisms.owner == k]
        lo, hi = edges.min(axis=(0, 1)) - margins[k], edges.max(axis=(0, 1)) + margins[k]
        gx, gy = np.meshgrid(lo[0] + u * (hi[0] - lo[0]), lo[1] + u * (hi[1] - lo[1]))
        _, top = limits.band.limits(limits.terrain(gx.ravel(), gy.ravel()))
        out[k] = prisms.top_m[k] + MARGIN_M < top.min() and prisms.bottom_m[k] == -np.inf
    return out


def ground_blockers(limits: Limits, over: np.ndarray) -> GroundBlockers:
    """What no altitude of the band clears: the cylinders not ``over`` (:func:`overflown`) and
    every polygon zone, all as full columns, and the geofence."""
    keep = limits.cylinders.select(~over)
    columns = Cylinders(keep.xy_km, keep.radius_km, np.full(len(keep), np.inf), keep.cause,
                        None, keep.margin_km, keep.name)  # fmt: skip
    prisms = limits.prisms
    if prisms is not None and len(prisms):
        # the overflown zones lose their ceiling: the track may cross them, the profile climbs
        top = np.where(overflown_prisms(limits), -np.inf, np.inf)
        prisms = dataclasses.replace(prisms, bottom_m=np.full(len(prisms), -np.inf), top_m=top)
    return GroundBlockers(dataclasses.replace(limits, cylinders=columns, prisms=prisms))


def _turn(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Yaw turn (rad) at ``b`` from ``a -> b`` to ``b -> c`` (points ``(..., 2+)``, broadcast);
    0 where a segment has no horizontal extent."""
    u = b[..., :2] - a[..., :2]
    v = c[..., :2] - b[..., :2]
    nu, nv = np.hypot(u[..., 0], u[..., 1]), np.hypot(v[..., 0], v[..., 1])
    ok = (nu > DEGENERATE_KM) & (nv > DEGENERATE_KM)
    dot = u[..., 0] * v[..., 0] + u[..., 1] * v[..., 1]
    cos = np.divide(dot, nu * nv, out=np.ones(dot.shape), where=ok)
    return np.arccos(np.clip(cos, -1.0, 1.0))


def densify(route: np.ndarray, spacing_km: float) -> np.ndarray:
    """``route (N, D)`` with points inserted on each segment (linearly, as flown) so that no
    piece is longer than ``spacing_km`` horizontally."""
    length = np.hypot(*np.diff(route[:, :2], axis=0).T)
    pieces = np.maximum(np.ceil(length / spacing_km).astype(np.int64), 1)
    seg = np.repeat(np.arange(len(length)), pieces)
    first = np.cumsum(pieces) - pieces
    t = (np.arange(len(seg)) - first[seg]) / pieces[seg]
    points = route[seg] + t[:, None] * (route[seg + 1] - route[seg])
    return np.vstack([points, route[-1:]])


def pull_taut(track: np.ndarray, blockers: GroundBlockers, max_yaw_rad: float,
              prev: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """One greedy pass over the points of ``track (N, 2)``: from each kept point, the farthest
    later point joined by a clear segment (:meth:`GroundBlockers.clear`) with turns within
    ``max_yaw_rad`` at the kept point and at the later point onto the track's next segment (so
    the pass can go on; at the first point from ``prev``, the heading flown into it, when
    given); the next point when none is (the track as it was)."""
    kept = [0]
    i = 0
    last = len(track) - 1
    while i < last:
        later = np.arange(i + 1, len(track))
        ok = blockers.clear(np.broadcast_to(track[i], (len(later), 2)), track[later])
        before = track[kept[-2]] if len(kept) > 1 else prev
        if before is not None:
            ok &= _turn(before, track[i], track[later]) <= max_yaw_rad
        onward = np.minimum(later + 1, last)
        ok &= (later == last) | (_turn(track[i], track[later], track[onward]) <= max_yaw_rad)
        ok[0] = True  # the segment the track already has
        i = int(later[np.flatnonzero(ok)[-1]])
        kept.append(i)
    return track[kept]


def _length_2d(track: np.ndarray) -> float:
    return float(np.hypot(*np.diff(track, axis=0).T).sum())


def taut_track(track: np.ndarray, blockers: GroundBlockers, max_yaw_rad: float,
               min_spacing_km: float, prev: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """``track (N, 2)`` pulled taut by rounds of :func:`densify` and :func:`pull_taut` (``prev``:
    the point flown before the track's first), the first into :data:`PIECES` pieces, each next
    one twice as fine (down to ``min_spacing_km``), until a round shortens it by less than a
    metre or after :data:`ROUNDS`."""
    length = _length_2d(track)
    spacing = max(length / PIECES, min_spacing_km)
    for _ in range(ROUNDS):
        pulled = pull_taut(densify(track, spacing), blockers, max_yaw_rad, prev)
        new_length = _length_2d(pulled)
        if new_length > length - 1e-3:
            break
        track, length = pulled, new_length
        spacing = max(0.5 * spacing, min_spacing_km)
    return track


def fillet_track(track: np.ndarray, blockers: GroundBlockers, spread_rad: float,
                 cut_km: float) -> np.ndarray:  # fmt: skip
    """``track (N, 2)`` with every corner that turns by more than ``spread_rad`` replaced by
    points on a circular arc tangent to its two legs, ``k = ceil(turn / spread_rad)`` chords
    (so no point turns by more than ``turn / k``; the corner's whole turn is kept), cut back
    ``cut_km`` along each leg (at most 0.45 of it), halved up to four times until every chord
    is clear (:meth:`GroundBlockers.clear`); a corner with no clear fillet stays."""
    out = [track[0]]
    for i in range(1, len(track) - 1):
        a, b, c = track[i - 1], track[i], track[i + 1]
        la, lc = float(np.hypot(*(b - a))), float(np.hypot(*(c - b)))
        turn = float(_turn(a, b, c))
        if turn <= spread_rad or la <= DEGENERATE_KM or lc <= DEGENERATE_KM:
            out.append(b)
            continue
        u, v = (b - a) / la, (c - b) / lc
        side = np.sign(u[0] * v[1] - u[1] * v[0])
        k = int(np.ceil(turn / spread_rad))
        d = min(cut_km, 0.45 * la, 0.45 * lc)
        arc = None
        for _ in range(5):
            r = d / np.tan(0.5 * turn)
            centre = b - d * u + side * r * np.array([-u[1], u[0]])
            start = np.arctan2(*(b - d * u - centre)[::-1])
            angles = start + side * turn * np.arange(k + 1) / k
            points = centre + r * np.column_stack([np.cos(angles), np.sin(angles)])
            if blockers.clear(points[:-1], points[1:]).all():
                arc = points
                break
            d *= 0.5
        out.extend([b] if arc is None else arc)
    out.append(track[-1])
    return np.asarray(out)


def _bends(s: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> list[tuple[int, float]]:
    """The taut string from ``(s[0], lo[0])`` to ``(s[-1], lo[-1])`` (``lo == hi`` at both
    ends) inside ``lo <= z <= hi``: its vertices as (sample index, altitude). From each vertex
    the feasible slopes to the samples ahead narrow (running max of the lower bound's slopes,
    running min of the upper's); where they cross, the string bends at the sample that set
    the bound that was crossed."""
    bends = [(0, float(lo[0]))]
    a, za = 0, float(lo[0])
    last = len(s) - 1
    while a < last:
        ds = s[a + 1 :] - s[a]
        low = np.maximum.accumulate((lo[a + 1 :] - za) / ds)
        up = np.minimum.accumulate((hi[a + 1 :] - za) / ds)
        crossed = np.flatnonzero(low > up)
        if len(crossed) == 0:
            bends.append((last, float(lo[last])))
            break
        j = int(crossed[0])  # offset of the first sample the string cannot reach straight
        if j > 0 and up[j] < up[j - 1]:  # an upper bound came down: bend over the lower one
            k = int(np.argmax((lo[a + 1 : a + 1 + j] - za) / ds[:j]))
            a, za = a + 1 + k, float(lo[a + 1 + k])
        else:  # a lower bound came up: bend under the upper one
            k = int(np.argmin((hi[a + 1 : a + 1 + max(j, 1)] - za) / ds[: max(j, 1)]))
            a, za = a + 1 + k, float(hi[a + 1 + k])
        bends.append((a, za))
    return bends


def taut_profile(track: np.ndarray, z0: float, z1: float, limits: Limits) -> np.ndarray | None:
    """The route ``(M, 3)`` along ``track (N, 2)`` from altitude ``z0`` to ``z1`` whose profile
    is the shortest inside the altitude envelope sampled every half ``step_km`` (kept
    :data:`~vastpath.layer2.repair.MARGIN_M` inside it, or a quarter of its width), narrowed so
    that no slope beyond the Eq. 26 pitch limit is needed; None where the envelope is empty."""
    dense = densify(track, 0.5 * limits.step_km)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(dense, axis=0).T))])
    lo, hi = altitude_envelope(np.column_stack([dense, np.zeros(len(dense))]), limits)
    prisms = limits.prisms
    if prisms is not None and len(prisms):  # over the polygon zones it passes within margin of
        flat = dataclasses.replace(prisms, bottom_m=np.full(len(prisms), -np.inf),
                                   top_m=np.full(len(prisms), np.inf))  # fmt: skip
        ends = np.column_stack([dense, np.zeros(len(dense))])
        near = flat.clearance_km(ends, ends) < prisms.margins(limits.safety_km) + limits.step_km
        over = np.where(near, prisms.top_m + MARGIN_M, -np.inf).max(axis=1)
        lo = np.maximum(lo, over)
    margin = np.minimum(MARGIN_M, 0.25 * np.maximum(hi - lo, 0.0))
    lo, hi = lo + margin, hi - margin
    lo[0] = hi[0] = z0
    lo[-1] = hi[-1] = z1
    slope = np.tan(limits.max_pitch_rad) * 1e3 * 0.999  # m per km
    # the pitch-feasible envelope, exactly: lo(s) >= lo(s') - slope |s - s'| for every s'
    # (running maxima of lo +- slope s, forward and backward), hi the same way from above
    rev = np.s_[::-1]
    lo = np.maximum(np.maximum.accumulate(lo + slope * s) - slope * s,
                    np.maximum.accumulate((lo - slope * s)[rev])[rev] + slope * s)
    hi = np.minimum(np.minimum.accumulate(hi - slope * s) + slope * s,
                    np.minimum.accumulate((hi + slope * s)[rev])[rev] - slope * s)
    if np.any(lo > hi + 1e-9):
        return None
    bends = _bends(s, lo, np.maximum(hi, lo))
    at = np.array([k for k, _ in bends])
    z = np.array([v for _, v in bends])
    corner_s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(track, axis=0).T))])
    keep_s = np.union1d(s[at], corner_s)
    # the corners' distances are summed over fewer pieces than the samples': one point where
    # the two agree but for rounding (else a leg of no length, as at the target)
    keep_s = keep_s[np.concatenate([[True], np.diff(keep_s) > DEGENERATE_KM])]
    xy = np.column_stack([np.interp(keep_s, s, dense[:, 0]), np.interp(keep_s, s, dense[:, 1])])
    return np.column_stack([xy, np.interp(keep_s, s[at], z)])


def _worse(a: list, b: list) -> bool:
    """Whether violations ``a`` are worse than ``b``: more of some kind, or more in all."""
    ca, cb = count_kinds(a), count_kinds(b)
    return any(ca[k] > cb[k] for k in ca) or len(a) > len(b)


def refine_route(route: np.ndarray, limits: Limits, cost: RouteCost | None = None,
                 prev: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """The refine stage on ``route (N, 3)`` against ``limits`` (every constraint): the taut
    track (:func:`taut_track`), its taut profile (:func:`taut_profile`) settled by
    :func:`~vastpath.layer2.repair.follow_terrain`; kept when the exact checks find no more
    violations of any kind than on ``route`` (with ``prev``, the point flown before it, in
    front: the turn at the route's start counts), it is not longer and, given the objective
    ``cost``, its F is not higher; else ``route``."""
    route = np.asarray(route, dtype=float)
    if len(route) < 2 or horizontal_lengths_km(route[None]).sum() <= DEGENERATE_KM:
        return route
    over = overflown(limits)
    blockers = ground_blockers(limits, over)
    prev = None if prev is None else np.asarray(prev, dtype=float)
    head = None if prev is None else prev[:2]
    track = taut_track(route[:, :2], blockers, limits.max_yaw_rad, limits.step_km, head)
    track = fillet_track(track, blockers, SPREAD * limits.max_yaw_rad, CUT_STEPS * limits.step_km)
    overflight = dataclasses.replace(limits, cylinders=limits.cylinders.select(over))
    refined = taut_profile(track, float(route[0, 2]), float(route[-1, 2]), overflight)
    if refined is None:
        return route
    refined = follow_terrain(refined, limits)
    if route_length_km(refined[None])[0] > route_length_km(route[None])[0]:
        return route
    if cost is not None and cost(refined[None])[0] > cost(route[None])[0]:
        return route
    def checked(r: np.ndarray) -> list:
        return check_route(r if prev is None else np.vstack([prev[None], r]), limits)

    return route if _worse(checked(refined), checked(route)) else refined
