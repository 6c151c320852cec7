"""A ``plan.json`` (:class:`~vastpath.planfile.PlanFile`) read back as a plan to replan from."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from vastpath.env.environment import Environment
from vastpath.errors import InputError
from vastpath.layer1.stage import CorridorPlan, corridor_of, map_of
from vastpath.pipeline import PlanResult
from vastpath.planfile import PlanFile, plan_file_of
from vastpath.replanning.result import plan_result


def _plan_file(plan: PlanFile | Mapping[str, Any]) -> PlanFile:
    return plan if isinstance(plan, PlanFile) else plan_file_of(plan)


def corridor_plan_from_json(env: Environment, plan: PlanFile | Mapping[str, Any]) -> CorridorPlan:
    """The layer-1 plan of a ``plan.json`` (validated if given as data) on ``env``: the map
    rebuilt with the decomposition the plan used (its ``adaptation``), the recorded
    impassable sub-regions blocked and the recorded sequence."""
    h = _plan_file(plan).heading
    if h is None:
        raise InputError("plan.heading", "is missing (not a two-layer plan)")
    prob_map = map_of(env, h.adaptation)
    for name, indices in (("sequence", h.sequence), ("impassable", h.impassable)):
        beyond = [i for i, k in enumerate(indices) if k >= prob_map.n_subregions]
        if beyond:
            raise InputError(f"plan.heading.{name}[{beyond[0]}]",
                             f"is no sub-region of the scenario's map "
                             f"({prob_map.n_subregions} sub-regions)")  # fmt: skip
    blocked = prob_map.blocked.copy()
    blocked[np.asarray(h.impassable, dtype=np.int64)] = True
    prob_map = dataclasses.replace(prob_map, blocked=blocked)
    return corridor_of(env, prob_map, h.sequence, evaluations=h.evaluations, method=h.method,
                       impassable=tuple(h.impassable), passable=h.passable,
                       adaptation=h.adaptation)  # fmt: skip


def plan_from_json(env: Environment, plan: PlanFile | Mapping[str, Any]) -> PlanResult:
    """A :class:`PlanResult` good enough to replan from: route, seed and corridor of a
    ``plan.json`` (validated if given as data) planned on ``env``'s scenario."""
    from vastpath.optim.result import OptimizeResult

    plan = _plan_file(plan)
    if len(plan.waypoints) < 2:
        raise InputError("plan.waypoints", "hold no route (an infeasible plan cannot be replanned)")
    route = plan.route()
    opt = OptimizeResult.without_search(float("nan"), "read from a plan file: no search was run")
    return plan_result(
        method=plan.method or "two-layer", optimiser=plan.optimiser, seed=plan.seed,
        route=route, decision_waypoints=0, searched=route, terms={}, metrics={}, violations=[],
        optimisation=opt, timings_s={}, env=env, corridor_plan=corridor_plan_from_json(env, plan),
        searched_violations=lambda: [],
    )  # fmt: skip
