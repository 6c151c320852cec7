"""plan-batch throughput: missions per minute, serial, 2 processes and a Dask LocalCluster.

N missions against the paper target (starts at seeded bearings and ranges), one shared
environment, each executor into a fresh output folder, wall time from the start of
``run_batch`` (environment included) to the written summary:

    .venv/bin/python benchmarks/batch_throughput.py --missions 50 [--iterations 300]
        [--executors serial,process,dask] [--workers 2] [--out batch_throughput.json]
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from vastpath import scenario as sc
from vastpath.atomic import write_json
from vastpath.batch import load_missions, run_batch
from vastpath.runs.executors import DaskExecutor, ProcessExecutor, SerialExecutor


def missions_text(n: int, seed: int, iterations: int | None, folder: Path) -> Path:
    """A missions file of ``n`` starts 250-650 km from the paper target, and its scenario."""
    s = sc.builtin("paper")
    if iterations is not None:
        d = s.model_dump(mode="json", exclude_none=True)
        d["planner"]["route"]["iterations"] = iterations
        s = sc.from_dict(d)
    (folder / "scene.toml").write_text(s.to_toml())
    rng = np.random.default_rng(seed)
    bearing = rng.uniform(0, 2 * np.pi, n)
    rho = rng.uniform(250.0, 650.0, n)
    lines = ['scenario = "scene.toml"', f"seed = {seed}", ""]
    for i in range(n):
        x, y = rho[i] * np.cos(bearing[i]), rho[i] * np.sin(bearing[i])
        lines += ["[[mission]]", f'name = "m{i:03d}"', f"start_km = [{x:.3f}, {y:.3f}]", ""]
    path = folder / "missions.toml"
    path.write_text("\n".join(lines))
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--missions", type=int, default=50)
    ap.add_argument("--iterations", type=int, default=None, help="layer-2 iterations")
    ap.add_argument("--executors", default="serial,process,dask")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    results = {}
    with tempfile.TemporaryDirectory(prefix="vastpath-batch-") as tmp:
        folder = Path(tmp)
        missions = load_missions(missions_text(args.missions, args.seed, args.iterations, folder))
        for name in args.executors.split(","):
            pool = {
                "serial": SerialExecutor,
                "process": lambda: ProcessExecutor(args.workers),
                "dask": lambda: DaskExecutor(None, args.workers),
            }[name]()
            t0 = time.perf_counter()
            report = run_batch(missions, folder / f"out-{name}", pool, base_seed=args.seed)
            wall = time.perf_counter() - t0
            statuses = [r["status"] for r in report.rows]
            results[name] = {
                "workers": pool.workers,
                "missions": len(missions),
                "wall_s": wall,
                "missions_per_min": 60 * len(missions) / wall,
                "statuses": {s: statuses.count(s) for s in sorted(set(statuses))},
                "costs": [r["cost"] for r in report.rows],
            }
            print(f"{name} ({pool.workers} workers): {wall:.1f} s, "
                  f"{results[name]['missions_per_min']:.2f} missions/min, "
                  f"{results[name]['statuses']}", flush=True)  # fmt: skip
    costs = [tuple(r["costs"]) for r in results.values()]
    same = all(c == costs[0] for c in costs)
    print(json.dumps({k: {kk: vv for kk, vv in v.items() if kk != "costs"}
                      for k, v in results.items()} | {"same_plans": same}, indent=1))  # fmt: skip
    if args.out is not None:
        write_json(args.out, {"results": results, "same_plans": same})


if __name__ == "__main__":
    main()
