"""`vastpath plan` over many seeds: how many routes pass the exact checks, and what is left.

    .venv/bin/python benchmarks/plan_seeds.py [--seeds 12] [--scenarios paper m1 m2]

For each scenario, one two-layer plan per seed (``plan(s, "two-layer", rng=seed)``, the default
settings), and per seed: violations by kind, L, T, the sub-regions blocked by the passability
check and whether no passable corridor was found. The last lines summarise each scenario:
violation-free routes, L and T ranges.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np

from vastpath import scenario as sc
from vastpath.env.build import build_environment
from vastpath.layer1.passability import PassabilityWarning
from vastpath.layer2.constraints import KINDS, count_kinds
from vastpath.pipeline import plan


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=12)
    parser.add_argument("--scenarios", nargs="+", default=["paper", "m1", "m2"])
    args = parser.parse_args()
    kinds = " ".join(f"{k[:5]:>5}" for k in KINDS)
    print(f"{'scenario':<9}{'seed':>5}{'L km':>8}{'T rad':>7} {kinds}  blocked  passable")
    summary = []
    for name in args.scenarios:
        s = sc.builtin(name)
        ds = build_environment(s)
        rows = []
        for seed in range(args.seeds):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", PassabilityWarning)
                r = plan(s, "two-layer", rng=seed, environment=ds)
            n = count_kinds(r.violations)
            passable = not any(issubclass(w.category, PassabilityWarning) for w in caught)
            rows.append((r.metrics["L_km"], r.metrics["T"], sum(n.values())))
            print(f"{name:<9}{seed:>5}{r.metrics['L_km']:>8.1f}{r.metrics['T']:>7.2f} "
                  + " ".join(f"{n[k]:>5}" for k in KINDS)
                  + f"  {len(r.blocked_impassable):>7}  {passable!s:>8}")  # fmt: skip
        a = np.array(rows)
        summary.append(
            f"{name}: {int((a[:, 2] == 0).sum())} of {len(a)} routes without violation; "
            f"L {a[:, 0].min():.0f}-{a[:, 0].max():.0f} km (mean {a[:, 0].mean():.1f}), "
            f"T {a[:, 1].min():.2f}-{a[:, 1].max():.2f} rad (mean {a[:, 1].mean():.2f})"
        )
    print("\n".join(["", *summary]))


if __name__ == "__main__":
    main()
