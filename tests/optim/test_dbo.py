"""DBO update rules (Eq. 4-10) by hand, and the vectorised loop against a per-beetle port of
the reference code, ``DBO.m`` of Xue and Shen (repository Lancephil/Dung-Beetle-Optimizer,
file ``DBO.m``), that consumes the same random draws."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vastpath.errors import InputError
from vastpath.optim import Problem, minimize
from vastpath.optim.functions import rosenbrock, sphere
from vastpath.optim.optimisers.dbo_rules import (
    area_bounds,
    breed,
    dance,
    forage,
    group_sizes,
    initial_roles,
    roll,
    steal,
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
    out = roll(np.array([[1.0, 2.0]]), np.array([[4.0, -2.0]]), np.array([3.0, 0.0]), 0.1, 0.3,
               np.array([-1.0]))  # fmt: skip
    # 1 + 0.3*2 - 0.1*4, 2 + 0.3*2 + 0.1*2
    np.testing.assert_allclose(out, [[1.2, 2.8]])


def test_dance_eq5():
    x = np.tile([1.0, 2.0], (4, 1))
    prev = np.tile([0.0, 4.0], (4, 1))  # |x - prev| = (1, 2)
    out = dance(x, prev, np.array([45, 90, 135, 180]))
    np.testing.assert_allclose(out, [[2.0, 4.0], [1.0, 2.0], [0.0, 0.0], [1.0, 2.0]], atol=1e-12)


def test_area_bounds_eq6_eq8_clip_to_box_and_stay_unordered():
    lo, hi = area_bounds(np.array([2.0, -2.0, 90.0]), 0.5, np.full(3, -10.0), np.full(3, 100.0))
    np.testing.assert_allclose(lo, [1.0, -1.0, 45.0])
    np.testing.assert_allclose(hi, [3.0, -3.0, 100.0])


def test_breed_eq7_clips_like_the_reference_bounds():
    args = (np.array([2.0, -2.0]), np.array([[0.0, 0.0]]), np.array([1.0, -1.0]),
            np.array([3.0, -3.0]), np.full((1, 2), 0.5), np.full((1, 2), 0.5))  # fmt: skip
    # unclipped: 2 - 0.5 - 1.5 = 0 and -2 + 0.5 + 1.5 = 0. Reference (Lb* = -1 > Ub* = -3 on
    # the second coordinate): raise to Lb*, then lower to Ub*, so Ub* = -3.
    np.testing.assert_array_equal(breed(*args), [[1.0, -3.0]])
    # ordered: clip to [-3, -1] gives -1
    np.testing.assert_array_equal(breed(*args, clip="ordered"), [[1.0, -1.0]])
    inside = breed(np.array([2.0]), np.array([[2.2]]), np.array([1.0]), np.array([3.0]),
                   np.array([[0.5]]), np.array([[0.5]]))  # fmt: skip
    np.testing.assert_allclose(inside, [[2.0 + (0.6 - 0.4)]])


@given(st.floats(-50, 50), st.floats(-50, 50), st.floats(-50, 50))
def test_breed_reference_clip_is_bounds_of_dbo_m(v, lo, hi):
    """``Bounds(s, Lb, Ub)``: ``s < Lb`` -> ``Lb``, then ``> Ub`` -> ``Ub``; never outside the
    ordered pair, and exactly ``Ub`` whenever ``Lb > Ub``."""
    # b1 = b2 = 0: the unclipped ball is the local best v
    out = breed(np.array([v]), np.zeros((1, 1)), np.array([lo]), np.array([hi]),
                np.zeros((1, 1)), np.zeros((1, 1)))[0, 0]  # fmt: skip
    expected = lo if v < lo else v
    expected = hi if expected > hi else expected
    assert out == expected
    assert min(lo, hi) <= out <= max(lo, hi)
    if lo > hi:
        assert out == hi


def test_forage_eq9_one_normal_per_beetle():
    out = forage(np.array([[1.0, 1.0]]), np.array([0.0, 2.0]), np.array([2.0, 4.0]),
                 np.array([2.0]), np.array([[0.5, 0.25]]))  # fmt: skip
    np.testing.assert_allclose(out, [[1 + 2 * 1 + 0.5 * -1, 1 + 2 * -1 + 0.25 * -3]])


def test_steal_eq10():
    out = steal(np.zeros(2), np.ones(2), np.array([[2.0, -1.0]]), np.array([[1.0, -2.0]]), 0.5)
    np.testing.assert_allclose(out, [[0.5 * 1 * (2 + 1), 0.5 * -2 * (1 + 2)]])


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
