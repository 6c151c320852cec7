"""Wall time of ``vastpath experiment table4`` under the serial and the process executor.

Each executor runs the whole experiment from an empty folder, one after the other in this one
invocation, and the two times are printed side by side with their ratio:

    .venv/bin/python benchmarks/experiment_speed.py            # 720 runs: 30 x 500 iterations
    .venv/bin/python benchmarks/experiment_speed.py --runs 3 --iters 100
"""

from __future__ import annotations

import argparse
import os
import sqlite3
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from vastpath.experiments.store import FILENAME


def wall_time(executor: str, runs: int, iters: int, out: Path) -> float:
    """Seconds for one ``vastpath experiment table4`` process, startup included."""
    command = [sys.executable, "-m", "vastpath", "experiment", "table4"]
    command += ["--runs", str(runs), "--iters", str(iters), "--out", str(out)]
    start = time.perf_counter()
    subprocess.run([*command, "--executor", executor], check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--iters", type=int, default=500)
    args = parser.parse_args()
    total = args.runs * 6 * 4
    with tempfile.TemporaryDirectory() as tmp:
        times = {
            name: wall_time(name, args.runs, args.iters, Path(tmp) / name)
            for name in ("serial", "process")
        }
        compute = run_seconds(Path(tmp) / "serial" / FILENAME)
    print(f"table4: {total} runs of {args.iters} iterations, {os.cpu_count()} cores")
    print(f"{'executor':<10}{'wall s':>10}{'runs/s':>10}")
    for name, seconds in times.items():
        print(f"{name:<10}{seconds:>10.1f}{total / seconds:>10.1f}")
    print(f"speed-up process / serial: {times['serial'] / times['process']:.2f}x")
    print(f"serial: {sum(compute.values()):.1f} s inside runs, by algorithm (s per run):")
    for algorithm, seconds in compute.items():
        print(f"  {algorithm:<8}{seconds / (total / len(compute)):>8.3f}")


def run_seconds(store: Path) -> dict[str, float]:
    """Seconds spent inside runs, summed by algorithm, as the store recorded them."""
    totals: dict[str, float] = {}
    with sqlite3.connect(store) as db:
        for key, seconds in db.execute("SELECT key, seconds FROM runs"):
            algorithm = key.split("/")[1].removeprefix("algorithm=")
            totals[algorithm] = totals.get(algorithm, 0.0) + seconds
    return totals


if __name__ == "__main__":
    main()
