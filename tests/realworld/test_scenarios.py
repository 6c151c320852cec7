"""Geo-referenced scenarios: `vastpath scenario new` from generated files, the salish built-in."""

from __future__ import annotations

import json

import numpy as np
import pytest
import rasterio
from matplotlib import cbook
from pyproj import Transformer
from tests.realworld.rasters import geotiff, lonlat_grid, netcdf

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
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(field), proc.stderr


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
    from vastpath.env.build import build_environment, factor_masks

    ds = build_environment(sc.builtin("salish"))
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
