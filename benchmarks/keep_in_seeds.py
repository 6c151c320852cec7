"""The keep-in region side by side: plans of a fenced scene with and without it.

    .venv/bin/python benchmarks/keep_in_seeds.py [--seeds 10]

The scene: the paper's scenario shrunk eightfold (95 km disc, 2 km grid, short searches) inside
a geofence (``--fence band``: a 40 km band around the straight start -> target line; ``L``: an
L whose inner corner cuts that line). For each method
(two-layer, direct-dbo, direct-amdbo) and seed, one plan on the same environment with its
keep-in region (every decoded waypoint moved inside the fence, ``vastpath.env.keep_in``) and
one with it removed (the search boxes of before). Printed per method and mode: the searched
routes (the optimiser's best) with a waypoint outside the fence, the safe returned routes, and
the median returned cost F.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from vastpath import scenario as sc
from vastpath.pipeline import plan, prepare_environment

FENCES = {
    "band": [[-95.0, -10.0], [5.0, -10.0], [5.0, 30.0], [-95.0, 30.0]],
    "L": [[-95.0, -12.0], [6.0, -12.0], [6.0, 8.0], [-40.0, 8.0], [-40.0, 32.0], [-95.0, 32.0]],
}
"""A 40 km wide band around the straight line, and an L whose inner corner cuts that line."""


def fenced_scene(fence: list[list[float]]) -> sc.Scenario:
    d = sc.builtin("paper").model_dump(mode="json", exclude_none=True)
    d["airspace"] = {"start_km": [-90.0, 20.0], "radius_km": 95.0}
    d["environment"]["resolution_km"] = 2.0
    for kind in ("elevation", "visibility", "wind"):
        for feature in d["environment"][kind].get("features", []):
            feature["range_km"] /= 8
            feature["width_km"] = 4.0
    d["decomposition"] = {"sectors": [8, 16], "min_ring_km": 15.0, "max_ring_km": 40.0}
    d["planner"]["heading"].update(ants=10, iterations=10)
    d["planner"]["path"].update(population=30, iterations=100, waypoints_direct=6)
    return sc.from_dict(d | {"geofence": {"vertices_km": fence}})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--fence", choices=sorted(FENCES), default="band")
    args = parser.parse_args()
    scene = fenced_scene(FENCES[args.fence])
    kept = prepare_environment(scene)
    free = dataclasses.replace(kept, keep_in=None)
    print(f"{'method':<14}{'keep-in':<9}{'searched outside':>18}{'safe':>10}{'median F':>11}")
    for method in ("two-layer", "direct-dbo", "direct-amdbo"):
        for label, env in (("on", kept), ("off", free)):
            outside, safe, cost = 0, 0, []
            for seed in range(args.seeds):
                r = plan(scene, method, rng=seed, environment=env)
                outside += int(not kept.geofence.contains(r.searched[:, :2]).all())
                safe += r.status == "safe"
                cost.append(r.terms["F"])
            print(f"{method:<14}{label:<9}{outside:>12} of {args.seeds:<3}{safe:>4} of "
                  f"{args.seeds:<3}{np.median(cost):>11.4f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
