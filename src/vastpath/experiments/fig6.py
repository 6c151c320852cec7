"""Fig. 6: IACO's sensitivity to alpha, rho and beta on 20 random probability maps (Sec. 4.1.1).

One parameter varies at a time, the others stay at the section's base values (alpha 2,
beta 3, rho 0.2); 50 ants, Q 20 and ``iters`` iterations. Map ``i`` is
``ProbabilityMap.random(i)``, the same for every parameter value, so the values are compared
on paired maps. Writes ``fig6.png`` (mean final J per value, mean convergence curves) and
``fig6.csv`` (mean and std of the final J, mean gap to the exact optimum, optimum hits). The
std is over maps, whose optima differ; the paired gap to each map's optimum is the sharper
comparison.
"""

from __future__ import annotations

import csv
import functools
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import atomic_path, write_text
from vastpath.experiments.experiment import Experiment, Record, Settings, register
from vastpath.layer1.planners import plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingPlanner

BASE = {"alpha": 2.0, "beta": 3.0, "rho": 0.2}
VALUES = {
    "alpha": ("1", "1.5", "2", "2.5", "3"),
    "rho": ("0.1", "0.2", "0.3", "0.5", "0.8"),
    "beta": ("1", "3", "5", "7", "9"),
}


@dataclass(frozen=True)
class SensitivityRun:
    """IACO with ``parameter = value`` (text, as in the paper) on random map ``map_index``."""

    parameter: str
    value: str
    map_index: int


def runs(settings: Settings) -> list[SensitivityRun]:
    """``settings.runs`` maps (20 in the paper) for every value of every parameter."""
    return [
        SensitivityRun(parameter, value, i)
        for parameter, values in VALUES.items()
        for value in values
        for i in range(settings.runs)
    ]


@functools.cache
def exact_optimum(map_index: int) -> float:
    return plan_headings(ProbabilityMap.random(map_index), HeadingPlanner(method="exact")).J


def execute(spec: SensitivityRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    params = {**BASE, spec.parameter: float(spec.value)}
    planner = HeadingPlanner(method="iaco", iterations=settings.iters, **params)
    res = plan_headings(ProbabilityMap.random(spec.map_index), planner, seed)
    return {"J": res.J, "J_exact": exact_optimum(spec.map_index), "history": res.history.tolist()}


def summary_rows(results: Sequence[tuple[SensitivityRun, Record]]) -> list[dict]:
    rows = []
    for parameter, values in VALUES.items():
        for value in values:
            recs = [r for s, r in results if s.parameter == parameter and s.value == value]
            J = np.array([r["J"] for r in recs])
            exact = np.array([r["J_exact"] for r in recs])
            rows.append(
                {
                    "parameter": parameter,
                    "value": value,
                    "mean_J": float(J.mean()),
                    "std_J": float(J.std(ddof=1)) if len(J) > 1 else float("nan"),
                    "mean_gap_pct": float(np.mean(100 * (exact - J) / exact)),
                    "mean_exact": float(exact.mean()),
                    "hits": int(np.sum(J >= exact - 1e-12)),
                    "maps": len(J),
                    "curve": np.mean([r["history"] for r in recs], axis=0),
                }
            )
    return rows


def summarize(
    settings: Settings, results: Sequence[tuple[SensitivityRun, Record]], out: Path
) -> list[Path]:
    """Write ``fig6.csv`` and ``fig6.png``."""
    from matplotlib.figure import Figure

    rows = summary_rows(results)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    columns = ("parameter", "value", "mean_J", "std_J", "mean_gap_pct", "hits", "maps")
    writer.writerow(columns)
    for row in rows:
        writer.writerow(
            [row[c] if isinstance(row[c], str | int) else repr(row[c]) for c in columns]
        )
    paths = [write_text(out / "fig6.csv", buffer.getvalue())]

    fig = Figure(figsize=(13, 7), layout="constrained")
    axes = fig.subplots(2, len(VALUES), squeeze=False)
    for col, parameter in enumerate(VALUES):
        mine = [r for r in rows if r["parameter"] == parameter]
        x = [float(r["value"]) for r in mine]
        top, bottom = axes[0, col], axes[1, col]
        top.plot(x, [r["mean_J"] for r in mine], marker="o", label="IACO")
        top.axhline(mine[0]["mean_exact"], color="0.4", ls="--", label="exact optimum")
        top.legend(fontsize=8)
        top.set_title(
            f"{parameter} (others: "
            + ", ".join(f"{k} {v:g}" for k, v in BASE.items() if k != parameter)
            + ")"
        )
        top.set_xlabel(parameter)
        top.set_ylabel(f"mean final J over {mine[0]['maps']} maps")
        top.grid(alpha=0.3)
        for r in mine:
            curve = r["curve"]
            bottom.plot(np.arange(1, len(curve) + 1), curve, label=f"{parameter} = {r['value']}")
        bottom.set_xlabel("iteration")
        bottom.set_ylabel("mean best-so-far J")
        bottom.legend(fontsize=8)
        bottom.grid(alpha=0.3)
    fig.suptitle(
        f"Fig. 6: IACO parameter sensitivity, {settings.runs} random maps, "
        f"{settings.iters} iterations, 50 ants, Q 20 (seed {settings.seed})"
    )
    path = out / "fig6.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    return [*paths, path]


register(
    Experiment(
        name="fig6",
        description="Fig. 6: IACO sensitivity to alpha, rho, beta on random maps (CSV + PNG)",
        runs=runs,
        execute=execute,
        summarize=summarize,
        default_runs=20,
        default_iters=100,
    )
)
