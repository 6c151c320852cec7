"""Geo-referenced scenarios: `vastpath scenario new` from generated files, the salish built-in."""

from __future__ import annotations

import json

import numpy as np
import pytest
import rasterio
from matplotlib import cbook
from pyproj import Transformer
from tests.helpers.cli import one_line
from tests.helpers.rasters import geotiff, lonlat_grid, netcdf

from vastpath import scenario as sc

TARGET, START = "47.0,11.0", "47.3,10.4"  # 55 km apart


def utm_dem(tmp_path):
    """A ridge DEM in UTM 32N (metres) around the target."""
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    e0, n0 = to_utm.transform(10.0, 46.5)
    step = 1000.0
    e = e0 + step / 2 + step * np.arange(160)
    n = n0 + 140_000 - step / 2 - step * np.arange(140)
    ee, _ = np.meshgrid(e, n)
    ridge = 3000.0 * np.exp(-(((ee - e0 - 70_000) / 8000.0) ** 2)) + 400.0
    return geotiff(tmp_path / "dem.tif", ridge, west=e0, north=n0 + 140_000, step=step,
                   crs="EPSG:32632", units="m")  # fmt: skip


def test_scenario_new_writes_a_scenario_that_vastpath_map_and_plan_take(tmp_path, run_cli):
    lon, lat = lonlat_grid(9.5, 12.0, 46.0, 48.0, 0.25)
    gust = np.full((len(lat), len(lon)), 30.0)  # km/h
    wind = netcdf(tmp_path / "wind.nc", {"wind_speed": (gust, {"units": "km/h"})}, lon, lat)
    dem = utm_dem(tmp_path)
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START, "--dem", str(dem),
                   "--wind", str(wind), "--name", "alps")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "no --visibility" in proc.stderr and "--wind" not in proc.stderr.split("no --vis")[0]
    toml = tmp_path / "alps.toml"
    toml.write_text(proc.stdout)
    s = sc.load(toml)
    assert s.airspace.target_latlon == (47.0, 11.0) and s.airspace.start_latlon == (47.3, 10.4)
    out = tmp_path / "out"
    proc = run_cli("map", str(toml), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "map.json").read_text())
    assert data["rings"][-1]["r_outer_km"] == pytest.approx(s.airspace.radius_km)
    from vastpath.env.build import read_environment

    ds = read_environment(out / "environment.nc")
    np.testing.assert_allclose(ds["wind"].values, 30.0 / 3.6, rtol=1e-6)
    assert float(ds["elevation"].max()) > 3000.0  # the ridge crosses the airspace
    proc = run_cli("plan", str(toml), "--out", str(out), "--no-figures")
    assert proc.returncode == 0, proc.stderr
    wps = json.loads((out / "plan.json").read_text())["waypoints"]
    assert (wps[0]["lat"], wps[0]["lon"]) == pytest.approx((47.3, 10.4), abs=1e-9)
    assert (wps[-1]["lat"], wps[-1]["lon"]) == pytest.approx((47.0, 11.0), abs=1e-9)
    assert json.loads((out / "route.geojson").read_text())["type"] == "FeatureCollection"


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["--start", "49.0,10.4"], "error: --start"),
        (["--target", "45.0,11.0"], "error: --target"),
        (["--start", "47.3,1000"], "error: --start"),
        (["--radius-km", "20"], "error: --radius-km"),
    ],
)
def test_scenario_new_rejects_points_outside_the_dem(tmp_path, run_cli, args, field):
    base = {"--target": TARGET, "--start": START}  # 55 km apart
    base.update(dict(zip(args[::2], args[1::2], strict=True)))
    flat = [v for kv in base.items() for v in kv]
    proc = run_cli("scenario", "new", *flat, "--dem", str(utm_dem(tmp_path)))
    one_line(proc, start=field)


def test_salish_dem_is_matplotlibs_topobathy_sample_unchanged():
    sample = np.load(cbook.get_sample_data("topobathy.npz", asfileobj=False))
    path = sc.builtin("salish").environment.elevation.path
    with rasterio.open(path) as f:
        values = f.read(1)
        rows, cols = np.meshgrid(np.arange(f.height), np.arange(f.width), indexing="ij")
        x, y = rasterio.transform.xy(f.transform, rows.ravel(), cols.ravel())
        crs = f.crs
    np.testing.assert_array_equal(values[::-1], sample["topo"])  # GeoTIFF rows run north->south
    lon, lat = Transformer.from_crs(crs, "EPSG:4326", always_xy=True).transform(x, y)
    lat = np.asarray(lat).reshape(values.shape)[::-1, 0]
    lon = np.asarray(lon).reshape(values.shape)[0]
    np.testing.assert_allclose(lat, sample["latitude"], atol=2e-4)  # pixel centres within 20 m
    np.testing.assert_allclose(lon % 360, sample["longitude"], atol=2e-4)


