"""The grid world of Fig. 1 (Sec. 2.1.1): a seeded 20 x 20 obstacle grid, its 8-connected
moves, walks on it and their metrics.

Obstacles are drawn with density ``DENSITY`` from ``GRID_SEED``, redrawn until the start
(0, 0) and the target (19, 19) are connected; a diagonal step is allowed whatever its two
orthogonal neighbours hold. A walk's "cells occupied" counts every cell it steps on, start and
target included; its "turns" count the changes of step direction.
"""

from __future__ import annotations

import functools

import numpy as np

from vastpath.runs.campaign import Record

SIZE = 20
DENSITY = 0.3
GRID_SEED = 1
START, TARGET = (0, 0), (SIZE - 1, SIZE - 1)
STEPS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)])
"""The 8 moves, in the order of the columns of :func:`neighbours`."""


def flat(cell: tuple[int, int]) -> int:
    """Flat index of a cell."""
    return cell[0] * SIZE + cell[1]


def cells_of(flat_indices: np.ndarray) -> np.ndarray:
    """``(n, 2)`` cell coordinates of flat indices."""
    return np.array(divmod(np.asarray(flat_indices), SIZE)).T


@functools.cache
def obstacle_grid() -> np.ndarray:
    """The seeded ``SIZE x SIZE`` boolean obstacle grid (True = obstacle), start/target free."""
    from vastpath.experiments.grid_path import optimal_path

    rng = np.random.default_rng(GRID_SEED)
    while True:
        grid = rng.random((SIZE, SIZE)) < DENSITY
        grid[START] = grid[TARGET] = False
        if optimal_path(grid) is not None:
            return grid


def neighbours(grid: np.ndarray) -> np.ndarray:
    """Flat index of the 8 neighbours of every cell, -1 off the grid or on an obstacle."""
    ij = np.indices(grid.shape).reshape(2, -1).T
    nb = ij[:, None, :] + STEPS[None, :, :]
    inside = np.all((nb >= 0) & (nb < SIZE), axis=2)
    index = np.where(inside, nb[..., 0] * SIZE + nb[..., 1], -1)
    return np.where((index >= 0) & ~grid.ravel()[np.maximum(index, 0)], index, -1)


def path_metrics(cells: np.ndarray) -> tuple[int, int]:
    """(cells occupied, turns) of a walk given as ``(n, 2)`` cell coordinates."""
    steps = np.diff(cells, axis=0)
    turns = int(np.sum(np.any(steps[1:] != steps[:-1], axis=1)))
    return len(cells), turns


def distinct_steps(walk: np.ndarray) -> np.ndarray:
    """``walk`` without the repeats of a cell (a repeat is not a step)."""
    keep = np.concatenate([[True], np.any(np.diff(walk, axis=0) != 0, axis=1)])
    return walk[keep]


def walk_record(walk: np.ndarray, grid: np.ndarray, history: np.ndarray) -> Record:
    """A walk's JSON record: its metrics, whether it avoids every obstacle, the walk and the
    best-so-far history of the method that found it."""
    cells, turns = path_metrics(walk)
    blocked = int(grid[walk[:, 0], walk[:, 1]].sum())
    return {
        "cells": cells,
        "turns": turns,
        "feasible": blocked == 0,
        "path": walk.tolist(),
        "history": np.asarray(history, float).tolist(),
    }
