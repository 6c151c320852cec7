"""Independent runs of one optimiser on one problem as one array ``X[runs, pop, d]``.

``minimize_batch(problem, method, seeds, max_iter=500)`` gives the same list of results as
``[minimize(problem, method, rng=s, max_iter=500) for s in seeds]`` would, in distribution: each
run has its own generator, seeded by its own seed, and its result depends on that seed alone
(not on the other runs of the batch, nor on their number or order). The random stream is not
the single-run stream: every iteration, each run's generator gives one block of uniforms and
then one block of normals, laid out by behaviour group (``Draws``), where a single run draws
group by group as the reference code does. So a batched run and a single run with the same
seed differ; ``tests/optim/test_batch.py`` checks that their final values are samples of the
same distribution.

One iteration of the batch costs a few dozen numpy calls on ``(runs, group, d)`` arrays, where
a single run spends about as many calls on ``(group, d)`` slices: the per-call overhead that
dominates a single run is shared by all runs of the batch.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vastpath.compiled import kernel
from vastpath.errors import InputError
from vastpath.optim.minimize import MIN_POP
from vastpath.optim.optimiser import OPTIMISERS
from vastpath.optim.problem import Problem
from vastpath.optim.result import OptimizeResult, outcome
from vastpath.optim.termination import Termination
from vastpath.registry import Registry
from vastpath.rng import RngLike

#: name of the batched random stream, stored with every batched record
STREAM = "batched-v1"


def batch_generator(seed: RngLike) -> np.random.Generator:
    """A run's generator in a batch: SFC64 (faster than the default PCG64 for the bulk draws)
    seeded by the run's seed (a SeedSequence is copied, as ``rng.as_generator`` does); a
    Generator is used as given."""
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, np.random.SeedSequence):
        seed = np.random.SeedSequence(
            seed.entropy, spawn_key=seed.spawn_key, pool_size=seed.pool_size
        )
    if isinstance(seed, int | np.integer) and seed < 0:
        raise InputError("seed", f"must be a non-negative integer, got {seed}")
    return np.random.Generator(np.random.SFC64(seed))


class BatchEvaluator:
    """Evaluates ``X[runs, m, d]`` in one call of the problem's function on ``(runs m, d)``,
    counts evaluations per run and keeps each run's best point (NaN counts as +inf)."""

    def __init__(self, problem: Problem, n_runs: int, max_evals: int | None = None) -> None:
        self.problem = problem
        self.max_evals = max_evals
        self.nfev = np.zeros(n_runs, dtype=np.int64)
        self.best_x = np.zeros((n_runs, problem.dim))
        self.best_f = np.full(n_runs, np.inf)
        self._seen = np.zeros(n_runs, dtype=bool)

    def __call__(self, x: np.ndarray, runs: np.ndarray | None = None) -> np.ndarray:
        """Values ``f[runs, m]`` of ``x[runs, m, d]``; ``runs`` (indices) says which runs the
        rows of ``x`` belong to (default: all, in order)."""
        k, m = x.shape[:2]
        if m == 0 or k == 0:
            return np.empty((k, m))
        idx = np.arange(self.nfev.size) if runs is None else runs
        if self.max_evals is not None and np.any(self.nfev[idx] + m > self.max_evals):
            raise RuntimeError(f"{m} more evaluations exceed max_evals={self.max_evals}")
        f = self.problem.func(x.reshape(k * m, -1))
        if np.shape(f) != (k * m,):
            raise InputError("func", f"must return shape ({k * m},), got {np.shape(f)}")
        f = np.fmin(f, np.inf).reshape(k, m)
        self.nfev[idx] += m
        i = f.argmin(axis=1)
        fi = f[np.arange(k), i]
        better = (fi < self.best_f[idx]) | ~self._seen[idx]
        if better.any():
            upd = idx[better]
            self.best_f[upd] = fi[better]
            self.best_x[upd] = x[np.arange(k)[better], i[better]]
            self._seen[upd] = True
        return f


class Draws:
    """Each run's generator, asked once per iteration for a block of uniforms and then a
    block of normals, returned as ``(runs, size)`` arrays (one call per run and block)."""

    def __init__(self, rngs: Sequence[np.random.Generator]) -> None:
        self.rngs = list(rngs)

    def uniform(self, size: int) -> np.ndarray:
        out = np.empty((len(self.rngs), size))
        for rng, row in zip(self.rngs, out, strict=True):
            rng.random(out=row)
        return out

    def normal(self, size: int) -> np.ndarray:
        out = np.empty((len(self.rngs), size))
        for rng, row in zip(self.rngs, out, strict=True):
            rng.standard_normal(out=row)
        return out

    def population(self, problem: Problem, n: int) -> np.ndarray:
        """``n`` uniform points in the box per run (the single run's initial population)."""
        u = np.stack([rng.random((n, problem.dim)) for rng in self.rngs])
        return problem.lower + u * (problem.upper - problem.lower)


@dataclass(frozen=True)
class BatchRun:
    """The fixed inputs of a batch: problem, evaluator, population size, iterations, draws."""

    problem: Problem
    evaluate: BatchEvaluator
    pop_size: int
    n_iter: int
    draws: Draws

    @property
    def n_runs(self) -> int:
        return len(self.draws.rngs)

    def clip(self, x: np.ndarray) -> np.ndarray:
        return np.fmin(np.fmax(x, self.problem.lower), self.problem.upper)


