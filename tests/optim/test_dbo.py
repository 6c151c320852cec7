"""DBO update rules (Eq. 4-10) by hand, and the vectorised loop against a per-beetle port of
the reference code, ``DBO.m`` of Xue and Shen (repository Lancephil/Dung-Beetle-Optimizer,
file ``DBO.m``), that consumes the same random draws."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vastpath.errors import InputError
from vastpath.optim import Problem, minimize
from vastpath.optim.batch import keep_personal_bests
from vastpath.optim.functions import rosenbrock, sphere
from vastpath.optim.optimisers.dbo_rules import (
    area_bound,
    breed,
    clip_to_box,
    dance,
    dance_slope,
    forage,
    group_sizes,
    initial_roles,
    move_by_areas,
    move_rollers,
    roll,
    spans_of,
    steal,
    storage,
)


def test_group_sizes_of_the_reference():
    assert group_sizes(30) == (6, 6, 7, 11)
    assert group_sizes(4) == (1, 1, 1, 1)
    np.testing.assert_array_equal(initial_roles(4), [0, 1, 2, 3])


@given(st.integers(4, 500))
def test_group_sizes_cover_the_population(n):
    sizes = group_sizes(n)
    assert sum(sizes) == n and min(sizes) >= 1


def test_roll_eq4():
    # x = (1, 2), x_prev = (4, -2), worst = (3, 0), k = 0.1, b = 0.3, sign -1:
    # 1 + 0.3*2 - 0.1*4, 2 + 0.3*2 + 0.1*2
    assert roll(1.0, 4.0, 3.0, 0.3, -0.1) == pytest.approx(1.2)
    assert roll(2.0, -2.0, 0.0, 0.3, -0.1) == pytest.approx(2.8)


def test_dance_eq5():
    # |x - prev| = 1 for x = 1, prev = 0
    slopes = dance_slope(np.array([45, 90, 135, 180]))
    np.testing.assert_allclose(slopes, [1.0, 0.0, -1.0, 0.0], atol=1e-12)
    assert [dance(1.0, 0.0, m) for m in slopes] == pytest.approx([2.0, 1.0, 0.0, 1.0])


def test_area_bounds_eq6_eq8_clip_to_box_and_stay_unordered():
    # R = 0.5: Lb = centre * 0.5, Ub = centre * 1.5, each clipped to [-10, 100]
    lows = [area_bound(c, 0.5, -10.0, 100.0) for c in (2.0, -2.0, 90.0)]
    highs = [area_bound(c, 1.5, -10.0, 100.0) for c in (2.0, -2.0, 90.0)]
    assert lows == pytest.approx([1.0, -1.0, 45.0])
    assert highs == pytest.approx([3.0, -3.0, 100.0])  # -1 > -3: unordered


def test_clip_to_box_is_fmin_of_fmax_and_sends_nan_to_the_lower_bound():
    for v in (-3.0, 0.5, 7.0, np.inf, -np.inf, np.nan):
        assert clip_to_box(v, -1.0, 2.0) == np.fmin(np.fmax(v, -1.0), 2.0)


def test_breed_eq7_clips_like_the_reference_bounds():
    # unclipped: 2 - 0.5 - 1.5 = 0 and -2 + 0.5 + 1.5 = 0. Reference (Lb* = -1 > Ub* = -3 on
    # the second coordinate): raise to Lb*, then lower to Ub*, so Ub* = -3.
    assert breed(2.0, 0.0, 1.0, 3.0, 0.5, 0.5, False) == 1.0
    assert breed(-2.0, 0.0, -1.0, -3.0, 0.5, 0.5, False) == -3.0
    # ordered: clip to [-3, -1] gives -1
    assert breed(-2.0, 0.0, -1.0, -3.0, 0.5, 0.5, True) == -1.0
    assert breed(2.0, 2.2, 1.0, 3.0, 0.5, 0.5, False) == pytest.approx(2.0 + (0.6 - 0.4))


@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(-50, 50))
def test_breed_reference_clip_is_bounds_of_dbo_m(v, lo, hi):
    """``Bounds(s, Lb, Ub)``: ``s < Lb`` -> ``Lb``, then ``> Ub`` -> ``Ub``; never outside the
    ordered pair, and exactly ``Ub`` whenever ``Lb > Ub``."""
    out = breed(v, 0.0, lo, hi, 0.0, 0.0, False)  # b1 = b2 = 0: the unclipped ball is v
    expected = lo if v < lo else v
    expected = hi if expected > hi else expected
    assert out == expected
    assert min(lo, hi) <= out <= max(lo, hi)
    if lo > hi:
        assert out == hi


def test_forage_eq9_one_normal_per_beetle():
    # x = 1, areas (0, 2) and (2, 4), C1 = 2, C2 = (0.5, 0.25)
    assert forage(1.0, 0.0, 2.0, 2.0, 0.5) == pytest.approx(1 + 2 * 1 + 0.5 * -1)
    assert forage(1.0, 2.0, 4.0, 2.0, 0.25) == pytest.approx(1 + 2 * -1 + 0.25 * -3)


def test_steal_eq10():
    # global best 0, local best 1, x = (2, -1), g = (1, -2), S = 0.5
    assert steal(0.0, 1.0, 2.0, 1.0, 0.5) == pytest.approx(0.5 * 1 * (2 + 1))
    assert steal(0.0, 1.0, -1.0, -2.0, 0.5) == pytest.approx(0.5 * -2 * (1 + 2))


def test_move_rollers_moves_only_the_given_runs_and_rows():
    """Three runs of four beetles in 2-D: rows 1-2 of runs 0 (rolling) and 2 (dancing) move by
    Eq. 4 and 5 and are clipped to [-1, 1]; run 1 and rows 0, 3 are untouched."""
    rng = np.random.default_rng(5)
    p, prev = rng.uniform(-1, 1, (3, 4, 2)), rng.uniform(-1, 1, (3, 4, 2))
    x = np.full((3, 4, 2), 9.0)
    worst, coef = rng.uniform(-1, 1, (3, 2)), np.array([[0.1, -0.1], [5.0, 5.0], [3.0, -2.0]])
    lo, hi = np.full(2, -1.0), np.ones(2)
    move_rollers(p, prev, x, np.array([0, 2]), (1, 3), worst, np.array([True, True, False]),
                 coef, 0.3, lo, hi)  # fmt: skip
    for r, i, j in np.ndindex(3, 4, 2):
        if r == 1 or i in (0, 3):
            assert x[r, i, j] == 9.0
        elif r == 0:
            moved = p[0, i, j] + 0.3 * abs(p[0, i, j] - worst[0, j])
            moved += coef[0, i - 1] * prev[0, i, j]
            assert x[r, i, j] == pytest.approx(np.clip(moved, -1, 1))
        else:
            moved = p[2, i, j] + coef[2, i - 1] * abs(p[2, i, j] - prev[2, i, j])
            assert x[r, i, j] == pytest.approx(np.clip(moved, -1, 1))


def test_move_rollers_reads_the_worst_before_writing():
    """The worst position may be a roller's own row of ``x``: it is read first."""
    p, prev, x = np.ones((1, 2, 1)), np.zeros((1, 2, 1)), np.array([[[3.0], [5.0]]])
    move_rollers(p, prev, x, np.zeros(1, dtype=np.intp), (0, 2), x[:, 1], np.ones(1, bool),
                 np.zeros((1, 2)), 1.0, np.full(1, -9.0), np.full(1, 9.0))  # fmt: skip
    np.testing.assert_array_equal(x, [[[1.0 + 4.0], [1.0 + 4.0]]])  # 1 + |1 - 5|


