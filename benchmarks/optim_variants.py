"""One algorithm's option on Table 4's own runs (same seeds): AVE, BEST, STD, median, worst.

The runs are keyed ``OptimRun(F, method, 30, i)`` and seeded as the experiments seed them
(``run_seed(seed, "functions", key)``), so with no option the line equals the cell of Table 4
(``vastpath experiment table4``):

    .venv/bin/python benchmarks/optim_variants.py F1 dbo                        # Table 4's cell
    .venv/bin/python benchmarks/optim_variants.py F1 dbo brood_clip=ordered
    .venv/bin/python benchmarks/optim_variants.py F1 gwo leaders=top3
    .venv/bin/python benchmarks/optim_variants.py F1 ssa sd=0.1 --runs 30 --iters 500

Options are ``NAME=VALUE`` with VALUE read as a Python literal (``0.1``, ``20``, ``True``) or
else as a string (``ordered``); an unknown option is an error naming the known ones.
"""

from __future__ import annotations

import argparse
import ast
from typing import Any

import numpy as np

from vastpath.experiments.function_suite import NAMESPACE, POP_SIZE, OptimRun
from vastpath.optim import FUNCTIONS, OPTIMISERS, minimize
from vastpath.runs.campaign import run_key, run_seed


def parse_option(text: str) -> tuple[str, Any]:
    """``NAME=VALUE`` -> (name, value): a Python literal, else the text itself."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"give options as NAME=VALUE, got {text!r}")
    try:
        return name, ast.literal_eval(value)
    except (ValueError, SyntaxError):
        return name, value


def finals(
    function: str, method: str, options: dict[str, Any], runs: int, iters: int, seed: int
) -> np.ndarray:
    """Final values of Table 4's runs 0 .. runs-1 of ``method`` on ``function`` with
    ``options``."""
    problem = FUNCTIONS.get(function)
    values = []
    for index in range(runs):
        rng = run_seed(seed, NAMESPACE, run_key(OptimRun(function, method, POP_SIZE, index)))
        result = minimize(problem, method, pop_size=POP_SIZE, max_iter=iters, rng=rng, **options)
        values.append(result.f)
    return np.array(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("function", choices=list(FUNCTIONS))
    parser.add_argument("method", choices=list(OPTIMISERS))
    parser.add_argument("options", nargs="*", type=parse_option, metavar="NAME=VALUE")
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--iters", type=int, default=500)
    parser.add_argument("--seed", type=int, default=0, help="base seed (the experiments' --seed)")
    args = parser.parse_args()
    options = dict(args.options)
    OPTIMISERS.get(args.method).with_defaults(options)  # an unknown option fails here
    fs = finals(args.function, args.method, options, args.runs, args.iters, args.seed)
    print(
        f"{args.function} {args.method} {options} AVE {fs.mean():.4g} BEST {fs.min():.4g} "
        f"STD {fs.std(ddof=1):.4g} median {np.median(fs):.3g} worst {fs.max():.3g}"
    )


if __name__ == "__main__":
    main()
