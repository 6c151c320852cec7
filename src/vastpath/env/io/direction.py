"""The wind's direction from a file's u / v components, on the local grid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vastpath.env.frame import Frame
from vastpath.env.io.grid import raster_crs, spatial_dims
from vastpath.env.io.opening import open_raster, reading
from vastpath.env.io.resample import sample
from vastpath.env.io.units import unit_factor
from vastpath.env.io.variables import select
from vastpath.scenario import RasterField

NORTH_STEP_DEG = 1e-3
"""Latitude step that finds true north in the local frame (the grid's convergence)."""


def read_wind_direction(
    src: RasterField, x_km: np.ndarray, y_km: np.ndarray, frame: Frame
) -> np.ndarray | None:
    """Where the wind blows from (deg clockwise from the local frame's north) on the grid
    ``(len(y_km), len(x_km))``; None when the file gives a speed, not u / v components.

    The components are read as eastward and northward (CF ``eastward_wind`` /
    ``northward_wind``, earth-relative GRIB), each resampled as :func:`read_field` resamples
    the speed; over several times or levels each cell takes the step of the largest speed
    there (the step of the worst case the speed grid holds). The direction is turned from
    true north to the local frame's north, which differ away from the target by the
    azimuthal-equidistant grid's convergence. NaN where both components are zero.
    """
    field = "environment.wind"
    gx, gy = np.meshgrid(np.asarray(x_km, dtype=float), np.asarray(y_km, dtype=float))
    path = Path(src.path)
    with reading(path, field), open_raster(path, field) as ds:
        arrays = select(ds, src, "wind", field)
        if arrays is None or len(arrays) != 2:
            return None
        xdim, ydim = spatial_dims(arrays[0], src.path, field)
        crs = raster_crs(arrays[0], src.path, field)
        _, factor, _ = unit_factor(arrays[0], src, "wind", field)
        extra = [d for d in arrays[0].dims if d not in (xdim, ydim)]
        best = np.full(gx.shape, -1.0)
        east, north = np.zeros(gx.shape), np.zeros(gx.shape)
        for index in np.ndindex(*(arrays[0].sizes[d] for d in extra)):
            at = dict(zip(extra, index, strict=True))
            u, v = (sample(a.isel(at).transpose(ydim, xdim), crs, frame, gx, gy,
                           factor=factor).values for a in arrays)  # fmt: skip
            speed = np.hypot(u, v)
            take = speed > best
            best = np.where(take, speed, best)
            east, north = np.where(take, u, east), np.where(take, v, north)
    lat, lon = frame.to_latlon(gx, gy)
    nx, ny = frame.from_latlon(np.minimum(lat + NORTH_STEP_DEG, 90.0), lon)
    convergence = np.degrees(np.arctan2(nx - gx, ny - gy))  # true north's local bearing
    theta = (np.degrees(np.arctan2(-east, -north)) + convergence) % 360.0
    return np.where(best > 0, theta, np.nan)
