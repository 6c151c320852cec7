"""Wall time of ``vastpath experiment table4`` under the serial and the process executor.

Each executor runs the whole experiment from an empty folder, one after the other in this one
invocation, and the two times are printed side by side with their ratio:

    .venv/bin/python benchmarks/experiment_speed.py            # 720 runs: 30 x 500 iterations
    .venv/bin/python benchmarks/experiment_speed.py --runs 3 --iters 100
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path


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
    print(f"table4: {total} runs of {args.iters} iterations, {os.cpu_count()} cores")
    print(f"{'executor':<10}{'wall s':>10}{'runs/s':>10}")
    for name, seconds in times.items():
        print(f"{name:<10}{seconds:>10.1f}{total / seconds:>10.1f}")
    print(f"speed-up process / serial: {times['serial'] / times['process']:.2f}x")


if __name__ == "__main__":
    main()
