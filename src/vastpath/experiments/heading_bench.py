"""Heading benchmark (beyond the paper): maps where the layer-1 planners differ.

The m1/m2 maps of Table 2 allow 27 and a few hundred heading sequences, so every method, a
uniform random walk included, finds their optimum. This benchmark runs them on 24 seeded maps
of the paper's scale or larger that allow at least 100 000 sequences each
(:mod:`vastpath.experiments.bench_maps`).

Every stochastic planner (IACO, IACO with ``pooling="mean"``, ACO, GA and a uniform random
walk, :func:`vastpath.experiments.random_walk.random_walk`) runs ``runs`` seeded times per
map, with the paper's 50 ants and ``iters`` iterations (Sec. 4.1.1), so at most ``50 x iters``
sequence evaluations; D* Lite is deterministic and runs once. Against the exact optimum J*
(the ``exact`` DP planner), the summary reports the hit rate (runs with J = J*), the mean and
the worst gap (J* - J) / J*.

The budget option changes nothing here (as in Table 2).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import write_text
from vastpath.errors import InputError
from vastpath.experiments import report
from vastpath.experiments.bench_maps import MAPS, bench_map, count_sequences
from vastpath.experiments.experiment import register
from vastpath.experiments.heading_runs import VARIANTS
from vastpath.experiments.random_walk import random_walk
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike
from vastpath.runs.campaign import Campaign, Record, Results, Settings
from vastpath.scenario import HeadingSettings

NAMESPACE = "heading_bench"
STOCHASTIC = ("iaco", "iaco-mean", "aco", "ga", "random")
DETERMINISTIC = ("dstar",)
METHODS = (*STOCHASTIC, *DETERMINISTIC)


def planner_settings(method: str, iterations: int) -> HeadingSettings:
    """The paper's heading settings (Sec. 4.1.1 defaults) with ``method`` and ``iterations``."""
    update = VARIANTS.get(method, {"method": "iaco" if method == "random" else method})
    return HeadingSettings(**update, iterations=iterations)


def run_method(
    prob_map: ProbabilityMap, method: str, iterations: int, rng: RngLike
) -> HeadingResult:
    """One run of ``method`` (a planner, a variant or ``random``) on ``prob_map``."""
    settings = planner_settings(method, iterations)
    if method == "random":
        return random_walk(prob_map, settings, rng)
    return plan_headings(prob_map, settings, rng)


@functools.cache
def exact_optimum(map_id: str) -> HeadingResult:
    """The exact optimum of a benchmark map (the DP, deterministic)."""
    return plan_headings(bench_map(map_id), HeadingSettings(method="exact"))


@dataclass(frozen=True)
class BenchRun:
    """Run ``index`` of ``method`` on benchmark map ``map``."""

    map: str
    method: str
    index: int


def runs(settings: Settings) -> list[BenchRun]:
    """``settings.runs`` seeds per stochastic method and map, one D* Lite run per map."""
    return [
        BenchRun(m.id, method, index)
        for m in MAPS
        for method in METHODS
        for index in range(settings.runs if method in STOCHASTIC else 1)
    ]


