"""The typed environment of a scenario, built once and shared by every stage.

:class:`Environment` bundles what both layers read: the Dataset of grids, the bilinear terrain
surface, the obstacle cylinders (from the obstacle-factor cells, and the scenario's cylinder
zones), the polygonal zones, the geofence and the data coverage, the geo frame, the vehicle
limits and the start and target in 3D, checked against the terrain and the Eq. 28 band (ends
blocked by an obstacle, a zone, the fence or the coverage: :mod:`vastpath.env.ends`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from vastpath.env.coverage import Coverage
from vastpath.env.forecast import forecast_dataset
from vastpath.env.frame import Frame
from vastpath.env.keep_in import KeepIn
from vastpath.env.obstacles import Cylinders, cylinders_from_mask
from vastpath.env.terrain import TerrainGrid
from vastpath.env.zones import Geofence, Prisms
from vastpath.errors import InputError
from vastpath.scenario import Scenario, Zone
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
    prisms: Prisms = field(default_factory=lambda: Prisms.from_polygons([], [], [], [], []),
                           repr=False)  # fmt: skip
    geofence: Geofence | None = None
    keep_in: KeepIn | None = field(default=None, repr=False)
    """Where waypoints may lie (None: anywhere in the disc), :mod:`vastpath.env.keep_in`."""
    coverage: Coverage | None = field(default=None, repr=False)
    """The cells the data covers (None: all), :mod:`vastpath.env.coverage`."""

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
    agl: float | None = None,
) -> np.ndarray:  # fmt: skip
    """The fixed start or target in 3D, checked against the terrain and the band;
    ``alt`` is above sea level, ``agl`` above the terrain there (``alt`` wins: a replan sets
    it on a copy of the scenario)."""
    field_name = f"airspace.{name}_km"
    h_f = float(terrain(xy[0], xy[1]))
    lo, hi = (float(v) for v in vehicle.band.limits(np.asarray(h_f)))
    by_agl = alt is None and agl is not None
    alt_field = f"airspace.{name}_agl_m" if by_agl else f"airspace.{name}_alt_m"
    if by_agl:
        alt = h_f + float(agl)
    z = lo if alt is None else float(alt)
    if z < h_f:
        raise InputError(alt_field, f"{z:.0f} m is below the terrain there ({h_f:.0f} m)")
    if not lo <= z <= hi:
        raise InputError(
            alt_field if alt is not None else field_name,
            f"altitude {z:.0f} m is outside the Eq. 28 band there ({lo:.0f} to {hi:.0f} m)",
        )
    return np.array([xy[0], xy[1], z])


def prepare_environment(scenario: Scenario, dataset: xr.Dataset | None = None) -> Environment:
    """Build (or take ``dataset``, already built for this scenario) the environment once."""
    ds = forecast_dataset(scenario) if dataset is None else dataset  # worst case if none
    terrain = TerrainGrid.from_dataset(ds)
    vehicle = VehicleLimits.from_uav(scenario.uav)
    air = scenario.airspace
    frame = None
    if "target_lat" in ds.attrs:
        frame = Frame(float(ds.attrs["target_lat"]), float(ds.attrs["target_lon"]))
    cylinders, prisms, fence = constraints(scenario, cylinders_from_mask(ds), frame)
    start_xy = np.array([ds.attrs["start_x_km"], ds.attrs["start_y_km"]], dtype=float)
    start = _end_point("start", start_xy, air.start_alt_m, terrain, vehicle, air.start_agl_m)
    target = _end_point("target", np.zeros(2), air.target_alt_m, terrain, vehicle,
                        air.target_agl_m)  # fmt: skip
    return Environment(scenario, ds, terrain, cylinders, frame, vehicle, start, target, prisms,
                       fence, KeepIn.of(ds, fence), Coverage.of(ds))  # fmt: skip


def constraints(
    scenario: Scenario, grid_cylinders: Cylinders, frame: Frame | None
) -> tuple[Cylinders, Prisms, Geofence | None]:
    """The constraint objects of ``scenario``: the obstacle cylinders of its grids
    (``grid_cylinders``) followed by its cylinder zones, its polygon zones as prisms, and its
    geofence (None without one). Every command builds them here, so each checks the same set."""
    zone_cylinders, prisms = _zones(scenario.zones, frame)
    fence = None
    if scenario.geofence is not None:
        g = scenario.geofence
        fence = Geofence.from_vertices(_local(g.vertices_km, g.vertices_latlon, frame, "geofence"))
    return Cylinders.concat(grid_cylinders, zone_cylinders), prisms, fence


def _local(
    km: list | None, latlon: list | None, frame: Frame | None, field: str
) -> np.ndarray:
    """Points ``(P, 2)`` in the local frame from local km or lat/lon."""
    if km is not None:
        return np.asarray(km, dtype=float).reshape(-1, 2)
    if frame is None:
        raise InputError(field, "lat/lon needs a geo-referenced scenario (airspace.target_latlon)")
    ll = np.asarray(latlon, dtype=float).reshape(-1, 2)
    x, y = frame.from_latlon(ll[:, 0], ll[:, 1])
    return np.column_stack([x, y])


def _zones(zones: list[Zone], frame: Frame | None) -> tuple[Cylinders, Prisms]:
    """The scenario's zones as exact cylinders (cause ``zone``) and polygonal prisms."""
    cyl: dict[str, list] = {k: [] for k in ("xy", "r", "top", "bottom", "margin", "name")}
    polys: dict[str, list] = {k: [] for k in ("v", "bottom", "top", "margin", "name")}
    for i, z in enumerate(zones):
        bottom = -np.inf if z.floor_m is None else z.floor_m
        top = np.inf if z.ceiling_m is None else z.ceiling_m
        margin = np.nan if z.margin_m is None else z.margin_m / 1e3
        name = z.name or f"zone {i}"
        if z.kind == "cylinder":
            cyl["xy"].append(_local(z.center_km, z.center_latlon, frame, f"zones[{i}]")[0])
            for key, value in (("r", z.radius_m / 1e3), ("top", top), ("bottom", bottom),
                               ("margin", margin), ("name", name)):  # fmt: skip
                cyl[key].append(value)
        else:
            polys["v"].append(_local(z.vertices_km, z.vertices_latlon, frame, f"zones[{i}]"))
            for key, value in (("bottom", bottom), ("top", top), ("margin", margin),
                               ("name", name)):  # fmt: skip
                polys[key].append(value)
    cylinders = Cylinders(np.reshape(cyl["xy"], (-1, 2)), cyl["r"], cyl["top"],
                          ["zone"] * len(cyl["r"]), cyl["bottom"], cyl["margin"], cyl["name"])
    prisms = Prisms.from_polygons(polys["v"], polys["bottom"], polys["top"], polys["margin"],
                                  polys["name"])  # fmt: skip
    return cylinders, prisms
