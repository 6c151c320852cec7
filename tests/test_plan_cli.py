"""`vastpath plan`: the files it writes, and exit status 2 on bad input."""

import json
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
from pipeline_scenes import small_scenario


def run(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "vastpath", "plan", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        timeout=120,
    )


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
    # a 1 degree pitch limit over rugged terrain: no route keeps it
    s = small_scenario()
    s.uav.max_pitch_deg = 1.0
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
