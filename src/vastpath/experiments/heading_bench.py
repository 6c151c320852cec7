"""Heading benchmark (beyond the paper): maps where the layer-1 planners differ.

The m1/m2 maps of Table 2 allow 27 and a few hundred heading sequences, so every method, a
uniform random walk included, finds their optimum. This benchmark builds ``len(MAPS)`` seeded
maps of the paper's scale (radius 700 km, Sec. 4.3.1) or larger, 13-20 rings of Eq. 11 moves,
each allowing at least ``MIN_SEQUENCES`` heading sequences (counted exactly by
:func:`count_sequences`), with four patterns of blocked sub-regions:

- ``scatter``: sub-regions blocked independently, P uniform (as ``ProbabilityMap.random``);
- ``walls``: arcs of a ring blocked across the start-target line and radial spokes, so the
  course must go round their ends;
- ``fog``: elliptical fog banks blocked, P lowered in a halo around them (Sec. 3.2's
  visibility grades);
- ``mixed``: walls, fog banks and a light scatter.

Outside ``scatter``, P is a smooth random field (Gaussian bumps) plus noise in [0.2, 0.8].

Every stochastic planner (IACO, IACO with ``pooling="mean"``, ACO, GA and a uniform random
walk, :func:`random_walk`) runs ``runs`` seeded times per map, with the paper's 50 ants and
``iters`` iterations (Sec. 4.1.1), so at most ``50 x iters`` sequence evaluations; D* Lite is
deterministic and runs once. Against the exact optimum J* (the ``exact`` DP planner), the
summary reports the hit rate (runs with J = J*), the mean and the worst gap (J* - J) / J*.

The budget option changes nothing here (as in Table 2).
"""

from __future__ import annotations

import csv
import functools
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import write_text
from vastpath.errors import InputError
from vastpath.experiments.experiment import Experiment, Record, Settings, register
from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.planners.base import check_feasible, make_result, viable_subregions
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.rng import RngLike, as_generator
from vastpath.scenario import HeadingPlanner

NAMESPACE = "heading_bench"
MIN_SEQUENCES = 100_000
"""Every benchmark map allows at least this many heading sequences."""
KINDS = ("scatter", "walls", "fog", "mixed")
STOCHASTIC = ("iaco", "iaco-mean", "aco", "ga", "random")
DETERMINISTIC = ("dstar",)
METHODS = (*STOCHASTIC, *DETERMINISTIC)
VARIANTS = {"iaco-mean": {"method": "iaco", "pooling": "mean"}}
"""IACO with the other reading of Eq. 17 (several ants on a sub-region averaged)."""
HIT_TOL = 1e-12
MAX_REDRAWS = 200


@dataclass(frozen=True)
class BenchMap:
    """How one benchmark map is drawn: its pattern ``kind``, ``seed`` and size."""

    id: str
    kind: str
    seed: int
    radius_km: float
    rings: int
    outer_sectors: int


