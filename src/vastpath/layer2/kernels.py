"""Compiled population measures of the layer-2 cost: Eq. 25's clearances, Eq. 28's band and
the per-route sums of Eq. 21-27.

The optimiser costs thousands of routes a second; these measures were most of a cost call
as array code (many short numpy calls per population). Here each is one fused loop over the
segments, compiled by numba (``cache=True``: compiled once per machine, then loaded). They
follow the closed forms of the array code exactly, with no sampling:

- :func:`band_violation`: the terrain along a segment is a quadratic on each grid piece
  (:class:`~vastpath.env.terrain.TerrainGrid`), so the largest excess over the band lies at
  a piece end, the vertex of the clearance, or where the top switches to the ceiling (the
  same steps as :func:`~vastpath.layer2.band.band_profile`, which the exact report and the
  repair read); block bounds prove whole stretches clean first, and cell corners single
  pieces;
- :func:`near_clearance_km`: the segment-cylinder pairs that may come within a reach, in the
  closed form of :func:`~vastpath.env.obstacles.segment_clearance_km`;
- :func:`eq20_sums`: length, yaw and pitch sums, pitch and yaw excess and Eq. 25's safety
  sums of every route, bit for bit as the array code (:mod:`vastpath.layer2.geometry`,
  :func:`~vastpath.layer2.cost.smoothness_cost`, :func:`~vastpath.layer2.cost.safety_cost`,
  :mod:`vastpath.layer2.constraints`): the same operations in the same order, with numpy's
  own ``arccos``, ``arctan2`` and sums.

The tests hold them against the array code on random and adversarial routes.
"""

from __future__ import annotations

import math

import numpy as np

from vastpath.compiled import kernel
from vastpath.env.obstacles import Cylinders
from vastpath.env.terrain import TerrainGrid
from vastpath.layer2.band import BAND_TOLERANCE_M
from vastpath.layer2.geometry import DEGENERATE_KM
from vastpath.vehicle import AltitudeBand


@kernel
def _line_range(fa: float, fb: float, n: int) -> tuple[int, int]:
    """First and last of the grid lines ``0 .. n - 1`` strictly between ``fa`` and ``fb``."""
    lo, hi = min(fa, fb), max(fa, fb)
    return max(math.floor(lo) + 1, 0), min(math.ceil(hi) - 1, n - 1)


@kernel
def _cuts(ax: float, ay: float, bx: float, by: float, nx: int, ny: int, out: np.ndarray) -> int:
    """Write ``0``, the parameters of every crossing of the track ``a -> b`` (fractional grid
    coordinates) with the grid lines ``0 .. nx - 1`` and ``0 .. ny - 1``, and ``1`` into
    ``out`` (at least ``nx + ny + 2`` long), ascending; return how many."""
    fx, lx = _line_range(ax, bx, nx)
    fy, ly = _line_range(ay, by, ny)
    cx, cy = max(lx - fx + 1, 0), max(ly - fy + 1, 0)
    out[0] = 0.0
    i = j = 0
    tx = ((fx if bx > ax else lx) - ax) / (bx - ax) if cx > 0 else np.inf
    ty = ((fy if by > ay else ly) - ay) / (by - ay) if cy > 0 else np.inf
    m = 1
    while i < cx or j < cy:  # merge the two ascending runs, each next crossing computed once
        if tx <= ty:
            out[m] = tx
            i += 1
            tx = ((fx + i if bx > ax else lx - i) - ax) / (bx - ax) if i < cx else np.inf
        else:
            out[m] = ty
            j += 1
            ty = ((fy + j if by > ay else ly - j) - ay) / (by - ay) if j < cy else np.inf
        m += 1
    out[m] = 1.0
    return m + 1


@kernel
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


@kernel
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


