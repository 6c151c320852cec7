"""Figures of 3D routes: over the probability map (Fig. 13b), over the terrain in 2D (Fig. 14a,
15) and in 3D (Fig. 14b), and convergence curves (Fig. 16).

Routes are ``(N, 3)`` arrays of ``(x_km, y_km, alt_m)`` in the target-centred frame; several
routes are passed as a ``{label: route}`` mapping and drawn in one colour each.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

from vastpath.env.obstacles import Cylinders
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.viz.environment import CAUSE_COLOURS, NEAREST_CELLS, land_cmap, outline_cylinders
from vastpath.viz.headings import sequence_overlay
from vastpath.viz.maps import Overlay, plot_probability, save_figure

if TYPE_CHECKING:  # matplotlib is imported by the functions that draw, not by this module
    from matplotlib.axes import Axes

ROUTE_COLOURS = {"two-layer": "#d10fbf", "direct-amdbo": "#1f3fbf", "direct-dbo": "#e67e22"}
TITLE = {"loc": "left", "fontsize": 11, "y": 1.0}
"""Titles of Figs. 14 and 16 at the top of their axes: where matplotlib's automatic placement
puts them over axes with tick labels below only, without laying out the y ticks an extra time."""
CAUSE_COLOUR = dict(zip(("elevation", "visibility", "wind"), CAUSE_COLOURS[1:], strict=True))


def _colour(label: str, i: int) -> str:
    return ROUTE_COLOURS.get(label, f"C{i}")


def route_overlay(route: np.ndarray, label: str = "3D route", color: str = "#d10fbf") -> Overlay:
    """An overlay for the polar map: the route's ground track, straight legs kept straight."""

    def draw(ax: Axes, prob_map: ProbabilityMap) -> None:
        xy = np.asarray(route)[:, :2]
        t = np.linspace(0.0, 1.0, 24, endpoint=False)[:, None, None]
        dense = (xy[:-1] + t * (xy[1:] - xy[:-1])).transpose(1, 0, 2).reshape(-1, 2)
        dense = np.vstack([dense, xy[-1:]])
        angle = np.unwrap(np.arctan2(dense[:, 1], dense[:, 0]))
        ax.plot(angle, np.hypot(dense[:, 0], dense[:, 1]), "-", color=color, lw=1.6, label=label,
                zorder=8)  # fmt: skip
        ax.legend(loc="upper right", bbox_to_anchor=(1.12, 1.12), fontsize=8)

    return draw


def plot_route_on_map(
    prob_map: ProbabilityMap,
    sequence: np.ndarray,
    route: np.ndarray,
    path: str | os.PathLike[str],
) -> Path:
    """Fig. 13b: the heading sequence (IACO course) and the 3D route's track on the P map."""
    overlays = [sequence_overlay(sequence, "heading sequence"), route_overlay(route)]
    return plot_probability(
        prob_map, path, overlays=overlays, title="(b) Heading sequence and 3D route"
    )


def _near_route(cylinders: Cylinders, routes: Mapping[str, np.ndarray], km: float) -> Cylinders:
    pts = np.vstack([r[:, :2] for r in routes.values()])
    return cylinders.near_box(pts.min(axis=0), pts.max(axis=0), margin_km=km)


