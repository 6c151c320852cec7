"""The typed environment of a scenario, built once and shared by every stage.

:class:`Environment` bundles what both layers read: the Dataset of grids, the bilinear terrain
surface, the obstacle cylinders, the geo frame, the vehicle limits and the start and target in
3D, checked against the terrain, the Eq. 28 band and the obstacles.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from vastpath.env.build import build_environment
from vastpath.env.frame import Frame
from vastpath.env.obstacles import Cylinders, cylinders_from_mask, point_clearance_km
from vastpath.env.terrain import TerrainGrid
from vastpath.errors import InputError
from vastpath.scenario import Scenario
from vastpath.vehicle import VehicleLimits


@dataclass(frozen=True)
class Environment:
    """A scenario's airspace: grids (``dataset``), terrain, cylinders, frame, limits, ends."""

    scenario: Scenario
    dataset: xr.Dataset = field(repr=False)
    terrain: TerrainGrid = field(repr=False)
    cylinders: Cylinders = field(repr=False)
    frame: Frame | None
    vehicle: VehicleLimits
    start: np.ndarray
    target: np.ndarray

    @property
    def radius_km(self) -> float:
        return float(self.dataset.attrs["radius_km"])

    @property
    def resolution_km(self) -> float:
        return float(self.dataset.attrs["resolution_km"])

    def to_latlon(self, xy_km: np.ndarray) -> np.ndarray | None:
        """``(lat, lon)`` of local points ``(P, 2)``, None when not geo-referenced."""
        if self.frame is None:
            return None
        lat, lon = self.frame.to_latlon(xy_km[:, 0], xy_km[:, 1])
        return np.stack([lat, lon], axis=-1)


def _end_point(
    name: str, xy: np.ndarray, alt: float | None, terrain: TerrainGrid, vehicle: VehicleLimits,
    cylinders: Cylinders,
) -> np.ndarray:  # fmt: skip
    """The fixed start or target in 3D, checked against the terrain, band and obstacles."""
    field_name = f"airspace.{name}_km"
    h_f = float(terrain(xy[0], xy[1]))
    lo, hi = (float(v) for v in vehicle.band.limits(np.asarray(h_f)))
    z = lo if alt is None else float(alt)
    if z < h_f:
        raise InputError(
            f"airspace.{name}_alt_m", f"{z:.0f} m is below the terrain there ({h_f:.0f} m)"
        )
    if not lo <= z <= hi:
        raise InputError(
            f"airspace.{name}_alt_m" if alt is not None else field_name,
            f"altitude {z:.0f} m is outside the Eq. 28 band there ({lo:.0f} to {hi:.0f} m)",
        )
    p = np.array([xy[0], xy[1], z])
    d = point_clearance_km(p, cylinders)
    if np.any(d <= 0):
        k = int(np.argmin(d))
        raise InputError(
            field_name,
            f"({xy[0]:.1f}, {xy[1]:.1f}) km lies inside an obstacle "
            f"({cylinders.cause[k]} cylinder of radius {cylinders.radius_km[k]:.2f} km)",
        )
    return p


def prepare_environment(scenario: Scenario, dataset: xr.Dataset | None = None) -> Environment:
    """Build (or take ``dataset``, already built for this scenario) the environment once."""
    ds = build_environment(scenario) if dataset is None else dataset
    terrain = TerrainGrid.from_dataset(ds)
    cylinders = cylinders_from_mask(ds)
    vehicle = VehicleLimits.from_uav(scenario.uav)
    air = scenario.airspace
    frame = None
    if "target_lat" in ds.attrs:
        frame = Frame(float(ds.attrs["target_lat"]), float(ds.attrs["target_lon"]))
    start_xy = np.array([ds.attrs["start_x_km"], ds.attrs["start_y_km"]], dtype=float)
    start = _end_point("start", start_xy, air.start_alt_m, terrain, vehicle, cylinders)
    target = _end_point("target", np.zeros(2), air.target_alt_m, terrain, vehicle, cylinders)
    return Environment(scenario, ds, terrain, cylinders, frame, vehicle, start, target)
