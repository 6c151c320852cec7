"""The run's budget: a number of iterations or of function evaluations, and the evaluator
that counts evaluations against it and keeps the best point seen."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from vastpath.errors import InputError
from vastpath.optim.problem import Problem


@dataclass(frozen=True)
class Termination:
    """When a run stops, as pymoo's ``Termination``: after ``n_iter`` whole iterations, the
    ones its ``criterion`` (``max_iter`` or ``max_evals``) of ``budget`` affords.

    :meth:`progress` is the fraction of the run done, the same under either budget, so a
    progress bar ends full; ``n_iter`` is also the ``t_max`` of schedules such as DBO's
    ``R = 1 - t / t_max``.
    """

    criterion: Literal["max_iter", "max_evals"]
    budget: int
    n_iter: int

    @classmethod
    def of(
        cls, max_iter: int | None, max_evals: int | None, pop_size: int, evals_per_iter: int
    ) -> Termination:
        """The termination of ``max_iter`` iterations or ``max_evals`` evaluations (exactly one).

        Under an evaluation budget the initial population costs ``pop_size`` evaluations and
        each iteration at most ``evals_per_iter``; the run stops before an iteration that could
        exceed the budget, so ``nfev <= max_evals`` always (the remainder is left unspent).
        """
        if (max_iter is None) == (max_evals is None):
            raise InputError("termination", "give exactly one of max_iter and max_evals")
        if max_iter is not None:
            if max_iter < 0:
                raise InputError("max_iter", f"must be >= 0, got {max_iter}")
            return cls("max_iter", int(max_iter), int(max_iter))
        if max_evals < pop_size:
            raise InputError(
                "max_evals", f"{max_evals} cannot pay for the initial population of {pop_size}"
            )
        return cls("max_evals", int(max_evals), (max_evals - pop_size) // evals_per_iter)

    def progress(self, nit: int) -> float:
        """The fraction of the run done after ``nit`` iterations (1 when it stops)."""
        return 1.0 if self.n_iter == 0 else min(nit / self.n_iter, 1.0)

    def message(self, nit: int, nfev: int) -> str:
        """Why a run that did ``nit`` iterations and ``nfev`` evaluations stopped."""
        done = f"{nit} iterations, {nfev} evaluations"
        if self.criterion == "max_iter":
            return f"max_iter={self.budget} reached: {done}"
        return f"max_evals={self.budget} spent as whole iterations: {done}"


class Evaluator:
    """Calls the problem's function on whole populations, counts every row evaluated and keeps
    the best point seen. A NaN value counts as +inf; an empty population is not passed on.
    Exceeding ``max_evals`` is a bug in the optimiser and raises RuntimeError."""

    def __init__(self, problem: Problem, max_evals: int | None = None) -> None:
        self.problem = problem
        self._func = problem.func
        self.max_evals = max_evals
        self.nfev = 0
        self.best_x: np.ndarray | None = None
        self.best_f = np.inf

    def __call__(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The values of the rows of ``x`` (written into ``out`` when given)."""
        n = x.shape[0]
        if n == 0:
            return np.empty(0) if out is None else out
        if self.max_evals is not None and self.nfev + n > self.max_evals:
            raise RuntimeError(f"{self.nfev} + {n} evaluations exceed max_evals={self.max_evals}")
        f = self._func(x)
        shape = f.shape if type(f) is np.ndarray else np.shape(f)
        if shape != (n,):
            raise InputError("func", f"must return shape ({n},) for {n} points, got {shape}")
        f = np.fmin(f, np.inf, out=out)  # also turns NaN into inf
        self.nfev += n
        i = f.argmin()
        if f[i] < self.best_f or self.best_x is None:
            self.best_f = float(f[i])
            self.best_x = x[i].copy()
        return f
