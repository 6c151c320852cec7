"""Fig. 16: mean best-so-far cost of the two-layer planner, direct AMDBO and direct DBO.

Declares exactly Table 6's runs in its store namespace, so after ``table6`` with the same
settings nothing is recomputed. The x axis is the iteration under the iteration budget and the
evaluation count under the evaluation budget; the band spans the runs' min and max.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vastpath.experiments import table6
from vastpath.experiments.experiment import Experiment, Record, Settings, register
from vastpath.experiments.fig10 import mean_curve


def _envelope(records: Sequence[Record], x: np.ndarray, by: str) -> tuple[np.ndarray, np.ndarray]:
    """Min and max over runs of the best-so-far cost at the points ``x`` of the mean curve."""
    if by == "iterations":
        idx = [np.minimum(x.astype(int) - 1, len(r["history"]) - 1) for r in records]
        values = np.array([np.asarray(r["history"])[i] for r, i in zip(records, idx, strict=True)])
    else:
        values = np.array([
            np.asarray(r["history"])[
                np.clip(np.searchsorted(r["history_nfev"], x, side="right") - 1, 0, None)
            ]
            for r in records
        ])  # fmt: skip
    return values.min(axis=0), values.max(axis=0)


def summarize(
    settings: Settings, results: Sequence[tuple[table6.PlanRun, Record]], out: Path
) -> list[Path]:
    """Draw ``fig16.png`` (``fig16_evals.png`` under the evaluation budget)."""
    from vastpath.viz.route import plot_convergence

    groups = table6.by_method(results)
    curves, spreads = {}, {}
    for method, records in groups.items():
        x, mean = mean_curve(records, settings.budget)
        curves[method] = (x, mean)
        spreads[method] = _envelope(records, x, settings.budget)
    xlabel = "iteration" if settings.budget == "iterations" else "cost evaluations"
    title = f"Mean best cost over {settings.runs} runs (band: min to max), Fig. 16"
    path = out / f"fig16{settings.budget_suffix}.png"
    return [plot_convergence(curves, path, xlabel=xlabel, title=title, spreads=spreads)]


EXPERIMENT = register(
    Experiment(
        name="fig16",
        description="Fig. 16: mean convergence of two-layer, direct AMDBO and direct DBO",
        runs=table6.runs,
        execute=table6.execute,
        summarize=summarize,
        default_runs=10,
        default_iters=300,
        store=table6.NAMESPACE,
    )
)
