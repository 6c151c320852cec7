"""What the refine stage and the complete finder do to a plan's route, seed by seed.

    .venv/bin/python benchmarks/refine_gain.py [--scenarios paper,m1,m2] [--seeds 0-3]

For each scenario and seed: layer 2's route as the paper's method returns it (the search and
its repair, ``refine=False``), the same route after the refine stage, and the complete finder's
route refined (what the default plan may take instead, ``pipeline.with_complete_route``):
length (km), turn sum (rad) and the exact checks' violations, and the refine stage's CPU time.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from vastpath import scenario as sc
from vastpath.finder import find_route
from vastpath.layer2.constraints import Limits, check_route
from vastpath.layer2.cost import RouteCost
from vastpath.layer2.metrics import route_metrics
from vastpath.pipeline import plan_corridor, plan_route, prepare_environment, stage_generators
from vastpath.refine import refine_route


def row(label: str, route: np.ndarray, env, limits: Limits) -> str:
    m = route_metrics(route, env.cylinders)
    return (f"{label} L {m['L_km']:8.1f} km  T {m['T']:5.2f} rad  "
            f"violations {len(check_route(route, limits))}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenarios", default="paper,m1,m2")
    ap.add_argument("--seeds", default="0-3")
    args = ap.parse_args()
    lo, _, hi = args.seeds.partition("-")
    seeds = range(int(lo), int(hi or lo) + 1)
    for name in args.scenarios.split(","):
        s = sc.resolve(name)
        env = prepare_environment(s)
        limits = Limits.of(env)
        cost = RouteCost.of(env.start, env.target, limits, s.planner.route)
        found = find_route(env)
        finder = refine_route(found.route, limits, cost)
        for seed in seeds:
            g1, g2 = stage_generators(s, seed)
            searched = plan_route(env, plan_corridor(env, g1), g2, refine=False).route
            t = time.process_time()
            refined = refine_route(searched, limits, cost)
            cpu = time.process_time() - t
            print(f"{name} seed {seed}:")
            print("  " + row("layer 2          ", searched, env, limits))
            print("  " + row("layer 2, refined ", refined, env, limits) + f"  ({cpu:.2f} s)")
            print("  " + row("finder, refined  ", finder, env, limits))


if __name__ == "__main__":
    main()
