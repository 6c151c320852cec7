"""A ``plan.json`` read back as a plan to replan from."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from vastpath.env.environment import Environment
from vastpath.errors import InputError
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.passability import CorridorPlan, adapted_decompositions
from vastpath.layer1.planners.base import make_result
from vastpath.pipeline import PlanResult
from vastpath.replanning.result import plan_result


def corridor_plan_from_json(env: Environment, data: dict[str, Any]) -> CorridorPlan:
    """The layer-1 plan of a ``plan.json`` on ``env``: the map rebuilt with the decomposition
    the plan used (its ``adaptation``), the recorded blocks and the recorded sequence."""
    from vastpath.layer1.decomposition import build_map

    h = data.get("heading")
    if not h:
        raise InputError("plan.json", "has no heading section (not a two-layer plan)")
    variants = dict(adapted_decompositions(env.scenario.decomposition))
    dec = variants.get(h.get("adaptation"), env.scenario.decomposition)
    prob_map = build_map(env.dataset, env.scenario.model_copy(update={"decomposition": dec}))
    blocked = prob_map.blocked.copy()
    impassable = h.get("impassable", h.get("blocked_impassable", []))  # the old key still read
    blocked[np.asarray(impassable, dtype=np.int64)] = True
    prob_map = dataclasses.replace(prob_map, blocked=blocked)
    seq = np.asarray(h["sequence"], dtype=np.int64)
    if seq.max(initial=0) >= prob_map.n_subregions:
        raise InputError("plan.json", "its heading sequence does not fit the scenario's map")
    objective = HeadingObjective.from_settings(prob_map, env.scenario.planner.heading)
    heading = make_result(objective, seq, int(h.get("evaluations", 0)), str(h.get("method", "")))
    return CorridorPlan(heading, prob_map, heading.corridor(prob_map),
                        tuple(impassable), h.get("passable"),
                        str(h.get("adaptation", "")))  # fmt: skip


def plan_from_json(env: Environment, data: dict[str, Any]) -> PlanResult:
    """A :class:`PlanResult` good enough to replan from: route, seed and corridor of a
    ``plan.json`` planned on ``env``'s scenario."""
    from vastpath.optim.result import OptimizeResult

    wps = data.get("waypoints") or []
    if len(wps) < 2:
        raise InputError("plan.json", "has no route (an infeasible plan cannot be replanned)")
    try:
        route = np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in wps], dtype=float)
    except (KeyError, TypeError, ValueError):
        raise InputError("plan.json", "waypoints need x_km, y_km and alt_m") from None
    if not np.all(np.isfinite(route)):
        raise InputError("plan.json", "waypoints hold non-finite values")
    opt = OptimizeResult(x=np.zeros(0), f=float("nan"), nfev=0, nit=0, history=np.zeros(0),
                         history_nfev=np.zeros(0, dtype=np.int64), method="")  # fmt: skip
    seed = data.get("seed")
    return plan_result(
        method=str(data.get("method", "two-layer")), optimiser=str(data.get("optimiser", "")),
        seed=seed if isinstance(seed, int) else None, route=route, decision_waypoints=0,
        searched=route, terms={}, metrics={}, violations=[], optimisation=opt, timings_s={},
        env=env, corridor_plan=corridor_plan_from_json(env, data),
        searched_violations=lambda: [],
    )  # fmt: skip
