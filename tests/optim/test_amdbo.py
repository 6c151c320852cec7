"""AMDBO strategies (Eq. 29-31) by hand, and their effect on the DBO loop."""

import numpy as np
import pytest

from vastpath.errors import InputError
from vastpath.optim import Problem, minimize
from vastpath.optim.functions import sphere
from vastpath.optim.optimisers.strategies import (
    AdaptiveRoles,
    cosine_similarity,
    keep_better,
    reverse_point,
    tent_map,
    tent_population,
)

from .conftest import Recorder


def test_tent_map_eq29():
    np.testing.assert_allclose(tent_map(np.array([0.35, 0.7, 0.85]), 0.7), [0.5, 1.0, 0.5])


def test_tent_population_maps_the_chain_to_the_box():
    x = tent_population(
        3, np.array([0.0, -10.0]), np.array([1.0, 10.0]), 0.7, np.array([0.35, 0.85])
    )
    z = np.array([[0.35, 0.85], [0.5, 0.5], [0.5 / 0.7, 0.5 / 0.7]])
    np.testing.assert_allclose(x, np.column_stack([z[:, 0], -10 + 20 * z[:, 1]]))


def test_tent_alpha_half_collapses_but_default_does_not():
    z0 = np.random.default_rng(0).random(50)
    half = tent_population(80, np.zeros(50), np.ones(50), 0.5, z0)
    assert np.all(half[-1] == 0.0)  # doubling shifts the mantissa out within ~55 steps
    default = tent_population(2000, np.zeros(50), np.ones(50), 0.7, z0)
    assert np.all((default > 0) & (default < 1)) and len(np.unique(default)) > 99_000


def test_reverse_point_eq30():
    out = reverse_point(np.array([[2.0, 0.5]]), np.array([0.0, -1.0]), np.array([10.0, 1.0]),
                        np.array([[0.5, 1.0]]))  # fmt: skip
    np.testing.assert_allclose(out, [[9.0, -0.5]])


def test_keep_better_eq30_is_strict():
    x, f = keep_better(np.array([[0.0], [1.0], [2.0]]), np.array([1.0, 1.0, 1.0]),
                       np.array([[9.0], [8.0], [7.0]]), np.array([0.5, 1.0, 2.0]))  # fmt: skip
    np.testing.assert_array_equal(x, [[9.0], [1.0], [2.0]])
    np.testing.assert_array_equal(f, [0.5, 1.0, 1.0])


def test_cosine_similarity_eq31():
    assert cosine_similarity(
        np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]), np.array([1.0, 0.0])
    ) == (pytest.approx(1 / 3))
    assert cosine_similarity(np.array([[2.0, 2.0], [-1.0, -1.0]]), np.array([1.0, 1.0])) == 0.0
    assert cosine_similarity(np.ones((3, 2)), np.zeros(2)) == 0.0


def test_adaptive_roles_rotate_and_vary():
    roles = AdaptiveRoles(np.arange(4), rotate_every=3, threshold=0.5, limit=2, explore=0,
                          switched=(1, 2), diver=0.2)  # fmt: skip
    assert not roles.update(1, 0.4, False)
    assert roles.update(2, 0.6, False)  # crosses 0.5 upwards: breeders and foragers roll
    np.testing.assert_array_equal(roles.effective(), [0, 0, 0, 3])
    assert roles.update(3, 0.7, False)  # rotation during the variation
    np.testing.assert_array_equal(roles.effective(), [0, 0, 3, 0])
    assert roles.update(4, 0.8, False)  # limit of 2 iterations reached: back to the roles
    np.testing.assert_array_equal(roles.effective(), [1, 2, 3, 0])
    assert not roles.update(5, 0.9, False)  # still above 0.5 but no crossing
    assert roles.update(6, 0.3, False)  # rotation
    assert roles.update(7, 0.6, False)  # crossing again
    np.testing.assert_array_equal(roles.effective(), [0, 3, 0, 0])
    assert roles.update(8, 0.6, True)  # a new best ends it early
    np.testing.assert_array_equal(roles.effective(), [2, 3, 0, 1])


