"""plan(): seeded, complete, checked end to end on a small scenario."""

import json

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import pipeline
from vastpath.errors import InputError, PlanInfeasible
from vastpath.layer2.constraints import Limits
from vastpath.layer2.cost import RouteCost, Weights
from vastpath.layer2.geometry import straight_km
from vastpath.pipeline import plan


@pytest.fixture(scope="module")
def scene():
    return small_scenario()


@pytest.fixture(scope="module")
def two_layer(scene):
    return plan(scene, "two-layer", rng=3)


@pytest.fixture(scope="module")
def direct(scene):
    return plan(scene, "direct-dbo", rng=3)


def test_plan_is_seeded_deterministic(scene, two_layer):
    again = plan(scene, "two-layer", rng=3)
    assert np.array_equal(again.route, two_layer.route)
    assert np.array_equal(again.optimisation.history, two_layer.optimisation.history)
    assert again.heading.sequence.tolist() == two_layer.heading.sequence.tolist()
    other = plan(scene, "two-layer", rng=4)
    assert not np.array_equal(other.optimisation.history, two_layer.optimisation.history)


def test_route_runs_from_start_to_target_through_the_corridor(scene, two_layer):
    r = two_layer.route
    assert np.allclose(r[0, :2], [-90.0, 20.0]) and np.allclose(r[-1, :2], [0.0, 0.0])
    assert two_layer.decision_waypoints == len(two_layer.corridor) * 2
    searched = two_layer.searched
    assert len(searched) == two_layer.decision_waypoints + 2
    assert np.array_equal(searched[[0, -1]], r[[0, -1]])
    # each decision waypoint lies in its corridor slice (closed bounds), slices in order
    bounds = np.repeat(two_layer.corridor.bounds, 2, axis=0)
    xy = searched[1:-1, :2]
    rho = np.hypot(xy[:, 0], xy[:, 1])
    phi = np.mod(np.arctan2(xy[:, 1], xy[:, 0]), 2 * np.pi)
    assert np.all((bounds[:, 0] - 1e-9 <= rho) & (rho <= bounds[:, 1] + 1e-9))
    assert np.all((bounds[:, 2] - 1e-9 <= phi) & (phi <= bounds[:, 3] + 1e-9))
    assert np.all(np.diff(rho) < 0)
    # no decision waypoint within the approach radius of the target
    assert rho[-1] >= min(two_layer.env.vehicle.approach_km, 0.5 * bounds[-1, 1]) - 1e-9


def test_history_and_terms_agree_with_the_optimiser(two_layer):
    opt = two_layer.optimisation
    assert len(opt.history) == opt.nit == 15
    assert np.all(np.diff(opt.history) <= 0)
    assert np.all(np.diff(opt.history_nfev) > 0)
    assert opt.history[-1] == opt.f


def cost_of(result, routes, cylinders):
    """The cost terms of ``routes`` over ``cylinders``, recomputed from the environment."""
    env = result.env
    weights = Weights.from_settings(env.scenario.planner.route, straight_km(env.start, env.target))
    return RouteCost(env.start, env.target, Limits.of(env, cylinders), weights).terms(routes)


@pytest.mark.parametrize("result", ["two_layer", "direct"])
def test_terms_are_the_cost_of_the_returned_route(request, result):
    r = request.getfixturevalue(result)
    route = r.route
    # by hand: the 3D length (altitudes in m) over D, and Eq. 20 from the returned terms
    length = np.linalg.norm(np.diff(route * [1.0, 1.0, 1e-3], axis=0), axis=1).sum()
    d = np.linalg.norm((route[-1] - route[0]) * [1.0, 1.0, 1e-3])
    assert r.terms["length_km"] == pytest.approx(length)
    assert r.terms["F_l"] == pytest.approx(length / d)
    w1, w2, w3 = r.env.scenario.planner.route.weights
    weights = Weights.from_settings(r.env.scenario.planner.route, d)
    penalties = sum(r.terms[k] for k in ("penetration", "pitch_excess", "yaw_excess",
                                         "band_violation", "geofence", "coverage"))  # fmt: skip
    assert r.terms["F"] == pytest.approx(
        w1 * r.terms["F_l"] + weights.scale_smoothness * w2 * r.terms["F_e"]
        + weights.scale_safety * w3 * r.terms["F_s"] + weights.penalty * penalties
        + weights.scale_agl * r.terms["F_h"]
    )  # fmt: skip
    # every term is that of the returned route over every cylinder
    again = cost_of(r, route[None], r.env.cylinders)
    assert r.terms == pytest.approx({k: float(v[0]) for k, v in again.items()})


