"""The interactive report: one self-contained HTML page (plotly.js inlined, works offline).

Three figures: the 3D scene (downsampled terrain surface, obstacle cylinders as one wireframe
trace, corridor outline, route), the layer-1 probability map (one filled annular sector per
sub-region, coloured by P) and the convergence curves of the runs.

The page inlines plotly.js's *gl3d* partial bundle (1.75 MB instead of the 4.8 MB full bundle),
shipped gzipped beside this module (``plotly-gl3d.min.js.gz``, the npm package
``plotly.js-gl3d-dist-min`` at the plotly.js version of the installed plotly, MIT licence in
``plotly-gl3d.LICENSE``). Every trace drawn here is of a type in :data:`BUNDLE_TRACES`; if the
file is missing or of another plotly.js version the full bundle of plotly is inlined instead.
"""

from __future__ import annotations

import gzip
import html
import os
import re
from collections.abc import Mapping, Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
import xarray as xr
from plotly.colors import sample_colorscale
from plotly.offline import get_plotlyjs, get_plotlyjs_version

from vastpath.atomic import write_text
from vastpath.env.obstacles import Cylinders
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.probmap import ProbabilityMap

SURFACE_CELLS = 120
"""Largest terrain surface side drawn in 3D (the grid is strided down to it)."""

CYLINDER_SIDES = 12
"""Sides of each cylinder's top ring in the 3D scene."""

CYLINDER_STRUTS = 4
"""Vertical edges drawn per cylinder, from 0 m to its top."""

P_LEVELS = 10
"""Colour levels of the probability map: sub-regions are filled in one trace per level."""

BUNDLE = Path(__file__).with_name("plotly-gl3d.min.js.gz")
BUNDLE_TRACES = frozenset(
    {"cone", "isosurface", "mesh3d", "scatter", "scatter3d", "streamtube", "surface", "volume"}
)
"""Trace types of the gl3d bundle (its README)."""


@cache
def plotly_bundle() -> tuple[str, str]:
    """``(name, source)`` of the plotly.js to inline: the vendored gl3d bundle when it is there
    and of the installed plotly's plotly.js version, else plotly's full bundle."""
    if BUNDLE.is_file():
        source = gzip.decompress(BUNDLE.read_bytes()).decode("utf-8")
        found = re.search(r"plotly\.js \(gl3d[^)]*\) v(\S+)", source[:300])
        if found and found.group(1) == get_plotlyjs_version():
            return "gl3d", source
    return "full", get_plotlyjs()


def terrain_surface(env: xr.Dataset) -> go.Surface:
    """The elevation grid, strided to at most SURFACE_CELLS per side (float32 in the page)."""
    elev = env["elevation"].transpose("y", "x").values
    x, y = env["x"].values, env["y"].values
    step = max(1, int(np.ceil(max(elev.shape) / SURFACE_CELLS)))
    return go.Surface(
        x=x[::step].astype(np.float32),
        y=y[::step].astype(np.float32),
        z=elev[::step, ::step].astype(np.float32),
        colorscale="Earth",
        showscale=False,
        opacity=0.9,
        name="terrain",
        hovertemplate="x %{x:.1f} km<br>y %{y:.1f} km<br>%{z:.0f} m<extra>terrain</extra>",
    )


def cylinder_wireframe(
    cylinders: Cylinders, ceiling_m: float, sides: int = CYLINDER_SIDES
) -> np.ndarray:
    """``(n, sides + 2 + 3 * CYLINDER_STRUTS, 3)`` points of every cylinder: its closed top
    ring at the top (capped at ``ceiling_m``), then vertical edges from 0 m up to it, each
    piece followed by a NaN gap, so that all cylinders are one line trace."""
    n = len(cylinders)
    phi = np.linspace(0, 2 * np.pi, sides + 1)
    r = cylinders.radius_km[:, None]
    ring_x = cylinders.xy_km[:, :1] + r * np.cos(phi)
    ring_y = cylinders.xy_km[:, 1:] + r * np.sin(phi)
    top = np.minimum(cylinders.top_m, ceiling_m)[:, None]
    gap = np.full((n, 1), np.nan)
    at = np.arange(CYLINDER_STRUTS) * sides // CYLINDER_STRUTS

    def struts(low: np.ndarray, high: np.ndarray) -> np.ndarray:
        shape = (n, CYLINDER_STRUTS)
        pieces = (np.broadcast_to(low, shape), np.broadcast_to(high, shape), np.full(shape, np.nan))
        return np.stack(pieces, axis=2).reshape(n, -1)

    x = np.hstack([ring_x, gap, struts(ring_x[:, at], ring_x[:, at])])
    y = np.hstack([ring_y, gap, struts(ring_y[:, at], ring_y[:, at])])
    z = np.hstack([np.broadcast_to(top, ring_x.shape), gap, struts(np.zeros((n, 1)), top)])
    return np.stack([x, y, z], axis=2)


