"""The environment of a scenario: elevation, visibility, wind and obstacle-factor grids.

One ``xarray.Dataset`` on a square grid of cell centres covering the airspace
``[-R, R]^2`` in the target-centred local frame (x east, y north, km), with the obstacle
factor of Sec. 3.2.1: a cell is an obstacle where elevation, visibility or wind breaks its
threshold.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from xarray.indexes import PandasIndex

from vastpath.atomic import atomic_path
from vastpath.env.factors import FACTORS, factor_masks, obstacle_factor
from vastpath.env.fields import check_correlation, synthetic_field, wind_direction_deg
from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.scenario import LIMITS, ObstacleThresholds, Scenario, SyntheticField, limit

__all__ = [
    "FRAME",
    "build_dataset",
    "check_scenario_sizes",
    "check_sizes",
    "environment_dataset",
    "factor_masks",
    "grid_axis_km",
    "read_environment",
    "wind_from_deg",
    "write_environment",
]

FRAME = "local km, target at origin, x east, y north"

MAX_CELLS = LIMITS["max_cells"]
"""Default largest grid built (``limits.max_cells`` or ``VASTPATH_MAX_CELLS`` override it): the
environment needs ~25 bytes per cell, environment plus layer-1 map ~75 (measured), so 1e7
cells peak under 1 GB."""

COARSEST_KM = 100.0
"""The largest ``environment.resolution_km`` the scenario model accepts."""


def axis_cells(radius_km: float, resolution_km: float) -> int:
    """The cell count per axis of :func:`grid_axis_km`, computed without allocating."""
    return max(1, math.ceil(2.0 * radius_km / resolution_km - 1e-9))


def grid_axis_km(
    radius_km: float, resolution_km: float, max_cells: int | None = MAX_CELLS
) -> np.ndarray:
    """Ascending cell centres, symmetric about 0, whose cells cover ``[-R, R]``:
    ``n = ceil(2 R / resolution)`` cells of width ``resolution``. An ``n x n`` grid above
    ``max_cells`` (None: no limit) is refused before the axis is built."""
    n = axis_cells(radius_km, resolution_km)
    if max_cells is not None and n * n > max_cells:
        raise InputError("environment.resolution_km", _too_many(n, resolution_km, radius_km,
                                                                 max_cells))  # fmt: skip
    return (np.arange(n) - 0.5 * (n - 1)) * resolution_km


def _too_many(n: int, res: float, radius: float, cap: int) -> str:
    return (f"{res:g} km over radius {radius:g} km gives {n:,} x {n:,} cells, more than "
            f"limits.max_cells {cap:,}; use a coarser resolution (or set [limits] max_cells "
            "or VASTPATH_MAX_CELLS to allow more)")  # fmt: skip


def check_sizes(scenario: Scenario, radius_km: float) -> None:
    """Refuse, from the settings alone, a grid above ``limits.max_cells`` (naming
    ``airspace.radius_km`` when even the coarsest resolution is too fine for it) and a ring
    decomposition that could give more than ``limits.max_subregions`` sub-regions (rings no
    narrower than a cell or ``min_ring_km``, split at ``max_ring_km``; halved when the
    corridor may adapt to finer rings)."""
    res = scenario.environment.resolution_km
    cap = limit(scenario, "max_cells")
    n = axis_cells(radius_km, res)
    if n * n > cap:
        field = "environment.resolution_km"
        if axis_cells(radius_km, COARSEST_KM) ** 2 > cap:
            field = "airspace.radius_km"
        raise InputError(field, _too_many(n, res, radius_km, cap))
    for kind in FACTORS:
        src = getattr(scenario.environment, kind)
        if isinstance(src, SyntheticField):
            check_correlation(src, kind, radius_km, cap)
    dec, planner = scenario.decomposition, scenario.planner
    shrink = 2.0 if planner.passable_corridor and planner.adapt_corridor else 1.0
    rings = (math.ceil(radius_km / max(dec.min_ring_km / shrink, res))
             + math.ceil(radius_km / (dec.max_ring_km / shrink)) + 1)  # fmt: skip
    last = dec.sectors[-1]
    subregions = sum(dec.sectors[:rings]) + max(0, rings - len(dec.sectors)) * last
    sub_cap = limit(scenario, "max_subregions")
    if subregions > sub_cap:
        field = "decomposition.max_ring_km"
        if radius_km / max(dec.min_ring_km / shrink, res) > radius_km / (dec.max_ring_km / shrink):
            field = "decomposition.min_ring_km"
        raise InputError(
            field,
            f"rings of {dec.min_ring_km:g}..{dec.max_ring_km:g} km over radius {radius_km:g} km "
            f"could give up to {rings:,} rings and {subregions:,} sub-regions, more than "
            f"limits.max_subregions {sub_cap:,} (set [limits] max_subregions or "
            "VASTPATH_MAX_SUBREGIONS to allow more)",
        )


def check_scenario_sizes(scenario: Scenario) -> None:
    """:func:`check_sizes` at the scenario's radius (the start distance when unset)."""
    start, _ = _start_and_frame(scenario)
    check_sizes(scenario, scenario.airspace.radius_km or float(np.hypot(*start)))


