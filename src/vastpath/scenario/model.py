"""The whole scenario: every section, and its TOML text."""

from __future__ import annotations

import tomli_w
from pydantic import Field

from vastpath.scenario.airspace import Airspace
from vastpath.scenario.base import Strict
from vastpath.scenario.environment import EnvironmentSettings, Forecast, ObstacleThresholds
from vastpath.scenario.limits import SizeLimits
from vastpath.scenario.map import Decomposition, Probability
from vastpath.scenario.planners import UAV, PlannerSettings
from vastpath.scenario.zones import GeofenceSettings, RallyPoint, Zone


class Scenario(Strict):
    """A whole planning scenario."""

    name: str = "scenario"
    description: str = ""
    airspace: Airspace
    environment: EnvironmentSettings
    obstacles: ObstacleThresholds = Field(default_factory=ObstacleThresholds)
    decomposition: Decomposition = Field(default_factory=Decomposition)
    probability: Probability = Field(default_factory=Probability)
    uav: UAV = Field(default_factory=UAV)
    planner: PlannerSettings = Field(default_factory=PlannerSettings)
    forecast: Forecast | None = None
    zones: list[Zone] = Field(default_factory=list, max_length=10_000)
    geofence: GeofenceSettings | None = None
    rally: list[RallyPoint] = Field(default_factory=list, max_length=1000)
    limits: SizeLimits | None = None

    def to_toml(self) -> str:
        """The scenario as TOML text that :func:`loads` reads back to an equal scenario."""
        return tomli_w.dumps(self.model_dump(mode="json", exclude_none=True))
