"""Real data in: GeoTIFF DEMs and NetCDF / GRIB weather resampled onto the local grid.

:func:`read_field` opens a raster lazily (dask-backed xarray), transforms the centres of the
target grid from the target-centred azimuthal-equidistant frame to the raster's CRS with
pyproj, and interpolates the raster there with xarray's ``interp`` (linear, the one
interpolator of this module). Rules, in order:

- **what a scenario may reach**: a raster path must name a local regular file (no ``/vsi...``
  GDAL virtual path, no URL, no ``.vrt``). ``.nc``/``.nc4``/``.cdf`` are read through xarray
  (h5netcdf, then scipy for NetCDF-3), ``.grib``/``.grib2``/``.grb``/``.grb2`` through cfgrib,
  anything else through rioxarray with GDAL's **GTiff driver only** (:data:`GDAL_DRIVERS`), so a
  VRT renamed ``.tif`` (which could point at any file or URL) is refused. GDAL runs with
  :data:`GDAL_SAFE_CONFIG` (no directory listing, no ``/vsicurl/`` extension allowed, no HTTP
  retries) and PROJ with its network off, so reading never makes a network request.
- **variable**: ``variable`` (or ``u_variable`` + ``v_variable`` for wind components, speed =
  hypot(u, v) on the source grid) when given, else the first known name for the kind
  (:data:`NAMES`, :data:`UV_NAMES`). A weather file that lacks the field falls back to the
  constant :data:`DEFAULTS` with a :class:`DataWarning`; a DEM that lacks it is an error.
- **CRS**: the file's CRS (GeoTIFF tags, CF ``grid_mapping``), or WGS 84 for grids whose axes are
  latitude / longitude. None, or one pyproj cannot relate to WGS 84, is an error. Of a compound
  CRS (horizontal + vertical) the horizontal part places the pixels.
- **extra dimensions** (time, level): a DEM must have one band; weather is reduced to its worst
  case per cell (minimum visibility, maximum wind).
- **resolution**: a raster finer than the target grid by a factor k >= 2 is first block-averaged
  over k x k pixels (NaN-aware, xarray ``coarsen``; a partial block at the window's edge keeps
  the mean of its pixels at the mean of their centres) so a cell carries its area's mean.
- **coverage**: every target cell within the airspace radius must lie inside the raster extent
  (within half a pixel of the outer pixel centres). Between the outer centres and the extent
  the interpolation extends the edge gradient linearly (it never clamps), so a linear field is
  reproduced exactly up to the raster's edge.
- **nodata / NaN**: counted on the **source pixels** over the airspace (blocks whose centre lies
  within the airspace radius): at most :data:`MAX_MISSING` of them may be missing. Missing
  blocks are filled from the nearest valid block *before* interpolating, so one nodata pixel
  never spreads to its neighbours' cells; cells of the square grid outside the airspace that
  the raster does not cover are filled from the nearest cell.
- **sea level**: elevation below 0 m (bathymetry, or land below sea level) is read as 0 m, the
  water surface; for dry land below sea level that errs on the safe (higher) side.
- **units** (pint): the file's unit tag (the band's ``units``, GDAL's reading of the GeoTIFF
  vertical CRS, or a CF ``units`` attribute; feet ``ft`` and US survey feet ``US survey foot``
  / ``ftUS`` included), else the scenario's ``units``, else the kind's base unit (m, km, m/s)
  with a :class:`DataWarning` that says the unit was assumed; file and scenario both given and
  different is an error. Values are converted to the base unit and must lie in
  :data:`PLAUSIBLE`, else the unit is wrong and that is an error.
- **errors**: every failure of a reader, also one that surfaces only when a lazy read runs
  (a truncated GeoTIFF: "Read failed"), is one :class:`InputError` line naming the field and
  the file; cfgrib's logged tracebacks are silenced (a corrupted GRIB message is an error,
  not a skipped message).
"""

from __future__ import annotations

import contextlib
import functools
import logging
import math
import re
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError, ProjError
from scipy import ndimage

from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.scenario import RasterField

MAX_MISSING = 0.05
MAX_UNCOVERED = 0.9
"""Largest share of the airspace a raster may leave uncovered (those cells are no-fly)."""
"""Largest fraction of the source pixels over the airspace that may be nodata / NaN."""

