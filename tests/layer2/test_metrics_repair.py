"""Table 6 metrics by hand; the altitude-envelope and corner repairs of a route."""

import math

import numpy as np
import pytest
from tests.helpers.layer2_scenes import cost_for, cylinders, limits

from vastpath.layer2.constraints import check_route
from vastpath.layer2.geometry import yaw_angles
from vastpath.layer2.metrics import mean_altitude_m, route_metrics
from vastpath.layer2.repair import (
    follow_terrain,
    prune_waypoints,
    repair_route,
    round_turns,
    steer_clear,
)


def ridge(x, y):
    return 2000.0 * np.exp(-(((np.asarray(x) - 5.0) / 1.0) ** 2)) + 0 * np.asarray(y)


def test_route_metrics_of_a_hand_route():
    route = np.array([[0, 0, 1000], [3, 0, 1000], [3, 4, 2000]], dtype=float)
    m = route_metrics(route, cylinders((6.0, 0.0, 1.0, np.inf)))
    seg2 = math.sqrt(16 + 1)
    assert m["L_km"] == pytest.approx(3 + seg2)
    assert m["H_m"] == pytest.approx((3 * 1000 + seg2 * 1500) / (3 + seg2))
    assert m["T"] == pytest.approx(math.pi / 2)
    assert m["Df_km"] == pytest.approx(2.0)  # waypoint (3, 0) is 3 km from the axis, radius 1


def test_df_is_none_when_no_cylinder_is_below_the_route():
    route = np.array([[0, 0, 7000], [10, 0, 7000]], dtype=float)
    assert route_metrics(route, cylinders((5.0, 0.0, 1.0, 6000.0)))["Df_km"] is None


def test_mean_altitude_is_vectorised():
    routes = np.array([[[0, 0, 0], [1, 0, 1000]], [[0, 0, 500], [2, 0, 500]]], dtype=float)
    assert mean_altitude_m(routes) == pytest.approx([500.0, 500.0])


def test_follow_terrain_climbs_over_a_ridge_between_two_waypoints():
    lim = limits(terrain=ridge, step_km=0.25)
    route = np.array([[0, 0, 500], [10, 0, 500], [20, 0, 500]], dtype=float)
    assert [v.kind for v in check_route(route, lim)] == ["band"]
    fixed = follow_terrain(route, lim)
    assert check_route(fixed, lim) == []
    assert len(fixed) > len(route)
    # inserted waypoints lie on the original horizontal track and only ever climb
    assert np.allclose(fixed[:, 1], 0.0) and np.all(np.diff(fixed[:, 0]) > 0)
    assert np.all(fixed[:, 2] >= 500.0)
    assert fixed[:, 2].max() <= ridge(5.0, 0.0) + 200.0 + 50.0 + 1e-9


def test_follow_terrain_leaves_a_clean_route_alone():
    lim = limits(terrain=ridge, step_km=0.25)
    route = np.array([[0, 0, 2500], [10, 0, 2500]], dtype=float)
    assert np.array_equal(follow_terrain(route, lim), route)


def test_follow_terrain_climbs_over_a_terrain_obstacle_it_would_clip():
    # a 2500 m obstacle (top below the 3000 m band top over flat ground) on a route at 1000 m
    lim = limits(cyl=cylinders((10.0, 0.0, 2.0, 2500.0)), step_km=0.25)
    route = np.array([[0, 0, 1000], [20, 0, 1000]], dtype=float)
    assert "penetration" in [v.kind for v in check_route(route, lim)]
    fixed = follow_terrain(route, lim)
    assert check_route(fixed, lim) == []
    assert np.allclose(fixed[:, 1], 0.0) and np.all(np.diff(fixed[:, 0]) > 0)


def test_follow_terrain_comes_down_into_the_band_behind_a_ridge():
    # waypoints inside the band, but the straight segment stays above the band over the valley
    def slope(x, y):  # 4000 m up to x = 2 km, down to 0 m at x = 12 km
        return np.clip(4000.0 - 400.0 * (np.asarray(x) - 2.0), 0.0, 4000.0) + 0 * np.asarray(y)

    lim = limits(terrain=slope, step_km=0.25)
    route = np.array([[0, 0, 4500], [1.5, 0, 4500], [30, 0, 2000]], dtype=float)
    assert [v.kind for v in check_route(route, lim)] == ["band"]
    fixed = follow_terrain(route, lim)
    assert check_route(fixed, lim) == []


def test_follow_terrain_cannot_lift_a_route_over_weather():
    lim = limits(cyl=cylinders((10.0, 0.0, 2.0, np.inf)), step_km=0.25)
    route = np.array([[0, 0, 1000], [20, 0, 1000]], dtype=float)
    assert np.array_equal(follow_terrain(route, lim), route)