def test_move_by_areas_eq6_to_10_and_the_plain_mask():
    """Two runs, one beetle per group in 1-D, R = 0.5, box [-10, 10]: run 0 moves breeder,
    forager and thief by hand-computed Eq. 6-10; run 1 (not plain) moves its thief only."""
    _, groups = storage(initial_roles(4))  # rollers 0, breeders 1, thieves 2, foragers 3
    p = np.array([[[0.0], [1.0], [2.0], [3.0]]] * 2)
    x = np.full((2, 4, 1), 99.0)
    local_best, best = np.full((2, 1), 2.0), np.full((2, 1), 4.0)
    half = np.full((2, 1, 1), 0.5)
    move_by_areas(p, x, spans_of(groups), local_best, best, 0.5, np.full(1, -10.0),
                  np.full(1, 10.0), half, half, np.full((2, 1), 2.0), half, np.ones((2, 1, 1)),
                  0.5, False, np.array([True, False]))  # fmt: skip
    # spawning area (1, 3), foraging area (2, 6)
    breeder = 2.0 + (0.5 * (1.0 - 1.0) + 0.5 * (1.0 - 3.0))  # 1.0, inside (1, 3)
    forager = 3.0 + (2.0 * (3.0 - 2.0) + 0.5 * (3.0 - 6.0))  # 3.5
    thief = 4.0 + 1.0 * (abs(2.0 - 2.0) + abs(2.0 - 4.0)) * 0.5  # 5.0
    np.testing.assert_allclose(x[0, :, 0], [99.0, breeder, thief, forager])
    np.testing.assert_allclose(x[1, :, 0], [99.0, 99.0, thief, 99.0])


