"""`vastpath plan`: the files it writes, exit status 2 on bad input, the heap frozen before
the workers fork and the freed memory given back before the outputs."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from tests.helpers.cli import run_cli
from tests.helpers.pipeline_scenes import shrink_features, small_scenario


def run(*args, cwd):
    return run_cli("plan", *args, cwd=cwd)


def test_plan_writes_the_plan_the_route_and_the_figures(tmp_path):
    scene = tmp_path / "small.toml"
    scene.write_text(small_scenario(target_latlon=[30.0, 90.0]).to_toml())
    proc = run(str(scene), "--out", "out", "--seed", "5", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "out"
    names = {p.name for p in out.iterdir()}
    assert names >= {
        "plan.json",
        "route.geojson",
        "map.json",
        "fig13b_route_map.png",
        "fig14a_route_2d.png",
        "fig14b_route_3d.png",
        "fig16_convergence.png",
        "report.html",
    }
    plan = json.loads((out / "plan.json").read_text())
    assert plan["seed"] == 5 and plan["method"] == "two-layer"
    geo = json.loads((out / "route.geojson").read_text())
    assert geo["type"] == "FeatureCollection"
    assert (out / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert "L (km)" in proc.stdout and "violations" in proc.stdout


def test_bad_input_exits_with_2_and_one_line(tmp_path):
    scene = tmp_path / "low.toml"
    scene.write_text(small_scenario(start_alt_m=-50.0).to_toml())
    proc = run(str(scene), "--out", "out", "--no-figures", cwd=tmp_path)
    assert proc.returncode == 2
    assert "airspace.start_alt_m" in proc.stderr and "below the terrain" in proc.stderr
    assert not (tmp_path / "out" / "plan.json").exists()
    proc = run("paper", "--method", "nope", cwd=tmp_path)
    assert proc.returncode == 2 and "--method" in proc.stderr
    proc = run("paper", "--seed", "-3", cwd=tmp_path)
    assert proc.returncode == 2 and "--seed" in proc.stderr and "Traceback" not in proc.stderr
    (tmp_path / "taken").write_text("a file, not a folder")
    proc = run("paper", "--out", "taken", cwd=tmp_path)
    assert (
        proc.returncode == 2
        and proc.stderr.strip() == "error: --out: taken exists and is not a folder"
    )
    assert (tmp_path / "taken").read_text() == "a file, not a folder"


def test_a_safe_plan_exits_0_and_says_so(tmp_path):
    scene = tmp_path / "small.toml"
    scene.write_text(small_scenario().to_toml())
    proc = run(str(scene), "--out", "out", "--seed", "5", "--no-figures", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert plan["status"] == "safe" and plan["violations"] == []
    assert "safe" in proc.stdout


def test_an_unsafe_plan_exits_3_with_one_line_and_keeps_its_violations(tmp_path):
    # a 1 degree pitch limit over rugged terrain: the paper's method (no refine stage, no
    # complete finder) finds no route that keeps it
    s = small_scenario()
    s.uav.max_pitch_deg = 1.0
    s.planner.route.refine = False
    scene = tmp_path / "steep.toml"
    scene.write_text(s.to_toml())
    proc = run(str(scene), "--out", "out", "--no-figures", cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("unsafe: ")]
    assert len(lines) == 1 and proc.stderr.strip().endswith(lines[0]) and "pitch" in lines[0]
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert plan["status"] == "unsafe" and plan["violations"]
    assert plan["status_reason"] == lines[0].removeprefix("unsafe: ")
    assert {v["kind"] for v in plan["violations"]} >= {"pitch"}


def test_no_route_at_all_is_infeasible_exit_3(tmp_path):
    # a fog ring all round the target, between the start's ring and the target: every heading
    # sequence dies there
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["environment"]["visibility"]["features"] = [
        {"range_km": 45.0, "bearing_deg": 0.0, "arc_deg": 360.0, "width_km": 30.0, "value": 0.1}
    ]
    scene = tmp_path / "ring.toml"
    scene.write_text(type(small_scenario()).model_validate(d).to_toml())
    proc = run(str(scene), "--out", "out", "--no-figures", cwd=tmp_path)
    assert proc.returncode == 3, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("infeasible: layer 1:"), proc.stderr
    plan = json.loads((tmp_path / "out" / "plan.json").read_text())
    assert plan["status"] == "infeasible" and plan["waypoints"] == []


def tiny_toml(tmp_path: Path) -> Path:
    """A 22 km scene (start 20.9 km from the target) on a 0.5 km grid."""
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    d["airspace"] = {"start_km": [-20.0, 6.0], "radius_km": 22.0}
    d["environment"]["resolution_km"] = 0.5
    shrink_features(d, 4, 1.0)
    d["decomposition"] = {"sectors": [8, 16], "min_ring_km": 4.0, "max_ring_km": 10.0}
    d["uav"]["safety_distance_m"] = 100.0
    path = tmp_path / "tiny.toml"
    path.write_text(type(small_scenario()).model_validate(d).to_toml())
    return path


def test_version_quiet_and_verbose(tmp_path):
    from vastpath import __version__

    proc = subprocess.run(
        [sys.executable, "-m", "vastpath", "--version"], capture_output=True, text=True, timeout=60
    )  # python -m: a real process
    assert proc.returncode == 0 and proc.stdout.strip() == f"vastpath {__version__}"
    scene = tiny_toml(tmp_path)
    proc = run_cli("-q", "plan", str(scene), "--out", "q", "--no-figures", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""  # quiet: no table, no note, no progress
    assert json.loads((tmp_path / "q" / "plan.json").read_text())["status"] == "safe"
    proc = run_cli("-v", "plan", str(scene), "--out", "v", "--no-figures", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    info = [ln for ln in proc.stderr.splitlines() if ln.lstrip().startswith("INFO")]
    assert any("environment:" in ln for ln in info) and any("two-layer: safe" in ln for ln in info)
    proc = run_cli("-q", "-v", "plan", str(scene), cwd=tmp_path)
    assert proc.returncode == 2 and proc.stderr.strip().startswith("error: --quiet")


def test_json_summary_is_the_run_and_lengths_are_in_m_on_small_scenes(tmp_path):
    scene = tiny_toml(tmp_path)
    proc = run_cli("plan", str(scene), "--out", "o", "--no-figures", "--json", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)  # stdout holds the JSON only
    plan = json.loads((tmp_path / "o" / "plan.json").read_text())
    assert summary["status"] == plan["status"] == "safe"
    assert summary["seed"] == plan["seed"] and summary["cost"] == plan["metrics"]["cost"]
    assert summary["metrics"]["L_km"] == plan["metrics"]["L_km"]
    assert summary["flight"] == plan["flight"]["total"]
    assert summary["nodes_returned"] == len(plan["waypoints"])
    assert summary["route_from"] == plan["refine"]["route_from"]  # whose route it is
    assert set(summary["timings_s"]) >= {"environment", "layer1", "layer2", "total", "outputs"}
    assert plan["terrain"] == "synthetic"
    proc = run_cli("plan", str(scene), "--out", "o", "--no-figures", cwd=tmp_path)
    assert "L (m)" in proc.stdout and "Df (m)" in proc.stdout and "L (km)" not in proc.stdout
    row = next(ln for ln in proc.stdout.splitlines() if "L (m)" in ln)
    assert int(row.split("│")[2]) == round(plan["metrics"]["L_km"] * 1000)
    row = next(ln for ln in proc.stdout.splitlines() if "time / energy / reserve" in ln)
    energy = round(plan["flight"]["total"]["energy_wh"])
    assert f"{energy} Wh / no usable energy set" in row
    row = next(ln for ln in proc.stdout.splitlines() if "route from" in ln)
    refined = ", refined" if plan["refine"]["changed"] else ""
    assert row.split("│")[2].strip() == plan["refine"]["route_from"] + refined


def test_seeds_reuse_one_environment_and_match_single_runs(tmp_path):
    scene = tiny_toml(tmp_path)
    proc = run_cli("-v", "plan", str(scene), "--out", "many", "--seeds", "0-1,4", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sum("environment:" in ln for ln in proc.stderr.splitlines()) == 1  # built once
    summary = json.loads((tmp_path / "many" / "seeds.json").read_text())
    assert summary["seeds"] == [0, 1, 4] and summary["safe"] == 3
    rows = [ln for ln in proc.stdout.splitlines() if ln.startswith("│")]
    assert [r.split("│")[1].strip() for r in rows] == ["0", "1", "4"]
    assert all("safe" in r for r in rows) and "L (m)" in proc.stdout
    one = run_cli("plan", str(scene), "--out", "one", "--seed", "4", "--no-figures", cwd=tmp_path)
    assert one.returncode == 0, one.stderr
    single = json.loads((tmp_path / "one" / "plan.json").read_text())
    seeded = json.loads((tmp_path / "many" / "seed-4" / "plan.json").read_text())
    assert seeded["seed"] == 4 and seeded["waypoints"] == single["waypoints"]
    assert summary["runs"][2]["L_km"] == single["metrics"]["L_km"]
    assert proc.stderr.count("route.geojson skipped") == 1
    for bad in ("3-1", "x", "1,1", "-2"):
        proc = run_cli("plan", str(scene), "--seeds", bad, cwd=tmp_path)
        assert proc.returncode == 2 and proc.stderr.startswith("error: --seeds"), bad


def test_seeds_exit_3_when_any_run_is_not_safe(tmp_path):
    s = small_scenario()
    s.uav.max_pitch_deg = 1.0
    s.planner.route.refine = False  # the paper's method: no route keeps the limit
    scene = tmp_path / "steep.toml"
    scene.write_text(s.to_toml())
    proc = run_cli("plan", str(scene), "--out", "o", "--seeds", "0,1", "--json", cwd=tmp_path)
    assert proc.returncode == 3
    summary = json.loads(proc.stdout)
    assert [r["status"] for r in summary["runs"]] == ["unsafe", "unsafe"]
    assert proc.stderr.strip().splitlines()[-1] == "unsafe: 2 of 2 runs not safe (seeds 0, 1)"
    assert all((tmp_path / "o" / f"seed-{n}" / "plan.json").is_file() for n in (0, 1))


def test_unknown_scenario_lists_the_built_in_names(tmp_path):
    from vastpath.scenario import builtin_names

    proc = run("nosuch", cwd=tmp_path)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert proc.stderr.startswith("error: scenario: 'nosuch'")
    assert all(name in proc.stderr for name in builtin_names())


def test_a_rerun_without_figures_removes_the_older_runs_figures(tmp_path):
    scene = tmp_path / "small.toml"
    scene.write_text(small_scenario().to_toml())
    assert run(str(scene), "--out", "out", "--seed", "5", cwd=tmp_path).returncode == 0
    out = tmp_path / "out"
    assert (out / "report.html").exists() and (out / "manifest.json").exists()
    again = run(str(scene), "--out", "out", "--seed", "5", "--no-figures", cwd=tmp_path)
    assert again.returncode == 0
    names = {p.name for p in out.iterdir()}
    assert "report.html" not in names and "fig16_convergence.png" not in names
    listed = {f["name"] for f in json.loads((out / "manifest.json").read_text())["files"]}
    assert "plan.json" in listed and "report.html" not in listed


def test_the_plan_freezes_the_heap_it_has_imported_before_the_workers_fork():
    import gc

    from vastpath.cli.plan_cmd import figure_workers

    gc.unfreeze()
    try:
        with figure_workers(False) as workers:
            assert workers is None
            assert gc.get_freeze_count() > 0  # later collections skip the imported objects
    finally:
        gc.unfreeze()


def _rss_mib() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20


@pytest.mark.skipif(sys.platform != "linux", reason="glibc's malloc_trim")
def test_memory_the_plan_has_freed_goes_back_before_the_outputs():
    import ctypes

    from vastpath.cli.plan_cmd import release_freed_memory

    if getattr(ctypes.CDLL(None), "malloc_trim", None) is None:
        pytest.skip("not glibc")
    blocks = [np.ones(12_000) for _ in range(1000)]  # 96 KB each: heap, not mmap, ~92 MiB
    del blocks[:-1]  # freed, but the allocator keeps the pages (the last block pins the top)
    before = _rss_mib()
    release_freed_memory()
    assert before - _rss_mib() > 50
