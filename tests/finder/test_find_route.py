"""The route finder on hand-built scenes: open airspace, walls with gates, U and L fences; every
route it returns passes the exact checks, and no route where none exists, with the reason."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.finder_scenes import RES_KM, S_KM, box, flat_env, random_zones, wall

from vastpath.env.environment import prepare_environment
from vastpath.errors import InputError, PlanInfeasible
from vastpath.finder import find_route, passable_cells
from vastpath.layer2.constraints import Limits, check_route

U_FENCE = [[-18, -6], [6, -6], [6, 16], [-2, 16], [-2, 2], [-10, 2], [-10, 16], [-18, 16]]
L_FENCE = [[-18, -4], [4, -4], [4, 4], [-10, 4], [-10, 16], [-18, 16]]


def horizontal_km(route):
    return float(np.hypot(*np.diff(route[:, :2], axis=0).T).sum())


def assert_safe(found, env):
    assert found.violations == [] and found.safe
    assert check_route(found.route, Limits.of(env)) == []
    assert np.array_equal(found.route[0], env.start) and np.array_equal(found.route[-1], env.target)


def test_open_airspace_gives_the_straight_line():
    env = flat_env()
    found = find_route(env)
    assert_safe(found, env)
    assert horizontal_km(found.route) <= 15.0 + RES_KM


def crossing_y(route, x):
    """Where the route's ground track crosses the vertical line at ``x``."""
    a, b = route[:-1], route[1:]
    k = np.flatnonzero((a[:, 0] - x) * (b[:, 0] - x) <= 0)[0]
    t = (x - a[k, 0]) / (b[k, 0] - a[k, 0])
    return a[k, 1] + t * (b[k, 1] - a[k, 1])


def test_a_wall_is_passed_through_its_gate():
    gate = 2 * S_KM + 1.0  # the gate spans y = 3.7 .. 6.3 km
    env = flat_env(zones=wall(gate))
    found = find_route(env)
    assert_safe(found, env)
    for x in (-8.0, -7.5, -7.0):  # through the wall S clear of both sides
        assert 3.7 + S_KM - 1e-9 <= crossing_y(found.route, x) <= 6.3 - S_KM + 1e-9
    # no longer than the two straight legs through the gate's centre plus a cell each
    legs = np.hypot(-7.5 + 15.0, 5.0) + np.hypot(7.5, 5.0)
    assert horizontal_km(found.route) <= legs + 2 * RES_KM


def test_a_gate_narrower_than_2s_is_infeasible_and_named():
    gate = 2 * S_KM - 0.4
    with pytest.raises(PlanInfeasible) as err:
        find_route(flat_env(zones=wall(gate)))
    reason = err.value.reason
    assert "wall north" in reason and "wall south" in reason and "(2S)" in reason, reason
    assert f"the widest gap, {gate:.2f} km" in reason, reason  # the wall's own edges, exactly
    x, y = (float(v) for v in reason.split(" km at (")[1].split(")")[0].split(","))
    assert -8.0 <= x <= -7.0 and abs(y - 5.0) <= gate / 2, reason


def test_a_gate_of_2s_with_no_open_cell_centre_says_so():
    # 1.75 km centred on y = 5: the centres 0.8 km clear of both edges would lie in
    # [4.925, 5.075] km, between the cell centres 4.875 and 5.125 km
    with pytest.raises(PlanInfeasible) as err:
        find_route(flat_env(zones=wall(1.75)))
    assert "the widest gap, 1.75 km" in err.value.reason, err.value.reason
    assert "leaves no open cell for the 1.60 km (2S)" in err.value.reason, err.value.reason


@pytest.mark.parametrize("fence", [U_FENCE, L_FENCE], ids=["U", "L"])
def test_a_bent_geofence_is_followed(fence):
    env = flat_env(start_km=[-14.0, 12.0], geofence={"vertices_km": fence})
    found = find_route(env)
    assert_safe(found, env)
    straight = np.hypot(14.0, 12.0)
    assert horizontal_km(found.route) > straight + 1.0  # the straight line leaves the fence


def test_a_closed_fence_is_infeasible_and_names_the_fence():
    # the U's arms joined at the top by a zone: the start's arm is cut off at its foot
    env = flat_env(start_km=[-14.0, 12.0], geofence={"vertices_km": U_FENCE},
                   zones=[box("dam", -19.0, -9.0, 4.0, 5.0)])  # fmt: skip
    with pytest.raises(PlanInfeasible) as err:
        find_route(env)
    assert "dam" in err.value.reason and "geofence" in err.value.reason, err.value.reason


def test_an_end_within_the_margin_of_a_zone_is_infeasible_before_any_search():
    env = flat_env(zones=[box("range", -14.6, -12.0, -3.0, 3.0, margin_m=1000.0)])
    with pytest.raises(PlanInfeasible) as err:
        find_route(env)
    assert err.value.reason == ("the start at (-15.00, 0.00) km lies 0.40 km from zone range, "
                                "closer than its margin 1.00 km")  # fmt: skip
    with pytest.raises(PlanInfeasible, match=r"the target at .* lies inside zone range"):
        find_route(env, start=np.array([-15.0, 10.0, 500.0]), target=np.array([-13.0, 0.0, 500.0]))


def test_a_bad_end_names_its_argument():
    with pytest.raises(InputError) as err:
        find_route(flat_env(), start=np.array([1.0, 2.0]))
    assert err.value.field == "start"


def test_the_ends_may_sit_where_the_raster_is_closed():
    # the start 0.9 km from a zone: clear of it (S = 0.8 km), on a closed cell of the raster
    env = flat_env(zones=[box("range", -14.1, -12.0, -3.0, 3.0)])
    assert not passable_cells(env, RES_KM / np.sqrt(2))[80, 20]
    found = find_route(env)
    assert_safe(found, env)


