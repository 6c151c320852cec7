"""CPU time and peak memory of whole commands, this tree against a baseline, side by side.

    .venv/bin/python benchmarks/plan_cpu.py [--baseline a7fdf04] [--rounds 5] [--fresh]

Each round runs, for this tree and then for the baseline (a ``git archive`` of the revision in
a temporary folder, its numba cache warmed by one plan first), ``vastpath --help``, the import
part of a plan (a process that imports only :data:`PLAN_IMPORTS`), the default
``vastpath plan --out DIR`` (``paper``, seed 0, figures and report included) and the same with
``--no-figures`` in a fresh process, and reads the CPU seconds (user + sys, the figure workers
included) and the peak resident memory of the largest process from
``getrusage(RUSAGE_CHILDREN)`` of a process that runs only that command. Medians over the
rounds and their ratios are printed; ``outputs CPU s`` is the median of each round's plan less
its ``--no-figures`` plan (the figures and the report). ``--fresh`` adds what a new user gets,
alternating the trees in each round: a ``git archive`` of the tree in an empty folder, a new
virtual environment and ``pip install -e`` of it (its CPU is ``install CPU s``; pip's caches are
the machine's, so after the first round it downloads nothing), then the CPU of the default plan
run twice by that environment's ``vastpath`` (``NUMBA_CACHE_DIR`` unset): the first plan and
the first against the second.
"""

from __future__ import annotations

import argparse
import json
import os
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
subprocess.run(sys.argv[1:], check=True, capture_output=True)
u = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"cpu": u.ru_utime + u.ru_stime, "rss_mib": u.ru_maxrss / 1024}))
"""


def measured(cmd: list[str], env: dict[str, str]) -> dict[str, float]:
    """CPU seconds and peak RSS (MiB) of ``cmd`` (its children included) run in ``env``."""
    run = [PYTHON, "-c", _MEASURE, *cmd]
    return json.loads(
        subprocess.run(run, check=True, capture_output=True, text=True, env=env).stdout
    )


def measure(src: Path, *args: str) -> dict[str, float]:
    """:func:`measured` ``python -m vastpath ARGS`` run with ``src`` first on the path."""
    return measured([PYTHON, "-m", "vastpath", *args], {**os.environ, "PYTHONPATH": str(src)})


PLAN_IMPORTS = (
    "import vastpath.cli\n"
    "getattr(vastpath.cli, 'command_environment', lambda: None)()\n"
    "import vastpath.pipeline"
)
"""What ``vastpath plan`` imports before it plans: the command line and, in the process
settings the command makes first (``command_environment``, where the tree has it), the
pipeline."""


def imports(src: Path) -> dict[str, float]:
    """:func:`measured` of a process that only imports :data:`PLAN_IMPORTS` from ``src``."""
    return measured([PYTHON, "-c", PLAN_IMPORTS], {**os.environ, "PYTHONPATH": str(src)})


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


def user_env() -> dict[str, str]:
    """This process's environment without ``NUMBA_CACHE_DIR`` and ``PYTHONPATH``: a user's."""
    return {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "PYTHONPATH")}


def fresh_install(rev: str, into: Path) -> tuple[float, Path]:
    """``rev`` archived into ``into/tree`` and ``pip install -e``'d into a new environment
    ``into/venv``: the install's CPU seconds and the environment's ``vastpath`` command."""
    tree, venv = into / "tree", into / "venv"
    archive(rev, tree)
    subprocess.run([PYTHON, "-m", "venv", str(venv)], check=True)
    pip = [str(venv / "bin" / "pip"), "install", "-q", "-e", str(tree)]
    return measured(pip, user_env())["cpu"], venv / "bin" / "vastpath"


def first_plans(vastpath: Path, out: Path) -> tuple[float, float]:
    """CPU seconds of the first and the second default plan by ``vastpath`` (``NUMBA_CACHE_DIR``
    unset, so numba's cache is the one beside the installed sources)."""
    cpu = []
    for _ in range(2):
        shutil.rmtree(out, ignore_errors=True)
        cpu.append(measured([str(vastpath), "plan", "--out", str(out)], user_env())["cpu"])
    return cpu[0], cpu[1]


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
                runs = (("help", measure(src, "--help")), ("imports", imports(src)),
                        ("plan", plan(src, out)), ("plan --no-figures", bare))  # fmt: skip
                for key, got in runs:
                    rows[name].setdefault(f"{key} CPU s", []).append(got["cpu"])
                    rows[name].setdefault(f"{key} peak MiB", []).append(got["rss_mib"])
                rows[name].setdefault("outputs CPU s", []).append(
                    rows[name]["plan CPU s"][-1] - bare["cpu"]
                )
        if args.fresh:
            for i in range(args.rounds):
                for name, rev in (("this tree", "HEAD"), (args.baseline, args.baseline)):
                    folder = Path(tmp) / f"fresh-{i}-{rev}"
                    install, vastpath = fresh_install(rev, folder)
                    first, second = first_plans(vastpath, out)
                    shutil.rmtree(folder)
                    rows[name].setdefault("install CPU s", []).append(install)
                    rows[name].setdefault("first plan CPU s", []).append(first)
                    rows[name].setdefault("second plan CPU s", []).append(second)
                    rows[name].setdefault("first / second plan", []).append(first / second)
        this, other = rows.values()
        print(f"{'median of ' + str(args.rounds):<28} {'this tree':>10} {args.baseline:>10} ratio")
        for key in this:
            a, b = median(this[key]), median(other[key])
            print(f"{key:<28} {a:>10.2f} {b:>10.2f} {a / b:5.2f}")


if __name__ == "__main__":
    main()
