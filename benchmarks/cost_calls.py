"""The layer-2 cost on the populations a default plan passes it, this tree against a baseline.

    .venv/bin/python benchmarks/cost_calls.py --baseline /tmp/base/src [--rounds 5]

A child process per tree (``PYTHONPATH=SRC``) runs ``vastpath.plan`` on ``paper`` (seed 0)
with ``RouteCost.__call__`` recording every population it is given, then costs all of them
again ``--reps`` times and reports the CPU microseconds per call (median over the reps). The
trees alternate round by round; the medians over rounds and their ratio are printed, and the
recorded calls' values of both trees are compared bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path
from statistics import median

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CHILD = r"""
import json, sys, time
import numpy as np
import vastpath
from vastpath.layer2.cost import RouteCost
calls, original = [], RouteCost.__call__
def recording(self, routes):
    calls.append((self, np.array(routes)))
    return original(self, routes)
RouteCost.__call__ = recording
vastpath.plan("paper", seed=0)
RouteCost.__call__ = original
values = [cost(routes) for cost, routes in calls]
per_call = []
for _ in range(int(sys.argv[2])):
    t = time.process_time()
    for cost, routes in calls:
        cost(routes)
    per_call.append((time.process_time() - t) / len(calls) * 1e6)
np.save(sys.argv[1], np.concatenate(values))
print(json.dumps({"us": sorted(per_call)[len(per_call) // 2], "calls": len(calls),
                  "rows": sum(len(r) for _, r in calls)}))
"""


def measure(src: Path, values: Path, reps: int) -> dict[str, float]:
    """Microseconds per cost call (median of ``reps``) of the tree ``src``; values saved."""
    env = os.environ | {"PYTHONPATH": str(src), "OPENBLAS_NUM_THREADS": "1"}
    run = [sys.executable, "-c", CHILD, str(values), str(reps)]
    return json.loads(subprocess.run(run, env=env, check=True, capture_output=True,
                                     text=True).stdout)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", type=Path, required=True, help="the baseline's src")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--reps", type=int, default=5)
    args = parser.parse_args()
    trees = {"this": ROOT / "src", "baseline": args.baseline}
    us: dict[str, list[float]] = {k: [] for k in trees}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            for name, src in trees.items():
                out = measure(src, Path(tmp) / f"{name}.npy", args.reps)
                us[name].append(out["us"])
        this_v, base_v = (np.load(Path(tmp) / f"{k}.npy") for k in trees)
        same = this_v.tobytes() == base_v.tobytes()
    this, base = median(us["this"]), median(us["baseline"])
    print(f"calls {out['calls']}, rows {out['rows']}")
    print(f"us per call: this {this:.1f}, baseline {base:.1f}, ratio {this / base:.3f}")
    print("rounds:", json.dumps(us))
    print("values bit-identical" if same else "VALUES DIFFER")


if __name__ == "__main__":
    main()
