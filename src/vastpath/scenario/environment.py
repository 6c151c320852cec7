"""The ``[environment]``, ``[obstacles]`` and ``[forecast]`` sections: where the terrain,
visibility and wind fields come from, the obstacle thresholds, forecast-aware weather."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, model_validator

from vastpath.scenario.base import Finite, NonNegative, Positive, Seed, Strict


class Feature(Strict):
    """A planted feature: a smooth arc-shaped band at ``range_km`` around ``bearing_deg``.

    ``value`` is the field's value at the feature's core (a peak for elevation and wind, a
    minimum for visibility). Bearing is clockwise from north, degrees.
    """

    range_km: NonNegative
    bearing_deg: Finite
    arc_deg: Annotated[float, Field(strict=True, gt=0, le=360)] = 360.0
    width_km: Positive = 20.0
    value: Finite


class SyntheticField(Strict):
    """Seeded synthetic field: spatially correlated background plus planted features."""

    source: Literal["synthetic"] = "synthetic"
    seed: Seed = 0
    mean: Finite
    std: NonNegative
    # bounded by the Earth; against the resolution and radius see vastpath.env.fields
    correlation_km: Annotated[float, Field(strict=True, gt=0, le=40_000, allow_inf_nan=False)] = (
        50.0
    )
    min: Finite | None = None
    max: Finite | None = None
    features: list[Feature] = Field(default_factory=list, max_length=1000)
    # wind only: the direction the wind blows from (deg clockwise from north; unset 270, from
    # the west) and the std of its smooth seeded perturbation (vastpath.env.fields.wind_uv)
    direction_deg: Finite | None = None
    direction_std_deg: NonNegative | None = None


class RasterField(Strict):
    """A field read from a file (GeoTIFF DEM, NetCDF or GRIB weather)."""

    source: Literal["file"] = "file"
    path: Path
    variable: str | None = None
    u_variable: str | None = None
    v_variable: str | None = None
    units: str | None = None
    # airspace cells the file does not cover: no-fly (a full-column obstacle) or an error
    outside: Literal["no-fly", "refuse"] = "no-fly"


FieldSource = Annotated[SyntheticField | RasterField, Field(discriminator="source")]


class EnvironmentSettings(Strict):
    """Terrain elevation (m), visibility (km) and wind speed (m/s) on a regular grid."""

    # the grid's cell count is checked against limits.max_cells before it is built
    resolution_km: Annotated[float, Field(strict=True, gt=0, le=100, allow_inf_nan=False)] = 1.5
    elevation: FieldSource
    visibility: FieldSource
    wind: FieldSource


class ObstacleThresholds(Strict):
    """Obstacle-factor thresholds: a cell is an obstacle above / below these (Sec. 3.2.1)."""

    elevation_m: Annotated[float, Field(strict=True, gt=0, le=9000, allow_inf_nan=False)] = 5200.0
    visibility_km: Annotated[float, Field(strict=True, ge=0, le=100, allow_inf_nan=False)] = 0.8
    wind_ms: Annotated[float, Field(strict=True, gt=0, le=150, allow_inf_nan=False)] = 25.0


class Forecast(Strict):
    """Forecast-aware weather (vastpath addition): a weather file with a time axis is read per
    ring at the forecast valid when the UAV is expected there (``uav.cruise_speed_ms``), not
    as the worst case over time. ``departure`` (ISO 8601) defaults to the file's first time."""

    departure: str | None = None

    @model_validator(mode="after")
    def _check(self) -> Forecast:
        if self.departure is not None:
            import numpy as np

            try:
                np.datetime64(self.departure)
            except ValueError:
                raise ValueError(f"departure {self.departure!r} is not an ISO 8601 time") from None
        return self
