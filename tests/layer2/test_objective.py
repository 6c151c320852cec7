"""The objective of named, weighted terms: Eq. 20 unchanged bit for bit, the added kinds by
hand, and terms from a scenario's ``[[planner.route.terms]]``."""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.layer2_scenes import WEIGHTS, cylinders, grid_of, limits

import vastpath
from vastpath.errors import InputError
from vastpath.layer2.constraints import (
    Limits,
    geofence_excursion_km,
    obstacle_clearance_km,
    pitch_excess,
    uncovered_km,
    yaw_excess,
)
from vastpath.layer2.cost import RouteCost, Weights, height_cost, safety_cost, smoothness_cost
from vastpath.layer2.geometry import pitch_angles, route_length_km, straight_km, yaw_angles
from vastpath.layer2.kernels import band_violation
from vastpath.layer2.objective import Objective, RouteView, Term
from vastpath.layer2.terms import TERM_KINDS, make_term, standoff_cost, waypoint_altitude_cost
from vastpath.scenario.loading import loads


def former_F(cost: RouteCost, routes: np.ndarray) -> np.ndarray:
    """F as RouteCost computed it before the objective existed (commit f30aa42), inlined: the
    terms one by one, then Eq. 20's sum in its order."""
    lim, w = cost.limits, cost.weights
    d_straight = straight_km(cost.start, cost.target)
    yaw_rad = yaw_angles(routes)
    yaw, pitch_change = smoothness_cost(routes, yaw_rad)
    margins = lim.cylinders.margins(lim.safety_km)
    within = float(margins.max(initial=lim.safety_km))
    f_s, pen = safety_cost(obstacle_clearance_km(routes, lim.cylinders, within_km=within), margins)
    violation = pen + pitch_excess(pitch_angles(routes), lim.max_pitch_rad)
    violation = violation + yaw_excess(yaw_rad, lim.max_yaw_rad)
    violation = violation + band_violation(routes, lim.terrain, lim.band, lim.step_km, d_straight)
    violation = violation + geofence_excursion_km(routes, lim.geofence) / lim.safety_km
    violation = violation + uncovered_km(routes, lim.coverage) / lim.safety_km
    w1, w2, w3 = w.w
    total = (
        w1 * (route_length_km(routes) / d_straight)
        + w.scale_smoothness * w2 * (yaw + pitch_change)
        + w.scale_safety * w3 * f_s
        + w.penalty * violation
    )
    if w.scale_agl > 0:
        h = height_cost(routes, lim.terrain, w.preferred_agl_m, lim.step_km, d_straight)
        total = total + w.scale_agl * h
    return total


def hills(x, y):
    return 400.0 + 300.0 * np.sin(x / 3.0) * np.cos(y / 4.0)


def random_routes(seed: int, n: int = 64, inner: int = 6) -> np.ndarray:
    rng = np.random.default_rng(seed)
    start, target = np.array([-20.0, -15.0, 900.0]), np.array([20.0, 18.0, 1200.0])
    t = np.linspace(0, 1, inner + 2)[None, 1:-1, None]
    mid = start + t * (target - start) + rng.normal(0, [4.0, 4.0, 600.0], (n, inner, 3))
    return np.concatenate([np.broadcast_to(start, (n, 1, 3)), mid,
                           np.broadcast_to(target, (n, 1, 3))], axis=1)  # fmt: skip


SCENE = limits(
    terrain=grid_of(hills),
    cyl=cylinders((0, 0, 2.0, np.inf), (-8, -4, 1.0, 1500.0), (9, 10, 1.5, np.inf)),
)


WITH_F_H = dataclasses.replace(WEIGHTS, scale_agl=0.4, preferred_agl_m=300.0)


@pytest.mark.parametrize("weights", [WEIGHTS, WITH_F_H])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_default_objective_gives_the_former_F_bit_for_bit(weights, seed):
    routes = random_routes(seed)
    cost = RouteCost(routes[0, 0], routes[0, -1], SCENE, weights)
    expected = former_F(cost, routes)
    assert np.isfinite(expected).all() and np.ptp(expected) > 0
    assert np.array_equal(cost(routes), expected)
    assert np.array_equal(cost.terms(routes)["F"], expected)


def test_paper_plan_is_unchanged_by_a_term_of_weight_zero():
    scenario = vastpath.load_scenario("paper")
    scenario.planner.route.iterations = 15
    plain = vastpath.plan(scenario, seed=3)
    again = vastpath.plan(scenario, seed=3)
    scenario.planner.route.terms = [{"kind": "standoff", "weight": 0.0, "band_m": 3000.0}]
    zero = vastpath.plan(scenario, seed=3)
    assert np.array_equal(plain.route, again.route)  # seeded
    assert np.array_equal(plain.route, zero.route)
    assert zero.terms["F"] == plain.terms["F"] and zero.terms["standoff"] >= 0.0
    assert set(zero.terms) - set(plain.terms) == {"standoff"}


def test_standoff_by_hand():
    # a column of radius 1 km at the origin, S = 0.8 km; a straight pass at y = 2.8 km has
    # clearance d = 1.8 km, 1 km into a 2 km band: (1 - 1/2)^2 = 0.25
    lim = limits(cyl=cylinders((0, 0, 1.0, np.inf)))
    term = make_term("standoff", 2.0, {"band_m": 2000.0})
    ys = np.array([2.8, 1.5, 3.8, 4.0, 9.0])  # in the band, inside S, band's end, beyond
    routes = np.stack([[[-10, y, 500], [10, y, 500]] for y in ys]).astype(float)
    value = term.value(RouteView(routes, lim, 20.0))
    assert value == pytest.approx([0.25, 1.0, 0.0, 0.0, 0.0])
    assert term.name == "standoff" and term.weight == 2.0


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.floats(0.0, 6.0), st.floats(1e-3, 0.2), st.floats(0.1, 5.0))
def test_standoff_falls_with_clearance_and_is_flat_at_the_band_edge(d, step, band):
    margin = np.array([0.8])
    near, far = (standoff_cost(np.array([[x]]), margin, band)[0] for x in (d, d + step))
    assert 0.0 <= far <= near <= 1.0
    edge = 0.8 + band  # slope 0 at the outer edge: the value there grows as h^2
    h = 1e-3 * band
    assert standoff_cost(np.array([[edge - h]]), margin, band)[0] == pytest.approx(1e-6)


