"""GeoRoute exports read back by independent readers: pymavlink, ElementTree, JSON structure."""

from __future__ import annotations

import json
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink import mavwp

from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.exports import SUFFIXES, ExportWarning, export_plan
from vastpath.exports.georoute import georoute_from_plan

TARGET = (49.165, -123.94)


def geo_plan(n: int = 6) -> dict:
    frame = Frame(*TARGET)
    x = np.linspace(-80.7, 0.0, n)
    y = np.linspace(15.6, 0.0, n) + 3.0 * np.sin(np.linspace(0, np.pi, n))
    lat, lon = frame.to_latlon(x, y)
    alt = 400.0 + 250.0 * np.sin(np.linspace(0, np.pi, n))
    wps = [
        {"x_km": float(a), "y_km": float(b), "alt_m": float(c), "lat": float(d), "lon": float(e)}
        for a, b, c, d, e in zip(x, y, alt, lat, lon, strict=True)
    ]
    return {"method": "two-layer", "seed": 0, "status": "safe", "status_reason": "",
            "waypoints": wps, "metrics": {}, "violations": []}  # fmt: skip


def local_plan() -> dict:
    plan = geo_plan()
    for wp in plan["waypoints"]:
        del wp["lat"], wp["lon"]
    return plan


def wpl_items(path) -> list:
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(path))
    return [loader.wp(i) for i in range(n)]


@pytest.mark.parametrize(("altitude", "frame", "offset"), [("amsl", 0, 0.0), ("relative", 3, 150)])
def test_wpl_round_trips_through_pymavlink(tmp_path, altitude, frame, offset):
    plan = geo_plan()
    path = export_plan(plan, "wpl", tmp_path / "m.waypoints", altitude=altitude, home_alt_m=150)
    items = wpl_items(path)
    wps = plan["waypoints"]
    assert len(items) == len(wps) + 2  # home, the waypoints, return to launch
    assert (items[-1].command, items[-1].frame) == (20, 2)
    home = items[0]
    assert (home.seq, home.frame, home.command, home.current) == (0, 0, 16, 1)
    assert home.z == pytest.approx(150.0, abs=0.01)
    for k, (item, wp) in enumerate(zip(items[1:-1], wps, strict=True), start=1):
        assert item.seq == k and item.frame == frame and item.autocontinue == 1
        assert item.command == (22 if k == 1 else 16)
        assert np.isnan(item.param4)  # yaw: keep the current heading
        assert abs(item.x - wp["lat"]) < 1e-7 and abs(item.y - wp["lon"]) < 1e-7
        assert abs(item.z - (wp["alt_m"] - offset)) < 0.01


@settings(max_examples=25, deadline=None, derandomize=True)
@given(
    st.lists(
        st.tuples(st.floats(-89.9, 89.9), st.floats(-179.9, 179.9), st.floats(-400.0, 9000.0)),
        min_size=2,
        max_size=12,
    )
)
def test_wpl_round_trip_holds_for_any_waypoints(tmp_path_factory, points):
    wps = [{"x_km": 0.0, "y_km": 0.0, "alt_m": a, "lat": la, "lon": lo} for la, lo, a in points]
    plan = {"waypoints": wps, "violations": []}
    path = export_plan(plan, "wpl", tmp_path_factory.mktemp("w") / "m.waypoints")
    for item, (la, lo, a) in zip(wpl_items(path)[1:-1], points, strict=True):
        assert abs(item.x - la) < 1e-7 and abs(item.y - lo) < 1e-7 and abs(item.z - a) < 0.01


def test_qgc_plan_has_the_plan_file_structure(tmp_path):
    plan = geo_plan()
    data = json.loads(export_plan(plan, "qgc", tmp_path / "m.plan", home_alt_m=120.0).read_text())
    assert data["fileType"] == "Plan" and data["version"] == 1
    assert isinstance(data["groundStation"], str)
    assert data["geoFence"] == {"circles": [], "polygons": [], "version": 2}
    assert data["rallyPoints"] == {"points": [], "version": 2}
    mission = data["mission"]
    assert mission["version"] == 2
    for key in ("firmwareType", "vehicleType", "cruiseSpeed", "hoverSpeed"):
        assert isinstance(mission[key], int | float)
    wps = plan["waypoints"]
    assert mission["plannedHomePosition"] == pytest.approx([wps[0]["lat"], wps[0]["lon"], 120.0])
    *items, end = mission["items"]
    assert (end["command"], end["frame"], end["doJumpId"]) == (20, 2, len(wps) + 1)
    assert [it["command"] for it in items] == [22] + [16] * (len(wps) - 1)
    assert [it["doJumpId"] for it in items] == list(range(1, len(wps) + 1))
    for it, wp in zip(items, wps, strict=True):
        assert it["type"] == "SimpleItem" and it["autoContinue"] is True and it["frame"] == 0
        assert len(it["params"]) == 7
        assert it["params"][4:] == pytest.approx([wp["lat"], wp["lon"], wp["alt_m"]])


