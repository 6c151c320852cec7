"""Opening a raster a scenario names: a local regular file, through the one reader of its
format (xarray for NetCDF, cfgrib for GRIB, rioxarray / GDAL's GTiff driver otherwise), every
failure as one line."""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path

import xarray as xr

from vastpath.env.io.gdal import GDAL_DRIVERS, restrict_gdal
from vastpath.errors import InputError

CHUNK = 2048
"""Pixels per side of the dask chunks a GeoTIFF is read in."""

NETCDF_SUFFIXES = {".nc", ".nc4", ".cdf", ".netcdf"}
GRIB_SUFFIXES = {".grib", ".grib2", ".grb", ".grb2", ".gb2"}
REFUSED_SUFFIXES = {".vrt", ".xml", ".ovr"}
"""GDAL files that describe other files rather than hold data."""


def check_path(path: Path, field: str) -> None:
    """Error unless ``path`` is a local regular file a scenario may name (module docstring)."""
    text = str(path)
    if text.startswith("/vsi") or "://" in text or text.lower().startswith(("http:", "https:")):
        raise InputError(field, f"{text} is not a local file (GDAL virtual paths and URLs are "
                         "not read)")  # fmt: skip
    if path.suffix.lower() in REFUSED_SUFFIXES:
        raise InputError(field, f"{text}: {path.suffix} files (which point at other files) "
                         "are not read; convert it to a GeoTIFF")  # fmt: skip
    if not path.is_file():
        what = "is not a regular file" if path.exists() else "does not exist"
        raise InputError(field, f"{text} {what}")


@contextlib.contextmanager
def reading(path: Path, field: str) -> Iterator[None]:
    """Any reader's failure inside (also of a lazy read) as one line naming ``field`` and
    ``path``; cfgrib's logged tracebacks are kept off the terminal meanwhile."""
    cfgrib_log = logging.getLogger("cfgrib")
    previous = cfgrib_log.disabled
    cfgrib_log.disabled = True
    try:
        yield
    except InputError:
        raise
    except MemoryError:
        raise InputError(field, f"{path} is too large to read into memory here") from None
    except ModuleNotFoundError as err:  # a base install without the geo extra
        raise InputError(field, f"reading {path} needs {err.name}: pip install 'vastpath[geo]'"
                         ) from None  # fmt: skip
    except Exception as err:  # every reader has its own error types; all mean "unreadable"
        suffix = path.suffix.lower()
        what = (
            "NetCDF" if suffix in NETCDF_SUFFIXES
            else "GRIB" if suffix in GRIB_SUFFIXES
            else "a raster (GeoTIFF)"
        )  # fmt: skip
        lines = [ln.strip() for ln in str(err).splitlines() if ln.strip()]
        detail = lines[0] if lines else err.__class__.__name__
        if "See previous exception" in detail and err.__cause__ is not None:
            cause = str(err.__cause__).strip().splitlines()
            detail = f"{detail.split('.')[0]}: {cause[0]}" if cause else detail
        if "not recognized as being in a supported file format" in detail:
            detail += f" (rasters other than NetCDF / GRIB are read with GDAL's {GDAL_DRIVERS[0]}"
            detail += " driver only)"
        raise InputError(field, f"{path} cannot be read as {what}: {detail}") from None
    finally:
        cfgrib_log.disabled = previous


def open_raster(path: Path, field: str) -> xr.Dataset:
    """The file as a lazy, dask-chunked Dataset (a GeoTIFF's band as ``band_data``)."""
    check_path(path, field)
    suffix = path.suffix.lower()
    with reading(path, field):
        if suffix in NETCDF_SUFFIXES:
            return _open_netcdf(path)
        if suffix in GRIB_SUFFIXES:
            return xr.open_dataset(
                path, engine="cfgrib", chunks={}, decode_timedelta=True,
                backend_kwargs={"indexpath": "", "errors": "raise"},
            )  # fmt: skip
        import rioxarray

        restrict_gdal()
        da = rioxarray.open_rasterio(
            path, masked=True, chunks={"band": 1, "y": CHUNK, "x": CHUNK},
            driver=GDAL_DRIVERS[0],
        )  # fmt: skip
        return da.to_dataset(name="band_data")


def _open_netcdf(path: Path) -> xr.Dataset:
    try:
        return xr.open_dataset(path, engine="h5netcdf", chunks={}, decode_coords="all")
    except OSError:  # not HDF5: NetCDF-3 classic
        return xr.open_dataset(path, engine="scipy", chunks={}, decode_coords="all")
