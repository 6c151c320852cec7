"""read_field: known answers on generated GeoTIFF / NetCDF / GRIB files, units, bad input."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from pyproj import Transformer
from tests.helpers.rasters import geotiff, grib, lonlat_grid, netcdf

from vastpath.env.frame import Frame
from vastpath.env.io import DEFAULTS, MAX_MISSING, DataWarning, check_points, read_field
from vastpath.errors import InputError
from vastpath.scenario import RasterField

FRAME = Frame(49.0, -124.0)
AXIS = (np.arange(30) - 14.5) * 2.0  # cells of 2 km over [-30, 30] km


def linear(lon, lat):
    return 1000.0 + 300.0 * (lon + 124.0) + 200.0 * (lat - 49.0)


def cell_lonlat() -> tuple[np.ndarray, np.ndarray]:
    gx, gy = np.meshgrid(AXIS, AXIS)
    lat, lon = FRAME.to_latlon(gx, gy)
    return lon, lat


def dem(tmp_path: Path, step: float = 0.01, name: str = "dem.tif", **kw) -> Path:
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, step)
    values = kw.pop("values", linear(*np.meshgrid(lon, lat)))
    return geotiff(tmp_path / name, values, west=-125.0, north=50.0, step=step, **kw)


def read(path: Path, kind: str = "elevation", **kw) -> np.ndarray:
    return read_field(RasterField(path=path, **kw), kind, AXIS, AXIS, FRAME)


def test_geographic_geotiff_matches_the_field_at_every_cell_centre(tmp_path):
    got = read(dem(tmp_path))
    assert got.shape == (len(AXIS), len(AXIS))
    np.testing.assert_allclose(got, linear(*cell_lonlat()), rtol=1e-6)


def test_finer_raster_is_block_averaged_and_stays_exact_on_a_linear_field(tmp_path):
    # 0.002 deg pixels: several per 2 km cell, so the block mean path runs
    got = read(dem(tmp_path, step=0.002))
    np.testing.assert_allclose(got, linear(*cell_lonlat()), rtol=1e-5)


def test_projected_geotiff_in_utm_is_reprojected(tmp_path):
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32610", always_xy=True)
    e0, n0 = to_utm.transform(-124.6, 48.5)
    step = 500.0
    e = e0 + step / 2 + step * np.arange(200)
    n = n0 + 100_000 - step / 2 - step * np.arange(200)
    ee, nn = np.meshgrid(e, n)
    values = 50.0 + 0.01 * (ee - e0) + 0.02 * (nn - n0)
    path = geotiff(tmp_path / "utm.tif", values, west=e0, north=n0 + 100_000, step=step,
                   crs="EPSG:32610")  # fmt: skip
    lon, lat = cell_lonlat()
    ce, cn = to_utm.transform(lon, lat)
    np.testing.assert_allclose(read(path), 50.0 + 0.01 * (ce - e0) + 0.02 * (cn - n0), rtol=1e-6)


@pytest.mark.parametrize(("unit", "factor"), [("ft", 0.3048), ("km", 1000.0), ("metres", 1.0)])
def test_elevation_units_from_the_file_are_converted_to_metres(tmp_path, unit, factor):
    values = linear(*np.meshgrid(*lonlat_grid(-125, -123, 48, 50, 0.01))) / factor
    got = read(dem(tmp_path, name=f"{unit}.tif", units=unit, values=values))
    np.testing.assert_allclose(got, linear(*cell_lonlat()), rtol=1e-5)


def test_scenario_units_apply_when_the_file_has_none(tmp_path):
    np.testing.assert_allclose(read(dem(tmp_path), units="ft"), read(dem(tmp_path)) * 0.3048)


def test_below_sea_level_reads_as_the_water_surface(tmp_path):
    values = np.full((200, 200), -250.0)
    assert np.all(read(dem(tmp_path, values=values)) == 0.0)


def test_wind_components_in_knots_give_speed_in_metres_per_second(tmp_path):
    lon, lat = lonlat_grid(235.0, 237.0, 48.0, 50.0, 0.05)  # 0..360 longitudes
    uu = np.broadcast_to(3.0 + 0 * lon, (len(lat), len(lon)))
    vv = np.broadcast_to(4.0 + 0 * lat[:, None], (len(lat), len(lon)))
    path = netcdf(tmp_path / "wind.nc", {"u10": (uu, {"units": "kt"}),
                                         "v10": (vv, {"units": "kt"})}, lon, lat)  # fmt: skip
    np.testing.assert_allclose(read(path, "wind"), 5.0 * 1852 / 3600)


def test_weather_over_several_times_takes_the_worst_case(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.05)
    vis = np.stack([np.full((len(lat), len(lon)), v) for v in (9000.0, 1500.0, 7000.0)])
    path = netcdf(tmp_path / "vis.nc", {"vis": (vis, {"units": "m"})}, lon, lat, time=3)
    np.testing.assert_allclose(read(path, "visibility"), 1.5)


def test_grib_wind_speed_through_cfgrib(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.1)
    values = 2.0 + 0.5 * (lon[None, :] + 124.0) + 0 * lat[:, None]
    path = grib(tmp_path / "wind.grib2", {"10si": values}, lon, lat)
    lon_c, _ = cell_lonlat()
    np.testing.assert_allclose(read(path, "wind"), 2.0 + 0.5 * (lon_c + 124.0), rtol=1e-4)


def test_grib_wind_components(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.1)
    shape = (len(lat), len(lon))
    path = grib(tmp_path / "uv.grib2", {"10u": np.full(shape, -6.0), "10v": np.full(shape, 8.0)},
                lon, lat)  # fmt: skip
    np.testing.assert_allclose(read(path, "wind"), 10.0, rtol=1e-4)


def test_a_weather_file_without_the_field_falls_back_with_a_warning(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.1)
    path = netcdf(tmp_path / "t.nc", {"t2m": (np.zeros((len(lat), len(lon))), {"units": "K"})},
                  lon, lat)  # fmt: skip
    with pytest.warns(DataWarning, match="no visibility variable"):
        got = read(path, "visibility")
    assert np.all(got == DEFAULTS["visibility"])


def test_small_nodata_holes_are_filled_from_the_nearest_valid_cell(tmp_path):
    lon, lat = lonlat_grid(-125, -123, 48, 50, 0.01)
    values = np.where(lon[None, :] < -124.0, 300.0, 700.0) + 0 * lat[:, None]
    values[95:105, 60:70] = -9999.0  # a hole west of the target
    with warnings.catch_warnings():
        warnings.simplefilter("error", DataWarning)
        got = read(dem(tmp_path, values=values, nodata=-9999.0, units="m"))
    assert np.all(np.isclose(got, 300.0, rtol=1e-12) | np.isclose(got, 700.0, rtol=1e-12))


# --------------------------------------------------------------------------- bad input


def expect(match: str, fn, *args, **kw) -> InputError:
    with pytest.raises(InputError, match=match) as info:
        fn(*args, **kw)
    assert "\n" not in str(info.value)
    return info.value


def test_dem_that_does_not_cover_the_airspace(tmp_path):
    lon, lat = lonlat_grid(-124.0, -123.0, 48.0, 50.0, 0.01)  # east half only
    path = geotiff(tmp_path / "half.tif", np.ones((len(lat), len(lon))), west=-124.0,
                   north=50.0, step=0.01)  # fmt: skip
    err = expect("does not cover the airspace", read, path, outside="refuse")
    assert err.field == "environment.elevation"
    got = read(path)  # by default the uncovered cells come masked: the environment's no-fly
    x = np.asarray(AXIS)[None, :] + 0 * np.asarray(AXIS)[:, None]
    lat, lon = FRAME.to_latlon(x, x.T)
    assert np.ma.isMaskedArray(got) and np.all(np.isfinite(got.data))
    inside_disc = np.hypot(x, x.T) <= np.abs(AXIS).max() + 0.5 * (AXIS[1] - AXIS[0])
    assert np.array_equal(got.mask, inside_disc & (lon < -124.0))  # west of the raster


def test_raster_without_crs(tmp_path):
    expect("has no CRS", read, dem(tmp_path, crs=None))


def test_raster_with_a_crs_not_tied_to_the_earth(tmp_path):
    local = (
        'LOCAL_CS["site grid",LOCAL_DATUM["site",0],UNIT["metre",1],AXIS["X",EAST],AXIS["Y",NORTH]]'
    )
    expect("unknown CRS", read, dem(tmp_path, crs=local))


def test_corrupt_files(tmp_path):
    for name in ("bad.tif", "bad.nc", "bad.grib2"):
        (tmp_path / name).write_bytes(b"\x00garbage" * 50)
        expect("cannot be read as", read, tmp_path / name)


def test_missing_file(tmp_path):
    expect("does not exist", read, tmp_path / "nope.tif")


def test_values_that_contradict_the_unit(tmp_path):
    expect("the unit is wrong", read, dem(tmp_path, values=np.full((200, 200), 29000.0)))
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.1)
    vis = np.full((len(lat), len(lon)), 9000.0)
    path = netcdf(tmp_path / "v.nc", {"visibility": (vis, {})}, lon, lat)  # metres, unlabelled
    expect("visibility in km|plausible", read, path, "visibility")


def test_scenario_unit_that_contradicts_the_file(tmp_path):
    expect("contradicts the file's 'ft'", read, dem(tmp_path, units="ft"), units="m")


UNIT_EXAMPLES = "(e.g. m, km, ft, US survey foot)"  # lengths: the examples of its kind


@pytest.mark.parametrize(
    ("unit", "shown"),
    [("kelvin", "kelvin"), ("bananas", "bananas"), ("m/s", "m/s"), ("10**10**10", "10**10**10"),
     ("m" * 50, "m" * 40)],  # the message shows the first 40 characters
)  # fmt: skip
def test_unknown_or_wrong_dimension_unit(tmp_path, unit, shown):
    whole = f"environment.elevation: units '{shown}' is not an elevation unit {UNIT_EXAMPLES}"
    expect(f"^{re.escape(whole)}$", read, dem(tmp_path), units=unit)


def test_a_unit_error_takes_the_article_of_its_kind(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.1)
    path = netcdf(tmp_path / "v.nc", {"visibility": (np.full((len(lat), len(lon)), 9.0), {})},
                  lon, lat)  # fmt: skip
    whole = f"environment.visibility: units 'kelvin' is not a visibility unit {UNIT_EXAMPLES}"
    expect(f"^{re.escape(whole)}$", read, path, "visibility", units="kelvin")


def test_too_much_nodata(tmp_path):
    values = linear(*np.meshgrid(*lonlat_grid(-125, -123, 48, 50, 0.01)))
    values[:, :100] = np.nan  # the western half of the airspace
    expect(f"at most {MAX_MISSING:.0%}", read, dem(tmp_path, values=values))


def test_file_source_needs_a_georeferenced_scenario(tmp_path):
    with pytest.raises(InputError, match="target_latlon"):
        read_field(RasterField(path=dem(tmp_path)), "elevation", AXIS, AXIS, None)


def test_named_variable_that_the_file_lacks(tmp_path):
    lon, lat = lonlat_grid(-125.0, -123.0, 48.0, 50.0, 0.1)
    path = netcdf(tmp_path / "w.nc", {"ws": (np.ones((len(lat), len(lon))), {})}, lon, lat)
    expect("variable 'gust' not in the file", read, path, "wind", variable="gust")


def test_start_outside_the_raster_is_named(tmp_path):
    src = RasterField(path=dem(tmp_path))
    check_points(src, "elevation", FRAME, {"target": (49.0, -124.0), "start": (49.5, -124.5)})
    expect("start: .*lies outside", check_points, src, "elevation", FRAME,
           {"target": (49.0, -124.0), "start": (49.0, -126.5)})  # fmt: skip


def test_reading_bounds_gdals_block_cache(tmp_path):
    from rasterio.env import get_gdal_config, set_gdal_config

    from vastpath.env.io import GDAL_CACHE_MB

    set_gdal_config("GDAL_CACHEMAX", 4096)  # MB, GDAL's kind of default on a big machine
    read(dem(tmp_path))
    assert int(get_gdal_config("GDAL_CACHEMAX")) == GDAL_CACHE_MB


@settings(max_examples=20, deadline=None, derandomize=True)
@given(st.floats(48.3, 49.7), st.floats(-124.6, -123.4), st.floats(0.5, 3.0))
# cells within one 4-pixel block of the raster's west / north edge: clamped by the old reader
@example(lat=49.0, lon=-124.6, res=3.0)
@example(lat=49.7, lon=-124.6, res=3.0)
@example(lat=49.7, lon=-123.4, res=3.0)
@example(lat=49.0, lon=-124.0, res=3.0)
def test_any_target_and_resolution_reproduce_a_linear_field(tmp_path_factory, lat, lon, res):
    path = tmp_path_factory.getbasetemp() / "linear_dem.tif"
    if not path.exists():
        dem(tmp_path_factory.getbasetemp(), name="linear_dem.tif")
    frame = Frame(lat, lon)
    axis = (np.arange(20) - 9.5) * res
    got = read_field(RasterField(path=path), "elevation", axis, axis, frame)
    clat, clon = frame.to_latlon(*np.meshgrid(axis, axis))
    np.testing.assert_allclose(got, linear(clon, clat), rtol=1e-5)