def _bench_maps(count: int = 24) -> tuple[BenchMap, ...]:
    """``count`` maps cycling through the kinds, radius 700 / 1050 / 1400 km, 13-20 rings."""
    maps = []
    for i in range(count):
        radius = 700.0 * (1.0 + 0.5 * ((i // len(KINDS)) % 3))
        maps.append(
            BenchMap(
                id=f"h{i:02d}",
                kind=KINDS[i % len(KINDS)],
                seed=1000 + i,
                radius_km=radius,
                rings=13 + (i * 3) % 8,
                outer_sectors=32 if radius <= 700.0 else 64,
            )
        )
    return tuple(maps)


MAPS: tuple[BenchMap, ...] = _bench_maps()
MAP_BY_ID = {m.id: m for m in MAPS}


# --------------------------------------------------------------------------- maps


def count_sequences(prob_map: ProbabilityMap) -> int:
    """Exact number of allowed heading sequences from the start (Eq. 11 moves, no blocked
    sub-region): ``n(k) = sum of n(successors)``, ring by ring outward, ``n = 1`` on an
    unblocked innermost sub-region. Python integers, so no count overflows."""
    succ = successor_table(prob_map.sectors)
    count = np.where(~prob_map.blocked & (prob_map.ring_of == 0), 1, 0).astype(object)
    for r in range(1, prob_map.start_ring + 1):
        ring = np.arange(prob_map.offsets[r], prob_map.offsets[r + 1])
        cand = succ[ring]
        vals = np.where(cand >= 0, count[np.maximum(cand, 0)], 0).sum(axis=1)
        count[ring] = np.where(prob_map.blocked[ring], 0, vals)
    return int(count[prob_map.start_subregion])


def ring_layout(spec: BenchMap, gen: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Ring edges (widths jittered by +-25 % around R / rings) and sector counts: 8, 16, then
    32, and ``outer_sectors`` from 700 km out (each count keeps or doubles outward, Eq. 11)."""
    widths = gen.uniform(0.75, 1.25, spec.rings)
    edges = np.concatenate([[0.0], np.cumsum(widths / widths.sum() * spec.radius_km)])
    sectors = np.full(spec.rings, 32, dtype=np.int64)
    sectors[0], sectors[1] = 8, 16
    sectors[(edges[:-1] >= 700.0) & (np.arange(spec.rings) > 2)] = spec.outer_sectors
    return edges, sectors


def smooth_field(points: np.ndarray, radius_km: float, gen: np.random.Generator) -> np.ndarray:
    """A smooth random field in [0, 1] at ``points`` (six Gaussian bumps, min-max scaled)."""
    centres = _disc_points(6, radius_km, gen)
    widths = gen.uniform(0.15, 0.4, 6) * radius_km
    amps = gen.uniform(-1.0, 1.0, 6)
    d2 = np.sum((points[:, None, :] - centres[None]) ** 2, axis=-1)
    field = np.sum(amps * np.exp(-d2 / (2 * widths**2)), axis=1)
    span = np.ptp(field)
    return (field - field.min()) / span if span > 0 else np.full(len(points), 0.5)


def _disc_points(n: int, radius_km: float, gen: np.random.Generator) -> np.ndarray:
    r = radius_km * np.sqrt(gen.random(n))
    phi = gen.uniform(0.0, 2 * np.pi, n)
    return np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)


def _angle_gap(a: np.ndarray, b: float) -> np.ndarray:
    return np.abs(np.angle(np.exp(1j * (a - b))))


def walls(pm: ProbabilityMap, arcs: int, spokes: int, gen: np.random.Generator) -> np.ndarray:
    """Blocked mask of ``arcs`` ring arcs across the start-target line (30-80 degrees each
    side of a centre near the start's bearing) and ``spokes`` radial walls of 3-6 rings."""
    phi_start = float(np.arctan2(pm.start_km[1], pm.start_km[0]))
    b = pm.bounds
    mid = 0.5 * (b[:, 2] + b[:, 3])
    ring = pm.ring_of
    blocked = np.zeros(pm.n_subregions, dtype=bool)
    for _ in range(arcs):
        r = int(gen.integers(2, pm.start_ring - 1))
        centre = phi_start + gen.normal(0.0, 0.4)
        half = np.radians(gen.uniform(30.0, 80.0))
        blocked |= (ring == r) & (_angle_gap(mid, centre) <= half)
    for _ in range(spokes):
        angle = phi_start + gen.normal(0.0, 0.8)
        r0 = int(gen.integers(1, pm.start_ring - 2))
        r1 = min(r0 + int(gen.integers(3, 7)), pm.start_ring - 1)
        inside = (b[:, 2] <= np.mod(angle, 2 * np.pi)) & (np.mod(angle, 2 * np.pi) < b[:, 3])
        blocked |= inside & (ring >= r0) & (ring <= r1)
    return blocked


def fog_banks(
    pm: ProbabilityMap, banks: int, gen: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Blocked mask of ``banks`` elliptical fog banks near the start-target line, and a P
    factor in (0.4, 1] that lowers P in a halo around them."""
    phi_start = float(np.arctan2(pm.start_km[1], pm.start_km[0]))
    radius = float(pm.edges_km[-1])
    c = pm.centroid_km
    blocked = np.zeros(pm.n_subregions, dtype=bool)
    factor = np.ones(pm.n_subregions)
    for _ in range(banks):
        rho = gen.uniform(0.2, 0.85) * radius
        phi = phi_start + gen.normal(0.0, 0.6)
        centre = rho * np.array([np.cos(phi), np.sin(phi)])
        a, b = gen.uniform(0.08, 0.25) * radius, gen.uniform(0.04, 0.12) * radius
        turn = gen.uniform(0.0, np.pi)
        rot = np.array([[np.cos(turn), np.sin(turn)], [-np.sin(turn), np.cos(turn)]])
        u = (c - centre) @ rot.T
        scaled = np.hypot(u[:, 0] / a, u[:, 1] / b)
        blocked |= scaled <= 1.0
        factor *= 1.0 - 0.6 * np.exp(-np.maximum(scaled - 1.0, 0.0) / 0.5)
    return blocked, factor


def draw_pattern(
    spec: BenchMap, pm: ProbabilityMap, gen: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Blocked mask and P of one draw of ``spec.kind`` on the geometry of ``pm``."""
    n = pm.n_subregions
    noise = gen.uniform(0.0, 1.0, n)
    if spec.kind == "scatter":
        return gen.random(n) < 0.12, 0.2 + 0.6 * noise
    P = 0.2 + 0.6 * (0.5 * smooth_field(pm.centroid_km, spec.radius_km, gen) + 0.5 * noise)
    blocked = np.zeros(n, dtype=bool)
    if spec.kind in ("walls", "mixed"):
        two = spec.kind == "walls"
        blocked |= walls(pm, int(gen.integers(2, 4)) if two else 1, 2 if two else 1, gen)
    if spec.kind in ("fog", "mixed"):
        fog, factor = fog_banks(pm, int(gen.integers(2, 5)) if spec.kind == "fog" else 2, gen)
        blocked |= fog
        P = 0.2 + (P - 0.2) * factor
    if spec.kind == "mixed":
        blocked |= gen.random(n) < 0.05
    return blocked, P


@functools.cache
def bench_map(map_id: str) -> ProbabilityMap:
    """Benchmark map ``map_id``: its ring layout, then patterns redrawn from the same seeded
    stream until the start reaches the target through at least ``MIN_SEQUENCES`` sequences."""
    spec = MAP_BY_ID[map_id]
    gen = np.random.default_rng(spec.seed)
    edges, sectors = ring_layout(spec, gen)
    phi = gen.uniform(0.0, 2 * np.pi)
    start = 0.999 * spec.radius_km * np.array([np.cos(phi), np.sin(phi)])
    n = int(sectors.sum())
    free = ProbabilityMap(edges, sectors, np.full(n, 0.5), np.zeros(n, bool), start)
    for _ in range(MAX_REDRAWS):
        blocked, P = draw_pattern(spec, free, gen)
        blocked[free.start_subregion] = False
        P = np.where(blocked, 0.0, P)
        pm = ProbabilityMap(edges, sectors, P, blocked, start)
        if count_sequences(pm) >= MIN_SEQUENCES:
            return pm
    raise RuntimeError(f"map {map_id}: no draw with {MIN_SEQUENCES} sequences")


# --------------------------------------------------------------------------- planners


def uniform_walks(
    successors: np.ndarray,
    viable: np.ndarray,
    start: int,
    steps: int,
    walks: int,
    gen: np.random.Generator,
) -> np.ndarray:
    """``walks`` sequences ``(walks, steps + 1)`` from ``start``, each move drawn uniformly
    among the viable Eq. 11 successors of the current sub-region (never a dead end)."""
    rows = np.arange(walks)
    seqs = np.empty((walks, steps + 1), dtype=np.int64)
    seqs[:, 0] = start
    for i in range(steps):
        cand = successors[seqs[:, i]]
        ok = (cand >= 0) & viable[np.maximum(cand, 0)]
        pick = (gen.random(walks) * ok.sum(axis=1)).astype(np.int64)  # the k-th viable slot
        slot = np.argmax(np.cumsum(ok, axis=1) > pick[:, None], axis=1)
        seqs[:, i + 1] = cand[rows, slot]
    return seqs


def random_walk(prob_map: ProbabilityMap, settings: HeadingPlanner, rng: RngLike) -> HeadingResult:
    """Baseline: ``ants`` :func:`uniform_walks` per iteration for ``iterations`` iterations
    (viable successors: the GA's repair set), so exactly ``ants x iterations`` sequences are
    evaluated by Eq. 13; the best one wins."""
    check_feasible(prob_map)
    gen = as_generator(rng)
    objective = HeadingObjective.from_settings(prob_map, settings)
    succ = successor_table(prob_map.sectors)
    viable = viable_subregions(prob_map)
    best_seq, best_j = None, -np.inf
    history = np.empty(settings.iterations)
    for t in range(settings.iterations):
        seqs = uniform_walks(
            succ, viable, prob_map.start_subregion, prob_map.start_ring, settings.ants, gen
        )
        J = objective(seqs)
        i = int(np.argmax(J))
        if J[i] > best_j:
            best_seq, best_j = seqs[i].copy(), float(J[i])
        history[t] = best_j
    evaluations = settings.ants * settings.iterations
    return make_result(objective, best_seq, evaluations, "random", history)


def planner_settings(method: str, iterations: int) -> HeadingPlanner:
    """The paper's heading settings (Sec. 4.1.1 defaults) with ``method`` and ``iterations``."""
    update = VARIANTS.get(method, {"method": "iaco" if method == "random" else method})
    return HeadingPlanner(**update, iterations=iterations)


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
    return plan_headings(bench_map(map_id), HeadingPlanner(method="exact"))


# --------------------------------------------------------------------------- experiment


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


def result_rows(
    results: Sequence[tuple[BenchRun, Record]], exact: dict[str, float]
) -> tuple[list[dict], list[dict]]:
    """Per (map, method) and per method over all maps: runs, hits, mean and worst gap (%),
    mean evaluations, failed runs. A gap is ``(J* - J) / J*``; a hit a run with
    J >= J* - 1e-12; a failed run (no ant reached the target) has J = 0, a gap of 100 %."""
    per_map: dict[tuple[str, str], list[Record]] = {}
    for spec, record in results:
        per_map.setdefault((spec.map, spec.method), []).append(record)

    def stats(records: list[Record], j_star: np.ndarray) -> dict:
        J = np.array([r["J"] for r in records])
        gap = 100.0 * (j_star - J) / j_star
        return {
            "runs": len(J),
            "hits": int(np.sum(J >= j_star - HIT_TOL)),
            "failed": int(sum(bool(r.get("failed", False)) for r in records)),
            "mean_gap_pct": float(np.mean(gap)),
            "worst_gap_pct": float(np.max(gap)),
            "evaluations": float(np.mean([r["evaluations"] for r in records])),
        }

    rows, totals = [], []
    for method in METHODS:
        pooled, stars = [], []
        for spec in MAPS:
            records = per_map.get((spec.id, method), [])
            if not records:
                continue
            j_star = np.full(len(records), exact[spec.id])
            rows.append({"map": spec.id, "kind": spec.kind, "method": method,
                         **stats(records, j_star)})  # fmt: skip
            pooled += records
            stars.append(j_star)
        if pooled:
            row = {"method": method, **stats(pooled, np.concatenate(stars))}
            row["maps"] = len(stars)
            row["maps_all_hit"] = sum(
                1 for r in rows if r["method"] == method and r["hits"] == r["runs"]
            )
            row["maps_no_hit"] = sum(1 for r in rows if r["method"] == method and r["hits"] == 0)
            totals.append(row)
    return rows, totals


def _pct(x: float) -> str:
    return f"{x:.2f} %"


def markdown(
    settings: Settings, maps: Sequence[dict], rows: Sequence[dict], totals: Sequence[dict]
) -> str:
    lines = [
        "# Heading benchmark: IACO, ACO, GA, D* Lite and a random walk against the optimum",
        "",
        f"{len(maps)} seeded maps (`vastpath.experiments.heading_bench.MAPS`), "
        f"{settings.runs} seeded runs per stochastic method and map (D* Lite: one, it is "
        f"deterministic), 50 ants x {settings.iters} iterations, base seed {settings.seed}. "
        "J* = the exact DP optimum; hit = a run reaching J*; gap = (J* - J) / J*. The random "
        "walk draws each move uniformly among the viable successors and evaluates exactly "
        "ants x iterations sequences; a run none of whose ants reached the target (failed) "
        "counts as J = 0.",
        "",
        "## Maps",
        "",
        "| map | kind | seed | radius km | rings | sectors (inside out) | sub-regions "
        "| allowed sequences | blocked share | J* | HL* km | HT* rad |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m in maps:
        lines.append(
            f"| {m['map']} | {m['kind']} | {m['seed']} | {m['radius_km']:.0f} | {m['rings']} "
            f"| {m['sectors']} | {m['subregions']} | {m['sequences']:,} "
            f"| {m['blocked_share']:.3f} | {m['J_exact']:.4f} | {m['HL_exact_km']:.0f} "
            f"| {m['HT_exact_rad']:.3f} |"
        )
    lines += [
        "",
        "## Over all maps",
        "",
        "| method | runs | hit rate | maps always hit | maps never hit | mean gap | worst gap "
        "| evaluations per run | failed runs |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for t in totals:
        lines.append(
            f"| {t['method']} | {t['runs']} | {t['hits'] / t['runs']:.1%} "
            f"| {t['maps_all_hit']}/{t['maps']} | {t['maps_no_hit']}/{t['maps']} "
            f"| {_pct(t['mean_gap_pct'])} | {_pct(t['worst_gap_pct'])} "
            f"| {t['evaluations']:.0f} | {t['failed']} |"
        )
    methods = [t["method"] for t in totals]
    lines += [
        "",
        "## Per map: hits / runs (mean gap)",
        "",
        "| map | kind | " + " | ".join(methods) + " |",
        "|---|---|" + "---|" * len(methods),
    ]
    cell = {(r["map"], r["method"]): r for r in rows}
    for m in maps:
        cells = []
        for method in methods:
            r = cell.get((m["map"], method))
            cells.append(
                "" if r is None else f"{r['hits']}/{r['runs']} ({r['mean_gap_pct']:.2f} %)"
            )
        lines.append(f"| {m['map']} | {m['kind']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


MAP_COLUMNS = ("map", "kind", "seed", "radius_km", "rings", "sectors", "subregions",
               "sequences", "blocked_share", "J_exact", "HL_exact_km", "HT_exact_rad")  # fmt: skip
RESULT_COLUMNS = ("map", "kind", "method", "runs", "hits", "mean_gap_pct", "worst_gap_pct",
                  "evaluations", "failed")  # fmt: skip


def _csv(rows: Sequence[dict], columns: Sequence[str]) -> str:
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        writer.writerow([row[c] for c in columns])
    return buffer.getvalue()


def summarize(
    settings: Settings, results: Sequence[tuple[BenchRun, Record]], out: Path
) -> list[Path]:
    """Write ``heading_bench.md``, ``heading_bench_maps.csv`` and ``heading_bench.csv``."""
    maps = map_rows()
    rows, totals = result_rows(results, {m["map"]: m["J_exact"] for m in maps})
    return [
        write_text(out / "heading_bench.md", markdown(settings, maps, rows, totals)),
        write_text(out / "heading_bench_maps.csv", _csv(maps, MAP_COLUMNS)),
        write_text(out / "heading_bench.csv", _csv(rows, RESULT_COLUMNS)),
    ]


register(
    Experiment(
        name="heading_bench",
        description="Heading benchmark: 24 maps of >= 1e5 sequences, planners vs the DP optimum",
        runs=runs,
        execute=execute,
        summarize=summarize,
        default_runs=30,
        default_iters=100,
        store=NAMESPACE,
    )
)
