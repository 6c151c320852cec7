"""`scenario new --zones FILE --fence FILE`: zones from TOML ``[[zones]]`` or GeoJSON polygons
(positions ``[lon, lat]`` turned into the scenario's ``[lat, lon]``), a fence from one polygon."""

from __future__ import annotations

import json

import pytest
from tests.cli.test_scenario_new import START, TARGET, utm_dem
from tests.helpers.cli import one_line

from vastpath import scenario as sc
from vastpath.errors import InputError
from vastpath.scenario.zone_files import read_fence, read_zones

RING = [[10.6, 47.1], [10.7, 47.1], [10.7, 47.2], [10.6, 47.2], [10.6, 47.1]]  # lon, lat


def feature(ring, **props):
    return {"type": "Feature", "properties": props,
            "geometry": {"type": "Polygon", "coordinates": [ring]}}  # fmt: skip


def test_geojson_polygons_become_lat_lon_zones_with_their_properties(tmp_path):
    path = tmp_path / "z.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [
        feature(RING, name="range", ceiling_m=1500.0, colour="red"),
        {"type": "MultiPolygon", "coordinates": [[RING], [RING[::-1]]]}]}))  # fmt: skip
    zones = read_zones(path)
    assert len(zones) == 3 and all(z.kind == "polygon" for z in zones)
    first = zones[0]
    assert first.vertices_latlon == [(47.1, 10.6), (47.1, 10.7), (47.2, 10.7), (47.2, 10.6)]
    assert (first.name, first.ceiling_m, first.floor_m) == ("range", 1500.0, None)
    assert zones[2].vertices_latlon == first.vertices_latlon[::-1][-1:] + first.vertices_latlon[
        ::-1][:-1]  # fmt: skip


def test_toml_zones_and_fences_read_as_in_a_scenario(tmp_path):
    path = tmp_path / "z.toml"
    path.write_text('[[zones]]\nname = "mast"\ncenter_latlon = [47.15, 10.7]\nradius_m = 900.0\n'
                    "ceiling_m = 1200.0\n")  # fmt: skip
    (mast,) = read_zones(path)
    assert (mast.kind, mast.center_latlon, mast.radius_m) == ("cylinder", (47.15, 10.7), 900.0)
    fence = tmp_path / "f.toml"
    fence.write_text("[geofence]\nvertices_latlon = [[46.9, 10.3], [46.9, 11.1], [47.4, 11.1]]\n")
    assert read_fence(fence).vertices_latlon == [(46.9, 10.3), (46.9, 11.1), (47.4, 11.1)]


@pytest.mark.parametrize(
    ("content", "suffix", "match"),
    [(json.dumps(feature(RING) | {"geometry": {"type": "Polygon",
                                               "coordinates": [RING, RING]}}), ".geojson", "holes"),
     (json.dumps({"type": "Point", "coordinates": [10.6, 47.1]}), ".geojson", "Point"),
     ("[[zones]]\nkind = 'cylinder'\ncenter_latlon = [47.0, 10.0]\n", ".toml", "radius_m"),
     ("{not json", ".geojson", "not valid JSON"), ("title = 'x'\n", ".toml", "no \\[\\[zones")],
)  # fmt: skip
def test_bad_zone_files_name_the_field(tmp_path, content, suffix, match):
    path = tmp_path / f"bad{suffix}"
    path.write_text(content)
    with pytest.raises(InputError, match=match) as err:
        read_zones(path)
    assert err.value.field.startswith("zones")  # the library's word; scenario new says --zones


def test_a_fence_is_one_polygon(tmp_path):
    path = tmp_path / "f.geojson"
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature(RING)] * 2}))
    with pytest.raises(InputError, match="2 polygons"):
        read_fence(path)


def test_scenario_new_takes_zones_and_a_fence(tmp_path, run_cli):
    dem = utm_dem(tmp_path)
    zones = tmp_path / "zones.geojson"
    zones.write_text(json.dumps(feature(RING, name="range", ceiling_m=2500.0)))
    fence = tmp_path / "fence.geojson"
    fence.write_text(json.dumps(feature([[10.2, 46.8], [11.3, 46.8], [11.3, 47.5], [10.2, 47.5],
                                         [10.2, 46.8]])))  # fmt: skip
    args = ("scenario", "new", "--target", TARGET, "--start", START, "--dem", str(dem))
    proc = run_cli(*args, "--zones", str(zones), "--fence", str(fence))
    assert proc.returncode == 0, proc.stderr
    s = sc.loads(proc.stdout)
    (zone,) = s.zones
    assert zone.name == "range" and zone.ceiling_m == 2500.0 and len(zone.vertices_latlon) == 4
    assert s.geofence.vertices_latlon[0] == (46.8, 10.2)
    zones.write_text(json.dumps({"type": "LineString", "coordinates": RING}))
    one_line(run_cli(*args, "--zones", str(zones)), "--zones", start="error:")
