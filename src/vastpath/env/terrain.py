"""The terrain surface: bilinear elevation on the grid, and its exact form along segments.

Between the grid's cell centres the elevation is bilinear, ``h = a + b u + c w + d u w`` in a
cell's fractional coordinates ``u, w``; beyond the outermost centres it is held at the edge
value. Along a straight ground track ``u`` and ``w`` are linear in the track parameter, so
between two consecutive grid-line crossings ``h`` is a quadratic in it. :meth:`TerrainGrid.pieces`
cuts every segment at its grid-line crossings and returns each piece's quadratic: the closed
form that the band check of layer 2 uses instead of samples that can miss a peak.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import xarray as xr

BLOCK = 4
"""Cells per side of the blocks whose terrain bounds let whole stretches of a segment pass
unrefined (:meth:`TerrainGrid.blocks_along`)."""


@dataclass(frozen=True)
class Pieces:
    """Segment pieces inside one grid cell each: ``h(s) = h0 + h1 s + h2 s^2`` for ``s`` in
    [0, 1] across a piece, which spans ``t0 .. t1`` of segment ``segment`` (flat index) and
    lies in stretch ``stretch`` of the stretches it was cut from (the segment when none)."""

    segment: np.ndarray
    stretch: np.ndarray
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


def _cut(fa: np.ndarray, fb: np.ndarray, shape: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """Pieces ``(segment, t0, t1)`` of the tracks from fractional grid coordinates ``fa`` to
    ``fb`` (``(2, S)``: x, y) between consecutive crossings of the lines of a ``(ny, nx)``
    grid, in segment order and along each segment."""
    ny, nx = shape
    sx, tx = _crossings(fa[0], fb[0], nx)
    sy, ty = _crossings(fa[1], fb[1], ny)
    n = fa.shape[1]
    ends = np.arange(n)
    # one sort on the key 2 segment + t (t in [0, 1]) orders the cuts segment by segment
    key = np.sort(np.concatenate([2.0 * ends, 2.0 * ends + 1.0, 2.0 * sx + tx, 2.0 * sy + ty]))
    seg = (key // 2).astype(np.int64)
    t = key - 2.0 * seg
    pair = np.flatnonzero((seg[:-1] == seg[1:]) & (t[1:] > t[:-1]))
    return seg[pair], t[pair], t[pair + 1]


def _block_extremes(values: np.ndarray, block: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest node value over each block of ``block x block`` cells (its
    ``block + 1`` nodes a side): bounds of the bilinear surface over the block."""
    out = []
    for reduce in (np.minimum, np.maximum):
        v = values
        for axis in (0, 1):
            n = v.shape[axis]
            starts = np.arange(0, n - 1, block)
            r = reduce.reduceat(v, starts, axis=axis)
            edge = np.take(v, np.minimum(starts + block, n - 1), axis=axis)
            v = reduce(r, edge)
        out.append(v)
    return out[0], out[1]


