"""Environment build, cylinder cover and clearance throughput: wall time and peak memory.

    .venv/bin/python benchmarks/env_speed.py [--repeats N] [--no-large]

Part 1 builds the built-in ``paper`` scenario at its own resolution (1.5 km, 934 x 934 cells)
and at resolutions that give about 1e6 and 1e7 cells over the same 1400 km square; for each it
prints the best-of-N wall and CPU time of ``build_dataset``, the wall time of
``cylinders_from_mask``, the peak traced memory of one build (tracemalloc, numpy allocations
included), the growth of the peak RSS over one build in a fresh process, the obstacle cells
and the cylinder count. Part 2 times ``segment_clearance_km`` for a layer-2 sized batch
(30 candidates x 24 segments x the paper scene's cylinders) and ``bilinear`` at a million
random points of the paper elevation grid.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
import tracemalloc

import numpy as np

from vastpath.env.build import build_dataset
from vastpath.env.obstacles import cylinders_from_mask, segment_clearance_km
from vastpath.env.sampling import bilinear
from vastpath.scenario import builtin


def best_time(fn, repeats: int) -> tuple[float, float, object]:
    """Best wall time and best CPU time (s, all threads) of ``repeats`` calls, last result.

    CPU time is the steadier figure on a machine shared with other jobs."""
    wall = cpu = math.inf
    result = None
    for _ in range(repeats):
        start, start_cpu = time.perf_counter(), time.process_time()
        result = fn()
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.process_time() - start_cpu)
    return wall, cpu, result


def peak_mib(fn) -> float:
    """Peak traced memory (MiB) of one call (Python and numpy allocations)."""
    tracemalloc.start()
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / 2**20


RSS_PROBE = """
import sys
from vastpath.env.build import build_dataset
from vastpath.scenario import builtin

def high_water_kib():  # VmHWM is this process's own; ru_maxrss carries the parent's over exec
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmHWM:"))

s = builtin("paper")
s.environment.resolution_km = float(sys.argv[1])
base = high_water_kib()
build_dataset(s)
print((high_water_kib() - base) / 1024)
"""


def peak_rss_mib(resolution_km: float) -> float:
    """Growth of the peak resident set (MiB, Linux VmHWM) over a build in a fresh process: it
    also sees memory that tracemalloc misses (the FFT library's own buffers)."""
    out = subprocess.run(
        [sys.executable, "-c", RSS_PROBE, str(resolution_km)],
        check=True,
        capture_output=True,
        text=True,
    )
    return float(out.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-large", action="store_true", help="skip the 1e7-cell grid")
    args = parser.parse_args()
    scenario = builtin("paper")
    side = 2 * scenario.airspace.radius_km
    resolutions = {"paper 1.5 km": 1.5, "1e6 cells": side / 1000, "1e7 cells": side / 3163}
    if args.no_large:
        resolutions.pop("1e7 cells")
    print(
        f"{'grid':<14}{'cells':>11}{'build s':>9}{'cpu s':>8}{'traced MiB':>11}"
        f"{'rss MiB':>9}{'obst.':>9}{'cyl s':>8}{'cyl':>6}"
    )
    paper_cylinders = paper_env = None
    for name, res in resolutions.items():
        scenario.environment.resolution_km = res
        build_s, build_cpu, ds = best_time(lambda: build_dataset(scenario), args.repeats)
        peak = peak_mib(lambda: build_dataset(scenario))
        rss = peak_rss_mib(res)
        cyl_s, _, cyl = best_time(lambda ds=ds: cylinders_from_mask(ds), args.repeats)
        paper_cylinders = cyl if paper_cylinders is None else paper_cylinders
        paper_env = ds if paper_env is None else paper_env
        cells = ds["obstacle"].size
        obstacles = int(ds["obstacle"].values.sum())
        print(
            f"{name:<14}{cells:>11,}{build_s:>9.3f}{build_cpu:>8.3f}{peak:>11.0f}"
            f"{rss:>9.0f}{obstacles:>9,}"
            f"{cyl_s:>8.3f}{len(cyl):>6}"
        )
    rng = np.random.default_rng(0)
    nodes = rng.uniform(-700, 700, (30, 25, 3))
    nodes[..., 2] = rng.uniform(0, 8000, (30, 25))
    seconds, _, d = best_time(
        lambda: segment_clearance_km(nodes[:, :-1], nodes[:, 1:], paper_cylinders), args.repeats
    )
    print(
        f"segment_clearance_km: {d.size:,} segment-cylinder pairs "
        f"({d.shape[0]} x {d.shape[1]} x {d.shape[2]}) in {seconds * 1e3:.1f} ms "
        f"({d.size / seconds / 1e6:.0f} M pairs/s)"
    )
    xy = rng.uniform(-700, 700, (2, 1_000_000))
    seconds, _, _ = best_time(lambda: bilinear(paper_env["elevation"], *xy), args.repeats)
    print(f"bilinear: 1,000,000 points on the paper elevation grid in {seconds * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
