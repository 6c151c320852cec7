"""Layer-1 heading planners side by side: time per run, and IACO's gap to the exact optimum.

    .venv/bin/python benchmarks/heading_speed.py [--repeats N] [--maps N]

Part 1 times every planner (default settings: 50 ants / population, 100 iterations) and the
heading benchmark's uniform random walk on a random paper-sized map, on the map built from
the built-in ``paper`` scenario (when that map has a feasible route) and on the largest
heading-benchmark map (``h21``, 20 rings, 888 sub-regions), all in this one process, and
prints each median beside IACO's.
Part 2 runs IACO, ACO and GA with their defaults, and IACO with ``pooling="mean"``, on
``--maps`` random paper-sized maps (``ProbabilityMap.random(seed)``, seeds 0..N-1, planner
seed = map index) and compares them with the exact DP optimum. ``--ht`` instead prints, for
the maps of the built-in m1, m2 and paper scenarios, the range over every allowed sequence of
several readings of Table 2's HT (docs/notes/layer1-heading.md).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from vastpath import scenario as sc
from vastpath.env.build import build_dataset
from vastpath.errors import InputError
from vastpath.experiments.heading_bench import bench_map, run_method
from vastpath.layer1.decomposition import build_map
from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective, course_points, turn_angles
from vastpath.layer1.planners import plan_headings
from vastpath.layer1.planners.base import check_feasible
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingSettings

METHODS = ("iaco", "aco", "ga", "dstar", "exact", "random")


def time_method(prob_map: ProbabilityMap, method: str, repeats: int) -> list[float]:
    run_method(prob_map, method, 100, 0)  # warm-up
    out = []
    for seed in range(repeats):
        start = time.perf_counter()
        run_method(prob_map, method, 100, seed)
        out.append(time.perf_counter() - start)
    return out


def all_sequences(prob_map: ProbabilityMap) -> np.ndarray:
    """Every allowed heading sequence of a small map (brute force)."""
    succ = successor_table(prob_map.sectors)
    seqs = [[prob_map.start_subregion]]
    for _ in range(prob_map.start_ring):
        seqs = [[*q, int(v)] for q in seqs for v in succ[q[-1]]
                if v >= 0 and not prob_map.blocked[v]]  # fmt: skip
    return np.asarray(seqs)


def ht_readings() -> None:
    """Min, max and the J optimum's value of each HT reading over every allowed sequence."""
    from vastpath.experiments.heading_runs import heading_settings, scenario_map

    for name in ("m1", "m2", "paper"):
        pm = scenario_map(name)
        obj = HeadingObjective.from_settings(pm, heading_settings(name, "exact", 1))
        seqs = all_sequences(pm)
        pts = course_points(pm.start_km, obj.centroid_km, seqs)
        legs = np.diff(pts, axis=1)
        turns = turn_angles(legs[:, :-1], legs[:, 1:])
        bearing = np.arctan2(pts[:, 1:-1, 1], pts[:, 1:-1, 0])
        heading = np.arctan2(legs[..., 1], legs[..., 0])
        wrap = lambda a: np.abs(np.angle(np.exp(1j * a)))  # noqa: E731
        readings = {
            "sum of the N turns (default)": turns.sum(axis=1),
            "mean per turn (turn_measure=mean)": turns.mean(axis=1),
            "interior turns only": turns[:, 1:-1].sum(axis=1),
            "sum without the final leg": turns[:, :-1].sum(axis=1),
            "change of sector bearing": wrap(np.diff(bearing, axis=1)).sum(axis=1),
            "net heading change": wrap(heading[:, -1] - heading[:, 0]),
            "sum / theta_max": turns.sum(axis=1) / obj.theta_max_rad,
        }
        best = int(np.argmax(obj(seqs)))
        hl = np.linalg.norm(legs, axis=-1).sum(axis=1)
        print(f"\n{name}: {len(seqs)} sequences, HL {hl.min():.0f}-{hl.max():.0f} km")
        for label, v in readings.items():
            print(f"  {label:34s} {v.min():6.3f} - {v.max():6.3f}  optimum {v[best]:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--maps", type=int, default=20)
    parser.add_argument("--ht", action="store_true", help="print the HT readings and stop")
    args = parser.parse_args()
    if args.ht:
        ht_readings()
        return

    scenario = sc.builtin("paper")
    maps = {
        "ProbabilityMap.random(0)": ProbabilityMap.random(0),
        "paper scenario": build_map(build_dataset(scenario), scenario),
        "heading_bench h21": bench_map("h21"),
    }
    for name, prob_map in maps.items():
        print(f"\n{name}: {prob_map.n_rings} rings, {prob_map.n_subregions} sub-regions")
        try:
            check_feasible(prob_map)
        except InputError as err:
            print(f"  skipped: {err}")
            continue
        times = {m: time_method(prob_map, m, args.repeats) for m in METHODS}
        ref = statistics.median(times["iaco"])
        print(f"{'method':8} {'median ms':>10} {'min ms':>8} {'x IACO':>7}   ({args.repeats} runs)")
        for m, t in times.items():
            med = statistics.median(t)
            print(f"{m:8} {1e3 * med:10.2f} {1e3 * min(t):8.2f} {med / ref:7.3f}")

    print(f"\nquality on {args.maps} random paper-sized maps (defaults, seed = map index)")
    exact = np.array(
        [
            plan_headings(ProbabilityMap.random(i), HeadingSettings(method="exact")).J
            for i in range(args.maps)
        ]
    )
    print(f"{'method':10} {'hit %':>6} {'mean gap %':>11} {'max gap %':>10}")
    variants = {
        "iaco": HeadingSettings(method="iaco"),
        "iaco mean": HeadingSettings(method="iaco", pooling="mean"),
        "aco": HeadingSettings(method="aco"),
        "ga": HeadingSettings(method="ga"),
    }
    for m, settings in variants.items():
        J = np.array(
            [plan_headings(ProbabilityMap.random(i), settings, i).J for i in range(args.maps)]
        )
        gap = 100 * (exact - J) / exact
        hit = 100 * np.mean(gap < 1e-9)
        print(f"{m:10} {hit:6.0f} {gap.mean():11.3f} {gap.max():10.3f}")


if __name__ == "__main__":
    main()
