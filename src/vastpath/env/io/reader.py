"""The reader: a raster field onto the local grid by the rules of :mod:`vastpath.env.io`."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from pyproj import CRS
from scipy import ndimage

from vastpath.env.frame import Frame
from vastpath.env.io.grid import raster_crs, spatial_dims, with_spatial_dims
from vastpath.env.io.opening import open_raster, reading
from vastpath.env.io.resample import sample
from vastpath.env.io.units import BASE_NAMES, BASE_UNITS, check_range, unit_factor
from vastpath.env.io.variables import select
from vastpath.errors import InputError
from vastpath.scenario import RasterField

MAX_MISSING = 0.05
"""Largest fraction of the source pixels over the airspace that may be nodata / NaN."""

MAX_UNCOVERED = 0.9
"""Largest share of the airspace a raster may leave uncovered (those cells are no-fly)."""

DEFAULTS = {"visibility": 10.0, "wind": 5.0}
"""Constant fallback (base unit) for a weather file that lacks the field."""


class DataWarning(UserWarning):
    """A data file lacks something and a stated default was used instead."""


@dataclass(frozen=True)
class SourceField:
    """A field on its source grid: lazy 2D array ``(y, x)`` in the file's unit (``factor``
    converts it to the base unit; applied in float64 after block-averaging, so a float32
    raster is neither copied to float64 whole nor rounded), CRS, unit name, and whether the
    unit was assumed (no tag in the file, none in the scenario)."""

    data: xr.DataArray
    crs: CRS
    unit: str
    factor: float = 1.0
    assumed: bool = False


def source_field(ds: xr.Dataset, src: RasterField, kind: str, field: str) -> SourceField | None:
    """The field of an open file in base units on its own grid; None if the file lacks it."""
    arrays = select(ds, src, kind, field)
    if arrays is None:
        return None
    arrays = [with_spatial_dims(a, src.path, field) for a in arrays]
    first = arrays[0]
    xdim, ydim = spatial_dims(first, src.path, field)
    crs = raster_crs(first, src.path, field)
    unit, factor, assumed = unit_factor(first, src, kind, field)
    da = np.hypot(*arrays) if len(arrays) == 2 else first  # the factor: after block means
    extra = [d for d in da.dims if d not in (xdim, ydim)]
    many = [d for d in extra if da.sizes[d] > 1]
    if many and kind == "elevation":
        raise InputError(field, f"{src.path} has {da.sizes[many[0]]} {many[0]}s; a DEM needs one")
    if many:  # weather over several times / levels: the worst case per cell
        da = da.min(many) if kind == "visibility" else da.max(many)
    da = da.squeeze([d for d in extra if d not in many], drop=True).transpose(ydim, xdim)
    return SourceField(da, crs, unit, factor, assumed)


def read_field(
    src: RasterField, kind: str, x_km: np.ndarray, y_km: np.ndarray, frame: Frame | None
) -> np.ndarray:
    """``kind`` ("elevation" m, "visibility" km, "wind" m/s) on the local grid, shape
    ``(len(y_km), len(x_km))``, read from ``src.path`` by the rules of the module docstring."""
    field = f"environment.{kind}"
    if frame is None:
        raise InputError(
            "airspace.target_latlon",
            f"a file source ({src.path}) needs a geo-referenced scenario: set target_latlon",
        )
    x_km, y_km = np.asarray(x_km, dtype=float), np.asarray(y_km, dtype=float)
    gx, gy = np.meshgrid(x_km, y_km)
    half = 0.5 * (x_km[1] - x_km[0]) if len(x_km) > 1 else 0.0
    radius = max(np.abs(x_km).max(), np.abs(y_km).max()) + half
    path = Path(src.path)
    with reading(path, field), open_raster(path, field) as ds:
        source = source_field(ds, src, kind, field)
        if source is None:
            return _default(ds, src, kind, field, gx.shape)
        got = sample(source.data, source.crs, frame, gx, gy, radius, source.factor)
    if source.assumed:
        warnings.warn(
            f"{field}: {src.path} has no unit tag; assumed {BASE_NAMES[kind]} "
            f"({BASE_UNITS[kind]}); set units = ... in the scenario if it is another unit",
            DataWarning,
            stacklevel=2,
        )
    airspace = np.hypot(gx, gy) <= radius
    outside = airspace & ~got.inside
    share = outside.sum() / airspace.sum()
    if outside.any() and (src.outside == "refuse" or share > MAX_UNCOVERED):
        lat, lon = frame.to_latlon(gx[outside], gy[outside])
        why = "" if src.outside == "refuse" else f" (more than {MAX_UNCOVERED:.0%})"
        raise InputError(
            field,
            f"{src.path} does not cover the airspace: {share:.1%} of it lies outside the "
            f"raster{why} (uncovered cells span lat {lat.min():.3f}..{lat.max():.3f}, lon "
            f"{lon.min():.3f}..{lon.max():.3f})",
        )
    if got.missing > MAX_MISSING:
        raise InputError(
            field,
            f"{src.path}: {got.missing:.1%} of the raster's pixels over the airspace are "
            f"nodata / NaN (at most {MAX_MISSING:.0%})",
        )
    check_range(got.values, kind, source.unit, field, src.path)
    values = fill_missing(got.values)
    values = np.maximum(values, 0.0) if kind == "elevation" else values
    # cells of the airspace outside the raster: filled from the nearest for the statistics,
    # masked so that the environment makes them no-fly (``outside = "no-fly"``)
    return np.ma.MaskedArray(values, mask=outside) if outside.any() else values


def _default(
    ds: xr.Dataset, src: RasterField, kind: str, field: str, shape: tuple[int, int]
) -> np.ndarray:
    """The constant fallback for a weather file that lacks the field (error for a DEM)."""
    if kind not in DEFAULTS:
        names = [str(v) for v in ds.data_vars]
        raise InputError(field, f"{src.path} has no {kind} variable (has: {names})")
    warnings.warn(
        f"{field}: {src.path} has no {kind} variable; using the constant "
        f"{DEFAULTS[kind]:g} {BASE_UNITS[kind]}",
        DataWarning,
        stacklevel=3,
    )
    return np.full(shape, DEFAULTS[kind])


def fill_missing(values: np.ndarray) -> np.ndarray:
    """Cells left NaN (square-grid corners outside the airspace and the raster) from the
    nearest valid cell."""
    missing = ~np.isfinite(values)
    if not missing.any() or missing.all():
        return values
    _, (ii, jj) = ndimage.distance_transform_edt(missing, return_indices=True)
    return values[ii, jj]


def check_points(
    src: RasterField, kind: str, frame: Frame, points: dict[str, tuple[float, float]]
) -> None:
    """Error naming the first of ``points`` (name -> (lat, lon)) outside the raster."""
    field = f"environment.{kind}"
    path = Path(src.path)
    with reading(path, field), open_raster(path, field) as ds:
        source = source_field(ds, src, kind, field)
        if source is None:
            return
        for name, (lat, lon) in points.items():
            x, y = frame.from_latlon(np.array([lat]), np.array([lon]))
            if not sample(source.data, source.crs, frame, x, y).inside[0]:
                raise InputError(name, f"({lat}, {lon}) lies outside {src.path}")
