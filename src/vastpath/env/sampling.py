"""Sampling the environment grids at arbitrary points of the local frame."""

from __future__ import annotations

import numpy as np
import xarray as xr


def _fractional_index(coord: np.ndarray, value: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower cell index and weight of the upper neighbour on a regular ascending axis;
    positions beyond the outermost centres are clamped to the edge."""
    n = len(coord)
    if n == 1:
        return np.zeros(np.shape(value), dtype=np.intp), np.zeros(np.shape(value))
    f = np.clip((value - coord[0]) / (coord[1] - coord[0]), 0.0, n - 1)
    i = np.minimum(f.astype(np.intp), n - 2)
    return i, f - i


def nearest_index(coord: np.ndarray, value: np.ndarray) -> np.ndarray:
    """Index of the nearest cell centre on a regular ascending axis (clamped to the axis)."""
    i, w = _fractional_index(coord, np.asarray(value, dtype=float))
    return i + (w >= 0.5)


def bilinear(da: xr.DataArray, x_km: np.ndarray, y_km: np.ndarray) -> np.ndarray:
    """Bilinear interpolation of a ``(y, x)`` grid with regular ascending coordinates.

    ``x_km`` and ``y_km`` broadcast against each other to any shape; the result has that
    shape. Points outside the grid of cell centres take the value at the nearest edge.
    Boolean grids are interpolated as 0/1.
    """
    x_km, y_km = np.broadcast_arrays(np.asarray(x_km, dtype=float), np.asarray(y_km, dtype=float))
    values = da.transpose("y", "x").values
    ix, wx = _fractional_index(da["x"].values, x_km)
    iy, wy = _fractional_index(da["y"].values, y_km)
    ix1 = np.minimum(ix + 1, values.shape[1] - 1)
    iy1 = np.minimum(iy + 1, values.shape[0] - 1)
    bottom = values[iy, ix] * (1.0 - wx) + values[iy, ix1] * wx
    top = values[iy1, ix] * (1.0 - wx) + values[iy1, ix1] * wx
    return bottom * (1.0 - wy) + top * wy
