"""Turns and altitudes along a 2D path, by hand: the corner cut within its reach, the pitch
cones raised over a peak and lowered to what the ends reach."""

import numpy as np
from tests.helpers.layer2_scenes import limits

from vastpath.finder.profile import limit_pitch, rounded_path
from vastpath.layer2.geometry import pitch_angles, yaw_angles

SLOPE = np.tan(np.radians(30.0)) * 1e3 * 0.999  # m per km: the pitch limit, as raised


def test_a_right_angle_is_cut_within_the_reach_of_its_corner():
    path = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    cut = rounded_path(path, np.radians(60.0), 0.5)
    # split 4 cuts (2 km) from the corner, then round_turns cuts a quarter of 2 km
    expected = [[0, 0], [8, 0], [9.5, 0], [10, 0.5], [10, 2], [10, 10]]
    np.testing.assert_allclose(cut, expected, atol=1e-12)
    flat = np.column_stack([cut, np.zeros(len(cut))])
    np.testing.assert_allclose(yaw_angles(flat[None])[0], np.radians([0, 45, 45, 0]), atol=1e-9)


def test_a_path_within_the_yaw_limit_is_left_alone():
    path = np.array([[0.0, 0.0], [10.0, 0.0], [15.0, 5.0]])  # a 45 deg turn
    np.testing.assert_array_equal(rounded_path(path, np.radians(60.0), 0.5), path)


def test_a_peak_raises_its_neighbours_to_the_pitch_cone():
    x = np.arange(7.0)
    z = np.array([500.0, 500, 500, 1500, 500, 500, 500])
    route = np.column_stack([x, np.zeros(7), z])
    out = limit_pitch(route, limits())
    expected = [500, 500, 1500 - SLOPE, 1500, 1500 - SLOPE, 500, 500]
    np.testing.assert_allclose(out[:, 2], expected)
    assert np.abs(pitch_angles(out[None])[0]).max() <= np.radians(30.0)


def test_an_inner_waypoint_out_of_reach_of_the_ends_comes_down():
    route = np.array([[0.0, 0.0, 500.0], [1.0, 0.0, 2000.0], [2.0, 0.0, 500.0]])
    out = limit_pitch(route, limits())
    np.testing.assert_allclose(out[:, 2], [500.0, 500.0 + SLOPE, 500.0])
