"""The HTML report: figure contents, a light self-contained page (the gl3d plotly.js bundle,
trace types it holds), and a real load in headless Chromium with the network off."""

from __future__ import annotations

import base64
import http.server
import io
import json
import re
import threading

import numpy as np
import plotly.graph_objects as go
import pytest
from PIL import Image
from plotly.offline import get_plotlyjs_version
from tests.helpers import browser

from vastpath.viz.report import (
    BUNDLE_TRACES,
    CYLINDER_SIDES,
    CYLINDER_STRUTS,
    P_LEVELS,
    convergence_figure,
    cylinder_lines,
    cylinder_wireframe,
    get_colorscale,
    map_figure,
    p_level,
    plotly_bundle,
    probability_figure,
    scene_figure,
    typed,
    write_report,
)

OFFLINE = (
    "--proxy-server=http://127.0.0.1:9",  # nothing listens there: every fetch fails
    "--proxy-bypass-list=<-loopback>",
    "--host-resolver-rules=MAP * ~NOTFOUND",  # and no host name resolves
)
"""Chromium flags that take the network away from the page."""


def values(spec) -> np.ndarray:
    """A plotly.js typed-array spec (or a plain list) as an ndarray."""
    if not isinstance(spec, dict):
        return np.asarray(spec)
    a = np.frombuffer(base64.b64decode(spec["bdata"]), dtype=np.dtype(spec["dtype"]))
    return a.reshape([int(n) for n in spec["shape"].split(",")]) if "shape" in spec else a


def test_typed_arrays_round_trip():
    a = np.array([[1.5, np.nan], [3.0, -4.25]])
    for dtype in ("float64", "float32"):
        np.testing.assert_array_equal(values(typed(a, dtype)), a.astype(dtype))
    assert typed(a)["shape"] == "2, 2" and "shape" not in typed(a[0])


@pytest.fixture(scope="module")
def report(salish_result, tmp_path_factory):
    r = salish_result
    plan = r.to_json_dict()
    path = tmp_path_factory.mktemp("report") / "report.html"
    write_report(path, ds=r.dataset, prob_map=r.prob_map, corridor=r.corridor,
                 cylinders=r.cylinders, plan=plan,
                 histories={"two-layer": plan["history"]["best_cost"]})  # fmt: skip
    return path


def test_scene_holds_terrain_obstacles_corridor_and_the_route(salish_result):
    r = salish_result
    fig = scene_figure(r.dataset, r.cylinders, r.corridor, r.route)
    assert [t["name"] for t in fig["data"]] == ["terrain", "obstacles", "corridor", "route"]
    route = fig["data"][-1]
    np.testing.assert_array_equal(np.c_[values(route["x"]), values(route["y"]),
                                        values(route["z"])], r.route)  # fmt: skip
    assert max(values(fig["data"][0]["z"]).shape) <= 120  # downsampled surface
    assert {t["type"] for t in fig["data"]} <= BUNDLE_TRACES


def test_the_figures_are_valid_plotly_figures(salish_result):
    r = salish_result
    figures = [scene_figure(r.dataset, r.cylinders, r.corridor, r.route),
               probability_figure(r.prob_map, r.corridor),
               convergence_figure({"a": [3.0, 2.0], "b": [4.0, 1.0]})]  # fmt: skip
    for fig in figures:
        go.Figure(fig)  # plotly's validators: raises on an unknown property or a bad value
    with pytest.raises(ValueError):
        go.Figure({"data": [{"type": "scatter", "x": [1.0], "colour": "red"}]})