def test_reverse_learning_evaluations_are_counted():
    rec = Recorder()
    res = minimize(Problem(rec, -np.ones(3), np.ones(3)), "dbo2", max_iter=10, rng=0)
    # initial 30, then per iteration 6 rollers, 24 others, 6 + 11 reverse points
    assert [len(c) for c in rec.calls[:4]] == [30, 6, 24, 17]
    assert res.nfev == 30 + 10 * (30 + 17) == len(rec.points)


def test_reverse_learning_keeps_only_better_points():
    rec = Recorder()
    minimize(Problem(rec, np.full(3, 2.0), np.full(3, 9.0)), "dbo2", max_iter=3, rng=4)
    # reverse points lb + ub - rd x can leave the box [2, 9]: they are clipped back
    assert np.all(rec.points >= 2.0) and np.all(rec.points <= 9.0)


def test_tent_switch_sets_the_initial_population():
    rec_tent, rec_plain = Recorder(), Recorder()
    minimize(Problem(rec_tent, -np.ones(4), np.ones(4)), "dbo1", max_iter=0, rng=2)
    minimize(Problem(rec_plain, -np.ones(4), np.ones(4)), "dbo", max_iter=0, rng=2)
    z = (rec_tent.calls[0] + 1.0) / 2.0
    np.testing.assert_allclose(z[1:], tent_map(z[:-1], 0.7), atol=1e-12)
    assert not np.allclose(rec_tent.calls[0], rec_plain.calls[0])


def test_adaptive_switch_changes_the_search_but_not_the_cost():
    problem = Problem(lambda x: np.sum((x - 0.5) ** 2, axis=1), np.zeros(5), np.ones(5))
    plain = minimize(problem, "dbo", max_iter=60, rng=3)
    adaptive = minimize(problem, "dbo3", max_iter=60, rng=3, rotate_every=5)
    assert plain.nfev == adaptive.nfev == 30 + 60 * 30
    assert not np.array_equal(plain.history, adaptive.history)


def roller_counts(rec: Recorder) -> list[int]:
    """Sizes of the rolling calls: every iteration's first call (for dbo3: no reverse calls)."""
    return [len(c) for c in rec.calls[1::2]]


def test_adaptive_loop_without_changes_is_dbo():
    problem = Problem(lambda x: np.sum((x - 0.3) ** 2, axis=1), -np.ones(4), np.ones(4))
    plain = minimize(problem, "dbo", max_iter=30, rng=9)
    idle = minimize(
        problem, "dbo3", max_iter=30, rng=9, rotate_every=1000, similarity_threshold=2.0
    )
    np.testing.assert_array_equal(plain.history, idle.history)
    np.testing.assert_array_equal(plain.x, idle.x)


def test_roles_rotate_in_the_loop():
    rec = Recorder()
    minimize(Problem(rec, -np.ones(3), np.ones(3)), "dbo3", max_iter=6, rng=0, rotate_every=1,
             similarity_threshold=2.0)  # fmt: skip
    # rollers are in turn the original rollers, thieves, foragers, breeders (6/11/7/6 at 30)
    assert roller_counts(rec) == [6, 11, 7, 6, 6, 11]


def test_similarity_crossing_turns_breeders_and_foragers_into_rollers():
    rec = Recorder()
    minimize(Problem(rec, -np.ones(3), np.ones(3)), "dbo3", max_iter=100, rng=1, rotate_every=1000)
    counts = roller_counts(rec)
    assert counts[0] == 6 and 6 + 6 + 7 in counts and set(counts) == {6, 19}


@pytest.mark.parametrize(
    ("method", "option"),
    [("amdbo", {"alpha": 1.0}), ("dbo1", {"alpha": 0.0}), ("dbo3", {"rotate_every": 0})],
)
def test_bad_strategy_options(method, option):
    with pytest.raises(InputError):
        minimize(Problem(sphere, -np.ones(2), np.ones(2)), method, max_iter=2, **option)
