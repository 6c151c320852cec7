"""Table 6 (Sec. 4.3.2): the two-layer planner against direct AMDBO and direct DBO.

The runs are the run set ``two-layer`` (:mod:`vastpath.experiments.plan_runs`), which Fig. 16
shares, so it recomputes nothing.

Iterations to converge: the first iteration whose best-so-far cost is within 1% of the run's
final best cost. "Reaches direct AMDBO's cost": the first iteration at which a two-layer run's
best-so-far cost is at or below the mean final cost of the direct AMDBO runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.stats import wilcoxon

from vastpath.experiments import report
from vastpath.experiments.experiment import register
from vastpath.experiments.paper_values import CLAIM, FIG16, TABLE6, TABLE6_COLUMN
from vastpath.experiments.plan_runs import METHODS, SCENARIO, PlanRun, by_method
from vastpath.experiments.run_sets import RUN_SETS
from vastpath.runs.campaign import Record, Results, Settings

DIRECT = ("direct-amdbo", "direct-dbo")
COSTS = (("best_f", "the best F before the repair"),
         ("cost", "the returned route's cost after the repair"))  # fmt: skip
"""The two costs compared, each with how the text names it."""


def first_reaching(history: np.ndarray, level: float) -> int | None:
    """First iteration (1-based) whose best-so-far cost is at or below ``level``, else None."""
    hit = np.flatnonzero(np.asarray(history) <= level)
    return int(hit[0]) + 1 if len(hit) else None


def _stats(values: Sequence[float | None]) -> tuple[float, float]:
    """Mean and sample std of the finite values (std 0 for one value, NaN for none)."""
    v = np.array([np.nan if x is None else x for x in values], dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return float("nan"), float("nan")
    return report.mean_std(v, alone=0.0)


COLUMNS = (
    ("L_km", lambda r: r["metrics"]["L_km"]),
    ("H_m", lambda r: r["metrics"]["H_m"]),
    ("T", lambda r: r["metrics"]["T"]),
    ("Df_km", lambda r: r["metrics"]["Df_km"]),
    ("cost", lambda r: r["cost"]),
    ("best_f", lambda r: r["best_f"]),
    ("converged_at", lambda r: r["converged_at"]),
    ("nfev", lambda r: r["nfev"]),
    ("seconds", lambda r: r["timings_s"]["total"]),
    ("penetrations", lambda r: r["violations"]["penetration"]),
    ("band_violations", lambda r: r["violations"]["band"]),
)


def table_rows(groups: dict[str, list[Record]]) -> list[dict[str, object]]:
    """Mean and sample std of every column, per method, with the paper's value beside."""
    rows = []
    for method in METHODS:
        records = groups[method]
        row: dict[str, object] = {"method": method, "runs": len(records)}
        for name, get in COLUMNS:
            row[f"{name}_mean"], row[f"{name}_std"] = _stats([get(r) for r in records])
            paper = TABLE6.get(name)
            if paper is not None:
                row[f"{name}_paper"] = paper[TABLE6_COLUMN[method]]
        row["best_f_median"] = float(np.median(report.column(records, "best_f")))
        row["safe_runs"] = sum(r["status"] == "safe" for r in records)
        row["searched_clean_runs"] = sum(
            not any(r["searched_violations"].values()) for r in records
        )
        rows.append(row)
    return rows


def _paired(two: np.ndarray, other: np.ndarray) -> dict[str, float]:
    """Relative reduction of ``two`` against ``other``, paired by run index."""
    n = min(len(two), len(other))
    reduction = 1.0 - two[:n] / other[:n]
    differ = two[:n] != other[:n]
    mean, std = _stats(list(reduction))
    return {
        "mean": mean,
        "std": std,
        "median": float(np.median(reduction)),
        "of_means": float(1.0 - two.mean() / other.mean()),
        "lower": int(np.sum(two[:n] < other[:n])),
        "pairs": int(n),
        "wilcoxon_p": float(wilcoxon(two[:n][differ], other[:n][differ]).pvalue)
        if differ.sum() > 0
        else 1.0,
    }


def claim(groups: dict[str, list[Record]]) -> dict[str, object]:
    """The central claim measured, on the optimiser's best cost before the repair (``best_f``)
    and on the returned route's cost after the same repair (``cost``): relative reduction of
    the two-layer cost against each direct method (mean +- std over paired seeds, and of the
    means); and when the two-layer runs reach the mean final best cost of direct AMDBO, as a
    fraction of direct AMDBO's iterations."""
    out: dict[str, object] = {}
    for key, _ in COSTS:
        two = report.column(groups["two-layer"], key)
        for method in DIRECT:
            p = _paired(two, report.column(groups[method], key))
            out[f"{key}_reduction_vs_{method}_mean"] = p["mean"]
            out[f"{key}_reduction_vs_{method}_std"] = p["std"]
            out[f"{key}_reduction_vs_{method}_median"] = p["median"]
            out[f"{key}_reduction_of_means_vs_{method}"] = p["of_means"]
            for name in ("lower", "pairs", "wilcoxon_p"):
                out[f"{key}_{name}_vs_{method}"] = p[name]
    level = float(np.mean(report.column(groups["direct-amdbo"], "best_f")))
    nit = float(np.mean(report.column(groups["direct-amdbo"], "nit")))
    reach = [first_reaching(r["history"], level) for r in groups["two-layer"]]
    out["amdbo_mean_final"] = level
    out["two_layer_reaching_amdbo_final"] = sum(x is not None for x in reach)
    out["iteration_fraction_to_reach_amdbo_mean"], out["iteration_fraction_to_reach_amdbo_std"] = (
        _stats([None if x is None else x / nit for x in reach])
    )
    return out


