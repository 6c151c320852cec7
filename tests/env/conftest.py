"""Fixtures for the environment tests: the paper scenario on a coarse grid (fast)."""

import pytest

from vastpath.env.build import build_dataset
from vastpath.scenario import Feature, Scenario, builtin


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
    return build_dataset(paper_scenario)


@pytest.fixture(scope="session")
def planted_env():
    """The paper airspace with walls of every cause planted here (independent of the TOML's
    tuning), one terrain wall crossed by a wind wall."""
    s = coarse()
    env = s.environment
    env.elevation.features = [
        Feature(range_km=250.0, bearing_deg=300.0, arc_deg=60.0, width_km=30.0, value=7000.0),
        Feature(range_km=450.0, bearing_deg=90.0, arc_deg=40.0, width_km=30.0, value=6500.0),
    ]
    env.visibility.features = [
        Feature(range_km=120.0, bearing_deg=180.0, arc_deg=80.0, width_km=20.0, value=0.3)
    ]
    env.wind.features = [  # crosses the 450 km terrain wall
        Feature(range_km=450.0, bearing_deg=110.0, arc_deg=40.0, width_km=20.0, value=35.0)
    ]
    return build_dataset(s)