def test_salish_environment_has_terrain_obstacles_only():
    from vastpath.env.build import build_dataset, factor_masks

    ds = build_dataset(sc.builtin("salish"))
    masks = factor_masks(ds)
    assert 0.01 < masks["elevation"].mean() < 0.2  # high ground above 1000 m
    assert not masks["visibility"].any() and not masks["wind"].any()
    assert float(ds["elevation"].min()) == 0.0  # the sea surface, not the sea floor


def bad_dems(tmp_path):
    """DEM files that must each stop `vastpath map` with one line and exit 2."""
    lon, lat = lonlat_grid(10.0, 12.0, 46.3, 47.8, 0.01)
    ones = np.ones((len(lat), len(lon)))

    def tif(name, values, **kw):
        return geotiff(tmp_path / name, values, west=10.0, north=47.8, step=0.01, **kw)

    corrupt = tmp_path / "corrupt.tif"
    corrupt.write_bytes(b"II*\x00" + b"\xff" * 200)
    return {
        "corrupt": (corrupt, "cannot be read as"),
        "no crs": (tif("nocrs.tif", ones, crs=None), "has no CRS"),
        "not covering": (tif("small.tif", ones[:40, :40]), "does not cover"),
        "feet as metres": (tif("ft.tif", ones * 29000.0, units="m"), "the unit is wrong"),
    }


@pytest.mark.parametrize("case", ["corrupt", "no crs", "not covering", "feet as metres"])
def test_vastpath_map_stops_on_a_bad_dem_with_one_line(tmp_path, run_cli, case):
    path, words = bad_dems(tmp_path)[case]
    s = sc.from_dict(
        {
            "airspace": {"target_latlon": [47.0, 11.0], "start_latlon": [47.3, 10.4]},
            "environment": {
                "resolution_km": 1.0,
                "elevation": {"source": "file", "path": str(path)},
                "visibility": {"source": "synthetic", "mean": 10.0, "std": 0.0},
                "wind": {"source": "synthetic", "mean": 5.0, "std": 0.0},
            },
        }
    )
    toml = tmp_path / "bad.toml"
    toml.write_text(s.to_toml())
    proc = run_cli("map", str(toml), "--out", str(tmp_path / "out"))
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert lines[0].startswith("error: environment.elevation") and words in lines[0]


# --------------------------------------------------------------------------- vehicles and scale


def utm_dem_feet(tmp_path):
    """The ridge DEM of :func:`utm_dem` in feet, without a unit tag."""
    to_utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    e0, n0 = to_utm.transform(10.0, 46.5)
    e = e0 + 500.0 + 1000.0 * np.arange(160)
    ee, _ = np.meshgrid(e, np.arange(140))
    ridge = 3000.0 * np.exp(-(((ee - e0 - 70_000) / 8000.0) ** 2)) + 400.0
    return geotiff(tmp_path / "feet.tif", ridge / 0.3048, west=e0, north=n0 + 140_000,
                   step=1000.0, crs="EPSG:32632", units=None)  # fmt: skip


def test_scenario_new_vehicle_profile_units_and_heights_above_ground(tmp_path, run_cli):
    from vastpath.cli.scenario_build import VEHICLES
    from vastpath.env.environment import prepare_environment

    dem = utm_dem_feet(tmp_path)
    proc = run_cli("scenario", "new", "--target", "47.0,11.0", "--start", "47.02,10.97",
                   "--dem", str(dem), "--dem-units", "ft", "--vehicle", "small-multirotor",
                   "--start-agl-m", "60", "--ceiling-m", "4500")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    toml = tmp_path / "m.toml"
    toml.write_text(proc.stdout)
    s = sc.load(toml)
    assert s.environment.elevation.units == "ft"
    profile = VEHICLES["small-multirotor"] | {"ceiling_m": 4500.0}
    assert {k: getattr(s.uav, k) for k in profile} == profile
    assert s.airspace.start_agl_m == 60.0 and s.airspace.target_agl_m is None
    assert "feet.tif: band 1 in ft (scenario units), read as m" in proc.stderr
    assert "no unit tag" not in proc.stderr  # the scenario's unit replaces the assumption
    env = prepare_environment(s)
    ground = float(env.terrain(env.start[0], env.start[1]))
    assert env.start[2] == pytest.approx(ground + 60.0)
    assert env.target[2] == pytest.approx(float(env.terrain(0.0, 0.0)) + 20.0)  # band floor
    # read as metres: the ridge's 3400 m top (or 11150 ft) is not reached inside the scene
    assert 1000.0 < float(env.dataset["elevation"].max()) <= 3400.0


