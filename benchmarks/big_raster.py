"""DEMs larger than memory: wall time and peak memory per raster size, for the two chunked paths.

    .venv/bin/python benchmarks/big_raster.py [--sizes 1e7,1e8,4e8] [--dir /tmp/vastpath-big]
                                              [--chunk 1024] [--keep]

For each size it writes a float32 GeoTIFF of that many cells on the target-centred frame
(square covering the paper's 700 km airspace, tiled, generated window by window so the writer
never holds the raster), then measures two jobs, each in a fresh process:

- ``map``: :func:`vastpath.layer1.chunked.chunked_map` on the raster at full resolution (ring
  profile pass + sub-region sums pass, paper scenario settings, constant weather);
- ``read``: :func:`vastpath.env.io.read_field` of the raster onto the paper's 1.5 km grid
  (934 x 934 cells; block mean over the raster's dask chunks, then bilinear).

Each reports wall time, CPU time and the process's peak resident memory (psutil sampling
every 20 ms, and ``getrusage`` max RSS). The last lines fit time = offset + slope x cells and
give seconds per 1e8 cells and the time ratio against the cell ratio (1.0 = linear; below 1
when the fixed offset matters), for wall and CPU time (CPU time is the steadier figure on a
shared machine).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

TARGET = (49.0, -124.0)
RADIUS_KM = 700.0
TILE = 512


def terrain(x_km: np.ndarray, y_km: np.ndarray) -> np.ndarray:
    """A smooth synthetic terrain whose crests pass the 5200 m obstacle threshold."""
    return (3000.0 + 2400.0 * np.sin(x_km / 61.0) * np.cos(y_km / 47.0)).astype(np.float32)


def write_dem(path: Path, cells: int, window: int = 2048) -> int:
    """A north-up GeoTIFF of about ``cells`` cells on the frame, written window by window."""
    import rasterio
    from rasterio.transform import from_origin
    from rasterio.windows import Window

    from vastpath.env.frame import Frame

    side = round(math.sqrt(cells))
    cell_m = 2 * RADIUS_KM * 1e3 / side
    half = RADIUS_KM * 1e3
    profile = dict(
        driver="GTiff", height=side, width=side, count=1, dtype="float32",
        crs=Frame(*TARGET).crs.to_wkt(), transform=from_origin(-half, half, cell_m, cell_m),
        tiled=True, blockxsize=TILE, blockysize=TILE, BIGTIFF="YES",
    )  # fmt: skip
    with rasterio.open(path, "w", **profile) as dst:
        for r0 in range(0, side, window):
            rows = min(window, side - r0)
            y = (half - cell_m * (r0 + np.arange(rows) + 0.5)) / 1e3
            for c0 in range(0, side, window):
                cols = min(window, side - c0)
                x = (-half + cell_m * (c0 + np.arange(cols) + 0.5)) / 1e3
                dst.write(terrain(x[None, :], y[:, None]), 1, window=Window(c0, r0, cols, rows))
    return side * side


def run_map(path: Path, chunk: int) -> dict[str, int]:
    """The chunked layer-1 map of the raster at full resolution."""
    from vastpath.env.frame import Frame
    from vastpath.layer1.chunked import chunked_map, open_local_dem, with_weather
    from vastpath.scenario import builtin

    scenario = builtin("paper")
    ds = open_local_dem(path, Frame(*TARGET), chunk=chunk)
    ds = with_weather(ds, scenario, visibility_km=10.0, wind_ms=5.0)
    prob_map = chunked_map(ds, scenario, scenario.airspace.start_km, RADIUS_KM)
    return {
        "cells": int(ds.sizes["x"] * ds.sizes["y"]),
        "rings": int(prob_map.n_rings),
        "subregions": int(prob_map.n_subregions),
    }


def run_read(path: Path, chunk: int) -> dict[str, int]:
    """The raster read onto the paper's 1.5 km grid (``chunk`` unused: the reader's own)."""
    import rasterio

    from vastpath.env.build import grid_axis_km
    from vastpath.env.frame import Frame
    from vastpath.env.io import read_field
    from vastpath.scenario import RasterField

    axis = grid_axis_km(RADIUS_KM, 1.5)
    grid = read_field(RasterField(path=path), "elevation", axis, axis, Frame(*TARGET))
    with rasterio.open(path) as f:
        cells = f.width * f.height
    return {"cells": cells, "grid": int(grid.size)}


JOBS = {"map": run_map, "read": run_read}


def measure(path: Path, job: str, chunk: int) -> dict[str, float]:
    """Run ``job`` on ``path`` in this process; time and peak memory."""
    import psutil

    proc = psutil.Process()
    peak = [proc.memory_info().rss]
    done = threading.Event()

    def sample() -> None:
        while not done.wait(0.02):
            peak[0] = max(peak[0], proc.memory_info().rss)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    t0, c0 = time.perf_counter(), time.process_time()
    result = JOBS[job](path, chunk)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    done.set()
    sampler.join()
    return result | {
        "job": job,
        "wall_s": wall,
        "cpu_s": cpu,
        "peak_rss_mb": max(peak[0], proc.memory_info().rss) / 2**20,
        "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def report_linearity(job: str, rows: list[dict[str, float]]) -> None:
    """Fit time = offset + slope x cells; per-size cost and time ratio against cell ratio."""
    cells = np.array([r["cells"] for r in rows], dtype=float)
    for clock in ("wall_s", "cpu_s"):
        t = np.array([r[clock] for r in rows])
        slope, offset = np.polyfit(cells, t, 1)
        worst = np.max(np.abs(offset + slope * cells - t) / t)
        print(
            f"{job}: fit {clock[:-2]} time = {offset:.2f} s + {slope * 1e8:.1f} s per 1e8 cells "
            f"(largest relative residual {worst:.0%})"
        )
    base = rows[0]
    for row in rows:
        cell_ratio = row["cells"] / base["cells"]
        for clock in ("wall_s", "cpu_s"):
            ratio = row[clock] / base[clock]
            print(
                f"{job}: {row['cells']:.2e} cells, {clock[:-2]}: "
                f"{row[clock] / row['cells'] * 1e8:.1f} s per 1e8 cells; time ratio "
                f"{ratio:.2f} for cell ratio {cell_ratio:.1f} (linearity {ratio / cell_ratio:.2f})"
            )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e7,1e8,4e8")
    parser.add_argument("--dir", type=Path, default=Path("/tmp/vastpath-big"))
    parser.add_argument("--chunk", type=int, default=1024)
    parser.add_argument("--keep", action="store_true", help="Keep the generated GeoTIFFs.")
    parser.add_argument("--measure", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--job", choices=sorted(JOBS), default="map", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure(args.measure, args.job, args.chunk)))
        return
    args.dir.mkdir(parents=True, exist_ok=True)
    rows: dict[str, list[dict[str, float]]] = {job: [] for job in JOBS}
    for size in (int(float(s)) for s in args.sizes.split(",")):
        path = args.dir / f"dem_{size:.0e}.tif"
        t0 = time.perf_counter()
        cells = write_dem(path, size)
        gen = time.perf_counter() - t0
        print(f"{cells:.2e} cells: {path.stat().st_size / 2**30:.2f} GiB GeoTIFF written in "
              f"{gen:.1f} s", flush=True)  # fmt: skip
        for job in JOBS:
            out = subprocess.run(
                [sys.executable, __file__, "--measure", str(path), "--job", job,
                 "--chunk", str(args.chunk)],
                capture_output=True, text=True,
            )  # fmt: skip
            if out.returncode != 0:
                sys.exit(f"{job} on {path} failed (exit {out.returncode}):\n{out.stderr}")
            row = json.loads(out.stdout.strip().splitlines()[-1])
            rows[job].append(row)
            detail = {k: v for k, v in row.items() if k in ("rings", "subregions", "grid")}
            print(
                f"  {job}: {row['wall_s']:.1f} s wall, {row['cpu_s']:.1f} s CPU, peak RSS "
                f"{row['peak_rss_mb']:.0f} MB (getrusage {row['maxrss_mb']:.0f} MB) {detail}",
                flush=True,
            )
        if not args.keep:
            path.unlink()
    for job, job_rows in rows.items():
        report_linearity(job, job_rows)


if __name__ == "__main__":
    main()