@dataclass(frozen=True)
class TerrainGrid:
    """Elevation (m) on a regular ascending grid of cell centres ``x0 + i dx``, ``y0 + j dy``
    (km); ``values`` is ``(ny, nx)``, at least two centres on each axis."""

    x0: float
    y0: float
    dx: float
    dy: float
    values: np.ndarray
    block: int = BLOCK

    @functools.cached_property
    def _extremes(self) -> tuple[np.ndarray, np.ndarray]:
        """The blocks' lowest and highest node values, computed when first read (a grid that
        is only sampled, such as the wind's, never pays for them)."""
        return _block_extremes(np.asarray(self.values, dtype=float), self.block)

    @property
    def block_min(self) -> np.ndarray:
        return self._extremes[0]

    @property
    def block_max(self) -> np.ndarray:
        return self._extremes[1]

    @functools.cached_property
    def max_m(self) -> float:
        return float(self.block_max.max())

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

    def _fractional(self, x_km: np.ndarray, y_km: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ny, nx = self.values.shape
        fx = (np.asarray(x_km, dtype=float) - self.x0) / self.dx
        fy = (np.asarray(y_km, dtype=float) - self.y0) / self.dy
        return np.minimum(np.maximum(fx, 0.0), nx - 1), np.minimum(np.maximum(fy, 0.0), ny - 1)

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

    def _fractional_ends(
        self, p0: np.ndarray, p1: np.ndarray, scale: float = 1.0
    ) -> tuple[np.ndarray, np.ndarray]:
        origin = np.array([[self.x0], [self.y0]])
        step = np.array([[self.dx], [self.dy]])
        return (p0[:, :2].T - origin) / step / scale, (p1[:, :2].T - origin) / step / scale

    def blocks_along(self, p0: np.ndarray, p1: np.ndarray) -> tuple[np.ndarray, ...]:
        """The tracks ``p0[k] -> p1[k]`` (``(S, 2)`` km) cut into stretches inside one block
        each: ``(segment, t0, t1, h_low, h_high)``, the terrain along a stretch lying within
        ``[h_low, h_high]`` (a bilinear cell never leaves the range of its corners)."""
        p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
        fa, fb = self._fractional_ends(p0, p1, self.block)
        seg, t0, t1 = _cut(fa, fb, tuple(n + 1 for n in self.block_max.shape))
        mid = fa[:, seg] + 0.5 * (t0 + t1) * (fb[:, seg] - fa[:, seg])
        ny, nx = self.block_max.shape
        j = np.minimum(np.maximum(mid[1].astype(np.intp), 0), ny - 1)
        i = np.minimum(np.maximum(mid[0].astype(np.intp), 0), nx - 1)
        return seg, t0, t1, self.block_min[j, i], self.block_max[j, i]

    def pieces(
        self, p0: np.ndarray, p1: np.ndarray, stretches: tuple[np.ndarray, ...] | None = None
    ) -> Pieces:
        """Every ground track ``p0[k] -> p1[k]`` (``(S, 2)`` km) cut at its grid-line crossings,
        with the elevation along each piece in closed form (see the module docstring); only
        the ``stretches`` ``(segment, t0, t1)`` of the tracks when given."""
        ny, nx = self.values.shape
        fa, fb = self._fractional_ends(np.asarray(p0, dtype=float), np.asarray(p1, dtype=float))
        if stretches is None:
            seg, t0, t1 = _cut(fa, fb, (ny, nx))
            sub = seg
        else:
            owner, s0, s1 = stretches
            df = fb[:, owner] - fa[:, owner]
            sub, u0, u1 = _cut(fa[:, owner] + s0 * df, fa[:, owner] + s1 * df, (ny, nx))
            span = (s1 - s0)[sub]
            seg, t0, t1 = owner[sub], s0[sub] + u0 * span, s0[sub] + u1 * span
        df = fb[:, seg] - fa[:, seg]
        top = np.array([[nx - 1], [ny - 1]], dtype=float)
        start = fa[:, seg]  # clamped below: the edge value beyond the grid
        ga = np.minimum(np.maximum(start + t0 * df, 0.0), top)
        gb = np.minimum(np.maximum(start + t1 * df, 0.0), top)
        i = self._cell(0.5 * (ga[0] + gb[0]), nx)
        j = self._cell(0.5 * (ga[1] + gb[1]), ny)
        a, b, c, dd = self._corners(i, j)
        u0, w0 = ga[0] - i, ga[1] - j
        du, dw = gb[0] - ga[0], gb[1] - ga[1]
        return Pieces(
            segment=seg,
            stretch=sub,
            t0=t0,
            t1=t1,
            h0=a + b * u0 + c * w0 + dd * u0 * w0,
            h1=b * du + c * dw + dd * (u0 * dw + w0 * du),
            h2=dd * du * dw,
        )
