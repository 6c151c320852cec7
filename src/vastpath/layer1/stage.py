"""The layer-1 stage (Sec. 3.2-3.3): the probability map, the heading sequence and its
corridor, with the passability replanning (:mod:`vastpath.layer1.passability`) and the
decomposition's adaptations when no corridor passes; :class:`CorridorPlan` is what layer 1
hands to layer 2. What a replan needs of layer 1 is here too: the map repaired where cells
changed (:func:`repaired_map`), the headings from the UAV's ring (:func:`headings_from_ring`)
and a plan of a recorded sequence (:func:`map_of`, :func:`corridor_of`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from vastpath.env.environment import Environment
from vastpath.errors import InputError, PlanInfeasible
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.decomposition import build_map, subregion_statistics, subregion_sums
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.passability import (
    PassabilityGrid,
    open_cells,
    passable_headings,
    zone_cells,
)
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.planners.base import make_result
from vastpath.layer1.probability import is_blocked, selection_probability
from vastpath.layer1.probmap import ProbabilityMap, grid_labels
from vastpath.scenario import Decomposition


@dataclass(frozen=True)
class CorridorPlan:
    """What layer 1 hands to layer 2: the heading plan, the map it was planned on (blocked
    sub-regions included), its corridor, the sub-regions the passability check found impassable,
    whether the corridor passes (None: not checked) and the adaptation that made it pass."""

    heading: HeadingResult
    prob_map: ProbabilityMap
    corridor: Corridor
    impassable: tuple[int, ...]
    passable: bool | None
    adaptation: str


def adapted_decompositions(dec: Decomposition) -> list[tuple[str, Decomposition]]:
    """The ring/sector settings tried in turn when no corridor passes (vastpath deviations
    from the paper, ``planner.adapt_corridor``): as configured; rings half as wide, so that a
    narrow band cannot hide on a ring edge; the outermost sector count dropped, so that one
    move of Eq. 11 turns twice as far; both."""
    finer = dec.model_copy(
        update={"min_ring_km": dec.min_ring_km / 2, "max_ring_km": dec.max_ring_km / 2}
    )
    variants = [("as configured", dec), ("finer rings", finer)]
    if len(dec.sectors) > 1:
        coarse = dec.sectors[:-1]
        variants.append(("coarser outer sectors", dec.model_copy(update={"sectors": coarse})))
        variants.append(
            ("finer rings, coarser outer sectors", finer.model_copy(update={"sectors": coarse}))
        )
    return variants


def find_corridor(env: Environment, rng: np.random.Generator) -> CorridorPlan:
    """The layer-1 stage: map, headings and, with ``planner.passable_corridor``, the
    passability replanning; when no corridor passes and ``planner.adapt_corridor`` is on, the
    :func:`adapted_decompositions` in turn. Without any passable corridor the first plan is
    kept (``passable = False``) and layer 2's exact checks judge the route.

    Raises :class:`~vastpath.errors.PlanInfeasible` when no heading sequence exists at all.
    """
    scenario, planner = env.scenario, env.scenario.planner
    try:
        if not planner.passable_corridor:
            prob_map = build_map(env.dataset, scenario)
            heading = plan_headings(prob_map, planner.heading, rng)
            return CorridorPlan(heading, prob_map, heading.corridor(prob_map), (), None, "off")
        is_open = _open_cells(env)
        variants = adapted_decompositions(scenario.decomposition)
        first: CorridorPlan | None = None
        for name, dec in variants if planner.adapt_corridor else variants[:1]:
            prob_map = build_map(env.dataset, scenario.model_copy(update={"decomposition": dec}))
            grid = PassabilityGrid.build(env.dataset, prob_map, is_open, env.vehicle.safety_km)
            found = passable_headings(prob_map, grid, planner.heading, rng)
            plan = CorridorPlan(
                found.heading, found.prob_map, found.heading.corridor(found.prob_map),
                tuple(found.impassable), found.passable, name,
            )  # fmt: skip
            if found.passable:
                return plan
            first = first or plan
        assert first is not None
        return first
    except InputError as err:
        if err.field != "map":
            raise
        raise PlanInfeasible(f"layer 1: {err.problem}") from None


def _open_cells(env: Environment) -> np.ndarray:
    """``(ny, nx)`` bool: the cells a corridor may use: those the band can cross
    (:func:`open_cells`) that no zone closes (:func:`zone_cells`)."""
    band_top = env.vehicle.band.limits(env.terrain.values)[1]
    band_open = open_cells(env.dataset, env.cylinders, env.vehicle.safety_km, band_top)
    return band_open & ~zone_cells(env)


def cell_labels(env: Environment, prob_map: ProbabilityMap) -> np.ndarray:
    """``(ny, nx)``: the sub-region of each cell of ``env``'s raster on ``prob_map``'s rings
    (-1 outside the disc)."""
    ds = env.dataset
    return grid_labels(ds["x"].values, ds["y"].values, prob_map.edges_km, prob_map.sectors)


def repaired_map(
    env: Environment,
    old: ProbabilityMap,
    changed_cells: np.ndarray,
    position_km: np.ndarray,
    labels: np.ndarray | None = None,
) -> tuple[ProbabilityMap, np.ndarray]:
    """``old``'s rings with the Eq. 12 probability recomputed in the sub-regions that hold a
    changed cell (``changed_cells (ny, nx)`` bool), started at ``position_km``; blocking by
    ``probability.blocked_below``. Returns the map and the recomputed sub-regions.
    ``labels``: :func:`cell_labels` of ``old``, if known."""
    ds, settings = env.dataset, env.scenario.probability
    if labels is None:
        labels = cell_labels(env, old)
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


def map_of(env: Environment, adaptation: str) -> ProbabilityMap:
    """The probability map of ``env``'s scenario on the decomposition named ``adaptation`` by
    :func:`adapted_decompositions` (as configured for any other name)."""
    dec = dict(adapted_decompositions(env.scenario.decomposition)).get(
        adaptation, env.scenario.decomposition
    )
    return build_map(env.dataset, env.scenario.model_copy(update={"decomposition": dec}))


def corridor_of(
    env: Environment, prob_map: ProbabilityMap, sequence: np.ndarray, *, evaluations: int = 0,
    method: str = "kept", impassable: tuple[int, ...] = (), passable: bool | None = None,
    adaptation: str = "kept",
) -> CorridorPlan:  # fmt: skip
    """The layer-1 plan of a given heading ``sequence`` on ``prob_map``: its objective J
    (Eq. 13-16, the scenario's heading settings) and corridor, with what is recorded of how it
    was found."""
    objective = HeadingObjective.from_settings(prob_map, env.scenario.planner.heading)
    heading = make_result(objective, np.asarray(sequence, dtype=np.int64), evaluations, method)
    return CorridorPlan(heading, prob_map, heading.corridor(prob_map), tuple(impassable),
                        passable, adaptation)  # fmt: skip


def headings_from_ring(
    env: Environment, prob_map: ProbabilityMap, remaining: np.ndarray, rng: np.random.Generator,
    *, keep: bool = True, labels: np.ndarray | None = None,
) -> CorridorPlan:  # fmt: skip
    """Layer 1 from ``prob_map``'s start (the UAV's ring): the ``remaining`` sequence kept
    (adaptation ``kept``) when ``keep``, it is not empty, none of it is blocked and its corridor
    passes the open cells (:func:`_open_cells`, zones closed as in :func:`find_corridor`);
    else the exact heading planner with the passability replanning (``replanned (exact)``).
    ``labels``: :func:`cell_labels`, if known. Raises :class:`~vastpath.errors.PlanInfeasible`
    when no heading sequence is left."""
    remaining = np.asarray(remaining, dtype=np.int64)
    grid = PassabilityGrid.build(env.dataset, prob_map, _open_cells(env), env.vehicle.safety_km,
                                 labels)  # fmt: skip
    if (keep and len(remaining) and not prob_map.blocked[remaining].any()
            and grid.first_unreached(remaining) is None):  # fmt: skip
        return corridor_of(env, prob_map, remaining, passable=True)
    exact = env.scenario.planner.heading.model_copy(update={"method": "exact"})
    try:
        found = passable_headings(prob_map, grid, exact, rng)
    except InputError as err:
        if err.field != "map":
            raise
        raise PlanInfeasible(f"replan, layer 1: {err.problem}") from None
    return CorridorPlan(found.heading, found.prob_map, found.heading.corridor(found.prob_map),
                        tuple(found.impassable), found.passable, "replanned (exact)")  # fmt: skip
