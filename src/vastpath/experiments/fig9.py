"""Fig. 9: mean best-so-far J per iteration of GA, ACO and IACO on m1 and m2.

Declares Table 2's runs of those methods and of IACO with mean pooling (same store); the
exact optimum is drawn as a dashed line.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from vastpath.atomic import atomic_path
from vastpath.experiments import table2
from vastpath.experiments.experiment import Experiment, Record, Settings, register
from vastpath.experiments.table2 import HeadingRun

METHODS = ("ga", "aco", "iaco", "iaco-mean")


def runs(settings: Settings) -> list[HeadingRun]:
    return [spec for spec in table2.runs(settings) if spec.method in METHODS]


def mean_history(records: Sequence[Record]) -> np.ndarray:
    """Mean over runs of the best-so-far J, iteration by iteration."""
    return np.mean([r["history"] for r in records], axis=0)


def summarize(
    settings: Settings, results: Sequence[tuple[HeadingRun, Record]], out: Path
) -> list[Path]:
    """Draw ``fig9.png``."""
    from matplotlib.figure import Figure

    from vastpath.viz.headings import COLORS, LABELS

    groups = table2.group_records(results)
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axes = fig.subplots(1, len(table2.MAPS))
    for ax, name in zip(axes, table2.MAPS, strict=True):
        for method in METHODS:
            y = mean_history(groups[name, method])
            ax.plot(np.arange(1, len(y) + 1), y, color=COLORS[method], label=LABELS[method])
        ax.axhline(table2.exact_record(name)["J"], color="0.4", ls="--", label="exact optimum")
        ax.set_title(name)
        ax.set_xlabel("iteration")
        ax.set_ylabel("mean best-so-far J")
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"Fig. 9: convergence, mean over {settings.runs} runs (seed {settings.seed})")
    path = out / "fig9.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    return [path]


register(
    Experiment(
        name="fig9",
        description="Fig. 9: mean convergence of GA, ACO, IACO on m1 and m2 (PNG)",
        runs=runs,
        execute=table2.execute,
        summarize=summarize,
        default_runs=30,
        default_iters=100,
        store=table2.NAMESPACE,
    )
)
