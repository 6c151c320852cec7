"""The refine stage: a route pulled taut in plan and profile, never worse by the exact checks."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.layer2_scenes import cylinders, limits
from tests.helpers.pipeline_scenes import small_scenario

import vastpath
from vastpath import pipeline
from vastpath.layer2.constraints import check_route, count_kinds
from vastpath.layer2.geometry import DEGENERATE_KM, pitch_angles, route_length_km, yaw_angles
from vastpath.pipeline import plan
from vastpath.refine import refine_route, taut_profile


def ridge(x, y):
    """A 2000 m ridge across x = 0, 4 km wide."""
    return 2000.0 * np.exp(-((np.asarray(x) / 2.0) ** 2)) + 0.0 * np.asarray(y)


def test_a_zigzag_over_open_ground_becomes_the_straight_line() -> None:
    route = np.array([[-20.0, 0.0, 500.0], [-10.0, 8.0, 900.0], [0.0, -8.0, 400.0],
                      [10.0, 8.0, 700.0], [20.0, 0.0, 500.0]])  # fmt: skip
    lim = limits()
    out = refine_route(route, lim)
    assert check_route(out, lim) == []
    assert route_length_km(out[None])[0] == pytest.approx(40.0, abs=1e-9)  # flat, 500 m
    assert yaw_angles(out[None]).sum() == pytest.approx(0.0, abs=1e-9)


def test_a_detour_around_a_column_is_shortened_down_towards_its_grown_circle() -> None:
    """Around a weather column of radius 3 km (S = 0.8 km) the shortest way from (-20, 0) to
    (20, 0) runs on the tangents and the arc of the circle of radius 3.8 km: the analytic
    length is a floor the refined route cannot beat; the greedy pull under the 60 degree yaw
    limit takes off at least a tenth of the detour's 15.3 km excess."""
    r, d = 3.8, 20.0
    tangent = math.sqrt(d * d - r * r)
    arc = r * (math.pi - 2 * math.acos(r / d))
    shortest = 2 * tangent + arc
    route = np.array([[-d, 0.0, 500.0], [-10.0, 15.0, 500.0], [10.0, 15.0, 500.0],
                      [d, 0.0, 500.0]])  # fmt: skip
    lim = limits(cyl=cylinders((0.0, 0.0, 3.0, np.inf)))
    out = refine_route(route, lim)
    assert check_route(out, lim) == []
    length = float(route_length_km(out[None])[0])
    before = float(route_length_km(route[None])[0])
    assert shortest - 1e-6 <= length <= before - 0.1 * (before - shortest)


def test_the_profile_climbs_over_a_ridge_within_the_pitch_limit() -> None:
    lim = limits(terrain=ridge, step_km=0.25)
    track = np.array([[-20.0, 0.0], [20.0, 0.0]])
    out = taut_profile(track, 250.0, 250.0, lim)
    assert out is not None and out[0, 2] == 250.0 and out[-1, 2] == 250.0
    assert np.abs(pitch_angles(out[None])).max() <= lim.max_pitch_rad
    assert np.allclose(out[:, 1], 0.0)  # altitude waypoints on the ground track: no turn
    lo, _ = lim.band.limits(lim.terrain(out[:, 0], out[:, 1]))
    assert np.all(out[:, 2] >= lo)  # over the ridge, inside the band at every bend
    refined = refine_route(np.array([[-20.0, 0.0, 250.0], [0.0, 0.0, 2600.0],
                                     [20.0, 0.0, 250.0]]), lim)  # fmt: skip
    assert check_route(refined, lim) == []


@settings(derandomize=True, max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(-15, 15), st.floats(-12, 12), st.floats(300, 2500)),
                min_size=1, max_size=5))  # fmt: skip
def test_refine_never_adds_a_violation_nor_length(inner) -> None:
    lim = limits(terrain=ridge, cyl=cylinders((-6.0, 4.0, 2.0, np.inf), (7.0, -3.0, 1.5, 1500.0)),
                 step_km=0.25)  # fmt: skip
    route = np.array([[-20.0, 0.0, 400.0], *inner, [20.0, 0.0, 400.0]])
    out = refine_route(route, lim)
    before, after = count_kinds(check_route(route, lim)), count_kinds(check_route(out, lim))
    assert all(after[k] <= before[k] for k in before)
    assert route_length_km(out[None])[0] <= route_length_km(route[None])[0] + 1e-9
    assert np.array_equal(out[0], route[0]) and np.array_equal(out[-1], route[-1])


def test_the_pipeline_refines_by_default_and_not_when_told() -> None:
    from vastpath.pipeline import plan_corridor, plan_route, prepare_environment, stage_generators

    s = small_scenario()
    env = prepare_environment(s)
    g1, _ = stage_generators(s, 2)
    cp = plan_corridor(env, g1)
    on = plan_route(env, cp, np.random.default_rng(7))
    off = plan_route(env, cp, np.random.default_rng(7), refine=False)
    assert off.unrefined is None and not off.refined
    assert np.array_equal(on.unrefined, off.route)  # the same search, then the stage
    assert on.metrics["L_km"] <= off.metrics["L_km"] and on.terms["F"] <= off.terms["F"]
    default = plan(s, rng=2)
    assert default.to_json_dict()["refine"]["on"] is True
    assert default.route_from in ("layer 2", "complete finder")
    assert default.terms["F"] <= plan(s, rng=2, refine=False).terms["F"] + 1e-12
    s.planner.route.refine = False
    assert np.array_equal(plan(s, rng=2).route, plan(s, rng=2, refine=False).route)


def test_a_right_angle_in_open_ground_is_spread_over_a_fillet() -> None:
    from vastpath.refine import fillet_track, ground_blockers, overflown

    lim = limits()
    blockers = ground_blockers(lim, overflown(lim))
    track = np.array([[-10.0, 0.0], [0.0, 0.0], [0.0, 10.0]])
    spread = math.radians(15.0)
    out = fillet_track(track, blockers, spread, 2.0)
    turns = yaw_angles(np.column_stack([out, np.zeros(len(out))])[None])[0]
    assert turns.max() <= spread + 1e-12
    assert turns.sum() == pytest.approx(math.pi / 2, abs=1e-12)  # the corner's whole turn
    # the arc of radius 2 km replaces 4 km of legs by a quarter circle
    length = float(np.hypot(*np.diff(out, axis=0).T).sum())
    chord_arc = 6 * 2 * 2.0 * math.sin(math.pi / 24)  # 6 chords of the quarter circle
    assert length == pytest.approx(20.0 - 4.0 + chord_arc, abs=1e-9)


def test_the_refined_profile_has_no_leg_of_no_length_and_exports(tmp_path):
    # paper, seed 3, 20 iterations each: the taut profile once ended with the target twice
    # (the corners' distance summed in other pieces than the samples'), a leg of no length
    # whose ground speed 0 the export then refused
    s = vastpath.load_scenario("paper")
    s.planner.heading.iterations = s.planner.route.iterations = 20
    env = pipeline.prepare_environment(s)
    gen_l1, gen_l2 = pipeline.stage_generators(s, 3)
    result = pipeline.plan_route(env, pipeline.plan_corridor(env, gen_l1), gen_l2, seed=3)
    legs = np.hypot(*np.diff(result.route[:, :2], axis=0).T)
    assert result.status == "safe" and legs.min() > DEGENERATE_KM
    assert vastpath.export(result, "qgc", tmp_path / "r.plan").exists()
