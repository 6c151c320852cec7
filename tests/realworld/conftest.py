"""Fixtures of the real-world tests."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def salish_result():
    """A quick two-layer plan of the built-in real-terrain scenario (small budgets)."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    s = sc.builtin("salish")
    s.planner.heading.ants, s.planner.heading.iterations = 10, 15
    s.planner.path.population, s.planner.path.iterations = 12, 25
    return plan(s, "two-layer", rng=0)