def _pm(row: dict[str, Any], name: str, fmt: str = ".4g") -> str:
    return report.plus_minus(row[f"{name}_mean"], row[f"{name}_std"], fmt, keep_nan=True)


def _cells(row: dict[str, object]) -> list[object]:
    runs = row["runs"]
    return [
        row["method"],
        *(f"{_pm(row, name)} [{row[f'{name}_paper']}]" for name in TABLE6),
        *(_pm(row, name) for name in ("cost", "best_f", "converged_at", "nfev", "seconds")),
        _pm(row, "penetrations", ".2g"),
        _pm(row, "band_violations", ".2g"),
        f"{row['best_f_median']:.4g}",
        f"{row['safe_runs']} of {runs}",
        f"{row['searched_clean_runs']} of {runs}",
    ]


def _claim_lines(m: dict[str, object], runs: object) -> list[str]:
    """The paper's claim, then ours measured on both costs."""
    paper = (
        f"Paper: {CLAIM}; the two-layer method converges to {FIG16['two-layer'][0]} at "
        f"iteration {FIG16['two-layer'][1]}, direct DBO to {FIG16['direct-dbo'][0]} at "
        f"iteration {FIG16['direct-dbo'][1]} (Fig. 16 text)."
    )
    measured = [
        f"Measured on {label}, paired by run index, against {method}: two-layer lower in "
        f"{m[f'{key}_lower_vs_{method}']} of {m[f'{key}_pairs_vs_{method}']} pairs "
        f"(Wilcoxon signed-rank p = {m[f'{key}_wilcoxon_p_vs_{method}']:.3g}); median "
        f"reduction {100 * m[f'{key}_reduction_vs_{method}_median']:.2f}% (mean "
        f"{100 * m[f'{key}_reduction_vs_{method}_mean']:.2f}% ± "
        f"{100 * m[f'{key}_reduction_vs_{method}_std']:.2f}%; ratio of means "
        f"{100 * m[f'{key}_reduction_of_means_vs_{method}']:.2f}%; a penalised route "
        "weighs in the means)."
        for key, label in COSTS
        for method in DIRECT
    ]
    reach = (
        f"{m['two_layer_reaching_amdbo_final']} of {runs} two-layer runs reach "
        f"direct AMDBO's mean final best F ({m['amdbo_mean_final']:.4g}); they do so after "
        f"{100 * m['iteration_fraction_to_reach_amdbo_mean']:.1f}% ± "
        f"{100 * m['iteration_fraction_to_reach_amdbo_std']:.1f}% of direct AMDBO's "
        "iterations."
    )
    return [paper, "", *measured, reach]


def _markdown(rows: list[dict[str, object]], measured: dict[str, object], s: Settings) -> str:
    budget = (
        f"{s.iters} iterations per run (as the paper)"
        if s.budget == "iterations"
        else f"population x {s.iters} cost evaluations per run"
    )
    header = ["method", "L (km)", "H (m)", "T (rad)", "Df (km)", "cost", "best F",
              "converged (it)", "nfev", "time (s)", "penetrations", "band viol.",
              "median best F", "safe", "searched clean"]  # fmt: skip
    intro = (
        f"Scenario `{SCENARIO}`; budget: {budget}; {s.runs} runs per method; base seed "
        f"{s.seed}. Mean ± sample std over runs; the paper's value in brackets. "
        "T is the sum of yaw turns in radians (the paper gives no unit). cost is Eq. 20 plus "
        "penalties of the returned route (after the same repair for every method: shortcut, "
        "altitude envelope, corner cuts, steering clear); best F is the optimiser's best cost "
        "before the repair; converged: first iteration within 1% of the run's final best F. "
        "Safe: the returned route has no violation by the exact checks (a pass closer than S "
        "counts); searched clean: the route as the optimiser left it has none. The direct "
        "methods place waypoints in ordered slices of the start-target axis across the "
        "airspace disc and start from a population around the straight line."
    )
    return report.markdown_text(
        [
            "# Table 6: two-layer planner vs direct AMDBO vs direct DBO",
            "",
            intro,
            "",
            *report.markdown_table(header, (_cells(row) for row in rows)),
            "",
            *_claim_lines(measured, rows[0]["runs"]),
        ]
    )


def summarize(settings: Settings, results: Results[PlanRun], out: Path) -> list[Path]:
    """Write ``table6.csv`` and ``table6.md`` (``table6_evals.*`` under the evaluation budget)."""
    groups = by_method(results)
    rows = table_rows(groups)
    measured = claim(groups)
    csv = report.csv_text([r | measured for r in rows])
    name = f"table6{settings.budget_suffix}"
    return report.write_tables(out, name, csv, _markdown(rows, measured, settings))


DESCRIPTION = "Table 6: two-layer vs direct AMDBO vs direct DBO on the paper scene"
EXPERIMENT = register(RUN_SETS["two-layer"].experiment("table6", DESCRIPTION, summarize))
