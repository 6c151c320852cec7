"""Update rules of the comparison optimisers (SSA, GWO, IGWO, PSO, GA) by hand."""

import numpy as np
import pytest

from vastpath.optim.optimisers.ga import polynomial_mutation, sbx, tournament
from vastpath.optim.optimisers.gwo import hunt, three_best
from vastpath.optim.optimisers.igwo import dlh, halfway_repair, neighbourhood, pick_neighbours
from vastpath.optim.optimisers.pso import velocity
from vastpath.optim.optimisers.ssa import follow, produce_alarm, produce_safe, starve, watch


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


def reference_ssa(func, lower, upper, n, t_max, rng, sd=20):
    """``SSA.m`` of Xue and Shen (PD = 20 %, ST = 0.8, SD = 20 vigilant sparrows; the copy
    read is in repository reinshift/ADOS, ``SSA.m``), one sparrow at a time, 0-based; ``sd`` a
    count, or a share if a float. Draws, per iteration, in the vectorised loop's order:

    - ``r2 = rand(1)``: one ``rng.random()``.
    - producers: ``r1 = rand(1)`` per producer is ``1 - u`` with ``u`` entry ``i`` of
      ``rng.random(n_prod)`` (numpy's [0, 1) turned into MATLAB's (0, 1)); alarm:
      ``randn(1)`` per producer is entry ``i`` of ``rng.standard_normal(n_prod)``.
    - scroungers: ``SSA.m`` draws ``A = floor(rand(1, dim) * 2) * 2 - 1`` for every scrounger
      (the hungry ones never use it) and ``randn(1)`` for the hungry; here one block
      ``rng.random((n_fed, d))`` gives the fed scroungers' ``A`` (row by rank), then
      ``rng.standard_normal(n_hungry)`` the hungry ones' ``randn``.
    - vigilant: ``c = randperm(pop)`` is ``rng.permutation(n)``; ``SSA.m`` draws
      ``randn(1, dim)`` for an edge sparrow and ``rand(1)`` for a centre one; here blocks
      ``rng.standard_normal((SD, d))`` and ``rng.random(SD)``, row/entry ``m`` for the ``m``-th
      vigilant sparrow, whichever branch it takes.

    The dot product ``|pX - bestXX| (A' (A A')^-1)`` is summed as numpy sums a row. The
    history is the best value ever evaluated, as ``minimize`` reports it: a vigilant sparrow's
    first move of an iteration is evaluated, then overwritten (as in SSA.m), and can be the
    best point seen."""
    d = lower.size
    p_num = round(0.2 * n)
    n_watch = min(sd, n) if isinstance(sd, int) else int(np.floor(sd * n + 0.5))
    seen = [np.inf, None]

    def f(point):
        value = func(point[None])[0]
        if value < seen[0]:
            seen[:] = value, point.copy()
        return value

    def bounds(s):
        s = np.where(s < lower, lower, s)
        return np.where(s > upper, upper, s)

    x = lower + rng.random((n, d)) * (upper - lower)
    fit = np.array([f(row) for row in x])
    p_fit, p_x = fit.copy(), x.copy()
    f_min, best_x = fit.min(), x[fit.argmin()].copy()
    history = []
    for _ in range(t_max):
        sort_index = np.argsort(p_fit, kind="stable")
        b_worst = int(np.argmax(p_fit))
        f_max, worse = p_fit[b_worst], x[b_worst].copy()
        r2 = rng.random()
        if r2 < 0.8:
            r1 = 1.0 - rng.random(p_num)
            for i in range(p_num):
                j = sort_index[i]
                x[j] = p_x[j] * np.exp(-(i + 1) / (r1[i] * t_max))
                x[j] = bounds(x[j])
                fit[j] = f(x[j])
        else:
            q = rng.standard_normal(p_num)
            for i in range(p_num):
                j = sort_index[i]
                x[j] = p_x[j] + q[i] * np.ones(d)
                x[j] = bounds(x[j])
                fit[j] = f(x[j])
        best_xx = x[int(np.argmin(fit))].copy()
        n_fed = sum(1 for i in range(p_num, n) if not i + 1 > n / 2)
        a_draws = rng.random((n_fed, d))
        q = rng.standard_normal(n - p_num - n_fed)
        for i in range(p_num, n):
            j = sort_index[i]
            if i + 1 > n / 2:
                x[j] = q[i - p_num - n_fed] * np.exp((worse - p_x[j]) / (i + 1) ** 2)
            else:
                a = np.floor(a_draws[i - p_num] * 2) * 2 - 1
                pinv = a * (1.0 / (a @ a))  # A' (A A')^-1
                x[j] = best_xx + np.sum(np.abs(p_x[j] - best_xx) * pinv) * np.ones(d)
            x[j] = bounds(x[j])
            fit[j] = f(x[j])
        c = rng.permutation(n)
        b = sort_index[c[:n_watch]]
        beta, k = rng.standard_normal((n_watch, d)), rng.random(n_watch)
        for m in range(len(b)):
            j = sort_index[b[m]]
            if p_fit[j] > f_min:
                x[j] = best_x + beta[m] * np.abs(p_x[j] - best_x)
            else:
                x[j] = p_x[j] + (2 * k[m] - 1) * np.abs(p_x[j] - worse) / (p_fit[j] - f_max + 1e-50)
            x[j] = bounds(x[j])
            fit[j] = f(x[j])
        for i in range(n):
            if fit[i] < p_fit[i]:
                p_fit[i], p_x[i] = fit[i], x[i].copy()
            if p_fit[i] < f_min:
                f_min, best_x = p_fit[i], p_x[i].copy()
        assert seen[0] <= f_min
        history.append(seen[0])
    return seen[1], np.array(history)


@pytest.mark.parametrize(("seed", "n", "sd"), [(0, 30, 20), (1, 30, 20), (2, 24, 20), (3, 30, 0.1)])
def test_vectorised_ssa_is_bit_identical_to_ssa_m(seed, n, sd):
    from vastpath.optim import Problem, minimize
    from vastpath.optim.functions import rosenbrock

    lower, upper = np.full(5, -5.0), np.full(5, 10.0)
    best_x, history = reference_ssa(
        rosenbrock, lower, upper, n, 30, np.random.default_rng(seed), sd=sd
    )
    res = minimize(Problem(rosenbrock, lower, upper), "ssa", pop_size=n, max_iter=30, rng=seed,
                   sd=sd)  # fmt: skip
    np.testing.assert_array_equal(res.history, history)
    np.testing.assert_array_equal(res.x, best_x)


def test_ssa_vigilant_count_and_share():
    from vastpath.errors import InputError
    from vastpath.optim import OPTIMISERS, Problem, minimize
    from vastpath.optim.functions import sphere
    from vastpath.optim.optimisers.ssa import vigilant_count

    assert OPTIMISERS.get("ssa").options["sd"] == 20
    assert [vigilant_count(20, 30), vigilant_count(20, 12), vigilant_count(0.1, 30)] == [20, 12, 3]
    problem = Problem(sphere, np.full(3, -1.0), np.ones(3))
    assert minimize(problem, "ssa", max_iter=4, rng=0).nfev == 30 + 4 * 50
    assert minimize(problem, "ssa", max_iter=4, rng=0, sd=0.1).nfev == 30 + 4 * 33
    for bad in (0, 1.5, True, "20"):
        with pytest.raises(InputError):
            minimize(problem, "ssa", max_iter=2, sd=bad)
