"""Fig. 1 (Sec. 2.1.1): PSO, GA and ACO shortest paths on a 20 x 20 obstacle grid.

The grid: obstacles drawn with density ``DENSITY`` from ``GRID_SEED``, redrawn until the start
(0, 0) and the goal (19, 19) are connected; moves are 8-connected (a diagonal step is allowed
whatever its two orthogonal neighbours hold). A path's "cells occupied" counts every cell it
steps on, start and goal included; its "turns" count the changes of step direction. The
reference is the grid's true optimum: fewest cells, then fewest turns, by Dijkstra on
(cell, incoming direction) states.

``iters`` (50 in the paper) sets the iterations of all three methods.

- ACO (M 10 ants, alpha 1, beta 5, Q 5, rho 0.7; Eqs. 1-3): ants walk cell to
  cell, never revisiting a cell, with heuristic 1 / (1 + Chebyshev distance to the goal);
  an ant that is boxed in dies; each ant that reaches the goal deposits Q / cells on its
  cells. The paper calls rho the "residue operator" but Eq. 1 uses rho as the evaporated
  share; vastpath reads it as Eq. 1's rho (70% evaporates each iteration).
- PSO (20 particles, w 0.5, c1 = c2 = 1) and GA (20 individuals,
  crossover 0.7, mutation 0.05) from ``vastpath.optim``, over ``WAYPOINTS`` free waypoints in
  [0, 19]^2: rounded to cells and joined start -> waypoints -> goal by straight 8-connected
  lines; cost = cells + ``PENALTY`` x obstacle cells stepped on. The paper's r1 = r2 = 0.3
  are fixed numbers; ``vastpath.optim``'s PSO draws them uniformly each step (standard PSO).
"""

from __future__ import annotations

import csv
import functools
import heapq
import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import atomic_path, write_text
from vastpath.experiments.experiment import Experiment, Record, Settings, register

SIZE = 20
DENSITY = 0.3
GRID_SEED = 1
WAYPOINTS = 8
"""Enough corners for the optimal path of the grid (8 turns)."""
PENALTY = 50.0
START, GOAL = (0, 0), (SIZE - 1, SIZE - 1)
STEPS = np.array([(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)])
METHODS = ("pso", "ga", "aco")
PAPER = {"pso": (38, 16), "ga": (42, 18), "aco": (36, 7)}
"""Cells occupied and turns of each method's path, as printed in Sec. 2.1.1."""


@dataclass(frozen=True)
class GridRun:
    method: str
    index: int


@functools.cache
def obstacle_grid() -> np.ndarray:
    """The seeded ``SIZE x SIZE`` boolean obstacle grid (True = obstacle), start/goal free."""
    rng = np.random.default_rng(GRID_SEED)
    while True:
        grid = rng.random((SIZE, SIZE)) < DENSITY
        grid[START] = grid[GOAL] = False
        if optimal_path(grid) is not None:
            return grid


def neighbours(grid: np.ndarray) -> np.ndarray:
    """Flat index of the 8 neighbours of every cell, -1 off the grid or on an obstacle."""
    ij = np.indices(grid.shape).reshape(2, -1).T
    nb = ij[:, None, :] + STEPS[None, :, :]
    inside = np.all((nb >= 0) & (nb < SIZE), axis=2)
    flat = np.where(inside, nb[..., 0] * SIZE + nb[..., 1], -1)
    return np.where((flat >= 0) & ~grid.ravel()[np.maximum(flat, 0)], flat, -1)


def path_metrics(cells: np.ndarray) -> tuple[int, int]:
    """(cells occupied, turns) of a walk given as ``(n, 2)`` cell coordinates."""
    steps = np.diff(cells, axis=0)
    turns = int(np.sum(np.any(steps[1:] != steps[:-1], axis=1)))
    return len(cells), turns


