"""The layer-1 stage (Sec. 3.2-3.3): the probability map, the heading sequence and its
corridor, with the passability replanning (:mod:`vastpath.layer1.passability`) and the
decomposition's adaptations when no corridor passes; :class:`CorridorPlan` is what layer 1
hands to layer 2."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vastpath.env.environment import Environment
from vastpath.errors import InputError, PlanInfeasible
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.decomposition import build_map
from vastpath.layer1.passability import (
    PassabilityGrid,
    open_cells,
    passable_headings,
    zone_cells,
)
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.probmap import ProbabilityMap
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
        band_top = env.vehicle.band.limits(env.terrain.values)[1]
        is_open = open_cells(env.dataset, env.cylinders, env.vehicle.safety_km, band_top)
        is_open &= ~zone_cells(env)
        variants = adapted_decompositions(scenario.decomposition)
        first: CorridorPlan | None = None
        for name, dec in variants if planner.adapt_corridor else variants[:1]:
            prob_map = build_map(env.dataset, scenario.model_copy(update={"decomposition": dec}))
            grid = PassabilityGrid.build(
                env.dataset, prob_map, is_open, env.vehicle.safety_km
            )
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
