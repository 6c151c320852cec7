"""Box optimisers over whole populations: ``minimize(problem, "amdbo", max_iter=500, rng=1)``."""

from vastpath.optim import algorithms  # noqa: F401  (registers every algorithm)
from vastpath.optim.algorithm import ALGORITHMS, Algorithm
from vastpath.optim.functions import FUNCTIONS
from vastpath.optim.minimize import minimize
from vastpath.optim.problem import Problem
from vastpath.optim.result import OptimizeResult

__all__ = ["ALGORITHMS", "FUNCTIONS", "Algorithm", "OptimizeResult", "Problem", "minimize"]