def optimal_path(grid: np.ndarray) -> np.ndarray | None:
    """Fewest cells, then fewest turns, start to goal: Dijkstra on (cell, direction) states."""
    nb = neighbours(grid)
    start, goal = START[0] * SIZE + START[1], GOAL[0] * SIZE + GOAL[1]
    best: dict[tuple[int, int], tuple[int, int]] = {(start, -1): (1, 0)}
    parent: dict[tuple[int, int], tuple[int, int]] = {}
    queue = [(1, 0, start, -1)]
    while queue:
        cells, turns, u, d = heapq.heappop(queue)
        if best.get((u, d)) != (cells, turns):
            continue
        if u == goal:
            out, state = [u], (u, d)
            while state in parent:
                state = parent[state]
                out.append(state[0])
            return np.array(divmod(np.array(out[::-1]), SIZE)).T
        for k, v in enumerate(nb[u]):
            if v < 0:
                continue
            cost = (cells + 1, turns + int(d >= 0 and k != d))
            if cost < best.get((int(v), k), (1 << 30, 0)):
                best[int(v), k] = cost
                parent[int(v), k] = (u, d)
                heapq.heappush(queue, (*cost, int(v), k))
    return None


def decode_waypoints(x: np.ndarray) -> np.ndarray:
    """Walks ``(n, L, 2)`` of decision vectors ``(n, 2 WAYPOINTS)``: straight 8-connected lines
    start -> rounded waypoints -> goal, each segment sampled at ``SIZE`` points (a cell
    repeats where a segment is shorter; repeats are not steps)."""
    n = len(x)
    pts = np.concatenate(
        [np.tile(START, (n, 1, 1)), np.rint(x.reshape(n, WAYPOINTS, 2)), np.tile(GOAL, (n, 1, 1))],
        axis=1,
    )
    a, b = pts[:, :-1, None, :], pts[:, 1:, None, :]
    span = np.max(np.abs(b - a), axis=-1, keepdims=True)
    t = np.minimum(np.arange(SIZE)[None, None, :, None] / np.maximum(span, 1), 1.0)
    return np.rint(a + t * (b - a)).astype(np.int64).reshape(n, -1, 2)


