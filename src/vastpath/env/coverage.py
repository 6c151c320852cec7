"""Data coverage as cells: where the rasters cover the ground, checked exactly.

A cell that no raster covers (the dataset's ``no_data``) is no-fly over its whole column, and
so is the ground beyond the grid. A point is *covered* when every cell whose closed square
holds it is covered (a point on an edge touches the cells on both sides); a segment is covered
when every cell its 2D track touches is (the track's *supercover*). The track crosses the grid
lines at parameters known in closed form; between two crossings it stays inside one cell (or
on one grid line), so the cells of the crossings and of the pieces' midpoints are the whole
supercover: no samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

TOUCH_KM = 1e-9
"""A point this close to a grid line touches the cells on both sides (rounding, conservative)."""

TOUCH_MEASURE_KM = 1e-3
"""The measure of a segment that only touches an uncovered cell (a metre, as the geofence's)."""


@dataclass(frozen=True)
class Coverage:
    """Covered cells ``(ny, nx)`` of a regular grid whose south-west corner is ``(x0, y0)`` km."""

    x0: float
    y0: float
    step_km: float
    covered: np.ndarray
    uncovered_sum: np.ndarray
    """``(ny + 1, nx + 1)`` summed-area table of the uncovered cells (a box's count in O(1))."""

    @classmethod
    def of(cls, ds: xr.Dataset) -> Coverage | None:
        """The coverage of an environment's grids; None when every cell is covered."""
        if "no_data" not in ds or not ds["no_data"].values.any():
            return None
        return cls.from_mask(ds["x"].values, ds["y"].values, ~ds["no_data"].values.astype(bool),
                             float(ds.attrs["resolution_km"]))  # fmt: skip

    @classmethod
    def from_mask(
        cls, x: np.ndarray, y: np.ndarray, covered: np.ndarray, step_km: float
    ) -> Coverage:
        """From ascending cell centres ``x``, ``y`` (km) and ``covered (len(y), len(x))``."""
        covered = np.asarray(covered, dtype=bool)
        table = np.zeros((covered.shape[0] + 1, covered.shape[1] + 1), dtype=np.int64)
        table[1:, 1:] = (~covered).cumsum(axis=0).cumsum(axis=1)
        return cls(float(x[0]) - 0.5 * step_km, float(y[0]) - 0.5 * step_km, float(step_km),
                   covered, table)  # fmt: skip

    def _grid(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points ``(..., 2)`` km in cell units: column and row coordinates (cell i: [i, i+1])."""
        return (xy[..., 0] - self.x0) / self.step_km, (xy[..., 1] - self.y0) / self.step_km

    def touches_uncovered(self, xy: np.ndarray) -> np.ndarray:
        """Whether points ``(..., 2)`` km touch an uncovered cell (or lie beyond the grid)."""
        u, v = self._grid(np.asarray(xy, dtype=float))
        ny, nx = self.covered.shape
        eps = TOUCH_KM / self.step_km
        bad = np.zeros(u.shape, dtype=bool)
        for iu in (np.floor(u - eps), np.floor(u + eps)):
            for iv in (np.floor(v - eps), np.floor(v + eps)):
                inside = (iu >= 0) & (iu < nx) & (iv >= 0) & (iv < ny)
                cell = self.covered[np.clip(iv, 0, ny - 1).astype(np.int64),
                                    np.clip(iu, 0, nx - 1).astype(np.int64)]  # fmt: skip
                bad |= ~(inside & cell)
        return bad

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Whether points ``(..., 2)`` km are covered: every cell they touch is."""
        return ~self.touches_uncovered(xy)

    def _clean(self, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Segments ``(S, 2)`` in cell units whose bounding box, grown by a cell, lies in the
        grid and holds no uncovered cell (the summed-area table): they need no traversal."""
        ny, nx = self.covered.shape
        lo_u, hi_u = np.floor(u.min(axis=1)) - 1, np.floor(u.max(axis=1)) + 2
        lo_v, hi_v = np.floor(v.min(axis=1)) - 1, np.floor(v.max(axis=1)) + 2
        inside = (lo_u >= 0) & (hi_u <= nx) & (lo_v >= 0) & (hi_v <= ny)
        i0, i1 = np.clip(lo_u, 0, nx).astype(np.int64), np.clip(hi_u, 0, nx).astype(np.int64)
        j0, j1 = np.clip(lo_v, 0, ny).astype(np.int64), np.clip(hi_v, 0, ny).astype(np.int64)
        t = self.uncovered_sum
        count = t[j1, i1] - t[j0, i1] - t[j1, i0] + t[j0, i0]
        return inside & (count == 0)

    def _pieces(self, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, ...]:
        """The track's cuts at the grid lines, for 2D segments ``a -> b`` ``(S, 2)``: per piece
        between two cuts its segment, parameters ``t0 <= t1`` and whether it touches an
        uncovered cell; per cut its segment, parameter and whether it touches one."""
        ua, va = self._grid(a)
        ub, vb = self._grid(b)
        seg, t = [np.arange(len(a))] * 2, [np.zeros(len(a)), np.ones(len(a))]
        for c0, c1 in ((ua, ub), (va, vb)):  # the grid lines crossed in x, then in y
            first = np.ceil(np.minimum(c0, c1))
            dc = c1 - c0
            n = np.where(dc != 0, np.maximum(np.floor(np.maximum(c0, c1)) - first + 1, 0), 0)
            n = n.astype(np.int64)
            s = np.repeat(np.arange(len(a)), n)
            k = first[s] + np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
            seg.append(s)
            t.append(np.clip((k - c0[s]) / dc[s], 0.0, 1.0))
        seg_all, t_all = np.concatenate(seg), np.concatenate(t)
        order = np.lexsort((t_all, seg_all))
        seg_all, t_all = seg_all[order], t_all[order]
        d = b - a
        cut_bad = self.touches_uncovered(a[seg_all] + t_all[:, None] * d[seg_all])
        piece = np.flatnonzero(seg_all[1:] == seg_all[:-1])
        ps, t0, t1 = seg_all[piece], t_all[piece], t_all[piece + 1]
        bad = self.touches_uncovered(a[ps] + (0.5 * (t0 + t1))[:, None] * d[ps])
        return ps, t0, t1, bad, seg_all, t_all, cut_bad

    def _todo(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """2D ends of segments ``(S, 2+)`` and the indices of those that need a traversal."""
        a = np.asarray(p0, dtype=float)[:, :2]
        b = np.asarray(p1, dtype=float)[:, :2]
        ua, va = self._grid(a)
        ub, vb = self._grid(b)
        return a, b, np.flatnonzero(~self._clean(np.stack([ua, ub], 1), np.stack([va, vb], 1)))

    def uncovered_km(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        """How much of segments ``p0 -> p1`` ``(S, 2+)`` lies over uncovered ground, ``(S,)``:
        the horizontal length (km) of the track's pieces that touch an uncovered cell, at
        least ``TOUCH_MEASURE_KM`` where the track only touches one; 0 when it is covered."""
        a, b, todo = self._todo(p0, p1)
        out = np.zeros(len(a))
        if len(todo) == 0:
            return out
        a, b = a[todo], b[todo]
        ps, t0, t1, bad, cs, _, cut_bad = self._pieces(a, b)
        length = (t1 - t0) * np.hypot(*(b - a)[ps].T)
        over = np.bincount(ps[bad], weights=length[bad], minlength=len(a))
        touched = np.bincount(np.concatenate([ps[bad], cs[cut_bad]]), minlength=len(a)) > 0
        out[todo] = np.where(touched, np.maximum(over, TOUCH_MEASURE_KM), 0.0)
        return out

    def uncovered_span(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Parameters ``(t_first, t_last)`` ``(S,)`` between which segments ``p0 -> p1`` touch
        uncovered cells (its first and last such piece or cut); ``t_first > t_last`` where the
        segment is covered."""
        a, b, todo = self._todo(p0, p1)
        first, last = np.full(len(a), 2.0), np.full(len(a), -1.0)
        if len(todo) == 0:
            return first, last
        ps, t0, t1, bad, cs, ct, cut_bad = self._pieces(a[todo], b[todo])
        lo, hi = np.full(len(todo), 2.0), np.full(len(todo), -1.0)
        for seg, t_lo, t_hi in ((ps[bad], t0[bad], t1[bad]), (cs[cut_bad], ct[cut_bad],
                                                              ct[cut_bad])):  # fmt: skip
            np.minimum.at(lo, seg, t_lo)
            np.maximum.at(hi, seg, t_hi)
        first[todo], last[todo] = lo, hi
        return first, last
