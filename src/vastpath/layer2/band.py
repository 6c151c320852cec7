"""Eq. 28 in closed form: the altitude band along every segment of a route batch, exactly.

The terrain along a segment is a quadratic on each grid piece (:meth:`TerrainGrid.pieces`), so
the largest excess over the band on a piece lies at finitely many candidate points. The repair
and the exact report read one :class:`BandProfile`; the cost's band term is the compiled
:func:`vastpath.layer2.kernels.band_violation`, which takes the same steps.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from vastpath.env.terrain import Pieces, TerrainGrid
from vastpath.vehicle import AltitudeBand


@dataclass(frozen=True)
class BandProfile:
    """Eq. 28 along every segment of a route batch ``(n, N, 3)``, exactly: per terrain piece
    (:meth:`TerrainGrid.pieces`, flat segment index ``route * (N - 1) + segment``) the largest
    metres below and above the band, and where along the segment (``t`` in [0, 1]) they occur."""

    pieces: Pieces
    below_m: np.ndarray
    above_m: np.ndarray
    t_below: np.ndarray
    t_above: np.ndarray
    segment_km: np.ndarray
    shape: tuple[int, int]

    @property
    def excess_m(self) -> np.ndarray:
        return self.below_m + self.above_m

    def route_of_piece(self) -> np.ndarray:
        return self.pieces.segment // self.shape[1]

    def segment_max(self) -> tuple[np.ndarray, np.ndarray]:
        """Largest metres below and above the band on every segment, each ``(n, N - 1)``."""
        out = []
        for values in (self.below_m, self.above_m):
            worst = np.zeros(self.shape[0] * self.shape[1])
            np.maximum.at(worst, self.pieces.segment, values)
            out.append(worst.reshape(self.shape))
        return out[0], out[1]


BAND_TOLERANCE_M = 1e-6
"""Excess over the band (m) below which rounding, not the route, is at fault (a waypoint placed
exactly on the band's edge computes to 1e-12 m outside)."""


def _quadratic_roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, ...]:
    """Real roots of ``a s^2 + b s + c = 0`` (NaN where none), in the cancellation-free form
    ``q = -(b + sign(b) sqrt(b^2 - 4ac)) / 2``, roots ``q / a`` and ``c / q``: exact also for
    the nearly linear pieces (``a`` tiny) that the textbook formula gets wrong."""
    with np.errstate(divide="ignore", invalid="ignore"):
        q = -0.5 * (b + np.copysign(np.sqrt(b * b - 4 * a * c), b))
        return q / a, c / q


def _worst_on_pieces(
    s: np.ndarray, pc: Pieces, za: np.ndarray, dzp: np.ndarray, band: AltitudeBand
) -> tuple[np.ndarray, ...]:
    """Largest metres below and above the band over candidate parameters ``s (c, P)`` of the
    pieces, and the candidates where they occur."""
    s = np.where((s >= 0) & (s <= 1), s, 0.0)  # NaN or outside: the piece's start
    lo, hi = band.limits(pc.elevation(s))
    z = za + s * dzp
    below, above = lo - z, z - hi
    below, above = np.where(below > BAND_TOLERANCE_M, below, 0.0), np.where(
        above > BAND_TOLERANCE_M, above, 0.0
    )
    ib, ia = below.argmax(axis=0), above.argmax(axis=0)
    cols = np.arange(s.shape[1])
    return below[ib, cols], above[ia, cols], s[ib, cols], s[ia, cols]


def band_profile(routes: np.ndarray, terrain: TerrainGrid, band: AltitudeBand) -> BandProfile:
    """Eq. 28 in closed form along every segment of ``routes (n, N, 3)`` (altitude linear
    along a segment, as flown).

    On a terrain piece the clearance ``g = z - h`` is a quadratic, the band's floor
    ``h + h_min`` and top ``min(h + h_max, ceiling)`` switch only where ``h`` crosses a level;
    so the largest excess lies at a piece end, at the vertex of ``g``, or where
    ``h = ceiling - h_max`` or ``h = ceiling - h_min`` (looked for only on pieces whose terrain
    reaches that high). The excess is evaluated at these candidates, so no peak and no dip
    between them can be missed. Stretches of a segment whose altitude lies inside the band over
    the whole terrain range of their block (:meth:`TerrainGrid.blocks_along`) are proven clean
    without being cut into pieces; the profile lists the pieces of the other stretches only.
    """
    routes = np.asarray(routes, dtype=float)
    n, N = routes.shape[:2]
    p0 = routes[:, :-1].reshape(-1, 3)
    p1 = routes[:, 1:].reshape(-1, 3)
    # stretches whose altitude clears the block's terrain range cannot leave the band
    seg, t0, t1, h_low, h_high = terrain.blocks_along(p0[:, :2], p1[:, :2])
    za = p0[seg, 2] + t0 * (p1[seg, 2] - p0[seg, 2])
    zb = p0[seg, 2] + t1 * (p1[seg, 2] - p0[seg, 2])
    top = np.minimum(h_low + band.h_max_m, band.ceiling_m)
    unsure = np.flatnonzero(
        (np.minimum(za, zb) < h_high + band.h_min_m) | (np.maximum(za, zb) > top)
    )
    pc = terrain.pieces(p0[:, :2], p1[:, :2], (seg[unsure], t0[unsure], t1[unsure]))
    seg = pc.segment
    z0, dz = p0[seg, 2], p1[seg, 2] - p0[seg, 2]
    za = z0 + pc.t0 * dz
    dzp = (pc.t1 - pc.t0) * dz
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(pc.h2 != 0, (dzp - pc.h1) / (2 * pc.h2), np.nan)
    ends = np.zeros_like(za), np.ones_like(za)
    below, above, s_below, s_above = _worst_on_pieces(np.stack([*ends, vertex]), pc, za, dzp, band)
    # where the ceiling may bind, also the points where the top switches
    capped = np.flatnonzero(h_high[unsure][pc.stretch] + band.h_max_m > band.ceiling_m)
    if len(capped):
        sub = Pieces(*(getattr(pc, f.name)[capped] for f in dataclasses.fields(pc)))
        roots = [
            r
            for level in (band.h_max_m, band.h_min_m)
            for r in _quadratic_roots(sub.h2, sub.h1, sub.h0 - (band.ceiling_m - level))
        ]
        s_all = np.stack([ends[0][capped], ends[1][capped], vertex[capped], *roots])
        worst = _worst_on_pieces(s_all, sub, za[capped], dzp[capped], band)
        for out, value in zip((below, above, s_below, s_above), worst, strict=True):
            out[capped] = value
    span = pc.t1 - pc.t0
    return BandProfile(
        pieces=pc,
        below_m=below,
        above_m=above,
        t_below=pc.t0 + s_below * span,
        t_above=pc.t0 + s_above * span,
        segment_km=np.hypot(*(p1[:, :2] - p0[:, :2]).T),
        shape=(n, N - 1),
    )
