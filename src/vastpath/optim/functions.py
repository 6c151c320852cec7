"""The benchmark functions F1-F6 of Table 3, vectorised over a population ``X[n, d]``."""

import numpy as np

try:  # np.einsum's own C function: the same result without the Python wrapper's ~1 us a call
    from numpy._core.multiarray import c_einsum as _einsum
except ImportError:  # pragma: no cover - numpy < 2
    _einsum = np.einsum

from vastpath.optim.problem import Problem
from vastpath.registry import Registry

FUNCTIONS: Registry[Problem] = Registry("function")

#: minimiser of one coordinate of Schwefel 2.26 and the value it gives
SCHWEFEL_X = 420.968746359982
SCHWEFEL_MIN_PER_DIM = -418.982887272433799


def sphere(x: np.ndarray) -> np.ndarray:
    """F1 of Table 3: sum of squares."""
    return _einsum("ij,ij->i", x, x)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    """F2 of Table 3: sum of 100 (x_{i+1} - x_i^2)^2 + (x_i - 1)^2."""
    head, tail = x[:, :-1], x[:, 1:]
    return np.sum(100.0 * (tail - head**2) ** 2 + (head - 1.0) ** 2, axis=1)


def schwefel_226(x: np.ndarray) -> np.ndarray:
    """F3 of Table 3: sum of -x_i sin(sqrt|x_i|)."""
    return -np.sum(x * np.sin(np.sqrt(np.abs(x))), axis=1)


def griewank(x: np.ndarray) -> np.ndarray:
    """F4 of Table 3: sum x_i^2 / 4000 - prod cos(x_i / sqrt(i)) + 1."""
    i = np.arange(1, x.shape[1] + 1)
    return np.sum(x**2, axis=1) / 4000.0 - np.prod(np.cos(x / np.sqrt(i)), axis=1) + 1.0


_FOXHOLE_GRID = np.array([-32.0, -16.0, 0.0, 16.0, 32.0])
#: a_{ij} of Shekel's foxholes, shape (2, 25): a_1 cycles the grid, a_2 steps through it
FOXHOLES = np.stack([np.tile(_FOXHOLE_GRID, 5), np.repeat(_FOXHOLE_GRID, 5)])


#: column of ``_FOXHOLE_GRID`` that gives a_1j and a_2j
_FOXHOLE_COLUMNS = (np.tile(np.arange(5), 5), np.repeat(np.arange(5), 5))


def shekel_foxholes(x: np.ndarray) -> np.ndarray:
    """F5 of Table 3: [1/500 + sum_j 1 / (j + sum_i (x_i - a_ij)^6)]^-1, 2-D.

    Each coordinate meets only the 5 grid values, so the sixth powers are taken on
    ``(n, 2, 5)`` and spread to the 25 holes (the same numbers as on ``(n, 2, 25)``); the sum
    over holes runs on a C-ordered array, as before (another memory order sums in another
    order)."""
    j = np.arange(1, 26)
    pow6 = (x[:, :, None] - _FOXHOLE_GRID) ** 6
    diff6 = np.add(pow6[:, 0, _FOXHOLE_COLUMNS[0]], pow6[:, 1, _FOXHOLE_COLUMNS[1]], order="C")
    return 1.0 / (1.0 / 500.0 + np.sum(1.0 / (j + diff6), axis=1))


def six_hump_camel(x: np.ndarray) -> np.ndarray:
    """F6 of Table 3: 4x1^2 - 2.1x1^4 + x1^6/3 + x1 x2 - 4x2^2 + 4x2^4, 2-D."""
    x1, x2 = x[:, 0], x[:, 1]
    return 4 * x1**2 - 2.1 * x1**4 + x1**6 / 3 + x1 * x2 - 4 * x2**2 + 4 * x2**4


def _table3(name: str, func, dim: int, bound: float, optimum: float) -> Problem:
    problem = Problem(func, np.full(dim, -bound), np.full(dim, bound), name=name, optimum=optimum)
    return FUNCTIONS.register(name)(problem)


F1 = _table3("F1", sphere, 30, 100.0, 0.0)
F2 = _table3("F2", rosenbrock, 30, 30.0, 0.0)
#: Table 3 rounds this to -12569.5
F3 = _table3("F3", schwefel_226, 30, 500.0, 30 * SCHWEFEL_MIN_PER_DIM)
F4 = _table3("F4", griewank, 30, 600.0, 0.0)
#: Table 3 gives 1; the minimum at (-32, -32) is 0.998003837794449...
F5 = _table3("F5", shekel_foxholes, 2, 65.536, 0.998003837794449)
#: Table 3 drops the sign
F6 = _table3("F6", six_hump_camel, 2, 5.0, -1.031628453489877)