def test_keep_personal_bests_is_strict_and_takes_the_first_best():
    x = np.arange(6.0).reshape(1, 3, 2)
    fit, p_fit = np.array([[1.0, 2.0, 1.0]]), np.array([[1.0, 3.0, 5.0]])
    p_x, best_x, best_f = np.zeros((1, 3, 2)), np.zeros((1, 2)), np.array([1.5])
    new = keep_personal_bests(x, fit, p_x, p_fit, best_x, best_f)
    np.testing.assert_array_equal(p_fit, [[1.0, 2.0, 1.0]])
    np.testing.assert_array_equal(p_x[0], [[0.0, 0.0], [2.0, 3.0], [4.0, 5.0]])  # tie kept
    assert new[0] and best_f[0] == 1.0
    np.testing.assert_array_equal(best_x, [[0.0, 0.0]])  # the first of the two best


class ReferenceDraws:
    """The random numbers of ``DBO.m``, taken from a numpy Generator in the order the
    vectorised loop takes them (one block per group and iteration). The mapping, per iteration:

    - ``r2 = rand(1)``: one ``rng.random()``.
    - rollers (``r2 < 0.9``): the reference draws ``r1 = rand(1)`` (never used) and then
      ``a = rand(1, 1)`` per roller; here one block ``rng.random(n_roll)``, entry ``i`` is
      roller ``i``'s ``a`` and ``r1`` has no counterpart. Dancers (``r2 >= 0.9``):
      ``randperm(180, 1)`` per roller is entry ``i`` of ``rng.integers(1, 181, n_roll)``.
    - breeders: the reference draws ``rand(1, dim)`` twice per beetle (``b1`` then ``b2``);
      here ``rng.random((2, n_breed, dim))``: ``[0, j]`` is breeder ``j``'s ``b1``, ``[1, j]``
      its ``b2`` (all ``b1`` rows come first).
    - foragers: ``randn(1)`` then ``rand(1, dim)`` per beetle; here ``rng.standard_normal(n_f)``
      then ``rng.random((n_f, dim))``, row ``j`` of each for forager ``j``.
    - thieves: ``randn(1, dim)`` per beetle; row ``j`` of ``rng.standard_normal((n_s, dim))``
      (the same order as the reference's loop).
    - initial population: ``rand(1, dim)`` per beetle = row ``i`` of ``rng.random((pop, dim))``
      (the same order).
    """

    def __init__(self, rng, n_roll, n_breed, n_forage, n_steal, dim):
        self.rng = rng
        self.sizes = n_roll, n_breed, n_forage, n_steal
        self.dim = dim

    def roll(self):
        r2 = self.rng.random()
        n_roll = self.sizes[0]
        draws = self.rng.random(n_roll) if r2 < 0.9 else self.rng.integers(1, 181, n_roll)
        return r2, draws

    def breed_forage_steal(self):
        _, n_breed, n_forage, n_steal = self.sizes
        b = self.rng.random((2, n_breed, self.dim))
        c1, c2 = self.rng.standard_normal(n_forage), self.rng.random((n_forage, self.dim))
        g = self.rng.standard_normal((n_steal, self.dim))
        return b, c1, c2, g


def bounds(s, lb, ub):
    """``Bounds`` of DBO.m: ``temp(temp < Lb) = Lb``, then ``temp(temp > Ub) = Ub``."""
    temp = s.copy()
    below = temp < lb
    temp[below] = lb[below]
    above = temp > ub
    temp[above] = ub[above]
    return temp