def _start_and_frame(scenario: Scenario) -> tuple[np.ndarray, Frame | None]:
    air = scenario.airspace
    frame = Frame(*air.target_latlon) if air.target_latlon is not None else None
    if air.start_km is not None:
        return np.asarray(air.start_km, dtype=float), frame
    x, y = frame.from_latlon(np.asarray(air.start_latlon[0]), np.asarray(air.start_latlon[1]))
    return np.array([float(x), float(y)]), frame


def _field(
    scenario: Scenario, kind: str, x_km: np.ndarray, y_km: np.ndarray, frame: Frame | None
) -> np.ndarray:
    src = getattr(scenario.environment, kind)
    factor = FACTORS[kind]
    if isinstance(src, SyntheticField):
        threshold = getattr(scenario.obstacles, factor.threshold_field)
        return synthetic_field(src, factor, threshold, x_km, y_km)
    from vastpath.env.io import read_field  # its readers import rioxarray, cfgrib, pint lazily

    grid = read_field(src, kind, x_km, y_km, frame)
    if not np.ma.isMaskedArray(grid):
        grid = np.asarray(grid)
    if grid.shape != (len(y_km), len(x_km)):
        raise InputError(
            f"environment.{kind}.path",
            f"reader returned a {grid.shape} grid, expected {(len(y_km), len(x_km))}",
        )
    return grid


def environment_dataset(
    x_km: np.ndarray,
    y_km: np.ndarray,
    grids: dict[str, np.ndarray],
    obstacles: ObstacleThresholds,
    start_km: tuple[float, float],
    radius_km: float,
    attrs: dict[str, float | str] | None = None,
    no_data: np.ndarray | None = None,
    wind_from: np.ndarray | None = None,
) -> xr.Dataset:
    """Assemble the environment Dataset from grids ``(len(y), len(x))`` keyed by factor name,
    adding the obstacle factor of Sec. 3.2.1 and the attributes of :func:`build_dataset`;
    ``no_data`` marks the cells no raster covers (no-fly, part of the obstacle factor);
    ``wind_from`` (deg clockwise from north, NaN: unknown) adds the wind's east and north
    components ``wind_u = -s sin(theta)``, ``wind_v = -s cos(theta)`` of the speed s.
    Also handy for hand-made environments in tests."""
    x_km, y_km = np.asarray(x_km, dtype=float), np.asarray(y_km, dtype=float)
    all_attrs: dict[str, float | str] = {
        "resolution_km": float(x_km[1] - x_km[0]) if len(x_km) > 1 else float(2 * radius_km),
        "radius_km": float(radius_km),
        "start_x_km": float(start_km[0]),
        "start_y_km": float(start_km[1]),
        "frame": FRAME,
    }
    for factor in FACTORS.values():
        all_attrs[factor.threshold_attr] = getattr(obstacles, factor.threshold_field)
    all_attrs.update(attrs or {})
    # Variables built with fastpath from plain ndarrays and indexes from pandas indexes:
    # xarray's generic path probes every raw array for dask.array, pint, ... types, importing
    # them (~0.6 s) though nothing is chunked.
    data = {
        kind: _variable(("y", "x"), grids[kind], {"units": f.units, "long_name": f.long_name})
        for kind, f in FACTORS.items()
    }
    axes = {
        "x": _variable(("x",), x_km, {"units": "km", "long_name": "east of target"}),
        "y": _variable(("y",), y_km, {"units": "km", "long_name": "north of target"}),
    }
    indexes = {k: PandasIndex(pd.Index(v.values), k) for k, v in axes.items()}
    if no_data is not None:
        data["no_data"] = _variable(("y", "x"), np.asarray(no_data, dtype=bool),
                                    {"long_name": "outside the data (no-fly)", "units": "1"})
    if wind_from is not None:
        theta = np.radians(np.asarray(wind_from, dtype=float))
        speed = np.asarray(grids["wind"], dtype=float)
        for name, part, axis in (("wind_u", np.sin, "east"), ("wind_v", np.cos, "north")):
            attrs_uv = {"units": "m/s", "long_name": f"wind towards {axis}"}
            data[name] = _variable(("y", "x"), -speed * part(theta), attrs_uv)
    ds = xr.Dataset(data, coords=xr.Coordinates(axes, indexes=indexes), attrs=all_attrs)
    ds["obstacle"] = _variable(
        ("y", "x"),
        obstacle_factor(ds),
        {"long_name": "obstacle factor (Sec. 3.2.1)", "units": "1"},
    )
    return ds


