"""Scenario model: a validated TOML file that fixes airspace, environment, map and planners.

Every field is checked by pydantic; a bad value raises :class:`vastpath.errors.InputError`
naming the field (``airspace.start_km``) and the problem, in one line. One module per section
(``airspace``, ``environment``, ``map``, ``planners``, ``zones``, ``geo``, ``limits``), the
whole model (``model``), reading (``loading``) and the error formatter (``validation``); every
name is re-exported here (``vastpath.scenario.Scenario``).
"""

from vastpath.scenario.airspace import Airspace
from vastpath.scenario.base import (
    Finite,
    Fraction,
    ModelT,
    NonNegative,
    Point2,
    Positive,
    Seed,
    Strict,
    Vertices,
)
from vastpath.scenario.environment import (
    EnvironmentSettings,
    Feature,
    FieldSource,
    Forecast,
    ObstacleThresholds,
    RasterField,
    SyntheticField,
)
from vastpath.scenario.geo import LatLon, LatLonVertices, check_latlon
from vastpath.scenario.limits import LIMITS, SizeLimits, check_work, limit
from vastpath.scenario.loading import (
    builtin,
    builtin_names,
    from_dict,
    load,
    loads,
    read_toml,
    resolve,
)
from vastpath.scenario.map import Decomposition, Probability
from vastpath.scenario.model import Scenario
from vastpath.scenario.planners import UAV, HeadingSettings, PlannerSettings, RouteSettings
from vastpath.scenario.renamed import RENAMED, renamed
from vastpath.scenario.validation import validated
from vastpath.scenario.zones import GeofenceSettings, RallyPoint, Zone

__all__ = [
    "LIMITS",
    "RENAMED",
    "UAV",
    "Airspace",
    "Decomposition",
    "EnvironmentSettings",
    "Feature",
    "FieldSource",
    "Finite",
    "Forecast",
    "Fraction",
    "GeofenceSettings",
    "HeadingSettings",
    "LatLon",
    "LatLonVertices",
    "ModelT",
    "NonNegative",
    "ObstacleThresholds",
    "PlannerSettings",
    "Point2",
    "Positive",
    "Probability",
    "RallyPoint",
    "RasterField",
    "RouteSettings",
    "Scenario",
    "Seed",
    "SizeLimits",
    "Strict",
    "SyntheticField",
    "Vertices",
    "Zone",
    "builtin",
    "builtin_names",
    "check_latlon",
    "check_work",
    "from_dict",
    "limit",
    "load",
    "loads",
    "read_toml",
    "renamed",
    "resolve",
    "validated",
]