def test_round_turns_halves_a_sharp_corner_until_it_is_within_the_limit():
    route = np.array([[0, 0, 1000], [10, 0, 1000], [0, 1, 1000]], dtype=float)  # ~174 deg
    lim = limits()
    assert [v.kind for v in check_route(route, lim)] == ["yaw"]
    rounded = round_turns(route, lim.max_yaw_rad)
    yaw = yaw_angles(rounded[None])[0]
    assert np.all(yaw <= lim.max_yaw_rad + 1e-12)
    assert check_route(rounded, lim) == []
    assert np.array_equal(rounded[[0, -1]], route[[0, -1]])
    # one chamfer of a 90 degree corner: two 45 degree turns, waypoints 2 km back on each segment
    square = np.array([[0, 0, 0], [10, 0, 0], [10, 10, 0]], dtype=float)
    once = round_turns(square, np.radians(60))
    assert np.allclose(once, [[0, 0, 0], [8, 0, 0], [10, 2, 0], [10, 10, 0]])
    assert np.allclose(yaw_angles(once[None])[0], np.radians([45, 45]))


def test_repair_cuts_a_corner_by_an_obstacle_and_then_steers_clear_of_it():
    # a right-angle corner wrapping a weather cylinder at 1 km clearance on both legs;
    # the 2 km chamfer alone would pass 0.62 km from it (closer than S = 0.8 km)
    lim = limits(cyl=cylinders((9.0, 0.0, 1.5, np.inf)))
    route = np.array([[0, -2.5, 1000], [11.5, -2.5, 1000], [11.5, 10, 1000]], dtype=float)
    assert [v.kind for v in check_route(route, lim)] == ["yaw"]
    rounded = round_turns(route, lim.max_yaw_rad)
    assert [v.kind for v in check_route(rounded, lim)] == ["clearance"]
    assert check_route(steer_clear(rounded, lim), lim) == []
    assert check_route(repair_route(route, lim), lim) == []


def test_repair_cuts_the_corner_in_open_space():
    lim = limits(cyl=cylinders((9.0, 0.0, 1.5, np.inf)))
    route = np.array([[0, -5, 1000], [14, -5, 1000], [14, 10, 1000]], dtype=float)
    fixed = repair_route(route, lim)
    assert len(fixed) == 4 and check_route(fixed, lim) == []


def test_follow_terrain_prefers_the_band_to_the_safety_distance():
    # a valley between two plateaus; beside the valley floor a 3100 m obstacle that the band
    # (3000 m over the floor) cannot overfly: the route must come down into the band and pass
    # closer than S (a scored clearance record), not stay above the band
    def valley(x, y):
        return 300.0 * np.abs(np.asarray(x) - 10.0) + 0 * np.asarray(y)

    lim = limits(terrain=valley, cyl=cylinders((10.0, 0.0, 1.0, 3100.0)), step_km=0.25)
    route = np.array([[0, -1.5, 3500], [20, -1.5, 3500]], dtype=float)
    assert "band" in [v.kind for v in check_route(route, lim)]
    fixed = follow_terrain(route, lim)
    assert {v.kind for v in check_route(fixed, lim)} == {"clearance"}


def test_prune_waypoints_drops_a_detour_in_open_space_and_keeps_the_bend_around_an_obstacle():
    # open space: the detour waypoint only adds length and turns
    detour = np.array([[0, 0, 1000], [10, 4, 1000], [20, 0, 1000]], dtype=float)
    pruned = prune_waypoints(detour, cost_for(detour))
    assert np.array_equal(pruned, detour[[0, 2]])
    # a weather cylinder on the straight line: the bend around it must stay
    cyl = cylinders((10.0, 0.0, 2.0, np.inf))
    bend = np.array([[0, 0, 1000], [10, 4, 1000], [20, 0, 1000]], dtype=float)
    kept = prune_waypoints(bend, cost_for(bend, cyl=cyl))
    assert np.array_equal(kept, bend)
    assert "penetration" in [v.kind for v in check_route(bend[[0, 2]], limits(cyl=cyl))]


def test_prune_waypoints_removes_the_waypoint_that_lowers_f_most_first():
    route = np.array([[0, 0, 1000], [5, 0.2, 1000], [10, 3, 1000], [20, 0, 1000]], dtype=float)
    cost = cost_for(route)
    f = cost.terms(route[None])["F"][0]
    pruned = prune_waypoints(route, cost)
    assert cost.terms(pruned[None])["F"][0] < f
    assert np.array_equal(pruned, route[[0, 3]])


def test_repair_with_a_cost_returns_the_pruned_route_when_it_is_as_safe_and_cheaper():
    detour = np.array([[0, 0, 1000], [10, 4, 1000], [20, 0, 1000]], dtype=float)
    assert np.array_equal(repair_route(detour, limits(), cost_for(detour)), detour[[0, 2]])
    assert np.array_equal(repair_route(detour, limits()), detour)  # without a cost: no pruning


