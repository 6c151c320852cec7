"""Block means of a raster window (NaN-aware), so a cell carries its area's mean."""

from __future__ import annotations

import numpy as np
import xarray as xr

from vastpath.env.io.opening import CHUNK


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