BASE_UNITS = {"elevation": "m", "visibility": "km", "wind": "m/s"}
BASE_NAMES = {"elevation": "metres", "visibility": "kilometres", "wind": "metres per second"}
DIMENSIONS = {"elevation": "[length]", "visibility": "[length]", "wind": "[length] / [time]"}

UNIT_ALIASES = {
    "metre": "m", "metres": "m", "meter": "m", "meters": "m",
    "kilometre": "km", "kilometres": "km", "kilometer": "km", "kilometers": "km",
    "ft": "foot", "feet": "foot", "international_foot": "foot", "international foot": "foot",
    "ft_i": "foot",
    "us survey foot": "survey_foot", "us survey feet": "survey_foot",
    "us_survey_foot": "survey_foot", "us-ft": "survey_foot", "us ft": "survey_foot",
    "ftus": "survey_foot", "us_ft": "survey_foot", "foot_us": "survey_foot",
    "survey foot": "survey_foot", "us foot": "survey_foot",
    "m s-1": "m/s", "m s**-1": "m/s", "m s^-1": "m/s", "m.s-1": "m/s", "ms-1": "m/s",
    "mps": "m/s", "m/sec": "m/s", "meter/second": "m/s", "meters/second": "m/s",
    "km h-1": "km/h", "km h**-1": "km/h", "kmh": "km/h", "kph": "km/h", "km/hr": "km/h",
    "kt": "knot", "knots": "knot", "kn": "knot", "kts": "knot",
}  # fmt: skip
"""Spellings seen in raster files (lower case) -> a pint unit expression."""

_UNIT_TEXT = re.compile(r"[A-Za-z_ /.-]{1,40}")
"""What a unit may look like before pint parses it: no digits or operators, so no expression
that pint would have to evaluate (``10**10**10`` would take minutes)."""

PLAUSIBLE = {"elevation": (-11000.0, 9000.0), "visibility": (0.0, 500.0), "wind": (0.0, 150.0)}
"""Value range of each kind in its base unit; data outside it has the wrong unit."""

DEFAULTS = {"visibility": 10.0, "wind": 5.0}
"""Constant fallback (base unit) for a weather file that lacks the field."""

NAMES = {
    "elevation": ("elevation", "height", "altitude", "topo", "z", "dem", "orog", "hgt"),
    "visibility": ("visibility", "vis", "vsby", "visib"),
    "wind": ("wind_speed", "wind", "ws", "wspd", "si10", "ws10", "10si", "sfcWind"),
}
STANDARD_NAMES = {
    "elevation": ("surface_altitude", "height_above_mean_sea_level", "altitude"),
    "visibility": ("visibility_in_air",),
    "wind": ("wind_speed",),
}
UV_NAMES = (("u10", "v10"), ("u", "v"), ("uas", "vas"), ("ugrd", "vgrd"), ("u100", "v100"))

CHUNK = 2048
"""Pixels per side of the dask chunks a GeoTIFF is read in."""

EAGER_PIXELS = 2**22
"""A window of at most this many source pixels (32 MB as float64) is read at once; a larger
one is block-averaged chunk by chunk (dask) so only the blocks are held."""

NETCDF_SUFFIXES = {".nc", ".nc4", ".cdf", ".netcdf"}
GRIB_SUFFIXES = {".grib", ".grib2", ".grb", ".grb2", ".gb2"}
REFUSED_SUFFIXES = {".vrt", ".xml", ".ovr"}
"""GDAL files that describe other files rather than hold data."""

GDAL_DRIVERS = ("GTiff",)
"""The only GDAL drivers a raster is opened with: local GeoTIFF files."""

GDAL_SAFE_CONFIG = {
    "GDAL_DISABLE_READDIR_ON_OPEN": "EMPTY_DIR",  # no directory listing for sidecar files
    "CPL_VSIL_CURL_ALLOWED_EXTENSIONS": ".vastpath-no-network",  # /vsicurl/ opens nothing
    "GDAL_HTTP_MAX_RETRY": "0",
    "GDAL_HTTP_TIMEOUT": "1",
    "CPL_VSIL_CURL_NON_CACHED": "/",
}
"""GDAL configuration set before every open (process-wide): local reads only."""

GDAL_CACHE_MB = 64
"""Upper bound of GDAL's raster block cache (its default is 5% of RAM, which a chunked read of
a large GeoTIFF fills: the cache, not the chunks, would then set the peak memory)."""


