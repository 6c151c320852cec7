"""The three environmental factors of Sec. 3.2: terrain elevation, visibility and wind speed.

Each factor knows its units, which threshold of ``ObstacleThresholds`` makes a cell an
obstacle factor (Sec. 3.2.1: elevation above, visibility below, wind above) and its physical
lower bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr


@dataclass(frozen=True)
class Factor:
    """One environmental factor of the environment Dataset."""

    name: str
    units: str
    long_name: str
    threshold_field: str
    """Field of :class:`vastpath.scenario.ObstacleThresholds` holding the obstacle threshold."""
    obstacle_above: bool
    """Obstacle where the value exceeds the threshold (else where it falls below it)."""
    floor: float | None
    """Physical lower bound (speeds and distances are not negative), or None."""

    @property
    def threshold_attr(self) -> str:
        """The Dataset attribute holding the threshold (``elevation_threshold_m``)."""
        return f"{self.name}_threshold_{self.threshold_field.split('_')[-1]}"

    def breaks(self, values: np.ndarray, threshold: float) -> np.ndarray:
        """Where ``values`` are obstacle factors for ``threshold`` (strict inequality)."""
        return values > threshold if self.obstacle_above else values < threshold


FACTORS = {
    f.name: f
    for f in (
        Factor("elevation", "m", "terrain elevation", "elevation_m", True, None),
        Factor("visibility", "km", "visibility", "visibility_km", False, 0.0),
        Factor("wind", "m/s", "wind speed", "wind_ms", True, 0.0),
    )
}


def factor_masks(ds: xr.Dataset) -> dict[str, np.ndarray]:
    """Per-factor obstacle masks from the thresholds stored in ``ds.attrs`` (Sec. 3.2.1)."""
    return {
        name: f.breaks(ds[name].values, ds.attrs[f.threshold_attr]) for name, f in FACTORS.items()
    }


def obstacle_factor(ds: xr.Dataset) -> np.ndarray:
    """The obstacle factor of Sec. 3.2.1: a cell is an obstacle where any factor breaks its
    threshold (elevation > th, visibility < th or wind > th)."""
    masks = factor_masks(ds)
    obstacle = masks["elevation"] | masks["visibility"] | masks["wind"]
    return obstacle | ds["no_data"].values if "no_data" in ds else obstacle


def cause_masks(ds: xr.Dataset) -> dict[str, np.ndarray]:
    """Disjoint masks that split the obstacle factor by cause, weather first (visibility, then
    wind, then terrain): a cell that is both terrain and weather obstacle counts as weather,
    whose obstacle fills the whole column; cells outside the data (``no_data``) have the
    cause ``no-data`` (no cylinders: :mod:`vastpath.env.coverage` checks them as cells)."""
    masks = factor_masks(ds)
    outside = ds["no_data"].values if "no_data" in ds else np.zeros_like(masks["wind"])
    visibility = masks["visibility"] & ~outside
    wind = masks["wind"] & ~visibility & ~outside
    causes = {
        "elevation": masks["elevation"] & ~visibility & ~wind & ~outside,
        "visibility": visibility,
        "wind": wind,
    }
    return causes | {"no-data": outside} if outside.any() else causes
