"""Table 2: ACO, GA, IACO and D* Lite heading sequences on the m1 and m2 maps.

Each method runs ``runs`` times (seeded) on the map that the layer-1 stage of ``vastpath
plan`` makes of the built-in scenario (:func:`scenario_map`), with that scenario's heading
settings and ``iters`` iterations. The table gives the mean and standard deviation of HL, HT,
HP and J, the exact optimum J (the ``exact`` DP planner) beside them, and the paper's Table 2
values as printed. Fig. 7-8 and Fig. 9 declare the same runs, so they are computed once.

Beyond the paper, ``iaco-mean`` is IACO with the other reading of Eq. 17 (several ants on a
sub-region averaged rather than summed, ``pooling = "mean"``).

The budget option changes nothing here: ACO, IACO and GA all get ``ants x iters`` sequence
evaluations at most (ants that dead-end are not evaluated), D* Lite and the DP are searches.
"""

from __future__ import annotations

import csv
import functools
import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath import scenario as sc
from vastpath.atomic import write_text
from vastpath.experiments.experiment import Experiment, Record, Settings, register
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingPlanner

NAMESPACE = "headings"
MAPS = ("m1", "m2")
METHODS = ("aco", "ga", "iaco", "dstar")
VARIANTS = {"iaco-mean": {"method": "iaco", "pooling": "mean"}}
"""Beyond the paper: IACO with the other reading of Eq. 17 (``pooling = "mean"``)."""
DDOF = 1
"""Standard deviations are sample standard deviations over the runs."""

PAPER_TABLE2: Mapping[str, Mapping[str, tuple[str, str, str]]] = {
    # map: method: (HL, HT, HP) as printed in the paper's Table 2
    "m1": {
        "aco": ("1402", "0.375", "0.614"),
        "ga": ("1329", "0.592", "0.625"),
        "iaco": ("1161", "0.322", "0.614"),
        "dstar": ("1615", "0.977", "0.568"),
    },
    "m2": {
        "aco": ("5108", "1.008", "0.417"),
        "ga": ("5717", "1.283", "0.458"),
        "iaco": ("4298", "0.842", "0.411"),
        "dstar": ("6787", "1.255", "0.458"),
    },
}

CSV_COLUMNS = (
    "map",
    "method",
    "HL",
    "HT",
    "HP",
    "J",
    "J_std",
    "J_exact",
    "paper_HL",
    "paper_HT",
    "paper_HP",
)


@dataclass(frozen=True)
class HeadingRun:
    """Run ``index`` of heading planner ``method`` on the map of built-in scenario ``map``."""

    map: str
    method: str
    index: int


@functools.cache
def scenario_map(name: str) -> ProbabilityMap:
    """The layer-1 map of a built-in scenario as the layer-1 stage leaves it for
    ``vastpath plan`` (its rings, sectors and the sub-regions the passability check blocked,
    planned from the scenario's own seed), built once per process."""
    from vastpath.pipeline import plan_corridor, prepare_environment, stage_generators

    scenario = sc.builtin(name)
    return plan_corridor(prepare_environment(scenario), stage_generators(scenario)[0]).prob_map


def heading_settings(name: str, method: str, iterations: int) -> HeadingPlanner:
    """The scenario's heading settings with ``method`` (a planner or a variant's name) and
    ``iterations``."""
    base = sc.builtin(name).planner.heading
    update = VARIANTS.get(method, {"method": method})
    return base.model_copy(update={**update, "iterations": iterations})


def runs(settings: Settings) -> list[HeadingRun]:
    return [
        HeadingRun(name, method, index)
        for name in MAPS
        for method in (*METHODS, *VARIANTS)
        for index in range(settings.runs)
    ]


def result_record(res: HeadingResult) -> Record:
    """A heading result as a JSON record."""
    return {
        "J": res.J,
        **res.terms,
        "sequence": res.sequence.tolist(),
        "history": res.history.tolist(),
        "evaluations": res.evaluations,
    }


