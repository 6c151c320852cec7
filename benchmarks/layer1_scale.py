"""Layer 1 at scale: the layer-1 stage of ``paper`` on finer grids, this tree against a baseline.

    .venv/bin/python benchmarks/layer1_scale.py [--baseline a7fdf04] [--res 1.5 0.75 0.375]
        [--repeat 3]

For each resolution a child process per tree (``PYTHONPATH`` on its ``src``; the baseline is
a ``git archive`` of the revision) builds the environment once and times
:func:`~vastpath.pipeline.plan_corridor` (the map, the headings and the passability
replanning; best CPU seconds of ``--repeat``, seed 0). It prints a digest of everything the
stage returns (ring edges, sectors, P, blocked, statistics, the heading sequence, the
corridor, the impassable sub-regions): equal digests mean bit-identical results. The last
lines give CPU seconds per million cells and the time ratio against the cell ratio (1.0:
linear).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

_CHILD = r"""
import hashlib, json, sys, time
import numpy as np
from vastpath import scenario as sc
from vastpath.pipeline import plan_corridor, prepare_environment
res, repeat = float(sys.argv[1]), int(sys.argv[2])
s = sc.builtin("paper")
s = s.model_copy(update={"environment": s.environment.model_copy(update={"resolution_km": res})})
env = prepare_environment(s)
best = np.inf
for _ in range(repeat):
    c0 = time.process_time()
    plan = plan_corridor(env, np.random.default_rng(0))
    best = min(best, time.process_time() - c0)
m, h = plan.prob_map, hashlib.sha256()
for a in (m.edges_km, m.sectors, m.P, m.blocked, *(m.stats[k] for k in sorted(m.stats)),
          plan.heading.sequence, np.asarray(plan.impassable)):
    h.update(np.ascontiguousarray(a).tobytes())
h.update(repr((plan.corridor, plan.passable, plan.adaptation)).encode())
cells = env.dataset.sizes["x"] * env.dataset.sizes["y"]
print(json.dumps({"cells": cells, "cpu": best, "digest": h.hexdigest()[:16]}))
"""


def run(src: Path, res: float, repeat: int) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src), "VASTPATH_MAX_CELLS": "20000000"}
    cmd = [sys.executable, "-c", _CHILD, str(res), str(repeat)]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True,
                                     env=env).stdout)  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="a7fdf04")
    parser.add_argument("--res", type=float, nargs="+", default=[1.5, 0.75, 0.375])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", args.baseline], check=True,
                             capture_output=True).stdout  # fmt: skip
        subprocess.run(["tar", "-x", "-C", tmp], input=tar, check=True)
        trees = {"this tree": ROOT / "src", args.baseline: Path(tmp) / "src"}
        rows = [(res, {k: run(src, res, args.repeat) for k, src in trees.items()})
                for res in args.res]  # fmt: skip
    print(f"{'res km':>7} {'cells':>11} {'this CPU s':>10} {'base CPU s':>10} {'ratio':>6} same")
    for res, got in rows:
        a, b = got.values()
        same = a["digest"] == b["digest"]
        print(f"{res:>7} {a['cells']:>11,d} {a['cpu']:>10.3f} {b['cpu']:>10.3f} "
              f"{a['cpu'] / b['cpu']:>6.2f} {same}")  # fmt: skip
    for name in trees:
        first, last = rows[0][1][name], rows[-1][1][name]
        cell_ratio = last["cells"] / first["cells"]
        per = last["cpu"] / last["cells"] * 1e6
        grow = last["cpu"] / first["cpu"]
        print(f"{name}: {per:.3f} s per 1e6 cells at the finest; "
              f"{cell_ratio:.1f}x cells take {grow:.1f}x the time")  # fmt: skip


if __name__ == "__main__":
    main()
