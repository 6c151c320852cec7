"""What of Table 4's batched runs is the objective and the random numbers: the floor under
any speed-up of the optimisers' own code.

Runs every cell of Table 4 (F1-F6 x DBO, SSA, IGWO, AMDBO) as one batch of ``--runs`` runs
(``minimize_batch``, as ``vastpath experiment table4 --executor batched`` computes a cell) in
this process, under cProfile, and prints per cell and in all the CPU seconds of the whole
batch, of the objective (the function of Table 3) and of the random numbers (``Draws``):

    .venv/bin/python benchmarks/batched_floor.py [--runs 30] [--iters 500]

The objective's and the draws' bits are part of every run's result (the functions of Table 3
call numpy's own transcendental functions; the streams are the stored ones), so the code
around them is all that a faster optimiser can remove. The experiment's wall time on 2 cores
is at least (objective + draws) / 2 plus its start-up.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import cProfile
import pstats
import time

from vastpath.experiments.run_sets import TABLE4_CELLS
from vastpath.optim import FUNCTIONS, minimize_batch

_DRAWS = ("uniform", "normal", "population")


def cell_seconds(function: str, algorithm: str, runs: int, iters: int) -> tuple[float, ...]:
    """CPU seconds of one batched cell: in all, in the objective, in the draws."""
    problem = FUNCTIONS.get(function)
    minimize_batch(problem, algorithm, range(runs), max_iter=2)  # load the compiled code
    profile = cProfile.Profile(time.process_time)
    profile.enable()
    minimize_batch(problem, algorithm, range(runs), max_iter=iters)
    profile.disable()
    stats = pstats.Stats(profile).stats
    total = sum(tt for (_, _, _), (_, _, tt, _, _) in stats.items())
    objective = sum(ct for (_, _, name), (_, _, _, ct, _) in stats.items()
                    if name == problem.func.__name__)  # fmt: skip
    draws = sum(ct for (path, _, name), (_, _, _, ct, _) in stats.items()
                if path.endswith("optim/batch.py") and name in _DRAWS)  # fmt: skip
    return total, objective, draws


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--iters", type=int, default=500)
    args = parser.parse_args()
    print(f"{'cell':<12}{'all s':>8}{'objective':>11}{'draws':>8}{'the rest':>10}")
    sums = [0.0, 0.0, 0.0]
    for function in TABLE4_CELLS.functions:
        for algorithm in TABLE4_CELLS.algorithms:
            total, objective, draws = cell_seconds(function, algorithm, args.runs, args.iters)
            sums = [s + v for s, v in zip(sums, (total, objective, draws), strict=True)]
            rest = total - objective - draws
            print(f"{function} {algorithm:<9}{total:>8.2f}{objective:>11.2f}{draws:>8.2f}"
                  f"{rest:>10.2f}")  # fmt: skip
    total, objective, draws = sums
    rest = total - objective - draws
    print(f"{'all':<12}{total:>8.2f}{objective:>11.2f}{draws:>8.2f}{rest:>10.2f}")
    floor = objective + draws
    print(
        f"objective + draws: {floor:.2f} CPU s of {total:.2f} ({floor / total:.0%}); "
        f"on 2 cores at least {floor / 2:.2f} s"
    )


if __name__ == "__main__":
    main()
