"""The interactive report: one self-contained HTML page (plotly.js inlined, works offline).

Three figures: the 3D scene (downsampled terrain surface, obstacle cylinders, corridor outline,
route), the layer-1 probability map (one annular sector per sub-region, coloured by P), and the
convergence curves of the runs.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
import xarray as xr
from plotly.offline import get_plotlyjs

from vastpath.atomic import write_text
from vastpath.env.obstacles import Cylinders
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.probmap import ProbabilityMap

SURFACE_CELLS = 120
"""Largest terrain surface side drawn in 3D (the grid is strided down to it)."""

CYLINDER_SIDES = 24


def terrain_surface(env: xr.Dataset) -> go.Surface:
    """The elevation grid, strided to at most SURFACE_CELLS per side."""
    elev = env["elevation"].transpose("y", "x")
    step = max(1, int(np.ceil(max(elev.shape) / SURFACE_CELLS)))
    sub = elev.isel(x=slice(None, None, step), y=slice(None, None, step))
    return go.Surface(
        x=sub["x"].values,
        y=sub["y"].values,
        z=sub.values,
        colorscale="Earth",
        showscale=False,
        opacity=0.9,
        name="terrain",
        hovertemplate="x %{x:.1f} km<br>y %{y:.1f} km<br>%{z:.0f} m<extra>terrain</extra>",
    )


def cylinder_mesh(cylinders: Cylinders, ceiling_m: float) -> go.Mesh3d:
    """All cylinder walls as one triangle mesh, from 0 m to the top (capped at the ceiling)."""
    k = CYLINDER_SIDES
    phi = np.linspace(0, 2 * np.pi, k, endpoint=False)
    ring_x = cylinders.xy_km[:, :1] + cylinders.radius_km[:, None] * np.cos(phi)
    ring_y = cylinders.xy_km[:, 1:] + cylinders.radius_km[:, None] * np.sin(phi)
    top = np.minimum(cylinders.top_m, ceiling_m)[:, None] * np.ones(k)
    x = np.concatenate([ring_x, ring_x], axis=1).ravel()  # per cylinder: k bottom, k top
    y = np.concatenate([ring_y, ring_y], axis=1).ravel()
    z = np.concatenate([np.zeros_like(top), top], axis=1).ravel()
    base = (np.arange(len(cylinders)) * 2 * k)[:, None]
    a = np.arange(k)
    b = (a + 1) % k
    i = np.concatenate([base + a, base + b], axis=1).ravel()
    j = np.concatenate([base + b, base + k + b], axis=1).ravel()
    kk = np.concatenate([base + k + a, base + k + a], axis=1).ravel()
    return go.Mesh3d(
        x=x, y=y, z=z, i=i, j=j, k=kk, color="firebrick", opacity=0.35, name="obstacles",
        hoverinfo="name", showlegend=True,
    )  # fmt: skip


def sector_outline(bounds: np.ndarray, n: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Closed outline (x, y km) of the annular sector ``(r_in, r_out, phi0, phi1)``."""
    r_in, r_out, phi0, phi1 = bounds
    arc = np.linspace(phi0, phi1, n)
    r = np.concatenate([np.full(n, r_out), np.full(n, r_in), [r_out]])
    phi = np.concatenate([arc, arc[::-1], [phi0]])
    return r * np.cos(phi), r * np.sin(phi)


def corridor_lines(corridor: Corridor, z_m: float) -> go.Scatter3d:
    """The corridor's sub-region outlines at altitude ``z_m``, as one line trace."""
    xs, ys = [], []
    for b in corridor.bounds:
        x, y = sector_outline(b)
        xs += [*x, None]
        ys += [*y, None]
    return go.Scatter3d(
        x=xs, y=ys, z=[z_m if v is not None else None for v in xs], mode="lines",
        line={"color": "royalblue", "width": 3}, name="corridor",
    )  # fmt: skip


def route_array(plan: Mapping[str, Any]) -> np.ndarray:
    """``(N, 3)`` route nodes (x km, y km, alt m) of a plan.json dict."""
    return np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in plan["waypoints"]], dtype=float)


def scene_figure(
    env: xr.Dataset, cylinders: Cylinders | None, corridor: Corridor | None, route: np.ndarray
) -> go.Figure:
    """Terrain, obstacle cylinders, corridor and route in 3D (x, y km; altitude m)."""
    ceiling = 1.15 * max(float(env["elevation"].max()), float(route[:, 2].max()))
    fig = go.Figure(terrain_surface(env))
    if cylinders is not None and len(cylinders):
        fig.add_trace(cylinder_mesh(cylinders, ceiling))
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


def probability_figure(prob_map: ProbabilityMap, corridor: Corridor | None) -> go.Figure:
    """Sub-regions as polar bars coloured by P (blocked ones have P = 0); the corridor outlined."""
    b = prob_map.bounds
    theta = np.degrees(0.5 * (b[:, 2] + b[:, 3]))
    width = np.degrees(b[:, 3] - b[:, 2])
    text = [
        f"ring {r}, sector {s}<br>P {p:.3f}{' (blocked)' if bl else ''}"
        for r, s, p, bl in zip(
            prob_map.ring_of, prob_map.sector_of, prob_map.P, prob_map.blocked, strict=True
        )
    ]
    in_corridor = np.zeros(prob_map.n_subregions, dtype=bool)
    if corridor is not None:
        in_corridor[corridor.subregions] = True
    bars = go.Barpolar(
        r=b[:, 1] - b[:, 0], base=b[:, 0], theta=theta, width=width,
        marker={
            "color": prob_map.P, "colorscale": "Viridis", "cmin": 0, "cmax": 1,
            "colorbar": {"title": "P"},
            "line": {"color": np.where(in_corridor, "red", "white"),
                     "width": np.where(in_corridor, 3, 0.5)},
        },
        hovertext=text, hoverinfo="text", name="sub-regions",
    )  # fmt: skip
    fig = go.Figure(bars)
    fig.update_layout(
        title="Layer-1 probability map (Eq. 12); corridor outlined in red",
        polar={
            "angularaxis": {"rotation": 0, "direction": "counterclockwise"},
            "radialaxis": {"title": "km from target"},
            "bgcolor": "lightgrey",
        },
        height=650,
    )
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
    curves, with plotly.js inlined; atomically."""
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
<script type="text/javascript">{get_plotlyjs()}</script>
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