def plot_route_2d(
    ds: xr.Dataset,
    routes: Mapping[str, np.ndarray],
    cylinders: Cylinders,
    path: str | os.PathLike[str],
    title: str = "Route over the terrain",
) -> Path:
    """Fig. 14a / 15: routes over the elevation map with the obstacle cylinders outlined."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    x, y = ds["x"].values, ds["y"].values
    half = 0.5 * float(ds.attrs["resolution_km"])
    fig = Figure(figsize=(8.5, 7.5))
    fig.subplots_adjust(left=0.1, right=0.95, bottom=0.08, top=0.94)
    ax = fig.add_subplot()
    step = max(1, len(x) // 500)  # a display raster of at most ~500 px a side
    image = ax.imshow(
        ds["elevation"].values[::step, ::step],
        origin="lower",
        extent=(x[0] - half, x[-1] + half, y[0] - half, y[-1] + half),
        cmap=land_cmap(),
        **NEAREST_CELLS,
    )
    fig.colorbar(image, ax=ax, shrink=0.8, label="elevation (m)")
    outline_cylinders(ax, cylinders, [CAUSE_COLOUR.get(str(c), "k") for c in cylinders.cause], 0.6)
    handles = [Line2D([], [], color=c, lw=1, label=f"{k} cylinder")
               for k, c in CAUSE_COLOUR.items()]  # fmt: skip
    for i, (label, route) in enumerate(routes.items()):
        (line,) = ax.plot(route[:, 0], route[:, 1], ".-", color=_colour(label, i), lw=1.6, ms=4,
                          label=label)  # fmt: skip
        handles.append(line)
    ax.plot(ds.attrs["start_x_km"], ds.attrs["start_y_km"], "^", ms=10, mfc="#2ecc71", mec="k")
    ax.plot(0, 0, "*", ms=14, mfc="#f1c40f", mec="k")
    ax.legend(handles=handles, loc="lower left", fontsize=8, framealpha=0.9)
    ax.set_xlabel("x east of target (km)")
    ax.set_ylabel("y north of target (km)")
    ax.set_aspect("equal")
    ax.set_title(title, **TITLE)
    return save_figure(fig, path)


def cylinder_rings(cylinders: Cylinders, z_top_m: float, sides: int = 12) -> np.ndarray:
    """``(n, sides + 1, 3)`` closed top rings of the cylinders, each at its top capped at
    ``z_top_m`` (weather cylinders reach +inf), for one line collection."""
    phi = np.linspace(0, 2 * np.pi, sides + 1)
    r = cylinders.radius_km[:, None]
    x = cylinders.xy_km[:, :1] + r * np.cos(phi)
    y = cylinders.xy_km[:, 1:] + r * np.sin(phi)
    z = np.broadcast_to(np.minimum(cylinders.top_m, z_top_m)[:, None], x.shape)
    return np.stack([x, y, z], axis=-1)


def terrain_window(ds: xr.Dataset, routes: Mapping[str, np.ndarray], pad_km: float = 40.0
                   ) -> xr.Dataset:  # fmt: skip
    """The cells of ``ds`` within ``pad_km`` of the routes' bounding box: what Fig. 14b draws
    (a window of a window is the window itself)."""
    xy = np.vstack([r[:, :2] for r in routes.values()])
    lo, hi = xy.min(axis=0) - pad_km, xy.max(axis=0) + pad_km
    return ds.sel(x=slice(lo[0], hi[0]), y=slice(lo[1], hi[1]))


def plot_route_3d(
    ds: xr.Dataset,
    routes: Mapping[str, np.ndarray],
    cylinders: Cylinders,
    path: str | os.PathLike[str],
    title: str = "Route in 3D",
    cells: int = 110,
) -> Path:
    """Fig. 14b / 15: routes over the terrain surface in 3D, with the cylinders near them.

    The terrain is drawn on about ``cells`` x ``cells`` points around the routes; weather
    cylinders (top +inf) are drawn up to the highest route altitude.
    """
    from matplotlib.figure import Figure
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    pts = np.vstack([r for r in routes.values()])
    sub = terrain_window(ds, routes)["elevation"]
    stride = max(1, int(np.ceil(max(sub.shape) / cells)))
    sub = sub[::stride, ::stride]
    X, Y = np.meshgrid(sub["x"].values, sub["y"].values)
    fig = Figure(figsize=(10, 7.5))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.02, top=0.95)
    ax = fig.add_subplot(projection="3d")
    ax.plot_surface(X, Y, sub.values, cmap=land_cmap(), linewidth=0, antialiased=False,
                    alpha=0.75, rcount=cells, ccount=cells)  # fmt: skip
    near = _near_route(cylinders, routes, 10.0)
    rings = cylinder_rings(near, float(pts[:, 2].max()) * 1.05)
    colours = [CAUSE_COLOUR.get(str(c), "k") for c in near.cause]

    class RingsBehind(Line3DCollection):
        """Sorted behind every other collection, i.e. drawn before the terrain surface,
        where the separate ring lines used to be drawn (lines are not depth-sorted)."""

        def do_3d_projection(self) -> float:
            super().do_3d_projection()
            return np.inf

    if len(near):
        ax.add_collection3d(RingsBehind(rings, colors=colours, linewidths=0.6))
    for i, (label, route) in enumerate(routes.items()):
        ax.plot(route[:, 0], route[:, 1], route[:, 2], "-", color=_colour(label, i), lw=2.0,
                label=label)  # fmt: skip
    ax.set_xlabel("x (km)")
    ax.set_ylabel("y (km)")
    ax.set_zlabel("altitude (m)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title, **TITLE)
    ax.view_init(elev=35, azim=-115)
    return save_figure(fig, path)


def plot_convergence(
    curves: Mapping[str, tuple[np.ndarray, np.ndarray]],
    path: str | os.PathLike[str],
    xlabel: str = "iteration",
    title: str = "Convergence of the layer-2 cost (Fig. 16)",
    spreads: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
) -> Path:
    """Fig. 16: best-so-far cost against iterations (or evaluations), one curve per method.

    ``curves[label] = (x, cost)``; ``spreads[label] = (low, high)`` shades a band if given.
    The cost axis is logarithmic, since penalised and feasible costs differ by decades.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 5))
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.11, top=0.92)
    ax = fig.add_subplot()
    for i, (label, (x, f)) in enumerate(curves.items()):
        colour = _colour(label, i)
        ax.plot(x, f, "-", color=colour, lw=1.8, label=label)
        if spreads is not None and label in spreads:
            low, high = spreads[label]
            ax.fill_between(x, low, high, color=colour, alpha=0.15, lw=0)
    ax.set_yscale("log")
    # plain-text labels ("100k", "0.5"): the default 10^k labels go through mathtext, and the
    # first one in a process builds its parser, which costs more than the rest of the figure
    plain = plain_log_formatter()
    ax.yaxis.set_major_formatter(plain())
    ax.yaxis.set_minor_formatter(plain(labelOnlyBase=False))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("best cost F (Eq. 20 + penalties)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(title, **TITLE)
    return save_figure(fig, path)


def plain_number(value: float) -> str:
    """A short tick label without mathtext: ``0.05``, ``20``, ``1000``, ``100k``, ``3M``."""
    if abs(value) >= 1e15:
        return f"{value:.0e}"
    for scale, suffix in ((1e12, "T"), (1e9, "G"), (1e6, "M"), (1e4, "k")):
        if abs(value) >= scale:
            factor = 1e3 if suffix == "k" else scale
            return f"{value / factor:.3g}{suffix}"
    return f"{value:.4g}"


@cache
def plain_log_formatter() -> type:
    """matplotlib's ``LogFormatter`` (which ticks get a label: decades, and minor ticks when
    the axis spans under a decade) writing :func:`plain_number` labels."""
    from matplotlib.ticker import LogFormatter

    class PlainLogFormatter(LogFormatter):
        def __call__(self, x: float, pos: int | None = None) -> str:
            return plain_number(x) if super().__call__(x, pos) else ""

    return PlainLogFormatter