def test_scenario_new_scales_the_safety_distance_and_warns_on_a_small_scene(tmp_path, run_cli):
    dem = utm_dem(tmp_path)
    # 5.0 km scene, the default (paper) vehicle
    proc = run_cli("scenario", "new", "--target", "47.0,11.0", "--start", "47.045,11.0",
                   "--dem", str(dem))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    s = sc.loads(proc.stdout)
    assert s.airspace.radius_km == pytest.approx(5.1)
    assert s.uav.safety_distance_m == pytest.approx(260.0)  # 5% of 5.1 km, two digits
    assert "capped at 5% of the radius" in proc.stderr
    # the derived approach radius 2800 / tan(30 deg) = 4850 m is out of proportion
    assert "approach radius 4850 m" in proc.stderr
    explicit = run_cli("scenario", "new", "--target", "47.0,11.0", "--start", "47.045,11.0",
                       "--dem", str(dem), "--safety-distance-m", "900",
                       "--altitude-max-m", "400")  # fmt: skip
    assert explicit.returncode == 0, explicit.stderr
    assert sc.loads(explicit.stdout).uav.safety_distance_m == 900.0  # taken as given
    assert "uav.safety_distance_m 900 m is more than 10%" in explicit.stderr
    assert "approach radius" not in explicit.stderr  # (400 - 200) / tan(30 deg) = 346 m


def test_proportion_warnings_by_hand():
    from vastpath.cli.scenario_checks import proportion_warnings

    def scene(**uav):
        return sc.from_dict({
            "airspace": {"start_km": [-9.0, 0.0], "radius_km": 10.0},
            "environment": {"resolution_km": 0.1,
                            **{k: {"source": "synthetic", "mean": 1.0, "std": 0.0}
                               for k in ("elevation", "visibility", "wind")}},
            "uav": uav,
        })  # fmt: skip

    # S 800 m < 1000 m; band 100-600 m at 45 deg: 500 m of approach < 1000 m; relief 400 m
    calm = scene(altitude_min_m=100.0, altitude_max_m=600.0, max_pitch_deg=45.0)
    assert proportion_warnings(calm, {"elevation": (100.0, 500.0)}) == []
    loud = scene(safety_distance_m=1200.0, altitude_min_m=100.0, altitude_max_m=12000.0,
                 ceiling_m=3000.0, max_pitch_deg=45.0, approach_radius_m=1500.0)  # fmt: skip
    got = proportion_warnings(loud, {"elevation": (100.0, 2950.0)})
    assert len(got) == 4, got
    assert got[0].startswith("uav.safety_distance_m 1200 m is more than 10%")
    assert got[1].startswith("approach radius 1500 m (uav.approach_radius_m)")
    assert got[2].startswith("the 100-12000 m band takes 11900 m")  # tan 45 deg = 1
    assert got[3].startswith("terrain peaks at 2950 m")
    flat = proportion_warnings(calm, {"elevation": (100.0, 110.0)})  # 500 m band, 10 m relief
    assert len(flat) == 0  # 10 x max(relief, floor 100 m) = 1000 m >= 500 m
    coarse = scene(safety_distance_m=40.0)
    assert any("below half the 100 m grid cell" in w for w in proportion_warnings(coarse, {}))


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (["--vehicle", "glider"], "error: --vehicle"),
        (["--safety-distance-m", "-5"], "error: --safety-distance-m"),
        (["--max-yaw-deg", "200"], "error: --max-yaw-deg"),
        (["--start-agl-m", "-1"], "error: --start-agl-m"),
        (["--wind-units", "knot"], "error: --wind-units"),
        (["--dem-units", "kelvin"], "error: --dem-units"),
    ],
)
def test_scenario_new_bad_vehicle_options_name_the_option(tmp_path, run_cli, args, field):
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START,
                   "--dem", str(utm_dem(tmp_path)), *args)  # fmt: skip
    one_line(proc, start=field)


def test_scenario_new_says_what_was_read_from_a_forecast(tmp_path, run_cli):
    lon, lat = lonlat_grid(9.5, 12.0, 46.0, 48.0, 0.25)
    steps = np.stack([np.full((len(lat), len(lon)), v) for v in (10.0, 20.0, 36.0)])  # km/h
    wind = netcdf(tmp_path / "gfs.nc", {"wind_speed": (steps, {"units": "km/h"})}, lon, lat, time=3)
    u = np.full((len(lat), len(lon)), 3.0)
    uv = netcdf(tmp_path / "uv.nc", {"u10": (u, {"units": "m/s"}), "v10": (u * 0 + 4.0, {})},
                 lon, lat)  # fmt: skip
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START, "--dem",
                   str(utm_dem(tmp_path)), "--wind", str(wind))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    line = next(ln for ln in proc.stderr.splitlines() if ln.startswith("read wind"))
    assert "gfs.nc: wind_speed in km/h (file tag), read as m/s" in line
    assert "3 time steps, the maximum over them taken per cell" in line
    assert line.endswith("over the airspace 10 to 10 m/s")  # 36 km/h, the worst step
    elevation = next(ln for ln in proc.stderr.splitlines() if ln.startswith("read elevation"))
    assert "dem.tif: band 1 in m (file tag)" in elevation and "400 to" in elevation
    proc = run_cli("scenario", "new", "--target", TARGET, "--start", START, "--dem",
                   str(utm_dem(tmp_path)), "--wind", str(uv))  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "uv.nc: u10 + v10 in m/s" in proc.stderr and "5 to 5 m/s" in proc.stderr  # hypot
