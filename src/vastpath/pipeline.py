"""The whole planner as stages: environment -> layer 1 (corridor) -> layer 2 (3D route).

Every command goes through the same stages, so one scenario and seed give one corridor:
:func:`prepare_environment` builds the typed environment once, :func:`plan_corridor` plans the
heading sequence (the map, the passability check and its adaptations), :func:`plan_route`
places the waypoints, repairs and checks the route exactly and decides its ``status``.
``plan(scenario, "two-layer")`` is the paper's method (Sec. 3.1, Fig. 2); ``"direct-amdbo"``
and ``"direct-dbo"`` are the Sec. 4.3.2 baselines: the same cost and budget, waypoints anywhere
in the airspace.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from vastpath.atomic import json_text
from vastpath.env.ends import require_open_ends
from vastpath.env.environment import Environment, prepare_environment
from vastpath.env.obstacles import Cylinders
from vastpath.errors import InputError, PlanInfeasible
from vastpath.finder import FoundRoute, find_route
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.planners import HeadingResult
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.layer1.stage import CorridorPlan, find_corridor
from vastpath.layer2.constraints import Limits, Violation, check_route, count_kinds
from vastpath.layer2.cost import RouteCost, RouteProblem
from vastpath.layer2.encoding import CorridorEncoding, DirectEncoding
from vastpath.layer2.metrics import route_metrics
from vastpath.layer2.repair import repair_route
from vastpath.optim import OptimizeResult, minimize
from vastpath.refine import refine_route
from vastpath.rng import RngLike, as_generator
from vastpath.scenario import Scenario

__all__ = [
    "METHODS",
    "STATUSES",
    "CorridorPlan",
    "Environment",
    "PlanResult",
    "plan",
    "plan_corridor",
    "plan_route",
    "prepare_environment",
    "stage_generators",
]

METHODS = {"two-layer": None, "direct-amdbo": "amdbo", "direct-dbo": "dbo"}
"""Planner name -> layer-2 optimiser of the direct baselines (two-layer: the scenario's)."""

STATUSES = ("safe", "unsafe", "infeasible")
"""A plan's outcome: ``safe`` (the exact checks find no violation), ``unsafe`` (a route, with
its violations) or ``infeasible`` (no route; :class:`~vastpath.errors.PlanInfeasible`)."""

Progress = Callable[[float, float], None]
"""``progress(fraction, best_cost)`` after every layer-2 iteration: the fraction of the
search done under its budget (iterations or evaluations, :meth:`Termination.progress
<vastpath.optim.termination.Termination.progress>`), 1 when it stops."""


@dataclass(frozen=True)
class PlanResult:
    """Everything a plan produced; :meth:`to_json_dict` is the public ``plan.json``.

    ``route`` ``(N, 3)`` holds the waypoints ``(x_km, y_km, alt_m)`` from start to target;
    ``searched`` the route as the optimiser left it (start, the decision waypoints, target),
    which :func:`repair_route` turned into ``route`` (waypoints pruned while the cost falls,
    corners cut, altitude-envelope waypoints). ``terms`` are the cost terms of ``route``; the
    optimiser's best cost is ``optimisation.f``. ``status`` is ``safe`` exactly when the exact
    checks find no violation of ``route``; ``status_reason`` says why in one line;
    ``searched_violations`` are those of the route before the repair.
    """

    method: str
    optimiser: str
    seed: int | None
    route: np.ndarray
    decision_waypoints: int
    searched: np.ndarray
    terms: dict[str, float]
    metrics: dict[str, float | None]
    violations: list[Violation]
    searched_violations: list[Violation]
    optimisation: OptimizeResult
    timings_s: dict[str, float]
    env: Environment = field(repr=False)
    corridor_plan: CorridorPlan | None = None
    unrefined: np.ndarray | None = None
    """The route before the refine stage (:mod:`vastpath.refine`); None when it was off."""
    route_from: str = "layer 2"
    """Where ``route`` comes from: ``layer 2`` (the search, repaired) or ``complete finder``
    (:func:`with_complete_route`)."""

    @property
    def status(self) -> str:
        return "safe" if not self.violations else "unsafe"

    @property
    def status_reason(self) -> str:
        if not self.violations:
            return "the exact checks find no violation"
        counts = ", ".join(f"{n} {k}" for k, n in count_kinds(self.violations).items() if n)
        reason = f"{len(self.violations)} violations ({counts})"
        cp = self.corridor_plan
        if cp is not None and not cp.passable:
            reason += "; layer 1 found no passable corridor"
        return reason

    @property
    def latlon(self) -> np.ndarray | None:
        return self.env.to_latlon(self.route[:, :2])

    @property
    def dataset(self) -> xr.Dataset:
        """The environment's grids (``env.dataset``)."""
        return self.env.dataset

    @property
    def cylinders(self) -> Cylinders:
        return self.env.cylinders

    @property
    def corridor(self) -> Corridor | None:
        return None if self.corridor_plan is None else self.corridor_plan.corridor

    @property
    def heading(self) -> HeadingResult | None:
        return None if self.corridor_plan is None else self.corridor_plan.heading

    @property
    def prob_map(self) -> ProbabilityMap | None:
        return None if self.corridor_plan is None else self.corridor_plan.prob_map

    @property
    def refined(self) -> bool:
        """Whether the refine stage changed the route."""
        return self.unrefined is not None and not np.array_equal(self.route, self.unrefined)

    @property
    def repaired(self) -> bool:
        """Whether the repair changed the searched route."""
        return not np.array_equal(self.route, self.searched)

    def to_json(self) -> str:
        """The ``plan.json`` text (strict JSON: a non-finite number is written as null)."""
        return json_text(self.to_json_dict())

    def to_json_dict(self) -> dict[str, Any]:
        """The plan as JSON-ready data (the ``plan.json`` layout, :mod:`vastpath.planfile`)."""
        from vastpath.planfile import plan_document

        return plan_document(self).to_json_dict()


# --------------------------------------------------------------------------- stages


def stage_generators(scenario: Scenario, rng: RngLike = None) -> tuple[np.random.Generator, ...]:
    """Independent generators of layer 1 and layer 2, children of ``rng`` (default: the
    scenario's seed): every command draws its corridor from the same layer-1 stream."""
    gen_l1, gen_l2 = as_generator(scenario.planner.seed if rng is None else rng).spawn(2)
    return gen_l1, gen_l2


def _stage_rng(scenario: Scenario, rng: RngLike, stage: int) -> np.random.Generator:
    """``rng`` itself when it is a generator (a stage's, from :func:`stage_generators`), else
    the ``stage``-th child of the seed ``rng`` (None: the scenario's), as :func:`plan` draws."""
    return rng if isinstance(rng, np.random.Generator) else stage_generators(scenario, rng)[stage]


def plan_corridor(env: Environment, rng: RngLike = None) -> CorridorPlan:
    """Layer 1 on ``env``: the probability map, the heading sequence and its corridor, with the
    passability check and its adaptations when ``planner.passable_corridor`` is on. ``rng``: a
    generator, or a seed (None: the scenario's ``planner.seed``) whose layer-1 child
    (:func:`stage_generators`) it draws from, so that the corridor is :func:`plan`'s."""
    return find_corridor(env, _stage_rng(env.scenario, rng, 0))


def _minimize(
    problem: RouteProblem,
    optimiser: str,
    scenario: Scenario,
    rng: np.random.Generator,
    max_evals: int | None,
    progress: Progress | None,
) -> OptimizeResult:
    """The layer-2 search, from its encoding's initial population (the direct methods start
    around the straight line)."""
    settings = scenario.planner.route
    callback = None if progress is None else (lambda _nit, best, done: progress(done, best))
    init = problem.encoding.initial_population(settings.population, rng)
    return minimize(
        problem,
        optimiser,
        bounds=problem.bounds,
        pop_size=settings.population,
        max_iter=None if max_evals else settings.iterations,
        max_evals=max_evals,
        rng=rng,
        callback=callback,
        init=init,
    )


# --------------------------------------------------------------------------- layer 2


def plan_route(
    env: Environment,
    corridor_plan: CorridorPlan | None,
    rng: RngLike = None,
    progress: Progress | None = None,
    *,
    method: str = "two-layer",
    max_evals: int | None = None,
    refine: bool | None = None,
    seed: int | None = None,
) -> PlanResult:
    """Layer 2 on ``env``: waypoints in the corridor (``corridor_plan``; None for the direct
    methods), searched by the optimiser, repaired, refined (:func:`~vastpath.refine.
    refine_route`, unless ``refine`` is False; None: ``planner.route.refine``), then checked
    exactly over every cylinder. ``rng``: a generator, or a seed (None: the scenario's) whose
    layer-2 child it draws from, as :func:`plan` does; ``seed`` is the run's seed as the plan
    records it (default: that seed, when ``rng`` is one)."""
    t0 = time.perf_counter()
    require_open_ends(env)  # an end that blocks every route: infeasible before any search
    settings, veh = env.scenario.planner.route, env.vehicle
    if corridor_plan is not None:
        corridor = corridor_plan.corridor
        encoding: CorridorEncoding | DirectEncoding = CorridorEncoding.of(env, corridor)
        lo, hi = corridor.box(env.start)
        relevant = env.cylinders.near_box(lo, hi, margin_km=veh.safety_km)
        optimiser = settings.method
    else:
        encoding = DirectEncoding.of(env)
        relevant = env.cylinders
        optimiser = METHODS[method]
    limits = Limits.of(env, relevant)
    problem = RouteProblem(encoding, RouteCost.of(env.start, env.target, limits, settings))
    if seed is None and not isinstance(rng, np.random.Generator | np.random.SeedSequence):
        seed = env.scenario.planner.seed if rng is None else int(rng)
    result = _minimize(problem, optimiser, env.scenario, _stage_rng(env.scenario, rng, 1),
                       max_evals, progress)  # fmt: skip
    searched = problem.routes(result.x[None])[0]
    final = Limits.of(env)  # every cylinder
    final_cost = dataclasses.replace(problem.cost, limits=final)
    route = repair_route(searched, final, problem.cost)
    t_refine = time.perf_counter()
    unrefined = None
    if settings.refine if refine is None else refine:
        unrefined, route = route, refine_route(route, final, final_cost)
    t_end = time.perf_counter()
    final_terms = final_cost.terms(route[None])
    return PlanResult(
        method=method,
        optimiser=optimiser,
        seed=seed,
        route=route,
        decision_waypoints=encoding.n_waypoints,
        searched=searched,
        terms={k: float(v[0]) for k, v in final_terms.items()},
        metrics=route_metrics(route, env.cylinders),
        violations=check_route(route, final),
        searched_violations=check_route(searched, final),
        optimisation=result,
        timings_s={"layer2": t_refine - t0, "refine": t_end - t_refine},
        env=env,
        corridor_plan=corridor_plan,
        unrefined=unrefined,
    )


# --------------------------------------------------------------------------- plan


def plan(
    scenario: Scenario,
    method: str = "two-layer",
    rng: RngLike = None,
    progress: Progress | None = None,
    *,
    max_evals: int | None = None,
    environment: Environment | xr.Dataset | None = None,
    refine: bool | None = None,
) -> PlanResult:
    """Plan a 3D route for ``scenario`` with ``method`` (``two-layer``, ``direct-amdbo``,
    ``direct-dbo``): the three stages in order.

    ``rng`` defaults to ``scenario.planner.seed``; layer 1 and layer 2 draw from independent
    children of it (:func:`stage_generators`). ``max_evals`` replaces the iteration budget by
    an evaluation budget; ``environment`` reuses an already built environment (typed, or its
    Dataset) of this scenario; ``refine`` turns the refine stage on or off (None:
    ``planner.route.refine``; off, the route is the paper's method's). Raises
    :class:`~vastpath.errors.PlanInfeasible` when an end blocks every route
    (:func:`~vastpath.env.ends.blocked_ends`, before any search), when layer 1 finds no
    heading sequence at all, or when layer 1's corridor does not pass and the complete finder
    proves there is no passage.
    """
    if method not in METHODS:
        raise InputError("method", f"unknown planner {method!r} (known: {', '.join(METHODS)})")
    t0 = time.perf_counter()
    seed = scenario.planner.seed if rng is None else (rng if isinstance(rng, int) else None)
    gen_l1, gen_l2 = stage_generators(scenario, rng)
    env = environment
    if not isinstance(env, Environment):
        env = prepare_environment(scenario, env)
    require_open_ends(env)
    t_env = time.perf_counter()
    corridor_plan = plan_corridor(env, gen_l1) if method == "two-layer" else None
    t_l1 = time.perf_counter()
    complete = method == "two-layer" and (scenario.planner.route.refine if refine is None
                                          else refine)  # fmt: skip
    found = None
    if complete and not corridor_plan.passable:  # a complete search decides before layer 2
        found = find_route(env)  # PlanInfeasible: no passage at the scenario's resolution
    t_found = time.perf_counter()
    result = plan_route(env, corridor_plan, gen_l2, progress, method=method, max_evals=max_evals,
                        refine=refine, seed=seed)  # fmt: skip
    timings = {"environment": t_env - t0, "layer1": t_l1 - t_env, **result.timings_s,
               "finder": t_found - t_l1}  # fmt: skip
    if complete:
        result = with_complete_route(result, found)
        timings["finder"] += result.timings_s["finder"]
    timings["total"] = time.perf_counter() - t0
    return dataclasses.replace(result, timings_s=timings)


def _rank(route: np.ndarray, limits: Limits, cost: RouteCost) -> tuple:
    """How a route ranks against another: by its violations (fewer of the worst kinds first),
    then by the cost F."""
    n = count_kinds(check_route(route, limits))
    severe = n["penetration"] + n["band"] + n["geofence"] + n["coverage"]
    limits_broken = n["clearance"], n["yaw"], n["pitch"], n["endurance"]
    return severe, *limits_broken, float(cost.terms(route[None])["F"][0])


def with_complete_route(result: PlanResult, found: FoundRoute | None = None) -> PlanResult:
    """``result`` or, when it ranks better (:func:`_rank`), the complete finder's route
    (:func:`~vastpath.finder.find_route`; ``found`` when already searched; found on the grown
    raster, the ungrown raster's route too) refined (:func:`~vastpath.refine.refine_route`):
    the default method's route is the best of them. Its timings gain ``finder``."""
    t0 = time.perf_counter()
    env = result.env
    if found is None:
        try:
            found = find_route(env)
        except PlanInfeasible:  # the raster closes what layer 1 let pass: keep layer 2's
            return dataclasses.replace(result, timings_s=result.timings_s | {"finder": 0.0})
    final = Limits.of(env)
    cost = RouteCost.of(env.start, env.target, final, env.scenario.planner.route)
    founds = [found]
    if found.grow_km > 0:  # the grown raster may have closed a shorter way: the ungrown too
        try:
            founds.append(find_route(env, grow_km=0.0))
        except PlanInfeasible:
            pass
    refined = [(refine_route(f.route, final, cost), f) for f in founds
               if np.all(np.isfinite(f.route))]  # fmt: skip
    ranked = [(_rank(r, final, cost), r, f) for r, f in refined]
    timings = result.timings_s | {"finder": time.perf_counter() - t0}
    if not ranked:
        return dataclasses.replace(result, timings_s=timings)
    rank, candidate, found = min(ranked, key=lambda c: c[0])
    if rank >= _rank(result.route, final, cost):
        return dataclasses.replace(result, timings_s=timings)
    terms = cost.terms(candidate[None])
    return dataclasses.replace(
        result, route=candidate, unrefined=found.route, route_from="complete finder",
        terms={k: float(v[0]) for k, v in terms.items()},
        metrics=route_metrics(candidate, env.cylinders),
        violations=check_route(candidate, final), timings_s=timings,
    )  # fmt: skip
