"""CPU of ``vastpath plan`` with and without each of the command's process settings, side by side.

    .venv/bin/python benchmarks/process_settings.py [--rounds 5] [--figures]

``vastpath.cli.command_environment`` runs one OpenBLAS thread and keeps the collector at
``IMPORT_GC_THRESHOLD`` until the command's modules are imported. Each round runs, in
alternating order, the default ``vastpath -q plan --no-figures`` (``--figures``: with them) as
the command makes it, with OpenBLAS at one thread per core (``OPENBLAS_NUM_THREADS`` set, which
the command keeps), with Python's collector thresholds throughout (``IMPORT_GC_THRESHOLD``
replaced by Python's before ``main``), and with neither; medians of the CPU seconds (user + sys
of the command and its workers) and their ratios to the first are printed.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
from statistics import median

_PLAN = """
import gc, sys
import vastpath.cli as cli
if sys.argv[1] == "python-gc":
    cli.IMPORT_GC_THRESHOLD = gc.get_threshold()
sys.argv = ["vastpath", "-q", "plan", "--out", sys.argv[2], *sys.argv[3:]]
cli.main()
"""
VARIANTS = {
    "as the command makes it": ({}, "import-gc"),
    "BLAS threads = cores": ({"OPENBLAS_NUM_THREADS": str(os.cpu_count() or 1)}, "import-gc"),
    "Python's collector": ({}, "python-gc"),
    "neither": ({"OPENBLAS_NUM_THREADS": str(os.cpu_count() or 1)}, "python-gc"),
}


def cpu(env: dict[str, str], gc_mode: str, out: str, figures: bool) -> float:
    """CPU seconds of one plan command (its children included)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    extra = [] if figures else ["--no-figures"]
    base = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    subprocess.run([sys.executable, "-c", _PLAN, gc_mode, out, *extra], env={**base, **env},
                   check=True, capture_output=True)  # fmt: skip
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--figures", action="store_true")
    args = parser.parse_args()
    times: dict[str, list[float]] = {name: [] for name in VARIANTS}
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.rounds):
            names = list(VARIANTS) if r % 2 == 0 else list(reversed(VARIANTS))
            for name in names:
                env, gc_mode = VARIANTS[name]
                times[name].append(cpu(env, gc_mode, f"{tmp}/{r}-{len(times[name])}",
                                       args.figures))  # fmt: skip
    first = median(times["as the command makes it"])
    print(f"median of {args.rounds}            CPU s  ratio")
    for name, values in times.items():
        print(f"{name:26s} {median(values):6.3f}  {median(values) / first:5.2f}")


if __name__ == "__main__":
    main()
