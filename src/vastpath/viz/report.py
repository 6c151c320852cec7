"""The interactive report: one self-contained HTML page (plotly.js inlined, works offline).

Four figures: the 3D scene (downsampled terrain surface, obstacle cylinders as one wireframe
trace, corridor outline, route), a 2D map (route, the plan's zones and geofence, the cells
outside the data coverage), the layer-1 probability map (one filled annular sector per
sub-region, coloured by P) and the convergence curves of the runs. No tile server: the map is
drawn on the local frame's axes.

The page inlines plotly.js's *gl3d* partial bundle (1.75 MB instead of the 4.8 MB full bundle),
shipped gzipped beside this module (``plotly-gl3d.min.js.gz``, the npm package
``plotly.js-gl3d-dist-min`` at the plotly.js version of the installed plotly, MIT licence in
``plotly-gl3d.LICENSE``). Every trace drawn here is of a type in :data:`BUNDLE_TRACES`; if the
file is missing or of another plotly.js version the full bundle of plotly is inlined instead.

Figures are plain dicts in plotly.js's JSON schema (``{"data": [...], "layout": {...}}``, with
plotly's default template), arrays as base64 typed arrays: building ``plotly.graph_objects``
validated every property through a validator table that costs more than the page itself.
``plotly.graph_objects.Figure(fig)`` validates one (the tests do).
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import os
import re
from collections.abc import Mapping, Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import plotly
import xarray as xr
from plotly.colors import cyclical, diverging, make_colorscale, sample_colorscale, sequential
from plotly.offline import get_plotlyjs, get_plotlyjs_version

from vastpath.atomic import write_text
from vastpath.env.obstacles import Cylinders
from vastpath.layer1.corridor import Corridor
from vastpath.layer1.probmap import ProbabilityMap

Figure = dict[str, Any]
"""A plotly figure as JSON-ready dicts: ``{"data": [trace, ...], "layout": {...}}``."""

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

TYPED = {"float32": "f4", "float64": "f8", "int32": "i4", "int8": "i1", "uint8": "u1"}
"""numpy dtypes -> plotly.js typed-array codes."""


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


@cache
def plotly_template() -> dict[str, Any]:
    """plotly's default ('plotly') template, as plotly.py would embed it (empty if missing)."""
    path = Path(plotly.__file__).parent / "package_data" / "templates" / "plotly.json"
    return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}


def get_colorscale(name: str) -> list[list[Any]]:
    """plotly's named colour scale, ``plotly.colors.get_colorscale(name)`` (the last of the
    sequential, diverging and cyclical scales of that name, as plotly looks it up), without
    importing plotly's validators and narwhals (about 25 ms, a tenth of the report)."""
    for scales in (cyclical, diverging, sequential):
        colours = getattr(scales, name, None)
        if isinstance(colours, list):
            return make_colorscale(colours)
    raise ValueError(f"no plotly colour scale {name!r}")


def typed(values: Any, dtype: str = "float64") -> dict[str, str]:
    """``values`` as a plotly.js typed array spec (base64 of the raw bytes; NaN is a gap)."""
    a = np.ascontiguousarray(values, dtype=dtype)
    spec = {"dtype": TYPED[a.dtype.name], "bdata": base64.b64encode(a.tobytes()).decode("ascii")}
    if a.ndim > 1:
        spec["shape"] = ", ".join(str(n) for n in a.shape)
    return spec


def _title(text: str) -> dict[str, str]:
    return {"text": text}


def terrain_surface(ds: xr.Dataset) -> dict[str, Any]:
    """The elevation grid, strided to at most SURFACE_CELLS per side (float32 in the page)."""
    elev = ds["elevation"].transpose("y", "x").values
    x, y = ds["x"].values, ds["y"].values
    step = max(1, int(np.ceil(max(elev.shape) / SURFACE_CELLS)))
    return {
        "type": "surface",
        "x": typed(x[::step], "float32"),
        "y": typed(y[::step], "float32"),
        "z": typed(elev[::step, ::step], "float32"),
        "colorscale": get_colorscale("Earth"),
        "showscale": False,
        "opacity": 0.9,
        "name": "terrain",
        "hovertemplate": "x %{x:.1f} km<br>y %{y:.1f} km<br>%{z:.0f} m<extra>terrain</extra>",
    }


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
        return np.stack(pieces, axis=2).reshape(n, 3 * CYLINDER_STRUTS)

    x = np.hstack([ring_x, gap, struts(ring_x[:, at], ring_x[:, at])])
    y = np.hstack([ring_y, gap, struts(ring_y[:, at], ring_y[:, at])])
    z = np.hstack([np.broadcast_to(top, ring_x.shape), gap, struts(np.zeros((n, 1)), top)])
    return np.stack([x, y, z], axis=2)


