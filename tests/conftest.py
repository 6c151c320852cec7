"""Shared test configuration and fixtures: ``run_cli``, ``salish_result``; every hypothesis
test runs under the ``vastpath`` profile, derandomised (the same examples on every run, so a
test never fails at random) and without a deadline (the first call compiles numba kernels)."""

import os

import pytest
from hypothesis import settings

os.environ.setdefault("MPLBACKEND", "Agg")
settings.register_profile("vastpath", derandomize=True, deadline=None)
settings.load_profile("vastpath")


@pytest.fixture
def run_cli():
    """``vastpath ARGS...`` in this process (:func:`tests.helpers.cli.run_cli`)."""
    from tests.helpers.cli import run_cli

    return run_cli


@pytest.fixture(scope="session")
def salish_result():
    """A quick two-layer plan of the built-in real-terrain scenario (small budgets)."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    s = sc.builtin("salish")
    s.planner.heading.ants, s.planner.heading.iterations = 10, 15
    s.planner.route.population, s.planner.route.iterations = 12, 25
    return plan(s, "two-layer", rng=0)
