"""The wind vector in the environment, the endurance violation, plan.json's flight section and
the summary line, end to end on the small scenario."""

import json

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario

import vastpath
from vastpath import pipeline
from vastpath import scenario as sc
from vastpath.cli.plan_summary import flight_text
from vastpath.env.build import build_dataset
from vastpath.env.environment import prepare_environment
from vastpath.env.factors import FACTORS
from vastpath.env.fields import synthetic_field, wind_direction_deg
from vastpath.errors import InputError
from vastpath.flight import Flight, flight_energy_wh, flight_time_s
from vastpath.layer2.constraints import KINDS, Limits, check_route
from vastpath.planfile import read_plan_file


def with_wind(scenario, direction_deg, **uav):
    d = scenario.model_dump(mode="json", exclude_none=True)
    d["environment"]["wind"].update(direction_deg=direction_deg, direction_std_deg=0.0)
    d["uav"].update(uav)
    return sc.from_dict(d)


def test_paper_wind_speed_grid_is_the_synthetic_field_bit_for_bit():
    s = vastpath.load_scenario("paper")
    ds = build_dataset(s)
    x = ds["x"].values
    speed = synthetic_field(s.environment.wind, FACTORS["wind"], s.obstacles.wind_ms, x, x)
    assert np.array_equal(ds["wind"].values, speed)
    assert ds["wind"].dtype == speed.dtype
    np.testing.assert_allclose(np.hypot(ds["wind_u"], ds["wind_v"]), speed, atol=1e-12)


def test_synthetic_direction_is_seeded_smooth_and_settable():
    s = small_scenario()
    a, b = build_dataset(s), build_dataset(s)
    assert np.array_equal(a["wind_u"], b["wind_u"]) and np.array_equal(a["wind_v"], b["wind_v"])
    x = a["x"].values
    theta = wind_direction_deg(s.environment.wind, x, x)
    speed = a["wind"].values
    np.testing.assert_allclose(a["wind_u"], -speed * np.sin(np.radians(theta)), atol=1e-12)
    np.testing.assert_allclose(a["wind_v"], -speed * np.cos(np.radians(theta)), atol=1e-12)
    assert theta.mean() == pytest.approx(270.0) and theta.std() == pytest.approx(30.0)
    assert np.abs(np.diff(theta, axis=1)).max() < 10.0  # smooth: a few deg per 2 km cell
    fixed = build_dataset(with_wind(s, 90.0))
    speed = fixed["wind"].values
    np.testing.assert_allclose(fixed["wind_u"], -speed, atol=1e-12)  # from the east: u = -s
    np.testing.assert_allclose(fixed["wind_v"], 0.0, atol=1e-12)
    assert np.array_equal(fixed["wind"], a["wind"])  # the speed does not move


def test_a_direction_on_another_factor_is_refused():
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["environment"]["visibility"]["direction_deg"] = 10.0
    with pytest.raises(InputError) as err:
        build_dataset(sc.from_dict(d))
    assert err.value.field == "environment.visibility.direction_deg"


@pytest.mark.parametrize(
    ("uav", "field"),
    [
        ({"profile": "balloon"}, "uav.profile"),
        ({"mass_kg": -1.0}, "uav.mass_kg"),
        ({"reserve_fraction": 1.0}, "uav.reserve_fraction"),
        ({"propulsive_efficiency": 1.5}, "uav.propulsive_efficiency"),
        ({"usable_energy_wh": 100.0, "reserve_wh": 100.0}, "uav.reserve_wh"),
    ],
)
def test_bad_vehicle_fields_are_named(uav, field):
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["uav"].update(uav)
    with pytest.raises(InputError) as err:
        sc.from_dict(d)
    assert err.value.field == field


@pytest.fixture(scope="module")
def head_route():
    """A route planned in a wind from the east (a head wind: the start is west of the target)
    with no energy limit, and the environments of a head and a tail wind."""
    head, tail = (with_wind(small_scenario(), d) for d in (90.0, 270.0))
    result = vastpath.plan(head, method="direct-dbo", seed=0)
    return result, prepare_environment(head), prepare_environment(tail)


def test_wind_direction_does_not_change_the_search(head_route):
    result, _, _ = head_route
    tail = vastpath.plan(with_wind(small_scenario(), 270.0), method="direct-dbo", seed=0)
    assert np.array_equal(result.route, tail.route)


def test_head_wind_breaks_the_reserve_and_tail_wind_keeps_it(head_route):
    result, head_env, tail_env = head_route
    route = result.route
    e_head = flight_energy_wh(route[None], Flight.of(head_env.dataset, head_env.scenario.uav))[0]
    e_tail = flight_energy_wh(route[None], Flight.of(tail_env.dataset, tail_env.scenario.uav))[0]
    t_head = flight_time_s(route[None], Flight.of(head_env.dataset, head_env.scenario.uav))[0]
    t_tail = flight_time_s(route[None], Flight.of(tail_env.dataset, tail_env.scenario.uav))[0]
    assert t_tail < t_head and e_tail < e_head
    usable = 0.5 * (e_head + e_tail) / (1.0 - 0.2)  # the budget between the two
    for direction, broken in ((90.0, True), (270.0, False)):
        s = with_wind(small_scenario(), direction, usable_energy_wh=usable)
        violations = check_route(route, Limits.of(prepare_environment(s)))
        kinds = [v.kind for v in violations]
        assert ("endurance" in kinds) is broken
        if broken:
            (v,) = [v for v in violations if v.kind == "endurance"]
            assert v.value == pytest.approx(e_head) and v.limit == pytest.approx(0.8 * usable)
    assert "endurance" in KINDS


