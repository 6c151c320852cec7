"""Fig. 1 grid comparison: path metrics by hand, the optimum and the ant colony against
scipy's csgraph shortest paths, decoding, the run."""

from __future__ import annotations

import csv

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import shortest_path

from vastpath.experiments import EXPERIMENTS, fig1, grid_aco, grid_path
from vastpath.experiments import grid_world as world
from vastpath.runs import run_campaign
from vastpath.runs.executors import SerialExecutor


def test_path_metrics_by_hand():
    assert world.path_metrics(np.array([(0, 0), (1, 1), (2, 2), (2, 3), (2, 4), (3, 4)])) == (6, 2)


def test_optimum_on_an_empty_grid_is_the_diagonal():
    best = grid_path.optimal_path(np.zeros((world.SIZE, world.SIZE), bool))
    assert world.path_metrics(best) == (world.SIZE, 0)


def grid_graph(grid: np.ndarray) -> csr_matrix:
    """The oracle's graph: free cells, unit edges to the 8 neighbours, built here apart from
    ``grid_world.neighbours``."""
    n = world.SIZE
    rows, cols = [], []
    for i, j in zip(*np.nonzero(~grid), strict=True):
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                a, b = i + di, j + dj
                if (di or dj) and 0 <= a < n and 0 <= b < n and not grid[a, b]:
                    rows.append(i * n + j)
                    cols.append(a * n + b)
    return csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n * n, n * n))


def oracle_hops(grid: np.ndarray) -> tuple[float, np.ndarray]:
    """Fewest steps start -> target and the predecessors, by scipy's csgraph."""
    n = world.SIZE
    dist, pred = shortest_path(grid_graph(grid), unweighted=True, indices=0,
                               return_predecessors=True)  # fmt: skip
    return dist[n * n - 1], pred


def assert_walk_in(graph: csr_matrix, walk: np.ndarray) -> None:
    """``walk`` runs start -> target along edges of ``graph``, no cell twice."""
    flat = walk[:, 0] * world.SIZE + walk[:, 1]
    assert tuple(walk[0]) == world.START and tuple(walk[-1]) == world.TARGET
    assert len(set(flat.tolist())) == len(flat)
    assert np.all(np.asarray(graph[flat[:-1], flat[1:]]).ravel() == 1)


def test_optimum_has_the_csgraph_cell_count_and_is_a_walk_of_its_graph():
    grid = world.obstacle_grid()
    hops, _ = oracle_hops(grid)
    best = grid_path.optimal_path(grid)
    assert len(best) == hops + 1
    assert_walk_in(grid_graph(grid), best)


def test_the_seeded_grids_optimum_is_23_cells_and_8_turns():
    # the value docs/results.md quotes for Fig. 1; fewest cells first, then fewest turns
    best = grid_path.optimal_path(world.obstacle_grid())
    assert world.path_metrics(best) == (23, 8)


def test_waypoints_on_the_diagonal_decode_to_the_straight_walk():
    x = np.repeat(np.linspace(3, 15, fig1.WAYPOINTS), 2)[None, :]
    walk = world.distinct_steps(fig1.decode_waypoints(x)[0])
    assert world.path_metrics(walk) == (world.SIZE, 0)
    cells, blocked = fig1.walk_cost(fig1.decode_waypoints(x), np.eye(world.SIZE, dtype=bool))
    assert cells[0] == world.SIZE and blocked[0] == world.SIZE


def test_grid_aco_walks_the_graph_and_reports_its_walk():
    grid = world.obstacle_grid()
    rec = grid_aco.run_aco(grid, 10, np.random.SeedSequence(0))
    walk = np.asarray(rec["path"])
    assert_walk_in(grid_graph(grid), walk)
    assert (rec["cells"], rec["turns"]) == world.path_metrics(walk) and rec["feasible"]
    assert rec["history"][-1] == len(walk) and np.all(np.diff(rec["history"]) <= 0)
    assert len(walk) >= oracle_hops(grid)[0] + 1


def test_grid_aco_on_a_one_way_corridor_walks_the_csgraph_path():
    """Free cells only along a staircase (right and diagonal, diagonals, then down and
    diagonal steps) in which no two cells but neighbours on it touch: the one simple walk."""
    steps = [(0, 1), (1, 1)] * 5 + [(1, 1)] * 4 + [(1, 0), (1, 1)] * 5
    cells = np.cumsum([world.START, *steps], axis=0)
    assert tuple(cells[-1]) == world.TARGET
    grid = np.ones((world.SIZE, world.SIZE), dtype=bool)
    grid[cells[:, 0], cells[:, 1]] = False
    hops, pred = oracle_hops(grid)
    node, path = world.SIZE**2 - 1, []
    while node >= 0:
        path.append(node)
        node = pred[node]
    oracle = np.array(divmod(np.array(path[::-1]), world.SIZE)).T
    np.testing.assert_array_equal(oracle, cells)
    assert hops == len(steps)
    rec = grid_aco.run_aco(grid, 3, np.random.SeedSequence(1))
    np.testing.assert_array_equal(rec["path"], oracle)
    np.testing.assert_array_equal(grid_path.optimal_path(grid), oracle)
    # 9 turns in each alternating run of 10 steps, none into the diagonals, one out of them
    assert (rec["cells"], rec["turns"]) == (25, 9 + 0 + 1 + 9)


def test_fig1_experiment_writes_the_comparison(tmp_path):
    exp = EXPERIMENTS.get("fig1")
    csv_path, png = run_campaign(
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
