"""The layer-2 cost of two source trees on the same problem, side by side, bit for bit.

    .venv/bin/python benchmarks/cost_ab.py OLD_REV [NEW_REV] [--rounds 3]

Each tree (a git worktree of the revision; the working tree when NEW_REV is omitted) builds
the paper scenario's two-layer problem with its own ``benchmarks/plan_speed.py``
(``corridor_problem``, seed 0) and times one cost evaluation of 1, 15 and 45 random decision
vectors (its ``median_ms``: CPU time, median of 200 / 60 calls) in a fresh process; the
trees alternate round by round and the medians over rounds are compared. Both trees then
cost the same 200 vectors, and the script says whether the values are bit-identical. OLD_REV
needs ``plan_speed.corridor_problem`` and ``median_ms`` (commits from 9e4c5ff on).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from plan_speed import worktree

ROOT = Path(__file__).resolve().parents[1]
SIZES = (1, 15, 45)
CHILD = r"""
import json, os, sys
sys.path.insert(0, os.environ["BENCH"])
import numpy as np
from plan_speed import corridor_problem, median_ms
problem, _ = corridor_problem()
out = {}
for n in (1, 15, 45):
    X = np.random.default_rng(1).random((n, problem.dim))
    out[n] = median_ms(lambda: problem(X), 200 if n == 1 else 60)
np.save(os.environ["VALUES"], problem(np.random.default_rng(2).random((200, problem.dim))))
print(json.dumps(out))
"""


@contextlib.contextmanager
def tree(rev: str | None) -> Iterator[Path]:
    """The working tree (``rev`` None) or a temporary detached worktree of ``rev``."""
    if rev is None:
        yield ROOT
    else:
        with worktree(rev) as path:
            yield path


def measure(src: Path, values: Path) -> dict[str, float]:
    env = os.environ | {"PYTHONPATH": str(src / "src"), "BENCH": str(src / "benchmarks"),
                        "VALUES": str(values), "OPENBLAS_NUM_THREADS": "1"}  # fmt: skip
    out = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True, text=True,
                         cwd=src, check=True)  # fmt: skip
    return json.loads(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new", nargs="?", default=None)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    times: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
    with tree(args.old) as old, tree(args.new) as new, tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            for label, src in (("old", old), ("new", new)):
                times[label].append(measure(src, Path(tmp) / f"{label}.npy"))
        same = np.array_equal(np.load(Path(tmp) / "old.npy"), np.load(Path(tmp) / "new.npy"))
    print(f"layer-2 cost, paper two-layer corridor: {args.old} against {args.new or 'working tree'}"
          f" ({args.rounds} alternating rounds, CPU ms per call, medians)")  # fmt: skip
    for n in map(str, SIZES):
        o = float(np.median([t[n] for t in times["old"]]))
        w = float(np.median([t[n] for t in times["new"]]))
        print(f"  {n:>3} routes: old {o:.3f}  new {w:.3f}  ratio {o / w:.2f}")
    print(f"  cost values of 200 routes bit-identical: {same}")


if __name__ == "__main__":
    main()
