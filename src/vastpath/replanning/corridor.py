"""Layer-1 repair: the map's probabilities recomputed where cells changed, the remaining
heading sequence kept or planned again from the current ring."""

from __future__ import annotations

import dataclasses

import numpy as np

from vastpath.env.environment import Environment
from vastpath.env.sampling import nearest_index
from vastpath.errors import InputError, PlanInfeasible
from vastpath.layer1.decomposition import subregion_statistics, subregion_sums
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.passability import PassabilityGrid, open_cells, passable_headings
from vastpath.layer1.planners.base import make_result
from vastpath.layer1.probability import is_blocked, selection_probability
from vastpath.layer1.probmap import ProbabilityMap, subregion_labels
from vastpath.layer1.stage import CorridorPlan


@dataclasses.dataclass(frozen=True)
class CorridorRepair:
    """The repaired layer-1 plan and what changed: sub-regions recomputed, the remaining
    sequence before, and whether it was kept or planned again."""

    plan: CorridorPlan
    changed_subregions: np.ndarray
    old_remaining: np.ndarray
    action: str


def repaired_map(
    env: Environment,
    old: ProbabilityMap,
    changed_cells: np.ndarray,
    position_km: np.ndarray,
    labels: np.ndarray | None = None,
) -> tuple[ProbabilityMap, np.ndarray]:
    """``old``'s rings with the Eq. 12 probability recomputed in the sub-regions that hold a
    changed cell, started at ``position_km``; blocking by ``probability.blocked_below``.
    ``labels``: the cells' sub-regions on ``old``'s rings, if known."""
    ds, settings = env.dataset, env.scenario.probability
    x, y = ds["x"].values, ds["y"].values
    if labels is None:
        labels = subregion_labels(x[None, :], y[:, None], old.edges_km, old.sectors)
    changed = np.unique(labels[changed_cells & (labels >= 0)])
    P, stats = old.P.copy(), {k: v.copy() for k, v in old.stats.items()}
    if len(changed):
        rows = np.flatnonzero(np.isin(labels, changed).any(axis=1))
        slab = ds.isel(y=slice(int(rows[0]), int(rows[-1]) + 1))
        sums = subregion_sums(slab, old.edges_km, old.sectors, settings)[:, changed]
        new_stats = subregion_statistics(sums)
        parts = (new_stats[k] for k in ("free_fraction", "Pe", "Pv", "Pw"))
        P[changed] = selection_probability(*parts, settings.weights)
        for k, v in new_stats.items():
            if k in stats:
                stats[k][changed] = v
    blocked = is_blocked(P, settings.blocked_below)
    prob_map = ProbabilityMap(old.edges_km, old.sectors, P, blocked, position_km, stats)
    blocked[prob_map.start_subregion] = False  # the UAV is there already
    return dataclasses.replace(prob_map, blocked=blocked), changed


def _grid(
    env: Environment, prob_map: ProbabilityMap, is_open: np.ndarray, labels: np.ndarray
) -> PassabilityGrid:
    """:meth:`PassabilityGrid.build` with the sub-region labels already computed."""
    ds = env.dataset
    x, y = ds["x"].values, ds["y"].values
    reach = env.vehicle.safety_km + env.resolution_km
    ends = np.zeros(labels.shape, dtype=bool)
    for px, py in (prob_map.start_km, (0.0, 0.0)):
        ends |= np.hypot(x[None, :] - px, y[:, None] - py) <= reach

    def cell(px: float, py: float) -> tuple[int, int]:
        return int(nearest_index(y, py)), int(nearest_index(x, px))

    return PassabilityGrid(is_open | ends, labels, ends, cell(*prob_map.start_km), cell(0.0, 0.0))


def kept_corridor(env: Environment, old: CorridorPlan, position_km: np.ndarray) -> CorridorRepair:
    """The plan's own corridor from the current position's sub-region on, its map not
    recomputed: the layer-1 record of a replan whose route did not need layer 1 (the complete
    finder's, :func:`~vastpath.replanning.driver.replan`). Action ``not needed``."""
    prob_map = dataclasses.replace(old.prob_map, start_km=np.asarray(position_km, dtype=float))
    seq = np.asarray(old.heading.sequence)
    here = np.flatnonzero(seq == prob_map.start_subregion)
    remaining = seq[int(here[0]) :] if len(here) else seq[-1:]
    objective = HeadingObjective.from_settings(prob_map, env.scenario.planner.heading)
    heading = make_result(objective, remaining, 0, "kept")
    cp = CorridorPlan(heading, prob_map, heading.corridor(prob_map), old.impassable,
                      old.passable, "kept")  # fmt: skip
    return CorridorRepair(cp, np.zeros(0, dtype=np.int64), remaining, "not needed")


def repair_corridor(
    env: Environment,
    old: CorridorPlan,
    changed_cells: np.ndarray,
    position_km: np.ndarray,
    rng: np.random.Generator,
) -> CorridorRepair:
    """Layer 1 from the current ring (see the module docstring). Raises
    :class:`~vastpath.errors.PlanInfeasible` when no heading sequence is left."""
    ds, pm_old = env.dataset, old.prob_map
    x, y = ds["x"].values, ds["y"].values
    labels = subregion_labels(x[None, :], y[:, None], pm_old.edges_km, pm_old.sectors)
    prob_map, changed = repaired_map(env, pm_old, changed_cells, position_km, labels)
    seq = np.asarray(old.heading.sequence)
    here = np.flatnonzero(seq == prob_map.start_subregion)
    remaining = seq[int(here[0]) :] if len(here) else np.zeros(0, dtype=np.int64)
    settings = env.scenario.planner.heading
    band_top = env.vehicle.band.limits(env.terrain.values)[1]
    is_open = open_cells(env.dataset, env.cylinders, env.vehicle.safety_km, band_top)
    grid = _grid(env, prob_map, is_open, labels)
    untouched = len(remaining) and not np.isin(remaining, changed).any()
    if (
        untouched
        and not prob_map.blocked[remaining].any()
        and (grid.first_unreached(remaining) is None)
    ):
        objective = HeadingObjective.from_settings(prob_map, settings)
        heading = make_result(objective, remaining, 0, "kept")
        cp = CorridorPlan(heading, prob_map, heading.corridor(prob_map), (), True, "kept")
        return CorridorRepair(cp, changed, remaining, "kept")
    exact = settings.model_copy(update={"method": "exact"})
    try:
        found = passable_headings(prob_map, grid, exact, rng)
    except InputError as err:
        if err.field != "map":
            raise
        raise PlanInfeasible(f"replan, layer 1: {err.problem}") from None
    cp = CorridorPlan(found.heading, found.prob_map, found.heading.corridor(found.prob_map),
                      tuple(found.impassable), found.passable, "replanned (exact)")  # fmt: skip
    return CorridorRepair(cp, changed, remaining, "replanned")
