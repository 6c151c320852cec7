"""The route finder on random zone fields: how often it returns a safe route, an unsafe one,
or proves that none exists.

    .venv/bin/python benchmarks/finder_random.py [--scenes 60]

Scene k: the 20 km test scene of ``tests/helpers/finder_scenes.py`` (0.25 km cells, S 0.8 km)
with 3-13 random cylinder and rectangle zones (seed k); odd k on hills (500 m std, 3 km
correlation) under a 200-900 m band, even k on flat ground. Prints the outcome per kind of
ground and every violation left.
"""

from __future__ import annotations

import argparse
import collections
import time

import numpy as np
from tests.helpers.finder_scenes import flat_env, random_zones

from vastpath.errors import InputError, PlanInfeasible
from vastpath.finder import find_route


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=60)
    args = ap.parse_args()
    outcome: dict[str, collections.Counter] = {"flat": collections.Counter(),
                                               "hills": collections.Counter()}  # fmt: skip
    cpu = time.process_time()
    for k in range(args.scenes):
        ground = "hills" if k % 2 else "flat"
        hills = {"source": "synthetic", "seed": k, "mean": 1500.0, "std": 500.0,
                 "correlation_km": 3.0, "min": 0.0}  # fmt: skip
        extra = {"elevation": hills, "uav": {"altitude_max_m": 900.0}} if k % 2 else {}
        try:
            env = flat_env(zones=random_zones(np.random.default_rng(k)), **extra)
        except InputError:
            outcome[ground]["end inside a zone"] += 1
            continue
        try:
            found = find_route(env)
        except PlanInfeasible as err:
            outcome[ground]["infeasible"] += 1
            print(f"scene {k} ({ground}): infeasible: {err.reason}")
            continue
        outcome[ground]["safe" if found.safe else "unsafe"] += 1
        for v in found.violations:
            print(f"scene {k} ({ground}): {v}")
    for ground, counts in outcome.items():
        print(f"{ground}: " + ", ".join(f"{n} {what}" for what, n in sorted(counts.items())))
    print(f"{time.process_time() - cpu:.1f} CPU s")


if __name__ == "__main__":
    main()
