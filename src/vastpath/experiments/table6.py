"""Table 6 (Sec. 4.3.2): the two-layer planner against direct AMDBO and direct DBO.

Each run plans the ``paper`` scenario once with one method. Under the iteration budget every
method runs ``iters`` iterations of population ``planner.path.population`` (as the paper);
under the evaluation budget every method gets ``population x iters`` cost evaluations.
Fig. 16 declares the same runs in the same store namespace, so it recomputes nothing.

Iterations to converge: the first iteration whose best-so-far cost is within 1% of the run's
final best cost. "Reaches direct AMDBO's cost": the first iteration at which a two-layer run's
best-so-far cost is at or below the mean final cost of the direct AMDBO runs.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon

from vastpath.atomic import write_text
from vastpath.experiments.experiment import Experiment, Record, Settings, register

NAMESPACE = "plan3d"
METHODS = ("two-layer", "direct-amdbo", "direct-dbo")
SCENARIO = "paper"
CONVERGED_WITHIN = 0.01
"""Relative distance to the final value that counts as converged."""

PAPER_TABLE6 = {
    # indicator: (AMDBO, DBO, proposed method), Table 6 as printed
    "L_km": ("4825", "4536", "3753"),
    "H_m": ("4466", "4843", "4674"),
    "T": ("16", "42.2", "7.9"),
    "Df_km": ("2.14", "1.13", "2.23"),
}
PAPER_FIG16 = {
    # method: (final cost, iteration it converged at), Sec. 4.3.2 text on Fig. 16
    "two-layer": ("1007", "81"),
    "direct-dbo": ("2091", "574"),
}
PAPER_CLAIM = "two-layer final cost 31.87% below direct AMDBO and 52.05% below direct DBO"
PAPER_COLUMN = {"direct-amdbo": 0, "direct-dbo": 1, "two-layer": 2}


@dataclass(frozen=True)
class PlanRun:
    """One plan of the scenario with one method."""

    method: str
    index: int


def runs(settings: Settings) -> list[PlanRun]:
    return [PlanRun(method, i) for method in METHODS for i in range(settings.runs)]


def iterations_to_converge(history: np.ndarray, within: float = CONVERGED_WITHIN) -> int:
    """First iteration (1-based) whose best-so-far cost is within ``within`` of the final."""
    h = np.asarray(history, dtype=float)
    return int(np.argmax(h <= h[-1] + within * abs(h[-1]))) + 1


def first_reaching(history: np.ndarray, level: float) -> int | None:
    """First iteration (1-based) whose best-so-far cost is at or below ``level``, else None."""
    hit = np.flatnonzero(np.asarray(history) <= level)
    return int(hit[0]) + 1 if len(hit) else None


def execute(spec: PlanRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """Plan once; the record holds the Table 6 metrics, costs, violations and the history."""
    from vastpath import scenario as sc
    from vastpath.layer2.constraints import count_kinds
    from vastpath.pipeline import plan

    s = sc.builtin(SCENARIO)
    s.planner.path.iterations = settings.iters
    evals = s.planner.path.population * settings.iters if settings.budget == "evals" else None
    res = plan(s, spec.method, rng=seed, max_evals=evals)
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


def by_method(results: Sequence[tuple[PlanRun, Record]]) -> dict[str, list[Record]]:
    groups: dict[str, list[Record]] = {m: [] for m in METHODS}
    for spec, record in sorted(results, key=lambda item: item[0].index):
        groups[spec.method].append(record)
    return groups


def _stats(values: Sequence[float | None]) -> tuple[float, float]:
    v = np.array([np.nan if x is None else x for x in values], dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return float("nan"), float("nan")
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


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
            paper = PAPER_TABLE6.get(name)
            if paper is not None:
                row[f"{name}_paper"] = paper[PAPER_COLUMN[method]]
        row["best_f_median"] = float(np.median([r["best_f"] for r in records]))
        row["safe_runs"] = sum(r["status"] == "safe" for r in records)
        row["searched_clean_runs"] = sum(
            not any(r["searched_violations"].values()) for r in records
        )
        rows.append(row)
    return rows


def claim(groups: dict[str, list[Record]]) -> dict[str, object]:
    """The central claim measured, on the optimiser's best cost before the repair (``best_f``)
    and on the returned route's cost after the same repair (``cost``): relative reduction of
    the two-layer cost against each direct method (mean +- std over paired seeds, and of the
    means); and when the two-layer runs reach the mean final best cost of direct AMDBO, as a
    fraction of direct AMDBO's iterations."""
    out: dict[str, object] = {}
    for key in ("best_f", "cost"):
        two = np.array([r[key] for r in groups["two-layer"]])
        for method in ("direct-amdbo", "direct-dbo"):
            other = np.array([r[key] for r in groups[method]])
            n = min(len(two), len(other))
            reduction = 1.0 - two[:n] / other[:n]
            out[f"{key}_reduction_vs_{method}_mean"], out[f"{key}_reduction_vs_{method}_std"] = (
                _stats(list(reduction))
            )
            out[f"{key}_reduction_vs_{method}_median"] = float(np.median(reduction))
            out[f"{key}_reduction_of_means_vs_{method}"] = float(1.0 - two.mean() / other.mean())
            out[f"{key}_lower_vs_{method}"] = int(np.sum(two[:n] < other[:n]))
            out[f"{key}_pairs_vs_{method}"] = int(n)
            differ = two[:n] != other[:n]
            out[f"{key}_wilcoxon_p_vs_{method}"] = (
                float(wilcoxon(two[:n][differ], other[:n][differ]).pvalue)
                if differ.sum() > 0 else 1.0
            )
    level = float(np.mean([r["best_f"] for r in groups["direct-amdbo"]]))
    nit = float(np.mean([r["nit"] for r in groups["direct-amdbo"]]))
    reach = [first_reaching(r["history"], level) for r in groups["two-layer"]]
    out["amdbo_mean_final"] = level
    out["two_layer_reaching_amdbo_final"] = sum(x is not None for x in reach)
    out["iteration_fraction_to_reach_amdbo_mean"], out["iteration_fraction_to_reach_amdbo_std"] = (
        _stats([None if x is None else x / nit for x in reach])
    )
    return out