def reference_dbo(func, c, d, dim, t_max, rng, *, ordered=False):
    """``DBO.m`` for ``pop = 30`` (its loops hard-code 6/12/19), line by line, one beetle at a
    time, 0-based. Returns ``bestX`` and ``Convergence_curve``.

    ``ordered`` replaces ``Bounds(x, Xnew1, Xnew2)`` of the breeders by a clip to the ordered
    pair (the implementation's ``brood_clip="ordered"``).

    A dancer at 90 or 180 degrees is moved as ``DBO.m`` is written (``x = pX``, then overwritten
    by ``pX + tan(theta) |pX - XX|``); the implementation keeps it at ``pX``. The two agree
    whenever ``pX = XX`` (the roller did not improve in the previous iteration). Of the seeds
    below, seed 1 draws one such angle (iteration and roller are the same for both functions,
    since the draws do not depend on the values), and the histories still agree bit for bit.
    """
    pop = 30
    p_num = round(pop * 0.2)
    lb, ub = np.full(dim, float(c)), np.full(dim, float(d))
    draws = ReferenceDraws(rng, p_num, 12 - p_num, 19 - 12, pop - 19, dim)
    x = np.empty((pop, dim))
    fit = np.empty(pop)
    init = rng.random((pop, dim))
    for i in range(pop):
        x[i] = lb + (ub - lb) * init[i]
        fit[i] = func(x[i][None])[0]
    p_fit, p_x = fit.copy(), x.copy()
    xx = p_x.copy()
    b_i = int(np.argmin(fit))
    f_min, best_x = fit[b_i], x[b_i].copy()
    curve = []
    for t in range(1, t_max + 1):
        worse = x[int(np.argmax(fit))].copy()
        r2, roll_draws = draws.roll()
        for i in range(p_num):
            if r2 < 0.9:
                a = 1.0 if roll_draws[i] > 0.1 else -1.0
                x[i] = p_x[i] + 0.3 * np.abs(p_x[i] - worse) + a * 0.1 * xx[i]
            else:
                aaa = int(roll_draws[i])
                if aaa in (0, 90, 180):
                    x[i] = p_x[i]
                theta = aaa * np.pi / 180
                x[i] = p_x[i] + np.tan(theta) * np.abs(p_x[i] - xx[i])
            x[i] = bounds(x[i], lb, ub)
            fit[i] = func(x[i][None])[0]
        best_xx = x[int(np.argmin(fit))].copy()
        r = 1 - t / t_max
        x_new1 = bounds(best_xx * (1 - r), lb, ub)
        x_new2 = bounds(best_xx * (1 + r), lb, ub)
        x_new11 = bounds(best_x * (1 - r), lb, ub)
        x_new22 = bounds(best_x * (1 + r), lb, ub)
        b, c1, c2, g = draws.breed_forage_steal()
        for j, i in enumerate(range(p_num, 12)):
            x[i] = best_xx + (b[0, j] * (p_x[i] - x_new1) + b[1, j] * (p_x[i] - x_new2))
            if ordered:
                lo, hi = np.minimum(x_new1, x_new2), np.maximum(x_new1, x_new2)
                x[i] = bounds(x[i], lo, hi)
            else:
                x[i] = bounds(x[i], x_new1, x_new2)
            fit[i] = func(x[i][None])[0]
        for j, i in enumerate(range(12, 19)):
            x[i] = p_x[i] + (c1[j] * (p_x[i] - x_new11) + c2[j] * (p_x[i] - x_new22))
            x[i] = bounds(x[i], lb, ub)
            fit[i] = func(x[i][None])[0]
        for j, i in enumerate(range(19, pop)):
            x[i] = best_x + g[j] * (np.abs(p_x[i] - best_xx) + np.abs(p_x[i] - best_x)) / 2
            x[i] = bounds(x[i], lb, ub)
            fit[i] = func(x[i][None])[0]
        xx = p_x.copy()
        for i in range(pop):
            if fit[i] < p_fit[i]:
                p_fit[i] = fit[i]
                p_x[i] = x[i].copy()
            if p_fit[i] < f_min:
                f_min = p_fit[i]
                best_x = p_x[i].copy()
        curve.append(f_min)
    return best_x, np.array(curve)


@pytest.mark.parametrize("func", [sphere, rosenbrock])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_vectorised_dbo_is_bit_identical_to_dbo_m(func, seed):
    """Box [-5, 10]: local bests with negative coordinates make ``Lb* > Ub*`` in Eq. 7."""
    best_x, curve = reference_dbo(func, -5, 10, 6, 40, np.random.default_rng(seed))
    res = minimize(Problem(func, np.full(6, -5.0), np.full(6, 10.0)), "dbo", max_iter=40,
                   rng=seed)  # fmt: skip
    np.testing.assert_array_equal(res.history, curve)
    np.testing.assert_array_equal(res.x, best_x)


@pytest.mark.parametrize("seed", [0, 3])
def test_ordered_brood_clip_is_the_ordered_port(seed):
    best_x, curve = reference_dbo(sphere, -5, 10, 6, 40, np.random.default_rng(seed),
                                  ordered=True)  # fmt: skip
    res = minimize(Problem(sphere, np.full(6, -5.0), np.full(6, 10.0)), "dbo", max_iter=40,
                   rng=seed, brood_clip="ordered")  # fmt: skip
    np.testing.assert_array_equal(res.history, curve)
    np.testing.assert_array_equal(res.x, best_x)
    reference = minimize(Problem(sphere, np.full(6, -5.0), np.full(6, 10.0)), "dbo",
                         max_iter=40, rng=seed)  # fmt: skip
    assert not np.array_equal(reference.history, res.history)  # the option changes the run


def test_unknown_brood_clip_is_an_input_error():
    with pytest.raises(InputError):
        minimize(Problem(sphere, np.full(2, -1.0), np.ones(2)), "dbo", max_iter=2,
                 brood_clip="sorted")  # fmt: skip