@pytest.mark.parametrize("result", ["two_layer", "direct"])
def test_the_optimisers_best_is_the_cost_of_the_searched_route(request, result):
    r = request.getfixturevalue(result)
    cylinders = r.env.cylinders  # the direct methods search over every cylinder
    if r.corridor is not None:  # the two-layer search, over those near its corridor
        lo, hi = r.corridor.box(r.env.start)
        cylinders = cylinders.near_box(lo, hi, margin_km=r.env.vehicle.safety_km)
    assert len(cylinders) < len(r.env.cylinders) or r.corridor is None
    assert cost_of(r, r.searched[None], cylinders)["F"][0] == pytest.approx(r.optimisation.f)
    # a route the repair leaves as searched keeps F = the optimiser's best: costed as the
    # returned route is (over every cylinder), the searched route costs exactly that (both
    # plans here are repaired, so this holds on the searched route rather than on `terms`)
    assert cost_of(r, r.searched[None], r.env.cylinders)["F"][0] == pytest.approx(r.optimisation.f)
    if not r.repaired:
        assert r.terms["F"] == pytest.approx(r.optimisation.f)


def test_no_route_dips_below_the_band(two_layer):
    assert not [v for v in two_layer.violations if v.kind == "band" and "below" in v.detail]


def test_plan_json_layout(two_layer):
    data = json.loads(json.dumps(two_layer.to_json_dict()))
    assert data["method"] == "two-layer" and data["seed"] == 3
    assert data["status"] == ("safe" if not two_layer.violations else "unsafe")
    assert data["status"] == two_layer.status and data["status_reason"]
    assert set(data["waypoints"][0]) == {"x_km", "y_km", "alt_m", "ground_m", "agl_m"}
    for wp in data["waypoints"]:  # AGL beside AMSL, over the terrain under the waypoint
        assert wp["agl_m"] == pytest.approx(wp["alt_m"] - wp["ground_m"])
        assert wp["ground_m"] == pytest.approx(float(two_layer.env.terrain(wp["x_km"], wp["y_km"])))
    assert set(data["metrics"]) >= {"L_km", "H_m", "T", "Df_km", "cost"}
    assert set(data["timings_s"]) >= {"layer1", "layer2", "total"}
    assert isinstance(data["violations"], list)
    assert len(data["history"]["best_cost"]) == 15
    assert data["heading"]["sequence"] == two_layer.heading.sequence.tolist()


@pytest.mark.parametrize("method", ["direct-amdbo", "direct-dbo"])
def test_direct_baselines(scene, method):
    res = plan(scene, method, rng=1)
    assert res.optimiser == method.removeprefix("direct-")
    assert res.decision_waypoints == 6 and res.heading is None
    assert res.optimisation.nit == 15


def test_equal_evaluations_budget(scene):
    res = plan(scene, "direct-dbo", rng=1, max_evals=100)
    assert res.optimisation.nfev <= 100


def test_geo_referenced_plan_has_lat_lon():
    res = plan(small_scenario(target_latlon=[30.0, 90.0]), "direct-dbo", rng=0)
    wp = res.to_json_dict()["waypoints"]
    assert wp[-1]["lat"] == pytest.approx(30.0) and wp[-1]["lon"] == pytest.approx(90.0)


def test_start_below_the_terrain_is_an_input_error():
    with pytest.raises(InputError, match="below the terrain") as err:
        plan(small_scenario(start_alt_m=-50.0), "direct-dbo", rng=0)
    assert err.value.field == "airspace.start_alt_m"


def test_start_inside_an_obstacle_is_infeasible():
    s = small_scenario()
    d = s.model_dump(mode="json", exclude_none=True)
    # a visibility hole of 0.1 km right on the start
    d["environment"]["visibility"]["features"] = [
        {"range_km": 92.2, "bearing_deg": 282.5, "arc_deg": 10.0, "width_km": 6.0, "value": 0.1}
    ]
    with pytest.raises(PlanInfeasible, match=r"^the start lies inside obstacle \d+ \(visibility"):
        plan(type(s).model_validate(d), "two-layer", rng=0)


def test_unknown_method_is_an_input_error(scene):
    with pytest.raises(InputError, match="unknown planner"):
        plan(scene, "straight-line")


def test_the_stages_called_alone_draw_as_plan_does():
    # without a generator, each stage draws from its child of the scenario's seed (with an int,
    # of that seed), so the stages one by one give plan()'s corridor, route and recorded seed
    s = small_scenario()
    s.planner.route.iterations = 10
    env = pipeline.prepare_environment(s)
    for rng in (None, 5):
        whole = pipeline.plan(s, rng=rng, environment=env, refine=False)
        cp = pipeline.plan_corridor(env, rng)
        alone = pipeline.plan_route(env, cp, rng, refine=False)
        assert np.array_equal(cp.heading.sequence, whole.corridor_plan.heading.sequence)
        assert np.array_equal(alone.route, whole.route)
        assert alone.seed == whole.seed == (s.planner.seed if rng is None else rng)
    other = pipeline.plan_route(env, cp, 6, refine=False)
    assert not np.array_equal(other.route, alone.route)  # the seed does reach the search
