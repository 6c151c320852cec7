"""The minimize contract, checked for every registered optimiser."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.errors import InputError
from vastpath.optim import FUNCTIONS, OPTIMISERS, OptimizeResult, Problem, minimize
from vastpath.optim.functions import sphere

from .conftest import Recorder, shifted_sphere_problem

METHODS = ["amdbo", "dbo", "dbo1", "dbo2", "dbo3", "ga", "gwo", "igwo", "pso", "ssa"]

#: iterations (pop 30) each optimiser needs to bring 5-D sphere on [-100, 100] below 1e-6 in
#: every one of 20 seeds (measured); the test uses seeds 0-2. GA needs far more than the rest.
SPHERE_BUDGET = {m: 100 for m in METHODS} | {"pso": 300, "ga": 2000}


def test_registry_names():
    assert OPTIMISERS.names() == METHODS


@pytest.mark.parametrize("method", METHODS)
def test_same_seed_same_result_other_seed_other_result(method):
    problem = shifted_sphere_problem()
    a = minimize(problem, method, max_iter=15, rng=7)
    b = minimize(problem, method, max_iter=15, rng=7)
    c = minimize(problem, method, max_iter=15, rng=8)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.history, b.history)
    assert a.f == b.f and a.nfev == b.nfev
    assert not np.array_equal(a.x, c.x)


@pytest.mark.parametrize("method", METHODS)
def test_every_evaluated_point_inside_bounds(method):
    rec = Recorder(lambda x: sphere(x - 45.0))  # optimum near the upper bound
    problem = Problem(rec, np.full(4, -20.0), np.full(4, 50.0))
    res = minimize(problem, method, pop_size=12, max_iter=40, rng=1)
    pts = rec.points
    assert np.all(pts >= problem.lower) and np.all(pts <= problem.upper)
    assert np.all(res.x >= problem.lower) and np.all(res.x <= problem.upper)


@pytest.mark.parametrize("method", METHODS)
def test_nfev_counts_every_evaluation_and_result_is_best_evaluated(method):
    rec = Recorder(lambda x: sphere(x - 3.0))
    problem = shifted_sphere_problem(func=rec)
    res = minimize(problem, method, pop_size=10, max_iter=25, rng=3)
    pts = rec.points
    assert res.nfev == len(pts)
    values = sphere(pts - 3.0)
    assert res.f == values.min()
    np.testing.assert_array_equal(res.x, pts[values.argmin()])
    assert res.nit == 25 and len(res.history) == 25 and len(res.history_nfev) == 25
    assert res.history_nfev[-1] == res.nfev
    assert np.all(np.diff(res.history) <= 0) and res.history[-1] == res.f


@pytest.mark.parametrize("method", METHODS)
def test_whole_population_per_call(method):
    rec = Recorder()
    minimize(Problem(rec, -np.ones(3), np.ones(3)), method, pop_size=30, max_iter=5, rng=0)
    # one call per behaviour group: never one individual at a time for a 30-strong population
    assert max(len(c) for c in rec.calls) >= 17 and len(rec.calls) <= 1 + 5 * 4


@pytest.mark.parametrize("method", METHODS)
def test_reaches_sphere_optimum(method):
    problem = Problem(sphere, np.full(5, -100.0), np.full(5, 100.0))
    for seed in range(3):
        res = minimize(problem, method, max_iter=SPHERE_BUDGET[method], rng=seed)
        assert res.f < 1e-6, (method, seed, res.f)


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=8, deadline=None)
@given(max_evals=st.integers(min_value=6, max_value=400), pop_size=st.integers(4, 9))
def test_max_evals_never_exceeded(method, max_evals, pop_size):
    rec = Recorder()
    problem = Problem(rec, -np.ones(2), np.ones(2))
    per_iter = OPTIMISERS.get(method).evals_per_iter(pop_size, **OPTIMISERS.get(method).options)
    if max_evals < pop_size:
        with pytest.raises(InputError):
            minimize(problem, method, pop_size=pop_size, max_evals=max_evals, rng=0)
        return
    res = minimize(problem, method, pop_size=pop_size, max_evals=max_evals, rng=0)
    assert res.nfev == len(rec.points) <= max_evals
    assert res.nit == (max_evals - pop_size) // per_iter
    assert max_evals - res.nfev < per_iter or res.nit == 0 or method == "amdbo"


def test_callback_sees_each_iteration():
    seen = []
    res = minimize(
        shifted_sphere_problem(),
        "dbo",
        max_iter=6,
        rng=0,
        callback=lambda i, f, done: seen.append((i, f, done)),
    )
    assert [i for i, _, _ in seen] == [1, 2, 3, 4, 5, 6]
    assert [f for _, f, _ in seen] == list(res.history)
    assert [done for _, _, done in seen] == [i / 6 for i in range(1, 7)]


@pytest.mark.parametrize("method", ["dbo", "amdbo", "ssa"])
def test_progress_ends_full_under_an_evaluation_budget(method):
    """Under max_evals the run does fewer iterations than any setting says; the progress it
    reports still rises evenly to 1 (the bar showed 3 of 25 when its total was a setting)."""
    seen: list[float] = []
    pop = 10
    per_iter = OPTIMISERS.get(method).evals_per_iter(pop, **OPTIMISERS.get(method).options)
    res = minimize(shifted_sphere_problem(), method, pop_size=pop, max_evals=pop + 3 * per_iter,
                   rng=0, callback=lambda i, f, done: seen.append(done))  # fmt: skip
    assert res.nit == 3 and seen == [1 / 3, 2 / 3, 1.0]
    assert res.status == "done"
    assert res.message == f"max_evals={pop + 3 * per_iter} spent as whole iterations: " \
        f"3 iterations, {res.nfev} evaluations"  # fmt: skip


def test_status_and_message_say_how_the_run_ended():
    res = minimize(sphere, "pso", bounds=([-1, -1], [1, 1]), max_iter=4, rng=0)
    assert (res.status, res.message) == ("done", f"max_iter=4 reached: 4 iterations, {res.nfev} "
                                         "evaluations")  # fmt: skip
    flat = minimize(lambda x: np.full(len(x), np.nan), "dbo", bounds=([-1], [1]), max_iter=2,
                    rng=0)  # fmt: skip
    assert flat.status == "nonfinite" and flat.message.startswith("no finite value found")


def test_plain_function_with_bounds_and_init():
    init = np.full((30, 2), 0.5)
    res = minimize(sphere, "gwo", bounds=([-1, -1], [1, 1]), init=init, max_iter=0, rng=0)
    assert isinstance(res, OptimizeResult)
    assert res.nfev == 30 and res.nit == 0 and res.f == 0.5
    np.testing.assert_array_equal(res.x, [0.5, 0.5])
    assert res.method == "gwo"


@pytest.mark.parametrize("method", ["dbo", "amdbo"])
def test_init_is_the_first_population(method):
    rec = Recorder()
    init = np.random.default_rng(5).uniform(-1, 1, (8, 3))
    minimize(Problem(rec, -np.ones(3), np.ones(3)), method, pop_size=8, init=init, max_iter=1)
    np.testing.assert_array_equal(rec.calls[0], init)


def test_nan_counts_as_worst():
    def nan_above_zero(x):
        f = sphere(x)
        return np.where(x[:, 0] > 0, np.nan, f)

    res = minimize(nan_above_zero, "dbo", bounds=([-1, -1], [1, 1]), max_iter=20, rng=0)
    assert np.isfinite(res.f) and res.x[0] <= 0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"max_iter": 5, "max_evals": 100}, "termination"),
        ({}, "termination"),
        ({"max_iter": 5, "pop_size": 3}, "pop_size"),
        ({"max_iter": 5, "init": np.zeros((2, 2))}, "init"),
        ({"max_iter": 5, "init": np.full((30, 2), 9.0)}, "init"),
        ({"max_iter": 5, "not_an_option": 1}, "dbo"),
        ({"max_iter": -1}, "max_iter"),
    ],
)
def test_bad_input_is_an_input_error(kwargs, field):
    with pytest.raises(InputError) as err:
        minimize(sphere, "dbo", bounds=([-1, -1], [1, 1]), **kwargs)
    assert err.value.field == field


def test_bad_problem_input():
    with pytest.raises(InputError):
        minimize(sphere, "nope", bounds=([-1], [1]), max_iter=1)
    with pytest.raises(InputError):
        minimize(sphere, "dbo", max_iter=1)
    with pytest.raises(InputError):
        minimize(FUNCTIONS.get("F1"), "dbo", bounds=([-1], [1]), max_iter=1)
    with pytest.raises(InputError):
        Problem(sphere, [1.0, 0.0], [1.0, 1.0])
    with pytest.raises(InputError):
        Problem(sphere, 0.0, 1.0)
    with pytest.raises(InputError):
        minimize(lambda x: x[:, :1], "dbo", bounds=([-1, -1], [1, 1]), max_iter=1)


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")  # SSA: inf - inf, then clipped
@pytest.mark.parametrize("method", METHODS)
def test_infinite_everywhere_still_returns_an_evaluated_point(method):
    rec = Recorder(lambda x: np.full(len(x), np.inf))
    res = minimize(Problem(rec, -np.ones(3), np.ones(3)), method, pop_size=10, max_iter=20, rng=0)
    pts = rec.points
    assert res.f == np.inf and not np.isnan(pts).any()
    assert np.all(pts >= -1) and np.all(pts <= 1)
    assert any(np.array_equal(res.x, p) for p in pts)
