"""Real data in: GeoTIFF DEMs and NetCDF / GRIB weather resampled onto the local grid.

:func:`read_field` opens a raster lazily (dask-backed xarray), transforms the centres of the
target grid from the target-centred azimuthal-equidistant frame to the raster's CRS with
pyproj, and samples the raster there bilinearly. Rules, in order:

- **format**: ``.nc``/``.nc4``/``.cdf`` through xarray (h5netcdf, then scipy for NetCDF-3),
  ``.grib``/``.grib2``/``.grb``/``.grb2`` through xarray's cfgrib engine, anything else through
  rioxarray (GDAL: GeoTIFF, ...). A GeoTIFF holds one field in one band.
- **variable**: ``variable`` (or ``u_variable`` + ``v_variable`` for wind components, speed =
  hypot(u, v) on the source grid) when given, else the first known name for the kind
  (:data:`NAMES`, :data:`UV_NAMES`). A weather file that lacks the field falls back to the
  constant :data:`DEFAULTS` with a :class:`DataWarning`; a DEM that lacks it is an error.
- **CRS**: the file's CRS (GeoTIFF tags, CF ``grid_mapping``), or WGS 84 for grids whose axes are
  latitude / longitude. None, or one pyproj cannot relate to WGS 84, is an error.
- **extra dimensions** (time, level): a DEM must have one band; weather is reduced to its worst
  case per cell (minimum visibility, maximum wind).
- **resolution**: a raster finer than the target grid by a factor k >= 2 is first block-averaged
  over k x k pixels (NaN-aware) so a cell carries its area's mean, not one point's value.
- **coverage**: every target cell within the airspace radius must lie inside the raster extent.
- **nodata / NaN**: at most :data:`MAX_MISSING` of the airspace cells may be missing; they are
  filled from the nearest valid cell (cells of the square grid outside the airspace that the
  raster does not cover are filled the same way).
- **sea level**: elevation below 0 m (bathymetry, or land below sea level) is read as 0 m, the
  water surface; for dry land below sea level that errs on the safe (higher) side.
- **units**: the file's ``units`` attribute, else the scenario's ``units``, else the kind's base
  unit (m, km, m/s); both given and different is an error. Values are converted to the base
  unit and must lie in :data:`PLAUSIBLE`, else the unit is wrong and that is an error.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError, ProjError
from scipy import ndimage

from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.scenario import RasterField

MAX_MISSING = 0.05
"""Largest fraction of airspace cells that may be nodata / NaN (filled from the nearest)."""

BASE_UNITS = {"elevation": "m", "visibility": "km", "wind": "m/s"}

UNIT_FACTORS: dict[str, dict[str, float]] = {
    "elevation": {"m": 1.0, "km": 1e3, "ft": 0.3048},
    "visibility": {"km": 1.0, "m": 1e-3},
    "wind": {"m/s": 1.0, "km/h": 1 / 3.6, "kt": 1852 / 3600},
}
"""Factor to the base unit, by canonical unit name."""

UNIT_ALIASES = {
    "metre": "m", "metres": "m", "meter": "m", "meters": "m",
    "kilometre": "km", "kilometres": "km", "kilometer": "km", "kilometers": "km",
    "feet": "ft", "foot": "ft", "international_foot": "ft",
    "m s-1": "m/s", "m s**-1": "m/s", "m.s-1": "m/s", "ms-1": "m/s", "mps": "m/s",
    "m/sec": "m/s", "meter/second": "m/s", "meters/second": "m/s",
    "km h-1": "km/h", "kmh": "km/h", "kph": "km/h", "km/hr": "km/h",
    "knot": "kt", "knots": "kt", "kn": "kt", "kts": "kt",
}  # fmt: skip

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

NETCDF_SUFFIXES = {".nc", ".nc4", ".cdf", ".netcdf"}
GRIB_SUFFIXES = {".grib", ".grib2", ".grb", ".grb2", ".gb2"}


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


class DataWarning(UserWarning):
    """A data file lacks something and a stated default was used instead."""


# --------------------------------------------------------------------------- opening


def open_raster(path: Path, field: str) -> xr.Dataset:
    """The file as a lazy, dask-chunked Dataset (a GeoTIFF's band as ``band_data``)."""
    if not path.is_file():
        raise InputError(field, f"{path} does not exist")
    suffix = path.suffix.lower()
    try:
        if suffix in NETCDF_SUFFIXES:
            return _open_netcdf(path)
        if suffix in GRIB_SUFFIXES:
            return xr.open_dataset(
                path, engine="cfgrib", chunks={}, decode_timedelta=True,
                backend_kwargs={"indexpath": ""},
            )  # fmt: skip
        import rioxarray

        bound_gdal_cache()
        da = rioxarray.open_rasterio(path, masked=True, chunks={"band": 1, "y": CHUNK, "x": CHUNK})
        return da.to_dataset(name="band_data")
    except InputError:
        raise
    except Exception as err:  # every reader has its own error types; all mean "unreadable"
        what = (
            "NetCDF" if suffix in NETCDF_SUFFIXES
            else "GRIB" if suffix in GRIB_SUFFIXES
            else "a raster (GeoTIFF)"
        )  # fmt: skip
        detail = str(err).splitlines()[0] if str(err) else err.__class__.__name__
        raise InputError(field, f"{path} cannot be read as {what}: {detail}") from None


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
        Transformer.from_crs(out, "EPSG:4326", always_xy=True).transform(0.0, 0.0, errcheck=True)
    except (CRSError, ProjError) as err:
        raise InputError(field, f"{path} has an unknown CRS ({crs}): {err}") from None
    if out.is_engineering or not (out.is_geographic or out.is_projected):
        raise InputError(field, f"{path} has an unknown CRS ({out.name}), not tied to the Earth")
    return out


# --------------------------------------------------------------------------- units


def unit_factor(da: xr.DataArray, src: RasterField, kind: str, field: str) -> tuple[str, float]:
    """(unit name, factor to the base unit) from the file's attribute or the scenario."""
    file_unit = _canonical(da.attrs.get("units"))
    user_unit = _canonical(src.units)
    if file_unit and user_unit and file_unit != user_unit:
        raise InputError(field, f"units {src.units!r} contradicts the file's {file_unit!r}")
    unit = user_unit or file_unit or BASE_UNITS[kind]
    if unit not in UNIT_FACTORS[kind]:
        known = ", ".join(UNIT_FACTORS[kind])
        raise InputError(field, f"unit {unit!r} is not a {kind} unit (known: {known})")
    return unit, UNIT_FACTORS[kind][unit]


def _canonical(unit: object) -> str | None:
    if unit is None or not str(unit).strip():
        return None
    text = str(unit).strip().lower().replace("·", " ")
    return UNIT_ALIASES.get(text, text)


def check_range(values: np.ndarray, kind: str, unit: str, field: str) -> None:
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
            f"values span {vmin:.6g}..{vmax:.6g} {base} when read as {unit!r}, outside the "
            f"plausible {lo:g}..{hi:g} {base}: the unit is wrong (set units = ...)",
        )


