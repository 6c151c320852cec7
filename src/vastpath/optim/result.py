"""What a run of ``minimize`` returns."""

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OptimizeResult:
    """Best point and value of a run, with its cost and convergence history.

    ``x`` and ``f`` are the best point ever evaluated; ``nfev`` counts every evaluation
    (reverse-learning ones included); ``history[i]`` is the best-so-far value after iteration
    ``i + 1`` and ``history_nfev[i]`` the evaluations spent by then.
    """

    x: np.ndarray
    f: float
    nfev: int
    nit: int
    history: np.ndarray
    history_nfev: np.ndarray
    method: str