def execute(spec: HeadingRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """One seeded planner run on one map."""
    res = plan_headings(
        scenario_map(spec.map), heading_settings(spec.map, spec.method, settings.iters), seed
    )
    return result_record(res)


def exact_record(name: str) -> Record:
    """The exact optimum on a map (deterministic, cheap: computed in the summary)."""
    return result_record(plan_headings(scenario_map(name), heading_settings(name, "exact", 1)))


def group_records(results: Sequence[tuple[HeadingRun, Record]]) -> dict[tuple[str, str], list]:
    """Records by (map, method), runs in index order."""
    groups: dict[tuple[str, str], list[Record]] = {}
    for spec, record in sorted(results, key=lambda item: item[0].index):
        groups.setdefault((spec.map, spec.method), []).append(record)
    return groups


def _std(values: np.ndarray) -> float:
    return float(np.std(values, ddof=DDOF)) if values.size > DDOF else float("nan")


def table_rows(results: Sequence[tuple[HeadingRun, Record]]) -> list[dict]:
    """One row per (map, method) and one for the exact optimum of each map."""
    groups = group_records(results)
    rows = []
    for name in MAPS:
        exact = exact_record(name)
        for method in (*METHODS, *VARIANTS, "exact"):
            records = groups.get((name, method), [exact] if method == "exact" else [])
            if not records:
                continue
            row: dict = {"map": name, "method": method, "runs": len(records)}
            for key, column in (("HL_km", "HL"), ("HT_rad", "HT"), ("HP", "HP"), ("J", "J")):
                values = np.array([r[key] for r in records])
                row[column], row[f"{column}_std"] = float(values.mean()), _std(values)
            J = np.array([r["J"] for r in records])
            row["J_exact"] = exact["J"]
            row["hits"] = int(np.sum(J >= exact["J"] - 1e-12))
            row["evaluations"] = float(np.mean([r["evaluations"] for r in records]))
            row["paper"] = PAPER_TABLE2[name].get(method, ("", "", ""))
            rows.append(row)
    return rows


def rows_csv(rows: Sequence[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in rows:
        ours = [repr(row[c]) for c in ("HL", "HT", "HP", "J", "J_std", "J_exact")]
        writer.writerow([row["map"], row["method"], *ours, *row["paper"]])
    return buffer.getvalue()


def _pm(row: dict, column: str, digits: int) -> str:
    std = row[f"{column}_std"]
    spread = "" if np.isnan(std) else f" ± {std:.{digits}f}"
    return f"{row[column]:.{digits}f}{spread}"


def rows_markdown(rows: Sequence[dict], settings: Settings) -> str:
    lines = [
        "# Table 2: heading sequences, ours beside the paper's",
        "",
        f"{settings.runs} seeded runs per method and map, {settings.iters} iterations, base seed "
        f"{settings.seed}; mean ± sample std (ddof={DDOF}). HL = course length (km), HT = sum "
        "of heading changes (rad), HP = mean P of the sequence, J = Eq. 13. J_exact is the "
        "true optimum (DP); hits = runs whose J reaches it. The maps are those the layer-1 "
        "stage of `vastpath plan` leaves for the built-in scenarios `m1` and `m2` (its rings, "
        "sectors, any adaptation, and the sub-regions the passability check blocked), not the "
        "paper's (its maps are not published), so only the "
        "ranking of the methods can be compared with the paper's values.",
        "",
        "| map | method | HL | paper HL | HT | paper HT | HP | paper HP | J | J_exact | hits "
        "| evals |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        p = row["paper"]
        lines.append(
            f"| {row['map']} | {row['method']} | {_pm(row, 'HL', 1)} | {p[0]} "
            f"| {_pm(row, 'HT', 3)} | {p[1]} | {_pm(row, 'HP', 3)} | {p[2]} "
            f"| {_pm(row, 'J', 4)} | {row['J_exact']:.4f} | {row['hits']}/{row['runs']} "
            f"| {row['evaluations']:.0f} |"
        )
    return "\n".join(lines) + "\n"


def summarize(
    settings: Settings, results: Sequence[tuple[HeadingRun, Record]], out: Path
) -> list[Path]:
    """Write ``table2.csv`` and ``table2.md``."""
    rows = table_rows(results)
    return [
        write_text(out / "table2.csv", rows_csv(rows)),
        write_text(out / "table2.md", rows_markdown(rows, settings)),
    ]


register(
    Experiment(
        name="table2",
        description="Table 2: ACO, GA, IACO, D* Lite heading sequences on m1 and m2 vs the optimum",
        runs=runs,
        execute=execute,
        summarize=summarize,
        default_runs=30,
        default_iters=100,
        store=NAMESPACE,
    )
)
