"""The replan: updates applied, the start moved to the current position, both layers
repaired (the module docstring of :mod:`vastpath.replanning`)."""

from __future__ import annotations

import dataclasses
import time
from typing import Any

import numpy as np

from vastpath.env.environment import Environment
from vastpath.errors import InputError, PlanInfeasible
from vastpath.finder import find_route
from vastpath.layer1.stage import CorridorPlan
from vastpath.layer2.constraints import Limits, Violation, check_route
from vastpath.layer2.cost import RouteCost
from vastpath.layer2.metrics import route_metrics
from vastpath.optim.result import OptimizeResult
from vastpath.pipeline import PlanResult
from vastpath.refine import refine_route
from vastpath.replanning.apply import apply_updates
from vastpath.replanning.corridor import kept_corridor, repair_corridor
from vastpath.replanning.result import ReplanResult, plan_result
from vastpath.replanning.updates import Update
from vastpath.replanning.warm_start import lead_out, warm_iterations, warm_route
from vastpath.rng import RngLike, as_generator
from vastpath.scenario import Scenario


def split_route(route: np.ndarray, position: int | np.ndarray) -> np.ndarray:
    """The flown part of ``route``: waypoints up to waypoint index ``position``, or, for a 3D
    point, the waypoints before the segment nearest it (horizontally) and the point itself."""
    route = np.asarray(route, dtype=float)
    if isinstance(position, int | np.integer):
        i = int(position)
        if not 0 <= i < len(route) - 1:
            raise InputError("position", f"waypoint {i} is not in 0..{len(route) - 2}")
        return route[: i + 1].copy()
    p = np.asarray(position, dtype=float)
    a, b = route[:-1, :2], route[1:, :2]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p[:2] - a, ab) / np.maximum((ab**2).sum(1), 1e-24), 0, 1)
    d = np.hypot(*(a + t[:, None] * ab - p[:2]).T)
    k = int(np.argmin(d))
    if np.hypot(*p[:2]) < 1e-9:
        raise InputError("position", "the position is the target: nothing is left to plan")
    return np.vstack([route[: k + 1], p[None]])


def _check_position(env: Environment, p: np.ndarray) -> None:
    if np.hypot(*p[:2]) > env.radius_km:
        raise InputError("position", f"({p[0]:.1f}, {p[1]:.1f}) km lies outside the airspace")
    lo, hi = (float(v) for v in env.vehicle.band.limits(np.asarray(env.terrain(p[0], p[1]))))
    if not lo - 1e-6 <= p[2] <= hi + 1e-6:
        band = f"({lo:.0f}-{hi:.0f})"
        raise InputError("position", f"altitude {p[2]:.0f} m is outside the Eq. 28 band {band}")


@dataclasses.dataclass(frozen=True)
class _Layer2:
    """The remaining route's search: the repaired route, the searched one, the optimiser's
    result, the cost and limits it was checked with, the whole route's violations from the
    current position on, and which searches ran."""

    route: np.ndarray
    searched: np.ndarray
    optimisation: Any
    cost: RouteCost
    final: Limits
    violations: list[Violation]
    label: str


def scenario_started_at(scenario: Scenario, here: np.ndarray) -> Scenario:
    """``scenario`` with its start at ``here`` ``(x_km, y_km, alt_m)``."""
    air = scenario.airspace.model_copy(
        update={
            "start_km": (float(here[0]), float(here[1])),
            "start_latlon": None,
            "start_alt_m": float(here[2]),
        }
    )
    return scenario.model_copy(update={"airspace": air})


def _started_at(env: Environment, here: np.ndarray) -> Environment:
    """``env`` with its scenario's and its own start moved to the current position ``here``."""
    return dataclasses.replace(env, scenario=scenario_started_at(env.scenario, here),
                               start=here.copy())  # fmt: skip


def _complete_remaining(env: Environment, flown: np.ndarray) -> _Layer2 | None:
    """The remaining route by the complete finder from the current position
    (:func:`~vastpath.finder.find_route`), led out of the flown heading (:func:`lead_out`)
    and refined with that heading kept (:func:`~vastpath.refine.refine_route`); None unless
    the whole route is safe from the current position on (then no layer-1 repair and no
    search is needed), or when the finder proves no passage (the search then tries)."""
    prev = flown[-2] if len(flown) > 1 else None
    final = Limits.of(env)
    cost = RouteCost.of(env.start, env.target, final, env.scenario.planner.route)
    try:
        found = find_route(env)
    except PlanInfeasible:
        return None
    route = found.route if prev is None else lead_out(found.route, prev, final)
    route = refine_route(route, final, cost, prev)
    junction = len(flown) - 1
    full = np.vstack([flown[:-1], route])
    violations = [v for v in check_route(full, final) if v.segment >= junction]
    if violations:
        return None
    nothing = OptimizeResult.without_search(cost(route[None])[0],
                                            "no search: the complete finder's route")
    return _Layer2(route, found.route, nothing, cost, final, [], "complete finder, refined")


