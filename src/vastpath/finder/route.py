"""The resolution-complete route finder: an any-angle search over the passable raster, lifted
into the band and checked exactly.

:func:`find_route` searches first the raster whose margins are grown by half a cell diagonal
(:func:`~vastpath.finder.raster.safe_growth_km`: every segment it returns keeps its horizontal
clearances) and, when that raster does not join the start to the target, the raster of the
margins themselves. The path gets its turns cut and its altitudes (:mod:`vastpath.finder.
profile`), is checked by :func:`~vastpath.layer2.constraints.check_route` and, where a check
still fails (the raster tests cells, the checks the closed forms), repaired
(:func:`~vastpath.layer2.repair.repair_route`: steered clear of cylinders, back inside the
fence, terrain followed; the route as it is stays when no repair is better). Where only the
pitch limit is broken (terrain too steep along the path for the band), the cells near the
steep segments (within one cell, then two, four, ...) where the terrain slopes more than the
limit are closed and the search runs again, up to ``PITCH_DETOURS`` times. When neither
raster joins the ends, or an end cannot be left at all, it raises
:class:`~vastpath.errors.PlanInfeasible` with what blocks (:mod:`vastpath.finder.blocking`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from vastpath.env.environment import Environment
from vastpath.errors import InputError, PlanInfeasible
from vastpath.finder.blocking import end_blocker, gap_reason, widest_gap
from vastpath.finder.profile import lift_route, rounded_path
from vastpath.finder.raster import (
    closures,
    grid_cell,
    grid_km,
    grid_position,
    passable_cells,
    safe_growth_km,
)
from vastpath.finder.search import any_angle_path
from vastpath.layer1.passability import FOUR_CONNECTED
from vastpath.layer2.constraints import Limits, Violation, check_route
from vastpath.layer2.repair import repair_route

PITCH_DETOURS = 8
"""How many times a route whose only violations are pitch records is searched again with the
cells near its steep segments closed (the least violating route is kept)."""


@dataclass(frozen=True)
class FoundRoute:
    """A found route ``(N, 3)`` (x_km, y_km, alt_m) from the start to the target, the search's
    path as cells ``grid_path (K, 2)`` (row, column; the ends' cells first and last), the
    nodes the search expanded, the growth (km) of the raster searched and the exact checks'
    ``violations`` (empty: safe)."""

    route: np.ndarray
    grid_path: np.ndarray
    expanded: int
    grow_km: float
    violations: list[Violation]

    @property
    def safe(self) -> bool:
        return not self.violations


def _end(point: np.ndarray | None, default: np.ndarray, name: str) -> np.ndarray:
    p = np.array(default if point is None else point, dtype=float)
    if p.shape != (3,) or not np.isfinite(p).all():
        raise InputError(name, f"needs three finite numbers (x_km, y_km, alt_m), got {point!r}")
    return p


def find_route(
    env: Environment, *, start: np.ndarray | None = None, target: np.ndarray | None = None,
    grow_km: float | None = None,
) -> FoundRoute:  # fmt: skip
    """The route from ``start`` to ``target`` (3D points, default ``env.start``,
    ``env.target``) found on the passable raster (see the module docstring): the first of the
    grown and the ungrown rasters that joins the ends, or the raster grown by ``grow_km``."""
    start, target = _end(start, env.start, "start"), _end(target, env.target, "target")
    for name, p in (("start", start), ("target", target)):
        reason = end_blocker(env, p, name)
        if reason is not None:
            raise PlanInfeasible(reason)
    ends = [grid_position(env, p[:2]) for p in (start, target)]
    cells = [tuple(grid_cell(e)) for e in ends]
    grows = (safe_growth_km(env), 0.0) if grow_km is None else (float(grow_km),)
    is_open, grow = _joining_raster(env, cells, grows)
    limits = Limits.of(env)
    cut = max(grow, 0.5 * env.resolution_km) / 2
    best, expanded, steep_cells = None, 0, None
    for detour in range(1 + PITCH_DETOURS):
        path, n = any_angle_path(is_open, *ends)
        expanded += n
        if path is None:  # the detours cut the ends apart
            break
        route = lift_route(rounded_path(grid_km(env, path), limits.max_yaw_rad, cut), start,
                           target, limits)  # fmt: skip
        violations = check_route(route, limits)
        if violations:  # ranked by the exact checks, the route as it is among the candidates
            route = repair_route(route, limits)
            violations = check_route(route, limits)
        found = FoundRoute(route, grid_cell(path), expanded, grow, violations)
        if best is None or _rank(found) < _rank(best):
            best = found
        steep = [v.segment for v in violations if v.kind == "pitch"]
        if not steep or len(steep) < len(violations):
            break
        steep_cells = _steep_cells(env) if steep_cells is None else steep_cells
        reach = env.resolution_km * 2.0**detour
        is_open &= ~(_cells_near(env, route, np.array(steep), reach) & steep_cells)
        for cell in cells:
            is_open[cell] = True
    assert best is not None  # the ends share a component: the first search finds a path
    return dataclasses.replace(best, expanded=expanded)


def _joining_raster(
    env: Environment, cells: list[tuple[int, int]], grows: tuple[float, ...]
) -> tuple[np.ndarray, float]:
    """The first of the passable rasters grown by ``grows`` (the ends' ``cells`` open: their
    own test is exact, :func:`end_blocker`) whose open cells join the ends, with its growth;
    :class:`PlanInfeasible` naming the widest gap when none does."""
    for grow in grows:
        is_open = passable_cells(env, grow)
        for cell in cells:
            is_open[cell] = True
        labels, _ = ndimage.label(is_open, structure=FOUR_CONNECTED)
        if labels[cells[0]] == labels[cells[1]]:
            return is_open, grow
    gap = widest_gap(env, closures(env, core=True), cells[0], cells[1])
    raise PlanInfeasible(gap_reason(gap, env.resolution_km, env.vehicle.safety_km))


def _rank(found: FoundRoute) -> tuple[int, float]:
    """Violations other than pitch, then the pitch excess (deg)."""
    pitch = [v.value - v.limit for v in found.violations if v.kind == "pitch"]
    return len(found.violations) - len(pitch), float(sum(pitch))


def _steep_cells(env: Environment) -> np.ndarray:
    """``(ny, nx)`` bool: the cells where the terrain slopes more steeply than the pitch
    limit."""
    gy, gx = np.gradient(env.terrain.values, env.resolution_km * 1e3)
    return np.hypot(gx, gy) > np.tan(env.vehicle.max_pitch_rad)


def _cells_near(
    env: Environment, route: np.ndarray, segments: np.ndarray, reach_km: float
) -> np.ndarray:
    """``(ny, nx)`` bool: the cells within ``reach_km`` of the ground track of ``segments`` of
    ``route`` (sampled every half cell: these cells only steer the next search)."""
    a, b = route[segments, :2], route[segments + 1, :2]
    n = int(np.ceil(np.hypot(*(b - a).T).max() / (0.5 * env.resolution_km))) + 1
    t = np.linspace(0.0, 1.0, n)[None, :, None]
    cells = grid_cell(grid_position(env, a[:, None] + t * (b - a)[:, None])).reshape(-1, 2)
    shape = (len(env.dataset["y"]), len(env.dataset["x"]))
    under = np.zeros(shape, dtype=bool)
    inside = (cells >= 0).all(axis=1) & (cells < shape).all(axis=1)
    under[cells[inside, 0], cells[inside, 1]] = True
    return ndimage.distance_transform_edt(~under, sampling=env.resolution_km) <= reach_km
