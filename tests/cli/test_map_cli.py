"""``vastpath map`` on a small scenario: the files, the public map.json keys, bad input."""

import json

import numpy as np
import pytest
from tests.helpers.pipeline_scenes import SYNTHETIC_FIELDS_TOML
from typer.testing import CliRunner

from vastpath import scenario as sc
from vastpath.cli import app
from vastpath.env.build import build_dataset, read_environment
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.pipeline import plan, plan_corridor, prepare_environment, stage_generators
from vastpath.viz.maps import polar_grid

SMALL = (
    """
name = "small"
[airspace]
start_km = [-100.0, 30.0]
radius_km = 120.0
[environment]
resolution_km = 2.0
"""
    + SYNTHETIC_FIELDS_TOML
    + """[decomposition]
sectors = [4, 8]
min_ring_km = 20.0
max_ring_km = 60.0
[probability]
blocked_below = 0.1
[[environment.{kind}.features]]
range_km = {range_km}
bearing_deg = 300.0
arc_deg = {arc_deg}
width_km = {width_km}
value = {value}
"""
)


def small(tmp_path, kind="elevation", range_km=60.0, arc_deg=90.0, width_km=6.0, value=8000.0):
    """A 120 km scenario with one planted feature of factor ``kind``."""
    path = tmp_path / "small.toml"
    path.write_text(
        SMALL.format(kind=kind, range_km=range_km, arc_deg=arc_deg, width_km=width_km, value=value)
    )
    return path


def test_map_writes_files_with_the_public_map_json_keys(tmp_path):
    scenario, out = small(tmp_path), tmp_path / "out"
    result = CliRunner().invoke(app, ["map", str(scenario), "--out", str(out)])
    assert result.exit_code == 0, result.output
    for name in ("fig11_environment.png", "fig12_subregions.png", "fig13a_probability.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads((out / "map.json").read_text())
    assert {"rings", "subregions", "connectivity", "start_km"} <= set(data)
    assert set(data["rings"][0]) == {"r_inner_km", "r_outer_km", "sectors"}
    n = sum(r["sectors"] for r in data["rings"])
    assert len(data["subregions"]) == len(data["connectivity"]) == n
    keys = {"ring", "sector", "P", "blocked", "centroid_km", "area_km2", "free_fraction"}
    assert keys | {"Pe", "Pv", "Pw", "mean_elevation_m"} <= set(data["subregions"][0])
    # the file holds the map of the layer-1 stage, and the planted band makes a boundary
    s = sc.load(scenario)
    ds = build_dataset(s)
    want = plan_corridor(prepare_environment(s, ds), stage_generators(s)[0]).prob_map
    got = ProbabilityMap.from_json_dict(data)
    np.testing.assert_allclose(got.P, want.P)
    np.testing.assert_allclose(got.edges_km, want.edges_km)
    assert np.min(np.abs(got.edges_km - 60.0)) < 6.0
    assert read_environment(out / "environment.nc").sizes == ds.sizes
    assert f"{len(data['rings'])} rings" in result.output


def test_map_and_plan_give_the_same_corridor(tmp_path):
    scenario = small(tmp_path)
    out = tmp_path / "out"
    assert CliRunner().invoke(app, ["map", str(scenario), "--out", str(out)]).exit_code == 0
    s = sc.load(scenario)
    s.planner.route.iterations = 2
    planned = plan(s, "two-layer")
    assert json.loads((out / "corridor.json").read_text()) == json.loads(
        json.dumps(planned.corridor.to_json_dict())
    )
    other = plan(s, "two-layer", rng=s.planner.seed + 1)
    assert other.heading.sequence.tolist() != [] and planned.env.scenario == s


def test_map_reports_a_blocked_start_in_one_line_with_exit_2(tmp_path, run_cli):
    # a fog bank all around the start's distance obstructs the whole outer ring
    scenario = small(
        tmp_path, "visibility", range_km=104.0, arc_deg=360.0, width_km=40.0, value=0.3
    )
    proc = run_cli("map", str(scenario), "--out", str(tmp_path / "o"))
    assert proc.returncode == 2
    errors = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert errors and errors[0].startswith("error: airspace.start_km"), proc.stderr
    assert "Traceback" not in proc.stderr


def test_polar_grid_repeats_each_sector_over_its_columns():
    m = ProbabilityMap(
        np.array([0.0, 10.0, 20.0]),
        np.array([2, 4]),
        np.arange(6) / 10,
        np.zeros(6, bool),
        (-15, 0),
    )
    theta, grid = polar_grid(m, m.P)
    assert len(theta) == grid.shape[1] + 1 == 257 and theta[-1] == pytest.approx(2 * np.pi)
    # column c at angle theta[c] lies in sector floor(c * n / 256) of a ring with n sectors
    assert grid[0].tolist() == [0.0] * 128 + [0.1] * 128
    assert grid[1].tolist() == [0.2] * 64 + [0.3] * 64 + [0.4] * 64 + [0.5] * 64


def test_map_rejects_an_out_path_that_is_a_file(tmp_path, run_cli):
    target = tmp_path / "taken"
    target.write_text("")
    proc = run_cli("map", "m1", "--out", str(target))
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("error: --out:")