def _csv(rows: list[dict[str, object]]) -> str:
    buf = io.StringIO()
    fields = list(rows[0])
    for row in rows[1:]:
        fields += [k for k in row if k not in fields]
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def _pm(row: dict[str, object], name: str, fmt: str = ".4g") -> str:
    mean, std = row[f"{name}_mean"], row[f"{name}_std"]
    return f"{mean:{fmt}} ± {std:{fmt}}"


def _markdown(rows: list[dict[str, object]], measured: dict[str, object], s: Settings) -> str:
    budget = (
        f"{s.iters} iterations per run (as the paper)"
        if s.budget == "iterations"
        else f"population x {s.iters} cost evaluations per run"
    )
    lines = [
        "# Table 6: two-layer planner vs direct AMDBO vs direct DBO",
        "",
        f"Scenario `{SCENARIO}`; budget: {budget}; {s.runs} runs per method; base seed "
        f"{s.seed}. Mean ± sample std over runs; the paper's value in brackets. "
        "T is the sum of yaw turns in radians (the paper gives no unit). cost is Eq. 20 plus "
        "penalties of the returned route (after the same repair for every method: shortcut, "
        "altitude envelope, corner cuts, steering clear); best F is the optimiser's best cost "
        "before the repair; converged: first iteration within 1% of the run's final best F. "
        "Safe: the returned route has no violation by the exact checks (a pass closer than S "
        "counts); searched clean: the route as the optimiser left it has none. The direct "
        "methods place waypoints in ordered slices of the start-target axis across the "
        "airspace disc and start from a population around the straight line.",
        "",
        "| method | L (km) | H (m) | T (rad) | Df (km) | cost | best F | converged (it) | nfev "
        "| time (s) | penetrations | band viol. | median best F | safe | searched clean |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        cells = [str(row["method"])]
        for name in ("L_km", "H_m", "T", "Df_km"):
            cells.append(f"{_pm(row, name)} [{row[f'{name}_paper']}]")
        for name in ("cost", "best_f", "converged_at", "nfev", "seconds"):
            cells.append(_pm(row, name))
        cells.append(_pm(row, "penetrations", ".2g"))
        cells.append(_pm(row, "band_violations", ".2g"))
        cells.append(f"{row['best_f_median']:.4g}")
        cells.append(f"{row['safe_runs']} of {row['runs']}")
        cells.append(f"{row['searched_clean_runs']} of {row['runs']}")
        lines.append("| " + " | ".join(cells) + " |")
    m = measured
    lines += [
        "",
        f"Paper: {PAPER_CLAIM}; the two-layer method converges to "
        f"{PAPER_FIG16['two-layer'][0]} at iteration {PAPER_FIG16['two-layer'][1]}, direct DBO "
        f"to {PAPER_FIG16['direct-dbo'][0]} at iteration {PAPER_FIG16['direct-dbo'][1]} "
        "(Fig. 16 text).",
        "",
        *(
            f"Measured on {label}, paired by run index, against {method}: two-layer lower in "
            f"{m[f'{key}_lower_vs_{method}']} of {m[f'{key}_pairs_vs_{method}']} pairs "
            f"(Wilcoxon signed-rank p = {m[f'{key}_wilcoxon_p_vs_{method}']:.3g}); median "
            f"reduction {100 * m[f'{key}_reduction_vs_{method}_median']:.2f}% (mean "
            f"{100 * m[f'{key}_reduction_vs_{method}_mean']:.2f}% ± "
            f"{100 * m[f'{key}_reduction_vs_{method}_std']:.2f}%; ratio of means "
            f"{100 * m[f'{key}_reduction_of_means_vs_{method}']:.2f}%; a penalised route "
            "weighs in the means)."
            for key, label in (("best_f", "the best F before the repair"),
                               ("cost", "the returned route's cost after the repair"))
            for method in ("direct-amdbo", "direct-dbo")
        ),
        f"{m['two_layer_reaching_amdbo_final']} of {rows[0]['runs']} two-layer runs reach "
        f"direct AMDBO's mean final best F ({m['amdbo_mean_final']:.4g}); they do so after "
        f"{100 * m['iteration_fraction_to_reach_amdbo_mean']:.1f}% ± "
        f"{100 * m['iteration_fraction_to_reach_amdbo_std']:.1f}% of direct AMDBO's "
        "iterations.",
        "",
    ]
    return "\n".join(lines)


def summarize(
    settings: Settings, results: Sequence[tuple[PlanRun, Record]], out: Path
) -> list[Path]:
    """Write ``table6.csv`` and ``table6.md`` (``table6_evals.*`` under the evaluation budget)."""
    groups = by_method(results)
    rows = table_rows(groups)
    measured = claim(groups)
    name = f"table6{settings.budget_suffix}"
    return [
        write_text(out / f"{name}.csv", _csv([r | measured for r in rows])),
        write_text(out / f"{name}.md", _markdown(rows, measured, settings)),
    ]


EXPERIMENT = register(
    Experiment(
        name="table6",
        description="Table 6: two-layer vs direct AMDBO vs direct DBO on the paper scene",
        runs=runs,
        execute=execute,
        summarize=summarize,
        default_runs=10,
        default_iters=300,
        store=NAMESPACE,
    )
)
