"""Fig. 16: mean best-so-far cost of the two-layer planner, direct AMDBO and direct DBO.

Declares exactly Table 6's runs (the run set ``two-layer``), so after ``table6`` with the same
settings nothing is recomputed. The x axis is the iteration under the iteration budget and the
evaluation count under the evaluation budget; the band spans the runs' min and max.
"""

from __future__ import annotations

from pathlib import Path

from vastpath.experiments.curves import envelope, mean_curve
from vastpath.experiments.experiment import register
from vastpath.experiments.plan_runs import PlanRun, by_method
from vastpath.experiments.run_sets import RUN_SETS
from vastpath.runs.campaign import Results, Settings


def summarize(settings: Settings, results: Results[PlanRun], out: Path) -> list[Path]:
    """Draw ``fig16.png`` (``fig16_evals.png`` under the evaluation budget)."""
    from vastpath.viz.route import plot_convergence

    curves, spreads = {}, {}
    for method, records in by_method(results).items():
        x, mean = mean_curve(records, settings.budget)
        curves[method] = (x, mean)
        spreads[method] = envelope(records, x, settings.budget)
    xlabel = "iteration" if settings.budget == "iterations" else "cost evaluations"
    title = f"Mean best cost over {settings.runs} runs (band: min to max), Fig. 16"
    path = out / f"fig16{settings.budget_suffix}.png"
    return [plot_convergence(curves, path, xlabel=xlabel, title=title, spreads=spreads)]


DESCRIPTION = "Fig. 16: mean convergence of two-layer, direct AMDBO and direct DBO"
EXPERIMENT = register(RUN_SETS["two-layer"].experiment("fig16", DESCRIPTION, summarize))