def test_waypoint_altitude_by_hand():
    # ground 100 m flat; inner waypoints at 400 m and 250 m; preferred 200 m AGL:
    # |300 - 200| + |150 - 200| = 150 m -> 0.15; start and target do not count
    terrain = grid_of(lambda x, y: np.full(np.broadcast(x, y).shape, 100.0))
    routes = np.array([[[0, 0, 5000], [1, 0, 400], [2, 0, 250], [3, 0, 9000]]], dtype=float)
    assert waypoint_altitude_cost(routes, terrain, 200.0) == pytest.approx([0.15])
    term = make_term("altitude", 10.0, {"agl_m": 200.0}, name="height")
    lim = dataclasses.replace(limits(), terrain=terrain)
    assert term.value(RouteView(routes, lim, 3.0)) == pytest.approx([0.15])


def test_added_terms_sum_after_eq20():
    routes = random_routes(4, n=8)
    base = RouteCost(routes[0, 0], routes[0, -1], SCENE, WEIGHTS)
    extra = (make_term("standoff", 3.0, {"band_m": 1500.0}),
             make_term("altitude", 0.5, {"agl_m": 300.0}))  # fmt: skip
    cost = dataclasses.replace(base, extra=extra)
    t = cost.terms(routes)
    assert np.array_equal(t["F"], base(routes) + 3.0 * t["standoff"] + 0.5 * t["altitude"])
    assert np.array_equal(cost(routes), t["F"])


def test_objective_names_are_checked():
    one = Term("one", 1.0, lambda v: np.ones(len(v.routes)))
    with pytest.raises(InputError, match="repeated: one"):
        Objective((one, one))
    with pytest.raises(InputError, match="at least one"):
        Objective(())
    with pytest.raises(InputError, match=r"taken by Eq\. 20: F_s"):
        RouteCost(np.zeros(3), np.ones(3), SCENE, WEIGHTS, (dataclasses.replace(one, name="F_s"),))
    with pytest.raises(InputError, match="term kind"):
        make_term("nope", 1.0, {})
    with pytest.raises(InputError) as err:
        make_term("standoff", 1.0, {"band_m": -1.0})
    assert err.value.field == "standoff.band_m"
    assert {"standoff", "altitude"} <= set(TERM_KINDS.names())


def test_an_objective_of_own_terms_alone():
    routes = random_routes(5, n=4)
    length = Term("length", 2.0, lambda v: v.length_km)
    f = Objective((length,))(routes, SCENE, 1.0)
    assert np.array_equal(f, 2.0 * route_length_km(routes))


PAPER_TOML = vastpath.load_scenario("paper").to_toml()


def test_terms_from_a_scenario():
    extra = """
[[planner.route.terms]]
kind = "standoff"
weight = 0.5
band_m = 2500.0

[[planner.route.terms]]
kind = "altitude"
name = "cruise_height"
weight = 2.0
agl_m = 400.0
"""
    scenario = loads(PAPER_TOML + extra)
    env = vastpath.pipeline.prepare_environment(scenario)
    cost = RouteCost.of(env.start, env.target, Limits.of(env), scenario.planner.route)
    assert [(t.name, t.weight) for t in cost.extra] == [("standoff", 0.5), ("cruise_height", 2.0)]
    route = np.linspace(env.start, env.target, 5)[None]
    t = cost.terms(route)
    ground = env.terrain(route[0, 1:-1, 0], route[0, 1:-1, 1])
    assert t["cruise_height"][0] == pytest.approx(np.abs(route[0, 1:-1, 2] - ground - 400).sum()
                                                  / 1000)  # fmt: skip
    assert "terms" not in PAPER_TOML  # unset by default: `scenario show` is unchanged
    assert loads(scenario.to_toml()).planner.route.terms == scenario.planner.route.terms
    assert scenario.planner.route.terms[1].params == {"agl_m": 400.0}


@pytest.mark.parametrize(
    ("fragment", "problem"),
    [
        ('kind = "standoff"\nweight = 1.0', "band_m: required field is missing"),
        ('kind = "standoff"\nweight = 1.0\nband_m = 0.0', "band_m: Input should be greater"),
        ('kind = "standoff"\nweight = 1.0\nband_m = 9.0\nwidth = 3', "width: unknown field"),
        ('kind = "wind"\nweight = 1.0', "unknown kind 'wind'"),
        ('kind = "altitude"\nweight = -1.0\nagl_m = 1.0', "greater than or equal to 0"),
    ],
)
def test_bad_terms_in_a_scenario_name_the_field(fragment, problem):
    with pytest.raises(InputError) as err:
        loads(PAPER_TOML + "\n[[planner.route.terms]]\n" + fragment + "\n")
    assert err.value.field.startswith("planner.route.terms[0]")
    assert problem in err.value.problem


def test_weights_stay_those_of_the_settings():
    path = vastpath.load_scenario("paper").planner.route
    cost = RouteCost.of(np.zeros(3), np.array([30.0, 40.0, 0.0]), SCENE, path)
    assert cost.weights == Weights.from_settings(path, 50.0) and cost.extra == ()
    assert math.isclose(cost.straight_km, 50.0)
