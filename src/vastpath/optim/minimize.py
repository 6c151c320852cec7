"""``minimize``: the one driver that runs any registered optimiser on a problem."""

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from vastpath.errors import InputError
from vastpath.optim.optimiser import OPTIMISERS, Run
from vastpath.optim.problem import Objective, Problem, as_problem
from vastpath.optim.result import OptimizeResult, outcome
from vastpath.optim.termination import Evaluator, Termination
from vastpath.rng import RngLike, as_generator

#: smallest population: DBO's four behaviour groups each get one beetle from 4 on
MIN_POP = 4


def minimize(
    problem_or_func: Problem | Objective,
    method: str,
    *,
    bounds: tuple[ArrayLike, ArrayLike] | None = None,
    pop_size: int = 30,
    max_iter: int | None = None,
    max_evals: int | None = None,
    rng: RngLike = None,
    callback: Callable[[int, float, float], None] | None = None,
    init: ArrayLike | None = None,
    **options: Any,
) -> OptimizeResult:
    """Minimise with the optimiser registered as ``method`` (see ``OPTIMISERS``).

    Give exactly one of ``max_iter`` and ``max_evals``. Under ``max_evals`` the run does as many
    whole iterations as the budget affords (:meth:`Termination.of`) and never exceeds it.
    ``callback(nit, best_f, progress)`` is called after each iteration, ``progress`` the
    fraction of the run done (:meth:`Termination.progress`); ``init`` is an optional initial
    population ``X0[pop_size, d]`` inside the bounds; ``options`` are the optimiser's own
    parameters (``OPTIMISERS.get(method).options`` lists them with their defaults).
    """
    optimiser = OPTIMISERS.get(method)
    problem = as_problem(problem_or_func, bounds)
    if pop_size < MIN_POP:
        raise InputError("pop_size", f"must be >= {MIN_POP}, got {pop_size}")
    opts = optimiser.with_defaults(options)
    x0 = None if init is None else _checked_init(init, problem, pop_size)
    termination = Termination.of(
        max_iter, max_evals, pop_size, optimiser.evals_per_iter(pop_size, **opts)
    )
    n_iter = termination.n_iter
    evaluate = Evaluator(problem, max_evals)
    run = Run(problem, evaluate, pop_size, n_iter, as_generator(rng), x0)
    history = np.empty(n_iter)
    history_nfev = np.empty(n_iter, dtype=np.int64)
    nit = 0
    for nit, _ in enumerate(optimiser.run(run, **opts), start=1):
        history[nit - 1] = evaluate.best_f
        history_nfev[nit - 1] = evaluate.nfev
        if callback is not None:
            callback(nit, evaluate.best_f, termination.progress(nit))
    status, message = outcome(evaluate.best_f, termination.message(nit, evaluate.nfev))
    return OptimizeResult(
        x=evaluate.best_x,
        f=evaluate.best_f,
        nfev=evaluate.nfev,
        nit=nit,
        history=history[:nit],
        history_nfev=history_nfev[:nit],
        method=method,
        status=status,
        message=message,
    )


def _checked_init(init: ArrayLike, problem: Problem, pop_size: int) -> np.ndarray:
    x0 = np.array(init, dtype=float)
    if x0.shape != (pop_size, problem.dim):
        raise InputError("init", f"shape must be ({pop_size}, {problem.dim}), got {x0.shape}")
    if np.any(x0 < problem.lower) or np.any(x0 > problem.upper):
        raise InputError("init", "every initial point must lie inside the bounds")
    return x0
