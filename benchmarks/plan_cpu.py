"""CPU time and peak memory of whole commands, this tree against a baseline, side by side.

    .venv/bin/python benchmarks/plan_cpu.py [--baseline a7fdf04] [--rounds 5] [--fresh]

Each round runs, for this tree and then for the baseline (a ``git archive`` of the revision in
a temporary folder, its numba cache warmed by one plan first), ``vastpath --help``, the default
``vastpath plan --out DIR`` (``paper``, seed 0, figures and report included) and the same with
``--no-figures`` in a fresh process, and reads the CPU seconds (user + sys, the figure workers
included) and the peak resident memory of the largest process from
``getrusage(RUSAGE_CHILDREN)`` of a process that runs only that command. Medians over the
rounds and their ratios are printed; ``outputs CPU s`` is the median of each round's plan less
its ``--no-figures`` plan (the figures and the report). ``--fresh`` adds the first plan after a
fresh install: each tree copied to an empty folder (so numba's cache, which lives beside the
sources, is empty), CPU of its first plan against its second.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable

_MEASURE = """
import json, resource, subprocess, sys
subprocess.run(sys.argv[2:], check=True, capture_output=True, env={**__import__('os').environ,
               'PYTHONPATH': sys.argv[1]})
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"cpu": u.ru_utime + u.ru_stime, "rss_mib": u.ru_maxrss / 1024}))
"""


def measure(src: Path, *args: str) -> dict[str, float]:
    """CPU seconds and peak RSS (MiB) of ``python -m vastpath ARGS`` run with ``src`` first."""
    cmd = [PYTHON, "-c", _MEASURE, str(src), PYTHON, "-m", "vastpath", *args]
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def archive(rev: str, into: Path) -> Path:
    """``git archive`` of ``rev`` unpacked into ``into``; returns its ``src``."""
    into.mkdir(parents=True)
    tar = subprocess.run(["git", "-C", str(ROOT), "archive", rev], check=True, capture_output=True)
    subprocess.run(["tar", "-x", "-C", str(into)], input=tar.stdout, check=True)
    return into / "src"


def plan(src: Path, out: Path, *flags: str) -> dict[str, float]:
    """:func:`measure` of ``vastpath plan --out out FLAGS`` (``out`` emptied first)."""
    shutil.rmtree(out, ignore_errors=True)
    return measure(src, "plan", "--out", str(out), *flags)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default="a7fdf04")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--fresh", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        base = archive(args.baseline, Path(tmp) / "base")
        trees = {"this tree": ROOT / "src", args.baseline: base}
        out = Path(tmp) / "out"
        for src in trees.values():  # numba caches warm, .pyc written
            plan(src, out)
        rows: dict[str, dict[str, list[float]]] = {k: {} for k in trees}
        for _ in range(args.rounds):
            for name, src in trees.items():
                bare = plan(src, out, "--no-figures")
                for key, got in (("help", measure(src, "--help")), ("plan", plan(src, out)),
                                 ("plan --no-figures", bare)):  # fmt: skip
                    rows[name].setdefault(f"{key} CPU s", []).append(got["cpu"])
                    rows[name].setdefault(f"{key} peak MiB", []).append(got["rss_mib"])
                rows[name].setdefault("outputs CPU s", []).append(
                    rows[name]["plan CPU s"][-1] - bare["cpu"]
                )
        if args.fresh:
            for name, rev in (("this tree", "HEAD"), (args.baseline, args.baseline)):
                for i in range(args.rounds):
                    src = archive(rev, Path(tmp) / f"fresh-{rev}-{i}")
                    first, second = plan(src, out)["cpu"], plan(src, out)["cpu"]
                    rows[name].setdefault("first plan CPU s", []).append(first)
                    rows[name].setdefault("first / second plan", []).append(first / second)
        this, other = rows.values()
        print(f"{'median of ' + str(args.rounds):<28} {'this tree':>10} {args.baseline:>10} ratio")
        for key in this:
            a, b = median(this[key]), median(other[key])
            print(f"{key:<28} {a:>10.2f} {b:>10.2f} {a / b:5.2f}")


if __name__ == "__main__":
    main()
