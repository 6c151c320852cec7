"""Layer-1 map speed: ``vastpath map`` wall time, and build_map time and memory vs raster size.

Run: ``.venv/bin/python benchmarks/map_speed.py [--cells 1e6 1e7] [--repeat 3] [--no-cli]``.
CPU time is printed beside wall time because the machine may be shared.

The scaling rasters are planted by formula (three obstacle arcs, smooth fields) so that only
the decomposition and the statistics pass are timed, not a field generator. Peak memory is the
largest traced allocation during ``build_map`` beyond the input Dataset (``tracemalloc``).
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc

import numpy as np
import xarray as xr

from vastpath.layer1.decomposition import build_map
from vastpath.scenario import builtin

RADIUS_KM = 700.0


def planted_environment(cells: float) -> xr.Dataset:
    """A ``[-R, R]^2`` raster of about ``cells`` cells with obstacle arcs at 200, 350, 500 km."""
    n = round(np.sqrt(cells))
    h = 2 * RADIUS_KM / n
    c = -RADIUS_KM + h * (np.arange(n) + 0.5)
    rho = np.hypot(c[None, :], c[:, None]).astype(np.float32)
    phi = np.arctan2(c[:, None], c[None, :]).astype(np.float32)
    elevation = 2500 + 1500 * np.sin(rho / 37) * np.cos(3 * phi)
    obstacle = np.zeros(rho.shape, bool)
    for r, centre in ((200, 0.5), (350, 2.5), (500, -2.0)):
        obstacle |= (np.abs(rho - r) < 12) & (np.abs(np.angle(np.exp(1j * (phi - centre)))) < 0.6)
    return xr.Dataset(
        {
            "elevation": (("y", "x"), elevation),
            "visibility": (("y", "x"), 6 + 4 * np.cos(rho / 53)),
            "wind": (("y", "x"), 10 + 8 * np.sin(phi + rho / 91)),
            "obstacle": (("y", "x"), obstacle),
        },
        coords={"x": c, "y": c},
        attrs={
            "resolution_km": h,
            "radius_km": RADIUS_KM,
            "start_x_km": -674.0,
            "start_y_km": 156.0,
        },
    )


def time_build_map(cells: float, repeat: int) -> tuple[float, float, float, int]:
    """Best wall and CPU time (s), peak extra memory (MB) of build_map, and the raster size."""
    ds = planted_environment(cells)
    scenario = builtin("paper")
    wall = cpu = np.inf
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        build_map(ds, scenario)
        wall = min(wall, time.perf_counter() - t0)
        cpu = min(cpu, time.process_time() - c0)
    tracemalloc.start()
    build_map(ds, scenario)
    peak = tracemalloc.get_traced_memory()[1] / 2**20
    tracemalloc.stop()
    return wall, cpu, peak, ds.sizes["x"] * ds.sizes["y"]


def time_cli(repeat: int) -> tuple[float, float]:
    """Best wall and CPU time (s, user + sys of the child) of ``vastpath map`` on the default
    scenario, imports included."""
    wall = cpu = np.inf
    with tempfile.TemporaryDirectory() as out:
        for _ in range(repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, "-m", "vastpath", "map", "--out", out],
                check=True,
                capture_output=True,
            )
            wall = min(wall, time.perf_counter() - t0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            used = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
            cpu = min(cpu, used)
    return wall, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=float, nargs="+", default=[1e6, 1e7])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--no-cli", action="store_true")
    args = parser.parse_args()
    if not args.no_cli:
        wall, cpu = time_cli(args.repeat)
        print(f"vastpath map (paper, default): {wall:.2f} s wall, {cpu:.2f} s CPU (target < 5 s)")
    rows = [time_build_map(c, args.repeat) for c in args.cells]
    print(f"{'cells':>12} {'wall s':>8} {'CPU s':>8} {'peak MB':>8} {'CPU s per 1e6':>14}")
    for wall, cpu, mb, n in rows:
        print(f"{n:>12,d} {wall:>8.3f} {cpu:>8.3f} {mb:>8.1f} {cpu / n * 1e6:>14.3f}")
    if len(rows) > 1:
        (w0, c0, m0, n0), (w1, c1, m1, n1) = rows[0], rows[-1]
        print(
            f"for {n1 / n0:.2f}x cells: wall ratio {w1 / w0:.2f}, CPU ratio {c1 / c0:.2f}, "
            f"peak memory ratio {m1 / m0:.2f}"
        )


if __name__ == "__main__":
    main()
