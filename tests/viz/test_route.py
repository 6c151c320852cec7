"""Figs. 14a, 14b and 16: their titles at the top of the axes are where matplotlib's automatic
placement puts them (the same PNG bytes); Fig. 14b drawn from its terrain window alone."""

import numpy as np
import pytest
from tests.helpers.figure_scenes import coarse_paper_scene

from vastpath.viz import route as route_viz


@pytest.fixture(scope="module")
def scene():
    """The coarse paper scene and its straight route at 6 km, as the two-layer route."""
    ds, cyl, route = coarse_paper_scene(6)
    return ds, cyl, {"two-layer": route}


def figures(scene, folder):
    ds, cyl, routes = scene
    folder.mkdir()
    history = np.geomspace(3e5, 120.0, 40)
    return [
        route_viz.plot_route_2d(ds, routes, cyl, folder / "14a.png"),
        route_viz.plot_route_3d(ds, routes, cyl, folder / "14b.png"),
        route_viz.plot_convergence({"two-layer": (np.arange(1, 41), history)}, folder / "16.png"),
    ]


def test_titles_at_the_top_are_where_the_automatic_placement_puts_them(scene, tmp_path,
                                                                        monkeypatch):  # fmt: skip
    fixed = figures(scene, tmp_path / "fixed")
    monkeypatch.delitem(route_viz.TITLE, "y")  # matplotlib places the titles
    automatic = figures(scene, tmp_path / "automatic")
    for a, b in zip(fixed, automatic, strict=True):
        assert a.read_bytes() == b.read_bytes(), a.name


def test_fig14b_drawn_from_its_terrain_window_is_the_same_figure(scene, tmp_path):
    ds, cyl, routes = scene
    window = route_viz.terrain_window(ds, routes)
    xy = routes["two-layer"][:, :2]
    for axis, k in (("x", 0), ("y", 1)):
        inside = (ds[axis] >= xy[:, k].min() - 40.0) & (ds[axis] <= xy[:, k].max() + 40.0)
        np.testing.assert_array_equal(window[axis], ds[axis][inside])
    assert route_viz.terrain_window(window, routes).equals(window)
    whole = route_viz.plot_route_3d(ds, routes, cyl, tmp_path / "whole.png")
    part = route_viz.plot_route_3d(window, routes, cyl, tmp_path / "window.png")
    assert whole.read_bytes() == part.read_bytes()
