"""`vastpath plan` over many seeds: the status of every route by the exact checks.

    .venv/bin/python benchmarks/plan_seeds.py [--seeds 12] [--scenarios paper m1 m2 salish]

For each scenario, one two-layer plan per seed (``plan(s, "two-layer", rng=seed)``, the default
settings, the environment built once), and per seed: the status, violations by kind, L, T, the
sub-regions the passability check found impassable, whether the corridor passes and which layer-1
adaptation made it pass. The last lines count the safe routes of each scenario and in all.
"""

from __future__ import annotations

import argparse

import numpy as np

from vastpath import scenario as sc
from vastpath.layer2.constraints import KINDS, count_kinds
from vastpath.pipeline import plan, prepare_environment


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--scenarios", nargs="+", default=["paper", "m1", "m2", "salish"])
    args = parser.parse_args()
    kinds = " ".join(f"{k[:5]:>5}" for k in KINDS)
    print(f"{'scenario':<9}{'seed':>5} {'status':<7}{'L km':>8}{'T rad':>7} {kinds}"
          "  impassable passable adaptation")  # fmt: skip
    summary, safe_total, total = [], 0, 0
    for name in args.scenarios:
        s = sc.builtin(name)
        env = prepare_environment(s)
        rows = []
        for seed in range(args.seeds):
            r = plan(s, "two-layer", rng=seed, environment=env)
            n = count_kinds(r.violations)
            cp = r.corridor_plan
            rows.append((r.metrics["L_km"], r.metrics["T"], r.status == "safe"))
            m = r.metrics
            print(f"{name:<9}{seed:>5} {r.status:<7}{m['L_km']:>8.1f}{m['T']:>7.2f} "
                  + " ".join(f"{n[k]:>5}" for k in KINDS)
                  + f"  {len(cp.impassable):>10} {cp.passable!s:>8} {cp.adaptation}",
                  flush=True)  # fmt: skip
        a = np.array(rows, dtype=float)
        safe = int(a[:, 2].sum())
        safe_total, total = safe_total + safe, total + len(a)
        summary.append(
            f"{name}: {safe} of {len(a)} safe; "
            f"L {a[:, 0].min():.0f}-{a[:, 0].max():.0f} km (mean {a[:, 0].mean():.1f}), "
            f"T {a[:, 1].min():.2f}-{a[:, 1].max():.2f} rad (mean {a[:, 1].mean():.2f})"
        )
    print("\n".join(["", *summary, f"all: {safe_total} of {total} safe"]))


if __name__ == "__main__":
    main()
