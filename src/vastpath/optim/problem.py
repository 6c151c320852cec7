"""A box-bounded minimisation problem whose objective is vectorised over a population."""

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from vastpath.compiled import kernel
from vastpath.errors import InputError
from vastpath.rng import RngLike, as_generator

Objective = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True, eq=False)
class Problem:
    """Minimise ``func`` over the box ``[lower, upper]``.

    ``func`` maps a population ``X[n, d]`` to its values ``f[n]`` in one call. ``lower`` and
    ``upper`` broadcast against each other to the dimension ``d``; ``optimum`` is the known
    minimum value, if any.
    """

    func: Objective
    lower: np.ndarray
    upper: np.ndarray
    name: str = ""
    optimum: float | None = None
    dim: int = field(init=False)

    def __init__(
        self,
        func: Objective,
        lower: ArrayLike,
        upper: ArrayLike,
        name: str = "",
        optimum: float | None = None,
    ) -> None:
        lo, hi = np.broadcast_arrays(np.asarray(lower, float), np.asarray(upper, float))
        if lo.ndim != 1 or lo.size == 0:
            raise InputError("bounds", "give lower and upper as vectors of the dimension")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise InputError("bounds", "every bound must be finite")
        if np.any(lo >= hi):
            raise InputError("bounds", "every lower bound must be below its upper bound")
        object.__setattr__(self, "func", func)
        object.__setattr__(self, "lower", lo.copy())
        object.__setattr__(self, "upper", hi.copy())
        object.__setattr__(self, "name", name)
        object.__setattr__(self, "optimum", optimum)
        object.__setattr__(self, "dim", lo.size)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lower, self.upper

    def clip(self, x: np.ndarray) -> np.ndarray:
        """``x`` with every coordinate clipped into the box; a NaN coordinate (an update rule's
        ``inf - inf`` when every value is infinite) goes to the lower bound."""
        return np.fmin(np.fmax(x, self.lower), self.upper)


@kernel
def clip_to_box(v: float, lower: float, upper: float) -> float:
    """``Problem.clip`` of one coordinate for compiled rules: ``fmin(fmax(v, lower), upper)``,
    a NaN (``inf - inf``) to ``lower``."""
    if not v >= lower:
        v = lower
    if v > upper:
        v = upper
    return v


def as_problem(problem_or_func: Problem | Objective, bounds: tuple | None) -> Problem:
    """A Problem as is, or a plain vectorised function with ``bounds=(lower, upper)``."""
    if isinstance(problem_or_func, Problem):
        if bounds is not None:
            raise InputError("bounds", "a Problem carries its own bounds; do not pass bounds")
        return problem_or_func
    if bounds is None:
        raise InputError("bounds", "a plain function needs bounds=(lower, upper)")
    lower, upper = bounds
    return Problem(problem_or_func, lower, upper, name=getattr(problem_or_func, "__name__", ""))


def uniform_population(problem: Problem, n: int, rng: RngLike = None) -> np.ndarray:
    """``n`` points drawn uniformly in the box."""
    u = as_generator(rng).random((n, problem.dim))
    return problem.lower + u * (problem.upper - problem.lower)
