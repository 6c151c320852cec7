"""The operator's walk-through, scripted: a DEM in a projected CRS (UTM) -> ``vastpath scenario
new`` -> explicit threats (``[[zones]]``) and a ``[geofence]`` -> a plan with the Python API and
with the CLI -> QGC ``.plan`` and ``QGC WPL 110`` exports read back with pymavlink -> the
report opened in headless Chromium (skipped when there is none).

Every check is against an independent reading: the DEM sampled with rasterio at the start,
distances to the zones on the WGS 84 ellipsoid (pyproj.Geod), the WPL parsed by pymavlink.
"""

from __future__ import annotations

import itertools
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import rasterio
import tomli_w
from pymavlink import mavwp
from pyproj import Geod, Transformer
from tests.helpers import browser
from tests.helpers.rasters import geotiff

import vastpath

TARGET = (49.20, -123.95)  # lat, lon; UTM zone 10N
UTM = "EPSG:32610"
GEOD = Geod(ellps="WGS84")


def fwd(lat: float, lon: float, azimuth_deg: float, metres: float) -> tuple[float, float]:
    """The point ``metres`` from (lat, lon) on ``azimuth_deg`` (clockwise from north)."""
    lon2, lat2, _ = GEOD.fwd(lon, lat, azimuth_deg, metres)
    return float(lat2), float(lon2)


START = fwd(*TARGET, 250.0, 4500.0)
# threats on and beside the straight line from the start to the target
TOWER = {"name": "tower", "kind": "cylinder", "center_latlon": list(fwd(*START, 70.0, 2250.0)),
         "radius_m": 350.0, "margin_m": 60.0}  # fmt: skip
RANGE = {"name": "range", "kind": "cylinder", "center_latlon": list(fwd(*START, 70.0, 3400.0)),
         "radius_m": 250.0, "floor_m": 0.0, "ceiling_m": 2000.0}  # fmt: skip
BOX_CENTRE = fwd(*START, 70.0, 1100.0)
BOX_RING = [list(fwd(*BOX_CENTRE, az, 300.0)) for az in (20, 110, 200, 290)]
BOX = {"name": "box", "kind": "polygon", "vertices_latlon": BOX_RING}
FENCE = [list(fwd(*TARGET, az, 5500.0)) for az in range(0, 360, 30)]


def dem(path: Path) -> Path:
    """A 16 km square DEM in UTM 10N, 40 m pixels: a tilted plain with two smooth hills."""
    to_utm = Transformer.from_crs("EPSG:4326", UTM, always_xy=True)
    e0, n0 = to_utm.transform(TARGET[1], TARGET[0])
    step = 40.0
    west, north = e0 - 8000.0, n0 + 8000.0
    e = west + step * (np.arange(400) + 0.5)
    n = north - step * (np.arange(400) + 0.5)
    ee, nn = np.meshgrid(e - e0, n - n0)
    z = 80.0 + 0.01 * ee + 180.0 * np.exp(-((ee + 2500) ** 2 + (nn - 1800) ** 2) / 1.5e6)
    z += 120.0 * np.exp(-((ee - 1500) ** 2 + (nn + 2000) ** 2) / 2e6)
    return geotiff(path, z, west=west, north=north, step=step, crs=UTM, units="metre")


def dem_at(path: Path, lat: float, lon: float) -> float:
    """The DEM's value at (lat, lon), bilinear between pixel centres (rasterio, pyproj)."""
    with rasterio.open(path) as src:
        to_crs = Transformer.from_crs("EPSG:4326", src.crs, always_xy=True)
        col, row = ~src.transform @ to_crs.transform(lon, lat)
        values = src.read(1).astype(float)
    c, r = col - 0.5, row - 0.5
    c0, r0 = int(np.floor(c)), int(np.floor(r))
    fc, fr = c - c0, r - r0
    v = values[r0 : r0 + 2, c0 : c0 + 2]
    return float((v[0, 0] * (1 - fc) + v[0, 1] * fc) * (1 - fr)
                 + (v[1, 0] * (1 - fc) + v[1, 1] * fc) * fr)  # fmt: skip


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "vastpath", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300)  # fmt: skip