def walk_cost(walks: np.ndarray, grid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(cells occupied, obstacle cells stepped on) of every walk ``(n, L, 2)``."""
    moved = np.concatenate(
        [np.ones((len(walks), 1), bool), np.any(np.diff(walks, axis=1) != 0, axis=2)], axis=1
    )
    on_obstacle = grid[walks[..., 0], walks[..., 1]] & moved
    return moved.sum(axis=1), on_obstacle.sum(axis=1)


def distinct_steps(walk: np.ndarray) -> np.ndarray:
    keep = np.concatenate([[True], np.any(np.diff(walk, axis=0) != 0, axis=1)])
    return walk[keep]


def run_box_optimiser(
    method: str, grid: np.ndarray, iterations: int, rng: np.random.SeedSequence
) -> Record:
    from vastpath.optim import minimize

    def cost(x: np.ndarray) -> np.ndarray:
        cells, blocked = walk_cost(decode_waypoints(x), grid)
        return cells + PENALTY * blocked

    options = (
        {"w_max": 0.5, "w_min": 0.5, "c1": 1.0, "c2": 1.0}
        if method == "pso"
        else {"crossover": 0.7, "mutation": 0.05}
    )
    lower, upper = np.zeros(2 * WAYPOINTS), np.full(2 * WAYPOINTS, SIZE - 1.0)
    res = minimize(
        cost, method, bounds=(lower, upper), pop_size=20, max_iter=iterations, rng=rng, **options
    )
    walk = distinct_steps(decode_waypoints(res.x[None])[0])
    return walk_record(walk, grid, res.history)


def run_aco(grid: np.ndarray, iterations: int, rng: np.random.SeedSequence) -> Record:
    """Grid ACO of Sec. 2.1.1 (parameters in the module docstring), all 10 ants as one array."""
    ants, alpha, beta, q, rho = 10, 1.0, 5.0, 5.0, 0.7
    gen = np.random.default_rng(rng)
    nb = neighbours(grid)
    k = SIZE * SIZE
    ij = np.indices(grid.shape).reshape(2, -1).T
    eta = 1.0 / (1.0 + np.max(np.abs(ij - np.array(GOAL)), axis=1))
    tau = np.ones(k)
    start, goal = START[0] * SIZE + START[1], GOAL[0] * SIZE + GOAL[1]
    rows = np.arange(ants)
    best_walk, best_cells, history = None, np.inf, []
    for _ in range(iterations):
        pos = np.full(ants, start)
        visited = np.zeros((ants, k), bool)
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
            active &= pos != goal
        walks = np.stack(paths, axis=1)
        reached = np.any(walks == goal, axis=1)
        cells = (walks >= 0).sum(axis=1)
        on = walks[reached]
        deposit = np.broadcast_to((q / cells[reached])[:, None], on.shape)
        tau = (1.0 - rho) * tau + np.bincount(on[on >= 0], deposit[on >= 0], minlength=k)
        if reached.any() and cells[reached].min() < best_cells:
            a = np.flatnonzero(reached)[np.argmin(cells[reached])]
            best_cells, best_walk = cells[a], walks[a][walks[a] >= 0]
        history.append(best_cells)
    walk = np.array(divmod(best_walk, SIZE)).T
    return walk_record(walk, grid, np.asarray(history, float))


def walk_record(walk: np.ndarray, grid: np.ndarray, history: np.ndarray) -> Record:
    cells, turns = path_metrics(walk)
    blocked = int(grid[walk[:, 0], walk[:, 1]].sum())
    return {
        "cells": cells,
        "turns": turns,
        "feasible": blocked == 0,
        "path": walk.tolist(),
        "history": np.asarray(history, float).tolist(),
    }


def runs(settings: Settings) -> list[GridRun]:
    return [GridRun(m, i) for m in METHODS for i in range(settings.runs)]


def execute(spec: GridRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    grid = obstacle_grid()
    if spec.method == "aco":
        return run_aco(grid, settings.iters, seed)
    return run_box_optimiser(spec.method, grid, settings.iters, seed)


def summarize(
    settings: Settings, results: Sequence[tuple[GridRun, Record]], out: Path
) -> list[Path]:
    """Write ``fig1.csv`` (means over runs beside the paper and the optimum) and ``fig1.png``
    (run 0 of each method and the optimal path on the grid)."""
    from matplotlib.figure import Figure

    grid = obstacle_grid()
    best = optimal_path(grid)
    best_cells, best_turns = path_metrics(best)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(
        [
            "method",
            "cells",
            "turns",
            "feasible_runs",
            "runs",
            "paper_cells",
            "paper_turns",
            "optimum_cells",
            "optimum_turns",
        ]
    )
    firsts = {}
    for method in METHODS:
        recs = [r for s, r in results if s.method == method]
        firsts[method] = next(r for s, r in results if s.method == method and s.index == 0)
        ok = [r for r in recs if r["feasible"]]
        cells = repr(float(np.mean([r["cells"] for r in ok]))) if ok else ""
        turns = repr(float(np.mean([r["turns"] for r in ok]))) if ok else ""
        writer.writerow(
            [method, cells, turns, len(ok), len(recs), *PAPER[method], best_cells, best_turns]
        )
    paths = [write_text(out / "fig1.csv", buffer.getvalue())]

    fig = Figure(figsize=(13, 3.8), layout="constrained")
    axes = fig.subplots(1, len(METHODS) + 1)
    panels = [
        *((m.upper(), firsts[m]) for m in METHODS),
        (
            "optimum",
            {"path": best.tolist(), "cells": best_cells, "turns": best_turns, "feasible": True},
        ),
    ]
    for ax, (label, rec) in zip(axes, panels, strict=True):
        ax.imshow(grid.T, origin="lower", cmap="Greys", vmin=0, vmax=1.4)
        p = np.asarray(rec["path"])
        ax.plot(p[:, 0], p[:, 1], "-o", ms=2.5, lw=1.5, color="#c0392b")
        flag = "" if rec["feasible"] else ", crosses obstacles"
        ax.set_title(f"{label}: {rec['cells']} cells, {rec['turns']} turns{flag}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(
        f"Fig. 1: 20 x 20 grid (density {DENSITY}, seed {GRID_SEED}), run 0 of each "
        f"method; means over {settings.runs} runs in fig1.csv"
    )
    path = out / "fig1.png"
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=120, format="png")
    return [*paths, path]


register(
    Experiment(
        name="fig1",
        description="Fig. 1: PSO, GA, ACO on a 20 x 20 grid beside the true shortest path",
        runs=runs,
        execute=execute,
        summarize=summarize,
        default_runs=10,
        default_iters=50,
    )
)
