"""Speed of layer 2 on the ``paper`` scenario, measured side by side in one run.

    .venv/bin/python benchmarks/plan_speed.py [--repeats 20] [--profile]

Prints, for one population of 30 random decision vectors: the time of one cost evaluation
(corridor problem with the cylinders near the corridor, the same with all cylinders, the
direct problem) and of its parts (decode, obstacle clearance, band sampling), as medians over
``--repeats``; then the wall time of whole plans per method. ``--profile`` adds a cProfile of
one two-layer plan. BLAS runs on one thread.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import cProfile
import io
import pstats
import time
from collections.abc import Callable

import numpy as np

from vastpath import scenario as sc
from vastpath.env.build import build_environment
from vastpath.env.obstacles import cylinders_from_mask
from vastpath.layer1.decomposition import build_map
from vastpath.layer1.planners import plan_headings
from vastpath.layer2.constraints import Limits, band_violation, obstacle_clearance_km
from vastpath.layer2.cost import PathCost, PathProblem, Weights
from vastpath.layer2.encoding import AltitudeBand, CorridorEncoding, DirectEncoding
from vastpath.pipeline import corridor_box, plan, terrain_of


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()

    s = sc.builtin("paper")
    ds = build_environment(s)
    uav, path = s.uav, s.planner.path
    band = AltitudeBand(uav.altitude_min_m, uav.altitude_max_m, uav.ceiling_m)
    terrain = terrain_of(ds)
    cyl = cylinders_from_mask(ds)
    prob_map = build_map(ds, s)
    corridor = plan_headings(prob_map, s.planner.heading, 0).corridor(prob_map)
    start_xy = np.array([ds.attrs["start_x_km"], ds.attrs["start_y_km"]])
    start = np.array([*start_xy, float(terrain(*start_xy)) + uav.altitude_min_m])
    target = np.array([0.0, 0.0, float(terrain(0.0, 0.0)) + uav.altitude_min_m])
    lo, hi = corridor_box(corridor, start)
    near = cyl.near_box(lo, hi, margin_km=uav.safety_distance_m / 1e3)
    weights = Weights(path.weights, path.scale_smoothness, path.scale_safety, path.penalty)

    def problem(encoding, cylinders) -> PathProblem:
        limits = Limits(terrain, band, cylinders, uav.safety_distance_m / 1e3,
                        np.radians(uav.max_pitch_deg), np.radians(uav.max_yaw_deg),
                        float(ds.attrs["resolution_km"]))  # fmt: skip
        return PathProblem(encoding, PathCost(start, target, limits, weights))

    corr_enc = CorridorEncoding(corridor, path.waypoints_per_ring, terrain, band)
    direct_enc = DirectEncoding(path.waypoints_direct, float(ds.attrs["radius_km"]),
                                start[:2], target[:2], terrain, band)  # fmt: skip
    rows = []
    rng = np.random.default_rng(0)
    for name, enc, cylinders in (
        ("corridor, cylinders near it", corr_enc, near),
        ("corridor, all cylinders", corr_enc, cyl),
        ("direct, all cylinders", direct_enc, cyl),
    ):
        prob = problem(enc, cylinders)
        X = rng.random((path.population, prob.dim))
        routes = prob.routes(X)
        lim = prob.cost.limits
        rows.append((
            name, len(cylinders),
            median_ms(lambda p=prob, x=X: p(x), args.repeats),
            median_ms(lambda p=prob, x=X: p.routes(x), args.repeats),
            median_ms(lambda r=routes, c=cylinders: obstacle_clearance_km(r, c), args.repeats),
            median_ms(lambda r=routes, li=lim: band_violation(r, li.terrain, li.band, li.step_km,
                                                               1.0), args.repeats),
        ))  # fmt: skip
    print(f"one cost evaluation of {path.population} routes (median ms over {args.repeats}):")
    print(f"{'problem':32s} {'cyl':>5s} {'total':>8s} {'decode':>8s} {'clear':>8s} {'band':>8s}")
    for name, m, *ms in rows:
        print(f"{name:32s} {m:5d} " + " ".join(f"{v:8.2f}" for v in ms))
    print(f"ratio all/near cylinders (corridor): {rows[1][2] / rows[0][2]:.2f}x; "
          f"direct/corridor: {rows[2][2] / rows[0][2]:.2f}x")  # fmt: skip

    print("\nwhole plans (paper scenario, default settings, seed 0):")
    for method in ("two-layer", "direct-amdbo", "direct-dbo"):
        res = plan(s, method, rng=0, environment=ds)
        t = res.timings_s
        print(f"{method:14s} layer1 {t['layer1']:6.2f} s  layer2 {t['layer2']:6.2f} s  "
              f"nfev {res.optimisation.nfev}  ms/eval-batch "
              f"{1e3 * t['layer2'] / res.optimisation.nit:.1f}")  # fmt: skip

    if args.profile:
        prof = cProfile.Profile()
        prof.runcall(plan, s, "two-layer", 0)
        buf = io.StringIO()
        pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(12)
        print(buf.getvalue())


if __name__ == "__main__":
    main()
