"""A complete ground-station file: the scenario's cruise speed, per-leg speed changes, the end
item, rally points and the notes on what a format cannot carry; read back by pymavlink and
checked against QGroundControl's loader rules (RallyPointController: version 2, ``points`` of
``[lat, lon, alt]`` relative to home; MissionItem: 7 params, a frame, a command)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from pymavlink import mavutil
from tests.exports.test_export import TARGET, ground_plan, wpl_items

from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.exports import ExportWarning, export_plan

MAV = mavutil.mavlink


def qgc(plan: dict, tmp_path, **options) -> dict:
    return json.loads(export_plan(plan, "qgc", tmp_path / "m.plan", **options).read_text())


def test_cruise_speed_is_the_plans_unless_given(tmp_path):
    plan = ground_plan() | {"vehicle": {"cruise_speed_ms": 18.0}}
    assert qgc(plan, tmp_path)["mission"]["cruiseSpeed"] == 18.0
    assert qgc(plan, tmp_path, cruise_speed_ms=12.5)["mission"]["cruiseSpeed"] == 12.5
    assert qgc(ground_plan(), tmp_path)["mission"]["cruiseSpeed"] == 25.0  # neither gives one
    # WPL has no cruise field: one ground-speed change before the first leg
    for options, speed in (({}, 18.0), ({"cruise_speed_ms": 12.5}, 12.5)):
        items = wpl_items(export_plan(plan, "wpl", tmp_path / "c.waypoints", **options))
        changes = [it for it in items if it.command == MAV.MAV_CMD_DO_CHANGE_SPEED]
        assert [(it.seq, it.param1, it.param2) for it in changes] == [(2, 1.0, speed)]
    items = wpl_items(export_plan(ground_plan(), "wpl", tmp_path / "n.waypoints"))
    assert MAV.MAV_CMD_DO_CHANGE_SPEED not in [it.command for it in items]


@pytest.mark.parametrize(
    ("end", "vehicle", "command"),
    [("return", "fixed-wing", MAV.MAV_CMD_NAV_RETURN_TO_LAUNCH),
     ("land", "fixed-wing", MAV.MAV_CMD_NAV_LAND), ("land", "vtol", MAV.MAV_CMD_NAV_VTOL_LAND),
     ("loiter", "multirotor", MAV.MAV_CMD_NAV_LOITER_UNLIM)],
)  # fmt: skip
def test_the_end_item_in_both_mavlink_formats(tmp_path, end, vehicle, command):
    plan = ground_plan()
    target = plan["waypoints"][-1]
    last = qgc(plan, tmp_path, end=end, vehicle=vehicle)["mission"]["items"][-1]
    assert last["command"] == command and len(last["params"]) == 7
    item = wpl_items(export_plan(plan, "wpl", tmp_path / "m.waypoints", end=end,
                                 vehicle=vehicle))[-1]  # fmt: skip
    assert item.command == command and item.seq == len(plan["waypoints"]) + 1
    if end == "return":
        assert last["frame"] == item.frame == MAV.MAV_FRAME_MISSION
        return
    assert item.x == pytest.approx(target["lat"], abs=1e-7)
    assert item.y == pytest.approx(target["lon"], abs=1e-7)
    # land on the ground under the target, loiter at the target's altitude (both AMSL here)
    expected = target["ground_m"] if end == "land" else target["alt_m"]
    assert item.z == pytest.approx(expected, abs=1e-3) and last["params"][6] == pytest.approx(
        expected
    )
    with pytest.raises(InputError, match=r"^end: "):
        qgc(plan, tmp_path, end="crash")


def test_leg_speeds_become_speed_changes_where_they_change(tmp_path):
    plan = ground_plan()  # 6 waypoints, 5 legs
    speeds = [20.0, 20.0, 15.0, 15.0, 22.0]
    plan["flight"] = {"legs": [{"ground_speed_ms": v} for v in speeds]}
    items = wpl_items(export_plan(plan, "wpl", tmp_path / "s.waypoints"))[1:]
    commands = [it.command for it in items]
    change, wp = MAV.MAV_CMD_DO_CHANGE_SPEED, MAV.MAV_CMD_NAV_WAYPOINT
    takeoff, rtl = MAV.MAV_CMD_NAV_TAKEOFF, MAV.MAV_CMD_NAV_RETURN_TO_LAUNCH
    # before leg 0 (to waypoint 1), leg 2 (to waypoint 3) and leg 4 (to waypoint 5)
    assert commands == [takeoff, change, wp, wp, change, wp, wp, change, wp, rtl]
    changes = [it for it in items if it.command == change]
    assert [(it.param1, it.param2, it.param3) for it in changes] == [
        (1.0, 20.0, -1.0), (1.0, 15.0, -1.0), (1.0, 22.0, -1.0)]  # fmt: skip
    assert [it.seq for it in items] == list(range(1, len(items) + 1))
    mission = qgc(plan, tmp_path)["mission"]
    for item in mission["items"]:  # QGroundControl's SimpleItem keys (MissionItem::load)
        assert {"type", "autoContinue", "command", "doJumpId", "frame", "params"} <= set(item)
        assert item["type"] == "SimpleItem" and len(item["params"]) == 7
    assert [it["command"] for it in mission["items"]] == commands
    assert [it["doJumpId"] for it in mission["items"]] == list(range(1, len(items) + 1))
    # no section: no speed change; a wrong count names the field
    assert change not in [it.command for it in wpl_items(
        export_plan(ground_plan(), "wpl", tmp_path / "n.waypoints"))]  # fmt: skip
    plan["flight"]["legs"] = plan["flight"]["legs"][:3]
    with pytest.raises(InputError, match=r"plan\.flight\.legs"):
        qgc(plan, tmp_path)


def test_a_leg_of_no_horizontal_length_keeps_the_speed_before_it(tmp_path):
    # the flight model gives 0 m/s to a climb in place: no speed change to 0 is written, the
    # leg keeps its neighbour's speed (the first leg, the next one's); a negative one is an error
    plan = ground_plan()  # 5 legs
    plan["flight"] = {"legs": [{"ground_speed_ms": v} for v in [0.0, 20.0, 0.0, 15.0, 15.0]]}
    items = wpl_items(export_plan(plan, "wpl", tmp_path / "z.waypoints"))[1:]
    changes = [it.param2 for it in items if it.command == MAV.MAV_CMD_DO_CHANGE_SPEED]
    assert changes == [20.0, 15.0]  # before leg 0 (as leg 1) and before leg 3
    plan["flight"]["legs"][2]["ground_speed_ms"] = -1.0
    with pytest.raises(InputError, match=r"legs\[2\]\.ground_speed_ms: must not be negative"):
        qgc(plan, tmp_path)


def test_rally_points_relative_to_home_as_qgroundcontrol_loads_them(tmp_path):
    plan = ground_plan()  # home: the ground under the start, 120 m
    plan["rally"] = [{"x_km": -40.0, "y_km": 5.0, "alt_m": 700.0},
                     {"x_km": -10.0, "y_km": -2.0, "lat": 49.15, "lon": -124.08}]  # fmt: skip
    rally = qgc(plan, tmp_path)["rallyPoints"]
    assert rally["version"] == 2 and isinstance(rally["points"], list)
    assert all(len(p) == 3 and all(isinstance(v, float) for v in p) for p in rally["points"])
    lat, lon = Frame(*TARGET).to_latlon(np.array([-40.0]), np.array([5.0]))
    first, second = rally["points"]
    assert first == pytest.approx([lat[0], lon[0], 700.0 - 120.0], abs=1e-9)
    start_alt = plan["waypoints"][0]["alt_m"]  # no alt_m: the start's altitude
    assert second == pytest.approx([49.15, -124.08, start_alt - 120.0])
    with pytest.warns(ExportWarning, match="2 rally points not carried"):
        export_plan(plan, "wpl", tmp_path / "r.waypoints")


def test_zone_floors_and_ceilings_warn_and_are_noted_in_the_plan(tmp_path):
    plan = ground_plan()
    plan["zones"] = [
        {"name": "tower", "kind": "cylinder", "center_km": [-30.0, 20.0], "radius_m": 800.0,
         "floor_m": None, "ceiling_m": 400.0},
        {"name": "range", "kind": "polygon", "vertices_km": [[-5, 5], [-3, 5], [-3, 7]]},
    ]  # fmt: skip
    with pytest.warns(ExportWarning, match=r"'tower' \(ground to 400 m AMSL\)") as caught:
        data = qgc(plan, tmp_path)
    assert len(caught) == 1  # the polygon has no slab: nothing lost
    (note,) = data["vastpath"]["notes"]
    assert "tower" in note and "range" not in note
    assert len(data["geoFence"]["circles"]) == 1 and len(data["geoFence"]["polygons"]) == 1
    with pytest.warns(ExportWarning, match="2 zones"):
        export_plan(plan, "wpl", tmp_path / "z.waypoints", allow_synthetic=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing to note without zones
        qgc(ground_plan(), tmp_path)


def test_cli_export_end_option_and_the_warning_on_stderr(tmp_path, run_cli):
    plan = ground_plan()
    plan["zones"] = [{"name": "tower", "kind": "cylinder", "center_km": [-30.0, 20.0],
                      "radius_m": 800.0, "ceiling_m": 400.0}]  # fmt: skip
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    proc = run_cli("export", str(path), "-f", "qgc", "--end", "land")
    assert proc.returncode == 0, proc.stderr
    assert "warning: QGroundControl geofences have no altitude" in proc.stderr
    items = json.loads((tmp_path / "plan.plan").read_text())["mission"]["items"]
    assert items[-1]["command"] == MAV.MAV_CMD_NAV_LAND
    proc = run_cli("export", str(path), "-f", "qgc", "--end", "crash")
    assert proc.returncode == 2 and "--end" in proc.stderr


@pytest.mark.parametrize(
    ("point", "ok"),
    [({"lat": 49.0, "lon": -124.0}, True), ({"x_km": 1.0, "y_km": 2.0, "alt_m": 50.0}, True),
     ({"lat": 49.0}, False), ({"lat": 49.0, "lon": -124.0, "x_km": 1.0}, False),
     ({"alt_m": 50.0}, False)],
)  # fmt: skip
def test_a_scenario_rally_point_is_lat_lon_or_local_km(point, ok):
    from pydantic import ValidationError

    from vastpath.scenario import RallyPoint

    if ok:
        RallyPoint.model_validate(point)
    else:
        with pytest.raises(ValidationError, match="rally point"):
            RallyPoint.model_validate(point)
