"""Where a raster's pixels lie: its CRS and its regular x / y axes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from pyproj import CRS, Transformer
from pyproj.exceptions import CRSError, ProjError

from vastpath.errors import InputError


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
