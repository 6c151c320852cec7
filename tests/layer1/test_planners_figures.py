"""Heading-sequence figures: the drawn course follows the straight legs; the PNGs are written.
Route figures of the planners' output: cylinders drawn as one collection, plain log labels,
the terrain's pixels those of colouring every cell."""

import io

import numpy as np
import pytest
from tests.helpers.figure_scenes import coarse_paper_scene

from vastpath.layer1.objective import course_points
from vastpath.layer1.planners import plan_headings
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.scenario import HeadingSettings
from vastpath.viz import route as route_viz
from vastpath.viz.headings import course_polar, plot_heading_panels, plot_heading_sequence

PNG = b"\x89PNG\r\n\x1a\n"


def test_drawn_course_lies_on_the_straight_legs():
    m = ProbabilityMap.random(1)
    seq = plan_headings(m, HeadingSettings(method="exact")).sequence
    line = course_polar(m, seq)
    xy = line[:, 1:2] * np.stack([np.cos(line[:, 0]), np.sin(line[:, 0])], axis=1)
    pts = course_points(m.start_km, m.centroid_km, seq[None])[0]
    a, b = pts[:-1], pts[1:]
    t = np.clip(np.einsum("nkd,kd->nk", xy[:, None] - a, b - a) / np.sum((b - a) ** 2, 1), 0, 1)
    dist = np.linalg.norm(xy[:, None] - (a + t[..., None] * (b - a)), axis=2).min(axis=1)
    assert dist.max() < 1e-9
    np.testing.assert_allclose(xy[0], m.start_km)
    np.testing.assert_allclose(xy[-1], [0, 0], atol=1e-9)
    assert np.all(np.abs(np.diff(line[:-1, 0])) < np.pi)  # unwrapped: no jump round the circle


def test_heading_figures_are_written(tmp_path):
    m = ProbabilityMap.random(2)
    seqs = {
        k: plan_headings(m, HeadingSettings(method=k, iterations=5), 0).sequence
        for k in ("iaco", "dstar", "exact")
    }
    one = plot_heading_sequence(m, seqs["iaco"], tmp_path / "b.png")
    panels = plot_heading_panels(m, seqs, tmp_path / "p.png", "three methods")
    assert one.read_bytes()[:8] == PNG and panels.read_bytes()[:8] == PNG


@pytest.fixture(scope="module")
def coarse_scene():
    """The coarse paper scene with a straight route of 8 waypoints at 6 km."""
    return coarse_paper_scene(8)


def _captured(monkeypatch) -> list:
    """The figures the route module saves (``save_figure`` still writes them)."""
    figures = []
    save = route_viz.save_figure

    def keep(fig, path, *args, **kwargs):
        figures.append(fig)
        return save(fig, path, *args, **kwargs)

    monkeypatch.setattr(route_viz, "save_figure", keep)
    return figures


def test_cylinder_rings_are_closed_circles_at_their_capped_tops(coarse_scene):
    _, cyl, _ = coarse_scene
    rings = route_viz.cylinder_rings(cyl, 5000.0, sides=12)
    assert rings.shape == (len(cyl), 13, 3)
    r = np.hypot(rings[..., 0] - cyl.xy_km[:, :1], rings[..., 1] - cyl.xy_km[:, 1:])
    np.testing.assert_allclose(r, np.repeat(cyl.radius_km[:, None], 13, axis=1))
    np.testing.assert_allclose(rings[:, 0, :2], rings[:, -1, :2], atol=1e-9)
    np.testing.assert_allclose(rings[..., 2], np.minimum(cyl.top_m, 5000.0)[:, None] + 0 * r)


def test_route_3d_draws_the_cylinders_as_one_collection(coarse_scene, tmp_path, monkeypatch):
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    env, cyl, route = coarse_scene
    figures = _captured(monkeypatch)
    path = route_viz.plot_route_3d(env, {"two-layer": route}, cyl, tmp_path / "b.png")
    assert path.read_bytes()[:8] == PNG
    (ax,) = figures[0].axes
    rings = [c for c in ax.collections if isinstance(c, Line3DCollection)]
    assert len(rings) == 1
    near = cyl.near_box(route[:, :2].min(0), route[:, :2].max(0), margin_km=10.0)
    assert len(near) > 0 and len(rings[0].get_segments()) == len(near)
    assert len(ax.lines) == 1  # the route only, no line per cylinder


