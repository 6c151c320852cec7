"""Fig. 1 (Sec. 2.1.1): PSO, GA and ACO shortest paths on a 20 x 20 obstacle grid.

The grid and its walks: :mod:`vastpath.experiments.grid_world`; the ant colony:
:mod:`vastpath.experiments.grid_aco`; the reference, the grid's true optimum (fewest cells,
then fewest turns): :mod:`vastpath.experiments.grid_path`.

``iters`` (50 in the paper) sets the iterations of all three methods. PSO (20 particles,
w 0.5, c1 = c2 = 1) and GA (20 individuals, crossover 0.7, mutation 0.05) from
``vastpath.optim``, over ``WAYPOINTS`` free waypoints in [0, 19]^2: rounded to cells and
joined start -> waypoints -> target by straight 8-connected lines; cost = cells + ``PENALTY`` x
obstacle cells stepped on. The paper's r1 = r2 = 0.3 are fixed numbers; ``vastpath.optim``'s
PSO draws them uniformly each step (standard PSO).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import write_text
from vastpath.experiments import report
from vastpath.experiments.experiment import register, repeated
from vastpath.experiments.grid_aco import run_aco
from vastpath.experiments.grid_path import optimal_path
from vastpath.experiments.grid_world import (
    DENSITY,
    GRID_SEED,
    SIZE,
    START,
    TARGET,
    distinct_steps,
    obstacle_grid,
    path_metrics,
    walk_record,
)
from vastpath.experiments.paper_values import FIG1, FIG1_GA, FIG1_POPULATION, FIG1_PSO
from vastpath.runs.campaign import Campaign, Record, Settings

WAYPOINTS = 8
"""Enough corners for the optimal path of the grid (8 turns)."""
PENALTY = 50.0
METHODS = ("pso", "ga", "aco")
CSV_COLUMNS = ("method", "cells", "turns", "feasible_runs", "runs", "paper_cells",
               "paper_turns", "optimum_cells", "optimum_turns")  # fmt: skip


@dataclass(frozen=True)
class GridRun:
    method: str
    index: int


def decode_waypoints(x: np.ndarray) -> np.ndarray:
    """Walks ``(n, L, 2)`` of decision vectors ``(n, 2 WAYPOINTS)``: straight 8-connected lines
    start -> rounded waypoints -> target, each segment sampled at ``SIZE`` points (a cell
    repeats where a segment is shorter; repeats are not steps)."""
    n = len(x)
    pts = np.concatenate(
        [
            np.tile(START, (n, 1, 1)),
            np.rint(x.reshape(n, WAYPOINTS, 2)),
            np.tile(TARGET, (n, 1, 1)),
        ],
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


def run_box_optimiser(
    method: str, grid: np.ndarray, iterations: int, rng: np.random.SeedSequence
) -> Record:
    """PSO or GA over the waypoints; the record of the best walk."""
    from vastpath.optim import minimize

    def cost(x: np.ndarray) -> np.ndarray:
        cells, blocked = walk_cost(decode_waypoints(x), grid)
        return cells + PENALTY * blocked

    options = FIG1_PSO if method == "pso" else FIG1_GA
    lower, upper = np.zeros(2 * WAYPOINTS), np.full(2 * WAYPOINTS, SIZE - 1.0)
    res = minimize(cost, method, bounds=(lower, upper), pop_size=FIG1_POPULATION,
                   max_iter=iterations, rng=rng, **options)  # fmt: skip
    walk = distinct_steps(decode_waypoints(res.x[None])[0])
    return walk_record(walk, grid, res.history)


runs = functools.partial(repeated, GridRun, METHODS)
"""``runs(settings)``: ``settings.runs`` runs of every method."""


def execute(spec: GridRun, settings: Settings, seed: np.random.SeedSequence) -> Record:
    grid = obstacle_grid()
    if spec.method == "aco":
        return run_aco(grid, settings.iters, seed)
    return run_box_optimiser(spec.method, grid, settings.iters, seed)


def summary_rows(results: Sequence[tuple[GridRun, Record]], optimum: tuple[int, int]) -> list:
    """Per method: mean cells and turns of the feasible runs beside the paper's and the
    optimum's (empty means where no run is feasible)."""
    groups = report.grouped(results, lambda spec: spec.method)
    rows = []
    for method in METHODS:
        recs = groups[method]
        ok = [r for r in recs if r["feasible"]]
        means = [repr(float(np.mean(report.column(ok, c)))) if ok else "" for c in
                 ("cells", "turns")]  # fmt: skip
        values = (method, *means, len(ok), len(recs), *FIG1[method], *optimum)
        rows.append(dict(zip(CSV_COLUMNS, values, strict=True)))
    return rows


def summarize(
    settings: Settings, results: Sequence[tuple[GridRun, Record]], out: Path
) -> list[Path]:
    """Write ``fig1.csv`` (means over runs beside the paper and the optimum) and ``fig1.png``
    (run 0 of each method and the optimal path on the grid)."""
    from vastpath.viz.experiments import plot_grid_paths

    grid = obstacle_grid()
    best = optimal_path(grid)
    best_cells, best_turns = path_metrics(best)
    rows = summary_rows(results, (best_cells, best_turns))
    firsts = {spec.method: r for spec, r in results if spec.index == 0}
    optimum = {"path": best.tolist(), "cells": best_cells, "turns": best_turns, "feasible": True}
    panels = [*((m.upper(), firsts[m]) for m in METHODS), ("optimum", optimum)]
    title = (
        f"Fig. 1: 20 x 20 grid (density {DENSITY}, seed {GRID_SEED}), run 0 of each "
        f"method; means over {settings.runs} runs in fig1.csv"
    )
    return [
        write_text(out / "fig1.csv", report.csv_text(rows)),
        plot_grid_paths(grid, panels, title, out / "fig1.png"),
    ]


DESCRIPTION = "Fig. 1: PSO, GA, ACO on a 20 x 20 grid beside the true shortest path"
register(Campaign("fig1", DESCRIPTION, runs, execute, summarize, 10, 50))
