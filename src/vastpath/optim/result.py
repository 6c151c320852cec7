"""What a run of ``minimize`` returns."""

from dataclasses import dataclass
from typing import Literal

import numpy as np

Status = Literal["done", "nonfinite"]
"""``done``: the budget was spent and a finite value found; ``nonfinite``: every value the run
evaluated was infinite or NaN, so ``x`` is no better than any other point."""


@dataclass(frozen=True)
class OptimizeResult:
    """Best point and value of a run, with its cost, convergence history and outcome.

    ``x`` and ``f`` are the best point ever evaluated; ``nfev`` counts every evaluation
    (reverse-learning ones included); ``history[i]`` is the best-so-far value after iteration
    ``i + 1`` and ``history_nfev[i]`` the evaluations spent by then. ``status`` and ``message``
    say how the run ended, as in ``scipy.optimize.OptimizeResult``.
    """

    x: np.ndarray
    f: float
    nfev: int
    nit: int
    history: np.ndarray
    history_nfev: np.ndarray
    method: str
    status: Status
    message: str

    @classmethod
    def without_search(cls, f: float, message: str) -> "OptimizeResult":
        """The result of a route that no search produced (read from a file, found by the
        complete finder): no point, no evaluations, no history; ``f`` its cost (NaN: unknown)."""
        return cls(x=np.zeros(0), f=float(f), nfev=0, nit=0, history=np.zeros(0),
                   history_nfev=np.zeros(0, dtype=np.int64), method="",
                   status="done" if np.isfinite(f) else "nonfinite", message=message)


def outcome(f: float, termination_message: str) -> tuple[Status, str]:
    """The ``status`` and ``message`` of a run whose best value is ``f``."""
    if np.isfinite(f):
        return "done", termination_message
    return "nonfinite", f"no finite value found ({termination_message})"