def test_the_finder_is_deterministic():
    env = flat_env(start_km=[-14.0, 12.0], geofence={"vertices_km": U_FENCE})
    a, b = find_route(env), find_route(env)
    assert np.array_equal(a.route, b.route) and np.array_equal(a.grid_path, b.grid_path)
    assert a.expanded == b.expanded > 0


def test_a_target_ringed_by_zones_with_gaps_below_2s_is_infeasible():
    # six 1 km cylinders 2.5 km from the target: 0.5 km between neighbours
    angles = np.radians(np.arange(0, 360, 60) + 17.0)  # gaps off the grid axes
    zones = [
        {
            "name": f"mast {k}",
            "kind": "cylinder",
            "radius_m": 1000.0,
            "center_km": [2.5 * np.cos(a), 2.5 * np.sin(a)],
        }
        for k, a in enumerate(angles)
    ]
    with pytest.raises(PlanInfeasible) as err:
        find_route(flat_env(zones=zones))
    reason = err.value.reason
    # neighbours 2.5 km apart (a hexagon's side), less two radii
    assert "the widest gap, 0.50 km" in reason and reason.count("zone mast") == 2, reason
    x, y = (float(v) for v in reason.split(" km at (")[1].split(")")[0].split(","))
    assert 1.5 <= np.hypot(x, y) <= 2.5, reason  # between two masts


def test_hills_under_a_narrow_band_are_followed_within_the_band_and_the_pitch_limit():
    hills = {"source": "synthetic", "seed": 3, "mean": 1500.0, "std": 800.0,
             "correlation_km": 2.0, "min": 0.0}  # fmt: skip
    env = flat_env(start_km=[-15.0, 4.0], elevation=hills,
                   uav={"altitude_max_m": 700.0, "ceiling_m": 6000.0})  # fmt: skip
    found = find_route(env)
    assert_safe(found, env)
    route = found.route
    assert len(route) > 3  # the terrain is followed
    t = np.linspace(0.0, 1.0, 4001)[:, None]  # a dense oracle of the band along every segment
    for a, b in itertools.pairwise(route):
        p = a + t * (b - a)
        above = p[:, 2] - env.terrain(p[:, 0], p[:, 1])
        assert above.min() >= 200.0 - 1e-6 and above.max() <= 700.0 + 1e-6
    climb = np.diff(route[:, 2]) / (1e3 * np.hypot(*np.diff(route[:, :2], axis=0).T))
    assert np.abs(climb).max() <= np.tan(np.radians(30.0))


@settings(derandomize=True, max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_on_flat_ground_a_route_is_safe_or_none_exists(seed):
    try:
        env = flat_env(zones=random_zones(np.random.default_rng(seed)))
    except InputError:  # an end inside a zone: the scene is refused before any search
        return
    try:
        found = find_route(env)
    except PlanInfeasible as err:
        assert err.reason.startswith(("no passage at 0.25 km", "the start at", "the target at"))
        return
    assert_safe(found, env)


def with_no_data(env, mask):
    """``env`` rebuilt on its Dataset with the cells ``mask`` marked as not covered by data."""
    ds = env.dataset.copy()
    ds["no_data"] = (("y", "x"), mask)
    return prepare_environment(env.scenario, ds)


def band_of_no_data(env, gap_y_km=None):
    """No data over x = -8 .. -7 km, except over ``gap_y_km`` (y from, to)."""
    x, y = np.meshgrid(env.dataset["x"].values, env.dataset["y"].values)
    mask = (x > -8.0) & (x < -7.0)
    if gap_y_km is not None:
        mask &= (y < gap_y_km[0]) | (y > gap_y_km[1])
    return mask


def test_ground_without_data_is_passed_through_a_covered_gap():
    base = flat_env()
    env = with_no_data(base, band_of_no_data(base, (2.0, 8.0)))
    found = find_route(env)
    assert_safe(found, env)
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    points = np.concatenate([a + t * (b - a) for a, b in itertools.pairwise(found.route)])
    x, y = env.dataset["x"].values, env.dataset["y"].values
    col = np.rint((points[:, 0] - x[0]) / RES_KM).astype(int)
    row = np.rint((points[:, 1] - y[0]) / RES_KM).astype(int)
    assert not env.dataset["no_data"].values[row, col].any()
    assert 2.0 <= crossing_y(found.route, -7.5) <= 8.0


def test_a_band_without_data_across_the_way_is_infeasible_and_named():
    base = flat_env()
    with pytest.raises(PlanInfeasible) as err:
        find_route(with_no_data(base, band_of_no_data(base)))
    assert "no-data" in err.value.reason, err.value.reason


def test_a_ridge_too_steep_to_climb_in_the_band_is_flown_around():
    # 2000 m high and about 1 km wide at x = -8 km, north of y = -4 km, under a 200-700 m band:
    # over it a route would pitch at 70 deg; around its end it stays level
    base = flat_env(uav={"altitude_max_m": 700.0})
    ds = base.dataset.copy()
    x, y = np.meshgrid(ds["x"].values, ds["y"].values)
    ridge = 300.0 + 2000.0 * np.exp(-(((x + 8.0) / 0.5) ** 2)) * (y > -4.0)
    ds["elevation"] = (("y", "x"), ridge.astype(np.float32))
    env = prepare_environment(base.scenario, ds)
    found = find_route(env)
    assert_safe(found, env)
    assert crossing_y(found.route, -8.0) < -4.0
