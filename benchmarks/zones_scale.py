"""Zones and fences at scale: the paper scenario planned with a geofence and a polygon zone
of the maximum vertex count (``Vertices``: 10^5 each), peak memory and CPU time.

Each case runs in a fresh process: its peak RSS (``resource.getrusage``, the whole process)
and the wall and user + system CPU time of ``vastpath.plan(..., seed=0)``, environment
included (the layer-2 kernels loaded from numba's cache):

    .venv/bin/python benchmarks/zones_scale.py [--vertices 100000] [--cases fence,zone,both,across]
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time

import numpy as np

import vastpath
from vastpath import scenario as sc


def ring(centre: tuple[float, float], radius_km: float, n: int, waves: int) -> list:
    """``n`` vertices of a star-shaped (so simple) wavy ring around ``centre``."""
    t = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    r = radius_km * (1.0 + 0.03 * np.sin(waves * t))
    return np.column_stack([centre[0] + r * np.cos(t), centre[1] + r * np.sin(t)]).tolist()


def scenario(case: str, n: int) -> sc.Scenario:
    """The paper scenario with, by ``case``, a fence around start and target, a zone far
    from the route (south-east of the target), both, a zone across the straight line from
    start to target (``across``: the route must go round it), or none (``none``)."""
    d = sc.builtin("paper").model_dump(mode="json", exclude_none=True)
    if case in ("fence", "both"):
        d["geofence"] = {"vertices_km": ring((-337.0, 78.0), 440.0, n, 60)}
    if case in ("zone", "both"):
        d["zones"] = [{"name": "range", "kind": "polygon", "floor_m": 0.0, "ceiling_m": 9000.0,
                       "vertices_km": ring((250.0, -350.0), 150.0, n, 40)}]  # fmt: skip
    if case == "across":
        d["zones"] = [{"name": "range", "kind": "polygon", "floor_m": 0.0, "ceiling_m": 9000.0,
                       "vertices_km": ring((-337.0, 78.0), 60.0, n, 40)}]  # fmt: skip
    return sc.from_dict(d)


def run(case: str, n: int) -> dict:
    s = scenario(case, n)
    t0, cpu0 = time.perf_counter(), _cpu_s()
    result = vastpath.plan(s, seed=0)
    wall, cpu = time.perf_counter() - t0, _cpu_s() - cpu0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return {
        "case": case,
        "vertices": n,
        "status": result.status,
        "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1),
        "peak_rss_mb": round(peak),
    }


def _cpu_s() -> float:
    use = resource.getrusage(resource.RUSAGE_SELF)
    return use.ru_utime + use.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--vertices", type=int, default=100_000)
    ap.add_argument("--cases", default="fence,zone,both,across")
    ap.add_argument("--one", help=argparse.SUPPRESS)  # a single case, in this process
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run(args.one, args.vertices)))
        return
    print(f"{'case':6} {'vertices':>8} {'status':>7} {'wall s':>7} {'CPU s':>6} {'peak MB':>8}")
    for case in args.cases.split(","):
        out = subprocess.run(
            [sys.executable, __file__, "--one", case, "--vertices", str(args.vertices)],
            check=True,
            capture_output=True,
            text=True,
        )
        r = json.loads(out.stdout.splitlines()[-1])
        print(f"{r['case']:6} {r['vertices']:>8} {r['status']:>7} {r['wall_s']:>7} "
              f"{r['cpu_s']:>6} {r['peak_rss_mb']:>8}")  # fmt: skip


if __name__ == "__main__":
    main()
