"""The HTML report: figure contents, self-containment, and a real load in headless Chromium."""

from __future__ import annotations

import io
import re

import numpy as np
import pytest
from PIL import Image
from tests.realworld import browser

from vastpath.viz.report import (
    CYLINDER_SIDES,
    cylinder_mesh,
    probability_figure,
    scene_figure,
    write_report,
)


@pytest.fixture(scope="module")
def report(salish_result, tmp_path_factory):
    r = salish_result
    plan = r.to_json_dict()
    path = tmp_path_factory.mktemp("report") / "report.html"
    write_report(path, env=r.environment, prob_map=r.prob_map, corridor=r.corridor,
                 cylinders=r.cylinders, plan=plan,
                 histories={"two-layer": plan["history"]["best_cost"]})  # fmt: skip
    return path


def test_scene_holds_terrain_obstacles_corridor_and_the_route(salish_result):
    r = salish_result
    fig = scene_figure(r.environment, r.cylinders, r.corridor, r.route)
    assert [t.name for t in fig.data] == ["terrain", "obstacles", "corridor", "route"]
    route = fig.data[-1]
    np.testing.assert_array_equal(np.c_[route.x, route.y, route.z], r.route)
    assert max(np.shape(fig.data[0].z)) <= 120  # downsampled surface


def test_cylinder_mesh_is_a_closed_wall_per_cylinder(salish_result):
    cyl = salish_result.cylinders
    mesh = cylinder_mesh(cyl, ceiling_m=5000.0)
    assert len(mesh.x) == 2 * CYLINDER_SIDES * len(cyl)
    assert len(mesh.i) == 2 * CYLINDER_SIDES * len(cyl)
    assert max(max(mesh.i), max(mesh.j), max(mesh.k)) < len(mesh.x)
    radius = np.hypot(np.asarray(mesh.x).reshape(len(cyl), -1) - cyl.xy_km[:, :1],
                      np.asarray(mesh.y).reshape(len(cyl), -1) - cyl.xy_km[:, 1:])  # fmt: skip
    np.testing.assert_allclose(radius, np.repeat(cyl.radius_km[:, None], 2 * CYLINDER_SIDES, 1))


def test_probability_map_has_one_sector_per_subregion(salish_result):
    pm = salish_result.prob_map
    bars = probability_figure(pm, salish_result.corridor).data[0]
    base = np.asarray(bars.base, dtype=float)  # plotly keeps ``base`` as an object array
    np.testing.assert_allclose(base, pm.edges_km[pm.ring_of])
    np.testing.assert_allclose(base + bars.r, pm.edges_km[pm.ring_of + 1])
    np.testing.assert_allclose(bars.marker.color, pm.P)
    assert sum(w == 3 for w in bars.marker.line.width) == len(salish_result.corridor)


def test_report_is_self_contained(report):
    text = report.read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", text)  # nothing fetched: plotly.js is inlined
    assert "plotly.js v" in text or "plotly.js" in text
    assert text.count('class="plotly-graph-div"') == 3


def screenshot_std(png: bytes) -> float:
    return float(np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float).std())


@pytest.mark.skipif(
    not browser.available(), reason="chromium not installed (apt-get install -y chromium)"
)
def test_report_loads_in_chromium_without_console_errors_and_is_not_blank(report, tmp_path):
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


def test_report_of_a_direct_plan_has_no_map(salish_result, tmp_path):
    r = salish_result
    path = write_report(tmp_path / "direct.html", env=r.environment, prob_map=None,
                        corridor=None, cylinders=None, plan=r.to_json_dict(),
                        histories={"a": [3.0, 2.0], "b": [4.0, 1.0]})  # fmt: skip
    text = path.read_text(encoding="utf-8")
    assert text.count('class="plotly-graph-div"') == 2
