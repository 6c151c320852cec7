"""Update rules of the comparison algorithms (SSA, GWO, IGWO, PSO, GA) by hand."""

import numpy as np
import pytest

from vastpath.optim.algorithms.ga import polynomial_mutation, sbx, tournament
from vastpath.optim.algorithms.gwo import hunt, three_best
from vastpath.optim.algorithms.igwo import dlh, halfway_repair, neighbourhood, pick_neighbours
from vastpath.optim.algorithms.pso import velocity
from vastpath.optim.algorithms.ssa import follow, produce_alarm, produce_safe, starve, watch


def test_ssa_producers():
    out = produce_safe(np.array([[2.0, 4.0]]), np.array([1]), np.array([0.5]), 2)
    np.testing.assert_allclose(out, [[2 / np.e, 4 / np.e]])
    np.testing.assert_allclose(
        produce_alarm(np.array([[1.0, 2.0]]), np.array([-0.5])), [[0.5, 1.5]]
    )


def test_ssa_scroungers():
    out = starve(np.array([[1.0, -1.0]]), np.array([1.0, 1.0]), np.array([2]), np.array([2.0]))
    np.testing.assert_allclose(out, [[2.0, 2.0 * np.exp(0.5)]])
    # shift = (|1 - 0| * 1 + |3 - 1| * -1) / 2 = -0.5 on every coordinate
    out = follow(np.array([[1.0, 3.0]]), np.array([0.0, 1.0]), np.array([[1.0, -1.0]]))
    np.testing.assert_allclose(out, [[-0.5, 0.5]])


def test_ssa_vigilance():
    x = np.array([[1.0, 2.0], [3.0, 3.0]])
    out = watch(x, np.array([5.0, 1.0]), np.array([0.0, 0.0]), 1.0, np.array([4.0, 5.0]), 9.0,
                np.full((2, 2), 0.5), np.array([0.0, 0.8]))  # fmt: skip
    # edge sparrow (5 > 1): 0 + 0.5 |x|; centre sparrow: x + 0.8 |x - worst| / (1 - 9)
    np.testing.assert_allclose(out, [[0.5, 1.0], [3.0 - 0.1, 3.0 - 0.2]])


def test_gwo_hunt():
    leaders = np.array([[1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])
    x = np.zeros((1, 2))
    # A = 2 a r1 - a = 0: each leader proposes itself
    np.testing.assert_allclose(
        hunt(x, leaders, 1.0, np.full((3, 1, 2), 0.5), np.ones((3, 1, 2))), [[2.0, 2.0]]
    )
    # a = 2, r1 = 1: A = 2; r2 = 0.5: C = 1, D = |L|, proposal L - 2 L = -L
    np.testing.assert_allclose(
        hunt(x, leaders, 2.0, np.ones((3, 1, 2)), np.full((3, 1, 2), 0.5)), [[-2.0, -2.0]]
    )


def test_three_best_is_stable():
    pos, f = three_best(np.arange(5.0)[:, None], np.array([3.0, 1.0, 2.0, 1.0, 0.0]))
    np.testing.assert_array_equal(pos.ravel(), [4.0, 1.0, 3.0])
    np.testing.assert_array_equal(f, [0.0, 1.0, 1.0])


def test_igwo_halfway_repair():
    out = halfway_repair(np.array([[-3.0, 0.5, 4.0]]), np.array([[-1.0, 0.0, 1.0]]), -2.0, 2.0)
    np.testing.assert_allclose(out, [[-1.5, 0.5, 1.5]])


def test_igwo_neighbourhood_eq10_11():
    x = np.array([[0.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    x_gwo = np.array([[1.5, 0.0], [1.0, 0.5], [0.0, 0.0]])  # radii 1.5, 0.5, 3
    expected = [[True, True, False], [False, True, False], [True, True, True]]
    np.testing.assert_array_equal(neighbourhood(x, x_gwo), expected)


def test_igwo_pick_neighbours_and_dlh_eq12():
    mask = np.array([[False, True, True], [False, True, False], [True, True, True]])
    u = np.array([[0.0, 0.99], [0.7, 0.2], [0.34, 0.67]])
    picked = pick_neighbours(mask, u)
    np.testing.assert_array_equal(picked, [[1, 2], [1, 1], [1, 2]])
    x = np.array([[0.0, 10.0], [1.0, 20.0], [2.0, 30.0]])
    out = dlh(x, picked, np.array([2, 0, 1]), np.full((3, 2), 0.5))
    # row 0: 0 + 0.5 (x[1, 0] - x[2, 0]), 10 + 0.5 (x[2, 1] - x[2, 1])
    np.testing.assert_allclose(out, [[-0.5, 10.0], [1.5, 25.0], [2.0, 35.0]])


def test_pick_neighbours_is_uniform_over_the_neighbourhood():
    mask = np.array([[True, False, True, True]])
    u = np.random.default_rng(0).random((1, 30_000))
    counts = np.bincount(pick_neighbours(mask, u).ravel(), minlength=4)
    assert counts[1] == 0
    np.testing.assert_allclose(counts[[0, 2, 3]] / 30_000, 1 / 3, atol=0.01)


def test_pso_velocity():
    out = velocity(np.array([[1.0]]), np.array([[0.0]]), np.array([[2.0]]), np.array([4.0]),
                   0.5, 2.0, 1.0, np.array([[0.25]]), np.array([[0.5]]))  # fmt: skip
    np.testing.assert_allclose(out, [[0.5 + 2 * 0.25 * 2 + 1 * 0.5 * 4]])


def test_ga_tournament():
    f = np.array([5.0, 1.0, 3.0])
    np.testing.assert_array_equal(tournament(f, np.array([[0, 1], [2, 0], [2, 2]])), [1, 2, 2])


def test_ga_sbx():
    p1, p2 = np.array([[1.0]]), np.array([[3.0]])
    c1, c2 = sbx(p1, p2, np.array([[0.5]]), 2.0)  # beta = 1: children are the parents
    np.testing.assert_allclose([c1[0, 0], c2[0, 0]], [1.0, 3.0])
    c1, c2 = sbx(p1, p2, np.array([[0.25]]), 1.0)  # beta = 0.5^(1/2)
    half = np.sqrt(0.5) * (1.0 - 3.0) / 2
    np.testing.assert_allclose([c1[0, 0], c2[0, 0]], [2.0 + half, 2.0 - half])
    c1, c2 = sbx(p1, p2, np.array([[0.75]]), 1.0)  # beta = 2^(1/2)
    np.testing.assert_allclose(c1 + c2, p1 + p2)


@pytest.mark.parametrize(
    ("u", "delta"), [(0.5, 0.0), (0.25, np.sqrt(0.5) - 1), (0.75, 1 - np.sqrt(0.5))]
)
def test_ga_polynomial_mutation(u, delta):
    out = polynomial_mutation(np.array([[1.0]]), np.array([[u]]), 1.0, np.array([10.0]))
    np.testing.assert_allclose(out, [[1.0 + 10 * delta]], atol=1e-12)
