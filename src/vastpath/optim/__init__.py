"""Box optimisers over whole populations: ``minimize(problem, "amdbo", max_iter=500, rng=1)``;
independent runs as one array: ``minimize_batch(problem, "amdbo", seeds, max_iter=500)``."""

from vastpath.optim import (
    batched,  # noqa: F401  (registers the batched forms)
    optimisers,  # noqa: F401  (registers every optimiser)
)
from vastpath.optim.batch import BATCHED, minimize_batch
from vastpath.optim.functions import FUNCTIONS
from vastpath.optim.minimize import minimize
from vastpath.optim.optimiser import OPTIMISERS, Optimiser
from vastpath.optim.problem import Problem
from vastpath.optim.result import OptimizeResult

__all__ = [
    "BATCHED",
    "FUNCTIONS",
    "OPTIMISERS",
    "Optimiser",
    "OptimizeResult",
    "Problem",
    "minimize",
    "minimize_batch",
]
