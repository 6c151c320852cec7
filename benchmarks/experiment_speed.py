"""Wall time of ``vastpath experiment table4`` (or another) under several executors, side by side.

Each variant runs the whole experiment from an empty folder in a fresh process; the variants
alternate round by round (so load from other processes falls on all of them), and the medians
are printed with their ratios to the first variant:

    .venv/bin/python benchmarks/experiment_speed.py                     # 720 runs, 500 iterations
    .venv/bin/python benchmarks/experiment_speed.py --runs 3 --iters 100
    .venv/bin/python benchmarks/experiment_speed.py --baseline /tmp/base/src --rounds 3

``--baseline SRC`` adds ``process@baseline``: the process executor of another source tree (for
example a commit unpacked with ``git archive COMMIT src | tar -x -C /tmp/base``), run with
``PYTHONPATH=SRC``; ``--baseline-executor`` picks its executor (default: process).
``--executors`` picks this tree's executors (default: process, batched). ``--experiment`` runs
another experiment, its runs summed by the key field ``--by``:

    .venv/bin/python benchmarks/experiment_speed.py --experiment table6 --by method --runs 2 \
        --executors serial --baseline /tmp/base/src --baseline-executor serial --rounds 2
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

from vastpath.runs.store import FILENAME


def wall_time(
    experiment: str, executor: str, runs: int, iters: int | None, out: Path, src: str | None
) -> float:
    """Seconds for one ``vastpath experiment`` process, startup included (``iters`` None:
    the paper's)."""
    command = [sys.executable, "-m", "vastpath", "experiment", experiment]
    command += ["--runs", str(runs), "--out", str(out)]
    command += [] if iters is None else ["--iters", str(iters)]
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src
    start = time.perf_counter()
    subprocess.run(
        [*command, "--executor", executor], check=True, stdout=subprocess.DEVNULL, env=env
    )
    return time.perf_counter() - start


def run_seconds(store: Path, by: str) -> dict[str, float]:
    """Seconds spent inside runs, summed by the run key's field ``by``, as the store recorded
    them."""
    totals: dict[str, float] = {}
    with sqlite3.connect(store) as db:
        for key, seconds in db.execute("SELECT key, seconds FROM runs"):
            fields = dict(part.split("=", 1) for part in key.split("/"))
            totals[fields[by]] = totals.get(fields[by], 0.0) + seconds
    return totals


def run_count(store: Path) -> int:
    with sqlite3.connect(store) as db:
        return db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default="table4")
    parser.add_argument("--by", default="algorithm", help="run key field to sum run times by")
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--iters", type=int, default=None, help="default: the paper's")
    parser.add_argument("--rounds", type=int, default=1, help="alternating rounds per variant")
    parser.add_argument("--executors", default="process,batched", help="comma-separated")
    parser.add_argument("--baseline", metavar="SRC", help="source tree of the baseline")
    parser.add_argument("--baseline-executor", default="process")
    args = parser.parse_args()
    variants: list[tuple[str, str, str | None]] = []
    if args.baseline:
        executor = args.baseline_executor
        variants.append((f"{executor}@baseline", executor, args.baseline))
    variants += [(name, name, None) for name in args.executors.split(",")]
    times: dict[str, list[float]] = {name: [] for name, _, _ in variants}
    inside: dict[str, dict[str, float]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            for name, executor, src in variants:
                out = Path(tmp) / f"{name}-{r}"
                times[name].append(
                    wall_time(args.experiment, executor, args.runs, args.iters, out, src)
                )
                inside[name] = run_seconds(out / FILENAME, args.by)
                total = run_count(out / FILENAME)
                print(f"round {r + 1}: {name:<18}{times[name][-1]:8.1f} s", file=sys.stderr)
    iters = "the paper's" if args.iters is None else args.iters
    print(f"{args.experiment}: {total} runs of {iters} iterations, {os.cpu_count()} cores, "
          f"{args.rounds} alternating round(s), median wall time")  # fmt: skip
    first = variants[0][0]
    base = statistics.median(times[first])
    print(f"{'variant':<18}{'wall s':>9}{'runs/s':>9}{f'vs {first}':>22}   rounds")
    for name, _, _ in variants:
        median = statistics.median(times[name])
        rounds = " ".join(f"{t:.1f}" for t in times[name])
        print(f"{name:<18}{median:>9.1f}{total / median:>9.1f}{base / median:>21.2f}x   {rounds}")
    print(f"seconds inside runs (last round), by {args.by}, per run:")
    for name, _, _ in variants:
        per = {a: s / (total / len(inside[name])) for a, s in inside[name].items()}
        print(f"  {name:<18}" + "  ".join(f"{a} {s:.4f}" for a, s in sorted(per.items())))


if __name__ == "__main__":
    main()
