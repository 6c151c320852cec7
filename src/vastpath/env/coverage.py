"""Data coverage as cells: where the rasters cover the ground, checked exactly.

A cell that no raster covers (the dataset's ``no_data``) is no-fly over its whole column, and
so is the ground beyond the grid. A point is *covered* when every cell whose closed square
holds it is covered (a point on an edge touches the cells on both sides); a segment is covered
when every cell its 2D track touches is (the track's *supercover*). The track crosses the grid
lines at parameters known in closed form; between two crossings it stays inside one cell (or
on one grid line), so the cells of the crossings and of the pieces' midpoints are the whole
supercover: no samples. The walk along each track is one compiled loop (numba, ``cache=True``)
that visits the crossings in order, x and y lines merged (a DDA walk); a segment whose bounding
box holds no uncovered cell (a summed-area table) is skipped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from vastpath.compiled import kernel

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
        xy = np.asarray(xy, dtype=float)
        u = np.ascontiguousarray((xy[..., 0] - self.x0) / self.step_km).reshape(-1)
        v = np.ascontiguousarray((xy[..., 1] - self.y0) / self.step_km).reshape(-1)
        return u, v

    def touches_uncovered(self, xy: np.ndarray) -> np.ndarray:
        """Whether points ``(..., 2)`` km touch an uncovered cell (or lie beyond the grid)."""
        u, v = self._grid(xy)
        out = np.empty(len(u), dtype=bool)
        _points_bad(u, v, self.covered, TOUCH_KM / self.step_km, out)
        return out.reshape(np.shape(xy)[:-1])

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Whether points ``(..., 2)`` km are covered: every cell they touch is."""
        return ~self.touches_uncovered(xy)

    def uncovered(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, ...]:
        """Segments ``p0 -> p1`` ``(S, 2+)`` against the coverage, each ``(S,)``: the horizontal
        length (km) of the track's pieces that touch an uncovered cell (at least
        ``TOUCH_MEASURE_KM`` where the track only touches one; 0 when it is covered), and the
        parameters ``t_first <= t_last`` between which it touches them (``t_first > t_last``
        when covered)."""
        p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
        ua, va = self._grid(p0[:, :2])
        ub, vb = self._grid(p1[:, :2])
        horizontal = np.hypot(p1[:, 0] - p0[:, 0], p1[:, 1] - p0[:, 1])
        km, first, last = (np.empty(len(ua)) for _ in range(3))
        _walk(ua, va, ub, vb, horizontal, self.covered, self.uncovered_sum,
              TOUCH_KM / self.step_km, TOUCH_MEASURE_KM, km, first, last)  # fmt: skip
        return km, first, last

    def uncovered_km(self, p0: np.ndarray, p1: np.ndarray) -> np.ndarray:
        """The first of :meth:`uncovered`: km of each segment over uncovered ground."""
        return self.uncovered(p0, p1)[0]


# --------------------------------------------------------------------------- compiled walk


@kernel
def _cell_bad(iu: int, iv: int, covered: np.ndarray) -> bool:
    ny, nx = covered.shape
    return iu < 0 or iu >= nx or iv < 0 or iv >= ny or not covered[iv, iu]


@kernel
def _point_bad(u: float, v: float, covered: np.ndarray, eps: float) -> bool:
    """Whether the point ``(u, v)`` (cell units) touches an uncovered cell: the cells of its
    closed square's neighbourhood within ``eps``."""
    u0, u1 = math.floor(u - eps), math.floor(u + eps)
    v0, v1 = math.floor(v - eps), math.floor(v + eps)
    return (_cell_bad(u0, v0, covered) or _cell_bad(u1, v0, covered)
            or _cell_bad(u0, v1, covered) or _cell_bad(u1, v1, covered))  # fmt: skip


@kernel(aot="void(f8[::1], f8[::1], b1[:, ::1], f8, b1[::1])")
def _points_bad(u: np.ndarray, v: np.ndarray, covered: np.ndarray, eps: float,
                out: np.ndarray) -> None:  # fmt: skip
    for i in range(len(u)):
        out[i] = _point_bad(u[i], v[i], covered, eps)


@kernel
def _next_line(c: float, dc: float, n: int) -> float:
    """The first grid line ``0 .. n`` beyond ``c`` in the direction ``dc`` (inf if none)."""
    if dc > 0:
        k = math.floor(c) + 1
        return max(k, 0) if k <= n else np.inf
    if dc < 0:
        k = math.ceil(c) - 1
        return min(k, n) if k >= 0 else np.inf
    return np.inf


@kernel(
    aot=(
        "void(f8[::1], f8[::1], f8[::1], f8[::1], f8[::1], b1[:, ::1], i8[:, ::1], f8, f8, "
        "f8[::1], f8[::1], f8[::1])"
    )
)
def _walk(ua: np.ndarray, va: np.ndarray, ub: np.ndarray, vb: np.ndarray,
          horizontal: np.ndarray, covered: np.ndarray, table: np.ndarray, eps: float,
          touch: float, km: np.ndarray, first: np.ndarray, last: np.ndarray) -> None:  # fmt: skip
    """:meth:`Coverage.uncovered` segment by segment: from ``t = 0`` to the next crossing of a
    vertical or horizontal grid line, whichever comes first, judging every crossing and every
    piece's midpoint by :func:`_point_bad`."""
    ny, nx = covered.shape
    for s in range(len(ua)):
        km[s], first[s], last[s] = 0.0, 2.0, -1.0
        a_u, a_v, du, dv = ua[s], va[s], ub[s] - ua[s], vb[s] - va[s]
        i0, i1 = math.floor(min(a_u, ub[s])) - 1, math.floor(max(a_u, ub[s])) + 2
        j0, j1 = math.floor(min(a_v, vb[s])) - 1, math.floor(max(a_v, vb[s])) + 2
        if i0 >= 0 and j0 >= 0 and i1 <= nx and j1 <= ny:
            if table[j1, i1] - table[j0, i1] - table[j1, i0] + table[j0, i0] == 0:
                continue  # no uncovered cell within a cell of the track
        lu, lv = _next_line(a_u, du, nx), _next_line(a_v, dv, ny)
        t = 0.0
        touched = False
        while True:
            tu = (lu - a_u) / du if lu != np.inf else np.inf
            tv = (lv - a_v) / dv if lv != np.inf else np.inf
            t_next = min(tu, tv, 1.0)
            if _point_bad(a_u + t * du, a_v + t * dv, covered, eps):
                touched = True
                first[s], last[s] = min(first[s], t), max(last[s], t)
            if t_next > t:
                mid = 0.5 * (t + t_next)
                if _point_bad(a_u + mid * du, a_v + mid * dv, covered, eps):
                    touched = True
                    km[s] += (t_next - t) * horizontal[s]
                    first[s], last[s] = min(first[s], t), max(last[s], t_next)
            if t_next >= 1.0:
                if _point_bad(a_u + du, a_v + dv, covered, eps):
                    touched = True
                    first[s], last[s] = min(first[s], 1.0), max(last[s], 1.0)
                break
            t = t_next
            if tu <= t_next:
                lu = lu + 1.0 if du > 0 else lu - 1.0
                lu = lu if 0.0 <= lu <= nx else np.inf
            if tv <= t_next:
                lv = lv + 1.0 if dv > 0 else lv - 1.0
                lv = lv if 0.0 <= lv <= ny else np.inf
        if touched:
            km[s] = max(km[s], touch)
