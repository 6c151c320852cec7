"""Where a waypoint may lie: inside the airspace disc, the geofence and the data.

Outside the geofence and where no raster covers the ground the whole column is no-fly, so no
search box should reach there. :class:`KeepIn` holds, on the environment's grid, the *kept*
cells (centre inside the disc and the geofence, ground covered by the data) and, for every
other cell, the nearest kept cell one cell in from the region's edge
(``scipy.ndimage.distance_transform_edt`` on the eroded region). Its :meth:`KeepIn.project`
leaves a point where it is when its cell is kept and the point lies inside the fence (exact
containment test), and otherwise moves it to the centre of that nearest cell, so the moved points
and the segments between them keep off the boundary. Every projected point lies inside the
fence and over covered ground.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import ndimage

from vastpath.env.zones import Geofence
from vastpath.errors import InputError


@dataclass(frozen=True)
class KeepIn:
    """Kept cells of a regular grid (cell centres ``x``, ``y`` km) and the way to the nearest."""

    x: np.ndarray
    y: np.ndarray
    kept: np.ndarray
    """``(ny, nx)`` bool."""
    nearest: np.ndarray
    """``(2, ny, nx)`` int: row and column of the nearest target cell: a kept cell whose eight
    neighbours are kept too (any kept cell where none is)."""
    fence: Geofence | None

    @classmethod
    def of(cls, ds: xr.Dataset, fence: Geofence | None) -> KeepIn | None:
        """The keep-in region of an environment's grids, None when neither a geofence nor
        uncovered ground restricts the disc (the search boxes already stay in the disc)."""
        no_data = ds["no_data"].values.astype(bool) if "no_data" in ds else None
        if fence is None and (no_data is None or not no_data.any()):
            return None
        x, y = ds["x"].values.astype(float), ds["y"].values.astype(float)
        centres = np.stack(np.meshgrid(x, y), axis=-1)
        kept = np.hypot(centres[..., 0], centres[..., 1]) <= float(ds.attrs["radius_km"])
        if fence is not None:
            kept &= fence.contains(centres)
        if no_data is not None:
            kept &= ~no_data
        if not kept.any():
            raise InputError("geofence", "no cell centre of the airspace grid lies inside it and "
                             "over the data: draw it larger than one cell")  # fmt: skip
        # moved points land a cell inside the region's edge where it is wider than that, so
        # the segments between them keep off the boundary
        targets = ndimage.binary_erosion(kept)
        targets = targets if targets.any() else kept
        nearest = ndimage.distance_transform_edt(~targets, return_distances=False,
                                                 return_indices=True)  # fmt: skip
        return cls(x, y, kept, np.asarray(nearest), fence)

    def _cells(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Row and column of the cell each point ``(..., 2)`` lies in (clipped to the grid)."""

        def index(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
            step = (axis[-1] - axis[0]) / (len(axis) - 1)
            return np.clip(np.rint((v - axis[0]) / step).astype(np.int64), 0, len(axis) - 1)

        return index(xy[..., 1], self.y), index(xy[..., 0], self.x)

    def _inside(self, xy: np.ndarray, cells: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
        inside = self.kept[cells]
        return inside & self.fence.contains(xy) if self.fence is not None else inside

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Whether points ``(..., 2)`` km lie in the keep-in region: in a kept cell and inside
        the fence."""
        xy = np.asarray(xy, dtype=float)
        return self._inside(xy, self._cells(xy))

    def project(self, xy: np.ndarray) -> np.ndarray:
        """Points ``(..., 2)`` km moved into the keep-in region (see the module docstring)."""
        xy = np.asarray(xy, dtype=float)
        iy, ix = cells = self._cells(xy)
        stays = self._inside(xy, cells)
        if stays.all():
            return xy
        centre = np.stack([self.x[self.nearest[1, iy, ix]], self.y[self.nearest[0, iy, ix]]], -1)
        return np.where(stays[..., None], xy, centre)
