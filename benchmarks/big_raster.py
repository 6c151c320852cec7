"""Layer-1 statistics of DEMs larger than memory: wall time and peak memory per raster size.

    .venv/bin/python benchmarks/big_raster.py [--sizes 1e7,1e8,4e8] [--dir /tmp/vastpath-big]
                                              [--chunk 1024] [--keep]

For each size it writes a float32 GeoTIFF of that many cells on the target-centred frame
(square covering the paper's 700 km airspace, tiled, generated window by window so the writer
never holds the raster), then, in a fresh process, runs :func:`vastpath.layer1.chunked.chunked_map`
on it (ring profile pass + sub-region sums pass, paper scenario settings, constant weather) and
reports the wall time, CPU time and the process's peak resident memory (psutil sampling every
20 ms, and ``getrusage`` max RSS). The last lines fit time = offset + slope x cells and give
seconds per 1e8 cells and the time ratio against the cell ratio (1.0 = linear; below 1 when
the fixed offset matters), for wall and CPU time (CPU time is the steadier figure on a shared
machine).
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


def measure(path: Path, chunk: int) -> dict[str, float]:
    """Run the chunked map on ``path`` in this process; time and peak memory."""
    import psutil

    from vastpath.env.frame import Frame
    from vastpath.layer1.chunked import chunked_map, open_local_dem, with_weather
    from vastpath.scenario import builtin

    proc = psutil.Process()
    peak = [proc.memory_info().rss]
    done = threading.Event()

    def sample() -> None:
        while not done.wait(0.02):
            peak[0] = max(peak[0], proc.memory_info().rss)

    sampler = threading.Thread(target=sample, daemon=True)
    sampler.start()
    scenario = builtin("paper")
    t0, c0 = time.perf_counter(), time.process_time()
    ds = open_local_dem(path, Frame(*TARGET), chunk=chunk)
    ds = with_weather(ds, scenario, visibility_km=10.0, wind_ms=5.0)
    prob_map = chunked_map(ds, scenario, scenario.airspace.start_km, RADIUS_KM)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    done.set()
    sampler.join()
    return {
        "cells": int(ds.sizes["x"] * ds.sizes["y"]),
        "wall_s": wall,
        "cpu_s": cpu,
        "peak_rss_mb": max(peak[0], proc.memory_info().rss) / 2**20,
        "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "rings": int(prob_map.n_rings),
        "subregions": int(prob_map.n_subregions),
        "blocked": int(prob_map.blocked.sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="1e7,1e8,4e8")
    parser.add_argument("--dir", type=Path, default=Path("/tmp/vastpath-big"))
    parser.add_argument("--chunk", type=int, default=1024)
    parser.add_argument("--keep", action="store_true", help="Keep the generated GeoTIFFs.")
    parser.add_argument("--measure", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(json.dumps(measure(args.measure, args.chunk)))
        return
    args.dir.mkdir(parents=True, exist_ok=True)
    rows = []
    for size in (int(float(s)) for s in args.sizes.split(",")):
        path = args.dir / f"dem_{size:.0e}.tif"
        t0 = time.perf_counter()
        cells = write_dem(path, size)
        gen = time.perf_counter() - t0
        out = subprocess.run(
            [sys.executable, __file__, "--measure", str(path), "--chunk", str(args.chunk)],
            capture_output=True, text=True,
        )  # fmt: skip
        if out.returncode != 0:
            sys.exit(f"measuring {path} failed (exit {out.returncode}):\n{out.stderr}")
        row = json.loads(out.stdout.strip().splitlines()[-1]) | {"generate_s": gen}
        rows.append(row)
        print(
            f"{cells:.2e} cells ({path.stat().st_size / 2**30:.2f} GiB file, written in "
            f"{gen:.1f} s): map {row['wall_s']:.1f} s wall, {row['cpu_s']:.1f} s CPU, "
            f"peak RSS {row['peak_rss_mb']:.0f} MB (getrusage {row['maxrss_mb']:.0f} MB); "
            f"{row['rings']} rings, {row['subregions']} sub-regions, {row['blocked']} blocked",
            flush=True,
        )
        if not args.keep:
            path.unlink()
    cells = np.array([r["cells"] for r in rows], dtype=float)
    for clock in ("wall_s", "cpu_s"):
        t = np.array([r[clock] for r in rows])
        slope, offset = np.polyfit(cells, t, 1)
        worst = np.max(np.abs(offset + slope * cells - t) / t)
        print(
            f"fit {clock[:-2]} time = {offset:.2f} s + {slope * 1e8:.1f} s per 1e8 cells "
            f"(largest relative residual {worst:.0%})"
        )
    base = rows[0]
    for row in rows:
        cell_ratio = row["cells"] / base["cells"]
        for clock in ("wall_s", "cpu_s"):
            ratio = row[clock] / base[clock]
            print(
                f"{row['cells']:.2e} cells, {clock[:-2]}: {row[clock] / row['cells'] * 1e8:.1f} s "
                f"per 1e8 cells; time ratio {ratio:.2f} for cell ratio {cell_ratio:.1f} "
                f"(linearity {ratio / cell_ratio:.2f})"
            )


if __name__ == "__main__":
    main()