def test_kml_parses_and_holds_the_route_at_absolute_altitude(tmp_path):
    plan = geo_plan()
    root = ET.parse(export_plan(plan, "kml", tmp_path / "m.kml")).getroot()
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    assert root.tag == "{http://www.opengis.net/kml/2.2}kml"
    line = root.find(".//k:LineString", ns)
    assert line.find("k:altitudeMode", ns).text == "absolute"
    coords = [tuple(map(float, c.split(","))) for c in line.find("k:coordinates", ns).text.split()]
    points = root.findall(".//k:Point/k:coordinates", ns)
    assert len(coords) == len(points) == len(plan["waypoints"])
    for (lon, lat, alt), wp in zip(coords, plan["waypoints"], strict=True):
        assert abs(lon - wp["lon"]) < 1e-8 and abs(lat - wp["lat"]) < 1e-8
        assert abs(alt - wp["alt_m"]) < 1e-3


def check_geojson(data: dict) -> None:
    """RFC 7946 structure: FeatureCollection of Features with valid geometries and positions."""
    assert data["type"] == "FeatureCollection" and isinstance(data["features"], list)
    for feature in data["features"]:
        assert feature["type"] == "Feature" and isinstance(feature["properties"], dict)
        geom = feature["geometry"]
        positions = {"Point": [geom["coordinates"]], "LineString": geom["coordinates"]}[
            geom["type"]
        ]
        if geom["type"] == "LineString":
            assert len(positions) >= 2
        for pos in positions:
            assert len(pos) == 3 and all(isinstance(v, float) for v in pos)
            assert -180 <= pos[0] <= 180 and -90 <= pos[1] <= 90


def test_geojson_is_rfc7946_lon_lat_alt(tmp_path):
    plan = geo_plan()
    data = json.loads(export_plan(plan, "geojson", tmp_path / "m.geojson").read_text())
    check_geojson(data)
    line, *points = data["features"]
    assert line["geometry"]["type"] == "LineString"
    expected = [[wp["lon"], wp["lat"], wp["alt_m"]] for wp in plan["waypoints"]]
    assert line["geometry"]["coordinates"] == expected
    assert [p["geometry"]["coordinates"] for p in points] == expected
    assert [p["properties"]["role"] for p in points][::5] == ["start", "target"]


def test_local_plan_needs_an_origin_and_then_puts_the_target_there():
    with pytest.raises(InputError, match="give `origin`"):
        georoute_from_plan(local_plan())
    mission = georoute_from_plan(local_plan(), origin=TARGET)
    geo = geo_plan()["waypoints"]
    np.testing.assert_allclose(mission.lat, [wp["lat"] for wp in geo], atol=1e-9)
    np.testing.assert_allclose(mission.lon, [wp["lon"] for wp in geo], atol=1e-9)
    assert (mission.lat[-1], mission.lon[-1]) == pytest.approx(TARGET)


def test_relative_altitudes_need_the_home_ground_altitude(tmp_path):
    with pytest.raises(InputError, match="give `home_alt_m`"):
        export_plan(geo_plan(), "qgc", tmp_path / "m.plan", altitude="relative")
    with pytest.raises(InputError, match="above mean sea level only"):
        export_plan(geo_plan(), "kml", tmp_path / "m.kml", altitude="relative", home_alt_m=0)
    assert not list(tmp_path.iterdir())


def test_cli_export_writes_each_format_and_rejects_bad_input(tmp_path, run_cli):
    plan_path = tmp_path / "plan.json"
    plan_path.write_text(json.dumps(geo_plan()))
    for fmt, suffix in (("geojson", ".geojson"), ("kml", ".kml"), ("qgc", ".plan"),
                        ("wpl", ".waypoints")):  # fmt: skip
        proc = run_cli("export", str(plan_path), "--format", fmt)
        assert proc.returncode == 0, proc.stderr
        assert plan_path.with_suffix(suffix).stat().st_size > 0
    local = tmp_path / "local.json"
    local.write_text(json.dumps(local_plan()))
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    for args in ([str(local)], [str(bad)], [str(plan_path), "--format", "shp"],
                 [str(local), "--origin", "95,0"]):  # fmt: skip
        proc = run_cli("export", *args)
        assert proc.returncode == 2
        assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    proc = run_cli("export", str(local), "--origin", "49.165,-123.94", "-f", "wpl", "-o",
                   str(tmp_path / "o.waypoints"))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert wpl_items(tmp_path / "o.waypoints")[-2].x == pytest.approx(TARGET[0], abs=1e-7)


