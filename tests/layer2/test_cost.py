"""Eq. 20-28 cost terms on hand-computed routes."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.layer2_scenes import WEIGHTS, cost_for, cylinders

from vastpath.layer2.cost import Weights, safety_cost, smoothness_cost, total_cost
from vastpath.layer2.encoding import full_route
from vastpath.layer2.geometry import pitch_angles, route_length_km, yaw_angles


def terms_of(route, **kw):
    return {k: float(v[0]) for k, v in cost_for(route, **kw).terms(np.asarray([route])).items()}


def test_straight_line_costs_only_its_unit_length():
    t = terms_of([[0, 0, 500], [5, 0, 500], [10, 0, 500]])
    assert t["length_km"] == pytest.approx(10.0)
    assert t["F_l"] == pytest.approx(1.0)
    for name in ("F_e", "F_s", "penetration", "pitch_excess", "yaw_excess", "band_violation"):
        assert t[name] == 0.0, name
    assert t["F"] == pytest.approx(0.4)


def test_one_right_angle_turn():
    t = terms_of([[0, 0, 500], [10, 0, 500], [10, 10, 500]])
    assert t["length_km"] == pytest.approx(20.0)
    assert t["F_l"] == pytest.approx(20.0 / math.hypot(10, 10))
    assert t["yaw_sum"] == pytest.approx(math.pi / 2)
    assert t["pitch_change_sum"] == pytest.approx(0.0)
    assert t["yaw_excess"] == pytest.approx(math.pi / 2 - math.pi / 3)  # limit 60 deg
    expected = 0.4 * t["F_l"] + 100 * 0.3 * (math.pi / 2) + 1e4 * (math.pi / 6)
    assert t["F"] == pytest.approx(expected)


def test_one_climb():
    # level for 10 km, then up 1 km over 10 km: pitch atan(0.1), climb within 30 deg
    t = terms_of([[0, 0, 500], [10, 0, 500], [20, 0, 1500]])
    assert t["length_km"] == pytest.approx(10 + math.sqrt(101))
    assert t["yaw_sum"] == pytest.approx(0.0)
    assert t["pitch_change_sum"] == pytest.approx(math.atan(0.1))
    assert t["F_e"] == pytest.approx(math.atan(0.1))
    assert t["pitch_excess"] == 0.0


def test_steep_climb_and_descent_both_break_the_pitch_limit():
    route = np.array([[[0, 0, 500], [1, 0, 1500], [2, 0, 500]]], dtype=float)
    assert pitch_angles(route)[0] == pytest.approx([math.pi / 4, -math.pi / 4])
    t = terms_of(route[0])
    assert t["pitch_excess"] == pytest.approx(2 * (math.pi / 4 - math.pi / 6))
    assert t["pitch_change_sum"] == pytest.approx(math.pi / 2)


def test_near_and_penetrated_cylinders():
    route = [[0, 0, 500], [10, 0, 500]]
    near = terms_of(route, cyl=cylinders((5, 0.5, 0.2, np.inf)))  # clearance 0.3 km < S
    assert near["F_s"] == pytest.approx((0.8 - 0.3) / 0.8)
    assert near["penetration"] == 0.0
    inside = terms_of(route, cyl=cylinders((5, 0.1, 0.2, np.inf)))  # 0.1 km deep
    assert inside["F_s"] == pytest.approx(1.0)
    assert inside["penetration"] == pytest.approx(1 + 0.1 / 0.8)
    # F = w1 F_l + lambda2 w3 F_s + P_f penetration = 0.4 + 100 * 0.3 + 1e4 * 1.125
    assert inside["F"] == pytest.approx(0.4 + 30.0 + 11250.0)
    above = terms_of(route, cyl=cylinders((5, 0.0, 1.0, 400.0)))  # flies over its top
    assert above["F_s"] == 0.0 and above["penetration"] == 0.0


def test_safety_cost_branches_of_eq25():
    d = np.array([[2.0, 0.8, 0.4, 0.0, -0.4]])
    f_s, pen = safety_cost(d, 0.8)
    assert f_s[0] == pytest.approx(0 + 0 + 0.5 + 1 + 1)
    assert pen[0] == pytest.approx(1.0 + 1.5)


def test_terrain_band_violation_between_waypoints():
    # a 2 km high tent ridge on 4.5 <= x <= 5.5 between two waypoints inside the band; its kinks
    # lie on the 0.25 km terrain grid, so the bilinear terrain is the tent exactly
    def ridge(x, y):
        return np.maximum(0.0, 2000.0 - 4000.0 * np.abs(np.asarray(x) - 5.0)) + 0 * np.asarray(y)

    t = terms_of([[0, 0, 500], [10, 0, 500]], terrain=ridge)
    # at 500 m the floor (ground + 200 m) is broken where the ground exceeds 300 m, on each of
    # the four 0.25 km terrain pieces over the ridge: 1 km outside the band over 0.5 km cells;
    # the largest excesses (ground + 200 - 500) are 700, 1700, 1700, 700 m, so the graded part
    # is 0.25 km * 4.8 km / D (10 km) = 0.12
    assert t["band_violation"] == pytest.approx(1.0 / 0.5 + 0.25 * 4.8 / 10.0)
    assert t["F"] == pytest.approx(0.4 + 1e4 * 2.12)
    clear = terms_of([[0, 0, 2500], [10, 0, 2500]], terrain=ridge)
    assert clear["band_violation"] == 0.0 and clear["F"] == pytest.approx(0.4)


def test_terms_are_vectorised_over_the_population():
    routes = np.array(
        [
            [[0, 0, 500], [5, 0, 500], [10, 0, 500]],
            [[0, 0, 500], [5, 5, 800], [10, 0, 500]],
            [[0, 0, 500], [5, -3, 3000], [10, 0, 500]],
        ],
        dtype=float,
    )
    cost = cost_for(routes[0], cyl=cylinders((5, 2, 0.5, 6000.0)))
    batch = cost.terms(routes)
    for i in range(len(routes)):
        one = cost.terms(routes[i : i + 1])
        for name, values in batch.items():
            assert values[i] == pytest.approx(one[name][0]), name
    assert np.allclose(batch["length_km"], route_length_km(routes))
    yaw, pitch_change = smoothness_cost(routes)
    assert np.allclose(batch["F_e"], yaw + pitch_change)
    assert np.allclose(batch["F"], total_cost(batch, WEIGHTS))


def test_yaw_ignores_pitch_and_vertical_segments_do_not_turn():
    # climbing while flying straight ahead is no yaw change
    route = np.array([[[0, 0, 0], [1, 0, 0], [2, 0, 500]]], dtype=float)
    assert yaw_angles(route)[0] == pytest.approx([0.0])
    vertical = np.array([[[0, 0, 0], [0, 0, 500], [1, 0, 500]]], dtype=float)
    assert yaw_angles(vertical)[0] == pytest.approx([0.0])
    assert pitch_angles(vertical)[0, 0] == pytest.approx(math.pi / 2)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_cost_invariants_on_random_routes(seed):
    """Length ratio >= 1 (triangle inequality), every term >= 0, angles within their ranges,
    and F rises with each penalty measure (Eq. 20 is a positive combination)."""
    rng = np.random.default_rng(seed)
    inner = np.stack(
        [rng.uniform(-5, 15, (8, 4)), rng.uniform(-5, 5, (8, 4)), rng.uniform(300, 3000, (8, 4))],
        axis=-1,
    )
    routes = full_route(inner, np.array([0.0, 0.0, 500.0]), np.array([10.0, 0.0, 500.0]))
    cyl = cylinders((5, 0, 0.5, np.inf), (3, 2, 1.0, 1500.0))
    t = cost_for(routes[0], cyl=cyl).terms(routes)
    assert np.all(t["F_l"] >= 1 - 1e-12)
    for name, values in t.items():
        assert np.all(values >= 0), name
    yaw = yaw_angles(routes)
    assert np.all((yaw >= 0) & (yaw <= math.pi))
    assert np.all(np.abs(pitch_angles(routes)) <= math.pi / 2)
    base = total_cost(t, WEIGHTS)
    for name in ("penetration", "pitch_excess", "yaw_excess", "band_violation", "F_s", "F_e"):
        bumped = total_cost(t | {name: t[name] + 1.0}, WEIGHTS)
        assert np.all(bumped > base), name


def test_weights_from_the_physical_trade_off():
    from vastpath.scenario import RouteSettings

    path = RouteSettings(weights=(0.4, 0.3, 0.3), turn_km_per_rad=10.0, clearance_km_per_unit=500.0)
    w = Weights.from_settings(path, 100.0)
    # one radian of turn (lambda1 w2) costs what 10 km of detour (w1 / D per km) costs
    assert w.scale_smoothness * 0.3 == pytest.approx(10.0 * 0.4 / 100.0)
    assert w.scale_safety * 0.3 == pytest.approx(500.0 * 0.4 / 100.0)
    assert w.km_per_rad(100.0) == pytest.approx(10.0)
    explicit = RouteSettings(scale_smoothness=100.0, scale_safety=100.0)
    w = Weights.from_settings(explicit, 692.0)
    assert (w.scale_smoothness, w.scale_safety) == (100.0, 100.0)
    assert w.km_per_rad(692.0) == pytest.approx(100 * 0.3 * 692 / 0.4)  # the old default


# --------------------------------------------------------------------------- preferred height


def agl_terms(route, preferred_m, km_per_km=1.0, **kw):
    """Terms with the preferred-height term on: lambda_h = km_per_km * w1 (w1 = 0.4)."""
    import dataclasses

    cost = cost_for(route, **kw)
    w = dataclasses.replace(WEIGHTS, scale_agl=km_per_km * 0.4, preferred_agl_m=preferred_m)
    cost = dataclasses.replace(cost, weights=w)
    return {k: float(v[0]) for k, v in cost.terms(np.asarray([route], dtype=float)).items()}


def test_preferred_height_is_off_by_default_and_leaves_the_cost_unchanged():
    route = [[0, 0, 500], [5, 0, 1000], [10, 0, 500]]
    t = terms_of(route)
    assert t["F_h"] == 0.0
    expected = (0.4 * t["F_l"] + 100 * 0.3 * t["F_e"] + 100 * 0.3 * t["F_s"]
                + 1e4 * t["pitch_excess"])  # fmt: skip
    assert t["F"] == pytest.approx(expected)
    from vastpath.scenario import RouteSettings

    w = Weights.from_settings(RouteSettings(), 10.0)
    assert (w.scale_agl, w.preferred_agl_m) == (0.0, 0.0)


def test_preferred_height_over_flat_ground():
    # 1000 m above flat ground at sea level, preferred 500 m: every km is 0.5 (x 1000 m) off
    level = agl_terms([[0, 0, 1000], [10, 0, 1000]], 500.0)
    assert level["F_h"] == pytest.approx(10 * 0.5 / 10)
    assert level["F"] == pytest.approx(0.4 * 1.0 + 0.4 * 0.5)
    # at the preferred height: no cost
    assert agl_terms([[0, 0, 500], [10, 0, 500]], 500.0)["F_h"] == pytest.approx(0.0)
    # a climb to 1000 m and back: the error rises 0 -> 500 m along each 3D segment of
    # sqrt(5^2 + 0.5^2) km, mean 250 m; D = 10 km
    hump = agl_terms([[0, 0, 500], [5, 0, 1000], [10, 0, 500]], 500.0, km_per_km=2.0)
    assert hump["F_h"] == pytest.approx(2 * math.sqrt(25.25) * 0.25 / 10)
    base = terms_of([[0, 0, 500], [5, 0, 1000], [10, 0, 500]])["F"]
    assert hump["F"] == pytest.approx(base + 2.0 * 0.4 * hump["F_h"])


def test_preferred_height_follows_the_terrain():
    # ground rising 50 m per km under a level flight at 1000 m: AGL 1000 -> 500 m,
    # preferred 400 m: error 600 -> 100 m, mean 350 m over 10 km, D = 10 km
    def slope(x, y):
        return 50.0 * np.asarray(x) + 0.0 * np.asarray(y)

    t = agl_terms([[0, 0, 1000], [10, 0, 1000]], 400.0, terrain=slope)
    assert t["F_h"] == pytest.approx(10 * 0.35 / 10)


def test_preferred_height_settings_give_lambda_h():
    from vastpath.scenario import RouteSettings

    settings = RouteSettings(
        weights=(0.4, 0.3, 0.3), preferred_agl_m=300.0, preferred_agl_km_per_km=5.0
    )
    w = Weights.from_settings(settings, 100.0)
    assert w.preferred_agl_m == 300.0
    # a km flown 1000 m off (F_h = 1 / D) costs what 5 km of detour (5 w1 / D) costs
    assert w.scale_agl * (1 / 100.0) == pytest.approx(5.0 * 0.4 / 100.0)


def test_preferred_height_steers_a_plan():
    """A 20 km hilly scene planned with and without a 1000 m preference (the ends sit on the
    100 m band floor): the term pulls the route's height error to well under half."""
    import vastpath
    from vastpath import scenario as sc
    from vastpath.layer2.cost import height_cost
    from vastpath.layer2.geometry import straight_km

    def planned(preferred):
        const = {"source": "synthetic", "std": 0.0}
        path = {"iterations": 100, "turn_km_per_rad": 1.0}
        if preferred is not None:
            path |= {"preferred_agl_m": preferred, "preferred_agl_km_per_km": 3.0}
        s = sc.from_dict({
            "airspace": {"start_km": [-15.0, 3.0], "radius_km": 20.0},
            "environment": {"resolution_km": 0.5,
                            "elevation": {"source": "synthetic", "mean": 400.0, "std": 150.0,
                                          "correlation_km": 5.0, "seed": 1},
                            "visibility": const | {"mean": 30.0}, "wind": const | {"mean": 5.0}},
            "decomposition": {"min_ring_km": 5.0, "max_ring_km": 10.0},
            "uav": {"altitude_min_m": 100.0, "altitude_max_m": 1500.0, "safety_distance_m": 300.0},
            "planner": {"route": path},
        })  # fmt: skip
        r = vastpath.plan(s, method="two-layer", seed=0)
        assert r.status == "safe"
        d = straight_km(r.env.start, r.env.target)
        return r, height_cost(r.route[None], r.env.terrain, 1000.0, 0.5, d)[0]

    off, error_off = planned(None)
    on, error_on = planned(1000.0)
    assert off.terms["F_h"] == 0.0 and on.terms["F_h"] == pytest.approx(error_on)
    assert error_on < 0.5 * error_off


def test_flying_over_a_data_gap_costs_the_penalty_times_its_length_over_s():
    import dataclasses

    from vastpath.env.coverage import Coverage
    from vastpath.layer2.cost import RouteCost

    axis = np.arange(-19.75, 20.0, 0.5)  # 0.5 km cells; no data where 2 <= x < 5
    covered = ~((axis[None, :] > 2) & (axis[None, :] < 5)).repeat(len(axis), axis=0)
    base = cost_for([[0, 0, 500], [10, 0, 500]])
    gap = Coverage.from_mask(axis, axis, covered, 0.5)
    cost = RouteCost(base.start, base.target, dataclasses.replace(base.limits, coverage=gap),
                     WEIGHTS)  # fmt: skip
    routes = np.array([[[0, 0, 500], [10, 0, 500]], [[0, 0, 500], [1.5, 0.3, 500]]], float)
    t, free = cost.terms(routes), base.terms(routes)
    # the first crosses the 3 km gap: P_f x 3 / 0.8; the second stays short of it
    assert t["coverage"] == pytest.approx([3.0 / 0.8, 0.0])
    assert t["F"] - free["F"] == pytest.approx([WEIGHTS.penalty * 3.0 / 0.8, 0.0])
