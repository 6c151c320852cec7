"""GWO and IGWO leaders: the vectorised one-wolf-at-a-time update against a loop, and both
optimisers against per-wolf ports of the reference codes on the same random draws.

References: ``GWO.m`` of Mirjalili et al. (source codes version 1.0; the copy read is in
repository AFei19911012/MatlabSamples, ``OptimizationAlgorithm/GWO/GWO.m``) and ``I-GWO.m`` of
Nadimi-Shahraki, Taghian and Mirjalili (version 1.0; the copy read is in repository
arthuranthony2000/earthquake-location-algorithms-initial-version,
``synthetic_data/GWO/IGWO.m``, main loop unchanged).
"""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.distance import cdist

from vastpath.errors import InputError
from vastpath.optim import Problem, minimize
from vastpath.optim.functions import rosenbrock, sphere
from vastpath.optim.optimisers.gwo import sequential_leaders


def gwo_m_leaders(x, f, pos, score):
    """The ``Update Alpha, Beta, and Delta`` block of GWO.m / I-GWO.m, wolf by wolf."""
    pos, score = pos.copy(), list(score)
    for i in range(len(f)):
        fitness = f[i]
        if fitness < score[0]:
            score[0], pos[0] = fitness, x[i].copy()
        if fitness > score[0] and fitness < score[1]:
            score[1], pos[1] = fitness, x[i].copy()
        if fitness > score[0] and fitness > score[1] and fitness < score[2]:
            score[2], pos[2] = fitness, x[i].copy()
    return pos, np.array(score)


values = st.lists(st.sampled_from([0.0, 1.0, 2.0, 3.0, 5.0, np.inf]), min_size=1, max_size=12)


@given(values, st.lists(st.sampled_from([0.5, 1.0, 2.5, 4.0, np.inf]), min_size=3, max_size=3))
def test_sequential_leaders_equal_the_loop(f, start):
    """Small integer values make ties and inf common; start leaders from a previous pass
    (sorted, as a pass leaves them: alpha < beta < delta unless unfilled)."""
    f = np.array(f)
    x = np.arange(f.size, dtype=float)[:, None] + 10.0
    start_f = np.sort(np.array(start))
    start_pos = -np.arange(1.0, 4.0)[:, None]
    expected = gwo_m_leaders(x, f, start_pos, start_f)
    got = sequential_leaders(x, f, start_pos, start_f)
    np.testing.assert_array_equal(got[1], expected[1])
    np.testing.assert_array_equal(got[0], expected[0])


def test_alpha_is_not_demoted():
    """Values falling wolf by wolf: each becomes alpha, beta and delta stay unfilled (origin)."""
    x = np.array([[1.0], [2.0], [3.0]])
    pos, f = sequential_leaders(x, np.array([3.0, 2.0, 1.0]), np.zeros((3, 1)), np.full(3, np.inf))
    np.testing.assert_array_equal(f, [1.0, np.inf, np.inf])
    np.testing.assert_array_equal(pos, [[3.0], [0.0], [0.0]])


def reference_gwo(func, lower, upper, n, t_max, rng):
    """GWO.m, wolf by wolf and dimension by dimension. Draws: GWO.m takes ``r1, r2`` for alpha,
    then for beta, then for delta, per wolf ``i`` and dimension ``j``; here they are entries
    ``[0, k, i, j]`` (r1) and ``[1, k, i, j]`` (r2), k = alpha, beta, delta, of one block
    ``rng.random((2, 3, n, d))`` per iteration, as the vectorised loop draws them. The
    initial positions are ``rng.random((n, d))`` row by row. GWO.m's pass ``l`` (evaluate,
    update leaders, move with ``a(l)``) is run for ``l = 0 .. t_max - 1``, then the last move is
    evaluated too, which GWO.m leaves out. Returns the best value after each evaluation pass
    from the second on (the implementation's history)."""
    d = lower.size
    positions = lower + rng.random((n, d)) * (upper - lower)
    alpha, beta, delta = np.zeros(d), np.zeros(d), np.zeros(d)
    scores = [np.inf, np.inf, np.inf]
    history = []

    def evaluate_and_lead():
        nonlocal alpha, beta, delta
        for i in range(n):
            positions[i] = np.where(positions[i] > upper, upper, positions[i])
            positions[i] = np.where(positions[i] < lower, lower, positions[i])
            fitness = func(positions[i][None])[0]
            if fitness < scores[0]:
                scores[0], alpha = fitness, positions[i].copy()
            if fitness > scores[0] and fitness < scores[1]:
                scores[1], beta = fitness, positions[i].copy()
            if fitness > scores[0] and fitness > scores[1] and fitness < scores[2]:
                scores[2], delta = fitness, positions[i].copy()

    for l_pass in range(t_max):
        evaluate_and_lead()
        if l_pass:
            history.append(scores[0])
        a = 2 - l_pass * (2 / t_max)
        r = rng.random((2, 3, n, d))
        for i in range(n):
            for j in range(d):
                xs = []
                for k, lead in enumerate((alpha, beta, delta)):
                    big_a = 2 * a * r[0, k, i, j] - a
                    big_c = 2 * r[1, k, i, j]
                    xs.append(lead[j] - big_a * abs(big_c * lead[j] - positions[i, j]))
                positions[i, j] = (xs[0] + xs[1] + xs[2]) / 3
    evaluate_and_lead()
    history.append(scores[0])
    return alpha, np.array(history)