# --------------------------------------------------------------------------- home is the ground


def ground_plan(terrain: str | None = "raster") -> dict:
    """``geo_plan`` with the ground under every waypoint, as ``vastpath plan`` writes it."""
    plan = geo_plan()
    for i, wp in enumerate(plan["waypoints"]):
        wp["ground_m"] = 120.0 + 40.0 * i
        wp["agl_m"] = wp["alt_m"] - wp["ground_m"]
    if terrain is not None:
        plan["terrain"] = terrain
    return plan


def test_home_is_the_ground_under_the_start_so_the_takeoff_climbs(tmp_path):
    plan = ground_plan()
    start = plan["waypoints"][0]
    qgc = json.loads(export_plan(plan, "qgc", tmp_path / "m.plan").read_text())["mission"]
    assert qgc["plannedHomePosition"] == pytest.approx([start["lat"], start["lon"], 120.0])
    takeoff = qgc["items"][0]
    assert takeoff["command"] == 22 and takeoff["params"][6] > qgc["plannedHomePosition"][2]
    home, first, *_ = wpl_items(export_plan(plan, "wpl", tmp_path / "m.waypoints"))
    assert (home.frame, home.z) == (0, pytest.approx(120.0, abs=1e-3))
    assert first.command == 22 and first.z - home.z == pytest.approx(start["agl_m"], abs=1e-3)
    # a given home altitude still wins
    qgc = json.loads(export_plan(plan, "qgc", tmp_path / "h.plan", home_alt_m=99.0).read_text())
    assert qgc["mission"]["plannedHomePosition"][2] == 99.0


def test_relative_needs_no_home_alt_and_warns_below_home(tmp_path):
    plan = ground_plan()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning: the route stays above home
        items = wpl_items(export_plan(plan, "wpl", tmp_path / "r.waypoints", altitude="relative"))
    for item, wp in zip(items[1:-1], plan["waypoints"], strict=True):
        assert item.frame == 3 and item.z == pytest.approx(wp["alt_m"] - 120.0, abs=1e-3)
    plan["waypoints"][3]["alt_m"] = 100.0  # 20 m below the ground at home
    with pytest.warns(ExportWarning, match=r"-20\.0 m \(waypoint 3\)"):
        export_plan(plan, "qgc", tmp_path / "r.plan", altitude="relative")


def test_terrain_frame_is_mav_frame_global_terrain_alt_from_agl(tmp_path):
    plan = ground_plan()
    items = wpl_items(export_plan(plan, "wpl", tmp_path / "t.waypoints", altitude="terrain"))
    assert items[0].frame == 0  # home stays AMSL
    for item, wp in zip(items[1:-1], plan["waypoints"], strict=True):
        assert item.frame == 10 and item.z == pytest.approx(wp["agl_m"], abs=1e-3)
    qgc = json.loads(export_plan(plan, "qgc", tmp_path / "t.plan", altitude="terrain").read_text())
    assert {it["frame"] for it in qgc["mission"]["items"][:-1]} == {10}
    with pytest.raises(InputError, match="agl_m"):
        export_plan(geo_plan(), "qgc", tmp_path / "x.plan", altitude="terrain")


@pytest.mark.parametrize(
    ("vehicle", "firmware", "mav_type", "autopilot", "takeoff"),
    [("fixed-wing", "generic", 1, 0, 22), ("multirotor", "px4", 2, 12, 22),
     ("vtol", "ardupilot", 20, 3, 84), ("helicopter", "ardupilot", 4, 3, 22)],
)  # fmt: skip
def test_vehicle_firmware_and_speeds_are_options(
    tmp_path, vehicle, firmware, mav_type, autopilot, takeoff
):
    from pymavlink.dialects.v20 import common

    names = {1: "FIXED_WING", 2: "QUADROTOR", 20: "VTOL_QUADROTOR", 4: "HELICOPTER"}
    assert getattr(common, f"MAV_TYPE_{names[mav_type]}") == mav_type
    path = export_plan(ground_plan(), "qgc", tmp_path / "v.plan", vehicle=vehicle,
                       firmware=firmware, cruise_speed_ms=17.5, hover_speed_ms=3.0)  # fmt: skip
    mission = json.loads(path.read_text())["mission"]
    assert (mission["vehicleType"], mission["firmwareType"]) == (mav_type, autopilot)
    assert (mission["cruiseSpeed"], mission["hoverSpeed"]) == (17.5, 3.0)
    assert mission["items"][0]["command"] == takeoff


