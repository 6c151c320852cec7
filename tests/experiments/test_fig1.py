"""Fig. 1 grid comparison: path metrics by hand, the optimum against BFS, decoding, the run."""

from __future__ import annotations

import csv

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from vastpath.experiments import EXPERIMENTS, fig1, run_experiment
from vastpath.experiments.executors import SerialExecutor


def test_path_metrics_by_hand():
    assert fig1.path_metrics(np.array([(0, 0), (1, 1), (2, 2), (2, 3), (2, 4), (3, 4)])) == (6, 2)


def test_optimum_on_an_empty_grid_is_the_diagonal():
    best = fig1.optimal_path(np.zeros((fig1.SIZE, fig1.SIZE), bool))
    assert fig1.path_metrics(best) == (fig1.SIZE, 0)


def test_optimum_has_the_bfs_cell_count_and_is_a_valid_walk():
    grid = fig1.obstacle_grid()
    nb = fig1.neighbours(grid)
    rows = np.repeat(np.arange(nb.shape[0]), 8)
    ok = nb.ravel() >= 0
    graph = csr_matrix((np.ones(ok.sum()), (rows[ok], nb.ravel()[ok])), shape=(400, 400))
    hops = shortest_path(graph, unweighted=True, indices=0)[399]
    best = fig1.optimal_path(grid)
    assert len(best) == hops + 1
    assert not grid[best[:, 0], best[:, 1]].any()
    assert np.all(np.max(np.abs(np.diff(best, axis=0)), axis=1) == 1)
    assert tuple(best[0]) == fig1.START and tuple(best[-1]) == fig1.GOAL


def test_waypoints_on_the_diagonal_decode_to_the_straight_walk():
    x = np.repeat(np.linspace(3, 15, fig1.WAYPOINTS), 2)[None, :]
    walk = fig1.distinct_steps(fig1.decode_waypoints(x)[0])
    assert fig1.path_metrics(walk) == (fig1.SIZE, 0)
    cells, blocked = fig1.walk_cost(fig1.decode_waypoints(x), np.eye(fig1.SIZE, dtype=bool))
    assert cells[0] == fig1.SIZE and blocked[0] == fig1.SIZE


def test_grid_aco_reaches_the_goal_on_free_cells():
    rec = fig1.run_aco(fig1.obstacle_grid(), 10, np.random.SeedSequence(0))
    assert rec["feasible"] and rec["cells"] >= len(fig1.optimal_path(fig1.obstacle_grid()))
    assert np.all(np.diff(rec["history"]) <= 0)


def test_fig1_experiment_writes_the_comparison(tmp_path):
    exp = EXPERIMENTS.get("fig1")
    csv_path, png = run_experiment(
        exp, exp.settings(runs=1, iters=3), tmp_path, SerialExecutor(), progress=False
    )
    rows = list(csv.DictReader(csv_path.open()))
    assert [r["method"] for r in rows] == ["pso", "ga", "aco"]
    assert {(r["paper_cells"], r["paper_turns"]) for r in rows} == {
        ("38", "16"),
        ("42", "18"),
        ("36", "7"),
    }
    assert png.read_bytes()[:4] == b"\x89PNG"