def bound_gdal_cache() -> None:
    """Lower GDAL's block cache to :data:`GDAL_CACHE_MB` in this process (never raise it)."""
    from rasterio.env import get_gdal_config, set_gdal_config

    value = int(get_gdal_config("GDAL_CACHEMAX") or 0)
    current = value * 2**20 if value < 100_000 else value  # GDAL: small values are MB
    if current == 0 or current > GDAL_CACHE_MB * 2**20:
        set_gdal_config("GDAL_CACHEMAX", GDAL_CACHE_MB)


def restrict_gdal() -> None:
    """Apply :data:`GDAL_SAFE_CONFIG` and the cache bound; switch PROJ's network off."""
    import pyproj.network
    from rasterio.env import set_gdal_config

    for key, value in GDAL_SAFE_CONFIG.items():
        set_gdal_config(key, value)
    bound_gdal_cache()
    pyproj.network.set_network_enabled(False)


class DataWarning(UserWarning):
    """A data file lacks something and a stated default was used instead."""


# --------------------------------------------------------------------------- opening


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


def select(ds: xr.Dataset, src: RasterField, kind: str, field: str) -> list[xr.DataArray] | None:
    """The arrays that make the field (one, or u and v); None if the file lacks it."""
    names = [str(v) for v in ds.data_vars]
    if src.u_variable or src.v_variable:
        if kind != "wind" or not (src.u_variable and src.v_variable):
            raise InputError(field, "u_variable and v_variable go together, for wind only")
        wanted = [src.u_variable, src.v_variable]
    elif src.variable:
        wanted = [src.variable]
    elif "band_data" in names:
        return [ds["band_data"]]
    else:
        by_standard = {ds[n].attrs.get("standard_name"): n for n in names}
        lower = {n.lower(): n for n in names}
        for name in STANDARD_NAMES[kind]:
            if name in by_standard:
                return [ds[by_standard[name]]]
        for name in NAMES[kind]:
            if name.lower() in lower:
                return [ds[lower[name.lower()]]]
        if kind == "wind":
            for u, v in UV_NAMES:
                if u in lower and v in lower:
                    return [ds[lower[u]], ds[lower[v]]]
        return None
    missing = [w for w in wanted if w not in names]
    if missing:
        raise InputError(field, f"variable {missing[0]!r} not in the file (has: {names})")
    return [ds[w] for w in wanted]


def raster_crs(da: xr.DataArray, path: Path, field: str) -> CRS:
    """The CRS of ``da``: from the file, or WGS 84 for latitude / longitude axes."""
    import rioxarray  # noqa: F401  (registers the .rio accessor)

    try:
        crs = da.rio.crs
    except Exception as err:
        raise InputError(field, f"{path} has a CRS that cannot be parsed ({err})") from None
    if crs is None:
        units = {str(da[d].attrs.get("units", "")).lower() for d in da.dims if d in da.coords}
        names = {str(d).lower() for d in da.dims}
        geographic = {"lat", "latitude"} & names and {"lon", "longitude"} & names
        if geographic or {"degrees_north", "degrees_east"} <= units:
            return CRS.from_epsg(4326)
        raise InputError(field, f"{path} has no CRS (no georeferencing tags or grid_mapping)")
    try:
        out = CRS.from_user_input(crs.to_wkt())
        flat = horizontal(out)
        Transformer.from_crs(flat, "EPSG:4326", always_xy=True).transform(0.0, 0.0, errcheck=True)
    except (CRSError, ProjError) as err:
        raise InputError(field, f"{path} has an unknown CRS ({crs}): {err}") from None
    if flat.is_engineering or not (flat.is_geographic or flat.is_projected):
        raise InputError(field, f"{path} has an unknown CRS ({out.name}), not tied to the Earth")
    return out


def horizontal(crs: CRS) -> CRS:
    """The horizontal part of a compound CRS (the CRS itself otherwise)."""
    if crs.is_compound:
        for sub in crs.sub_crs_list:
            if not sub.is_vertical:
                return sub
    return crs


# --------------------------------------------------------------------------- units


@functools.cache
def _registry() -> Any:  # pint.UnitRegistry; pint is imported only when a file is read
    import pint

    return pint.UnitRegistry()


