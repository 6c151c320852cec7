"""KML and GeoJSON carry the zones and the fence: GeoJSON checked against RFC 7946's polygon
rules (closed rings of four positions or more, exterior counter-clockwise), KML parsed by
ElementTree; the circle of a cylinder zone checked by geodesic distances (pyproj.Geod)."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pyproj import Geod
from tests.exports.test_export import TARGET, check_geojson, ground_plan

from vastpath.env.frame import Frame
from vastpath.exports import export_plan

NS = {"k": "http://www.opengis.net/kml/2.2"}
CLOCKWISE = [[-5.0, 5.0], [-5.0, 7.0], [-3.0, 7.0], [-3.0, 5.0]]  # in x east, y north


def zoned_plan() -> dict:
    plan = ground_plan()
    plan["zones"] = [
        {"name": "tower", "kind": "cylinder", "center_km": [-30.0, 20.0], "radius_m": 800.0,
         "floor_m": 100.0, "ceiling_m": 400.0},
        {"name": "range", "kind": "polygon", "vertices_km": CLOCKWISE},
    ]  # fmt: skip
    plan["geofence_km"] = [[-90.0, -20.0], [-90.0, 30.0], [10.0, 30.0], [10.0, -20.0]]  # clockwise
    return plan


def signed_area(ring: list) -> float:
    """Twice the signed area of a closed ``[x, y]`` ring (positive: counter-clockwise)."""
    xy = np.asarray(ring, dtype=float)[:, :2]
    return float(np.sum(xy[:-1, 0] * xy[1:, 1] - xy[1:, 0] * xy[:-1, 1]))


def check_polygon(geometry: dict) -> list:
    assert geometry["type"] == "Polygon"
    (ring,) = geometry["coordinates"]
    assert len(ring) >= 4 and ring[0] == ring[-1]
    assert all(len(p) == 2 and -180 <= p[0] <= 180 and -90 <= p[1] <= 90 for p in ring)
    assert signed_area(ring) > 0  # RFC 7946 Sec. 3.1.6: exterior rings counter-clockwise
    return ring


def test_geojson_holds_the_zones_and_the_fence_by_the_right_hand_rule(tmp_path):
    plan = zoned_plan()
    data = json.loads(export_plan(plan, "geojson", tmp_path / "z.geojson").read_text())
    polygons = [f for f in data["features"] if f["geometry"]["type"] == "Polygon"]
    check_geojson({**data, "features": [f for f in data["features"] if f not in polygons]})
    tower, rng, fence = polygons
    for feature in polygons:
        assert feature["type"] == "Feature"
        check_polygon(feature["geometry"])
    expected = {"role": "zone", "name": "tower", "kind": "cylinder", "floor_m": 100.0,
                "ceiling_m": 400.0, "radius_m": 800.0}  # fmt: skip
    assert tower["properties"] == expected
    assert rng["properties"]["floor_m"] is None and rng["properties"]["ceiling_m"] is None
    assert fence["properties"]["role"] == "geofence"
    # the circle: every vertex 800 m from the centre, on the globe
    frame = Frame(*TARGET)
    clat, clon = frame.to_latlon(np.array([-30.0]), np.array([20.0]))
    ring = np.array(tower["geometry"]["coordinates"][0])
    _, _, dist = Geod(ellps="WGS84").inv(np.full(len(ring), clon[0]), np.full(len(ring), clat[0]),
                                         ring[:, 0], ring[:, 1])  # fmt: skip
    assert np.allclose(dist, 800.0, atol=0.5)
    # the clockwise polygon is written reversed: the same vertices, counter-clockwise
    lat, lon = frame.to_latlon(*np.array(CLOCKWISE).T)
    written = np.array(rng["geometry"]["coordinates"][0][:-1])
    assert np.allclose(written, np.column_stack([lon, lat])[::-1], atol=1e-12)


def test_kml_parses_with_the_zones_extruded_at_absolute_altitude(tmp_path):
    plan = zoned_plan()
    root = ET.parse(export_plan(plan, "kml", tmp_path / "z.kml")).getroot()
    folders = {f.find("k:name", NS).text: f for f in root.iter(f"{{{NS['k']}}}Folder")}
    marks = folders["zones"].findall("k:Placemark", NS)
    assert [m.find("k:name", NS).text for m in marks] == ["tower", "range"]
    top = max(wp["alt_m"] for wp in plan["waypoints"])
    for mark, ceiling, floor in zip(marks, (400.0, top), ("100", ""), strict=True):
        data = {d.get("name"): d.find("k:value", NS).text or "" for d in mark.iter(
            f"{{{NS['k']}}}Data")}  # fmt: skip
        assert data["floor_m"] == floor
        polygon = mark.find("k:Polygon", NS)
        assert polygon.find("k:extrude", NS).text == "1"
        assert polygon.find("k:altitudeMode", NS).text == "absolute"
        text = polygon.find("k:outerBoundaryIs/k:LinearRing/k:coordinates", NS).text
        ring = [tuple(map(float, c.split(","))) for c in text.split()]
        assert ring[0] == ring[-1] and signed_area(ring) > 0
        assert all(alt == pytest.approx(ceiling, abs=1e-3) for _, _, alt in ring)
    fence = [m for m in root.iter(f"{{{NS['k']}}}Placemark")
             if m.find("k:name", NS).text == "geofence"]  # fmt: skip
    (fence,) = fence
    text = fence.find("k:Polygon/k:outerBoundaryIs/k:LinearRing/k:coordinates", NS).text
    ring = [tuple(map(float, c.split(","))) for c in text.split()]
    assert len(ring) == 5 and signed_area(ring) > 0