def cylinder_lines(cylinders: Cylinders, ceiling_m: float) -> go.Scatter3d:
    """All obstacle cylinders as one wireframe line trace (:func:`cylinder_wireframe`)."""
    pts = cylinder_wireframe(cylinders, ceiling_m).reshape(-1, 3).astype(np.float32)
    return go.Scatter3d(
        x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="lines", connectgaps=False,
        line={"color": "firebrick", "width": 2}, name="obstacles", hoverinfo="name",
    )  # fmt: skip


def sector_outline(bounds: np.ndarray, n: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Closed outline (x, y km) of the annular sector ``(r_in, r_out, phi0, phi1)``."""
    r_in, r_out, phi0, phi1 = bounds
    arc = np.linspace(phi0, phi1, n)
    r = np.concatenate([np.full(n, r_out), np.full(n, r_in), [r_out]])
    phi = np.concatenate([arc, arc[::-1], [phi0]])
    return r * np.cos(phi), r * np.sin(phi)


def _outlines(bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The outlines of several sectors, one after another, each followed by a NaN gap."""
    xs, ys = [], []
    for b in bounds:
        x, y = sector_outline(b)
        xs += [x, [np.nan]]
        ys += [y, [np.nan]]
    return np.concatenate(xs or [[]]), np.concatenate(ys or [[]])


def corridor_lines(corridor: Corridor, z_m: float) -> go.Scatter3d:
    """The corridor's sub-region outlines at altitude ``z_m``, as one line trace."""
    x, y = _outlines(corridor.bounds)
    return go.Scatter3d(
        x=x, y=y, z=np.where(np.isnan(x), np.nan, z_m), mode="lines", connectgaps=False,
        line={"color": "royalblue", "width": 3}, name="corridor",
    )  # fmt: skip


def route_array(plan: Mapping[str, Any]) -> np.ndarray:
    """``(N, 3)`` route nodes (x km, y km, alt m) of a plan.json dict."""
    return np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in plan["waypoints"]], dtype=float)


def scene_figure(
    env: xr.Dataset, cylinders: Cylinders | None, corridor: Corridor | None, route: np.ndarray
) -> go.Figure:
    """Terrain, obstacle cylinders, corridor and route in 3D (x, y km; altitude m)."""
    ceiling = 1.15 * max(float(env["elevation"].values.max()), float(route[:, 2].max()))
    fig = go.Figure(terrain_surface(env))
    if cylinders is not None and len(cylinders):
        fig.add_trace(cylinder_lines(cylinders, ceiling))
    if corridor is not None and len(corridor):
        fig.add_trace(corridor_lines(corridor, float(route[:, 2].max())))
    route_trace = go.Scatter3d(
        x=route[:, 0], y=route[:, 1], z=route[:, 2], mode="lines+markers", name="route",
        line={"color": "black", "width": 6}, marker={"size": 3, "color": "gold"},
    )  # fmt: skip
    fig.add_trace(route_trace)
    fig.update_layout(
        title="Route in 3D (x, y: km from the target; altitude: m above sea level)",
        scene={
            "xaxis_title": "x east (km)",
            "yaxis_title": "y north (km)",
            "zaxis_title": "altitude (m)",
            "aspectmode": "manual",
            "aspectratio": {"x": 1, "y": 1, "z": 0.35},
        },
        height=700,
        margin={"l": 0, "r": 0, "t": 50, "b": 0},
    )
    return fig


def p_level(P: np.ndarray) -> np.ndarray:
    """The colour level (0 .. P_LEVELS - 1) of each probability in [0, 1]."""
    return np.clip((np.asarray(P) * P_LEVELS).astype(int), 0, P_LEVELS - 1)