BatchSteps = Iterator[None]
BATCHED: Registry[Callable[..., BatchSteps]] = Registry("batched optimiser")
"""Optimisers with a batched form: name -> ``run(batch, **options)`` generator (options as in
``OPTIMISERS``), yielding after each iteration like the single-run ``Optimiser.run``."""


def register_batched(name: str, run: Callable[..., BatchSteps]) -> None:
    """File the batched form of the registered optimiser ``name`` (once)."""
    OPTIMISERS.get(name)  # the single-run optimiser must exist (its options are the defaults)
    BATCHED.register(name)(run)


def minimize_batch(
    problem: Problem,
    method: str,
    seeds: Sequence[RngLike],
    *,
    pop_size: int = 30,
    max_iter: int | None = None,
    max_evals: int | None = None,
    **options: Any,
) -> list[OptimizeResult]:
    """One result per seed, as ``minimize`` with ``rng=seed`` would give (in distribution;
    see the module docstring). Only optimisers in ``BATCHED``; no ``init``, no callback."""
    if method not in BATCHED:
        raise InputError("method", f"{method!r} has no batched form (have: {BATCHED.names()})")
    optimiser = OPTIMISERS.get(method)
    if pop_size < MIN_POP:
        raise InputError("pop_size", f"must be >= {MIN_POP}, got {pop_size}")
    opts = optimiser.with_defaults(options)
    termination = Termination.of(
        max_iter, max_evals, pop_size, optimiser.evals_per_iter(pop_size, **opts)
    )
    n_iter = termination.n_iter
    draws = Draws([batch_generator(seed) for seed in seeds])
    evaluate = BatchEvaluator(problem, len(draws.rngs), max_evals)
    batch = BatchRun(problem, evaluate, pop_size, n_iter, draws)
    history = np.empty((batch.n_runs, n_iter))
    history_nfev = np.empty((batch.n_runs, n_iter), dtype=np.int64)
    nit = 0
    for nit, _ in enumerate(BATCHED.get(method)(batch, **opts), start=1):
        history[:, nit - 1] = evaluate.best_f
        history_nfev[:, nit - 1] = evaluate.nfev
    results = []
    for r in range(batch.n_runs):
        f, nfev = float(evaluate.best_f[r]), int(evaluate.nfev[r])
        status, message = outcome(f, termination.message(nit, nfev))
        results.append(OptimizeResult(
            x=evaluate.best_x[r].copy(), f=f, nfev=nfev, nit=nit,
            history=history[r, :nit].copy(), history_nfev=history_nfev[r, :nit].copy(),
            method=method, status=status, message=message,
        ))  # fmt: skip
    return results


def row_take(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``a[r, idx[r, j]]`` for every run ``r``: shape ``(runs, m, ...)`` from ``a[runs, n, ...]``
    and ``idx[runs, m]`` (one flat ``take``, cheaper than ``take_along_axis``)."""
    runs, n = a.shape[:2]
    flat = (idx + (np.arange(runs) * n)[:, None]).ravel()
    return a.reshape(runs * n, *a.shape[2:])[flat].reshape(*idx.shape, *a.shape[2:])


def row_put(a: np.ndarray, idx: np.ndarray, values: np.ndarray) -> None:
    """``a[r, idx[r, j]] = values[r, j]`` for every run ``r`` (``a`` C-contiguous)."""
    runs, n = a.shape[:2]
    flat = (idx + (np.arange(runs) * n)[:, None]).ravel()
    a.reshape(runs * n, *a.shape[2:])[flat] = values.reshape(flat.size, *a.shape[2:])


def rows_of(a: np.ndarray, i: np.ndarray) -> np.ndarray:
    """Row ``i[r]`` of run ``r``: ``a[r, i[r]]``, shape ``(runs, ...)``."""
    return a[np.arange(a.shape[0]), i]


def random_permutations(u: np.ndarray) -> np.ndarray:
    """One uniform random permutation of ``range(n)`` per row of ``u[runs, n]`` (argsort of
    uniform keys; ties have probability ~1e-16 per pair)."""
    return np.argsort(u, axis=1, kind="stable")


@kernel(aot="b1[::1](f8[:, :, ::1], f8[:, ::1], f8[:, :, ::1], f8[:, ::1], f8[:, ::1], f8[::1])")
def keep_personal_bests(
    x: np.ndarray,
    fit: np.ndarray,
    p_x: np.ndarray,
    p_fit: np.ndarray,
    best_x: np.ndarray,
    best_f: np.ndarray,
) -> np.ndarray:
    """Greedy replacement per run (in place): personal bests ``p_x``, ``p_fit`` take the new
    positions where strictly better, the global best ``best_x``, ``best_f`` the best personal
    best (the first, on ties) where that improves on ``best_f``; returns which runs improved.
    Compiled: one call replaces five numpy calls, which a single DBO run pays every iteration."""
    n_runs, n = fit.shape
    new_best = np.zeros(n_runs, dtype=np.bool_)
    for r in range(n_runs):
        i_best = 0
        for i in range(n):
            if fit[r, i] < p_fit[r, i]:
                p_fit[r, i] = fit[r, i]
                for k in range(x.shape[2]):  # element loops: no slice-assignment machinery
                    p_x[r, i, k] = x[r, i, k]
            if p_fit[r, i] < p_fit[r, i_best]:
                i_best = i
        if p_fit[r, i_best] < best_f[r]:
            best_f[r] = p_fit[r, i_best]
            for k in range(x.shape[2]):
                best_x[r, k] = p_x[r, i_best, k]
            new_best[r] = True
    return new_best
