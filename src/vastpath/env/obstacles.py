"""Obstacle-factor cells as vertical cylinders, and closed-form clearances to them.

Layer 2 keeps its distance to obstacles (Eq. 25, Fig. 5) as the horizontal clearance from the
path to each obstacle's surface. Here the obstacle-factor mask of the environment is covered
by vertical cylinders (centre, radius, top altitude) and the clearance of points and straight
3D segments to them is computed exactly, with no sampling along the segment.

Units: horizontal positions and clearances in km (local frame), altitudes and tops in m.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import ndimage

from vastpath.env.factors import cause_masks
from vastpath.errors import InputError

DEFAULT_MAX_RADIUS_KM = 8.0


@dataclass(frozen=True)
class Cylinders:
    """``m`` vertical cylinders: axis ``xy_km`` (m, 2), ``radius_km`` (m,), ``top_m`` (m,);
    obstacle k of Fig. 5 with centre O_k and radius R_k, plus the altitudes it spans.

    ``top_m`` is the altitude of the cylinder's top; ``+inf`` for weather (the whole column).
    ``cause`` (m,) names the broken threshold (a factor of ``env.factors.FACTORS``; weather
    causes fill the column), or ``zone`` for a
    scenario's no-fly zone. ``bottom_m`` (default ``-inf``, from the ground) is the floor of a
    zone that can be flown under; ``margin_km`` (default NaN: the planner's S) its own safety
    distance.
    """

    xy_km: np.ndarray
    radius_km: np.ndarray
    top_m: np.ndarray
    cause: np.ndarray
    bottom_m: np.ndarray | None = None
    margin_km: np.ndarray | None = None
    name: np.ndarray | None = None

    def __post_init__(self) -> None:
        xy = np.asarray(self.xy_km, dtype=float).reshape(-1, 2)
        m = len(xy)
        defaults = {"bottom_m": -np.inf, "margin_km": np.nan}
        for field in ("radius_km", "top_m", "bottom_m", "margin_km"):
            value = getattr(self, field)
            arr = (np.full(m, defaults[field]) if value is None
                   else np.ascontiguousarray(value, float))  # one layout: one compiled kernel
            if arr.shape != (m,):
                raise ValueError(f"{field} needs shape ({m},), got {arr.shape}")
            object.__setattr__(self, field, arr)
        for field in ("cause", "name"):
            value = getattr(self, field)
            arr = np.asarray(value if value is not None else [""] * m, dtype=str).reshape(-1)
            if arr.shape != (m,):
                raise ValueError(f"{field} needs shape ({m},), got {arr.shape}")
            object.__setattr__(self, field, arr)
        object.__setattr__(self, "xy_km", xy)

    def margins(self, safety_km: float) -> np.ndarray:
        """Each cylinder's safety distance (km): its own margin, else S."""
        return np.where(np.isnan(self.margin_km), safety_km, self.margin_km)

    def label(self, k: int) -> str:
        """How a report names cylinder ``k``."""
        return f"{self.cause[k]} {self.name[k]}".strip() if self.name[k] else str(self.cause[k])

    @staticmethod
    def concat(*parts: Cylinders) -> Cylinders:
        """The cylinders of all ``parts`` in order."""
        fields = ("xy_km", "radius_km", "top_m", "cause", "bottom_m", "margin_km", "name")
        return Cylinders(*(np.concatenate([getattr(p, f) for p in parts]) for f in fields))

    def __len__(self) -> int:
        return len(self.radius_km)

    @classmethod
    def empty(cls) -> Cylinders:
        """No cylinders."""
        return cls(np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(0, dtype=str))

    def select(self, which: np.ndarray) -> Cylinders:
        """The cylinders picked by a boolean mask or an index array."""
        return Cylinders(self.xy_km[which], self.radius_km[which], self.top_m[which],
                         self.cause[which], self.bottom_m[which], self.margin_km[which],
                         self.name[which])  # fmt: skip

    @functools.cached_property
    def by_x(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The cylinders in ascending order of axis x: ``(order, x, y)``, the window that
        :func:`vastpath.layer2.kernels.near_clearance_km` searches."""
        order = np.argsort(self.xy_km[:, 0], kind="stable")
        xy = self.xy_km[order]
        return order, np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1])

    def near_box(self, lo_km: np.ndarray, hi_km: np.ndarray, margin_km: float = 0.0) -> Cylinders:
        """Coarse prefilter: the cylinders whose disc reaches the box ``[lo, hi]`` grown by
        ``margin_km`` (e.g. a corridor's bounding box and the safety distance S)."""
        lo = np.asarray(lo_km, dtype=float) - margin_km
        hi = np.asarray(hi_km, dtype=float) + margin_km
        gap = np.maximum(lo - self.xy_km, 0.0) + np.maximum(self.xy_km - hi, 0.0)
        return self.select(np.hypot(gap[:, 0], gap[:, 1]) <= self.radius_km)


# --------------------------------------------------------------------------- mask -> cylinders


def cylinders_from_mask(ds: xr.Dataset, max_radius_km: float = DEFAULT_MAX_RADIUS_KM) -> Cylinders:
    """Cover every obstacle cell of ``ds`` (its full square) with vertical cylinders.

    Cells outside the data (cause ``no-data``) stay cells (:mod:`vastpath.env.coverage`).
    The others are split by cause, then into 8-connected regions (``scipy.ndimage.label``),
    then by square tiles of ``floor(sqrt(2) max_radius / resolution)`` cells aligned to the grid:
    every (region, tile) group of cells becomes one cylinder centred on the group's bounding
    box, with the radius of the farthest cell corner, so no radius exceeds ``max_radius_km``.
    Terrain cylinders reach the highest elevation of their cells; weather ones have top +inf.
    """
    res = float(ds.attrs["resolution_km"])
    if not np.isfinite(max_radius_km) or max_radius_km < res / np.sqrt(2.0) - 1e-9:
        raise InputError(
            "max_radius_km",
            f"{max_radius_km} km is not a finite radius of at least half a cell's diagonal "
            f"({res / np.sqrt(2):.3g} km)",
        )
    tile = max(1, int(np.floor(np.sqrt(2.0) * max_radius_km / res + 1e-9)))
    x = ds["x"].values
    y = ds["y"].values
    elevation = ds["elevation"].values
    parts = []
    for cause, mask in cause_masks(ds).items():
        if cause == "no-data":
            continue
        labels, _ = ndimage.label(mask, structure=np.ones((3, 3), dtype=bool))
        iy, ix = np.nonzero(labels)
        if len(iy) == 0:
            continue
        n_tx = len(x) // tile + 1
        key = (labels[iy, ix].astype(np.int64) * (len(y) // tile + 1) + iy // tile) * n_tx
        key += ix // tile
        order = np.argsort(key, kind="stable")
        key, iy, ix = key[order], iy[order], ix[order]
        start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        cx = 0.5 * (x[np.minimum.reduceat(ix, start)] + x[np.maximum.reduceat(ix, start)])
        cy = 0.5 * (y[np.minimum.reduceat(iy, start)] + y[np.maximum.reduceat(iy, start)])
        group = np.repeat(np.arange(len(start)), np.diff(np.r_[start, len(key)]))
        corner = np.hypot(
            np.abs(x[ix] - cx[group]) + 0.5 * res, np.abs(y[iy] - cy[group]) + 0.5 * res
        )
        radius = np.maximum.reduceat(corner, start)
        if cause == "elevation":
            top = np.maximum.reduceat(elevation[iy, ix].astype(float), start)
        else:
            top = np.full(len(start), np.inf)
        parts.append((np.stack([cx, cy], axis=-1), radius, top, np.full(len(start), cause)))
    if not parts:
        return Cylinders.empty()
    xy, radius, top, cause = (np.concatenate(p) for p in zip(*parts, strict=True))
    return Cylinders(xy, radius, top, cause)


# --------------------------------------------------------------------------- clearances


def point_clearance_km(p: np.ndarray, cyl: Cylinders) -> np.ndarray:
    """Horizontal clearance (km) from points ``p`` (..., 3) = (x_km, y_km, alt_m) to each
    cylinder's surface, shape (..., m): axis distance minus radius (negative inside), and
    +inf where the point is above the cylinder's top (Eq. 25's d_k for a single waypoint)."""
    p = np.asarray(p, dtype=float)[..., None, :]
    d = np.hypot(p[..., 0] - cyl.xy_km[:, 0], p[..., 1] - cyl.xy_km[:, 1]) - cyl.radius_km
    return np.where((p[..., 2] <= cyl.top_m) & (p[..., 2] >= cyl.bottom_m), d, np.inf)


def segment_clearance_km(p0: np.ndarray, p1: np.ndarray, cyl: Cylinders) -> np.ndarray:
    """Horizontal clearance (km) from 3D segments ``p0 -> p1`` (..., 3) to each cylinder,
    shape (..., m), in closed form (Eq. 25's d_k along a whole segment).

    Altitude is linear along ``p(t) = p0 + t (p1 - p0)``, so the part at or below a
    cylinder's top is the parameter interval ``[t0, t1]`` that runs from the lower end point
    to where the altitude crosses the top (the whole segment if both ends are below it).
    The clearance is the 2D distance from the cylinder's axis to that sub-segment minus the
    radius (negative = penetration), or +inf when both ends, hence the segment, are above.
    """
    a = np.asarray(p0, dtype=float)[..., None, :]
    b = np.asarray(p1, dtype=float)[..., None, :]
    return _clearance(a, b, cyl.xy_km, cyl.radius_km, cyl.bottom_m, cyl.top_m)


def slab_interval(
    z0: np.ndarray, z1: np.ndarray, bottom: np.ndarray, top: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters ``[t0, t1]`` of the part of segments with altitudes ``z0 -> z1`` (linear)
    inside the altitude slab ``[bottom, top]``; ``t0 > t1`` where there is none."""
    dz = z1 - z0
    flat = dz == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = np.where(flat, -np.inf, (bottom - z0) / np.where(flat, 1.0, dz))
        tb = np.where(flat, np.inf, (top - z0) / np.where(flat, 1.0, dz))
    inside = (z0 >= bottom) & (z0 <= top)
    t0 = np.where(flat, np.where(inside, 0.0, 2.0), np.maximum(np.minimum(ta, tb), 0.0))
    t1 = np.where(flat, np.where(inside, 1.0, -1.0), np.minimum(np.maximum(ta, tb), 1.0))
    # both ends on one side of the slab: nothing inside, whatever the rounding of ta, tb says
    outside = ((z0 > top) & (z1 > top)) | ((z0 < bottom) & (z1 < bottom))
    return t0, np.where(outside, -1.0, t1)


def _clearance(
    a: np.ndarray, b: np.ndarray, axis: np.ndarray, radius: np.ndarray, bottom: np.ndarray,
    top: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """The closed form of :func:`segment_clearance_km` on broadcast arrays: segment ends
    ``a, b (..., 3)`` against axes ``(..., 2)``, radii, floors and tops ``(...)``.

    Altitude is linear along the segment, so the part inside the cylinder's altitude slab is
    one parameter interval (:func:`slab_interval`); the clearance is the 2D distance from the
    axis to that part minus the radius (negative = penetration), +inf when there is no part.
    """
    t0, t1 = slab_interval(a[..., 2], b[..., 2], bottom, top)
    ax, ay = a[..., 0] - axis[..., 0], a[..., 1] - axis[..., 1]
    ux, uy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    uu = ux * ux + uy * uy
    # a segment shorter than 1e-12 km horizontally is a point (no overflow of 1 / uu)
    inv_uu = np.divide(1.0, uu, out=np.zeros_like(uu), where=uu > 1e-24)
    foot = -(ax * ux + ay * uy) * inv_uu  # parameter of the point nearest the axis
    t = np.clip(foot, t0, np.maximum(t0, t1))
    d = np.sqrt((ax + t * ux) ** 2 + (ay + t * uy) ** 2) - radius
    return np.where(t0 <= t1, d, np.inf)