def probability_figure(prob_map: ProbabilityMap, corridor: Corridor | None) -> go.Figure:
    """Sub-regions as filled annular sectors coloured by P in :data:`P_LEVELS` levels (blocked
    ones have P = 0), one trace per level; the corridor outlined in red; hovering a sub-region's
    centroid shows its ring, sector and P."""
    b = prob_map.bounds
    levels = p_level(prob_map.P)
    colours = sample_colorscale("Viridis", (np.arange(P_LEVELS) + 0.5) / P_LEVELS)
    fig = go.Figure()
    for level in np.unique(levels):
        x, y = _outlines(b[levels == level])
        fig.add_trace(go.Scatter(
            x=x, y=y, mode="lines", fill="toself", fillcolor=colours[level],
            line={"color": "white", "width": 0.5}, hoverinfo="skip", showlegend=False,
            name=f"P {level / P_LEVELS:.1f}-{(level + 1) / P_LEVELS:.1f}",
        ))  # fmt: skip
    if corridor is not None and len(corridor):
        x, y = _outlines(corridor.bounds)
        fig.add_trace(go.Scatter(x=x, y=y, mode="lines", line={"color": "red", "width": 3},
                                 hoverinfo="skip", name="corridor"))  # fmt: skip
    text = [
        f"ring {r}, sector {s}<br>P {p:.3f}{' (blocked)' if bl else ''}"
        for r, s, p, bl in zip(
            prob_map.ring_of, prob_map.sector_of, prob_map.P, prob_map.blocked, strict=True
        )
    ]
    c = prob_map.centroid_km
    fig.add_trace(go.Scatter(
        x=c[:, 0], y=c[:, 1], mode="markers", name="sub-regions", hovertext=text,
        hoverinfo="text", showlegend=False,
        marker={"size": 6, "opacity": 0, "color": prob_map.P, "colorscale": "Viridis",
                "cmin": 0, "cmax": 1, "colorbar": {"title": {"text": "P"}}, "showscale": True},
    ))  # fmt: skip
    fig.update_layout(
        title="Layer-1 probability map (Eq. 12); corridor outlined in red",
        xaxis={"title": {"text": "x east of target (km)"}, "zeroline": False},
        yaxis={"title": {"text": "y north of target (km)"}, "zeroline": False,
               "scaleanchor": "x", "scaleratio": 1},
        plot_bgcolor="lightgrey",
        height=650,
        legend={"x": 0, "y": 1},
    )  # fmt: skip
    return fig


def convergence_figure(histories: Mapping[str, Sequence[float]]) -> go.Figure:
    """Best cost per iteration of each run (log scale when all values are positive)."""
    fig = go.Figure()
    positive = True
    for name, values in histories.items():
        y = np.asarray(values, dtype=float)
        positive &= bool(np.all(y > 0))
        fig.add_trace(go.Scatter(x=np.arange(1, len(y) + 1), y=y, mode="lines", name=name))
    fig.update_layout(
        title="Convergence",
        xaxis_title="iteration",
        yaxis_title="best cost F",
        yaxis_type="log" if positive and histories else "linear",
        height=450,
    )
    return fig


def write_report(
    path: str | os.PathLike[str],
    *,
    env: xr.Dataset,
    prob_map: ProbabilityMap | None,
    corridor: Corridor | None,
    cylinders: Cylinders | None,
    plan: Mapping[str, Any],
    histories: Mapping[str, Sequence[float]],
) -> Path:
    """Write ``report.html``: the 3D scene, the probability map (if any) and the convergence
    curves, with plotly.js (:func:`plotly_bundle`) inlined; atomically."""
    route = route_array(plan)
    figures = [scene_figure(env, cylinders, corridor, route)]
    if prob_map is not None:
        figures.append(probability_figure(prob_map, corridor))
    figures.append(convergence_figure(histories))
    metrics = plan.get("metrics", {})
    summary = ", ".join(f"{k} {v:.4g}" for k, v in metrics.items() if isinstance(v, int | float))
    title = f"vastpath report: {plan.get('method', 'plan')}"
    body = "\n".join(
        f.to_html(full_html=False, include_plotlyjs=False, div_id=f"figure-{i}")
        for i, f in enumerate(figures)
    )
    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{html.escape(title)}</title>
<script type="text/javascript">{plotly_bundle()[1]}</script>
<style>body {{ font-family: sans-serif; margin: 1em 2em; }}</style>
</head>
<body>
<h1>{html.escape(title)}</h1>
<p>{html.escape(summary)}</p>
{body}
</body>
</html>
"""
    return write_text(path, page)
