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
- **axes**: rioxarray's names (``x``/``y``, ``longitude``/``latitude``), else the coordinates
  that CF attributes mark as x / y (``axis``, ``standard_name``, or units ``degrees_east`` /
  ``degrees_north``: ``lat``/``lon`` too).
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

One module per step: ``opening`` (paths, readers, errors), ``gdal`` (its safe configuration),
``variables`` (which arrays), ``grid`` (CRS and axes), ``units``, ``blocks`` (block means),
``resample`` (sampling at local points), ``reader`` (the field on the grid) and ``direction``
(the wind's direction from u / v components, :func:`read_wind_direction`); the names are
re-exported here (``vastpath.env.io.read_field``).
"""

from vastpath.env.io.blocks import block_means
from vastpath.env.io.direction import read_wind_direction
from vastpath.env.io.gdal import (
    GDAL_CACHE_MB,
    GDAL_DRIVERS,
    GDAL_SAFE_CONFIG,
    bound_gdal_cache,
    restrict_gdal,
)
from vastpath.env.io.grid import (
    CF_AXES,
    cf_dim,
    horizontal,
    raster_crs,
    spatial_dims,
    with_spatial_dims,
)
from vastpath.env.io.opening import (
    CHUNK,
    GRIB_SUFFIXES,
    NETCDF_SUFFIXES,
    REFUSED_SUFFIXES,
    check_path,
    open_raster,
    reading,
)
from vastpath.env.io.reader import (
    DEFAULTS,
    MAX_MISSING,
    MAX_UNCOVERED,
    DataWarning,
    SourceField,
    check_points,
    fill_missing,
    read_field,
    source_field,
)
from vastpath.env.io.resample import EAGER_PIXELS, Sampled, sample
from vastpath.env.io.units import (
    BASE_NAMES,
    BASE_UNITS,
    DIMENSIONS,
    PLAUSIBLE,
    UNIT_ALIASES,
    check_range,
    parse_unit,
    unit_factor,
)
from vastpath.env.io.variables import NAMES, STANDARD_NAMES, UV_NAMES, select

__all__ = [
    "BASE_NAMES",
    "BASE_UNITS",
    "CF_AXES",
    "CHUNK",
    "DEFAULTS",
    "DIMENSIONS",
    "EAGER_PIXELS",
    "GDAL_CACHE_MB",
    "GDAL_DRIVERS",
    "GDAL_SAFE_CONFIG",
    "GRIB_SUFFIXES",
    "MAX_MISSING",
    "MAX_UNCOVERED",
    "NAMES",
    "NETCDF_SUFFIXES",
    "PLAUSIBLE",
    "REFUSED_SUFFIXES",
    "STANDARD_NAMES",
    "UNIT_ALIASES",
    "UV_NAMES",
    "DataWarning",
    "Sampled",
    "SourceField",
    "block_means",
    "bound_gdal_cache",
    "cf_dim",
    "check_path",
    "check_points",
    "check_range",
    "fill_missing",
    "horizontal",
    "open_raster",
    "parse_unit",
    "raster_crs",
    "read_field",
    "read_wind_direction",
    "reading",
    "restrict_gdal",
    "sample",
    "select",
    "source_field",
    "spatial_dims",
    "unit_factor",
    "with_spatial_dims",
]
