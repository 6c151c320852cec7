"""Fig. 10: mean best-so-far convergence of DBO, SSA, IGWO and AMDBO on F1-F6 (2 x 3 panels).

Declares exactly Table 4's runs, so after ``table4`` with the same settings nothing is
recomputed. The x axis is the iteration under the iteration budget and the evaluation count
under the evaluation budget; the y axis is logarithmic where no mean value is negative.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vastpath.atomic import atomic_path
from vastpath.experiments import table4
from vastpath.experiments.experiment import Experiment, Record, Settings, register
from vastpath.experiments.function_suite import (
    NAMESPACE,
    POP_SIZE,
    OptimRun,
    execute,
    group_records,
    optim_runs,
)


def mean_curve(records: Sequence[Record], by: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean over runs of the best-so-far value, against iterations or evaluations.

    ``by="iterations"`` averages ``history`` index by index; ``by="evals"`` reads each run's
    best-so-far, a step function of ``history_nfev``, on a common grid from the latest first
    entry to the latest last one. Either way a run that stopped early holds its last value.
    """
    if by == "iterations":
        length = max(len(r["history"]) for r in records)
        padded = [np.pad(r["history"], (0, length - len(r["history"])), "edge") for r in records]
        return np.arange(1, length + 1), np.mean(padded, axis=0)
    first = max(r["history_nfev"][0] for r in records)
    last = max(r["history_nfev"][-1] for r in records)
    grid = np.linspace(first, last, 400)
    steps = [
        np.asarray(r["history"])[np.searchsorted(r["history_nfev"], grid, side="right") - 1]
        for r in records
    ]
    return grid, np.mean(steps, axis=0)


def runs(settings: Settings) -> list[OptimRun]:
    return optim_runs(table4.FUNCTIONS, table4.ALGORITHMS, settings)


def summarize(
    settings: Settings, results: Sequence[tuple[OptimRun, Record]], out: Path
) -> list[Path]:
    """Draw ``fig10.png`` (``fig10_evals.png`` under the evaluation budget)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups = group_records(results)
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), layout="constrained")
    for ax, function in zip(axes.flat, table4.FUNCTIONS, strict=True):
        curves = {a: mean_curve(groups[function, a], settings.budget) for a in table4.ALGORITHMS}
        for algorithm, (x, y) in curves.items():
            ax.plot(x, y, label=algorithm.upper(), lw=1.4)
        values = np.concatenate([y for _, y in curves.values()])
        title = function
        if np.all(values >= 0) and np.any(values > 0):
            ax.set_yscale("log", nonpositive="mask")
            if np.any(values == 0):
                title += " (a mean of exactly 0 is not drawn)"
        ax.set_title(title)
        ax.set_xlabel("iteration" if settings.budget == "iterations" else "function evaluations")
        ax.set_ylabel("mean best-so-far f")
        ax.grid(alpha=0.3)
    axes.flat[0].legend()
    if settings.budget == "iterations":
        budget = f"{settings.iters} iterations"
    else:
        budget = f"{POP_SIZE * settings.iters} evaluations"
    fig.suptitle(
        f"Mean best-so-far over {settings.runs} runs: population {POP_SIZE}, {budget} per run, "
        f"base seed {settings.seed}"
    )
    path = out / f"fig10{settings.budget_suffix}.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    plt.close(fig)
    return [path]


register(
    Experiment(
        name="fig10",
        description="Mean convergence curves of Table 4's runs, 2 x 3 panels (PNG)",
        runs=runs,
        execute=execute,
        summarize=summarize,
        store=NAMESPACE,
    )
)