def _variable(dims: tuple[str, ...], values: np.ndarray, attrs: dict[str, str]) -> xr.Variable:
    """An in-memory variable of ``values`` (as an ndarray) without xarray's duck-array probe."""
    return xr.Variable(dims, np.asarray(values), attrs, fastpath=True)


def build_dataset(scenario: Scenario) -> xr.Dataset:
    """Grids of the scenario's airspace: elevation [m], visibility [km], wind [m/s] and the
    boolean obstacle factor (elevation > th | visibility < th | wind > th, Sec. 3.2.1).

    Coordinates ``x``, ``y`` are cell centres in km (:func:`grid_axis_km`) over the square
    ``[-R, R]^2``, R the airspace radius (the start distance when unset). ``attrs`` hold the
    resolution, radius, start, thresholds, frame and, if geo-referenced, the target lat/lon.
    """
    start, frame = _start_and_frame(scenario)
    radius = scenario.airspace.radius_km or float(np.hypot(*start))
    if np.hypot(*start) > radius:
        raise InputError("airspace.start_latlon", f"start lies outside radius_km {radius}")
    res = scenario.environment.resolution_km
    check_sizes(scenario, radius)  # before anything is allocated
    x = grid_axis_km(radius, res, limit(scenario, "max_cells"))
    attrs: dict[str, float | str] = {"resolution_km": res, "scenario": scenario.name}
    if frame is not None:
        attrs["target_lat"], attrs["target_lon"] = frame.target_lat, frame.target_lon
    grids = {kind: _field(scenario, kind, x, x, frame) for kind in FACTORS}
    # cells some raster does not cover are no-fly (RasterField.outside)
    no_data = np.zeros((len(x), len(x)), dtype=bool)
    for kind, grid in grids.items():
        if np.ma.isMaskedArray(grid):
            no_data |= np.ma.getmaskarray(grid)
            grids[kind] = np.ma.getdata(grid)
    wind_from = _wind_from(scenario, x, frame)
    return environment_dataset(x, x, grids, scenario.obstacles, start, radius, attrs,
                               no_data if no_data.any() else None, wind_from)  # fmt: skip


def _wind_from(scenario: Scenario, x_km: np.ndarray, frame: Frame | None) -> np.ndarray:
    """Where the wind blows from on the grid: the synthetic direction field, or a file's u / v
    components; NaN (unknown: flown as a head wind, :mod:`vastpath.flight`) for a file that
    gives only a speed."""
    wind = scenario.environment.wind
    if isinstance(wind, SyntheticField):
        return wind_direction_deg(wind, x_km, x_km)
    from vastpath.env.io import read_wind_direction

    theta = None if frame is None else read_wind_direction(wind, x_km, x_km, frame)
    return np.full((len(x_km), len(x_km)), np.nan) if theta is None else theta


def wind_from_deg(ds: xr.Dataset) -> np.ndarray | None:
    """Where the wind of ``ds`` blows from (deg clockwise from north; NaN where unknown or
    calm), None when ``ds`` has no wind components: what a rebuilt environment passes on."""
    if "wind_u" not in ds:
        return None
    u, v = ds["wind_u"].values, ds["wind_v"].values
    calm = (u == 0) & (v == 0)
    return np.where(calm, np.nan, np.degrees(np.arctan2(-u, -v)))


def write_environment(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write ``ds`` as NetCDF-4 (h5netcdf engine), atomically; the bool mask as uint8 0/1."""
    out = ds.copy()
    out["obstacle"] = ds["obstacle"].astype(np.uint8)
    out["obstacle"].attrs.update(
        ds["obstacle"].attrs, flag_values="0 1", flag_meanings="free obstacle"
    )
    if "no_data" in ds:
        out["no_data"] = ds["no_data"].astype(np.uint8)
        out["no_data"].attrs.update(ds["no_data"].attrs, flag_values="0 1",
                                    flag_meanings="covered outside")  # fmt: skip
    with atomic_path(path) as tmp:
        out.to_netcdf(tmp, engine="h5netcdf")
    return Path(path)


def read_environment(path: str | os.PathLike[str]) -> xr.Dataset:
    """Read a file written by :func:`write_environment` (the obstacle mask back to bool)."""
    try:
        with xr.open_dataset(path, engine="h5netcdf") as f:
            ds = f.load()
    except (OSError, ValueError) as err:
        raise InputError(str(path), f"cannot be read as an environment ({err})") from None
    missing = sorted({*FACTORS, "obstacle"} - set(ds.data_vars))
    if missing:
        raise InputError(str(path), f"is not an environment file (no {', '.join(missing)})")
    for name in ("obstacle", "no_data"):
        if name in ds:
            flags = ds[name]
            attrs = {k: v for k, v in flags.attrs.items()
                     if k not in ("flag_values", "flag_meanings")}  # fmt: skip
            ds[name] = (flags.dims, flags.values != 0, attrs)
    return ds
