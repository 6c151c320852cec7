"""Which arrays of a file make a field: the scenario's variable names, else the known names."""

from __future__ import annotations

import xarray as xr

from vastpath.errors import InputError
from vastpath.scenario import RasterField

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
