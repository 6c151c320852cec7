"""Compiled population measures of the layer-2 cost: Eq. 25's clearances and Eq. 28's band.

The optimiser costs thousands of routes a second; these two measures were 80% of a cost call
as array code (many short numpy calls per population). Here each is one fused loop over the
segments, compiled by numba (``cache=True``: compiled once per machine, then loaded). Both
follow the closed forms of the array code exactly, with no sampling:

- :func:`band_violation`: the terrain along a segment is a quadratic on each grid piece
  (:class:`~vastpath.env.terrain.TerrainGrid`), so the largest excess over the band lies at
  a piece end, the vertex of the clearance, or where the top switches to the ceiling; block
  bounds prove whole stretches clean first (the same steps as
  :func:`~vastpath.layer2.band.band_profile`, which the exact report and the repair read);
- :func:`near_clearance_km`: the segment-cylinder pairs that may come within a reach, in the
  closed form of :func:`~vastpath.env.obstacles.segment_clearance_km`.

The tests hold both against the array code on random and adversarial routes.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from vastpath.env.obstacles import Cylinders
from vastpath.env.terrain import TerrainGrid
from vastpath.layer2.band import BAND_TOLERANCE_M
from vastpath.vehicle import AltitudeBand

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


@numba.njit(**_JIT)
def _line_range(fa: float, fb: float, n: int) -> tuple[int, int]:
    """First and last of the grid lines ``0 .. n - 1`` strictly between ``fa`` and ``fb``."""
    lo, hi = min(fa, fb), max(fa, fb)
    return max(math.floor(lo) + 1, 0), min(math.ceil(hi) - 1, n - 1)


@numba.njit(**_JIT)
def _cuts(ax: float, ay: float, bx: float, by: float, nx: int, ny: int, out: np.ndarray) -> int:
    """Write ``0``, the parameters of every crossing of the track ``a -> b`` (fractional grid
    coordinates) with the grid lines ``0 .. nx - 1`` and ``0 .. ny - 1``, and ``1`` into
    ``out`` (at least ``nx + ny + 2`` long), ascending; return how many."""
    fx, lx = _line_range(ax, bx, nx)
    fy, ly = _line_range(ay, by, ny)
    cx, cy = max(lx - fx + 1, 0), max(ly - fy + 1, 0)
    out[0] = 0.0
    i = j = 0
    m = 1
    while i < cx or j < cy:
        tx = ty = np.inf
        if i < cx:
            tx = ((fx + i if bx > ax else lx - i) - ax) / (bx - ax)
        if j < cy:
            ty = ((fy + j if by > ay else ly - j) - ay) / (by - ay)
        if tx <= ty:
            out[m] = tx
            i += 1
        else:
            out[m] = ty
            j += 1
        m += 1
    out[m] = 1.0
    return m + 1


@numba.njit(**_JIT)
def _worst(s: float, h0: float, h1: float, h2: float, za: float, dzp: float, h_min: float,
           h_max: float, ceiling: float, tol: float, below: float,
           above: float) -> tuple[float, float]:  # fmt: skip
    """The largest metres ``below`` and ``above`` the band so far, with piece parameter ``s``
    (the piece's start if ``s`` is not in [0, 1]) as one more candidate; excesses below
    ``tol`` read 0."""
    if not (s >= 0.0 and s <= 1.0):
        s = 0.0
    h = h0 + s * (h1 + s * h2)
    lo = h + h_min
    hi = max(lo, min(h + h_max, ceiling))
    z = za + s * dzp
    b, a = lo - z, z - hi
    return max(below, b if b > tol else 0.0), max(above, a if a > tol else 0.0)


@numba.njit(**_JIT)
def _piece_excess(h0: float, h1: float, h2: float, za: float, dzp: float, capped: bool,
                  h_min: float, h_max: float, ceiling: float, tol: float) -> float:  # fmt: skip
    """Largest metres below plus largest above the band on one piece (Eq. 28 in closed form):
    at the ends, the vertex of the clearance and, if the ceiling may bind, where ``h`` crosses
    ``ceiling - h_max`` or ``ceiling - h_min``."""
    band = (h_min, h_max, ceiling, tol)
    below, above = _worst(0.0, h0, h1, h2, za, dzp, *band, 0.0, 0.0)
    below, above = _worst(1.0, h0, h1, h2, za, dzp, *band, below, above)
    vertex = (dzp - h1) / (2 * h2) if h2 != 0 else np.nan
    below, above = _worst(vertex, h0, h1, h2, za, dzp, *band, below, above)
    if capped:
        for level in (h_max, h_min):
            c = h0 - (ceiling - level)
            disc = h1 * h1 - 4 * h2 * c
            big = -0.5 * (h1 + math.copysign(math.sqrt(disc), h1)) if disc >= 0 else np.nan
            below, above = _worst(big / h2, h0, h1, h2, za, dzp, *band, below, above)
            below, above = _worst(c / big, h0, h1, h2, za, dzp, *band, below, above)
    return below + above


@numba.njit(**_JIT)
def _band_sums(p0, p1, values, x0, y0, dx, dy, block, block_min, block_max, h_min, h_max,
               ceiling, tol, per_route, outside, graded):  # fmt: skip
    """Add each segment's length outside the band and its graded excess to its route's
    ``outside[r]`` and ``graded[r]`` (segments ``p0 -> p1``, ``per_route`` of them a route)."""
    ny, nx = values.shape
    nby, nbx = block_max.shape
    stretch, cut = np.empty(nbx + nby + 4), np.empty(nx + ny + 2)
    for k in range(p0.shape[0]):
        r = k // per_route
        fax, fay = (p0[k, 0] - x0) / dx, (p0[k, 1] - y0) / dy
        fbx, fby = (p1[k, 0] - x0) / dx, (p1[k, 1] - y0) / dy
        dfx, dfy = fbx - fax, fby - fay
        z0, dz = p0[k, 2], p1[k, 2] - p0[k, 2]
        segment_km = math.hypot(p1[k, 0] - p0[k, 0], p1[k, 1] - p0[k, 1])
        bax, bay, bbx, bby = fax / block, fay / block, fbx / block, fby / block
        for q in range(_cuts(bax, bay, bbx, bby, nbx + 1, nby + 1, stretch) - 1):
            s0, s1 = stretch[q], stretch[q + 1]
            if not s1 > s0:
                continue
            mid = 0.5 * (s0 + s1)
            bi = min(max(int(bax + mid * (bbx - bax)), 0), nbx - 1)
            bj = min(max(int(bay + mid * (bby - bay)), 0), nby - 1)
            h_low, h_high = block_min[bj, bi], block_max[bj, bi]
            za, zb = z0 + s0 * dz, z0 + s1 * dz
            if min(za, zb) >= h_high + h_min and max(za, zb) <= min(h_low + h_max, ceiling):
                continue  # the altitude clears the block's whole terrain range
            capped = h_high + h_max > ceiling
            span = s1 - s0
            m = _cuts(fax + s0 * dfx, fay + s0 * dfy, fax + s1 * dfx, fay + s1 * dfy, nx, ny, cut)
            for c in range(m - 1):
                if not cut[c + 1] > cut[c]:
                    continue
                t0, t1 = s0 + cut[c] * span, s0 + cut[c + 1] * span
                gax = min(max(fax + t0 * dfx, 0.0), nx - 1.0)
                gay = min(max(fay + t0 * dfy, 0.0), ny - 1.0)
                gbx = min(max(fax + t1 * dfx, 0.0), nx - 1.0)
                gby = min(max(fay + t1 * dfy, 0.0), ny - 1.0)
                i = min(int(0.5 * (gax + gbx)), nx - 2)
                j = min(int(0.5 * (gay + gby)), ny - 2)
                v00, v10 = values[j, i], values[j, i + 1]
                v01, v11 = values[j + 1, i], values[j + 1, i + 1]
                a, b, cc, d = v00, v10 - v00, v01 - v00, v11 - v10 - v01 + v00
                u0, w0, du, dw = gax - i, gay - j, gbx - gax, gby - gay
                excess = _piece_excess(
                    a + b * u0 + cc * w0 + d * u0 * w0,
                    b * du + cc * dw + d * (u0 * dw + w0 * du),
                    d * du * dw,
                    z0 + t0 * dz,
                    (t1 - t0) * dz,
                    capped, h_min, h_max, ceiling, tol,
                )  # fmt: skip
                length = (t1 - t0) * segment_km
                if excess > 0:
                    outside[r] += length
                graded[r] += length * excess * 1e-3


def _segment_ends(routes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points ``(n (N - 1), 3)`` of every segment of ``routes (n, N, 3)``, both
    C-contiguous (for two-node routes the reshaped slices are strided views, a second
    layout for numba to compile)."""
    return (np.ascontiguousarray(routes[:, :-1].reshape(-1, 3)),
            np.ascontiguousarray(routes[:, 1:].reshape(-1, 3)))  # fmt: skip


def band_violation(
    routes: np.ndarray, terrain: TerrainGrid, band: AltitudeBand, cell_km: float, unit_km: float
) -> np.ndarray:
    """Eq. 28 violation of every route ``(n, N, 3)``: cells flown outside the band plus the
    graded excess, ``outside / cell_km + excess / unit_km`` (``(n,)``).

    ``outside`` is the horizontal length (km) of the terrain pieces on which the route leaves
    the band (in raster cells, so leaving the band over one cell weighs like entering one
    obstacle, Eq. 25); ``excess`` sums each such piece's length times its largest excess (km),
    which grades how far outside the route is (``unit_km``: the straight start -> target
    distance). Zero exactly when the exact check (:func:`~vastpath.layer2.band.band_profile`)
    finds no band violation.
    """
    routes = np.ascontiguousarray(routes, dtype=float)
    n, N = routes.shape[:2]
    outside, graded = np.zeros(n), np.zeros(n)
    p0, p1 = _segment_ends(routes)
    _band_sums(
        p0, p1, terrain.values,
        terrain.x0, terrain.y0, terrain.dx, terrain.dy, float(terrain.block), terrain.block_min,
        terrain.block_max, band.h_min_m, band.h_max_m, band.ceiling_m, BAND_TOLERANCE_M, N - 1,
        outside, graded,
    )  # fmt: skip
    return outside / cell_km + graded / unit_km


@numba.njit(**_JIT)
def _segment_clearance(ax, ay, az, bx, by, bz, cx, cy, radius, bottom, top) -> float:
    """:func:`~vastpath.env.obstacles.segment_clearance_km` of one segment to one cylinder."""
    dz = bz - az
    if dz == 0:
        inside = az >= bottom and az <= top
        t0, t1 = (0.0, 1.0) if inside else (2.0, -1.0)
    else:
        ta, tb = (bottom - az) / dz, (top - az) / dz
        t0, t1 = max(min(ta, tb), 0.0), min(max(ta, tb), 1.0)
    if (az > top and bz > top) or (az < bottom and bz < bottom):
        t1 = -1.0
    if t0 > t1:
        return np.inf
    rx, ry, ux, uy = ax - cx, ay - cy, bx - ax, by - ay
    uu = ux * ux + uy * uy
    inv_uu = 1.0 / uu if uu > 1e-24 else 0.0
    t = min(max(-(rx * ux + ry * uy) * inv_uu, t0), max(t0, t1))
    ex, ey = rx + t * ux, ry + t * uy
    return math.sqrt(ex * ex + ey * ey) - radius


@numba.njit("intp(float64[::1], float64, boolean)", **_JIT)
def _sorted_index(xs, v, right):
    """``np.searchsorted(xs, v, side="right" if right else "left")``, NaN sorting last as in
    numpy (written out: numba's own searchsorted costs more to compile than the plan spends
    in it; one explicit signature, so that the two literal sides are not two compilations)."""
    lo, hi = 0, len(xs)
    while lo < hi:
        mid = (lo + hi) // 2
        a = xs[mid]
        if right:
            past = not (v < a or (a != a and v == v))
        else:
            past = a < v or (v != v and a == a)
        if past:
            lo = mid + 1
        else:
            hi = mid
    return lo


@numba.njit(**_JIT)
def _near_clearance(p0, p1, order, xs, ys, radius, r_max, bottom, top, reach, per_route, out):
    """Lower ``out[r, c]`` to the clearance of each segment of route ``r`` to each cylinder
    ``c`` whose axis lies within the segment's reach (the window of axes sorted by x first;
    ``r_max`` is the largest radius)."""
    for k in range(p0.shape[0]):
        r = k // per_route
        ax, ay, az = p0[k, 0], p0[k, 1], p0[k, 2]
        bx, by, bz = p1[k, 0], p1[k, 1], p1[k, 2]
        mx, my = 0.5 * (ax + bx), 0.5 * (ay + by)
        ball = 0.5 * math.hypot(bx - ax, by - ay) + r_max + reach
        lo = _sorted_index(xs, mx - ball, False)
        hi = _sorted_index(xs, mx + ball, True)
        for q in range(lo, hi):
            c = order[q]
            cx, cy = xs[q], ys[q]
            if math.hypot(cx - mx, cy - my) > ball:
                continue
            d = _segment_clearance(ax, ay, az, bx, by, bz, cx, cy, radius[c], bottom[c], top[c])
            if d < out[r, c]:
                out[r, c] = d


def near_clearance_km(routes: np.ndarray, cylinders: Cylinders, within_km: float) -> np.ndarray:
    """Eq. 25's d_k of every route ``(n, N, 3)`` to every cylinder, min over its segments,
    ``(n, m)``: exact for every pair that may come within ``within_km`` of the cylinder's
    surface (its axis within half the track plus the largest radius plus ``within_km`` of the
    track's middle), ``+inf`` for the others and where the route passes above the top."""
    routes = np.ascontiguousarray(routes, dtype=float)
    n, N = routes.shape[:2]
    out = np.full((n, len(cylinders)), np.inf)
    if len(cylinders):
        order, xs, ys = cylinders.by_x
        p0, p1 = _segment_ends(routes)
        _near_clearance(
            p0, p1, order, xs, ys,
            cylinders.radius_km, float(cylinders.radius_km.max()), cylinders.bottom_m,
            cylinders.top_m, float(within_km), N - 1, out,
        )  # fmt: skip
    return out
