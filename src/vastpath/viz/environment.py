"""Fig. 11: the environment of the airspace (elevation, visibility, wind, obstacle factor)."""

from __future__ import annotations

import os
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

from vastpath.env.factors import FACTORS, cause_masks
from vastpath.env.obstacles import Cylinders
from vastpath.viz.maps import save_figure

if TYPE_CHECKING:  # matplotlib is imported by the functions that draw, not by this module
    from matplotlib.axes import Axes
    from matplotlib.colors import Colormap

CAUSE_COLOURS = ("#f4f4f0", "#8c5a2b", "#5b6f9e", "#c0392b")
"""Free, elevation, visibility and wind obstacle cells in panel (d)."""

START_COLOUR, TARGET_COLOUR = "#2ecc71", "#f1c40f"

NEAREST_CELLS = {"interpolation": "nearest", "interpolation_stage": "data"}
"""``imshow`` keywords of the rasters: each pixel shows its nearest cell, the cells resampled
to the output's pixels before the colour map: the same pixels as colouring every cell first,
at a fraction of the cost on a grid with more cells than the axes have pixels."""


@cache
def land_cmap() -> Colormap:
    """The 'terrain' colour map without its sea blues: every elevation here is land."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    return ListedColormap(colormaps["terrain"](np.linspace(0.22, 1.0, 256)), name="land")


def obstacle_cause_grid(ds: xr.Dataset) -> np.ndarray:
    """Per cell 0 = free, 1 = elevation, 2 = visibility, 3 = wind, by the cause the obstacle
    cylinders use (:func:`vastpath.env.factors.cause_masks`)."""
    grid = np.zeros(ds["obstacle"].shape, dtype=np.int8)
    for code, mask in enumerate(cause_masks(ds).values(), start=1):
        grid[mask] = code
    return grid


def _decorate(ax: Axes, ds: xr.Dataset, title: str) -> None:
    radius = float(ds.attrs["radius_km"])
    from matplotlib.patches import Circle

    ax.add_patch(Circle((0, 0), radius, fill=False, lw=1.0, ls="--", color="k"))
    ax.plot(ds.attrs["start_x_km"], ds.attrs["start_y_km"], "^", ms=9, mfc=START_COLOUR, mec="k")
    ax.plot(0, 0, "*", ms=13, mfc=TARGET_COLOUR, mec="k")
    ax.set_title(title, fontsize=11, loc="left")
    ax.set_xlabel("x east of target (km)")
    ax.set_ylabel("y north of target (km)")
    ax.set_aspect("equal")
    lim = radius * 1.04
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)


def outline_cylinders(ax: Axes, cylinders: Cylinders, colours: object, width: float) -> None:
    """The cylinders' circles on ``ax`` as one collection in data units (not a patch each)."""
    from matplotlib.collections import EllipseCollection

    d = 2.0 * cylinders.radius_km
    ax.add_collection(
        EllipseCollection(d, d, np.zeros(len(d)), units="xy", offsets=cylinders.xy_km,
                          offset_transform=ax.transData, facecolors="none", edgecolors=colours,
                          linewidths=width)
    )  # fmt: skip


def _obstacle_panel(
    ax: Axes, ds: xr.Dataset, extent: tuple[float, ...], cylinders: Cylinders | None
) -> None:
    """Panel (d): the obstacle factor by cause, the cylinders outlined, and the legend."""
    from matplotlib.colors import BoundaryNorm, ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    cmap = ListedColormap(CAUSE_COLOURS)
    ax.imshow(
        obstacle_cause_grid(ds),
        origin="lower",
        extent=extent,
        cmap=cmap,
        norm=BoundaryNorm(np.arange(-0.5, 4.5), cmap.N),
        **NEAREST_CELLS,
    )
    if cylinders is not None:
        outline_cylinders(ax, cylinders, "0.35", 0.3)
    a = ds.attrs
    legend = [
        Patch(color=CAUSE_COLOURS[1], label=f"elevation > {a['elevation_threshold_m']:g} m"),
        Patch(color=CAUSE_COLOURS[2], label=f"visibility < {a['visibility_threshold_km']:g} km"),
        Patch(color=CAUSE_COLOURS[3], label=f"wind > {a['wind_threshold_ms']:g} m/s"),
        Line2D([], [], ls="", marker="^", ms=8, mfc=START_COLOUR, mec="k", label="start"),
        Line2D([], [], ls="", marker="*", ms=11, mfc=TARGET_COLOUR, mec="k", label="target"),
        Line2D([], [], ls="--", lw=1.0, color="k", label="airspace"),
    ]
    _decorate(ax, ds, "(d) Obstacle factor")
    ax.legend(handles=legend, loc="lower right", fontsize=8, framealpha=0.9)


def plot_environment(
    ds: xr.Dataset, path: str | os.PathLike[str], cylinders: Cylinders | None = None
) -> Path:
    """Draw the four panels of Fig. 11 to a PNG at ``path`` (atomically, no pyplot state).

    (a) elevation, (b) visibility, (c) wind speed, each with its obstacle threshold marked
    on the colour bar, (d) obstacle factor by cause; km axes, the airspace circle (dashed),
    start (triangle) and target (star). ``cylinders``, if
    given, are outlined on panel (d).
    """
    from matplotlib.figure import Figure

    x, y = ds["x"].values, ds["y"].values
    half = 0.5 * float(ds.attrs["resolution_km"])
    extent = (x[0] - half, x[-1] + half, y[0] - half, y[-1] + half)
    fig = Figure(figsize=(12, 10.5), layout="constrained")
    axes = fig.subplots(2, 2)
    panels = (
        ("elevation", "(a) Elevation", land_cmap(), "m"),
        ("visibility", "(b) Visibility", "cividis", "km"),
        ("wind", "(c) Wind speed", "YlOrRd", "m/s"),
    )
    for ax, (name, title, cmap, units) in zip(axes.flat[:3], panels, strict=True):
        image = ax.imshow(
            ds[name].values, origin="lower", extent=extent, cmap=cmap, **NEAREST_CELLS
        )
        bar = fig.colorbar(
            image, ax=ax, shrink=0.85, label=f"{ds[name].attrs['long_name']} ({units})"
        )
        bar.ax.axhline(ds.attrs[FACTORS[name].threshold_attr], color="k", lw=2.0)  # threshold
        _decorate(ax, ds, title)
    _obstacle_panel(axes.flat[3], ds, extent, cylinders)
    a, (ny, nx) = ds.attrs, ds["obstacle"].shape
    fig.suptitle(
        f"Environment {a.get('scenario', '')}: {nx} x {ny} cells at {a['resolution_km']:g} km, "
        f"{int(ds['obstacle'].values.sum()):,} obstacle cells",
        fontsize=12,
    )
    return save_figure(fig, path)
