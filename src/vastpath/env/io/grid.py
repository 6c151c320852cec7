"""Where a raster's pixels lie: its CRS and its regular x / y axes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError, ProjError

from vastpath.errors import InputError

LON_UNITS = frozenset({"degrees_east", "degree_east", "degrees_e", "degree_e", "degreese",
                       "degreee"})  # fmt: skip
LAT_UNITS = frozenset({"degrees_north", "degree_north", "degrees_n", "degree_n", "degreesn",
                       "degreen"})  # fmt: skip
CF_AXES = {
    "x": ("X", frozenset({"longitude", "grid_longitude", "projection_x_coordinate"}), LON_UNITS),
    "y": ("Y", frozenset({"latitude", "grid_latitude", "projection_y_coordinate"}), LAT_UNITS),
}
"""CF conventions (Sec. 4): a coordinate is the x / y axis by its ``axis`` attribute, its
``standard_name`` or, for longitude / latitude, its ``units``; also by the short names
``lon`` / ``lat``, which rioxarray does not know."""
SHORT_NAMES = {"x": "lon", "y": "lat"}
GEO_NAMES = {"x": "longitude", "y": "latitude"}


def _units(coord: xr.DataArray) -> str:
    return str(coord.attrs.get("units", "")).lower().replace(" ", "")


def cf_dim(da: xr.DataArray, axis: str) -> str | None:
    """The one dimension of ``da`` whose coordinate is the CF ``axis`` ("x" or "y") by its
    attributes (:data:`CF_AXES`); None when none or several are."""
    mark, standard, units = CF_AXES[axis]
    found = [str(d) for d in da.dims if d in da.coords and (
        str(da[d].attrs.get("axis", "")).upper() == mark
        or da[d].attrs.get("standard_name") in standard or _units(da[d]) in units
        or str(d).lower() == SHORT_NAMES[axis])]  # fmt: skip
    return found[0] if len(found) == 1 else None


def with_spatial_dims(da: xr.DataArray, path: Path, field: str) -> xr.DataArray:
    """``da`` with x / y dimensions rioxarray finds: its own names (``x``, ``longitude``, ...),
    else the CF coordinates (:func:`cf_dim`, e.g. ``lat`` / ``lon`` in degrees_north /
    degrees_east) renamed ``x`` / ``y``."""
    import rioxarray  # noqa: F401  (registers the .rio accessor)

    try:
        da.rio.x_dim, da.rio.y_dim  # noqa: B018  (raises without them)
        return da
    except Exception:
        pass
    xdim, ydim = cf_dim(da, "x"), cf_dim(da, "y")
    taken = {"x", "y"} & (set(map(str, da.coords)) - {xdim, ydim})
    if xdim is None or ydim is None or xdim == ydim or taken:
        raise InputError(field, f"{path} has no x / y (or lon / lat) axes, by name or by CF "
                         "attributes (axis, standard_name, units)")  # fmt: skip
    out = da.rename({xdim: "x", ydim: "y"})
    for axis, dim in (("x", xdim), ("y", ydim)):  # keep what the lost name said (CF's words)
        if geographic(da[dim], axis):
            out = out.assign_coords({axis: out[axis].assign_attrs(standard_name=GEO_NAMES[axis])})
    return out


def geographic(coord: xr.DataArray, axis: str) -> bool:
    """Whether ``coord`` is a longitude (``axis`` "x") or latitude ("y") in degrees: by its
    name, ``standard_name`` or units."""
    name = str(coord.name).lower()
    return (name in (SHORT_NAMES[axis], GEO_NAMES[axis])
            or coord.attrs.get("standard_name") == GEO_NAMES[axis]
            or _units(coord) in CF_AXES[axis][2])  # fmt: skip


def raster_crs(da: xr.DataArray, path: Path, field: str) -> CRS:
    """The CRS of ``da``: from the file, or WGS 84 for latitude / longitude axes."""
    import rioxarray  # noqa: F401  (registers the .rio accessor)

    try:
        crs = da.rio.crs
    except Exception as err:
        raise InputError(field, f"{path} has a CRS that cannot be parsed ({err})") from None
    if crs is None:
        if geographic(da[da.rio.x_dim], "x") and geographic(da[da.rio.y_dim], "y"):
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


def spatial_dims(da: xr.DataArray, path: Path, field: str) -> tuple[str, str]:
    """The x and y dimension names of ``da``; error unless both axes are regular, of two
    pixels or more."""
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
