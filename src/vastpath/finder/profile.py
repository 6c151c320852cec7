"""A 3D route along a 2D path: turns cut within the yaw limit, altitudes inside the band.

:func:`rounded_path` cuts every turn sharper than the Eq. 27 limit with
:func:`~vastpath.layer2.repair.round_turns`, after splitting the segments next to it so that
the cuts stay within ``cut_km`` of the corner (the search leaves that much room, see
:mod:`vastpath.finder.raster`). :func:`lift_route` puts the waypoints just above the floor of
the altitude envelope (the band raised over overflown cylinders,
:func:`~vastpath.layer2.repair.altitude_envelope`), follows the terrain between them
(:func:`~vastpath.layer2.repair.follow_terrain`), and raises waypoints so that no segment
climbs or descends steeper than the Eq. 26 limit where the band's top and the fixed ends allow
(a few rounds of raising and following again; the round that pitches least is kept).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from vastpath.layer2.constraints import Limits, pitch_excess
from vastpath.layer2.geometry import pitch_angles, yaw_angles
from vastpath.layer2.repair import MARGIN_M, altitude_envelope, follow_terrain, round_turns
from vastpath.refine import overflown

PITCH_SAFETY = 0.999
"""Fraction of the pitch limit the raised profile uses (rounding stays inside the limit)."""


def rounded_path(path_km: np.ndarray, max_yaw_rad: float, cut_km: float) -> np.ndarray:
    """``path_km (K, 2)`` with every sharp turn cut (Eq. 27) within ``cut_km`` of its corner."""
    path = np.asarray(path_km, dtype=float)
    flat = np.column_stack([path, np.zeros(len(path))])
    sharp = np.zeros(len(path), dtype=bool)
    sharp[1:-1] = yaw_angles(flat[None])[0] > max_yaw_rad
    if not sharp.any():
        return path
    seg = path[1:] - path[:-1]
    reach = 4 * cut_km / np.maximum(np.hypot(seg[:, 0], seg[:, 1]), 1e-12)
    # round_turns cuts a quarter of the shorter segment: split 4 cuts from the corner, or in
    # the middle of a short segment (a split stacked on another is dropped by round_turns)
    t_start = np.where(sharp[:-1], np.minimum(reach, 0.5), np.nan)
    t_end = np.where(sharp[1:], np.maximum(1 - reach, 0.5), np.nan)
    keys = np.concatenate([np.arange(len(seg)) + t_start, np.arange(len(seg)) + t_end])
    keys = keys[~np.isnan(keys)]
    k = np.floor(keys).astype(np.int64)
    added = path[k] + (keys - k)[:, None] * seg[k]
    order = np.argsort(np.concatenate([np.arange(len(path), dtype=float), keys]), kind="stable")
    dense = np.concatenate([path, added])[order]
    flat = np.column_stack([dense, np.zeros(len(dense))])
    return round_turns(flat, max_yaw_rad)[:, :2]


def limit_pitch(route: np.ndarray, limits: Limits) -> np.ndarray:
    """``route (N, 3)`` with inner waypoints raised to the lowest profile that climbs and
    descends within the Eq. 26 limit (the upper envelope of cones of that slope, by two running
    maxima), capped at the band's top over each waypoint, and lowered (not below the altitude
    envelope's floor) to what the fixed ends can reach at that slope; the ends stay."""
    route = np.array(route, dtype=float)
    step = np.hypot(*np.diff(route[:, :2], axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(step)])
    slope = np.tan(limits.max_pitch_rad) * 1e3 * PITCH_SAFETY  # m per km
    z = route[:, 2]
    ahead = np.maximum.accumulate(z + slope * s) - slope * s
    behind = (np.maximum.accumulate((z - slope * s)[::-1]) + slope * s[::-1])[::-1]
    lo, hi = altitude_envelope(route, limits)
    lifted = np.maximum(z, np.minimum(np.maximum(ahead, behind), hi))
    reach = np.minimum(z[0] + slope * s, z[-1] + slope * (s[-1] - s))
    route[1:-1, 2] = np.maximum(np.minimum(lifted, reach), lo)[1:-1]
    return route


def lift_route(path_km: np.ndarray, start: np.ndarray, target: np.ndarray,
               limits: Limits, rounds: int = 3) -> np.ndarray:  # fmt: skip
    """The 3D route ``(N, 3)`` from ``start`` to ``target`` (3D, fixed) along ``path_km (K, 2)``
    (see the module docstring)."""
    # the columns no altitude clears are the raster's to keep off; the envelope sees the rest
    limits = dataclasses.replace(limits, cylinders=limits.cylinders.select(overflown(limits)))
    points = np.column_stack([path_km, np.zeros(len(path_km))])
    lo, hi = altitude_envelope(points, limits)
    points[:, 2] = np.maximum(np.minimum(lo + MARGIN_M, hi), lo)
    points[0], points[-1] = start, target
    route = follow_terrain(points, limits)
    best = route
    for _ in range(rounds):
        lifted = follow_terrain(limit_pitch(route, limits), limits)
        if np.array_equal(lifted, route):
            break
        route = lifted
        if _steepness(route, limits) < _steepness(best, limits):
            best = route
    return best


def _steepness(route: np.ndarray, limits: Limits) -> float:
    """Eq. 26's violation of one route (rad, summed over its segments)."""
    return float(pitch_excess(pitch_angles(route[None]), limits.max_pitch_rad)[0])
