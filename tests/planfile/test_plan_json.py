"""A real plan's plan.json: its constraints are the environment's, older files still read,
hand-damaged files name the field."""

from __future__ import annotations

import copy
import dataclasses
import json

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import small_scenario
from tests.planfile.test_round_trip import assert_same_cylinders, assert_same_prisms

from vastpath import scenario as sc
from vastpath.env.obstacles import Cylinders
from vastpath.errors import InputError
from vastpath.layer2.constraints import Limits, check_route
from vastpath.pipeline import plan
from vastpath.planfile import (
    FORMAT_VERSION,
    MAX_WAYPOINTS,
    constraints,
    plan_document,
    plan_file_of,
    read_plan_file,
)
from vastpath.planfile.zones import ZONE

TOWER = {"name": "tower", "kind": "cylinder", "center_km": [-45.0, 10.0], "radius_m": 4321.5,
         "floor_m": 812.25, "ceiling_m": 4100.0}  # fmt: skip
RANGE = {"name": "range", "kind": "polygon", "margin_m": 1234.5,
         "vertices_km": [[-25.0, 0.0], [-15.0, 0.3], [-15.0, 10.0], [-25.0, 10.0]]}  # fmt: skip
RALLY = {"x_km": -30.0, "y_km": 12.5, "alt_m": 900.0}
BOW_TIE = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]  # a ring that crosses itself
FENCE = {"vertices_km": [[-95.0, -10.0], [5.0, -10.0], [5.0, 30.0], [-95.0, 30.0]]}


@pytest.fixture(scope="module")
def result():
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["uav"] = d.get("uav", {}) | {"cruise_speed_ms": 18.0}
    scenario = d | {"zones": [TOWER, RANGE], "geofence": FENCE, "rally": [RALLY]}
    return plan(sc.from_dict(scenario), rng=5)


@pytest.fixture
def written(result, tmp_path):
    """The plan.json of ``result``, as data, and a writer of damaged copies."""
    data = json.loads(result.to_json())

    def write(damaged: dict) -> str:
        """``damaged`` as JSON; an infinite number as 1e400 (valid JSON, read as inf)."""
        path = tmp_path / "plan.json"
        path.write_text(json.dumps(damaged).replace("Infinity", "1e400"))
        return str(path)

    return data, write


def test_the_plan_file_rebuilds_the_environments_constraints_exactly(result, tmp_path):
    path = tmp_path / "plan.json"
    path.write_text(result.to_json())
    document = read_plan_file(path)
    assert document.format_version == FORMAT_VERSION
    rebuilt = constraints(document)
    env = result.env
    assert_same_cylinders(rebuilt.cylinders, env.cylinders.select(env.cylinders.cause == ZONE))
    assert_same_prisms(rebuilt.prisms, env.prisms)
    assert_same_prisms(rebuilt.geofence.prism, env.geofence.prism)
    assert rebuilt.cylinders.bottom_m.tolist() == [812.25]  # the floor and ceiling as given
    assert rebuilt.cylinders.top_m.tolist() == [4100.0]
    assert rebuilt.prisms.margin_km.tolist() == [1.2345]
    # the checks against what the plan says are the checks of the plan
    mask = env.cylinders.select(env.cylinders.cause != ZONE)
    same = dataclasses.replace(env, cylinders=Cylinders.concat(mask, rebuilt.cylinders),
                               prisms=rebuilt.prisms, geofence=rebuilt.geofence)  # fmt: skip
    assert check_route(result.route, Limits.of(same)) == result.violations
    assert document.route().tobytes() == result.route.tobytes()


def test_the_plan_file_carries_the_cruise_speed_and_the_rally_points(result):
    data = json.loads(result.to_json())
    assert data["vehicle"] == {"cruise_speed_ms": 18.0}
    (rally,) = data["rally"]
    assert (rally["x_km"], rally["y_km"], rally["alt_m"]) == (-30.0, 12.5, 900.0)
    assert ("lat" in rally) == (result.env.frame is not None)


def test_the_written_file_is_the_model_of_it(result, written):
    data, _ = written
    assert plan_document(result).to_json_dict() == data
    assert data["zones"][0] == TOWER | {"margin_m": None}
    assert data["zones"][1] == RANGE | {"floor_m": None, "ceiling_m": None}
    assert data["geofence_km"] == FENCE["vertices_km"]


