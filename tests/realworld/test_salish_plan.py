"""End to end on real terrain: plan the salish scenario, export it, read the missions back."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pymavlink import mavwp

from vastpath import scenario as sc
from vastpath.missions import export_plan


def test_salish_plan_is_georeferenced_from_start_to_target(salish_result):
    air = sc.builtin("salish").airspace
    wps = salish_result.to_json_dict()["waypoints"]
    assert (wps[0]["lat"], wps[0]["lon"]) == pytest.approx(air.start_latlon, abs=1e-9)
    assert (wps[-1]["lat"], wps[-1]["lon"]) == pytest.approx(air.target_latlon, abs=1e-9)
    ground = salish_result.environment["elevation"]
    assert min(wp["alt_m"] for wp in wps) >= float(ground.min())


def test_salish_plan_exports_read_back(tmp_path, salish_result):
    data = json.loads(json.dumps(salish_result.to_json_dict()))  # as read from plan.json
    wps = data["waypoints"]
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(export_plan(data, "wpl", tmp_path / "p.waypoints")))
    assert n == len(wps) + 1
    got = np.array([[loader.wp(i).x, loader.wp(i).y, loader.wp(i).z] for i in range(1, n)])
    want = np.array([[wp["lat"], wp["lon"], wp["alt_m"]] for wp in wps])
    assert np.abs(got[:, :2] - want[:, :2]).max() < 1e-7
    assert np.abs(got[:, 2] - want[:, 2]).max() < 0.01
    qgc = json.loads(export_plan(data, "qgc", tmp_path / "p.plan").read_text())
    assert len(qgc["mission"]["items"]) == len(wps)
