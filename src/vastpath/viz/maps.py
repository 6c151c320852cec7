"""Polar figures of the layer-1 map: sub-region statistics (Fig. 12) and P (Fig. 13a).

Every figure is drawn by :func:`draw_polar_map`: one colour per sub-region on the ring/sector
grid (angles counter-clockwise from east, radius in km from the target), blocked sub-regions
hatched, start and target marked, then any ``overlays`` (callables ``overlay(ax, prob_map)``,
e.g. a heading sequence for Fig. 13b).
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vastpath.atomic import atomic_path
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.viz.png import png_bytes

if TYPE_CHECKING:  # matplotlib is imported by the functions that draw, not by this module
    from matplotlib.axes import Axes
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

Overlay = Callable[["Axes", ProbabilityMap], None]


def mark_start_and_target(ax: Axes, prob_map: ProbabilityMap) -> None:
    """Start (triangle) and target (star) on a polar map."""
    x, y = prob_map.start_km
    ax.plot(
        np.arctan2(y, x),
        np.hypot(x, y),
        "^",
        ms=10,
        mfc="#2ecc71",
        mec="k",
        zorder=5,
        clip_on=False,
    )
    ax.plot(0.0, 0.0, "*", ms=14, mfc="#f1c40f", mec="k", zorder=5)


def polar_grid(prob_map: ProbabilityMap, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sub-region values on one (ring, angle) grid: angle edges and a ``(n_rings, n)`` array.

    ``n`` is a multiple of every ring's sector count (and at least 256, so cell chords follow
    the arcs), each sector's value repeated over its columns.
    """
    n = math.lcm(*(int(k) for k in prob_map.sectors))
    n *= math.ceil(256 / n)
    offsets = prob_map.offsets
    grid = np.stack(
        [
            np.repeat(values[offsets[r] : offsets[r + 1]], n // prob_map.sectors[r])
            for r in range(prob_map.n_rings)
        ]
    )
    return np.linspace(0.0, 2 * np.pi, n + 1), grid


def draw_polar_map(
    ax: Axes,
    prob_map: ProbabilityMap,
    values: np.ndarray,
    *,
    cmap: str,
    label: str,
    norm: Normalize | None = None,
    hatch_blocked: bool = False,
    overlays: Sequence[Overlay] = (),
) -> None:
    """Colour each sub-region of ``prob_map`` by ``values`` on the polar axes ``ax``.

    Adds a colour bar labelled ``label``; ``hatch_blocked`` greys and hatches blocked
    sub-regions; sub-region outlines, start, target and then ``overlays`` are drawn on top.
    """
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize

    values = np.asarray(values, dtype=float)
    if hatch_blocked:
        values = np.where(prob_map.blocked, np.nan, values)
    norm = norm or Normalize(np.nanmin(values), np.nanmax(values))
    colormap = colormaps[cmap].with_extremes(bad="0.82")
    theta, grid = polar_grid(prob_map, values)
    ax.pcolormesh(theta, prob_map.edges_km, grid, cmap=colormap, norm=norm, shading="flat")
    b = prob_map.bounds
    spokes = [[(p, r0), (p, r1)] for r0, r1, p in b[:, [0, 1, 2]]]
    ax.add_collection(LineCollection(spokes, colors="white", linewidths=0.5), autolim=False)
    for r in prob_map.edges_km[1:-1]:
        ax.plot(theta, np.full_like(theta, r), color="white", lw=0.5)
    if hatch_blocked and prob_map.blocked.any():
        _hatch_blocked(ax, prob_map)
    ax.set_ylim(0, prob_map.edges_km[-1])
    ax.set_yticks(prob_map.edges_km[1:])
    ax.set_yticklabels([f"{r:.0f}" for r in prob_map.edges_km[1:]], fontsize=7)
    ax.set_rlabel_position(22.5)
    ax.tick_params(axis="x", labelsize=8)
    ax.grid(False)
    ax.figure.colorbar(ScalarMappable(norm, colormap), ax=ax, shrink=0.75, pad=0.1, label=label)
    mark_start_and_target(ax, prob_map)
    for overlay in overlays:
        overlay(ax, prob_map)


def _hatch_blocked(ax: Axes, prob_map: ProbabilityMap) -> None:
    """Hatch the blocked sub-regions, with a legend entry."""
    from matplotlib.patches import Patch

    b, k = prob_map.bounds, prob_map.blocked
    ax.bar(
        b[k, 2],
        b[k, 1] - b[k, 0],
        width=b[k, 3] - b[k, 2],
        bottom=b[k, 0],
        align="edge",
        fill=False,
        hatch="////",
        edgecolor="0.35",
        linewidth=0.4,
    )
    ax.legend(
        handles=[Patch(facecolor="0.82", edgecolor="0.35", hatch="////", label="blocked")],
        loc="lower left",
        bbox_to_anchor=(-0.04, -0.06),
        fontsize=8,
    )


def draw_probability(ax: Axes, prob_map: ProbabilityMap, overlays: Sequence[Overlay] = ()) -> None:
    """Fig. 13a on ``ax``: P of every sub-region (Eq. 12), blocked sub-regions hatched."""
    from matplotlib.colors import Normalize

    norm = Normalize(0.0, max(0.8, float(prob_map.P.max())))
    draw_polar_map(ax, prob_map, prob_map.P, cmap="RdYlGn", label="P", norm=norm,
                   hatch_blocked=True, overlays=overlays)  # fmt: skip


def save_figure(fig: Figure, path: str | os.PathLike[str], dpi: int = 110) -> Path:
    """Write ``fig`` as PNG to ``path``, atomically: the pixels of ``fig.savefig`` as RGB
    (the figures are opaque, so the alpha channel that matplotlib writes is 255 throughout),
    encoded by :func:`vastpath.viz.png.png_bytes`."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig.set_dpi(dpi)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    data = png_bytes(np.asarray(canvas.buffer_rgba()), dpi)
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


FIG12_PANELS = (
    ("mean_elevation_m", "(a) Mean elevation", "terrain", "m"),
    ("mean_visibility_km", "(b) Mean visibility", "cividis", "km"),
    ("mean_wind_ms", "(c) Mean wind speed", "YlOrRd", "m/s"),
    ("free_fraction", "(d) Free (non-obstacle) fraction", "Greys_r", "1"),
)


def plot_subregions(prob_map: ProbabilityMap, path: str | os.PathLike[str]) -> Path:
    """Fig. 12: mean elevation, visibility, wind and free fraction of every sub-region."""
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 11))  # fixed margins: a layout engine costs more than the plot
    axes = fig.subplots(
        2,
        2,
        subplot_kw={"projection": "polar"},
        gridspec_kw={"left": 0.04, "right": 0.97, "bottom": 0.04, "top": 0.91, "hspace": 0.3},
    )
    for ax, (key, title, cmap, units) in zip(axes.flat, FIG12_PANELS, strict=True):
        norm = Normalize(0, 1) if key == "free_fraction" else None
        draw_polar_map(ax, prob_map, prob_map.stats[key], cmap=cmap, label=units, norm=norm)
        ax.set_title(title, loc="left", fontsize=11)
    fig.suptitle("Sub-region environment (angles counter-clockwise from east, radii in km)")
    return save_figure(fig, path)


def plot_probability(
    prob_map: ProbabilityMap,
    path: str | os.PathLike[str],
    overlays: Sequence[Overlay] = (),
    title: str = "(a) Heading selection probability P (Eq. 12)",
) -> Path:
    """Fig. 13a: P of every sub-region, blocked sub-regions hatched; optional overlays."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 6.5))
    ax = fig.add_subplot(projection="polar")
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.08, top=0.9)
    draw_probability(ax, prob_map, overlays)
    ax.set_title(title, loc="left", fontsize=11)
    return save_figure(fig, path)
