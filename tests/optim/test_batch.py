"""Batched runs (``minimize_batch``): each run's result depends on its own seed only, the budget
and the box hold, and the final values are samples of the same distribution as single runs'.

The statistical test: for each batched optimiser and problem, 40 single runs (seeds 0-39) and
40 batched runs (seeds 1000-1039) on a small problem; the two samples of final values must pass
a two-sided Mann-Whitney U test and a two-sample Kolmogorov-Smirnov test at ``P_MIN = 1e-3``
each (24 cells x 2 tests: under equal distributions about 5 % of such suites would have one
failure somewhere; the seeds are fixed, so the outcome is deterministic and was checked).

Power: with 40 against 40 the U test rejects at 1e-3 with probability ~0.9 when the medians
differ by about 1.3 standard deviations of the samples. ``test_the_check_detects_a_changed_
algorithm`` shows changes that it catches (p < 1e-13): DBO's thieves' step doubled (``s`` 0.5
to 1.0, a dropped ``/ 2``), SSA with one vigilant sparrow instead of 20, AMDBO's roles rotating
every 5 iterations instead of 50. Changes it does not catch at this size (measured p > 0.05):
DBO's ``k`` 0.1 to 0.5, its roll probability 0.9 to 0.1, the ordered brood clip, SSA's alarm
value 0.8 to 0.2, IGWO's top-three leaders; the bit-identical oracle tests of the single-run
code are the check for such details.
"""

from functools import cache

import numpy as np
import pytest
from scipy.stats import ks_2samp, mannwhitneyu

from vastpath.errors import InputError
from vastpath.optim import BATCHED, FUNCTIONS, Problem, minimize, minimize_batch
from vastpath.optim.functions import rosenbrock, sphere

P_MIN = 1e-3
N = 40
SPHERE = Problem(lambda x: sphere(x - 3.0), np.full(5, -20.0), np.full(5, 50.0), name="sphere")
ROSEN = Problem(rosenbrock, np.full(4, -5.0), np.full(4, 10.0), name="rosenbrock")
CAMEL = FUNCTIONS.get("F6")
METHODS = sorted(BATCHED)


@cache
def finals_single(problem, method, iters):
    return np.array([minimize(problem, method, max_iter=iters, rng=s).f for s in range(N)])


def finals_batched(problem, method, iters, **options):
    seeds = range(1000, 1000 + N)
    return np.array([r.f for r in minimize_batch(problem, method, seeds, max_iter=iters,
                                                 **options)])  # fmt: skip


def same_distribution(a, b) -> tuple[float, float]:
    return mannwhitneyu(a, b).pvalue, ks_2samp(a, b).pvalue


def test_batched_forms_cover_table4_and_table5():
    assert {"dbo", "dbo1", "dbo2", "dbo3", "amdbo", "ssa", "igwo", "gwo"} <= set(BATCHED)


@pytest.mark.parametrize("method", METHODS)
def test_a_runs_result_depends_only_on_its_seed(method):
    """The same seed gives the same run alone, among others, and in another order."""
    alone = minimize_batch(SPHERE, method, [7], max_iter=25, pop_size=12)[0]
    among = minimize_batch(SPHERE, method, [3, 7, 11], max_iter=25, pop_size=12)
    shuffled = minimize_batch(SPHERE, method, [11, 7], max_iter=25, pop_size=12)
    for other in (among[1], shuffled[1]):
        np.testing.assert_array_equal(other.history, alone.history)
        np.testing.assert_array_equal(other.x, alone.x)
        assert other.nfev == alone.nfev
    assert len({r.f for r in among}) == 3  # different seeds, different runs


@pytest.mark.parametrize("method", METHODS)
def test_box_budget_and_counts_hold(method):
    """Every evaluated point is inside the box, ``nfev`` counts every evaluated row of the run,
    ``max_evals`` is never exceeded and ``f`` is the best value of the history."""
    lo, hi = np.full(3, 2.0), np.full(3, 9.0)
    seen = []

    def func(x):
        seen.append(x.copy())
        return sphere(x)

    results = minimize_batch(Problem(func, lo, hi), method, range(4), max_evals=700, pop_size=10)
    points = np.vstack(seen)
    assert np.all(points >= lo) and np.all(points <= hi)
    assert sum(r.nfev for r in results) == len(points)
    single = minimize(Problem(sphere, lo, hi), method, max_evals=700, pop_size=10, rng=0)
    for r in results:
        assert r.nfev <= 700 and r.nit == single.nit
        assert r.f == r.history[-1] == np.min(r.history)
        np.testing.assert_allclose(sphere(r.x[None])[0], r.f)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize(("problem", "iters"), [(SPHERE, 60), (ROSEN, 30), (CAMEL, 10)])
def test_batched_finals_are_distributed_as_single_runs(method, problem, iters):
    single, batched = finals_single(problem, method, iters), finals_batched(problem, method, iters)
    p_u, p_ks = same_distribution(single, batched)
    assert p_u > P_MIN and p_ks > P_MIN, (method, problem.name, p_u, p_ks)


@pytest.mark.parametrize(
    ("method", "options"),
    [("dbo", {"s": 1.0}), ("ssa", {"sd": 1}), ("amdbo", {"rotate_every": 5})],
)
def test_the_check_detects_a_changed_algorithm(method, options):
    """The power of the check: batched runs with one option changed are told apart."""
    single = finals_single(SPHERE, method, 60)
    changed = finals_batched(SPHERE, method, 60, **options)
    assert min(same_distribution(single, changed)) < P_MIN


def test_no_batched_form_is_an_input_error():
    with pytest.raises(InputError):
        minimize_batch(SPHERE, "pso", [0], max_iter=2)
    with pytest.raises(InputError):
        minimize_batch(SPHERE, "dbo", [0], max_iter=2, pop_size=3)


def test_a_batched_form_is_filed_once():
    from vastpath.optim.batch import register_batched

    with pytest.raises(ValueError, match="registered twice"):
        register_batched("dbo", BATCHED.get("dbo"))