def parse_unit(text: object, kind: str, field: str, where: str) -> tuple[str, float] | None:
    """``(name, factor to the base unit)`` of a unit tag or scenario ``units``; None if empty.

    Known spellings (:data:`UNIT_ALIASES`) first, then pint; a unit pint does not know, or
    of another dimension than the kind's, is an error that starts with ``where``.
    """
    if text is None or not str(text).strip():
        return None
    raw = " ".join(str(text).strip().split())
    expr = UNIT_ALIASES.get(raw.lower(), raw)
    known = ", ".join(("m", "km", "ft", "US survey foot", "m/s", "km/h", "kt"))
    article = "an" if kind[0] in "aeiou" else "a"
    problem = f"{where} {raw[:40]!r} is not {article} {kind} unit (e.g. {known})"
    if not _UNIT_TEXT.fullmatch(expr):
        raise InputError(field, problem)
    if expr == BASE_UNITS[kind]:
        return raw, 1.0  # the base unit itself: no conversion, and no pint import (~1 s)
    import pint

    ureg = _registry()
    try:
        quantity = ureg.Quantity(1.0, ureg.parse_units(expr))
        if not quantity.check(DIMENSIONS[kind]):
            raise pint.DimensionalityError(quantity.units, DIMENSIONS[kind])
        factor = float(quantity.to(BASE_UNITS[kind].replace("m/s", "m / s")).magnitude)
    except (pint.errors.PintError, AttributeError, TypeError, ValueError, KeyError):
        raise InputError(field, problem) from None
    return raw, factor


def unit_factor(
    da: xr.DataArray, src: RasterField, kind: str, field: str
) -> tuple[str, float, bool]:
    """(unit name, factor to the base unit, assumed?) from the file's tag or the scenario;
    neither: the base unit, assumed."""
    file_unit = parse_unit(da.attrs.get("units"), kind, field, f"{src.path}: unit tag")
    user_unit = parse_unit(src.units, kind, field, "units")
    if file_unit and user_unit and not math.isclose(file_unit[1], user_unit[1], rel_tol=1e-9):
        raise InputError(
            field, f"units {src.units!r} contradicts the file's {file_unit[0]!r} ({src.path})"
        )
    chosen = user_unit or file_unit
    if chosen is None:
        return BASE_UNITS[kind], 1.0, True
    return chosen[0], chosen[1], False


def check_range(values: np.ndarray, kind: str, unit: str, field: str, path: object = "") -> None:
    """Error if valid ``values`` (base unit) leave the plausible range of the kind."""
    valid = values[np.isfinite(values)]
    if valid.size == 0:
        return
    lo, hi = PLAUSIBLE[kind]
    vmin, vmax = float(valid.min()), float(valid.max())
    if vmin < lo or vmax > hi:
        base = BASE_UNITS[kind]
        raise InputError(
            field,
            f"{path}: values span {vmin:.6g}..{vmax:.6g} {base} when read as {unit!r}, outside the "
            f"plausible {lo:g}..{hi:g} {base}: the unit is wrong (set units = ...)",
        )


# --------------------------------------------------------------------------- sampling


@dataclass(frozen=True)
class Sampled:
    """Values at the query points (NaN outside the raster), whether each point is inside the
    raster, and the share of nodata source pixels over the region (0 without a region)."""

    values: np.ndarray
    inside: np.ndarray
    missing: float


def _regular_axis(coord: np.ndarray) -> tuple[float, float]:
    """(first centre, signed pixel step) of a 1D axis of pixel centres."""
    c = np.asarray(coord, dtype=float)
    return float(c[0]), float((c[-1] - c[0]) / max(len(c) - 1, 1))


