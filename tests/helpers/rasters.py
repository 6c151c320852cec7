"""Small raster files written for the tests: GeoTIFF (any CRS), NetCDF and GRIB."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import rasterio
import xarray as xr
from rasterio.transform import from_origin


def geotiff(
    path: Path,
    values: np.ndarray,
    *,
    west: float,
    north: float,
    step: float,
    crs: str | None = "EPSG:4326",
    units: str | None = None,
    nodata: float | None = None,
) -> Path:
    """A north-up single-band float32 GeoTIFF; ``values[0]`` is the northern row."""
    profile = dict(
        driver="GTiff",
        height=values.shape[0],
        width=values.shape[1],
        count=1,
        dtype="float32",
        transform=from_origin(west, north, step, step),
        nodata=nodata,
    )
    if crs is not None:
        profile["crs"] = crs
    with rasterio.open(path, "w", **profile) as dst:
        dst.write(values.astype("float32"), 1)
        if units:
            dst.units = (units,)
    return path


def lonlat_grid(
    lon0: float, lon1: float, lat0: float, lat1: float, step: float
) -> tuple[np.ndarray, np.ndarray]:
    """Pixel-centre longitudes (ascending) and latitudes (descending, north first)."""
    lon = np.arange(lon0 + step / 2, lon1, step)
    lat = np.arange(lat1 - step / 2, lat0, -step)
    return lon, lat


def netcdf(path: Path, variables: dict[str, tuple[np.ndarray, dict]], lon, lat, **dims) -> Path:
    """A CF NetCDF file of ``(*dims, lat, lon)`` variables, lat/lon axes in degrees."""
    names = (*dims, "latitude", "longitude")
    coords = {
        "latitude": ("latitude", lat, {"units": "degrees_north"}),
        "longitude": ("longitude", lon, {"units": "degrees_east"}),
        **{d: (d, np.arange(n)) for d, n in dims.items()},
    }
    ds = xr.Dataset({k: (names, v, attrs) for k, (v, attrs) in variables.items()}, coords=coords)
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def grib(path: Path, fields: dict[str, np.ndarray], lon, lat) -> Path:
    """GRIB2 messages (short name -> values, north first) on a regular lat/lon grid, ecCodes."""
    import eccodes

    with open(path, "wb") as f:
        for short_name, values in fields.items():
            h = eccodes.codes_grib_new_from_samples("regular_ll_sfc_grib2")
            try:
                eccodes.codes_set(h, "Ni", len(lon))
                eccodes.codes_set(h, "Nj", len(lat))
                eccodes.codes_set(h, "latitudeOfFirstGridPointInDegrees", float(lat[0]))
                eccodes.codes_set(h, "latitudeOfLastGridPointInDegrees", float(lat[-1]))
                eccodes.codes_set(h, "longitudeOfFirstGridPointInDegrees", float(lon[0]) % 360)
                eccodes.codes_set(h, "longitudeOfLastGridPointInDegrees", float(lon[-1]) % 360)
                eccodes.codes_set(h, "iDirectionIncrementInDegrees", float(lon[1] - lon[0]))
                eccodes.codes_set(h, "jDirectionIncrementInDegrees", float(lat[0] - lat[1]))
                eccodes.codes_set(h, "shortName", short_name)
                eccodes.codes_set_values(h, values.astype(float).ravel())
                eccodes.codes_write(h, f)
            finally:
                eccodes.codes_release(h)
    return path