def cylinder_lines(cylinders: Cylinders, ceiling_m: float) -> dict[str, Any]:
    """All obstacle cylinders as one wireframe line trace (:func:`cylinder_wireframe`)."""
    pts = cylinder_wireframe(cylinders, ceiling_m).reshape(-1, 3)
    return {
        "type": "scatter3d", "mode": "lines", "name": "obstacles", "hoverinfo": "name",
        "x": typed(pts[:, 0], "float32"), "y": typed(pts[:, 1], "float32"),
        "z": typed(pts[:, 2], "float32"), "connectgaps": False,
        "line": {"color": "firebrick", "width": 2},
    }  # fmt: skip


def sector_outline(bounds: np.ndarray, n: int = 16) -> tuple[np.ndarray, np.ndarray]:
    """Closed outline (x, y km) of the annular sector ``(r_in, r_out, phi0, phi1)``."""
    r_in, r_out, phi0, phi1 = bounds
    arc = np.linspace(phi0, phi1, n)
    r = np.concatenate([np.full(n, r_out), np.full(n, r_in), [r_out]])
    phi = np.concatenate([arc, arc[::-1], [phi0]])
    return r * np.cos(phi), r * np.sin(phi)


def outlines(bounds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The outlines of several sectors, one after another, each followed by a NaN gap."""
    xs, ys = [], []
    for b in bounds:
        x, y = sector_outline(b)
        xs += [x, [np.nan]]
        ys += [y, [np.nan]]
    return np.concatenate(xs or [[]]), np.concatenate(ys or [[]])


def corridor_lines(corridor: Corridor, z_m: float) -> dict[str, Any]:
    """The corridor's sub-region outlines at altitude ``z_m``, as one line trace."""
    x, y = outlines(corridor.bounds)
    return {
        "type": "scatter3d", "mode": "lines", "name": "corridor", "connectgaps": False,
        "x": typed(x), "y": typed(y), "z": typed(np.where(np.isnan(x), np.nan, z_m)),
        "line": {"color": "royalblue", "width": 3},
    }  # fmt: skip


def route_array(plan: Mapping[str, Any]) -> np.ndarray:
    """``(N, 3)`` route nodes (x km, y km, alt m) of a plan.json dict."""
    return np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in plan["waypoints"]], dtype=float)


def scene_figure(
    ds: xr.Dataset, cylinders: Cylinders | None, corridor: Corridor | None, route: np.ndarray
) -> Figure:
    """Terrain, obstacle cylinders, corridor and route in 3D (x, y km; altitude m)."""
    ceiling = 1.15 * max(float(ds["elevation"].values.max()), float(route[:, 2].max()))
    data = [terrain_surface(ds)]
    if cylinders is not None and len(cylinders):
        data.append(cylinder_lines(cylinders, ceiling))
    if corridor is not None and len(corridor):
        data.append(corridor_lines(corridor, float(route[:, 2].max())))
    data.append({
        "type": "scatter3d", "mode": "lines+markers", "name": "route",
        "x": typed(route[:, 0]), "y": typed(route[:, 1]), "z": typed(route[:, 2]),
        "line": {"color": "black", "width": 6}, "marker": {"size": 3, "color": "gold"},
    })  # fmt: skip
    layout = {
        "title": _title("Route in 3D (x, y: km from the target; altitude: m above sea level)"),
        "scene": {
            "xaxis": {"title": _title("x east (km)")},
            "yaxis": {"title": _title("y north (km)")},
            "zaxis": {"title": _title("altitude (m)")},
            "aspectmode": "manual",
            "aspectratio": {"x": 1, "y": 1, "z": 0.35},
        },
        "height": 700,
        "margin": {"l": 0, "r": 0, "t": 50, "b": 0},
    }
    return {"data": data, "layout": layout}