def test_a_head_wind_plan_is_unsafe_with_an_endurance_violation(head_route, tmp_path):
    result, head_env, _ = head_route
    need = flight_energy_wh(result.route[None], Flight.of(head_env.dataset, head_env.scenario.uav))
    s = with_wind(small_scenario(), 90.0, usable_energy_wh=float(need[0]) * 0.5)
    planned = vastpath.plan(s, method="direct-dbo", seed=0)
    assert planned.status == "unsafe"
    assert "endurance" in [v.kind for v in planned.violations]
    path = tmp_path / "plan.json"
    path.write_text(planned.to_json())
    plan = read_plan_file(path)
    assert plan.status == "unsafe"
    assert plan.flight.total.reserve_wh < 0.2 * float(need[0]) * 0.5


def test_plan_json_flight_section_and_summary(head_route, tmp_path):
    result, _, _ = head_route
    path = tmp_path / "plan.json"
    path.write_text(result.to_json())
    plan = read_plan_file(path)
    f = plan.flight
    assert f.profile == "fixed-wing" and f.cruise_air_speed_ms == 25.0  # the profile's default
    assert len(f.legs) == len(result.route) - 1
    assert sum(leg.time_s for leg in f.legs) == pytest.approx(f.total.time_s)
    assert sum(leg.energy_wh for leg in f.legs) == pytest.approx(f.total.energy_wh)
    assert f.total.reserve_wh is None  # no usable energy set
    for leg in f.legs:  # head wind from the east at the default speed: slower than the air
        assert leg.air_speed_ms == 25.0 and leg.wind_v_ms == pytest.approx(0.0, abs=1e-9)
    east = [leg for leg in f.legs if 45.0 < leg.heading_deg < 135.0]
    assert east and all(leg.ground_speed_ms < 25.0 for leg in east)
    keys = set(json.loads(path.read_text())["flight"]["legs"][0])
    assert keys == {"ground_speed_ms", "air_speed_ms", "heading_deg", "wind_u_ms", "wind_v_ms",
                    "time_s", "energy_wh"}  # fmt: skip
    text = flight_text(f.total.model_dump())
    assert text.endswith("Wh / no usable energy set") and " min / " in text
    assert flight_text({"time_s": 3725.0, "energy_wh": 812.4, "reserve_wh": 388.0}) == (
        "1 h 02 min / 812 Wh / 388 Wh left"
    )


def test_the_time_term_by_hand_in_a_uniform_wind():
    """A straight leg of L km against a uniform head wind w at air speed V takes L / (V - w):
    the time term reads it in hours; with the tail wind, L / (V + w)."""
    from vastpath.layer2.objective import RouteView
    from vastpath.layer2.terms import make_term

    base = small_scenario()
    for direction, sign in ((90.0, -1.0), (270.0, 1.0)):  # from the east: the head wind east
        s = with_wind(base, direction, cruise_speed_ms=20.0)
        d = s.model_dump(mode="json", exclude_none=True)
        d["environment"]["wind"].update(std=0.0, mean=8.0, features=[])
        env = prepare_environment(sc.from_dict(d))
        route = np.array([[-40.0, 0.0, 3000.0], [-10.0, 0.0, 3000.0]])
        view = RouteView(route[None], Limits.of(env), 30.0)
        hours = make_term("time", 1.0, {}).value(view)[0]
        assert hours == pytest.approx(30e3 / (20.0 + sign * 8.0) / 3600.0, rel=1e-9)


def test_the_time_term_trades_length_for_a_calm_lane():
    """A 15 m/s head wind along the straight line, calm 10 km north of it: with the time term,
    the direct search flies the longer way through the calm lane, and takes less time."""
    s = with_wind(small_scenario(), 90.0, cruise_speed_ms=20.0)
    d = s.model_dump(mode="json", exclude_none=True)
    d["airspace"] = {"start_km": [-40.0, 0.0], "radius_km": 45.0}
    d["environment"]["wind"].update(std=0.0, mean=8.0, features=[])
    d["environment"]["visibility"].update(std=0.0, mean=30.0, features=[])
    d["environment"]["elevation"].update(std=0.0, mean=200.0, features=[])
    d["planner"]["route"].update(iterations=60, population=20, waypoints_direct=4)
    plain = sc.from_dict(d)
    ds = build_dataset(plain)
    y = ds["y"].values[:, None] + 0.0 * ds["x"].values[None, :]
    speed = np.where(np.abs(y) < 8.0, 15.0, 0.0).astype(ds["wind"].dtype)
    ds["wind"] = ds["wind"].copy(data=speed)
    ds["wind_u"] = ds["wind_u"].copy(data=-speed)  # from the east
    ds["wind_v"] = ds["wind_v"].copy(data=np.zeros_like(speed))
    timed = sc.from_dict(d | {"planner": d["planner"] | {"route": d["planner"]["route"] | {
        "terms": [{"kind": "time", "weight": 1.0}]}}})  # fmt: skip
    runs = {}
    for name, scene in (("plain", plain), ("timed", timed)):
        env = prepare_environment(scene, ds)
        r = pipeline.plan(scene, "direct-amdbo", rng=0, environment=env, refine=False)
        hours = flight_time_s(r.route[None], Flight.of(env.dataset, scene.uav))[0] / 3600
        runs[name] = (r.metrics["L_km"], hours, np.abs(r.route[:, 1]).max())
    (l_plain, h_plain, y_plain), (l_timed, h_timed, y_timed) = runs["plain"], runs["timed"]
    assert l_timed > l_plain and h_timed < 0.7 * h_plain and y_timed > 8.0 > y_plain
