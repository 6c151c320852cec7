"""Adaptive ring decomposition (Sec. 3.2.1) and the sub-region statistics of the layer-1 map.

Ring rule (READINGS.md: ring boundaries follow the radial distribution of obstacle cells):

1. profile: the obstacle-cell fraction in radial bins one raster cell wide, from the target out
   to the airspace radius R (``ceil(R / cell)`` bins);
2. bands: maximal runs of bins whose fraction is at least ``band_fraction``; a band gives two
   candidate boundaries, where it starts (inner edge of its first bin) and where it ends (outer
   edge of its last bin);
3. merge: consecutive candidates closer than ``min_ring_km`` chain into one group; a group
   spanning less than ``min_ring_km`` collapses to its midpoint (a narrow band becomes one
   boundary through its middle), a wider group keeps its two ends; boundaries closer than
   ``min_ring_km`` to the target or to R are dropped;
4. split: a ring wider than ``max_ring_km`` is cut evenly into ``ceil(width / max_ring_km)``;
5. the outer boundary is R.

Statistics come from one additive pass over the raster: :func:`subregion_sums` turns a block
of cells into per-sub-region sums, blocks add up, and :func:`subregion_statistics` turns the
total into means. :func:`build_map` runs the pass over row blocks of an in-memory Dataset; a
chunked reader can feed its own blocks the same way.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator

import numpy as np
import xarray as xr

from vastpath.errors import InputError
from vastpath.layer1.probability import (
    GRADED,
    factor_grade,
    is_blocked,
    selection_probability,
)
from vastpath.layer1.probmap import ProbabilityMap, grid_labels
from vastpath.scenario import Probability, Scenario

BAND_FRACTION = 0.05
"""Default obstacle-cell fraction at which a radial bin counts as part of an obstacle band."""

SUMS = ("cells", "free", "Pe", "Pv", "Pw", "elevation", "visibility", "wind")
"""Rows of the per-sub-region sums: cell and free-cell counts, graded sums over free cells,
field sums over all cells."""

BLOCK_CELLS = 1 << 20
"""Raster cells per block of the statistics pass (bounds the pass's temporary memory)."""


# --------------------------------------------------------------------------- rings


def radial_counts(block: xr.Dataset, bin_km: float, n_bins: int) -> np.ndarray:
    """Cells and obstacle cells per radial bin ``[b bin_km, (b + 1) bin_km)``, shape (2, n_bins).

    Additive over blocks; cells beyond ``n_bins * bin_km`` are left out.
    """
    rho = np.hypot(block["x"].values[None, :], block["y"].values[:, None]).ravel()
    b = (rho / bin_km).astype(np.int64)
    inside = b < n_bins
    b = b[inside]
    obstacle = block["obstacle"].values.ravel()[inside]
    return np.stack([np.bincount(b, minlength=n_bins), np.bincount(b[obstacle], minlength=n_bins)])


def band_boundaries(fraction: np.ndarray, bin_km: float, band_fraction: float) -> np.ndarray:
    """Radii (km) where obstacle bands start and end: runs of bins with ``fraction >= band``."""
    in_band = np.concatenate([[False], np.asarray(fraction) >= band_fraction, [False]])
    change = np.flatnonzero(np.diff(in_band.astype(np.int8)))  # starts and ends alternate
    return change * bin_km


def merge_boundaries(
    candidates: np.ndarray, radius_km: float, min_ring_km: float, max_ring_km: float
) -> np.ndarray:
    """Ring edges ``[0, ..., R]`` from candidate boundaries by the merge and split rule.

    See the module docstring, steps 3 to 5.
    """
    c = np.sort(np.asarray(candidates, dtype=float))
    kept: list[float] = []
    if len(c):
        cut = np.flatnonzero(np.diff(c) >= min_ring_km) + 1
        for group in np.split(c, cut):
            lo, hi = group[0], group[-1]
            kept.extend([0.5 * (lo + hi)] if hi - lo < min_ring_km else [lo, hi])
    inner = [b for b in kept if min_ring_km <= b <= radius_km - min_ring_km]
    edges = [0.0, *inner, radius_km]
    out = [0.0]
    for a, b in itertools.pairwise(edges):
        pieces = max(1, math.ceil((b - a) / max_ring_km - 1e-9))
        out.extend(np.linspace(a, b, pieces + 1)[1:])
    return np.asarray(out)


def adaptive_ring_edges(
    counts: np.ndarray,
    bin_km: float,
    radius_km: float,
    min_ring_km: float,
    max_ring_km: float,
    band_fraction: float = BAND_FRACTION,
) -> np.ndarray:
    """Sec. 3.2.1 adaptive rings: edges (km, 0 to R) from the summed :func:`radial_counts`."""
    counts = np.asarray(counts)
    fraction = np.divide(counts[1], counts[0], out=np.zeros(counts.shape[1]), where=counts[0] > 0)
    candidates = band_boundaries(fraction, bin_km, band_fraction)
    return merge_boundaries(candidates, radius_km, min_ring_km, max_ring_km)


def sector_counts(n_rings: int, sectors: list[int]) -> np.ndarray:
    """Sectors per ring, inner to outer; the last configured count repeats outward."""
    return np.asarray([sectors[min(r, len(sectors) - 1)] for r in range(n_rings)], dtype=np.int64)


# --------------------------------------------------------------------------- statistics


def subregion_sums(
    block: xr.Dataset, edges_km: np.ndarray, sectors: np.ndarray, settings: Probability
) -> np.ndarray:
    """Per-sub-region partial sums of one block of cells, shape ``(len(SUMS), K)``; additive.

    Cells are labelled once, graded by Table 1 (free cells only) and summed with ``bincount``,
    one factor at a time (its cells and grades are the pass's largest temporaries).
    """
    n_sub = int(np.sum(sectors))
    labels = grid_labels(block["x"].values, block["y"].values, edges_km, sectors).ravel()
    inside = labels >= 0
    lab = labels[inside]
    del labels
    free = ~block["obstacle"].values.ravel()[inside]
    lab_free = lab[free]

    def total(where: np.ndarray, weights: np.ndarray | None = None) -> np.ndarray:
        return np.bincount(where, weights=weights, minlength=n_sub)

    graded, summed = [], []
    for kind in GRADED:
        values = block[kind].values.ravel()[inside]
        graded.append(total(lab_free, factor_grade(kind, values[free], settings)))
        summed.append(total(lab, values))
    return np.stack([total(lab), total(lab_free), *graded, *summed])


def subregion_statistics(sums: np.ndarray) -> dict[str, np.ndarray]:
    """Finish the pass: free fraction, mean grades over free cells, mean fields over all cells.

    A sub-region without free cells gets grades 0 (its P is 0 anyway).
    """
    s = dict(zip(SUMS, np.asarray(sums, dtype=float), strict=True))
    cells, free = s["cells"], s["free"]
    if np.any(cells == 0):
        raise InputError(
            "environment.resolution_km",
            f"{int(np.sum(cells == 0))} sub-regions hold no raster cell; use a finer raster "
            "or fewer sectors",
        )
    for name in ("elevation", "visibility", "wind"):
        if not np.all(np.isfinite(s[name])):
            raise InputError(
                f"environment.{name}", "has missing (NaN) or infinite cells inside the airspace"
            )

    def per_free(v: np.ndarray) -> np.ndarray:
        return np.divide(v, free, out=np.zeros_like(v), where=free > 0)

    return {
        "free_fraction": free / cells,
        "Pe": per_free(s["Pe"]),
        "Pv": per_free(s["Pv"]),
        "Pw": per_free(s["Pw"]),
        "mean_elevation_m": s["elevation"] / cells,
        "mean_visibility_km": s["visibility"] / cells,
        "mean_wind_ms": s["wind"] / cells,
    }


def row_blocks(ds: xr.Dataset, cells: int = BLOCK_CELLS) -> Iterator[xr.Dataset]:
    """The Dataset in blocks of whole rows, about ``cells`` cells each."""
    rows = max(1, cells // max(1, ds.sizes["x"]))
    for y0 in range(0, ds.sizes["y"], rows):
        yield ds.isel(y=slice(y0, y0 + rows))


# --------------------------------------------------------------------------- the map


def _start_km(ds: xr.Dataset, scenario: Scenario) -> tuple[float, float]:
    """The scenario's start; a geo-referenced start comes projected in the environment."""
    if scenario.airspace.start_km is not None:
        return scenario.airspace.start_km
    return float(ds.attrs["start_x_km"]), float(ds.attrs["start_y_km"])


def map_from_sums(
    edges_km: np.ndarray,
    sectors: np.ndarray,
    sums: np.ndarray,
    start_km: tuple[float, float],
    settings: Probability,
) -> ProbabilityMap:
    """Finish the map from the summed :func:`subregion_sums`: statistics, Eq. 12, blocking.

    Raises :class:`InputError` if the start's sub-region is blocked.
    """
    stats = subregion_statistics(sums)
    P = selection_probability(
        stats["free_fraction"], stats["Pe"], stats["Pv"], stats["Pw"], settings.weights
    )
    prob_map = ProbabilityMap(
        edges_km, sectors, P, is_blocked(P, settings.blocked_below), start_km, stats
    )
    k = prob_map.start_subregion
    if prob_map.blocked[k]:
        raise InputError(
            "airspace.start_km",
            f"the start's sub-region (ring {prob_map.ring_of[k]}, sector {prob_map.sector_of[k]}) "
            f"is blocked (P = {P[k]:.3f} <= {settings.blocked_below}); move the start or the "
            "obstacles",
        )
    return prob_map


def build_map(ds: xr.Dataset, scenario: Scenario) -> ProbabilityMap:
    """The layer-1 map of an environment: adaptive rings, sectors, Table 1 and Eq. 12 (Sec. 3.2).

    ``ds`` holds ``elevation`` (m), ``visibility`` (km), ``wind`` (m/s) and ``obstacle`` on
    dims ``(y, x)`` with km coordinates centred on the target, and attrs ``radius_km`` and
    ``resolution_km``. Both passes (radial profile, sub-region sums) run over row blocks.
    Raises :class:`InputError` if the start's sub-region is blocked.
    """
    dec = scenario.decomposition
    radius, bin_km = float(ds.attrs["radius_km"]), float(ds.attrs["resolution_km"])
    n_bins = math.ceil(radius / bin_km)
    counts = sum(radial_counts(b, bin_km, n_bins) for b in row_blocks(ds))
    edges = adaptive_ring_edges(counts, bin_km, radius, dec.min_ring_km, dec.max_ring_km)
    sectors = sector_counts(len(edges) - 1, dec.sectors)
    sums = sum(subregion_sums(b, edges, sectors, scenario.probability) for b in row_blocks(ds))
    return map_from_sums(edges, sectors, sums, _start_km(ds, scenario), scenario.probability)