@kernel(
    aot=(
        "void(f8[:, ::1], f8[:, ::1], f8[:, ::1], f8, f8, f8, f8, f8, f8[:, ::1], f8[:, ::1],"
        " f8, f8, f8, f8, i8, f8[::1], f8[::1])"
    )
)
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
                pa, pb = z0 + t0 * dz, z0 + t1 * dz
                lowest = min(min(v00, v10), min(v01, v11))
                highest = max(max(v00, v10), max(v01, v11))
                if min(pa, pb) >= highest + h_min and max(pa, pb) <= min(lowest + h_max, ceiling):
                    continue  # the altitude clears the cell's terrain (its corners bound it)
                a, b, cc, d = v00, v10 - v00, v01 - v00, v11 - v10 - v01 + v00
                u0, w0, du, dw = gax - i, gay - j, gbx - gax, gby - gay
                excess = _piece_excess(
                    a + b * u0 + cc * w0 + d * u0 * w0,
                    b * du + cc * dw + d * (u0 * dw + w0 * du),
                    d * du * dw,
                    pa,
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


@kernel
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


@kernel(inline="always")
def _sorted_index(xs, v, right):
    """``np.searchsorted(xs, v, side="right" if right else "left")``, NaN sorting last as in
    numpy (written out: numba's own searchsorted costs more to compile than the plan spends
    in it; inlined where it is called, so that neither its two literal sides nor an explicit
    signature compile it on their own, at import or at the first call)."""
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


@kernel(
    aot=(
        "void(f8[:, ::1], f8[:, ::1], i8[::1], f8[::1], f8[::1], f8[::1], f8, f8[::1],"
        " f8[::1], f8, i8, f8[:, ::1])"
    )
)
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
            if abs(cy - my) > ball or math.hypot(cx - mx, cy - my) > ball:
                continue  # (hypot is never below |dy|: the first test only saves its call)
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


@kernel(aot="void(f8[:, :, ::1], f8[:, ::1], f8[:, ::1], f8[:, ::1], f8[:, ::1], i8[:, ::1])")
def _segment_geometry(routes, norm, horizontal, climb, cos, prev):
    """Per segment of every route of ``routes (n, N, 3)``: its 3D length (Eq. 21), horizontal
    length and climb (km), whose arctan2 is its pitch (Eq. 23); per inner waypoint the cosine
    of the turn from the last segment with a heading (Eq. 22; 1 where there is none) and
    ``prev``, the last segment of non-zero 3D length before the next one (-1 where the next
    has none or none is before it: no pitch change, Eq. 24)."""
    n, N = routes.shape[0], routes.shape[1]
    hx, hy, hn = np.empty(N - 1), np.empty(N - 1), np.empty(N - 1)
    for r in range(n):
        last_h = last_3 = -1
        for k in range(N - 1):
            vx = routes[r, k + 1, 0] - routes[r, k, 0]
            vy = routes[r, k + 1, 1] - routes[r, k, 1]
            vz = (routes[r, k + 1, 2] - routes[r, k, 2]) * 1e-3
            hh = vx * vx + vy * vy
            hx[k], hy[k], hn[k], norm[r, k] = vx, vy, math.sqrt(hh), math.sqrt(hh + vz * vz)
            horizontal[r, k], climb[r, k] = math.hypot(vx, vy), vz
            heading, moving = hn[k] > DEGENERATE_KM, norm[r, k] > DEGENERATE_KM
            if k > 0:
                c = 1.0
                if heading and last_h >= 0:
                    lengths = hn[last_h] * hn[k]
                    if lengths > 0:
                        c = (hx[last_h] * vx + hy[last_h] * vy) / lengths
                        c = -1.0 if c < -1.0 else (1.0 if c > 1.0 else c)
                cos[r, k - 1] = c
                prev[r, k - 1] = last_3 if moving else -1
            if heading:
                last_h = k
            if moving:
                last_3 = k


@kernel
def _positive(x: float) -> float:
    """``np.maximum(x, 0.0)``."""
    return x if x > 0.0 or x != x else 0.0


@kernel(
    aot=(
        "void(f8[:, ::1], f8[:, ::1], i8[:, ::1], f8[:, ::1], f8[::1], f8, f8, f8[:, :, ::1],"
        " f8[:, ::1], f8[:, :, ::1])"
    )
)
def _route_terms(yaw, pitch, prev, clearance, margins, max_yaw, max_pitch, turns, pitches,
                 safety):  # fmt: skip
    """The summands of Eq. 24, 26-27 and 25: per inner waypoint the pitch change and the yaw's
    excess into ``turns[0..1]``; per segment the pitch's excess into ``pitches``; per cylinder
    or zone F_s's and the penetration's into ``safety[0..1]``."""
    n, M, m = pitch.shape[0], pitch.shape[1], clearance.shape[1]
    for r in range(n):
        for i in range(M - 1):
            p = prev[r, i]
            turns[0, r, i] = abs(pitch[r, i + 1] - pitch[r, p]) if p >= 0 else 0.0
            turns[1, r, i] = _positive(yaw[r, i] - max_yaw)
        for k in range(M):
            pitches[r, k] = _positive(abs(pitch[r, k]) - max_pitch)
        for c in range(m):
            d, s = clearance[r, c], margins[c]
            near = _positive((s - d) / s)
            safety[0, r, c] = 1.0 if d <= 0 else (near if near < 1.0 or near != near else 1.0)
            safety[1, r, c] = 1.0 - d / s if d <= 0 else 0.0


def eq20_sums(
    routes: np.ndarray, clearance_km: np.ndarray, margins_km: np.ndarray, max_pitch_rad: float,
    max_yaw_rad: float,
) -> tuple[np.ndarray, ...]:  # fmt: skip
    """Eq. 21-27's sums of every route ``(n, N, 3)``, each ``(n,)``: length (km), yaw sum and
    pitch-change sum (rad, Eq. 24's two parts), pitch and yaw excess (rad, Eq. 26-27), F_s and
    penetration of the clearances ``clearance_km (n, m)`` with safety distances
    ``margins_km (m,)`` (Eq. 25). Two compiled passes write the summands; numpy takes the
    ``arccos``, the ``arctan2`` and the sums (its vectorised functions and its pairwise
    summation: the array code's bits)."""
    routes = np.ascontiguousarray(routes, dtype=float)
    n, N = routes.shape[:2]
    inner, m = max(N - 2, 0), np.shape(clearance_km)[1]
    norm, horizontal, climb = np.empty((3, n, N - 1))
    cos, prev = np.empty((n, inner)), np.empty((n, inner), dtype=np.intp)
    _segment_geometry(routes, norm, horizontal, climb, cos, prev)
    yaw = np.arccos(cos)
    turns, pitches, safety = np.empty((2, n, inner)), np.empty((n, N - 1)), np.empty((2, n, m))
    _route_terms(yaw, np.arctan2(climb, horizontal), prev,
                 np.ascontiguousarray(clearance_km, dtype=float),
                 np.ascontiguousarray(margins_km, dtype=float), float(max_yaw_rad),
                 float(max_pitch_rad), turns, pitches, safety)  # fmt: skip
    (pitch_change, yaw_excess), (f_s, penetration) = turns.sum(axis=-1), safety.sum(axis=-1)
    return (norm.sum(axis=-1), yaw.sum(axis=-1), pitch_change, pitches.sum(axis=-1), yaw_excess,
            f_s, penetration)  # fmt: skip