def test_route_figures_draw_a_scene_without_cylinders(coarse_scene, tmp_path):
    env, cyl, route = coarse_scene
    none = cyl.select(np.zeros(len(cyl), dtype=bool))
    for plot, name in ((route_viz.plot_route_3d, "3d.png"), (route_viz.plot_route_2d, "2d.png")):
        assert plot(env, {"two-layer": route}, none, tmp_path / name).read_bytes()[:8] == PNG


def test_route_2d_draws_the_cylinders_as_one_collection(coarse_scene, tmp_path, monkeypatch):
    from matplotlib.collections import EllipseCollection

    env, cyl, route = coarse_scene
    figures = _captured(monkeypatch)
    route_viz.plot_route_2d(env, {"two-layer": route}, cyl, tmp_path / "a.png")
    ax = figures[0].axes[0]
    (circles,) = [c for c in ax.collections if isinstance(c, EllipseCollection)]
    np.testing.assert_allclose(circles.get_offsets(), cyl.xy_km)
    assert not ax.patches  # no patch per cylinder


@pytest.mark.parametrize(
    ("value", "label"),
    [(0.01, "0.01"), (0.5, "0.5"), (20, "20"), (1000, "1000"), (1e4, "10k"), (2e5, "200k"),
     (1e6, "1M"), (3e7, "30M"), (1e9, "1G"), (1e15, "1e+15")],
)  # fmt: skip
def test_plain_numbers(value, label):
    assert route_viz.plain_number(value) == label


@pytest.mark.parametrize(("low", "high"), [(120.0, 3.3e5), (50.0, 80.0)])
def test_convergence_labels_are_plain_text(low, high, tmp_path, monkeypatch):
    figures = _captured(monkeypatch)
    x = np.arange(1, 40)
    route_viz.plot_convergence({"two-layer": (x, np.geomspace(high, low, len(x)))},
                               tmp_path / "c.png")  # fmt: skip
    ax = figures[0].axes[0]
    figures[0].savefig(io.BytesIO(), format="png")  # lays the ticks out
    labels = [t.get_text() for t in ax.get_yticklabels(minor=False)]
    labels += [t.get_text() for t in ax.get_yticklabels(minor=True)]
    labels = [t for t in labels if t]
    assert labels and not any("$" in t for t in labels)  # no mathtext
    assert ax.get_yscale() == "log"
    if high / low > 100:
        assert "100k" in labels and "1000" in labels
    else:  # under a decade: the minor ticks are labelled, or the axis would have no number
        assert len(labels) >= 2


def _pixels(path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as image:
        return np.asarray(image.convert("RGBA"))


def test_route_2d_terrain_has_the_pixels_of_colouring_every_cell_first(
    coarse_scene, tmp_path, monkeypatch
):
    """The terrain is resampled to the output's pixels before its colour map: the same
    pixels as the colour map on every cell, then resampled (a grid finer than the axes, with
    no-data cells, as a DEM has)."""
    import matplotlib.axes
    import xarray as xr

    _, cyl, route = coarse_scene
    rng = np.random.default_rng(5)
    ny, nx = 801, 999  # more cells than the axes have pixels: downsampled
    z = rng.uniform(0.0, 3000.0, (ny, nx)).astype(np.float32)
    z[rng.random((ny, nx)) < 0.05] = np.nan
    x, y = np.linspace(-499.5, 499.5, nx), np.linspace(-400.0, 400.0, ny)
    attrs = {"resolution_km": 1.0, "start_x_km": -300.0, "start_y_km": 100.0}
    env = xr.Dataset({"elevation": (("y", "x"), z)}, coords={"x": x, "y": y}, attrs=attrs)
    none = cyl.select(np.zeros(len(cyl), dtype=bool))
    fast = route_viz.plot_route_2d(env, {"two-layer": route}, none, tmp_path / "fast.png")
    imshow = matplotlib.axes.Axes.imshow

    def colour_first(self, *args, **kwargs):
        return imshow(self, *args, **{**kwargs, "interpolation_stage": "rgba"})

    monkeypatch.setattr(matplotlib.axes.Axes, "imshow", colour_first)
    slow = route_viz.plot_route_2d(env, {"two-layer": route}, none, tmp_path / "slow.png")
    a, b = _pixels(fast), _pixels(slow)
    assert a.shape == b.shape and a.shape[1] < nx
    assert np.array_equal(a, b)
