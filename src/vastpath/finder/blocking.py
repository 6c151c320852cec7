"""Why no route exists: the end that no route can leave, or the widest gap and what bounds it.

:func:`end_blocker` tests a route's end exactly (as :func:`~vastpath.layer2.constraints.
check_route` tests a segment's end): inside or within the margin of a cylinder below its top or
of a zone within its slab, outside the geofence, over ground without data, outside the disc.

:func:`widest_gap` is a bottleneck computation over the raster: every cell's *slack* is its
distance to the nearest constraint (the :func:`~vastpath.finder.raster.closures` cores, by a
distance transform per margin) minus that constraint's margin, and inside a constraint less
than anywhere outside, the less the deeper; adding cells by decreasing slack to a union-find
(4-connected) until the start's and the target's cells join gives the way whose narrowest
place is widest. At that cell the nearest constraint and the nearest one on the opposite side
bound the gap; its width is their exact distance nearby (for the same constraint on both sides,
and for no-data and the disc, from cell-centre distances, within a cell). Where that way has to
cross a constraint, there is no gap: the reason names the constraint it crosses at its thinnest
and the nearest other one it meets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from vastpath.compiled import kernel
from vastpath.env.environment import Environment
from vastpath.env.obstacles import point_clearance_km
from vastpath.env.sampling import nearest_index
from vastpath.finder.raster import Closure

_PATTERN = np.array([[0, 0], [1, 0], [-1, 0], [0, 1], [0, -1], [1, 1], [1, -1], [-1, 1], [-1, -1]])
_REFINE_STEPS = 30
_THROUGH = 1e6
"""Slack offset (km) that orders every cell inside a constraint after every cell outside."""


def end_blocker(env: Environment, point: np.ndarray, name: str) -> str | None:
    """Why no route can start or end at ``point (3,)`` (x_km, y_km, alt_m), None if one can;
    ``name`` is ``start`` or ``target``."""
    where = f"the {name} at ({point[0]:.2f}, {point[1]:.2f}) km"
    cyl, s = env.cylinders, env.vehicle.safety_km
    if len(cyl):
        d = point_clearance_km(point, cyl) - cyl.margins(s)
        k = int(np.argmin(d))
        if d[k] < 0:
            return _too_close(where, d[k] + cyl.margins(s)[k], cyl.margins(s)[k], cyl.label(k))
    prisms = env.prisms
    if len(prisms):
        d = prisms.clearance_km(point[None], point[None])[0] - prisms.margins(s)
        k = int(np.argmin(d))
        if d[k] < 0:
            m = prisms.margins(s)[k]
            return _too_close(where, d[k] + m, m, f"zone {prisms.name[k]}")
    if env.geofence is not None and not env.geofence.contains(point[None, :2])[0]:
        return f"{where} lies outside the geofence"
    ds = env.dataset
    if np.hypot(point[0], point[1]) > env.radius_km:
        return f"{where} lies outside the airspace ({env.radius_km:g} km)"
    if "no_data" in ds:
        i, j = nearest_index(ds["y"].values, point[1]), nearest_index(ds["x"].values, point[0])
        if ds["no_data"].values[i, j]:
            return f"{where} lies over ground without data (no-data)"
    return None


def _too_close(where: str, d: float, margin: float, label: str) -> str:
    if d <= 0:
        return f"{where} lies inside {label}"
    return f"{where} lies {d:.2f} km from {label}, closer than its margin {margin:.2f} km"


@dataclass(frozen=True)
class Gap:
    """The narrowest place of the widest way: its width and the width a route needs there (km),
    its centre ``xy_km`` and the constraints on its two sides."""

    width_km: float
    need_km: float
    xy_km: tuple[float, float]
    sides: tuple[str, str]


@kernel(aot="i8(i8[::1], i8)")
def _find(root: np.ndarray, a: int) -> int:
    while root[a] != a:
        root[a] = root[root[a]]
        a = root[a]
    return a


@kernel(aot="i8(i8[::1], i8, i8, i8, i8)")
def _bottleneck(order: np.ndarray, nx: int, ny: int, s: int, t: int) -> int:
    """The cell whose addition (in ``order``) first joins cells ``s`` and ``t``."""
    root = np.arange(nx * ny)
    added = np.zeros(nx * ny, dtype=np.bool_)
    for c in order:
        added[c] = True
        i, j = c // nx, c % nx
        for di, dj in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            a, b = i + di, j + dj
            if 0 <= a < ny and 0 <= b < nx and added[a * nx + b]:
                ra, rb = _find(root, c), _find(root, a * nx + b)
                if ra != rb:
                    root[ra] = rb
        if added[s] and added[t] and _find(root, s) == _find(root, t):
            return c
    return -1


def widest_gap(
    env: Environment, cores: list[Closure], start_cell: tuple[int, int],
    target_cell: tuple[int, int],
) -> Gap:  # fmt: skip
    """The bottleneck of the way from ``start_cell`` to ``target_cell`` (row, column) among the
    constraint ``cores`` (:func:`~vastpath.finder.raster.closures` with ``core``)."""
    ds, res = env.dataset, env.resolution_km
    x, y = ds["x"].values, ds["y"].values
    ny, nx = len(y), len(x)
    slack = np.full((ny, nx), np.inf)
    for m in sorted({c.margin_km for c in cores}):
        core = np.logical_or.reduce([c.cells for c in cores if c.margin_km == m])
        if core.any():
            slack = np.minimum(slack, ndimage.distance_transform_edt(~core, sampling=res) - m)
    owner = np.full((ny, nx), -1)
    for k, c in enumerate(cores):
        owner[c.cells & (owner < 0)] = k
    inside = owner >= 0  # a way through a constraint comes last, through its thinnest part
    depth = ndimage.distance_transform_edt(inside, sampling=res)
    slack = np.where(inside, -_THROUGH - depth, slack)
    order = np.argsort(-slack.ravel(), kind="stable")
    s, t = start_cell[0] * nx + start_cell[1], target_cell[0] * nx + target_cell[1]
    bi, bj = divmod(int(_bottleneck(order, nx, ny, s, t)), nx)
    here = np.array([x[bj], y[bi]])
    iy, ix = np.nonzero(inside)
    v = np.column_stack([x[ix], y[iy]]) - here
    dist = np.hypot(v[:, 0], v[:, 1])
    names = np.array([c.name for c in cores])[owner[iy, ix]]
    first = int(np.argmin(dist))
    through = bool(inside[bi, bj])
    if through:  # no gap: the constraint there, and the nearest other one it meets
        other = names != names[first]
    else:  # the nearest constraint, and the nearest one on the opposite side
        other = v @ v[first] < 0
    second = int(np.flatnonzero(other)[np.argmin(dist[other])]) if other.any() else first
    a, c = cores[owner[iy[first], ix[first]]], cores[owner[iy[second], ix[second]]]
    width = 0.0 if through else _width_km(a, c, here, dist[first], dist[second], x, y, res)
    return Gap(width, a.margin_km + c.margin_km, (float(here[0]), float(here[1])),
               (a.name, c.name))  # fmt: skip


def _width_km(
    a: Closure, c: Closure, here: np.ndarray, to_a: float, to_c: float, x: np.ndarray,
    y: np.ndarray, res: float,
) -> float:  # fmt: skip
    """The width of the gap between ``a`` and ``c`` near ``here``: where both know their exact
    distance and differ, the least sum of the two around ``here`` (over the cell centres, then
    refined by a pattern search; by the triangle inequality, the two constraints' distance
    there); otherwise the distances to
    the nearest cell centres inside them (``to_a``, ``to_c``) less half a cell each."""
    if a is c or a.distance_km is None or c.distance_km is None:
        return max(to_a - res / 2, 0.0) + max(to_c - res / 2, 0.0)
    reach = to_a + to_c
    ix = np.flatnonzero(np.abs(x - here[0]) <= reach)
    iy = np.flatnonzero(np.abs(y - here[1]) <= reach)
    p = np.stack(np.meshgrid(x[ix], y[iy]), axis=-1).reshape(-1, 2)
    p = np.concatenate([here[None], p[np.hypot(*(p - here).T) <= reach]])
    width = a.distance_km(p) + c.distance_km(p)
    best, step = p[int(np.argmin(width))], res / 2
    for _ in range(_REFINE_STEPS):  # a pattern search off the cell centres, halving its step
        trial = best + step * _PATTERN
        width = a.distance_km(trial) + c.distance_km(trial)
        if width.argmin() == 0:
            step /= 2
        best = trial[int(width.argmin())]
    return float((a.distance_km(best[None]) + c.distance_km(best[None]))[0])


def gap_reason(gap: Gap, res_km: float, safety_km: float) -> str:
    """One line naming what blocks the way."""
    a, b = gap.sides
    between = f"two parts of {a}" if a == b else f"{a} and {b}"
    where = f"({gap.xy_km[0]:.1f}, {gap.xy_km[1]:.1f}) km"
    if gap.width_km <= 0:
        meets = "" if a == b else f", meeting {b}"
        return f"no passage at {res_km:g} km resolution: {a} closes the way at {where}{meets}"
    need = "2S" if np.isclose(gap.need_km, 2 * safety_km) else "their margins"
    verdict = "is narrower than" if gap.width_km < gap.need_km else "leaves no open cell for"
    return (
        f"no passage at {res_km:g} km resolution: the widest gap, {gap.width_km:.2f} km at "
        f"{where} between {between}, {verdict} the {gap.need_km:.2f} km ({need}) a route needs"
    )
