"""read_wind_direction: the wind's direction from u / v components of a file, against pyproj's
meridian convergence; the step of the largest speed over a time axis; a speed-only file."""

from __future__ import annotations

import numpy as np
import pyproj
from tests.helpers.rasters import lonlat_grid, netcdf

from vastpath.env.frame import Frame
from vastpath.env.io import read_wind_direction
from vastpath.scenario import RasterField

FRAME = Frame(49.0, -124.0)
AXIS = (np.arange(30) - 14.5) * 2.0  # cells of 2 km over [-30, 30] km
FROM_SOUTH_WEST = float(np.degrees(np.arctan2(-3.0, -4.0)) % 360.0)  # towards (3, 4): 216.87


def convergence() -> np.ndarray:
    """The local bearing of true north at every cell: minus pyproj's meridian convergence."""
    gx, gy = np.meshgrid(AXIS, AXIS)
    lat, lon = FRAME.to_latlon(gx, gy)
    return -pyproj.Proj(FRAME.crs).get_factors(lon, lat).meridian_convergence


def components(tmp_path, u, v, **dims):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.05)
    shape = (*dims.values(), len(lat), len(lon))
    u, v = (np.broadcast_to(np.asarray(c, dtype=float), shape) for c in (u, v))
    variables = {"u10": (u, {"units": "m s-1"}), "v10": (v, {"units": "m s-1"})}
    return netcdf(tmp_path / "wind.nc", variables, lon, lat, **dims)


def test_a_uniform_wind_turns_by_the_grid_convergence(tmp_path):
    path = components(tmp_path, 3.0, 4.0)
    theta = read_wind_direction(RasterField(path=path), AXIS, AXIS, FRAME)
    assert np.ptp(convergence()) > 0.5  # the test sees the turn (deg across 60 km)
    np.testing.assert_allclose(theta, FROM_SOUTH_WEST + convergence(), atol=1e-4)


def test_over_times_each_cell_takes_the_step_of_the_largest_speed(tmp_path):
    lon, _ = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.05)
    west = (lon < -124.0)[None, None, :]
    u = np.stack([np.full((1, len(lon)), 3.0), np.where(west, -6.0, -1.0)[0]])  # step 1
    v = np.stack([np.full((1, len(lon)), 4.0), np.zeros((1, len(lon)))])
    path = components(tmp_path, u, v, time=2)
    theta = read_wind_direction(RasterField(path=path), AXIS, AXIS, FRAME)
    gx = np.meshgrid(AXIS, AXIS)[0]
    far_west, far_east = gx < -6.0, gx > 6.0
    np.testing.assert_allclose(theta[far_west], (90.0 + convergence())[far_west], atol=1e-4)
    np.testing.assert_allclose(theta[far_east], (FROM_SOUTH_WEST + convergence())[far_east],
                               atol=1e-4)  # fmt: skip


def test_a_speed_only_file_has_no_direction(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.05)
    path = netcdf(tmp_path / "ws.nc", {"wind_speed": (np.full((len(lat), len(lon)), 5.0),
                                                       {"units": "m s-1"})}, lon, lat)  # fmt: skip
    assert read_wind_direction(RasterField(path=path), AXIS, AXIS, FRAME) is None
