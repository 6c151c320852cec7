"""The ant colony of Fig. 1 (Sec. 2.1.1, Eqs. 1-3) on the grid world, all ants as one array.

Ants walk cell to cell, never revisiting a cell, with heuristic 1 / (1 + Chebyshev distance
to the target); an ant that is boxed in dies; each ant that reaches the target deposits Q / cells
on its cells. The paper calls rho the "residue operator" but Eq. 1 uses rho as the evaporated
share; vastpath reads it as Eq. 1's rho (70% evaporates each iteration). The parameters are
the paper's (``paper_values.FIG1_ACO``).
"""

from __future__ import annotations

import numpy as np

from vastpath.experiments.grid_world import (
    SIZE,
    START,
    TARGET,
    cells_of,
    flat,
    neighbours,
    walk_record,
)
from vastpath.experiments.paper_values import FIG1_ACO
from vastpath.runs.campaign import Record


def colony_walks(
    nb: np.ndarray, tau: np.ndarray, eta: np.ndarray, gen: np.random.Generator
) -> np.ndarray:
    """One iteration's walks ``(ants, steps + 1)`` of flat cells, -1 after an ant stopped."""
    ants, alpha, beta = FIG1_ACO["ants"], FIG1_ACO["alpha"], FIG1_ACO["beta"]
    start, target = flat(START), flat(TARGET)
    rows = np.arange(ants)
    pos = np.full(ants, start)
    visited = np.zeros((ants, SIZE * SIZE), bool)
    visited[:, start] = True
    paths = [pos.copy()]
    active = np.ones(ants, bool)
    while active.any():
        cand = nb[pos]
        ok = (cand >= 0) & ~visited[rows[:, None], np.maximum(cand, 0)] & active[:, None]
        w = np.where(ok, tau[cand] ** alpha * eta[cand] ** beta, 0.0)
        active &= ok.any(axis=1)
        cum = np.cumsum(w, axis=1)
        u = (1.0 - gen.random(ants)) * cum[:, -1]
        nxt = cand[rows, np.minimum((cum < u[:, None]).sum(axis=1), 7)]
        pos = np.where(active, nxt, pos)
        visited[rows[active], pos[active]] = True
        paths.append(np.where(active, pos, -1))
        active &= pos != target
    return np.stack(paths, axis=1)


def run_aco(grid: np.ndarray, iterations: int, rng: np.random.SeedSequence) -> Record:
    """The colony's best walk after ``iterations`` iterations, as a walk record."""
    q, rho = FIG1_ACO["q"], FIG1_ACO["rho"]
    gen = np.random.default_rng(rng)
    nb = neighbours(grid)
    k = SIZE * SIZE
    ij = np.indices(grid.shape).reshape(2, -1).T
    eta = 1.0 / (1.0 + np.max(np.abs(ij - np.array(TARGET)), axis=1))
    tau = np.ones(k)
    best_walk, best_cells, history = None, np.inf, []
    for _ in range(iterations):
        walks = colony_walks(nb, tau, eta, gen)
        reached = np.any(walks == flat(TARGET), axis=1)
        cells = (walks >= 0).sum(axis=1)
        on = walks[reached]
        deposit = np.broadcast_to((q / cells[reached])[:, None], on.shape)
        tau = (1.0 - rho) * tau + np.bincount(on[on >= 0], deposit[on >= 0], minlength=k)
        if reached.any() and cells[reached].min() < best_cells:
            a = np.flatnonzero(reached)[np.argmin(cells[reached])]
            best_cells, best_walk = cells[a], walks[a][walks[a] >= 0]
        history.append(best_cells)
    return walk_record(cells_of(best_walk), grid, np.asarray(history, float))
