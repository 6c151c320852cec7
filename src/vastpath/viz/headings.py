"""Heading sequences on the polar probability map: Fig. 7-8 (one panel per method), Fig. 13b.

The course of a sequence, start -> centroid of each sub-region -> target, is drawn with
straight legs (densified, so the polar axes do not bend them) over the map drawn by
:func:`vastpath.viz.maps.draw_probability`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from vastpath.layer1.objective import course_points
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.viz.maps import Overlay, draw_probability, plot_probability, save_figure

if TYPE_CHECKING:  # matplotlib is imported by the functions that draw, not by this module
    from matplotlib.axes import Axes

COLORS = {
    "iaco": "#1f3fbf",
    "iaco-mean": "#27ae60",
    "aco": "#8e44ad",
    "ga": "#d35400",
    "dstar": "#111111",
    "exact": "#00a0a0",
}
LABELS = {
    "iaco": "IACO",
    "iaco-mean": "IACO (mean pooling)",
    "aco": "ACO",
    "ga": "GA",
    "dstar": "D* Lite",
    "exact": "exact (DP)",
}


def course_polar(prob_map: ProbabilityMap, sequence: np.ndarray, per_leg: int = 24) -> np.ndarray:
    """The course as ``(angle, radius)`` points, each straight leg sampled ``per_leg`` times.

    Angles are unwrapped so that a leg across the -x axis is not drawn the long way round.
    """
    pts = course_points(prob_map.start_km, prob_map.centroid_km, np.asarray(sequence)[None])[0]
    t = np.linspace(0.0, 1.0, per_leg, endpoint=False)[:, None, None]
    dense = (pts[:-1] + t * (pts[1:] - pts[:-1])).transpose(1, 0, 2).reshape(-1, 2)
    dense = np.vstack([dense, pts[-1:]])
    angle = np.unwrap(np.arctan2(dense[:, 1], dense[:, 0]))
    return np.stack([angle, np.hypot(dense[:, 0], dense[:, 1])], axis=1)


def sequence_overlay(sequence: np.ndarray, label: str, color: str = "#1f3fbf") -> Overlay:
    """An overlay for :func:`draw_polar_map`: the course with a dot at every centroid."""

    def draw(ax: Axes, prob_map: ProbabilityMap) -> None:
        line = course_polar(prob_map, sequence)
        ax.plot(line[:, 0], line[:, 1], "-", color=color, lw=2.0, label=label, zorder=6)
        cent = prob_map.centroid_km[np.asarray(sequence)]
        ax.plot(
            np.arctan2(cent[:, 1], cent[:, 0]),
            np.hypot(cent[:, 0], cent[:, 1]),
            "o",
            color=color,
            ms=4,
            zorder=7,
        )
        blocked_legend = ax.get_legend()
        if blocked_legend is not None:
            ax.add_artist(blocked_legend)
        ax.legend(loc="upper right", bbox_to_anchor=(1.12, 1.12), fontsize=8)

    return draw


def plot_heading_sequence(
    prob_map: ProbabilityMap,
    sequence: np.ndarray,
    path: str | os.PathLike[str],
    method: str = "iaco",
) -> Path:
    """Fig. 13b: the heading sequence that planner ``method`` chose, on the P map."""
    label = LABELS.get(method, method)
    overlay = sequence_overlay(sequence, label, COLORS.get(method, "#1f3fbf"))
    return plot_probability(
        prob_map, path, overlays=[overlay], title=f"(b) {label} heading sequence"
    )


def plot_heading_panels(
    prob_map: ProbabilityMap,
    sequences: Mapping[str, np.ndarray],
    path: str | os.PathLike[str],
    title: str,
) -> Path:
    """Fig. 7 / 8: one polar P panel per method (keys are planner names) with its sequence."""
    from matplotlib.figure import Figure

    n = len(sequences)
    cols = min(n, 2)
    rows = math.ceil(n / cols)
    fig = Figure(figsize=(6.5 * cols, 5.8 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, subplot_kw={"projection": "polar"}, squeeze=False)
    for ax, (method, seq) in zip(axes.flat, sequences.items(), strict=False):
        label = LABELS.get(method, method)
        overlay = sequence_overlay(seq, label, COLORS.get(method, "#1f3fbf"))
        draw_probability(ax, prob_map, [overlay])
        ax.set_title(label, loc="left", fontsize=11)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(title)
    return save_figure(fig, path)
