"""Mission exports read back by independent readers: pymavlink, ElementTree, JSON structure."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pymavlink import mavwp

from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.missions import export_plan
from vastpath.missions.mission import mission_from_plan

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
    assert len(items) == len(wps) + 1
    home = items[0]
    assert (home.seq, home.frame, home.command, home.current) == (0, 0, 16, 1)
    assert home.z == pytest.approx(150.0, abs=0.01)
    for k, (item, wp) in enumerate(zip(items[1:], wps, strict=True), start=1):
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
    for item, (la, lo, a) in zip(wpl_items(path)[1:], points, strict=True):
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
    items = mission["items"]
    assert len(items) == len(wps)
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
    with pytest.raises(InputError, match="--origin"):
        mission_from_plan(local_plan())
    mission = mission_from_plan(local_plan(), origin=TARGET)
    geo = geo_plan()["waypoints"]
    np.testing.assert_allclose(mission.lat, [wp["lat"] for wp in geo], atol=1e-9)
    np.testing.assert_allclose(mission.lon, [wp["lon"] for wp in geo], atol=1e-9)
    assert (mission.lat[-1], mission.lon[-1]) == pytest.approx(TARGET)


def test_relative_altitudes_need_the_home_ground_altitude(tmp_path):
    with pytest.raises(InputError, match="--home-alt"):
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
    assert wpl_items(tmp_path / "o.waypoints")[-1].x == pytest.approx(TARGET[0], abs=1e-7)
