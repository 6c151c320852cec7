"""Fig. 10: mean best-so-far convergence of DBO, SSA, IGWO and AMDBO on F1-F6 (2 x 3 panels).

Declares exactly Table 4's runs (the run set ``functions``), so after ``table4`` with the same
settings nothing is recomputed. The x axis is the iteration under the iteration budget and the
evaluation count under the evaluation budget; the y axis is logarithmic where no mean value is
negative.
"""

from __future__ import annotations

from pathlib import Path

from vastpath.experiments import report
from vastpath.experiments.curves import mean_curve
from vastpath.experiments.experiment import register
from vastpath.experiments.function_suite import OptimRun
from vastpath.experiments.paper_values import POP_SIZE
from vastpath.experiments.run_sets import RUN_SETS, TABLE4_CELLS
from vastpath.runs.campaign import Results, Settings


def summarize(settings: Settings, results: Results[OptimRun], out: Path) -> list[Path]:
    """Draw ``fig10.png`` (``fig10_evals.png`` under the evaluation budget)."""
    from vastpath.viz.experiments import plot_function_convergence

    groups = report.grouped(results, lambda spec: (spec.function, spec.algorithm))
    curves = {
        function: {a: mean_curve(groups[function, a], settings.budget)
                   for a in TABLE4_CELLS.algorithms}
        for function in TABLE4_CELLS.functions
    }  # fmt: skip
    if settings.budget == "iterations":
        budget, xlabel = f"{settings.iters} iterations", "iteration"
    else:
        budget, xlabel = f"{POP_SIZE * settings.iters} evaluations", "function evaluations"
    title = (
        f"Mean best-so-far over {settings.runs} runs: population {POP_SIZE}, {budget} per run, "
        f"base seed {settings.seed}"
    )
    path = out / f"fig10{settings.budget_suffix}.png"
    return [plot_function_convergence(curves, xlabel, title, path)]


DESCRIPTION = "Mean convergence curves of Table 4's runs, 2 x 3 panels (PNG)"
register(RUN_SETS["functions"].experiment("fig10", DESCRIPTION, summarize))
