"""DBO update rules (Eq. 4-10) by hand, and the vectorised loop against a per-beetle port of
the reference implementation that consumes the same random draws."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from vastpath.optim import Problem, minimize
from vastpath.optim.algorithms.dbo import (
    area_bounds,
    breed,
    dance,
    forage,
    group_sizes,
    initial_roles,
    roll,
    steal,
)
from vastpath.optim.functions import rosenbrock, sphere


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


def test_breed_eq7_clips_to_ordered_spawning_area():
    out = breed(np.array([2.0, -2.0]), np.array([[0.0, 0.0]]), np.array([1.0, -1.0]),
                np.array([3.0, -3.0]), np.full((1, 2), 0.5), np.full((1, 2), 0.5))  # fmt: skip
    # unclipped: 2 - 0.5 - 1.5 = 0 -> [1, 3] gives 1;  -2 + 0.5 + 1.5 = 0 -> [-3, -1] gives -1
    np.testing.assert_allclose(out, [[1.0, -1.0]])
    inside = breed(np.array([2.0]), np.array([[2.2]]), np.array([1.0]), np.array([3.0]),
                   np.array([[0.5]]), np.array([[0.5]]))  # fmt: skip
    np.testing.assert_allclose(inside, [[2.0 + 0.6 - 0.4]])


def test_forage_eq9_one_normal_per_beetle():
    out = forage(np.array([[1.0, 1.0]]), np.array([0.0, 2.0]), np.array([2.0, 4.0]),
                 np.array([2.0]), np.array([[0.5, 0.25]]))  # fmt: skip
    np.testing.assert_allclose(out, [[1 + 2 * 1 + 0.5 * -1, 1 + 2 * -1 + 0.25 * -3]])


def test_steal_eq10():
    out = steal(np.zeros(2), np.ones(2), np.array([[2.0, -1.0]]), np.array([[1.0, -2.0]]), 0.5)
    np.testing.assert_allclose(out, [[0.5 * 1 * (2 + 1), 0.5 * -2 * (1 + 2)]])


def reference_dbo(func, lower, upper, t_max, rng):
    """The reference DBO for 30 beetles, one beetle at a time, drawing the same numbers in the
    same order as the vectorised loop (one block per group and iteration)."""
    n, d = 30, lower.size
    x = lower + rng.random((n, d)) * (upper - lower)
    fit = np.array([func(row[None])[0] for row in x])
    p_fit, p_x = fit.copy(), x.copy()
    xx = p_x.copy()
    f_min, best_x = fit.min(), x[fit.argmin()].copy()
    history = []
    for t in range(1, t_max + 1):
        worse = x[fit.argmax()].copy()
        r2 = rng.random()
        draws = rng.random(6) if r2 < 0.9 else rng.integers(1, 181, 6)
        for i in range(6):
            if r2 < 0.9:
                a = 1 if draws[i] > 0.1 else -1
                x[i] = p_x[i] + 0.3 * np.abs(p_x[i] - worse) + a * 0.1 * xx[i]
            elif draws[i] in (90, 180):
                x[i] = p_x[i]
            else:
                x[i] = p_x[i] + np.tan(np.deg2rad(draws[i])) * np.abs(p_x[i] - xx[i])
            x[i] = np.clip(x[i], lower, upper)
            fit[i] = func(x[i][None])[0]
        best_xx = x[fit.argmin()].copy()
        r = 1 - t / t_max
        x1, x2 = np.clip(best_xx * (1 - r), lower, upper), np.clip(best_xx * (1 + r), lower, upper)
        x11, x22 = np.clip(best_x * (1 - r), lower, upper), np.clip(best_x * (1 + r), lower, upper)
        b = rng.random((2, 6, d))
        c1, c2 = rng.standard_normal(7), rng.random((7, d))
        g = rng.standard_normal((11, d))
        for j, i in enumerate(range(6, 12)):
            x[i] = best_xx + b[0, j] * (p_x[i] - x1) + b[1, j] * (p_x[i] - x2)
            x[i] = np.clip(x[i], np.minimum(x1, x2), np.maximum(x1, x2))
        for j, i in enumerate(range(12, 19)):
            x[i] = np.clip(p_x[i] + c1[j] * (p_x[i] - x11) + c2[j] * (p_x[i] - x22), lower, upper)
        for j, i in enumerate(range(19, 30)):
            dist = np.abs(p_x[i] - best_xx) + np.abs(p_x[i] - best_x)
            x[i] = np.clip(best_x + g[j] * dist / 2, lower, upper)
        fit[6:] = [func(row[None])[0] for row in x[6:]]
        xx = p_x.copy()
        for i in range(n):
            if fit[i] < p_fit[i]:
                p_fit[i], p_x[i] = fit[i], x[i].copy()
            if p_fit[i] < f_min:
                f_min, best_x = p_fit[i], p_x[i].copy()
        history.append(f_min)
    return best_x, np.array(history)


@pytest.mark.parametrize("func", [sphere, rosenbrock])
@pytest.mark.parametrize("seed", [0, 1])
def test_vectorised_dbo_equals_per_beetle_reference(func, seed):
    lower, upper = np.full(6, -5.0), np.full(6, 10.0)
    best_x, history = reference_dbo(func, lower, upper, 40, np.random.default_rng(seed))
    res = minimize(Problem(func, lower, upper), "dbo", max_iter=40, rng=seed)
    np.testing.assert_allclose(res.history, history, rtol=1e-12)
    np.testing.assert_allclose(res.x, best_x, rtol=1e-12)