# --------------------------------------------------------------------------- sampling


def _axis_index(coord: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fractional pixel index of ``q`` on a monotonic axis of pixel centres; ``inside`` is
    False beyond half a pixel from the outer centres."""
    c = np.asarray(coord, dtype=float)
    idx = np.arange(len(c), dtype=float)
    if len(c) > 1 and c[0] > c[-1]:
        c, idx = c[::-1], idx[::-1]
    half = 0.5 * abs(c[-1] - c[0]) / max(len(c) - 1, 1)
    inside = (q >= c[0] - half) & (q <= c[-1] + half)
    return np.interp(q, c, idx), inside


def _bilinear(values: np.ndarray, fi: np.ndarray, fj: np.ndarray) -> np.ndarray:
    """Bilinear interpolation at fractional (row, column); NaN neighbours give NaN."""
    rows, cols = values.shape
    i0 = np.clip(np.floor(fi).astype(np.intp), 0, max(rows - 2, 0))
    j0 = np.clip(np.floor(fj).astype(np.intp), 0, max(cols - 2, 0))
    i1, j1 = np.minimum(i0 + 1, rows - 1), np.minimum(j0 + 1, cols - 1)
    t, s = np.clip(fi - i0, 0, 1), np.clip(fj - j0, 0, 1)
    top = values[i0, j0] * (1 - s) + values[i0, j1] * s
    bottom = values[i1, j0] * (1 - s) + values[i1, j1] * s
    return top * (1 - t) + bottom * t


def sample(
    da: xr.DataArray, crs: CRS, frame: Frame, x_km: np.ndarray, y_km: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Values of the 2D raster ``da`` at local points (any shape) and whether each is inside.

    For a 2D grid of points the raster is block-averaged first when it is finer than the grid
    (see the module docstring). Only the window around the points is read.
    """
    xdim, ydim = da.rio.x_dim, da.rio.y_dim
    transformer = Transformer.from_crs(frame.crs, crs, always_xy=True)
    qx, qy = transformer.transform(np.asarray(x_km, float) * 1e3, np.asarray(y_km, float) * 1e3)
    cx, cy = da[xdim].values.astype(float), da[ydim].values.astype(float)
    if crs.is_geographic:  # longitudes into the raster's own range (0..360 or -180..180)
        west = cx.min() - 0.5 * abs(cx[-1] - cx[0]) / max(len(cx) - 1, 1)
        qx = west + np.mod(qx - west, 360.0)
    fj, in_x = _axis_index(cx, qx)
    fi, in_y = _axis_index(cy, qy)
    inside = in_x & in_y & np.isfinite(qx) & np.isfinite(qy)
    if not inside.any():
        return np.full(np.shape(qx), np.nan), inside
    k = _coarsen_factor(fi, fj, min(len(cy), len(cx)))
    pad = 2 * k  # the block-mean grid must still bracket every point
    i0 = max(int(np.floor(fi[inside].min())) - pad, 0)
    i1 = min(int(np.ceil(fi[inside].max())) + pad + 1, len(cy))
    j0 = max(int(np.floor(fj[inside].min())) - pad, 0)
    j1 = min(int(np.ceil(fj[inside].max())) + pad + 1, len(cx))
    window = da.isel({ydim: slice(i0, i1), xdim: slice(j0, j1)})
    k = min(k, (i1 - i0) // 2, (j1 - j0) // 2)
    if k >= 2:
        window = window.coarsen({ydim: k, xdim: k}, boundary="trim").mean()
    values = np.asarray(window.transpose(ydim, xdim).values, dtype=float)
    fj_w, _ = _axis_index(window[xdim].values.astype(float), qx)
    fi_w, _ = _axis_index(window[ydim].values.astype(float), qy)
    return np.where(inside, _bilinear(values, fi_w, fj_w), np.nan), inside


def _coarsen_factor(fi: np.ndarray, fj: np.ndarray, size: int) -> int:
    """Source pixels per target cell (the smaller of the two axes), floored; 1 if unknown."""
    if fi.ndim != 2 or min(fi.shape) < 2:
        return 1
    steps = [
        np.nanmedian(np.abs(np.diff(a, axis=ax))) for a in (fi, fj) for ax in (0, 1)
    ]  # a grid rotated against the raster moves along both raster axes
    step = max(min(max(steps[0], steps[1]), max(steps[2], steps[3])), 1.0)
    return max(1, min(math.floor(step), size // 2))


# --------------------------------------------------------------------------- the reader


@dataclass(frozen=True)
class SourceField:
    """A field on its source grid: lazy 2D array ``(y, x)`` in the base unit, CRS, file unit."""

    data: xr.DataArray
    crs: CRS
    unit: str


def source_field(ds: xr.Dataset, src: RasterField, kind: str, field: str) -> SourceField | None:
    """The field of an open file in base units on its own grid; None if the file lacks it."""
    arrays = select(ds, src, kind, field)
    if arrays is None:
        return None
    first = arrays[0]
    xdim, ydim = _spatial_dims(first, src.path, field)
    crs = raster_crs(first, src.path, field)
    unit, factor = unit_factor(first, src, kind, field)
    da = (np.hypot(*arrays) if len(arrays) == 2 else first) * factor
    extra = [d for d in da.dims if d not in (xdim, ydim)]
    many = [d for d in extra if da.sizes[d] > 1]
    if many and kind == "elevation":
        raise InputError(field, f"{src.path} has {da.sizes[many[0]]} {many[0]}s; a DEM needs one")
    if many:  # weather over several times / levels: the worst case per cell
        da = da.min(many) if kind == "visibility" else da.max(many)
    da = da.squeeze([d for d in extra if d not in many], drop=True).transpose(ydim, xdim)
    return SourceField(da, crs, unit)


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
    with open_raster(Path(src.path), field) as ds:
        source = source_field(ds, src, kind, field)
        if source is None:
            return _default(ds, src, kind, field, gx.shape)
        values, inside = sample(source.data, source.crs, frame, gx, gy)
    half = 0.5 * (x_km[1] - x_km[0]) if len(x_km) > 1 else 0.0
    airspace = np.hypot(gx, gy) <= max(np.abs(x_km).max(), np.abs(y_km).max()) + half
    outside = airspace & ~inside
    if outside.any():
        lat, lon = frame.to_latlon(gx[outside], gy[outside])
        raise InputError(
            field,
            f"{src.path} does not cover the airspace: {outside.sum() / airspace.sum():.1%} of "
            f"it lies outside the raster (uncovered cells span lat {lat.min():.3f}.."
            f"{lat.max():.3f}, lon {lon.min():.3f}..{lon.max():.3f})",
        )
    check_range(values, kind, source.unit, field)
    values = fill_missing(values, airspace, field, str(src.path))
    return np.maximum(values, 0.0) if kind == "elevation" else values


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


def fill_missing(values: np.ndarray, airspace: np.ndarray, field: str, path: str) -> np.ndarray:
    """Fill NaN cells from the nearest valid cell; error if more than MAX_MISSING of the
    airspace is missing."""
    missing = ~np.isfinite(values)
    share = (missing & airspace).sum() / max(airspace.sum(), 1)
    if share > MAX_MISSING or missing.all():
        raise InputError(
            field,
            f"{path}: {share:.1%} of the airspace is nodata / NaN (at most {MAX_MISSING:.0%})",
        )
    if not missing.any():
        return values
    _, (ii, jj) = ndimage.distance_transform_edt(missing, return_indices=True)
    return values[ii, jj]


def check_points(
    src: RasterField, kind: str, frame: Frame, points: dict[str, tuple[float, float]]
) -> None:
    """Error naming the first of ``points`` (name -> (lat, lon)) outside the raster."""
    field = f"environment.{kind}"
    with open_raster(Path(src.path), field) as ds:
        source = source_field(ds, src, kind, field)
        if source is None:
            return
        for name, (lat, lon) in points.items():
            x, y = frame.from_latlon(np.array([lat]), np.array([lon]))
            _, inside = sample(source.data, source.crs, frame, x, y)
            if not inside[0]:
                raise InputError(name, f"({lat}, {lon}) lies outside {src.path}")
