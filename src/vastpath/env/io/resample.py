"""A raster sampled at local points: block-averaged when finer than the grid, gaps filled from
the nearest valid block, then interpolated linearly (xarray ``interp``)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import xarray as xr
from pyproj import CRS, Transformer
from scipy import ndimage

from vastpath.env.frame import Frame
from vastpath.env.io.blocks import block_means
from vastpath.env.io.grid import horizontal

EAGER_PIXELS = 2**22
"""A window of at most this many source pixels (32 MB as float64) is read at once; a larger
one is block-averaged chunk by chunk (dask) so only the blocks are held."""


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


def _query_pixels(
    da: xr.DataArray, flat: CRS, frame: Frame, x_km: np.ndarray, y_km: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Local points in the raster's horizontal CRS ``flat`` (``qx``, ``qy``), as fractional
    pixel indices (``fi`` rows, ``fj`` columns), and whether each lies within the raster."""
    xdim, ydim = da.rio.x_dim, da.rio.y_dim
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
    return qx, qy, fi, fj, inside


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
    qx, qy, fi, fj, inside = _query_pixels(da, flat, frame, x_km, y_km)
    nx, ny = da.sizes[xdim], da.sizes[ydim]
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
