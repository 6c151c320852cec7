"""Corridor passability: does the open space of a corridor join the start to the target?

The probability map grades sub-regions statistically (Table 1, Eq. 12), so a thin obstacle band
that crosses a whole sub-region leaves it selectable although no route can pass it, and layer 2
then has no choice but to cut through. This check runs on the raster: a cell is *closed* when
its centre lies within ``radius + S`` of the axis of a cylinder that reaches the top of the
Eq. 28 altitude band somewhere within that reach (a straight climb cannot overfly it); the
corridor (its sub-regions grown by one cell, so that the corner-to-corner moves of Eq. 11
connect, plus discs of S + one cell around the start and the target) has its open cells
labelled 4-connected, and it passes when the start and the target share a label.
:func:`passable_headings` blocks the first sub-region of the sequence that the start's open
component does not reach and plans again until a corridor passes (a vastpath addition, not in
the paper; ``planner.passable_corridor = false`` turns it off).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import ndimage

from vastpath.env.environment import Environment
from vastpath.env.obstacles import Cylinders
from vastpath.env.sampling import nearest_index
from vastpath.errors import InputError
from vastpath.layer1.planners import HeadingResult, plan_headings
from vastpath.layer1.probmap import ProbabilityMap, grid_labels
from vastpath.scenario import HeadingSettings

FOUR_CONNECTED = ndimage.generate_binary_structure(2, 1)
EIGHT_CONNECTED = ndimage.generate_binary_structure(2, 2)


def open_cells(
    ds: xr.Dataset, cylinders: Cylinders, safety_km: float, band_top_m: np.ndarray
) -> np.ndarray:
    """``(ny, nx)`` bool: False where a cell's centre lies within radius + S of the axis of a
    cylinder that cannot be overflown: its top is not below ``band_top_m`` (the highest
    altitude the Eq. 28 band allows over a cell) at every cell within that reach.

    One vectorised pass over the square window of every cylinder (no loop over cylinders).
    """
    x, y = ds["x"].values, ds["y"].values
    closed = np.zeros((len(y), len(x)), dtype=bool)
    if len(cylinders) == 0:
        return ~closed
    res = float(ds.attrs["resolution_km"])
    reach = cylinders.radius_km + safety_km
    half = np.ceil(reach / res).astype(np.int64) + 1
    side = 2 * half + 1
    size = side**2
    k = np.repeat(np.arange(len(reach)), size)
    local = np.arange(int(size.sum())) - np.repeat(np.cumsum(size) - size, size)
    iy = nearest_index(y, cylinders.xy_km[:, 1])[k] + local // side[k] - half[k]
    ix = nearest_index(x, cylinders.xy_km[:, 0])[k] + local % side[k] - half[k]
    inside = (iy >= 0) & (iy < len(y)) & (ix >= 0) & (ix < len(x))
    k, iy, ix = k[inside], iy[inside], ix[inside]
    d = np.hypot(x[ix] - cylinders.xy_km[k, 0], y[iy] - cylinders.xy_km[k, 1])
    near = d < reach[k]
    k, iy, ix = k[near], iy[near], ix[near]
    lowest_top = np.full(len(reach), np.inf)
    np.minimum.at(lowest_top, k, band_top_m[iy, ix])
    hit = cylinders.top_m[k] >= lowest_top[k]
    closed[iy[hit], ix[hit]] = True
    return ~closed


def zone_cells(env: Environment) -> np.ndarray:
    """``(ny, nx)`` bool: cells whose centre lies outside the geofence or inside a polygonal
    no-fly zone grown by its margin (the zone's altitude slab is not looked at: a corridor
    may not count on flying over or under it), and cells no raster covers."""
    x, y = env.dataset["x"].values, env.dataset["y"].values
    closed = np.zeros((len(y), len(x)), dtype=bool)
    if env.coverage is not None:
        closed |= ~env.coverage.covered
    if env.geofence is not None:
        closed |= ~env.geofence.contains(np.stack(np.meshgrid(x, y), axis=-1))
    prisms = env.prisms
    return closed | prisms.cells_within(x, y, prisms.margins(env.vehicle.safety_km))


@dataclass(frozen=True)
class PassabilityGrid:
    """What the check needs of an environment: open cells, sub-region labels, the discs
    around the start and the target, and their cells."""

    open: np.ndarray
    labels: np.ndarray
    ends: np.ndarray
    start_cell: tuple[int, int]
    target_cell: tuple[int, int]

    @classmethod
    def build(
        cls,
        ds: xr.Dataset,
        prob_map: ProbabilityMap,
        is_open: np.ndarray,
        safety_km: float,
        labels: np.ndarray | None = None,
    ) -> PassabilityGrid:
        """The open cells ``is_open`` of ``ds`` (:func:`open_cells`) labelled with
        ``prob_map``'s sub-regions (``labels``, :func:`grid_labels`, if known).

        The cells within S + one cell of the start and of the target stay open: the route must
        leave and reach them, and the exact checks of layer 2 judge how it does.
        """
        x, y = ds["x"].values, ds["y"].values
        res = float(ds.attrs["resolution_km"])
        ends = np.zeros((len(y), len(x)), dtype=bool)
        for px, py in (prob_map.start_km, (0.0, 0.0)):  # within the disc's bounding box only
            near_x = np.flatnonzero(np.abs(x - px) <= safety_km + res)
            near_y = np.flatnonzero(np.abs(y - py) <= safety_km + res)
            box = np.ix_(near_y, near_x)
            ends[box] |= (
                np.hypot(x[near_x][None, :] - px, y[near_y][:, None] - py) <= safety_km + res
            )
        if labels is None:
            labels = grid_labels(x, y, prob_map.edges_km, prob_map.sectors)

        def cell(px: float, py: float) -> tuple[int, int]:
            return int(nearest_index(y, py)), int(nearest_index(x, px))

        return cls(is_open | ends, labels, ends, cell(*prob_map.start_km), cell(0.0, 0.0))

    def first_unreached(self, sequence: np.ndarray) -> int | None:
        """Position in ``sequence`` of the first sub-region the start cannot reach through open
        corridor cells; ``len(sequence)`` when only the target is cut off; None: it passes."""
        top = max(int(self.labels.max()), int(np.max(sequence, initial=-1)))
        chosen = np.zeros(top + 2, dtype=bool)  # the last entry stands for label -1
        chosen[sequence] = True
        corridor = ndimage.binary_dilation(chosen[self.labels], EIGHT_CONNECTED)
        corridor |= self.ends
        components, _ = ndimage.label(self.open & corridor, structure=FOUR_CONNECTED)
        mine = components[self.start_cell]
        if mine == components[self.target_cell]:
            return None
        reached = np.unique(self.labels[components == mine])
        missing = np.flatnonzero(~np.isin(sequence, reached))
        return int(missing[0]) if len(missing) else len(sequence)


@dataclass(frozen=True)
class PassableHeadings:
    """The heading plan, the map it was planned on, the sub-regions found impassable (and then
    blocked) to get it, and
    whether its corridor passes."""

    heading: HeadingResult
    prob_map: ProbabilityMap
    impassable: list[int]
    passable: bool


def passable_headings(
    prob_map: ProbabilityMap,
    grid: PassabilityGrid,
    settings: HeadingSettings,
    rng: np.random.Generator,
    max_replans: int = 40,
) -> PassableHeadings:
    """Plan headings, blocking the first unreachable sub-region and replanning until the
    corridor passes; after ``max_replans`` or when no route is left, the first plan is kept
    with ``passable = False``."""
    first = heading = plan_headings(prob_map, settings, rng)
    current, impassable = prob_map, []
    for _ in range(max_replans):
        position = grid.first_unreached(heading.sequence)
        if position is None:
            return PassableHeadings(heading, current, impassable, True)
        k = int(heading.sequence[min(position, len(heading.sequence) - 1)])
        impassable.append(k)
        mask = current.blocked.copy()
        mask[k] = True
        current = dataclasses.replace(current, blocked=mask)
        try:
            heading = plan_headings(current, settings, rng)
        except InputError:
            break
    return PassableHeadings(first, prob_map, [], False)