def test_a_replans_added_zones_are_written_and_rebuilt(result):
    from vastpath import scenario as sc
    from vastpath.replanning import Update, apply_updates

    zones = (sc.Zone(name="storm", center_km=(-60.0, 12.0), radius_m=2500.0, ceiling_m=3000.0),
             sc.Zone(center_km=(-30.0, -4.0), radius_m=1750.0))  # fmt: skip
    env, _ = apply_updates(result.env, [Update(zones=zones)])
    document = plan_document(dataclasses.replace(result, env=env))
    data = json.loads(json.dumps(document.to_json_dict()))
    added = [z for z in data["zones"] if z.get("center_km") in ([-60.0, 12.0], [-30.0, -4.0])]
    assert [z["ceiling_m"] for z in added] == [3000.0, None]
    rebuilt = constraints(plan_file_of(data)).cylinders
    assert_same_cylinders(rebuilt, env.cylinders.select(env.cylinders.cause == ZONE))


def test_a_file_of_version_1_still_reads(written):
    data, write = written
    old = copy.deepcopy(data)
    del old["format_version"]
    for zone in old["zones"]:  # version 1 wrote no slab and no margin
        for key in ("floor_m", "ceiling_m", "margin_m"):
            del zone[key]
    old["heading"]["blocked_impassable"] = old["heading"].pop("impassable")
    document = read_plan_file(write(old))
    assert document.format_version == 1
    rebuilt = constraints(document)
    assert rebuilt.cylinders.bottom_m.tolist() == [-np.inf]  # none recorded: from the ground
    assert np.isnan(rebuilt.prisms.margin_km).all()  # none recorded: the planner's S
    assert document.heading.impassable == data["heading"]["impassable"]


def damaged(data: dict, path: tuple, value) -> dict:
    out = copy.deepcopy(data)
    where = out
    for key in path[:-1]:
        where = where[key]
    where[path[-1]] = value
    return out


@pytest.mark.parametrize(
    ("path", "value", "field"),
    [
        (("heading", "sequence"), ["3", "4"], "plan.heading.sequence[0]"),
        (("heading", "sequence", 1), -2, "plan.heading.sequence[1]"),
        (("heading", "sequence", 0), 2.0, "plan.heading.sequence[0]"),
        (("heading",), 7, "plan.heading"),
        (("heading", "impassable"), [1, 10**12], "plan.heading.impassable[1]"),
        (("waypoints", 1, "alt_m"), 1e400, "plan.waypoints[1].alt_m"),
        (("metrics", "L_km"), 1e400, "plan.metrics.L_km"),
        (("history", "best_cost", 0), -1e400, "plan.history.best_cost[0]"),
        (("zones", 0, "radius_m"), 1e400, "plan.zones[0].radius_m"),
        (("zones", 1, "vertices_km", 2), [1e400, 0.0], "plan.zones[1].vertices_km[2][0]"),
        (("geofence_km", 0, 1), "east", "plan.geofence_km[0][1]"),
        (("geofence_km",), BOW_TIE, "plan.geofence_km"),
        (("zones", 1, "vertices_km"), BOW_TIE, "plan.zones[1].vertices_km"),
        (("decision_waypoints",), True, "plan.decision_waypoints"),
        (("seed",), -1, "plan.seed"),
        (("format_version",), 3, "plan.format_version"),
        (("surprise",), 1, "plan.surprise"),
        (("zones", 0, "colour"), "red", "plan.zones[0].colour"),
    ],
)
def test_hand_damaged_files_name_the_field(written, path, value, field):
    data, write = written
    with pytest.raises(InputError) as err:
        read_plan_file(write(damaged(data, path, value)))
    assert err.value.field.endswith(": " + field), str(err.value)


def test_non_finite_literals_and_too_many_waypoints_are_refused(written):
    data, write = written
    path = write(data)
    text = open(path).read()
    for literal in ("NaN", "Infinity", "-Infinity"):
        with open(path, "w") as f:
            f.write(text.replace('"best_f": ', f'"best_f": {literal}, "x": ', 1))
        with pytest.raises(InputError, match=literal) as err:
            read_plan_file(path)
        assert err.value.field == path
    many = dict(data, waypoints=[data["waypoints"][0]] * (MAX_WAYPOINTS + 1))
    with pytest.raises(InputError, match=str(MAX_WAYPOINTS)) as err:
        read_plan_file(write(many))
    assert err.value.field.endswith("plan.waypoints")


def test_a_version_2_file_must_be_complete(written):
    data, write = written
    with pytest.raises(InputError) as err:
        read_plan_file(write({k: v for k, v in data.items() if k != "status"}))
    assert err.value.field.endswith("plan.status")


def test_an_index_beyond_the_scenarios_map_names_its_field(result, written):
    from vastpath.replanning import plan_from_json

    data, _ = written
    n = result.prob_map.n_subregions
    for key in ("sequence", "impassable"):
        bad = damaged(data, ("heading", key), [0, n])
        with pytest.raises(InputError) as err:
            plan_from_json(result.env, bad)
        assert err.value.field == f"plan.heading.{key}[1]"
