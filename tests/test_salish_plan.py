"""End to end on real terrain: plan the salish scenario, export it, read the missions back."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from pymavlink import mavwp

from vastpath import scenario as sc
from vastpath.exports import export_plan


def test_salish_plan_is_georeferenced_from_start_to_target(salish_result):
    air = sc.builtin("salish").airspace
    wps = salish_result.to_json_dict()["waypoints"]
    assert (wps[0]["lat"], wps[0]["lon"]) == pytest.approx(air.start_latlon, abs=1e-9)
    assert (wps[-1]["lat"], wps[-1]["lon"]) == pytest.approx(air.target_latlon, abs=1e-9)


def bilinear_ground_m(elevation: xr.DataArray, x_km: np.ndarray, y_km: np.ndarray) -> np.ndarray:
    """The oracle's terrain: xarray's linear interpolation of the environment's elevation."""
    return elevation.interp(x=xr.DataArray(x_km, dims="p"), y=xr.DataArray(y_km, dims="p")).values


def test_salish_plan_flies_within_the_band_above_the_real_terrain(salish_result):
    band = salish_result.env.vehicle.band  # 200 .. 3000 m above ground, ceiling 9000 m
    assert (band.h_min_m, band.h_max_m, band.ceiling_m) == (200.0, 3000.0, 9000.0)
    wps = json.loads(salish_result.to_json())["waypoints"]  # as plan.json holds them
    x, y, alt, ground, agl = (np.array([wp[k] for wp in wps])
                              for k in ("x_km", "y_km", "alt_m", "ground_m", "agl_m"))  # fmt: skip
    elevation = salish_result.dataset["elevation"]
    np.testing.assert_allclose(ground, bilinear_ground_m(elevation, x, y), atol=1e-6)
    np.testing.assert_allclose(agl, alt - ground, atol=1e-9)
    assert np.all(agl >= band.h_min_m - 1e-6) and np.all(agl <= band.h_max_m + 1e-6)
    assert np.all(alt <= band.ceiling_m)
    # between the waypoints too: 200 samples a segment over the oracle's terrain
    t = np.linspace(0.0, 1.0, 201)[:, None]
    pts = np.concatenate([(1 - t) * a + t * b for a, b in zip(salish_result.route[:-1],
                                                               salish_result.route[1:],
                                                               strict=True)])  # fmt: skip
    clearance = pts[:, 2] - bilinear_ground_m(elevation, pts[:, 0], pts[:, 1])
    assert clearance.min() >= band.h_min_m - 1e-6 and clearance.max() <= band.h_max_m + 1e-6
    assert salish_result.status == "safe" and salish_result.violations == []


def test_salish_plan_exports_read_back(tmp_path, salish_result):
    data = json.loads(json.dumps(salish_result.to_json_dict()))  # as read from plan.json
    wps = data["waypoints"]
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(export_plan(data, "wpl", tmp_path / "p.waypoints")))
    items = [loader.wp(i) for i in range(n) if loader.wp(i).command != 178]  # no speed changes
    speeds = [loader.wp(i) for i in range(n) if loader.wp(i).command == 178]
    assert len(items) == len(wps) + 2  # home, the waypoints, return to launch
    assert speeds and all(w.param2 > 0 for w in speeds)  # the legs' ground speeds
    assert items[-1].command == 20
    got = np.array([[w.x, w.y, w.z] for w in items[1:-1]])
    want = np.array([[wp["lat"], wp["lon"], wp["alt_m"]] for wp in wps])
    assert np.abs(got[:, :2] - want[:, :2]).max() < 1e-7
    assert np.abs(got[:, 2] - want[:, 2]).max() < 0.01
    qgc = json.loads(export_plan(data, "qgc", tmp_path / "p.plan").read_text())
    nav = [i for i in qgc["mission"]["items"] if i["command"] != 178]  # no speed changes
    assert len(nav) == len(wps) + 1