def test_cylinders_are_one_wireframe_trace_of_rings_and_struts(salish_result):
    cyl = salish_result.cylinders
    ceiling = 5000.0
    pts = cylinder_wireframe(cyl, ceiling)
    per = CYLINDER_SIDES + 2 + 3 * CYLINDER_STRUTS
    assert pts.shape == (len(cyl), per, 3)
    ring = pts[:, : CYLINDER_SIDES + 1]
    radius = np.hypot(ring[..., 0] - cyl.xy_km[:, :1], ring[..., 1] - cyl.xy_km[:, 1:])
    np.testing.assert_allclose(radius, np.repeat(cyl.radius_km[:, None], CYLINDER_SIDES + 1, 1))
    np.testing.assert_allclose(ring[:, 0], ring[:, -1], atol=1e-9)  # closed
    top = np.minimum(cyl.top_m, ceiling)
    np.testing.assert_allclose(ring[..., 2], np.repeat(top[:, None], CYLINDER_SIDES + 1, 1))
    struts = pts[:, CYLINDER_SIDES + 2 :].reshape(len(cyl), CYLINDER_STRUTS, 3, 3)
    np.testing.assert_allclose(struts[:, :, 0, 2], 0.0)  # from the ground ...
    np.testing.assert_allclose(struts[:, :, 1, 2], np.repeat(top[:, None], CYLINDER_STRUTS, 1))
    np.testing.assert_allclose(struts[:, :, 0, :2], struts[:, :, 1, :2])  # ... straight up
    assert np.isnan(pts[:, CYLINDER_SIDES + 1]).all() and np.isnan(struts[:, :, 2]).all()
    assert cylinder_wireframe(cyl.select(np.zeros(len(cyl), dtype=bool)), ceiling).shape == (
        0, per, 3)  # fmt: skip
    trace = cylinder_lines(cyl, ceiling)
    x = values(trace["x"])
    assert trace["type"] == "scatter3d" and len(x) == len(cyl) * per
    assert np.isnan(x).sum() == len(cyl) * (1 + CYLINDER_STRUTS)


def _polygons(trace) -> list[np.ndarray]:
    """The NaN-separated polygons ``(k, 2)`` of a 2D line trace."""
    xy = np.c_[values(trace["x"]), values(trace["y"])]
    pieces = np.split(xy, np.flatnonzero(np.isnan(xy[:, 0])))
    return [p[~np.isnan(p[:, 0])] for p in pieces if (~np.isnan(p[:, 0])).any()]


def _subregion_of(pm, poly: np.ndarray) -> int:
    """The one sub-region whose outline ``poly`` is (radii and the first corner's angle)."""
    r = np.hypot(poly[:, 0], poly[:, 1])
    phi0 = np.arctan2(poly[0, 1], poly[0, 0]) % (2 * np.pi)
    b = pm.bounds
    d_phi = np.abs((b[:, 2] - phi0 + np.pi) % (2 * np.pi) - np.pi)
    hits = np.flatnonzero(
        np.isclose(b[:, 0], r.min()) & np.isclose(b[:, 1], r.max()) & (d_phi < 1e-6)
    )
    assert len(hits) == 1
    return int(hits[0])


def test_probability_map_fills_every_subregion_once_in_its_colour_level(salish_result):
    pm, corridor = salish_result.prob_map, salish_result.corridor
    fig = probability_figure(pm, corridor)
    fills = [t for t in fig["data"] if t.get("fill") == "toself"]
    assert 1 <= len(fills) <= P_LEVELS  # one trace per colour level, not one per sub-region
    assert len({t["fillcolor"] for t in fills}) == len(fills)
    seen = np.zeros(pm.n_subregions, dtype=int)
    for trace in fills:
        low, high = (float(v) for v in trace["name"].removeprefix("P ").split("-"))
        for poly in _polygons(trace):
            i = _subregion_of(pm, poly)
            seen[i] += 1
            assert low <= pm.P[i] <= high  # in the level the trace is filled with
    assert np.all(seen == 1)
    hover = next(t for t in fig["data"] if t["name"] == "sub-regions")
    np.testing.assert_allclose(np.c_[values(hover["x"]), values(hover["y"])], pm.centroid_km)
    np.testing.assert_allclose(values(hover["marker"]["color"]), pm.P)
    edge = next(t for t in fig["data"] if t["name"] == "corridor")
    assert sorted(_subregion_of(pm, p) for p in _polygons(edge)) == sorted(corridor.subregions)
    assert {t["type"] for t in fig["data"]} <= BUNDLE_TRACES


def test_colour_levels_split_the_unit_interval():
    np.testing.assert_array_equal(p_level(np.array([0.0, 0.05, 0.1, 0.55, 0.999, 1.0])),
                                  [0, 0, 1, 5, P_LEVELS - 1, P_LEVELS - 1])  # fmt: skip


