"""A penetration is reported in metres with the zone's name: a cylinder's depth (radius minus
the distance to its axis), a polygon's length run inside, both by hand."""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.layer2_scenes import limits

from vastpath.env.obstacles import Cylinders
from vastpath.env.zones import Prisms
from vastpath.layer2.constraints import check_route

SQUARE = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]])
U_SHAPE = np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], float)


def penetrations(route, **extra):
    lim = dataclasses.replace(limits(), **extra)
    return [v for v in check_route(np.asarray(route, float), lim) if v.kind == "penetration"]


def test_a_cylinder_penetration_is_its_depth_in_metres_with_the_zones_name():
    tower = Cylinders(np.array([[5.0, 0.0]]), np.array([1.0]), np.array([np.inf]),
                      np.array(["zone"]), name=np.array(["tower"]))  # fmt: skip
    (v,) = penetrations([[0.0, 0.6, 500.0], [10.0, 0.6, 500.0]], cylinders=tower)
    assert v.unit == "m" and abs(v.value - 400.0) < 1e-9  # 1 km - 0.6 km
    assert str(v) == "penetration at segment 0: 400 m into zone 'tower'"
    unnamed = dataclasses.replace(tower, name=np.array([""]), cause=np.array(["visibility"]))
    (v,) = penetrations([[0.0, 0.0, 500.0], [10.0, 0.0, 500.0]], cylinders=unnamed)
    assert str(v) == "penetration at segment 0: 1000 m into obstacle 0 (visibility)"


def test_a_polygon_penetration_is_the_length_run_inside_in_metres():
    prisms = Prisms.from_polygons([SQUARE + 4.0], [-np.inf], [np.inf], [np.nan], ["range"])
    (v,) = penetrations([[0.0, 5.0, 500.0], [10.0, 5.0, 500.0]], prisms=prisms)
    assert v.unit == "m" and abs(v.value - 2000.0) < 1e-9
    assert str(v) == "penetration at segment 0: 2000 m along the segment inside no-fly zone 'range'"


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.floats(0.05, 2.95), st.floats(-2.0, 1.0), st.floats(2.0, 5.0))
def test_the_length_inside_matches_a_hand_count_on_a_u_shape(y, x0, x1):
    """A horizontal segment at height ``y`` through the U: inside on [0, 3] below y = 1, on
    [0, 1] and [2, 3] above; the part of [x0, x1] there, by interval arithmetic."""
    prisms = Prisms.from_polygons([U_SHAPE], [-np.inf], [np.inf], [np.nan], ["u"])
    runs = [(0.0, 3.0)] if y < 1.0 else [(0.0, 1.0), (2.0, 3.0)]
    expected = sum(max(0.0, min(x1, b) - max(x0, a)) for a, b in runs)
    got = prisms.inside_length_km([x0, y, 0.0], [x1, y, 0.0], 0)
    assert abs(got - expected) < 1e-9
    # a slab cut: only the middle half of the segment's altitude range lies in 25..75 m
    slab = Prisms.from_polygons([U_SHAPE], [25.0], [75.0], [np.nan], ["u"])
    mid0, mid1 = x0 + 0.25 * (x1 - x0), x0 + 0.75 * (x1 - x0)
    expected = sum(max(0.0, min(mid1, b) - max(mid0, a)) for a, b in runs)
    assert abs(slab.inside_length_km([x0, y, 0.0], [x1, y, 100.0], 0) - expected) < 1e-9