def dense(waypoints: list[dict]) -> np.ndarray:
    """(lat, lon, alt) every ~10 m along the route, on the ellipsoid."""
    out = []
    for a, b in itertools.pairwise(waypoints):
        _, _, dist = GEOD.inv(a["lon"], a["lat"], b["lon"], b["lat"])
        n = max(2, int(dist / 10.0) + 1)
        pts = GEOD.npts(a["lon"], a["lat"], b["lon"], b["lat"], n - 2, initial_idx=0,
                        terminus_idx=0)  # fmt: skip
        alt = np.linspace(a["alt_m"], b["alt_m"], len(pts))
        out += [(lat, lon, z) for (lon, lat), z in zip(pts, alt, strict=True)]
    return np.array(out)


def inside(lat: np.ndarray, lon: np.ndarray, ring: list[list[float]]) -> np.ndarray:
    """Ray casting in lat/lon (the rings are a few km across)."""
    ring_a = np.array(ring, dtype=float)
    ring_b = np.roll(ring_a, -1, axis=0)
    hit = np.zeros(lat.shape, bool)
    for (y0, x0), (y1, x1) in zip(ring_a, ring_b, strict=True):
        crosses = (y0 > lat) != (y1 > lat)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_at = x0 + (lat - y0) * (x1 - x0) / (y1 - y0)
        hit ^= crosses & (lon < x_at)
    return hit


def check_route_avoids_the_zones(waypoints: list[dict]) -> None:
    pts = dense(waypoints)
    lat, lon, alt = pts.T
    for zone in (TOWER, RANGE):
        clat, clon = zone["center_latlon"]
        _, _, d = GEOD.inv(np.full(lat.shape, clon), np.full(lat.shape, clat), lon, lat)
        in_height = (alt >= zone.get("floor_m", -np.inf)) & (alt <= zone.get("ceiling_m", np.inf))
        assert d[in_height].min(initial=np.inf) > zone["radius_m"], zone["name"]
    assert not inside(lat, lon, BOX["vertices_latlon"]).any(), "box"
    assert inside(lat, lon, FENCE).all(), "geofence"


@pytest.fixture(scope="module")
def scene(tmp_path_factory) -> Path:
    """``vastpath scenario new`` around the target from the UTM DEM, then zones, a geofence
    and small budgets added to its TOML as an operator would."""
    folder = tmp_path_factory.mktemp("walk")
    tif = dem(folder / "dem_utm.tif")
    proc = cli("scenario", "new", "--target", f"{TARGET[0]},{TARGET[1]}", "--start",
               f"{START[0]},{START[1]}", "--dem", str(tif), "--name", "walk", "--radius-km",
               "5", "--resolution-km", "0.05", "--vehicle", "small-multirotor",
               "--altitude-min-m", "60", "--altitude-max-m", "400", "--safety-distance-m", "60",
               cwd=folder)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = tomllib.loads(proc.stdout)
    data["zones"] = [TOWER, RANGE, BOX]
    data["geofence"] = {"vertices_latlon": FENCE}
    planner = data.setdefault("planner", {})
    planner["heading"] = planner.get("heading", {}) | {"ants": 10, "iterations": 10}
    planner["route"] = planner.get("route", {}) | {"population": 16, "iterations": 25}
    path = folder / "walk.toml"
    path.write_text(tomli_w.dumps(data))
    return path


