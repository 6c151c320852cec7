"""Figures of the paper experiments: Fig. 1's grid paths, Fig. 6's sensitivity, the
convergence curves of Fig. 9 (heading planners) and Fig. 10 (optimisers on F1-F6).

The experiments compute the values (:mod:`vastpath.experiments`); these functions only draw
them, each to a PNG written atomically, with no pyplot state.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from vastpath.viz.headings import COLORS, LABELS
from vastpath.viz.maps import save_figure

if TYPE_CHECKING:  # matplotlib is imported by the functions that draw, not by this module
    from matplotlib.axes import Axes

Curve = tuple[np.ndarray, np.ndarray]


def _curve_axes(ax: Axes, xlabel: str, ylabel: str) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def plot_grid_paths(
    grid: np.ndarray,
    panels: Sequence[tuple[str, Mapping[str, Any]]],
    title: str,
    path: str | os.PathLike[str],
) -> Path:
    """Fig. 1: one panel per ``(label, record)``, its ``path`` over the obstacle grid, its
    ``cells`` and ``turns`` (and whether it crosses obstacles) in the panel title."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 3.8), layout="constrained")
    axes = fig.subplots(1, len(panels))
    for ax, (label, rec) in zip(axes, panels, strict=True):
        ax.imshow(grid.T, origin="lower", cmap="Greys", vmin=0, vmax=1.4)
        p = np.asarray(rec["path"])
        ax.plot(p[:, 0], p[:, 1], "-o", ms=2.5, lw=1.5, color="#c0392b")
        flag = "" if rec["feasible"] else ", crosses obstacles"
        ax.set_title(f"{label}: {rec['cells']} cells, {rec['turns']} turns{flag}", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(title)
    return save_figure(fig, path, dpi=120)


def plot_sensitivity(
    rows: Sequence[Mapping[str, Any]],
    base: Mapping[str, float],
    title: str,
    path: str | os.PathLike[str],
) -> Path:
    """Fig. 6: per parameter, the mean final J per value against the exact optimum (top) and
    the mean convergence curve of every value (bottom). ``rows`` hold ``parameter``,
    ``value``, ``mean_J``, ``mean_exact``, ``maps`` and ``curve``; ``base`` the other
    parameters' values, named in the panel titles."""
    from matplotlib.figure import Figure

    parameters = list(dict.fromkeys(r["parameter"] for r in rows))
    fig = Figure(figsize=(13, 7), layout="constrained")
    axes = fig.subplots(2, len(parameters), squeeze=False)
    for col, parameter in enumerate(parameters):
        mine = [r for r in rows if r["parameter"] == parameter]
        top, bottom = axes[0, col], axes[1, col]
        top.plot([float(r["value"]) for r in mine], [r["mean_J"] for r in mine], marker="o",
                 label="IACO")  # fmt: skip
        top.axhline(mine[0]["mean_exact"], color="0.4", ls="--", label="exact optimum")
        top.legend(fontsize=8)
        others = ", ".join(f"{k} {v:g}" for k, v in base.items() if k != parameter)
        top.set_title(f"{parameter} (others: {others})")
        _curve_axes(top, parameter, f"mean final J over {mine[0]['maps']} maps")
        for r in mine:
            curve = r["curve"]
            bottom.plot(np.arange(1, len(curve) + 1), curve, label=f"{parameter} = {r['value']}")
        _curve_axes(bottom, "iteration", "mean best-so-far J")
        bottom.legend(fontsize=8)
    fig.suptitle(title)
    return save_figure(fig, path, dpi=120)


def plot_heading_convergence(
    curves: Mapping[str, Mapping[str, np.ndarray]],
    optima: Mapping[str, float],
    title: str,
    path: str | os.PathLike[str],
) -> Path:
    """Fig. 9: one panel per map, the mean best-so-far J of every method
    (``curves[map][method]``) and the map's exact optimum dashed."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.2), layout="constrained")
    axes = fig.subplots(1, len(curves))
    for ax, (name, by_method) in zip(axes, curves.items(), strict=True):
        for method, y in by_method.items():
            ax.plot(np.arange(1, len(y) + 1), y, color=COLORS[method], label=LABELS[method])
        ax.axhline(optima[name], color="0.4", ls="--", label="exact optimum")
        ax.set_title(name)
        _curve_axes(ax, "iteration", "mean best-so-far J")
    axes[0].legend()
    fig.suptitle(title)
    return save_figure(fig, path, dpi=120)


def plot_function_convergence(
    curves: Mapping[str, Mapping[str, Curve]],
    xlabel: str,
    title: str,
    path: str | os.PathLike[str],
) -> Path:
    """Fig. 10: 2 x 3 panels, one per function, the mean best-so-far of every algorithm
    (``curves[function][algorithm] = (x, y)``); log y where no mean is negative."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 7.5), layout="constrained")
    axes = fig.subplots(2, 3)
    for ax, (function, by_algorithm) in zip(axes.flat, curves.items(), strict=True):
        for algorithm, (x, y) in by_algorithm.items():
            ax.plot(x, y, label=algorithm.upper(), lw=1.4)
        values = np.concatenate([y for _, y in by_algorithm.values()])
        panel = function
        if np.all(values >= 0) and np.any(values > 0):
            ax.set_yscale("log", nonpositive="mask")
            if np.any(values == 0):
                panel += " (a mean of exactly 0 is not drawn)"
        ax.set_title(panel)
        _curve_axes(ax, xlabel, "mean best-so-far f")
    axes.flat[0].legend()
    fig.suptitle(title)
    return save_figure(fig, path, dpi=120)
