"""Terrain following: extra nodes where a straight segment would dip below the Eq. 28 band.

The optimiser places the decision waypoints inside the band, but a straight segment between two
of them can cut into a ridge. :func:`follow_terrain` inserts a node at the lowest-clearance
sample of every such segment, raised just inside the band, and repeats until no segment dips
below it. Inserted nodes lie on the segment's horizontal track, so they change no heading (yaw)
and only bend the altitude profile. Only climbs are inserted: raising a node never brings the
route closer to an obstacle's top, whereas lowering one (to fix flying above the band) could
take it into an obstacle, so stretches above the band are left to the exact checks to report.
"""

from __future__ import annotations

import numpy as np

from vastpath.layer2.constraints import Limits, band_excess_m
from vastpath.layer2.geometry import sample_segments

MARGIN_M = 50.0
"""How far inside the band an inserted node sits (capped at a quarter of the band there)."""


def follow_terrain(route: np.ndarray, limits: Limits, max_nodes: int = 2000) -> np.ndarray:
    """``route (N, 3)`` with terrain-following nodes inserted until no segment dips below the band.

    Stops after ``max_nodes`` insertions; the exact checks then report what is left.
    """
    route = np.asarray(route, dtype=float)
    inserted = 0
    while inserted < max_nodes:
        s = sample_segments(route[None], limits.step_km)
        below, _ = band_excess_m(s.points, limits.terrain, limits.band)
        excess = np.where((s.t > 0) & (s.t < 1), below, 0.0)  # the nodes sit in the band
        bad = np.flatnonzero(s.segment_mean(excess)[0] > 0)[: max_nodes - inserted]
        if len(bad) == 0:
            break
        first = np.cumsum(s.counts.ravel()) - s.counts.ravel()
        worst = s.points[[first[k] + np.argmax(excess[s.segment == k]) for k in bad]]
        lo, hi = limits.band.limits(limits.terrain(worst[:, 0], worst[:, 1]))
        margin = np.minimum(MARGIN_M, 0.25 * (hi - lo))
        worst[:, 2] = np.maximum(worst[:, 2], lo + margin)
        route = np.insert(route, bad + 1, worst, axis=0)
        inserted += len(bad)
    return route