def _search_remaining(
    env: Environment,
    corridor_plan: CorridorPlan,
    flown: np.ndarray,
    remaining_old: np.ndarray,
    rng: np.random.Generator,
    iterations: int | None,
) -> _Layer2:
    """Layer 2 from the current position: the warm start, and, when its route is not safe
    (and ``iterations`` is not fixed), the rest of the budget seeded by that route."""
    prev = flown[-2] if len(flown) > 1 else None
    junction = len(flown) - 1
    label = "warm"
    n_warm = iterations or warm_iterations(env.scenario.planner.route.iterations)
    for budget in (n_warm, max(1, env.scenario.planner.route.iterations - n_warm)):
        route_new, searched, opt, cost, final = warm_route(env, corridor_plan, remaining_old,
                                                           rng, budget, prev)  # fmt: skip
        full = np.vstack([flown[:-1], route_new])
        violations: list[Violation] = [v for v in check_route(full, final) if v.segment >= junction]
        if not violations or iterations is not None:
            break
        label = "warm, then the rest of the budget"  # not safe: search on from this route
        remaining_old = route_new
    return _Layer2(route_new, searched, opt, cost, final, violations, label)


def replan(
    result: PlanResult,
    position: int | np.ndarray,
    updates: list[Update] | None = None,
    rng: RngLike = None,
    *,
    iterations: int | None = None,
) -> ReplanResult:
    """Replan ``result`` (a two-layer plan) from ``position`` (a waypoint index of its route,
    or a 3D local point ``(x_km, y_km, alt_m)``) after ``updates``; ``rng`` defaults to the
    plan's seed. The complete finder's route from the position, refined with the flown heading
    kept, is taken when it is safe (:func:`_complete_remaining`); otherwise both layers are
    repaired and searched. ``iterations`` fixes the warm start's layer-2 budget (and skips the
    finder)."""
    if result.corridor_plan is None:
        raise InputError("plan", "replanning needs a two-layer plan (it has no corridor)")
    t0 = time.perf_counter()
    updates = list(updates or [])
    gen_l1, gen_l2 = as_generator(result.seed if rng is None else rng).spawn(2)
    flown = split_route(result.route, position)
    here = flown[-1]
    env, changed_cells = apply_updates(result.env, updates)
    _check_position(env, here)
    env = _started_at(env, here)
    t_env = time.perf_counter()
    fast = _complete_remaining(env, flown) if iterations is None else None
    t_fast = time.perf_counter()
    repair = kept_corridor(env, result.corridor_plan, here[:2]) if fast else repair_corridor(
        env, result.corridor_plan, changed_cells, here[:2], gen_l1)  # fmt: skip
    t_l1 = time.perf_counter()
    rest = result.route[len(flown) - (1 if isinstance(position, int | np.integer) else 2) + 1 :]
    remaining_old = np.vstack([here[None], rest])
    l2 = fast or _search_remaining(env, repair.plan, flown, remaining_old, gen_l2, iterations)
    remaining_terms = {k: float(v[0]) for k, v in l2.cost.terms(l2.route[None]).items()}
    full = np.vstack([flown[:-1], l2.route])
    full_cost = dataclasses.replace(l2.cost, start=full[0])
    terms = {k: float(v[0]) for k, v in full_cost.terms(full[None]).items()}
    t_end = time.perf_counter()
    timings = {"environment": t_env - t0, "finder": t_fast - t_env, "layer1": t_l1 - t_fast,
               "layer2": t_end - t_l1, "total": t_end - t0}  # fmt: skip
    searched_full = np.vstack([flown[:-1], l2.searched])
    junction = len(flown) - 1
    plan = plan_result(
        method="two-layer (replan)", optimiser=l2.optimisation.method, seed=result.seed,
        route=full, decision_waypoints=len(l2.searched) - 2, searched=searched_full,
        terms=terms, metrics=route_metrics(full, env.cylinders), violations=l2.violations,
        optimisation=l2.optimisation, timings_s=timings, env=env, corridor_plan=repair.plan,
        searched_violations=lambda: [
            v for v in check_route(searched_full, l2.final) if v.segment >= junction
        ],
    )  # fmt: skip
    return ReplanResult(plan, flown, l2.route, remaining_terms, repair, updates, timings,
                        l2.label)  # fmt: skip
