"""The keep-in region side by side: plans of a fenced scene with and without it.

    .venv/bin/python benchmarks/keep_in_seeds.py [--seeds 10]

The scene: the paper's scenario shrunk eightfold (95 km disc, 2 km grid, short searches) inside
a geofence (``--fence band``: a 40 km band around the straight start -> target line; ``L``: an
L whose inner corner cuts that line). For each method
(two-layer, direct-dbo, direct-amdbo) and seed, one plan on the same environment with its
keep-in region (every decoded waypoint moved inside the fence, ``vastpath.env.keep_in``) and
one with it removed (the search boxes of before). Printed per method and mode: the searched
routes (the optimiser's best) with a waypoint outside the fence, the returned routes that leave
the fence (a ``geofence`` violation), the safe returned routes, and the median returned cost F.
Only the public API is used, so ``PYTHONPATH=<another tree>/src`` runs it on older code.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' scenes
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.pipeline import plan, prepare_environment

FENCES = {
    "band": [[-95.0, -10.0], [5.0, -10.0], [5.0, 30.0], [-95.0, 30.0]],
    "L": [[-95.0, -12.0], [6.0, -12.0], [6.0, 8.0], [-40.0, 8.0], [-40.0, 32.0], [-95.0, 32.0]],
}
"""A 40 km wide band around the straight line, and an L whose inner corner cuts that line."""


def fenced_scene(fence: list[list[float]]) -> sc.Scenario:
    """The tests' small scene (:func:`tests.helpers.pipeline_scenes.small_scenario`) with
    searches of population 30 and 100 iterations, inside ``fence``."""
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["planner"]["route"].update(population=30, iterations=100)
    return sc.from_dict(d | {"geofence": {"vertices_km": fence}})


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--fence", choices=sorted(FENCES), default="band")
    args = parser.parse_args()
    scene = fenced_scene(FENCES[args.fence])
    kept = prepare_environment(scene)
    free = dataclasses.replace(kept, keep_in=None)
    print(f"{'method':<14}{'keep-in':<9}{'searched outside':>18}{'returned outside':>18}"
          f"{'safe':>10}{'median F':>11}")  # fmt: skip
    for method in ("two-layer", "direct-dbo", "direct-amdbo"):
        for label, env in (("on", kept), ("off", free)):
            outside, left, safe, cost = 0, 0, 0, []
            for seed in range(args.seeds):
                r = plan(scene, method, rng=seed, environment=env)
                outside += int(not kept.geofence.contains(r.searched[:, :2]).all())
                left += any(v.kind == "geofence" for v in r.violations)
                safe += r.status == "safe"
                cost.append(r.terms["F"])
            print(f"{method:<14}{label:<9}{outside:>12} of {args.seeds:<3}{left:>12} of "
                  f"{args.seeds:<3}{safe:>4} of "
                  f"{args.seeds:<3}{np.median(cost):>11.4f}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
