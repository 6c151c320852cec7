"""Fixtures for the environment tests: the paper scenario on a coarse grid (fast)."""

import pytest

from vastpath.env.build import build_environment
from vastpath.scenario import Scenario, builtin


def coarse(name: str = "paper", resolution_km: float = 5.0) -> Scenario:
    """A built-in scenario on a coarser grid, so tests run in milliseconds."""
    s = builtin(name)
    s.environment.resolution_km = resolution_km
    return s


@pytest.fixture
def make_scenario():
    """Factory: a fresh copy of a built-in scenario on a coarse grid, free to modify."""
    return coarse


@pytest.fixture(scope="session")
def paper_scenario() -> Scenario:
    return coarse()


@pytest.fixture(scope="session")
def paper_env(paper_scenario):
    return build_environment(paper_scenario)
