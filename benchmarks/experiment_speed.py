"""Wall time of ``vastpath experiment table4`` under several executors, side by side.

Each variant runs the whole experiment from an empty folder in a fresh process; the variants
alternate round by round (so load from other processes falls on all of them), and the medians
are printed with their ratios to the first variant:

    .venv/bin/python benchmarks/experiment_speed.py                     # 720 runs, 500 iterations
    .venv/bin/python benchmarks/experiment_speed.py --runs 3 --iters 100
    .venv/bin/python benchmarks/experiment_speed.py --baseline /tmp/base/src --rounds 3

``--baseline SRC`` adds ``process@baseline``: the process executor of another source tree (for
example a commit unpacked with ``git archive COMMIT src | tar -x -C /tmp/base``), run with
``PYTHONPATH=SRC``. ``--executors`` picks this tree's executors (default: process, batched).
"""

from __future__ import annotations

import argparse
import os
import sqlite3
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from vastpath.experiments.store import FILENAME


def wall_time(executor: str, runs: int, iters: int, out: Path, src: str | None) -> float:
    """Seconds for one ``vastpath experiment table4`` process, startup included."""
    command = [sys.executable, "-m", "vastpath", "experiment", "table4"]
    command += ["--runs", str(runs), "--iters", str(iters), "--out", str(out)]
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src
    start = time.perf_counter()
    subprocess.run(
        [*command, "--executor", executor], check=True, stdout=subprocess.DEVNULL, env=env
    )
    return time.perf_counter() - start


def run_seconds(store: Path) -> dict[str, float]:
    """Seconds spent inside runs, summed by algorithm, as the store recorded them."""
    totals: dict[str, float] = {}
    with sqlite3.connect(store) as db:
        for key, seconds in db.execute("SELECT key, seconds FROM runs"):
            algorithm = key.split("/")[1].removeprefix("algorithm=")
            totals[algorithm] = totals.get(algorithm, 0.0) + seconds
    return totals


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--iters", type=int, default=500)
    parser.add_argument("--rounds", type=int, default=1, help="alternating rounds per variant")
    parser.add_argument("--executors", default="process,batched", help="comma-separated")
    parser.add_argument("--baseline", metavar="SRC", help="source tree of the baseline")
    args = parser.parse_args()
    variants: list[tuple[str, str, str | None]] = []
    if args.baseline:
        variants.append(("process@baseline", "process", args.baseline))
    variants += [(name, name, None) for name in args.executors.split(",")]
    total = args.runs * 6 * 4
    times: dict[str, list[float]] = {name: [] for name, _, _ in variants}
    inside: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name, executor, src in variants:
                out = Path(tmp) / f"{name}-{r}"
                times[name].append(wall_time(executor, args.runs, args.iters, out, src))
                inside[name] = run_seconds(out / FILENAME)
                print(f"round {r + 1}: {name:<18}{times[name][-1]:8.1f} s", file=sys.stderr)
    print(f"table4: {total} runs of {args.iters} iterations, {os.cpu_count()} cores, "
          f"{args.rounds} alternating round(s), median wall time")  # fmt: skip
    first = variants[0][0]
    base = statistics.median(times[first])
    print(f"{'variant':<18}{'wall s':>9}{'runs/s':>9}{f'vs {first}':>22}   rounds")
    for name, _, _ in variants:
        median = statistics.median(times[name])
        rounds = " ".join(f"{t:.1f}" for t in times[name])
        print(f"{name:<18}{median:>9.1f}{total / median:>9.1f}{base / median:>21.2f}x   {rounds}")
    print("seconds inside runs (last round), by algorithm, per run:")
    for name, _, _ in variants:
        per = {a: s / (total / len(inside[name])) for a, s in inside[name].items()}
        print(f"  {name:<18}" + "  ".join(f"{a} {s:.4f}" for a, s in sorted(per.items())))


if __name__ == "__main__":
    main()