def _rings(points: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Closed rings (x, y km) one after another, each followed by a NaN gap."""
    xs, ys = [], []
    for p in points:
        xs += [p[:, 0], p[:1, 0], [np.nan]]
        ys += [p[:, 1], p[:1, 1], [np.nan]]
    return np.concatenate(xs or [[]]), np.concatenate(ys or [[]])


def _zone_ring(zone: Mapping[str, Any]) -> np.ndarray:
    """A plan.json zone's outline (km): its polygon, or its cylinder's circle."""
    if zone["kind"] == "polygon":
        return np.asarray(zone["vertices_km"], dtype=float)
    phi = np.linspace(0.0, 2.0 * np.pi, 4 * CYLINDER_SIDES, endpoint=False)
    r = zone["radius_m"] / 1e3
    return np.asarray(zone["center_km"], float) + r * np.column_stack([np.cos(phi), np.sin(phi)])


def _slab(zone: Mapping[str, Any]) -> str:
    low, high = zone.get("floor_m"), zone.get("ceiling_m")
    return (f"{'ground' if low is None else f'{low:g} m'} to "
            f"{'no top' if high is None else f'{high:g} m'} AMSL")  # fmt: skip


def map_figure(ds: xr.Dataset, plan: Mapping[str, Any]) -> Figure:
    """The route on a 2D map with the plan's zones (filled, named with their floor and
    ceiling on hover), its geofence (dashed) and the cells no raster covers (grey squares)."""
    data: list[dict[str, Any]] = []
    if "no_data" in ds and ds["no_data"].values.any():
        mask = ds["no_data"].transpose("y", "x").values.astype(bool)
        step = max(1, int(np.ceil(max(mask.shape) / SURFACE_CELLS)))
        iy, ix = np.nonzero(mask[::step, ::step])
        x, y = ds["x"].values[::step][ix], ds["y"].values[::step][iy]
        cell = float(abs(ds["x"].values[1] - ds["x"].values[0])) * step
        data.append({"type": "scatter", "mode": "markers", "name": "outside the data",
                     "x": typed(x, "float32"), "y": typed(y, "float32"), "hoverinfo": "name",
                     "marker": {"symbol": "square", "color": "grey", "opacity": 0.5,
                                "size": 4}, "text": f"cells of {cell:.3g} km"})  # fmt: skip
    zones = plan.get("zones") or []
    if zones:
        rings = [_zone_ring(z) for z in zones]
        x, y = _rings(rings)
        data.append({"type": "scatter", "mode": "lines", "name": "zones", "fill": "toself",
                     "x": typed(x), "y": typed(y), "hoverinfo": "skip", "connectgaps": False,
                     "fillcolor": "rgba(178, 34, 34, 0.3)",
                     "line": {"color": "firebrick", "width": 1}})  # fmt: skip
        centres = np.array([r.mean(axis=0) for r in rings])
        text = [f"{z.get('name') or f'zone {i}'}: {_slab(z)}" for i, z in enumerate(zones)]
        data.append({"type": "scatter", "mode": "markers", "name": "zone names",
                     "x": typed(centres[:, 0]), "y": typed(centres[:, 1]), "hovertext": text,
                     "hoverinfo": "text", "showlegend": False,
                     "marker": {"size": 8, "opacity": 0}})  # fmt: skip
    fence = plan.get("geofence_km")
    if fence:
        x, y = _rings([np.asarray(fence, dtype=float)])
        data.append({"type": "scatter", "mode": "lines", "name": "geofence", "x": typed(x),
                     "y": typed(y), "line": {"color": "darkorange", "width": 2, "dash": "dash"},
                     "hoverinfo": "name"})  # fmt: skip
    route = route_array(plan)
    data.append({"type": "scatter", "mode": "lines+markers", "name": "route",
                 "x": typed(route[:, 0]), "y": typed(route[:, 1]),
                 "hovertemplate": "x %{x:.2f} km<br>y %{y:.2f} km<extra>route</extra>",
                 "line": {"color": "black", "width": 3},
                 "marker": {"size": 5, "color": "gold"}})  # fmt: skip
    layout = {
        "title": _title("Map: route, zones, geofence and data coverage (km from the target)"),
        "xaxis": {"title": _title("x east of target (km)"), "zeroline": False},
        "yaxis": {"title": _title("y north of target (km)"), "zeroline": False,
                  "scaleanchor": "x", "scaleratio": 1},
        "height": 650,
        "legend": {"x": 0, "y": 1},
    }  # fmt: skip
    return {"data": data, "layout": layout}


def p_level(P: np.ndarray) -> np.ndarray:
    """The colour level (0 .. P_LEVELS - 1) of each probability in [0, 1]."""
    return np.clip((np.asarray(P) * P_LEVELS).astype(int), 0, P_LEVELS - 1)


def probability_figure(prob_map: ProbabilityMap, corridor: Corridor | None) -> Figure:
    """Sub-regions as filled annular sectors coloured by P in :data:`P_LEVELS` levels (blocked
    ones have P = 0), one trace per level; the corridor outlined in red; hovering a sub-region's
    centroid shows its ring, sector and P."""
    b = prob_map.bounds
    levels = p_level(prob_map.P)
    colours = sample_colorscale(get_colorscale("Viridis"), (np.arange(P_LEVELS) + 0.5) / P_LEVELS)
    data: list[dict[str, Any]] = []
    for level in np.unique(levels):
        x, y = outlines(b[levels == level])
        data.append({
            "type": "scatter", "mode": "lines", "x": typed(x, "float32"), "y": typed(y, "float32"),
            "fill": "toself", "fillcolor": colours[level], "hoverinfo": "skip",
            "line": {"color": "white", "width": 0.5}, "showlegend": False,
            "name": f"P {level / P_LEVELS:.1f}-{(level + 1) / P_LEVELS:.1f}",
        })  # fmt: skip
    if corridor is not None and len(corridor):
        x, y = outlines(corridor.bounds)
        data.append({"type": "scatter", "mode": "lines", "x": typed(x, "float32"),
                     "y": typed(y, "float32"), "line": {"color": "red", "width": 3},
                     "hoverinfo": "skip", "name": "corridor"})  # fmt: skip
    text = [
        f"ring {r}, sector {s}<br>P {p:.3f}{' (blocked)' if bl else ''}"
        for r, s, p, bl in zip(
            prob_map.ring_of, prob_map.sector_of, prob_map.P, prob_map.blocked, strict=True
        )
    ]
    c = prob_map.centroid_km
    data.append({
        "type": "scatter", "mode": "markers", "name": "sub-regions", "showlegend": False,
        "x": typed(c[:, 0]), "y": typed(c[:, 1]), "hovertext": text, "hoverinfo": "text",
        "marker": {"size": 6, "opacity": 0, "color": typed(prob_map.P),
                   "colorscale": get_colorscale("Viridis"), "cmin": 0, "cmax": 1,
                   "colorbar": {"title": _title("P")}, "showscale": True},
    })  # fmt: skip
    layout = {
        "title": _title("Layer-1 probability map (Eq. 12); corridor outlined in red"),
        "xaxis": {"title": _title("x east of target (km)"), "zeroline": False},
        "yaxis": {"title": _title("y north of target (km)"), "zeroline": False,
                  "scaleanchor": "x", "scaleratio": 1},
        "plot_bgcolor": "lightgrey",
        "height": 650,
        "legend": {"x": 0, "y": 1},
    }  # fmt: skip
    return {"data": data, "layout": layout}


def convergence_figure(histories: Mapping[str, Sequence[float]]) -> Figure:
    """Best cost per iteration of each run (log scale when all values are positive)."""
    data = []
    positive = True
    for name, values in histories.items():
        y = np.asarray(values, dtype=float)
        positive &= bool(np.all(y > 0))
        data.append({"type": "scatter", "mode": "lines", "name": name,
                     "x": typed(np.arange(1, len(y) + 1), "int32"), "y": typed(y)})  # fmt: skip
    layout = {
        "title": _title("Convergence"),
        "xaxis": {"title": _title("iteration")},
        "yaxis": {"title": _title("best cost F"),
                  "type": "log" if positive and histories else "linear"},
        "height": 450,
    }  # fmt: skip
    return {"data": data, "layout": layout}


def figure_html(fig: Figure, div_id: str) -> str:
    """A ``<div>`` and the script that draws ``fig`` into it (plotly's template applied)."""
    layout = {"template": plotly_template(), **fig["layout"]}
    height = int(layout.get("height", 450))
    args = ", ".join(  # "<\/" keeps any "</script>" in a string from closing the script
        json.dumps(v, separators=(",", ":")).replace("</", "<\\/") for v in (fig["data"], layout)
    )
    return (
        f'<div id="{div_id}" class="plotly-graph-div" style="height:{height}px; width:100%;">'
        f'</div>\n<script type="text/javascript">Plotly.newPlot("{div_id}", {args}, '
        '{"responsive": true});</script>'
    )


def _table(header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
    def cell(v: Any) -> str:
        text = f"{v:.6g}" if isinstance(v, float) else ("" if v is None else str(v))
        return f"<td>{html.escape(text)}</td>"

    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(cell(v) for v in row) + "</tr>" for row in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def plan_summary_html(plan: Mapping[str, Any]) -> str:
    """The plan's status and reason, every violation, the costs (the returned route's and the
    optimiser's best before the repair, labelled apart), the metrics and the waypoint table."""
    status = str(plan.get("status", "unknown"))
    parts = [f'<p class="status {html.escape(status)}"><b>{html.escape(status)}</b>: '
             f"{html.escape(str(plan.get('status_reason', '')))}</p>"]  # fmt: skip
    violations = plan.get("violations", [])
    if violations:
        parts.append(f"<h2>Violations ({len(violations)})</h2>")
        parts.append(_table(("kind", "segment", "value", "limit", "unit", "detail"), [
            [v.get(k) for k in ("kind", "segment", "value", "limit", "unit", "detail")]
            for v in violations
        ]))  # fmt: skip
    metrics = dict(plan.get("metrics", {}))
    history = plan.get("history", {})
    rows = [("cost F of the returned route (after the repair)", metrics.pop("cost", None)),
            ("optimiser best F (searched route, before the repair)", history.get("best_f"))]
    rows += [(k, v) for k, v in metrics.items() if isinstance(v, int | float)]
    parts.append(_table(("quantity", "value"), rows))  # fmt: skip
    waypoints = plan.get("waypoints", [])
    if waypoints:
        keys = [k for k in ("x_km", "y_km", "lat", "lon", "alt_m", "ground_m", "agl_m")
                if k in waypoints[0]]  # fmt: skip
        names = {"alt_m": "AMSL (m)", "ground_m": "ground (m)", "agl_m": "AGL (m)"}
        parts.append(f"<h2>Waypoints ({len(waypoints)})</h2>")
        parts.append(_table(["#", *(names.get(k, k) for k in keys)],
                            [[i, *(w.get(k) for k in keys)] for i, w in enumerate(waypoints)]))
    return "\n".join(parts)


def write_report(
    path: str | os.PathLike[str],
    *,
    ds: xr.Dataset,
    prob_map: ProbabilityMap | None,
    corridor: Corridor | None,
    cylinders: Cylinders | None,
    plan: Mapping[str, Any],
    histories: Mapping[str, Sequence[float]],
) -> Path:
    """Write ``report.html``: the 3D scene, the 2D map, the probability map (if any) and the
    convergence curves, with plotly.js (:func:`plotly_bundle`) inlined; atomically."""
    route = route_array(plan)
    figures = [scene_figure(ds, cylinders, corridor, route), map_figure(ds, plan)]
    if prob_map is not None:
        figures.append(probability_figure(prob_map, corridor))
    figures.append(convergence_figure(histories))
    title = f"vastpath report: {plan.get('method', 'plan')}"
    body = "\n".join(figure_html(f, f"figure-{i}") for i, f in enumerate(figures))
    page = f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{html.escape(title)}</title>
<script type="text/javascript">{plotly_bundle()[1]}</script>
<style>body {{ font-family: sans-serif; margin: 1em 2em; }}
table {{ border-collapse: collapse; margin: 0.5em 0 1em; }}
td, th {{ border: 1px solid #ccc; padding: 2px 8px; text-align: right; }}
.safe {{ background: #d9f2d9; }} .unsafe, .infeasible {{ background: #f8d0d0; }}
.status {{ padding: 0.5em 1em; font-size: 1.2em; }}</style>
</head>
<body>
<h1>{html.escape(title)}</h1>
{plan_summary_html(plan)}
{body}
</body>
</html>
"""
    return write_text(path, page)
