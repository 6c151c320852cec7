"""Whether the optimisers of this tree give the same bits as those of another source tree.

    .venv/bin/python benchmarks/bit_identity.py --baseline /tmp/base/src [--iters 120]

Each tree runs in a child process (``PYTHONPATH=SRC`` for the baseline) and writes, for F1-F6:
single runs of DBO, DBO1-3, AMDBO (both brood clips) and SSA, seeds 0-1; batched runs
(``minimize_batch``, seeds 0-3) of the same and of GWO and IGWO under both leader rules. The
best points, histories and evaluation counts are compared key by key; the script prints how
many keys there are and which differ. A check for changes meant to be bit-identical (such as
compiling an update rule), not a timing.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

_CHILD = r"""
import sys
import numpy as np
from vastpath.optim import FUNCTIONS, minimize, minimize_batch
iters, out = int(sys.argv[1]), {}
def keep(key, r):
    out[key + "/x"], out[key + "/h"] = r.x, np.asarray(r.history)
    out[key + "/n"] = np.asarray(r.nfev)
for name in ["F1", "F2", "F3", "F4", "F5", "F6"]:
    F = FUNCTIONS.get(name)
    for m in ["dbo", "dbo1", "dbo2", "dbo3", "amdbo", "ssa"]:
        for i, r in enumerate(minimize_batch(F, m, range(4), max_iter=iters)):
            keep(f"batched/{name}/{m}/{i}", r)
        for seed in range(2):
            keep(f"single/{name}/{m}/{seed}", minimize(F, m, max_iter=iters, rng=seed))
            if m != "ssa":
                r = minimize(F, m, max_iter=iters, rng=seed, brood_clip="ordered")
                keep(f"single-ordered/{name}/{m}/{seed}", r)
    for m in ["gwo", "igwo"]:
        for rule in ["reference", "top3"]:
            runs = minimize_batch(F, m, range(4), max_iter=iters, leaders=rule)
            for i, r in enumerate(runs):
                keep(f"batched/{name}/{m}-{rule}/{i}", r)
np.savez(sys.argv[2], **out)
"""


def dump(src: str | None, iters: int, path: Path) -> dict[str, np.ndarray]:
    """The results of the tree ``src`` (None: this one)."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src
    subprocess.run([sys.executable, "-c", _CHILD, str(iters), str(path)], check=True, env=env)
    with np.load(path) as data:
        return {key: data[key] for key in data.files}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", required=True, metavar="SRC", help="source tree")
    parser.add_argument("--iters", type=int, default=120)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = dump(args.baseline, args.iters, Path(tmp) / "base.npz")
        ours = dump(None, args.iters, Path(tmp) / "ours.npz")
    keys = base.keys() | ours.keys()
    differ = sorted(k for k in keys if k not in base or k not in ours
                    or not np.array_equal(base[k], ours[k]))  # fmt: skip
    runs = len({k.rsplit("/", 1)[0] for k in ours})
    print(f"{runs} runs ({len(ours)} keys: best point, history, evaluations), {args.iters} "
          f"iterations; {len(differ)} keys differ from {args.baseline}")  # fmt: skip
    for key in differ[:20]:
        print("  differs:", key)


if __name__ == "__main__":
    main()
