"""One constraint set through every command: plan -> plan.json -> replan with an update ->
plan.json -> export. Every zone kind (cylinders with floor, ceiling and margin, polygons, the
update's zones) and the geofence reach each file exactly, and each route is re-checked against
the union by an environment built independently from the scenario and the update."""

from __future__ import annotations

import json

import numpy as np
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.env.environment import prepare_environment
from vastpath.layer2.constraints import Limits, check_route

TOWER = {"name": "tower", "kind": "cylinder", "center_km": [-45.0, 10.0], "radius_m": 4000.0,
         "floor_m": 100.0, "ceiling_m": 9000.0, "margin_m": 900.0}  # fmt: skip
SQUARE = {"name": "range", "kind": "polygon", "margin_m": 1500.0, "ceiling_m": 8000.0,
          "vertices_km": [[-25.0, 0.0], [-15.0, 0.0], [-15.0, 10.0], [-25.0, 10.0]]}  # fmt: skip
FENCE = {"vertices_km": [[-95.0, -30.0], [10.0, -30.0], [10.0, 45.0], [-95.0, 45.0]]}
UPDATE = ('[[zones]]\nname = "storm"\nkind = "polygon"\n'
          "vertices_km = [[-60.0, -8.0], [-52.0, -8.0], [-52.0, 2.0], [-60.0, 2.0]]\n"
          '[[zones]]\nname = "crane"\ncenter_km = [-30.0, 20.0]\nradius_m = 1500\nfloor_m = 50\n')


def written_zones(data: dict) -> dict[str, dict]:
    return {z["name"]: {k: v for k, v in z.items() if v is not None} for z in data["zones"]}


def test_every_constraint_survives_plan_replan_and_export(tmp_path, run_cli) -> None:
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["airspace"]["target_latlon"] = [48.0, -123.0]  # geo-referenced: the exports need it
    scene = sc.from_dict(d | {"zones": [TOWER, SQUARE], "geofence": FENCE})
    (tmp_path / "s.toml").write_text(scene.to_toml())
    (tmp_path / "u.toml").write_text(UPDATE)
    proc = run_cli("plan", "s.toml", "--out", "p", "--no-figures", "--seed", "0", cwd=tmp_path)
    assert proc.returncode in (0, 3), proc.stderr
    first = json.loads((tmp_path / "p" / "plan.json").read_text())
    assert written_zones(first) == {"tower": TOWER, "range": SQUARE}
    assert first["geofence_km"] == FENCE["vertices_km"]
    env = prepare_environment(scene)
    route = np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in first["waypoints"]])
    again = check_route(route, Limits.of(env))
    assert [v.to_json_dict() for v in again] == first["violations"]

    proc = run_cli("replan", "p/plan.json", "--from", "1", "--update", "u.toml", "--scenario",
                   "s.toml", "--out", "r", cwd=tmp_path)  # fmt: skip
    assert proc.returncode in (0, 3), proc.stderr
    second = json.loads((tmp_path / "r" / "plan.json").read_text())
    zones = written_zones(second)
    assert set(zones) == {"tower", "range", "storm", "crane"}
    assert zones["tower"] == TOWER and zones["range"] == SQUARE
    assert zones["crane"]["floor_m"] == 50.0 and zones["crane"]["radius_m"] == 1500.0
    assert second["geofence_km"] == FENCE["vertices_km"]
    # the union, built independently: the scenario with the update's zones added
    update = sc.read_toml(tmp_path / "u.toml")["zones"]
    union = prepare_environment(sc.from_dict(d | {"zones": [TOWER, SQUARE, *update],
                                                  "geofence": FENCE}))  # fmt: skip
    route = np.array([[w["x_km"], w["y_km"], w["alt_m"]] for w in second["waypoints"]])
    junction = second["replan"]["flown_waypoints"] - 1
    after = [v.to_json_dict() for v in check_route(route, Limits.of(union))
             if v.segment >= junction]  # fmt: skip
    assert after == second["violations"]
    assert (proc.returncode == 0) == (after == [])

    proc = run_cli("export", "r/plan.json", "--format", "qgc", "--allow-violations", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    fence = json.loads((tmp_path / "r" / "plan.plan").read_text())["geoFence"]
    assert len(fence["circles"]) == 2  # tower, crane
    assert sorted(p["inclusion"] for p in fence["polygons"]) == [False, False, True]
    radii = sorted(c["circle"]["radius"] for c in fence["circles"])
    assert radii == [1500.0, 4000.0]