@pytest.mark.parametrize("func", [sphere, rosenbrock])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gwo_is_bit_identical_to_gwo_m(func, seed):
    lower, upper = np.full(4, -5.0), np.full(4, 10.0)
    alpha, history = reference_gwo(func, lower, upper, 12, 30, np.random.default_rng(seed))
    res = minimize(Problem(func, lower, upper), "gwo", pop_size=12, max_iter=30, rng=seed)
    np.testing.assert_array_equal(res.history, history)
    np.testing.assert_array_equal(res.x, alpha)


def bound_constraint(vi, pop, lower, upper):
    """``boundConstraint`` of I-GWO.m: a coordinate out of the box goes halfway between the
    previous position and the bound (lower first, then upper)."""
    vi = vi.copy()
    low = vi < lower
    vi[low] = (pop[low] + lower[low]) / 2
    high = vi > upper
    vi[high] = (pop[high] + upper[high]) / 2
    return vi


def reference_igwo(func, lower, upper, n, t_max, rng):
    """I-GWO.m, wolf by wolf. Draws per iteration, in the vectorised loop's order:
    ``rng.random((2, 3, n, d))`` for the GWO candidates (as in ``reference_gwo``); then
    ``rng.random((n, d))``, whose entry ``[t, d]`` ``u`` stands for
    ``randi(size(Idx, 2), 1, dim)``: neighbour number ``floor(u |Idx|)`` (0-based) of the
    neighbours ``Idx`` in index order; then ``rng.permutation(n)`` for ``randperm(N, N)``; then
    ``rng.random((n, d))`` for the ``rand`` of Eq. 12, entry ``[t, d]``. I-GWO.m draws the
    permutation first and then, per wolf, the neighbour numbers and the ``rand`` values; the
    blocks hold the same numbers per wolf and dimension. Distances use scipy's cdist, as the
    implementation (``pdist2``/``pdist`` in I-GWO.m)."""
    d = lower.size
    positions = lower + rng.random((n, d)) * (upper - lower)
    fit = np.array([func(p[None])[0] for p in positions])
    lead = np.zeros((3, d))
    scores = np.full(3, np.inf)
    history, seen = [], [fit.min()]
    for it in range(t_max):
        lead, scores = gwo_m_leaders(positions, fit, lead, scores)
        a = 2 - it * (2 / t_max)
        r = rng.random((2, 3, n, d))
        x_gwo = np.empty((n, d))
        fit_gwo = np.empty(n)
        for i in range(n):
            for j in range(d):
                xs = []
                for k in range(3):
                    big_a = 2 * a * r[0, k, i, j] - a
                    big_c = 2 * r[1, k, i, j]
                    xs.append(lead[k, j] - big_a * abs(big_c * lead[k, j] - positions[i, j]))
                x_gwo[i, j] = (xs[0] + xs[1] + xs[2]) / 3
            x_gwo[i] = bound_constraint(x_gwo[i], positions[i], lower, upper)
            fit_gwo[i] = func(x_gwo[i][None])[0]
        radius = np.sqrt(np.sum((positions - x_gwo) ** 2, axis=1))
        dist = cdist(positions, positions)
        u = rng.random((n, d))
        r1 = rng.permutation(n)
        rand = rng.random((n, d))
        x_dlh = np.empty((n, d))
        fit_dlh = np.empty(n)
        for t in range(n):
            idx = np.flatnonzero(dist[t] <= radius[t])
            for j in range(d):
                nb = idx[int(u[t, j] * idx.size)]
                x_dlh[t, j] = positions[t, j] + rand[t, j] * (
                    positions[nb, j] - positions[r1[t], j]
                )
            x_dlh[t] = bound_constraint(x_dlh[t], positions[t], lower, upper)
            fit_dlh[t] = func(x_dlh[t][None])[0]
        for i in range(n):
            cand, cand_f = (
                (x_gwo[i], fit_gwo[i]) if fit_gwo[i] < fit_dlh[i] else (x_dlh[i], fit_dlh[i])
            )
            if not fit[i] <= cand_f:
                positions[i], fit[i] = cand, cand_f
        seen.append(min(fit_gwo.min(), fit_dlh.min(), seen[-1]))
        history.append(seen[-1])
    return np.array(history)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_igwo_is_bit_identical_to_i_gwo_m(seed):
    """The history is the best value evaluated so far, as ``minimize`` reports it (I-GWO.m's
    curve reports alpha, which lags one iteration behind)."""
    lower, upper = np.full(4, -5.0), np.full(4, 10.0)
    history = reference_igwo(rosenbrock, lower, upper, 10, 25, np.random.default_rng(seed))
    res = minimize(Problem(rosenbrock, lower, upper), "igwo", pop_size=10, max_iter=25, rng=seed)
    np.testing.assert_array_equal(res.history, history)


@pytest.mark.parametrize("method", ["gwo", "igwo"])
def test_leader_rules_differ_and_bad_rule_is_an_input_error(method):
    problem = Problem(sphere, np.full(5, -10.0), np.full(5, 10.0))
    ref = minimize(problem, method, max_iter=50, rng=3)
    top3 = minimize(problem, method, max_iter=50, rng=3, leaders="top3")
    assert not np.array_equal(ref.history, top3.history)
    with pytest.raises(InputError):
        minimize(problem, method, max_iter=2, leaders="best")
