"""Fig. 6: IACO's sensitivity to alpha, rho and beta on 20 random probability maps (Sec. 4.1.1).

One parameter varies at a time, the others stay at the section's base values (alpha 2,
beta 3, rho 0.2, ``paper_values.FIG6_BASE``); 50 ants, Q 20 and ``iters`` iterations. Map
``i`` is ``ProbabilityMap.random(i)``, the same for every parameter value, so the values are
compared on paired maps. Writes ``fig6.png`` (mean final J per value, mean convergence curves)
and ``fig6.csv`` (mean and std of the final J, mean gap to the exact optimum, optimum hits).
The std is over maps, whose optima differ; the paired gap to each map's optimum is the sharper
comparison.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import write_text
from vastpath.experiments import report
from vastpath.experiments.curves import mean_curve
from vastpath.experiments.experiment import register, repeated
from vastpath.experiments.paper_values import FIG6_BASE, FIG6_VALUES
from vastpath.layer1.planners import plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.runs.campaign import Campaign, Record, Settings
from vastpath.scenario import HeadingSettings

BASE = FIG6_BASE
VALUES = FIG6_VALUES
"""The values of each parameter (the paper's; tests narrow them)."""
CSV_COLUMNS = ("parameter", "value", "mean_J", "std_J", "mean_gap_pct", "hits", "maps")


@dataclass(frozen=True)
class SensitivityRun:
    """IACO with ``parameter = value`` (text, as in the paper) on random map ``map_index``."""

    parameter: str
    value: str
    map_index: int


def runs(settings: Settings) -> list[SensitivityRun]:
    """``settings.runs`` maps (20 in the paper) for every value of every parameter."""
    cases = [(parameter, value) for parameter, values in VALUES.items() for value in values]
    return repeated(SensitivityRun, cases, settings)


@functools.cache
def exact_optimum(map_index: int) -> float:
    return plan_headings(ProbabilityMap.random(map_index), HeadingSettings(method="exact")).J


def execute(spec: SensitivityRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    params = {**BASE, spec.parameter: float(spec.value)}
    planner = HeadingSettings(method="iaco", iterations=settings.iters, **params)
    res = plan_headings(ProbabilityMap.random(spec.map_index), planner, seed)
    return {"J": res.J, "J_exact": exact_optimum(spec.map_index), "history": res.history.tolist()}


def summary_rows(results: Sequence[tuple[SensitivityRun, Record]]) -> list[dict]:
    """Per parameter value: final J (mean, std), gap to the optimum, hits, mean curve."""
    groups = report.grouped(results, lambda spec: (spec.parameter, spec.value))
    rows = []
    for parameter, values in VALUES.items():
        for value in values:
            recs = groups.get((parameter, value), [])
            J, exact = report.column(recs, "J"), report.column(recs, "J_exact")
            mean_J, std_J = report.mean_std(J)
            rows.append(
                {
                    "parameter": parameter,
                    "value": value,
                    "mean_J": mean_J,
                    "std_J": std_J,
                    "mean_gap_pct": float(np.mean(100 * (exact - J) / exact)),
                    "mean_exact": float(exact.mean()),
                    "hits": report.hits(J, exact),
                    "maps": len(J),
                    "curve": mean_curve(recs, "iterations")[1],
                }
            )
    return rows


def summarize(
    settings: Settings, results: Sequence[tuple[SensitivityRun, Record]], out: Path
) -> list[Path]:
    """Write ``fig6.csv`` and ``fig6.png``."""
    from vastpath.viz.experiments import plot_sensitivity

    rows = summary_rows(results)
    title = (
        f"Fig. 6: IACO parameter sensitivity, {settings.runs} random maps, "
        f"{settings.iters} iterations, 50 ants, Q 20 (seed {settings.seed})"
    )
    return [
        write_text(out / "fig6.csv", report.csv_text(rows, CSV_COLUMNS)),
        plot_sensitivity(rows, BASE, title, out / "fig6.png"),
    ]


DESCRIPTION = "Fig. 6: IACO sensitivity to alpha, rho, beta on random maps (CSV + PNG)"
register(Campaign("fig6", DESCRIPTION, runs, execute, summarize, 20, 100))