def test_synthetic_terrain_is_marked_in_every_export(tmp_path, run_cli):
    plan = ground_plan("synthetic")
    geo = json.loads(export_plan(plan, "geojson", tmp_path / "s.geojson").read_text())
    assert geo["features"][0]["properties"]["terrain"] == "synthetic"
    assert "SYNTHETIC TERRAIN" in geo["features"][0]["properties"]["terrain_warning"]
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    doc = ET.parse(export_plan(plan, "kml", tmp_path / "s.kml")).getroot().find("k:Document", ns)
    assert doc.find("k:name", ns).text.endswith("[SYNTHETIC TERRAIN]")
    assert "SYNTHETIC TERRAIN" in doc.find("k:description", ns).text
    qgc = json.loads(export_plan(plan, "qgc", tmp_path / "s.plan").read_text())["vastpath"]
    assert qgc["terrain"] == "synthetic" and "SYNTHETIC TERRAIN" in qgc["terrain_warning"]
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    proc = run_cli("export", str(path), "-f", "wpl")
    assert (
        proc.returncode == 3
        and "plan.terrain" in proc.stderr
        and "--allow-synthetic" in proc.stderr
    )
    assert not (tmp_path / "plan.waypoints").exists()
    proc = run_cli("export", str(path), "-f", "wpl", "--allow-synthetic")
    assert proc.returncode == 0 and "synthetic terrain" in proc.stderr
    assert len(wpl_items(tmp_path / "plan.waypoints")) == len(plan["waypoints"]) + 2
    # a raster plan carries no mark
    raster = json.loads(export_plan(ground_plan(), "qgc", tmp_path / "r.plan").read_text())
    assert raster["vastpath"]["terrain"] == "raster" and "terrain_warning" not in raster["vastpath"]


def test_export_names_its_files_after_the_input(tmp_path, run_cli):
    path = tmp_path / "flight-7.json"
    path.write_text(json.dumps(ground_plan()))
    for fmt, suffix in SUFFIXES.items():
        assert run_cli("export", str(path), "-f", fmt).returncode == 0
        assert (tmp_path / f"flight-7{suffix}").is_file()
    assert run_cli("export", str(path), "-f", "qgc", "-o", str(tmp_path / "m")).returncode == 0
    assert json.loads((tmp_path / "m.plan").read_text())["fileType"] == "Plan"
    proc = run_cli("export", str(path), "-f", "wpl", "-o", str(tmp_path / "m2.plan"))
    assert proc.returncode == 2 and "--out" in proc.stderr and not (tmp_path / "m2.plan").exists()


def test_export_is_quiet_with_q_and_warns_when_home_is_not_the_ground(tmp_path, run_cli):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(ground_plan()))
    proc = run_cli("-q", "export", str(path), "-f", "qgc")
    assert proc.returncode == 0 and proc.stderr == "" and proc.stdout == ""
    proc = run_cli("-v", "export", str(path), "-f", "wpl")
    assert proc.returncode == 0 and "home: the plan's ground under the start" in proc.stderr
    path.write_text(json.dumps(geo_plan()))  # an older plan: no ground_m
    proc = run_cli("-q", "export", str(path), "-f", "wpl")
    assert proc.returncode == 0
    assert proc.stderr.strip().startswith("warning: the plan records no ground under the start")


def test_qgc_geofence_carries_the_zones_and_the_fence():
    from vastpath.exports import render
    from vastpath.exports.georoute import georoute_from_plan

    wps = [{"x_km": -10.0, "y_km": 0.0, "alt_m": 500.0, "lat": 49.0, "lon": -124.137},
           {"x_km": 0.0, "y_km": 0.0, "alt_m": 500.0, "lat": 49.0, "lon": -124.0}]  # fmt: skip
    plan = {"status": "safe", "violations": [], "waypoints": wps,
            "zones": [{"name": "t", "kind": "cylinder", "center_km": [0.0, 5.0],
                       "radius_m": 2000.0},
                      {"name": "r", "kind": "polygon",
                       "vertices_km": [[-6, -1], [-4, -1], [-4, 1], [-6, 1]]}],
            "geofence_km": [[-20, -20], [20, -20], [20, 20], [-20, 20]]}  # fmt: skip
    fence = json.loads(render(georoute_from_plan(plan), "qgc"))["geoFence"]
    (circle,) = fence["circles"]
    assert circle["inclusion"] is False and circle["circle"]["radius"] == 2000.0
    lat, lon = circle["circle"]["center"]
    assert lon == pytest.approx(-124.0, abs=1e-9) and lat == pytest.approx(49.045, abs=1e-3)
    keep_out, keep_in = fence["polygons"]
    assert keep_out["inclusion"] is False and len(keep_out["polygon"]) == 4
    assert keep_in["inclusion"] is True and keep_in["polygon"][0][0] < 49.0
    bad = plan | {"zones": [{"kind": "cylinder", "center_km": [0, 5], "radius_m": True}]}
    with pytest.raises(InputError, match="must be a positive number"):
        georoute_from_plan(bad)