@pytest.mark.parametrize("name", ["Earth", "Viridis", "Twilight", "RdBu", "Plasma", "Tropic"])
def test_named_colour_scales_are_plotlys(name):
    import plotly.colors

    assert get_colorscale(name) == plotly.colors.get_colorscale(name)


def test_an_unknown_colour_scale_is_an_error():
    with pytest.raises(ValueError, match="no plotly colour scale"):
        get_colorscale("NoSuchScale")


def page_data(text: str) -> list[list[dict]]:
    """The trace lists passed to ``Plotly.newPlot`` in a page."""
    decoder = json.JSONDecoder()
    calls = re.finditer(r'Plotly\.newPlot\(\s*"[^"]+",\s*', text)
    return [decoder.raw_decode(text, call.end())[0] for call in calls]


def test_report_is_self_contained_and_light(report):
    text = report.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", text)  # nothing fetched: plotly.js is inlined
    assert f"plotly.js (gl3d - minified) v{get_plotlyjs_version()}" in text
    assert text.count('class="plotly-graph-div"') == 4  # scene, map, probability, convergence
    assert len(text.encode()) < 3_000_000  # was 6.7 MB with the full bundle and a mesh
    types = {trace["type"] for data in page_data(text) for trace in data}
    assert types and types <= BUNDLE_TRACES  # every trace can be drawn by the gl3d bundle


def test_the_bundle_is_the_vendored_gl3d_one_of_plotlys_version():
    name, source = plotly_bundle()
    assert name == "gl3d"
    assert get_plotlyjs_version() in source[:200]
    assert 1_000_000 < len(source) < 2_500_000


def screenshot_std(png: bytes) -> float:
    return float(np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float).std())


@pytest.mark.skipif(
    not browser.available(), reason="chromium not installed (apt-get install -y chromium)"
)
def test_report_renders_in_chromium_with_the_network_off(report, tmp_path, monkeypatch):
    monkeypatch.setattr(browser, "FLAGS", browser.FLAGS + OFFLINE)
    errors, png = browser.load_page(report)
    assert errors == []
    (tmp_path / "report.png").write_bytes(png)
    assert screenshot_std(png) > 20.0
    # the checks can fail: a page that throws is caught, a near-empty page is blank
    bad = tmp_path / "bad.html"
    bad.write_text("<html><body><p>x</p><script>throw new Error('boom')</script></body></html>")
    errors, png = browser.load_page(bad, settle_s=0.2)
    assert any("boom" in e for e in errors)
    assert screenshot_std(png) < 5.0


@pytest.mark.skipif(
    not browser.available(), reason="chromium not installed (apt-get install -y chromium)"
)
def test_the_offline_flags_cut_even_a_local_server_off(tmp_path, monkeypatch):
    class Script(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:
            self.send_response(200)
            self.send_header("Content-Type", "text/javascript")
            self.end_headers()
            self.wfile.write(b"window.fetched = 1;")

        def log_message(self, *args: object) -> None:
            pass

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Script)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    page = tmp_path / "fetch.html"
    page.write_text(
        f'<html><head><script src="http://127.0.0.1:{server.server_port}/s.js"></script>'
        "</head><body><script>if (!window.fetched) throw new Error('no network')</script>"
        "</body></html>"
    )
    try:
        errors, _ = browser.load_page(page, settle_s=0.2)
        assert not any("no network" in e for e in errors)  # the page does fetch when it can
        monkeypatch.setattr(browser, "FLAGS", browser.FLAGS + OFFLINE)
        errors, _ = browser.load_page(page, settle_s=0.2)
        assert any("no network" in e for e in errors)
    finally:
        server.shutdown()


def test_report_of_a_direct_plan_has_no_map(salish_result, tmp_path):
    r = salish_result
    path = write_report(tmp_path / "direct.html", ds=r.dataset, prob_map=None,
                        corridor=None, cylinders=None, plan=r.to_json_dict(),
                        histories={"a": [3.0, 2.0], "b": [4.0, 1.0]})  # fmt: skip
    text = path.read_text(encoding="utf-8")
    assert text.count('class="plotly-graph-div"') == 3  # no probability map


