"""The terrain surface: bilinear elevation on the grid, and its exact form along segments.

Between the grid's cell centres the elevation is bilinear, ``h = a + b u + c w + d u w`` in a
cell's fractional coordinates ``u, w``; beyond the outermost centres it is held at the edge
value. Along a straight ground track ``u`` and ``w`` are linear in the track parameter, so
between two consecutive grid-line crossings ``h`` is a quadratic in it. :meth:`TerrainGrid.pieces`
cuts every segment at its grid-line crossings and returns each piece's quadratic: the closed
form that the band check of layer 2 uses instead of samples that can miss a peak.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import xarray as xr


@dataclass(frozen=True)
class Pieces:
    """Segment pieces inside one grid cell each: ``h(s) = h0 + h1 s + h2 s^2`` for ``s`` in
    [0, 1] across a piece, which spans ``t0 .. t1`` of segment ``segment`` (flat index)."""

    segment: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    h0: np.ndarray
    h1: np.ndarray
    h2: np.ndarray

    def elevation(self, s: np.ndarray) -> np.ndarray:
        """Elevation at piece-local parameters ``s`` (broadcast against the pieces)."""
        return self.h0 + s * (self.h1 + s * self.h2)


def _crossings(fa: np.ndarray, fb: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Segment index and parameter ``t`` of every crossing of the grid lines ``0 .. n - 1``
    strictly between fractional coordinates ``fa`` and ``fb`` (one axis)."""
    lo, hi = np.minimum(fa, fb), np.maximum(fa, fb)
    first = np.maximum(np.floor(lo) + 1, 0).astype(np.int64)
    last = np.minimum(np.ceil(hi) - 1, n - 1).astype(np.int64)
    count = np.maximum(last - first + 1, 0)
    seg = np.repeat(np.arange(len(fa)), count)
    k = first[seg] + np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return seg, (k - fa[seg]) / (fb[seg] - fa[seg])


@dataclass(frozen=True)
class TerrainGrid:
    """Elevation (m) on a regular ascending grid of cell centres ``x0 + i dx``, ``y0 + j dy``
    (km); ``values`` is ``(ny, nx)``, at least two centres on each axis."""

    x0: float
    y0: float
    dx: float
    dy: float
    values: np.ndarray

    @classmethod
    def from_dataset(cls, ds: xr.Dataset) -> TerrainGrid:
        """The ``elevation`` grid of an environment Dataset."""
        x, y = ds["x"].values, ds["y"].values
        values = np.ascontiguousarray(ds["elevation"].transpose("y", "x").values, dtype=float)
        return cls(float(x[0]), float(y[0]), float(x[1] - x[0]), float(y[1] - y[0]), values)

    @classmethod
    def from_function(
        cls, fn: Callable[[np.ndarray, np.ndarray], np.ndarray], x: np.ndarray, y: np.ndarray
    ) -> TerrainGrid:
        """``fn(x, y)`` sampled at the centres ``x (nx,)``, ``y (ny,)`` (regular, ascending)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        values = np.broadcast_to(fn(x[None, :], y[:, None]), (len(y), len(x))).astype(float)
        return cls(float(x[0]), float(y[0]), float(x[1] - x[0]), float(y[1] - y[0]), values)

    @property
    def max_m(self) -> float:
        return float(self.values.max())

    def _fractional(self, x_km: np.ndarray, y_km: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ny, nx = self.values.shape
        fx = np.clip((np.asarray(x_km, dtype=float) - self.x0) / self.dx, 0.0, nx - 1)
        fy = np.clip((np.asarray(y_km, dtype=float) - self.y0) / self.dy, 0.0, ny - 1)
        return fx, fy

    def _corners(self, i: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, ...]:
        """Bilinear coefficients ``a, b, c, d`` of cells ``(j, i)``."""
        v = self.values
        v00, v10, v01, v11 = v[j, i], v[j, i + 1], v[j + 1, i], v[j + 1, i + 1]
        return v00, v10 - v00, v01 - v00, v11 - v10 - v01 + v00

    def _cell(self, f: np.ndarray, n: int) -> np.ndarray:
        return np.minimum(f.astype(np.intp), n - 2)

    def __call__(self, x_km: np.ndarray, y_km: np.ndarray) -> np.ndarray:
        """Bilinear elevation at local points (any broadcastable shapes)."""
        fx, fy = np.broadcast_arrays(*self._fractional(x_km, y_km))
        ny, nx = self.values.shape
        i, j = self._cell(fx, nx), self._cell(fy, ny)
        a, b, c, d = self._corners(i, j)
        u, w = fx - i, fy - j
        return a + b * u + c * w + d * u * w

    def pieces(self, p0: np.ndarray, p1: np.ndarray) -> Pieces:
        """Every ground track ``p0[k] -> p1[k]`` (``(S, 2)`` km) cut at its grid-line crossings,
        with the elevation along each piece in closed form (see the module docstring)."""
        p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
        ny, nx = self.values.shape
        fa = np.stack([(p0[:, 0] - self.x0) / self.dx, (p0[:, 1] - self.y0) / self.dy])
        fb = np.stack([(p1[:, 0] - self.x0) / self.dx, (p1[:, 1] - self.y0) / self.dy])
        sx, tx = _crossings(fa[0], fb[0], nx)
        sy, ty = _crossings(fa[1], fb[1], ny)
        ends = np.arange(len(p0))
        seg = np.concatenate([ends, ends, sx, sy])
        t = np.concatenate([np.zeros(len(p0)), np.ones(len(p0)), tx, ty])
        order = np.lexsort((t, seg))
        seg, t = seg[order], t[order]
        pair = np.flatnonzero(seg[:-1] == seg[1:])
        seg, t0, t1 = seg[pair], t[pair], t[pair + 1]
        d = p1[seg] - p0[seg]
        ta = p0[seg] + t0[:, None] * d
        tb = p0[seg] + t1[:, None] * d
        fxa, fya = self._fractional(ta[:, 0], ta[:, 1])
        fxb, fyb = self._fractional(tb[:, 0], tb[:, 1])
        i = self._cell(0.5 * (fxa + fxb), nx)
        j = self._cell(0.5 * (fya + fyb), ny)
        a, b, c, dd = self._corners(i, j)
        u0, w0 = fxa - i, fya - j
        du, dw = fxb - fxa, fyb - fya
        return Pieces(
            segment=seg,
            t0=t0,
            t1=t1,
            h0=a + b * u0 + c * w0 + dd * u0 * w0,
            h1=b * du + c * dw + dd * (u0 * dw + w0 * du),
            h2=dd * du * dw,
        )
