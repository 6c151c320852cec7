"""The exact checks of a route: every violation is found between the waypoints, not only at them."""

import math

import numpy as np
from tests.helpers.layer2_scenes import cylinders, limits

from vastpath.env.obstacles import point_clearance_km
from vastpath.layer2.constraints import check_route


def kinds(records):
    return sorted(r.kind for r in records)


def test_segment_through_a_cylinder_between_two_safe_waypoints_is_caught():
    cyl = cylinders((5.0, 0.0, 1.0, np.inf))
    route = np.array([[0, 0, 500], [10, 0, 500]], dtype=float)
    assert np.all(point_clearance_km(route, cyl) > 0.8)  # both waypoints are far from it
    records = check_route(route, limits(cyl=cyl))
    assert kinds(records) == ["penetration"]
    assert (records[0].value, records[0].unit, records[0].segment) == (1000.0, "m", 0)  # 1 km deep
    assert "obstacle 0" in str(records[0])


def test_passing_within_the_safety_distance_is_a_clearance_record():
    route = np.array([[0, 0, 500], [10, 0, 500]], dtype=float)
    records = check_route(route, limits(cyl=cylinders((5.0, 1.5, 1.0, np.inf))))
    assert kinds(records) == ["clearance"]
    assert math.isclose(records[0].value, 0.5)


def test_a_terrain_cylinder_flown_over_is_no_violation():
    def plateau(x, y):
        return np.full(np.broadcast(np.asarray(x), np.asarray(y)).shape, 5000.0)

    route = np.array([[0, 0, 6500], [10, 0, 6500]], dtype=float)
    cyl = cylinders((5.0, 0.0, 1.0, 6000.0))
    assert check_route(route, limits(terrain=plateau, cyl=cyl)) == []
    low = route - [0, 0, 1000]
    assert kinds(check_route(low, limits(terrain=plateau, cyl=cyl))) == ["penetration"]


def test_ridge_between_two_waypoints_is_a_band_violation():
    def ridge(x, y):
        return 2000.0 * np.exp(-(((np.asarray(x) - 5.0) / 0.5) ** 2)) + 0 * np.asarray(y)

    route = np.array([[0, 0, 500], [10, 0, 500], [20, 0, 500]], dtype=float)
    records = check_route(route, limits(terrain=ridge, step_km=0.25))
    assert kinds(records) == ["band"]
    (rec,) = records
    assert rec.segment == 0
    assert math.isclose(rec.value, 2000 + 200 - 500)  # sampled exactly at the crest
    assert "below" in rec.detail


def test_pitch_and_yaw_limits_are_reported_in_degrees():
    route = np.array([[0, 0, 500], [1, 0, 1500], [1, 1, 1500]], dtype=float)
    records = check_route(route, limits())
    assert kinds(records) == ["pitch", "yaw"]
    pitch = next(r for r in records if r.kind == "pitch")
    yaw = next(r for r in records if r.kind == "yaw")
    assert math.isclose(pitch.value, 45.0) and math.isclose(pitch.limit, 30.0)
    assert math.isclose(yaw.value, 90.0) and yaw.segment == 1


def test_a_clean_route_has_no_record():
    route = np.array([[0, 0, 500], [5, 1, 600], [10, 0, 500]], dtype=float)
    assert check_route(route, limits(cyl=cylinders((5.0, 5.0, 1.0, np.inf)))) == []
