"""Optimisers on the test functions F1-F6 (Sec. 4.2): the runs, single or batched.

Tables 4 and 5 and Fig. 10 all declare :class:`OptimRun` runs in the one store namespace
``functions`` (:mod:`vastpath.experiments.run_sets`), so a run (function, algorithm, pop,
index) is computed once for all of them.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from vastpath.experiments.experiment import repeated
from vastpath.experiments.paper_values import POP_SIZE
from vastpath.runs.campaign import Record, Settings
from vastpath.runs.runner import register_batching

if TYPE_CHECKING:
    from vastpath.optim import OptimizeResult

NAMESPACE = "functions"


@dataclass(frozen=True)
class OptimRun:
    """One run of ``algorithm`` on test function ``function``."""

    function: str
    algorithm: str
    pop: int
    index: int


@dataclass(frozen=True)
class Cells:
    """The runs of every algorithm on every function: a table's cells."""

    functions: tuple[str, ...]
    algorithms: tuple[str, ...]

    def __call__(self, settings: Settings) -> list[OptimRun]:
        """``settings.runs`` runs of every cell, population ``POP_SIZE``."""
        cells = itertools.product(self.functions, self.algorithms, [POP_SIZE])
        return repeated(OptimRun, cells, settings)


def execute(spec: OptimRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    """Minimise one function with one algorithm; budget ``iters`` iterations or pop x iters
    evaluations. Returns the final value, the cost and the best-so-far history."""
    from vastpath.optim import FUNCTIONS, minimize

    result = minimize(
        FUNCTIONS.get(spec.function),
        spec.algorithm,
        pop_size=spec.pop,
        rng=seed,
        **_budget(spec, settings),
    )
    return _record(result, SINGLE_STREAM)


SINGLE_STREAM = "single"
"""Stream name in the records of single runs (``minimize``, the reference codes' draws)."""


def _budget(spec: OptimRun, settings: Settings) -> dict[str, int]:
    if settings.budget == "iterations":
        return {"max_iter": settings.iters}
    return {"max_evals": spec.pop * settings.iters}


def _record(result: OptimizeResult, stream: str) -> Record:
    return {
        "f": float(result.f),
        "nfev": int(result.nfev),
        "nit": int(result.nit),
        "history": np.asarray(result.history, float).tolist(),
        "history_nfev": np.asarray(result.history_nfev, int).tolist(),
        "stream": stream,
    }


def execute_batch(
    specs: Sequence[OptimRun], settings: Settings, seeds: Sequence[np.random.SeedSequence]
) -> list[Record]:
    """The runs ``specs`` (one function, algorithm and population) as one batch
    (``vastpath.optim.minimize_batch``), each seeded by its own seed; an algorithm without a
    batched form runs one by one (``execute``)."""
    from vastpath.optim import BATCHED, FUNCTIONS, minimize_batch

    first = specs[0]
    if first.algorithm not in BATCHED:
        return [execute(spec, settings, seed) for spec, seed in zip(specs, seeds, strict=True)]
    results = minimize_batch(
        FUNCTIONS.get(first.function),
        first.algorithm,
        seeds,
        pop_size=first.pop,
        **_budget(first, settings),
    )
    return [_record(result, BATCH_STREAM) for result in results]


def batch_group(spec: OptimRun) -> tuple[str, str, int]:
    """Runs batched together: same function, algorithm and population."""
    return spec.function, spec.algorithm, spec.pop


BATCH_STREAM = "batched-v1"
"""``vastpath.optim.batch.STREAM``, named here so that importing the experiments does not import
the optimisers."""


def run_cost(spec: OptimRun) -> float:
    """Rough relative cost of one run: evaluations per iteration times (dimension + 5)."""
    from vastpath.optim import FUNCTIONS, OPTIMISERS

    algorithm = OPTIMISERS.get(spec.algorithm)
    per_iter = algorithm.evals_per_iter(spec.pop, **algorithm.options)
    return per_iter * (FUNCTIONS.get(spec.function).dim + 5)


register_batching(execute, execute_batch, batch_group, stream=BATCH_STREAM, cost=run_cost)
