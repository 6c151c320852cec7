"""The whole scenario: every section, and its TOML text."""

from __future__ import annotations

import tomli_w
from pydantic import Field

from vastpath.scenario.airspace import Airspace
from vastpath.scenario.base import Strict
from vastpath.scenario.environment import Environment, Forecast, Obstacles
from vastpath.scenario.limits import Limits
from vastpath.scenario.map import Decomposition, Probability
from vastpath.scenario.planners import UAV, Planner
from vastpath.scenario.zones import Geofence, Zone


class Scenario(Strict):
    """A whole planning scenario."""

    name: str = "scenario"
    description: str = ""
    airspace: Airspace
    environment: Environment
    obstacles: Obstacles = Field(default_factory=Obstacles)
    decomposition: Decomposition = Field(default_factory=Decomposition)
    probability: Probability = Field(default_factory=Probability)
    uav: UAV = Field(default_factory=UAV)
    planner: Planner = Field(default_factory=Planner)
    forecast: Forecast | None = None
    zones: list[Zone] = Field(default_factory=list, max_length=10_000)
    geofence: Geofence | None = None
    limits: Limits | None = None

    def to_toml(self) -> str:
        """The scenario as TOML text that :func:`loads` reads back to an equal scenario."""
        return tomli_w.dumps(self.model_dump(mode="json", exclude_none=True))