def test_steer_clear_bends_a_close_pass_out_to_the_safety_distance():
    # a weather cylinder (radius 1 km) whose surface the segment passes 0.5 km from (S = 0.8)
    lim = limits(cyl=cylinders((10.0, 1.5, 1.0, np.inf)))
    route = np.array([[0, 0, 1000], [20, 0, 1000]], dtype=float)
    assert [v.kind for v in check_route(route, lim)] == ["clearance"]
    bent = steer_clear(route, lim)
    assert check_route(bent, lim) == []
    waypoint = bent[1]  # pushed straight away from the axis: below it, at radius + S (+2 %)
    assert waypoint[0] == pytest.approx(10.0) and waypoint[1] == pytest.approx(1.5 - 1.8 * 1.02)
    assert np.all(bent[:, 2] == 1000.0)
    # a segment straight through the axis steps aside too
    through = steer_clear(np.array([[0, 1.5, 1000], [20, 1.5, 1000]], dtype=float), lim)
    assert check_route(through, lim) == [] and len(through) > 2


# an L-shaped fence: the straight line from (-20, 10) to (0, 0) cuts its inner corner (-10, 4)
L_FENCE = [[-25.0, -4.0], [4.0, -4.0], [4.0, 4.0], [-10.0, 4.0], [-10.0, 14.0], [-25.0, 14.0]]


def fenced_limits():
    import dataclasses

    from vastpath.env.zones import Geofence

    return dataclasses.replace(limits(), geofence=Geofence.from_vertices(L_FENCE))


def test_steer_inside_bends_a_corner_cut_back_inside_the_fence():
    from vastpath.layer2.repair import steer_inside

    lim = fenced_limits()
    route = np.array([[-20.0, 10.0, 1000.0], [0.0, 0.0, 1000.0]])
    assert lim.geofence.excursion_km(route[:-1], route[1:])[0] > 0  # cuts the corner
    bent = steer_inside(route, lim)
    assert len(bent) > 2 and np.array_equal(bent[[0, -1]], route)
    assert not lim.geofence.excursion_km(bent[:-1], bent[1:]).any()
    # the inserted waypoint sits just inside the corner, half a cell (0.25 km) past it
    inner = bent[1:-1, :2]
    assert np.min(np.hypot(*(inner - [-10.0, 4.0]).T)) < 1.0


def test_repair_keeps_the_route_inside_a_non_convex_fence():
    lim = fenced_limits()
    route = np.array([[-20.0, 10.0, 1000.0], [-12.0, 6.0, 1000.0], [0.0, 0.0, 1000.0]])
    assert [v.kind for v in check_route(route, lim)] == ["geofence"]
    assert check_route(repair_route(route, lim), lim) == []


def notched_limits():
    """Flat ground whose data stops in a notch x in [-5, 5], y < 3 km across the line y = 0
    (no-data cells of 0.5 km), with its keep-in region."""
    import dataclasses

    import xarray as xr

    from vastpath.env.coverage import Coverage
    from vastpath.env.keep_in import KeepIn

    axis = np.arange(-29.75, 30.0, 0.5)
    gx, gy = np.meshgrid(axis, axis)
    ds = xr.Dataset(
        {"no_data": (("y", "x"), (np.abs(gx) < 5) & (gy < 3))},
        coords={"x": axis, "y": axis},
        attrs={"radius_km": 30.0, "resolution_km": 0.5},
    )
    return dataclasses.replace(limits(), coverage=Coverage.of(ds), keep_in=KeepIn.of(ds, None))


def test_steer_covered_bends_a_segment_around_a_data_gap():
    from vastpath.layer2.repair import steer_covered

    lim = notched_limits()
    route = np.array([[-20.0, 0.0, 1000.0], [20.0, 0.0, 1000.0]])
    assert [v.kind for v in check_route(route, lim)] == ["coverage"]
    assert check_route(route, lim)[0].value == pytest.approx(10.0)  # the notch is 10 km wide
    bent = steer_covered(route, lim)
    assert np.array_equal(bent[[0, -1]], route)
    assert not lim.coverage.uncovered_km(bent[:-1], bent[1:]).any()
    assert np.all(bent[1:-1, 1] > 3.0)  # around the notch's northern end


def test_repair_moves_a_waypoint_out_of_a_data_gap():
    lim = notched_limits()
    route = np.array([[-20.0, 0.0, 1000.0], [0.0, 0.0, 1000.0], [20.0, 0.0, 1000.0]])
    assert {v.kind for v in check_route(route, lim)} == {"coverage"}
    assert check_route(repair_route(route, lim), lim) == []
