"""Helpers shared by the optimiser tests."""

import numpy as np
import pytest

from vastpath.optim import Problem
from vastpath.optim.functions import sphere


class Recorder:
    """A vectorised objective that records every point it is asked to evaluate."""

    def __init__(self, func=sphere):
        self.func = func
        self.calls: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> np.ndarray:
        self.calls.append(np.array(x, copy=True))
        return self.func(x)

    @property
    def points(self) -> np.ndarray:
        return np.vstack(self.calls)


@pytest.fixture
def recorder() -> Recorder:
    return Recorder()


def shifted_sphere_problem(dim: int = 5, func=None) -> Problem:
    """A sphere whose optimum (3, ..., 3) is off the centre of an asymmetric box."""
    return Problem(func or (lambda x: sphere(x - 3.0)), np.full(dim, -20.0), np.full(dim, 50.0))