def test_walk_through(scene: Path, tmp_path: Path) -> None:
    tif = scene.parent / "dem_utm.tif"
    # 1. the Python API
    s = vastpath.load_scenario(scene)
    result = vastpath.plan(s, seed=0)
    assert result.status == "safe", result.status_reason
    api_plan = json.loads(result.to_json())
    assert api_plan["terrain"] == "raster"
    check_route_avoids_the_zones(api_plan["waypoints"])
    straight = [api_plan["waypoints"][0], api_plan["waypoints"][-1]]
    with pytest.raises(AssertionError, match="tower"):  # the zones are in the way
        check_route_avoids_the_zones(straight)
    api_qgc = vastpath.export(result, "qgc", tmp_path / "api.plan")
    assert json.loads(api_qgc.read_text())["vastpath"]["status"] == "safe"

    # 2. the CLI: the same seed gives the same route
    proc = cli("plan", str(scene), "--out", "out", "--seed", "0", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["status"] == "safe"
    plan_path = tmp_path / "out" / "plan.json"
    plan = json.loads(plan_path.read_text())
    assert plan["waypoints"] == api_plan["waypoints"]
    start = plan["waypoints"][0]
    ground = dem_at(tif, start["lat"], start["lon"])
    assert start["ground_m"] == pytest.approx(ground, abs=1.0)  # the DEM's, through the UTM CRS

    # 3. exports read back: home is the ground, so the takeoff climbs
    exports = (["-f", "qgc", "--vehicle", "multirotor", "--cruise-speed", "12"],
               ["-f", "wpl", "--altitude", "relative"],
               ["-f", "wpl", "--altitude", "terrain", "-o", "out/terrain"])  # fmt: skip
    for args in exports:
        proc = cli("export", str(plan_path), *args, cwd=tmp_path)
        assert proc.returncode == 0, proc.stderr
    qgc = json.loads((tmp_path / "out" / "plan.plan").read_text())
    mission = qgc["mission"]
    assert mission["plannedHomePosition"] == pytest.approx([start["lat"], start["lon"], ground],
                                                           abs=1.0)  # fmt: skip
    assert (mission["vehicleType"], mission["cruiseSpeed"]) == (2, 12.0)
    (note,) = qgc["vastpath"].pop("notes")  # the scene's zones have ceilings QGC cannot hold
    assert note.startswith("QGroundControl geofences have no altitude")
    assert qgc["vastpath"] == {"status": "safe", "status_reason": plan["status_reason"],
                               "violations": 0, "warning": None, "terrain": "raster"}  # fmt: skip
    items = [i for i in mission["items"] if i["command"] != 178]  # the legs' speed changes
    assert any(i["command"] == 178 for i in mission["items"])
    assert items[0]["command"] == 22 and items[0]["params"][6] > ground + 50
    assert items[-1]["command"] == 20  # return to launch
    for item, wp in zip(items[:-1], plan["waypoints"], strict=True):
        assert item["params"][4:] == pytest.approx([wp["lat"], wp["lon"], wp["alt_m"]])

    loader = mavwp.MAVWPLoader()
    n = loader.load(str(tmp_path / "out" / "plan.waypoints"))
    home, *wps, end = [loader.wp(i) for i in range(n)]
    assert end.command == 20
    speeds = [w for w in wps if w.command == 178]  # the legs' ground speeds, from leg 0 on
    assert speeds[0].seq == 2 and all(w.param1 == 1.0 and w.param2 > 0 for w in speeds)
    legs = plan["flight"]["legs"]
    assert speeds[0].param2 == pytest.approx(legs[0]["ground_speed_ms"])
    wps = [w for w in wps if w.command != 178]
    assert home.frame == 0 and home.z == pytest.approx(ground, abs=1.0)
    assert len(wps) == len(plan["waypoints"]) and wps[0].command == 22
    for item, wp in zip(wps, plan["waypoints"], strict=True):
        assert item.frame == 3 and item.z == pytest.approx(
            wp["alt_m"] - start["ground_m"], abs=0.01
        )
        assert (item.x, item.y) == pytest.approx((wp["lat"], wp["lon"]), abs=1e-7)
    assert wps[0].z > 50  # the takeoff climbs from the ground
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(tmp_path / "out" / "terrain.waypoints"))
    terrain = [loader.wp(i) for i in range(1, n - 1) if loader.wp(i).command != 178]
    assert [w.frame for w in terrain] == [10] * len(terrain)
    assert [w.z for w in terrain] == pytest.approx([wp["agl_m"] for wp in plan["waypoints"]],
                                                   abs=0.01)  # fmt: skip
    assert min(w.z for w in terrain) >= 60 - 0.5  # the band's floor above the terrain

    # 4. the report in headless Chromium
    report = tmp_path / "out" / "report.html"
    assert report.is_file()
    if not browser.available():
        pytest.skip("chromium is not installed: the report was not opened")
    errors, shot = browser.load_page(report, settle_s=2.0)
    assert errors == [] and shot.startswith(b"\x89PNG")