def test_the_report_shows_the_status_every_violation_the_costs_and_the_waypoints():
    from vastpath.viz.report import plan_summary_html

    plan = {
        "status": "unsafe",
        "status_reason": "2 violations (1 band, 1 yaw)",
        "violations": [
            {"kind": "band", "segment": 3, "value": 12.5, "limit": 0.0, "unit": "m",
             "detail": "below <the> band"},
            {"kind": "yaw", "segment": 4, "value": 75.0, "limit": 60.0, "unit": "deg",
             "detail": "turn"},
        ],
        "metrics": {"L_km": 701.0, "cost": 0.45},
        "history": {"best_f": 0.44},
        "waypoints": [{"x_km": 1.0, "y_km": 2.0, "alt_m": 900.0, "ground_m": 650.0,
                       "agl_m": 250.0}],
    }  # fmt: skip
    page = plan_summary_html(plan)
    assert '<p class="status unsafe"><b>unsafe</b>: 2 violations (1 band, 1 yaw)</p>' in page
    assert "Violations (2)" in page and "below &lt;the&gt; band" in page and "<td>yaw</td>" in page
    assert "cost F of the returned route (after the repair)</td><td>0.45" in page
    assert "optimiser best F (searched route, before the repair)</td><td>0.44" in page
    assert "<th>AGL (m)</th>" in page and "<td>250</td>" in page
    safe = plan_summary_html({"status": "safe", "status_reason": "ok", "violations": []})
    assert 'class="status safe"' in safe and "Violations" not in safe


def test_the_map_holds_the_route_zones_fence_and_the_cells_outside_the_data():
    import xarray as xr

    x = y = np.arange(-9.5, 10.0, 1.0)  # 20 x 20 cells of 1 km
    no_data = np.zeros((20, 20), dtype=bool)
    no_data[:3, :5] = True  # 15 cells in the south-west corner
    ds = xr.Dataset({"elevation": (("y", "x"), np.zeros((20, 20))),
                     "no_data": (("y", "x"), no_data)}, coords={"x": x, "y": y})  # fmt: skip
    square = [[1.0, 1.0], [3.0, 1.0], [3.0, 3.0], [1.0, 3.0]]
    plan = {"waypoints": [{"x_km": -8.0, "y_km": 5.0, "alt_m": 300.0},
                          {"x_km": -2.0, "y_km": 4.0, "alt_m": 350.0},
                          {"x_km": 0.0, "y_km": 0.0, "alt_m": 200.0}],
            "zones": [{"name": "tower", "kind": "cylinder", "center_km": [-5.0, -2.0],
                       "radius_m": 1500.0, "ceiling_m": 400.0},
                      {"name": "range", "kind": "polygon", "vertices_km": square}],
            "geofence_km": [[-9.0, -9.0], [9.0, -9.0], [9.0, 9.0], [-9.0, 9.0]]}  # fmt: skip
    fig = map_figure(ds, plan)
    go.Figure(fig)
    traces = {t["name"]: t for t in fig["data"]}
    assert list(traces) == ["outside the data", "zones", "zone names", "geofence", "route"]
    gone = traces["outside the data"]
    cells = set(zip(values(gone["x"]).tolist(), values(gone["y"]).tolist(), strict=True))
    assert cells == {(float(a), float(b)) for a in x[:5] for b in y[:3]}
    zx, zy = values(traces["zones"]["x"]), values(traces["zones"]["y"])
    breaks = np.flatnonzero(np.isnan(zx))
    circle = np.c_[zx[: breaks[0]], zy[: breaks[0]]]
    assert np.allclose(np.hypot(circle[:, 0] + 5.0, circle[:, 1] + 2.0), 1.5)  # 1500 m
    assert np.array_equal(circle[0], circle[-1])  # closed
    poly = np.c_[zx[breaks[0] + 1 : breaks[1]], zy[breaks[0] + 1 : breaks[1]]]
    assert poly.tolist() == [*square, square[0]]
    assert traces["zone names"]["hovertext"] == ["tower: ground to 400 m AMSL",
                                                 "range: ground to no top AMSL"]  # fmt: skip
    assert len(values(traces["geofence"]["x"])) == 6  # 4 corners, closed, a gap
    np.testing.assert_array_equal(values(traces["route"]["x"]), [-8.0, -2.0, 0.0])
    assert {t["type"] for t in fig["data"]} <= BUNDLE_TRACES