def sample(
    da: xr.DataArray,
    crs: CRS,
    frame: Frame,
    x_km: np.ndarray,
    y_km: np.ndarray,
    region_km: float | None = None,
    factor: float = 1.0,
) -> Sampled:
    """Values of the 2D raster ``da`` at local points (any shape), by the module's rules.

    For a 2D grid of points the raster is block-averaged first when it is finer than the grid.
    Only the window around the points is read. ``region_km``: radius of the airspace (local
    frame) over which the share of nodata source pixels is counted; ``factor`` multiplies
    the values (unit conversion).
    """
    xdim, ydim = da.rio.x_dim, da.rio.y_dim
    flat = horizontal(crs)
    to_raster = Transformer.from_crs(frame.crs, flat, always_xy=True)
    qx, qy = to_raster.transform(np.asarray(x_km, float) * 1e3, np.asarray(y_km, float) * 1e3)
    qx, qy = np.asarray(qx, dtype=float), np.asarray(qy, dtype=float)
    (x0, dx), (y0, dy) = _regular_axis(da[xdim].values), _regular_axis(da[ydim].values)
    nx, ny = da.sizes[xdim], da.sizes[ydim]
    if flat.is_geographic:  # longitudes into the raster's own range (0..360 or -180..180)
        west = min(x0, x0 + dx * (nx - 1)) - 0.5 * abs(dx)
        qx = west + np.mod(qx - west, 360.0)
    with np.errstate(invalid="ignore"):
        fj, fi = (qx - x0) / dx, (qy - y0) / dy  # fractional pixel index
        inside = (fj >= -0.5) & (fj <= nx - 0.5) & (fi >= -0.5) & (fi <= ny - 0.5)
    inside &= np.isfinite(qx) & np.isfinite(qy)
    if not inside.any():
        return Sampled(np.full(qx.shape, np.nan), inside, 0.0)
    k = _coarsen_factor(fi, fj, min(nx, ny))
    pad = k + 1  # the block grid must still bracket every point
    i0 = max(int(np.floor(fi[inside].min())) - pad, 0)
    i1 = min(int(np.ceil(fi[inside].max())) + pad + 1, ny)
    j0 = max(int(np.floor(fj[inside].min())) - pad, 0)
    j1 = min(int(np.ceil(fj[inside].max())) + pad + 1, nx)
    window = da.isel({ydim: slice(i0, i1), xdim: slice(j0, j1)})
    if window.size <= EAGER_PIXELS:
        window = window.load()  # small: read now, reduce in numpy (dask's overhead dominates)
    k = max(1, min(k, (i1 - i0) // 2, (j1 - j0) // 2))
    blocks = block_means(window, k)
    values = np.asarray(blocks["value"].values, dtype=float) * factor
    missing = _missing_share(blocks, flat, frame, region_km, xdim, ydim)
    holes = ~np.isfinite(values)
    if holes.all():
        return Sampled(np.full(qx.shape, np.nan), inside, 1.0)
    if holes.any():  # nearest valid block, on the source grid, before interpolating
        _, (ii, jj) = ndimage.distance_transform_edt(holes, return_indices=True)
        values = values[ii, jj]
    grid = xr.DataArray(values, dims=(ydim, xdim),
                        coords={ydim: blocks[ydim].values, xdim: blocks[xdim].values})  # fmt: skip
    grid = grid.sortby([ydim, xdim])
    where = inside & np.isfinite(qx) & np.isfinite(qy)
    points = {
        xdim: xr.DataArray(np.where(where, qx, grid[xdim].values[0]).ravel(), dims="p"),
        ydim: xr.DataArray(np.where(where, qy, grid[ydim].values[0]).ravel(), dims="p"),
    }
    got = grid.interp(points, method="linear", kwargs={"fill_value": None})  # extends linearly
    out = np.where(where, np.asarray(got.values, dtype=float).reshape(qx.shape), np.nan)
    return Sampled(out, inside, missing)


def block_means(window: xr.DataArray, k: int) -> xr.Dataset:
    """``k`` x ``k`` block means of a ``(y, x)`` window (NaN-aware), with the nodata and pixel
    counts of every block; a partial block at the window's edge keeps the mean of its pixels,
    placed at the mean of their centres. One pass over the source: a dask window is reduced
    chunk by chunk (chunks of a multiple of ``k`` pixels), so only the blocks are held."""
    ydim, xdim = window.dims
    data = window.data
    if hasattr(data, "map_blocks"):  # dask
        step = k * max(1, CHUNK // k)
        data = data.rechunk((step, step))
        chunks = ((3,), *(tuple(-(-c // k) for c in axis) for axis in data.chunks))
        stacked = data.map_blocks(
            _reduce_blocks, k, chunks=chunks, new_axis=0, dtype=np.float64
        ).compute()
    else:
        stacked = _reduce_blocks(np.asarray(data), k)
    total, nodata, pixels = stacked
    with np.errstate(invalid="ignore", divide="ignore"):
        value = np.where(pixels > nodata, total / (pixels - nodata), np.nan)
    coords = {d: _block_centres(window[d].values, k) for d in (ydim, xdim)}
    dims = (ydim, xdim)
    return xr.Dataset(
        {"value": (dims, value), "nodata": (dims, nodata), "pixels": (dims, pixels)},
        coords=coords,
    )


def _reduce_blocks(chunk: np.ndarray, k: int) -> np.ndarray:
    """``(3, rows/k, cols/k)``: NaN-aware sum, nodata count and pixel count of the k x k
    blocks of ``chunk`` (blocks at the far edges may be partial)."""
    rows, cols = chunk.shape
    nr, nc = -(-rows // k), -(-cols // k)
    padded = np.full((nr * k, nc * k), np.nan)
    padded[:rows, :cols] = chunk
    blocks = padded.reshape(nr, k, nc, k)
    valid = np.isfinite(blocks)
    blocks[~valid] = 0.0  # in place: the padded copy is the only one held
    total = blocks.sum(axis=(1, 3))
    real_rows = np.minimum(k, rows - k * np.arange(nr))
    real_cols = np.minimum(k, cols - k * np.arange(nc))
    pixels = np.outer(real_rows, real_cols).astype(float)
    return np.stack([total, pixels - valid.sum(axis=(1, 3)), pixels])


def _block_centres(centres: np.ndarray, k: int) -> np.ndarray:
    """Mean pixel centre of each run of ``k`` pixels along an axis (the last run may be short)."""
    c = np.asarray(centres, dtype=float)
    n = -(-len(c) // k)
    padded = np.full(n * k, np.nan)
    padded[: len(c)] = c
    return np.nanmean(padded.reshape(n, k), axis=1)


def _missing_share(
    blocks: xr.Dataset, crs: CRS, frame: Frame, region_km: float | None, xdim: str, ydim: str
) -> float:
    """Share of nodata source pixels in the blocks whose centre lies within ``region_km``."""
    if region_km is None:
        return 0.0
    bx, by = np.meshgrid(blocks[xdim].values, blocks[ydim].values)
    lx, ly = Transformer.from_crs(crs, frame.crs, always_xy=True).transform(bx, by)
    within = np.hypot(np.asarray(lx), np.asarray(ly)) <= region_km * 1e3
    if not within.any():
        within = np.ones_like(within)
    pixels = float(blocks["pixels"].values[within].sum())
    return float(blocks["nodata"].values[within].sum()) / max(pixels, 1.0)


def _coarsen_factor(fi: np.ndarray, fj: np.ndarray, size: int) -> int:
    """Source pixels per target cell (the smaller of the two axes), floored; 1 if unknown."""
    if fi.ndim != 2 or min(fi.shape) < 2:
        return 1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows far off the raster
        steps = [
            np.nanmedian(np.abs(np.diff(a, axis=ax))) for a in (fi, fj) for ax in (0, 1)
        ]  # a grid rotated against the raster moves along both raster axes
    step = max(min(max(steps[0], steps[1]), max(steps[2], steps[3])), 1.0)
    if not math.isfinite(step):
        return 1
    return max(1, min(math.floor(step), size // 2))


# --------------------------------------------------------------------------- the reader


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
    first = arrays[0]
    xdim, ydim = _spatial_dims(first, src.path, field)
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


def _spatial_dims(da: xr.DataArray, path: Path, field: str) -> tuple[str, str]:
    import rioxarray  # noqa: F401  (registers the .rio accessor)

    try:
        xdim, ydim = da.rio.x_dim, da.rio.y_dim
    except Exception:
        raise InputError(field, f"{path} has no x / y (or lon / lat) axes") from None
    if da[xdim].ndim != 1 or da[ydim].ndim != 1:
        raise InputError(field, f"{path} has a curvilinear grid; a regular grid is needed")
    if da.sizes[xdim] < 2 or da.sizes[ydim] < 2:
        raise InputError(field, f"{path} has fewer than 2 x 2 pixels")
    for dim in (xdim, ydim):
        c = np.asarray(da[dim].values, dtype=float)
        steps = np.diff(c)
        if not np.all(np.isfinite(c)) or not np.allclose(steps, steps[0], rtol=1e-4, atol=0):
            raise InputError(field, f"{path} has an irregular {dim} axis; a regular grid is needed")
        if steps[0] == 0:
            raise InputError(field, f"{path} has a {dim} axis of zero spacing")
    return xdim, ydim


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