def execute(spec: BenchRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """One seeded run; a colony none of whose ants reached the target scores J = 0."""
    try:
        res = run_method(bench_map(spec.map), spec.method, settings.iters, seed)
    except InputError as err:
        if err.field != "planner.heading":
            raise
        return {"J": 0.0, "failed": True, "evaluations": 0, "sequence": []}
    return {
        "J": res.J,
        **res.terms,
        "failed": False,
        "evaluations": res.evaluations,
        "sequence": res.sequence.tolist(),
    }


def map_rows() -> list[dict]:
    """One row per benchmark map: its id, pattern, seed, size, sequences, blocked share."""
    rows = []
    for spec in MAPS:
        pm = bench_map(spec.id)
        best = exact_optimum(spec.id)
        rows.append(
            {
                "map": spec.id,
                "kind": spec.kind,
                "seed": spec.seed,
                "radius_km": spec.radius_km,
                "rings": pm.n_rings,
                "sectors": sector_text(pm.sectors),
                "subregions": pm.n_subregions,
                "sequences": count_sequences(pm),
                "blocked_share": float(pm.blocked.mean()),
                "J_exact": best.J,
                "HL_exact_km": best.terms["HL_km"],
                "HT_exact_rad": best.terms["HT_rad"],
            }
        )
    return rows


def sector_text(sectors: np.ndarray) -> str:
    """Sector counts from the inside out, runs compressed: ``8/16/32x10/64x4``."""
    parts, values = [], [int(s) for s in sectors]
    i = 0
    while i < len(values):
        j = i
        while j < len(values) and values[j] == values[i]:
            j += 1
        parts.append(f"{values[i]}" if j - i == 1 else f"{values[i]}x{j - i}")
        i = j
    return "/".join(parts)


def _stats(records: list[Record], j_star: np.ndarray) -> dict:
    """Runs, hits, failed runs, mean and worst gap (%) and mean evaluations of ``records``."""
    J = report.column(records, "J")
    gap = 100.0 * (j_star - J) / j_star
    return {
        "runs": len(J),
        "hits": report.hits(J, j_star),
        "failed": int(sum(bool(r.get("failed", False)) for r in records)),
        "mean_gap_pct": float(np.mean(gap)),
        "worst_gap_pct": float(np.max(gap)),
        "evaluations": float(np.mean(report.column(records, "evaluations"))),
    }


def result_rows(
    results: Results[BenchRun], exact: dict[str, float]
) -> tuple[list[dict], list[dict]]:
    """Per (map, method) and per method over all maps: runs, hits, mean and worst gap (%),
    mean evaluations, failed runs. A gap is ``(J* - J) / J*``; a hit a run with
    J >= J* - 1e-12; a failed run (no ant reached the target) has J = 0, a gap of 100 %."""
    per_map = report.grouped(results, lambda spec: (spec.map, spec.method))
    rows, totals = [], []
    for method in METHODS:
        pooled, stars = [], []
        for spec in MAPS:
            records = per_map.get((spec.id, method), [])
            if not records:
                continue
            j_star = np.full(len(records), exact[spec.id])
            rows.append({"map": spec.id, "kind": spec.kind, "method": method,
                         **_stats(records, j_star)})  # fmt: skip
            pooled += records
            stars.append(j_star)
        if pooled:
            mine = [r for r in rows if r["method"] == method]
            totals.append({"method": method, **_stats(pooled, np.concatenate(stars)),
                           "maps": len(stars),
                           "maps_all_hit": sum(r["hits"] == r["runs"] for r in mine),
                           "maps_no_hit": sum(r["hits"] == 0 for r in mine)})  # fmt: skip
    return rows, totals


def _pct(x: float) -> str:
    return f"{x:.2f} %"


def _map_cells(m: dict) -> list[object]:
    return [m["map"], m["kind"], m["seed"], f"{m['radius_km']:.0f}", m["rings"], m["sectors"],
            m["subregions"], f"{m['sequences']:,}", f"{m['blocked_share']:.3f}",
            f"{m['J_exact']:.4f}", f"{m['HL_exact_km']:.0f}",
            f"{m['HT_exact_rad']:.3f}"]  # fmt: skip


def _total_cells(t: dict) -> list[object]:
    return [t["method"], t["runs"], f"{t['hits'] / t['runs']:.1%}",
            f"{t['maps_all_hit']}/{t['maps']}", f"{t['maps_no_hit']}/{t['maps']}",
            _pct(t["mean_gap_pct"]), _pct(t["worst_gap_pct"]), f"{t['evaluations']:.0f}",
            t["failed"]]  # fmt: skip


def _per_map_rows(maps: Sequence[dict], rows: Sequence[dict], methods: list[str]) -> list:
    cell = {(r["map"], r["method"]): r for r in rows}
    table = []
    for m in maps:
        found = [cell.get((m["map"], method)) for method in methods]
        table.append([m["map"], m["kind"], *(
            "" if r is None else f"{r['hits']}/{r['runs']} ({r['mean_gap_pct']:.2f} %)"
            for r in found)])  # fmt: skip
    return table


MAP_HEADER = ("map", "kind", "seed", "radius km", "rings", "sectors (inside out)",
              "sub-regions", "allowed sequences", "blocked share", "J*", "HL* km",
              "HT* rad")  # fmt: skip
TOTAL_HEADER = ("method", "runs", "hit rate", "maps always hit", "maps never hit", "mean gap",
                "worst gap", "evaluations per run", "failed runs")  # fmt: skip


def markdown(
    settings: Settings, maps: Sequence[dict], rows: Sequence[dict], totals: Sequence[dict]
) -> str:
    methods = [t["method"] for t in totals]
    return report.markdown_text(
        [
            "# Heading benchmark: IACO, ACO, GA, D* Lite and a random walk against the optimum",
            "",
            f"{len(maps)} seeded maps (`vastpath.experiments.heading_bench.MAPS`), "
            f"{settings.runs} seeded runs per stochastic method and map (D* Lite: one, it is "
            f"deterministic), 50 ants x {settings.iters} iterations, base seed {settings.seed}. "
            "J* = the exact DP optimum; hit = a run reaching J*; gap = (J* - J) / J*. The "
            "random walk draws each move uniformly among the viable successors and evaluates "
            "exactly ants x iterations sequences; a run none of whose ants reached the target "
            "(failed) counts as J = 0.",
            "",
            "## Maps",
            "",
            *report.markdown_table(MAP_HEADER, (_map_cells(m) for m in maps)),
            "",
            "## Over all maps",
            "",
            *report.markdown_table(TOTAL_HEADER, (_total_cells(t) for t in totals)),
            "",
            "## Per map: hits / runs (mean gap)",
            "",
            *report.markdown_table(["map", "kind", *methods], _per_map_rows(maps, rows, methods)),
        ]
    )


MAP_COLUMNS = ("map", "kind", "seed", "radius_km", "rings", "sectors", "subregions",
               "sequences", "blocked_share", "J_exact", "HL_exact_km", "HT_exact_rad")  # fmt: skip
RESULT_COLUMNS = ("map", "kind", "method", "runs", "hits", "mean_gap_pct", "worst_gap_pct",
                  "evaluations", "failed")  # fmt: skip


def summarize(settings: Settings, results: Results[BenchRun], out: Path) -> list[Path]:
    """Write ``heading_bench.md``, ``heading_bench_maps.csv`` and ``heading_bench.csv``."""
    maps = map_rows()
    rows, totals = result_rows(results, {m["map"]: m["J_exact"] for m in maps})
    return [
        write_text(out / "heading_bench.md", markdown(settings, maps, rows, totals)),
        write_text(out / "heading_bench_maps.csv", report.csv_text(maps, MAP_COLUMNS)),
        write_text(out / "heading_bench.csv", report.csv_text(rows, RESULT_COLUMNS)),
    ]


DESCRIPTION = "Heading benchmark: 24 maps of >= 1e5 sequences, planners vs the DP optimum"
register(Campaign("heading_bench", DESCRIPTION, runs, execute, summarize, 30, 100, NAMESPACE))
