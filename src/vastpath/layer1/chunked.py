"""Layer-1 statistics of rasters larger than memory: the additive pass over dask chunks.

:mod:`vastpath.layer1.decomposition` computes ring profiles (:func:`radial_counts`) and
sub-region sums (:func:`subregion_sums`) block by block and adds the blocks up. Here the
blocks are the chunks of a dask-backed raster (``rioxarray.open_rasterio(..., chunks=...)``):
each chunk is read, reduced to its small partial-sum array and dropped, so memory stays at a few
chunks whatever the raster size; with a ``distributed.Client`` the chunks run on its workers.

The raster must be on the local frame: a GeoTIFF in the target-centred azimuthal-equidistant
CRS (:attr:`Frame.crs`, metres), each pixel one cell. Reproject other rasters onto that frame
first (``gdalwarp -t_srs "<Frame.crs proj string>"``, itself chunked).
"""

from __future__ import annotations

import itertools
import math
import os
from collections.abc import Callable
from pathlib import Path

import dask
import numpy as np
import xarray as xr

from vastpath.env.frame import Frame
from vastpath.env.io import bound_gdal_cache
from vastpath.errors import InputError
from vastpath.layer1.decomposition import (
    BAND_FRACTION,
    band_boundaries,
    merge_boundaries,
    radial_counts,
    sector_counts,
    subregion_statistics,
    subregion_sums,
)
from vastpath.layer1.probability import is_blocked, selection_probability
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import Scenario

CHUNK = 1024
"""Pixels per side of a chunk: 4 MB of float32, about 170 MB with the pass's temporaries."""

BlockFn = Callable[[xr.Dataset], np.ndarray]


def open_local_dem(path: str | os.PathLike[str], frame: Frame, chunk: int = CHUNK) -> xr.Dataset:
    """A DEM GeoTIFF on the local frame as a lazy Dataset: ``elevation`` (m) on ``(y, x)`` km."""
    import rioxarray

    from vastpath.env.io import check_path, restrict_gdal

    check_path(Path(path), str(path))  # local regular files only, as every raster reader
    restrict_gdal()
    try:
        da = rioxarray.open_rasterio(path, masked=True, driver="GTiff",
                                     chunks={"band": 1, "y": chunk, "x": chunk})  # fmt: skip
    except Exception as err:
        raise InputError(str(path), f"cannot be read as a GeoTIFF ({err})") from None
    if da.rio.crs is None or not frame.crs.equals(da.rio.crs.to_wkt(), ignore_axis_order=True):
        raise InputError(str(path), "is not on the target-centred frame (reproject it first)")
    da = da.isel(band=0, drop=True)
    for dim in ("x", "y"):  # ascending axes (north-up rasters store y descending)
        if da[dim][0] > da[dim][-1]:
            da = da.isel({dim: slice(None, None, -1)})
    da = da.assign_coords(x=da["x"] / 1e3, y=da["y"] / 1e3)
    return da.to_dataset(name="elevation").drop_vars("spatial_ref", errors="ignore")


def with_weather(
    ds: xr.Dataset, scenario: Scenario, visibility_km: float, wind_ms: float
) -> xr.Dataset:
    """Add constant ``visibility`` and ``wind`` and the lazy obstacle factor (Sec. 3.2.1)."""
    th = scenario.obstacles
    ds = ds.assign(
        visibility=xr.full_like(ds["elevation"], visibility_km),
        wind=xr.full_like(ds["elevation"], wind_ms),
    )
    return ds.assign(
        obstacle=(ds["elevation"] > th.elevation_m)
        | (ds["visibility"] < th.visibility_km)
        | (ds["wind"] > th.wind_ms)
    )


def additive_pass(ds: xr.Dataset, fn: BlockFn, client: object | None = None) -> np.ndarray:
    """``sum(fn(block))`` over the chunks of ``ds`` (dims ``(y, x)``, dask-backed or not).

    One task per chunk window: it computes its window of every variable (synchronously, inside
    the task), reduces it with ``fn`` and drops it, so memory holds only the windows in flight
    (one per thread or worker) whatever the raster size; the partial sums add up pairwise.
    GDAL's block cache is bounded too (:func:`vastpath.env.io.bound_gdal_cache`).
    """
    chunks = ds.unify_chunks().chunks
    ys = np.cumsum((0, *chunks.get("y", (ds.sizes["y"],))))
    xs = np.cumsum((0, *chunks.get("x", (ds.sizes["x"],))))

    def reduce_window(y0: int, y1: int, x0: int, x1: int) -> np.ndarray:
        bound_gdal_cache()  # in whichever process (worker) reads the window
        window = ds.isel(y=slice(y0, y1), x=slice(x0, x1))
        return fn(window.compute(scheduler="synchronous"))

    parts = [
        dask.delayed(reduce_window)(int(y0), int(y1), int(x0), int(x1))
        for y0, y1 in itertools.pairwise(ys)
        for x0, x1 in itertools.pairwise(xs)
    ]
    while len(parts) > 1:  # pairwise tree sum keeps the partials few
        parts = [dask.delayed(np.add)(*parts[k : k + 2]) if k + 1 < len(parts) else parts[k]
                 for k in range(0, len(parts), 2)]  # fmt: skip
    if client is not None:
        return np.asarray(client.compute(parts[0]).result())
    return np.asarray(parts[0].compute())


def chunked_map(
    ds: xr.Dataset,
    scenario: Scenario,
    start_km: tuple[float, float],
    radius_km: float,
    client: object | None = None,
) -> ProbabilityMap:
    """The layer-1 map of a chunked environment (``elevation``, ``visibility``, ``wind``,
    ``obstacle`` on ``(y, x)`` km): the rules and passes of
    :func:`vastpath.layer1.decomposition.build_map`, run chunk by chunk."""
    dec, prob = scenario.decomposition, scenario.probability
    bin_km = float(abs(ds["x"][1] - ds["x"][0]))
    n_bins = math.ceil(radius_km / bin_km)
    counts = additive_pass(ds, lambda b: radial_counts(b, bin_km, n_bins), client)
    fraction = np.divide(counts[1], counts[0], out=np.zeros(n_bins), where=counts[0] > 0)
    candidates = band_boundaries(fraction, bin_km, BAND_FRACTION)
    edges = merge_boundaries(candidates, radius_km, dec.min_ring_km, dec.max_ring_km)
    sectors = sector_counts(len(edges) - 1, dec.sectors)
    sums = additive_pass(ds, lambda b: subregion_sums(b, edges, sectors, prob), client)
    stats = subregion_statistics(sums)
    P = selection_probability(
        stats["free_fraction"], stats["Pe"], stats["Pv"], stats["Pw"], prob.weights
    )
    return ProbabilityMap(edges, sectors, P, is_blocked(P, prob.blocked_below), start_km, stats)
