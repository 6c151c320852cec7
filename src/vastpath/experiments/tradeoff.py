"""The length / turn trade-off of the layer-2 cost, as a sweep (beyond the paper).

The paper gives no values for its scale factors; vastpath sets lambda1 from
``planner.route.turn_km_per_rad``, the km of detour that one radian of turning is worth
(:meth:`vastpath.layer2.cost.Weights.from_settings`). Each run plans the ``paper`` scenario
(two-layer, ``iters`` iterations) at one value of the sweep; the summary gives mean route
length and turn sum per value, and draws T against L.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.experiments import report
from vastpath.experiments.experiment import register, repeated
from vastpath.runs.campaign import Campaign, Record, Settings

SCENARIO = "paper"
VALUES_KM_PER_RAD = (1, 3, 10, 30, 100, 1000, 10000)
"""Swept values of ``turn_km_per_rad``; 10 is the default, about 52000 the old lambda1 = 100."""


@dataclass(frozen=True)
class TradeoffRun:
    km_per_rad: int
    index: int


runs = functools.partial(repeated, TradeoffRun, VALUES_KM_PER_RAD)
"""``runs(settings)``: ``settings.runs`` plans at every swept value."""


def execute(spec: TradeoffRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """One two-layer plan at one trade-off value."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    s = sc.builtin(SCENARIO)
    s.planner.route.iterations = settings.iters
    s.planner.route.turn_km_per_rad = float(spec.km_per_rad)
    evals = s.planner.route.population * settings.iters if settings.budget == "evals" else None
    res = plan(s, "two-layer", rng=seed, max_evals=evals, refine=False)
    return {"L_km": res.metrics["L_km"], "T": res.metrics["T"], "status": res.status,
            "F": res.terms["F"]}  # fmt: skip


def table(results: Sequence[tuple[TradeoffRun, Record]]) -> list[dict[str, float]]:
    """Per swept value: mean and std of L and T, and how many routes are safe."""
    groups = report.grouped(results, lambda spec: spec.km_per_rad)
    rows = []
    for v in VALUES_KM_PER_RAD:
        recs = groups.get(v, [])
        if not recs:
            continue
        L_mean, L_std = report.mean_std(report.column(recs, "L_km"), alone=0.0)
        T_mean, T_std = report.mean_std(report.column(recs, "T"), alone=0.0)
        rows.append({"km_per_rad": v, "runs": len(recs), "L_mean": L_mean, "L_std": L_std,
                     "T_mean": T_mean, "T_std": T_std,
                     "safe": sum(r["status"] == "safe" for r in recs)})  # fmt: skip
    return rows


def _cells(r: dict) -> list[object]:
    L = report.plus_minus(r["L_mean"], r["L_std"], ".1f", keep_nan=True)
    T = report.plus_minus(r["T_mean"], r["T_std"], ".2f", keep_nan=True)
    return [r["km_per_rad"], L, T, f"{r['safe']} of {r['runs']}"]


def summarize(
    settings: Settings, results: Sequence[tuple[TradeoffRun, Record]], out: Path
) -> list[Path]:
    """Write ``tradeoff.csv``, ``tradeoff.md`` and ``tradeoff.png`` (``_evals`` suffixed under
    the evaluation budget)."""
    from vastpath.viz.tradeoff import plot_tradeoff

    rows = table(results)
    name = f"tradeoff{settings.budget_suffix}"
    header = ["km of detour per rad", "L (km)", "T (rad)", "safe"]
    markdown = report.markdown_text(
        [
            "# Length / turn trade-off of the layer-2 cost (paper scenario, two-layer)",
            "",
            f"{settings.runs} runs per value, {settings.iters} iterations; mean ± sample std.",
            "",
            *report.markdown_table(header, (_cells(r) for r in rows)),
        ]
    )
    return [
        *report.write_tables(out, name, report.csv_text(rows), markdown),
        plot_tradeoff(rows, out / f"{name}.png"),
    ]


DESCRIPTION = "Beyond the paper: route length against turn sum over turn_km_per_rad"
EXPERIMENT = register(Campaign("tradeoff", DESCRIPTION, runs, execute, summarize, 5, 300))
