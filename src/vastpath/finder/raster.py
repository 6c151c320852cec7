"""The passable raster: the cells a route may cross at some altitude of the Eq. 28 band while
keeping every clearance, and which constraint closes each of the others.

A cell is *closed* by a :class:`Closure` when its centre lies within ``radius + margin`` of a
cylinder that cannot be overflown (:func:`~vastpath.layer1.passability.open_cells`), inside a
polygonal zone grown by its margin (:func:`~vastpath.layer1.passability.zone_cells`), outside
the geofence, on or next to ground without data (``no_data``) or outside the airspace disc.

Conservative: a zone's altitude slab and a cylinder's floor are not looked at (no route is
counted on under or over them), and a cylinder counts as not overflyable when the band's top
is not above it at some cell within its reach. Optimistic: only cell centres are tested, so a
segment through open cells may pass up to half a cell diagonal closer than a margin. With
``grow_km`` every margin grows (and the fence and the disc shrink) by that much; with half a
cell diagonal every point of an open cell keeps its clearances, so any segment whose cells
(:func:`~vastpath.finder.search.line_of_sight`) are open keeps them horizontally.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy import ndimage

from vastpath.env.environment import Environment
from vastpath.env.obstacles import Cylinders
from vastpath.env.zones import Geofence, Prisms
from vastpath.layer1.passability import open_cells, zone_cells
from vastpath.layer2.constraints import Limits
from vastpath.refine import overflown_prisms


@dataclass(frozen=True)
class Closure:
    """The cells ``(ny, nx)`` one constraint closes, its name as a report gives it (``zone
    tower``, ``visibility``, ``geofence``, ``no-data``, ``airspace edge``) and the clearance
    (km) a route keeps from it."""

    name: str
    margin_km: float
    cells: np.ndarray
    distance_km: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)
    """Exact horizontal distance (km) of points ``(P, 2)`` to the constraint (0 inside it),
    None where only its cells are known (no-data, the disc)."""


def grid_position(env: Environment, xy_km: np.ndarray) -> np.ndarray:
    """Points ``(..., 2)`` km in the raster's cell units ``(column, row)``: cell ``(i, j)``
    spans ``[j - 0.5, j + 0.5] x [i - 0.5, i + 0.5]``."""
    x, y = env.dataset["x"].values, env.dataset["y"].values
    return (np.asarray(xy_km, dtype=float) - [x[0], y[0]]) / env.resolution_km


def grid_km(env: Environment, position: np.ndarray) -> np.ndarray:
    """Positions ``(..., 2)`` in cell units back in km (:func:`grid_position`'s inverse)."""
    x, y = env.dataset["x"].values, env.dataset["y"].values
    return np.asarray(position, dtype=float) * env.resolution_km + [x[0], y[0]]


def grid_cell(position: np.ndarray) -> np.ndarray:
    """The cells ``(..., 2)`` (row, column) that positions ``(..., 2)`` in cell units lie in."""
    return np.floor(np.asarray(position, dtype=float)[..., ::-1] + 0.5).astype(np.int64)


def safe_growth_km(env: Environment) -> float:
    """Half a cell diagonal: the growth that makes every point of an open cell clear."""
    return env.resolution_km / np.sqrt(2.0)


def closures(env: Environment, grow_km: float = 0.0, *, core: bool = False) -> list[Closure]:
    """Every constraint's closed cells, margins grown by ``grow_km``; with ``core`` the
    constraints themselves (margins 0, no growth), the obstacles that gaps lie between."""
    ds, veh = env.dataset, env.vehicle
    x, y = ds["x"].values, ds["y"].values

    def reach(margin: float) -> float:
        return 0.0 if core else margin + grow_km

    grow = 0.0 if core else grow_km
    out = []
    cyl = env.cylinders
    if len(cyl):
        band_top = veh.band.limits(env.terrain.values)[1]
        margins = cyl.margins(veh.safety_km)
        labels = np.array([cyl.label(k) for k in range(len(cyl))])
        keys = sorted({(str(a), float(m)) for a, m in zip(labels, margins, strict=True)})
        for name, m in keys:
            group = cyl.select((labels == name) & (margins == m))
            cells = ~open_cells(ds, group, reach(m), band_top)
            out.append(Closure(name, m, cells, functools.partial(_to_cylinders, group)))
    prisms = env.prisms
    margins = prisms.margins(veh.safety_km)
    over = overflown_prisms(Limits.of(env))
    for k in np.flatnonzero(~over):  # a zone the band overflies closes no cell
        one = Prisms.from_polygons(
            [prisms.edges[prisms.owner == k][:, 0]], [prisms.bottom_m[k]], [prisms.top_m[k]],
            [reach(float(margins[k]))], [prisms.name[k]],
        )  # fmt: skip
        alone = dataclasses.replace(env, prisms=one, geofence=None)
        out.append(Closure(str(prisms.name[k]), float(margins[k]), zone_cells(alone),
                           functools.partial(_to_prism, one)))  # fmt: skip
    res = env.resolution_km
    if env.geofence is not None:
        centres = np.stack(np.meshgrid(x, y), axis=-1)
        outside = ~env.geofence.contains(centres)
        if grow > 0:
            edt = ndimage.distance_transform_edt(~outside, sampling=res)
            near = ~outside & (edt < grow + 2 * res)  # candidates for the exact distance
            p = centres[near][:, None, :]
            outside[near] = env.geofence.prism.boundary_distance(p, p)[0][:, 0] < grow
        out.append(Closure("geofence", 0.0, outside, functools.partial(_to_fence, env.geofence)))
    if "no_data" in ds and ds["no_data"].values.any():
        no_data = ds["no_data"].values.astype(bool)
        # a no-data square reaches half a diagonal from its centre
        edt = ndimage.distance_transform_edt(~no_data, sampling=res)
        out.append(Closure("no-data", 0.0, no_data | (edt < grow + res / np.sqrt(2.0))
                           if grow > 0 else no_data))  # fmt: skip
    beyond = np.hypot(x[None, :], y[:, None]) > env.radius_km - grow  # no (ny, nx, 2) centres
    if beyond.any():
        out.append(Closure("airspace edge", 0.0, beyond))
    return out


def _to_cylinders(cyl: Cylinders, p: np.ndarray) -> np.ndarray:
    d = np.hypot(p[:, None, 0] - cyl.xy_km[:, 0], p[:, None, 1] - cyl.xy_km[:, 1])
    return np.maximum(d - cyl.radius_km, 0.0).min(axis=1)


def _to_prism(prism: Prisms, p: np.ndarray) -> np.ndarray:
    flat = dataclasses.replace(prism, bottom_m=np.array([-np.inf]), top_m=np.array([np.inf]))
    ends = np.column_stack([p, np.zeros(len(p))])
    return np.maximum(flat.clearance_km(ends, ends)[:, 0], 0.0)


def _to_fence(fence: Geofence, p: np.ndarray) -> np.ndarray:
    """Distance to the outside of the fence."""
    d = fence.prism.boundary_distance(p[:, None, :], p[:, None, :])[0][:, 0]
    return np.where(fence.contains(p), d, 0.0)


def passable_cells(env: Environment, grow_km: float = 0.0) -> np.ndarray:
    """``(ny, nx)`` bool: the cells no :func:`closures` entry closes (see the module
    docstring for what is conservative)."""
    shape = (len(env.dataset["y"]), len(env.dataset["x"]))
    closed = np.zeros(shape, dtype=bool)
    for c in closures(env, grow_km):
        closed |= c.cells
    return ~closed
