"""The import part of ``vastpath plan`` against the floor of the packages it computes with.

    .venv/bin/python benchmarks/import_floor.py [--runs 7]

Each measurement is a fresh process that makes the command's own settings first
(``vastpath.cli.command_environment()``: one BLAS thread, the collector waiting for the
imports) and prints the CPU seconds (``time.process_time()``) of one import statement: the
third-party packages a plan computes with (:data:`FLOOR`), then the plan's own import part
(:data:`PLAN`), alternating; medians over ``--runs`` and their difference (vastpath's own
modules) are printed.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

SETTINGS = "import time, vastpath.cli as cli\ncli.command_environment()\nt = time.process_time()\n"
FLOOR = "import numpy, scipy.fft, scipy.ndimage, scipy.sparse, xarray, pydantic, typer, rich"
"""What a default plan computes or talks with: the numerics, the grids, the models, the CLI."""
PLAN = "import vastpath.pipeline, vastpath.cli.plan_cmd"
"""The pipeline and the plan command, as ``vastpath plan`` imports them."""


def cpu(statement: str) -> float:
    """CPU seconds of ``statement`` in a fresh process after :data:`SETTINGS`."""
    code = f"{SETTINGS}{statement}\nprint(time.process_time() - t)"
    run = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return float(run.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7)
    args = parser.parse_args()
    floor, plan = [], []
    for _ in range(args.runs):
        floor.append(cpu(FLOOR))
        plan.append(cpu(PLAN))
    f, p = statistics.median(floor), statistics.median(plan)
    print(f"third-party floor CPU s   {f:.3f}")
    print(f"plan's import part CPU s  {p:.3f}")
    print(f"vastpath's own modules    {p - f:.3f}  (floor / import part {f / p:.2f})")


if __name__ == "__main__":
    main()
