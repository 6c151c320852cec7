"""Plans of the ``paper`` scenario by the two-layer planner, direct AMDBO and direct DBO,
shared by Table 6 and Fig. 16.

Each run plans the scenario once with one method. Under the iteration budget every method
runs ``iters`` iterations of population ``planner.route.population`` (as the paper); under the
evaluation budget every method gets ``population x iters`` cost evaluations.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from vastpath.experiments.experiment import repeated
from vastpath.experiments.report import grouped
from vastpath.runs.campaign import Record, Results, Settings

NAMESPACE = "plan3d"
METHODS = ("two-layer", "direct-amdbo", "direct-dbo")
SCENARIO = "paper"
CONVERGED_WITHIN = 0.01
"""Relative distance to the final value that counts as converged."""


@dataclass(frozen=True)
class PlanRun:
    """One plan of the scenario with one method."""

    method: str
    index: int


runs = functools.partial(repeated, PlanRun, METHODS)
"""``runs(settings)``: ``settings.runs`` plans with every method."""


def iterations_to_converge(history: np.ndarray, within: float = CONVERGED_WITHIN) -> int:
    """First iteration (1-based) whose best-so-far cost is within ``within`` of the final."""
    h = np.asarray(history, dtype=float)
    return int(np.argmax(h <= h[-1] + within * abs(h[-1]))) + 1


def execute(spec: PlanRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """Plan once; the record holds the Table 6 metrics, costs, violations and the history."""
    from vastpath import scenario as sc
    from vastpath.layer2.constraints import count_kinds
    from vastpath.pipeline import plan

    s = sc.builtin(SCENARIO)
    s.planner.route.iterations = settings.iters
    evals = s.planner.route.population * settings.iters if settings.budget == "evals" else None
    res = plan(s, spec.method, rng=seed, max_evals=evals, refine=False)
    opt = res.optimisation
    return {
        "metrics": res.metrics,
        "cost": res.terms["F"],
        "best_f": float(opt.f),
        "nit": int(opt.nit),
        "nfev": int(opt.nfev),
        "converged_at": iterations_to_converge(opt.history),
        "status": res.status,
        "violations": count_kinds(res.violations),
        "searched_violations": count_kinds(res.searched_violations),
        "nodes": [len(res.searched), len(res.route)],
        "timings_s": res.timings_s,
        "history": [float(v) for v in opt.history],
        "history_nfev": [int(v) for v in opt.history_nfev],
    }


def by_method(results: Results[PlanRun]) -> dict[str, list[Record]]:
    """Records per method (every method, runs in index order)."""
    groups = grouped(results, lambda spec: spec.method)
    return {method: groups.get(method, []) for method in METHODS}
