"""Issue 11, bad input through the real entry point: size bombs refused before allocating,
deep nesting, rich markup in user text, strict numbers / booleans and planner names, SIGTERM
and stale outputs. Every bad case: exit 2, one stderr line naming the field or file, no
traceback, nothing new in the output folder (hidden temporaries included)."""

from __future__ import annotations

import functools
import json
import os
import signal
import subprocess
import sys
import textwrap
import tomllib
from pathlib import Path
from typing import Any

import pytest
import tomli_w
from tests.helpers import cli
from tests.helpers.pipeline_scenes import SYNTHETIC_FIELDS_TOML

from vastpath import scenario as sc
from vastpath.manifest import MANIFEST, read_manifest, scenario_hash, write_manifest

BASE = (
    """
name = "tiny"
[airspace]
start_km = [-40.0, 10.0]
radius_km = 45.0
[environment]
resolution_km = 1.5
"""
    + SYNTHETIC_FIELDS_TOML
    + """[decomposition]
sectors = [4, 8]
min_ring_km = 10.0
max_ring_km = 20.0
[planner.heading]
ants = 10
iterations = 10
[planner.route]
population = 10
iterations = 10
"""
)

GB = 2**30


def scene(**changes: Any) -> dict[str, Any]:
    """BASE with ``changes`` (dotted paths, e.g. ``airspace__radius_km``) applied."""
    data = tomllib.loads(BASE)
    for dotted, value in changes.items():
        *parents, key = dotted.split("__")
        node = data
        for p in parents:
            node = node.setdefault(p, {})
        node[key] = value
    return data


def write_scene(folder: Path, data: dict[str, Any], name: str = "s.toml") -> Path:
    path = folder / name
    path.write_text(tomli_w.dumps(data), encoding="utf-8")
    return path


def files(folder: Path) -> set[str]:
    """Every name under ``folder`` (recursively), hidden temporaries included."""
    return {str(p.relative_to(folder)) for p in folder.rglob("*")} if folder.exists() else set()


one_line = functools.partial(cli.one_line, start="error: ")
"""Exit 2, exactly one ``error:`` line holding each of the names, no traceback."""


# --------------------------------------------------------------------------- 1. sizes

SIZE_BOMBS = [  # (changes, field named); each would allocate GBs or run for days
    ({"airspace__radius_km": 1e9}, "airspace.radius_km"),
    ({"airspace__radius_km": 1e6, "environment__resolution_km": 100.0}, "airspace.radius_km"),
    ({"environment__resolution_km": 1e-6}, "environment.resolution_km"),
    ({"environment__resolution_km": 0.01}, "environment.resolution_km"),
    ({"environment__elevation__correlation_km": 1e-6}, "environment.elevation.correlation_km"),
    ({"environment__elevation__correlation_km": 0.5}, "environment.elevation.correlation_km"),
    ({"environment__visibility__correlation_km": 1e-3}, "environment.visibility.correlation_km"),
    ({"environment__wind__correlation_km": 0.05}, "environment.wind.correlation_km"),
    ({"decomposition__min_ring_km": 1e-6, "decomposition__max_ring_km": 1e-6},
     "decomposition.max_ring_km"),
    ({"decomposition__min_ring_km": 1e-3, "decomposition__max_ring_km": 2e-3},
     "decomposition.max_ring_km"),
    ({"planner__route__population": 1_000_000}, "planner.route.population"),
    ({"planner__route__population": 10_000, "planner__route__iterations": 100_000},
     "planner.route.population"),
    ({"planner__route__iterations": 10**12}, "planner.route.iterations"),
    ({"planner__heading__ants": 1_000_000}, "planner.heading.ants"),
    ({"planner__heading__ants": 10_000, "planner__heading__iterations": 10_000},
     "planner.heading.ants"),
    ({"planner__heading__iterations": 10**9}, "planner.heading.iterations"),
    ({"limits": {"max_cells": 100}}, "environment.resolution_km"),
]  # fmt: skip

SIZE_OTHER = [  # bounds on the other counts and sizes of the model
    ({"environment__wind__correlation_km": 1e6}, "environment.wind.correlation_km"),
    ({"airspace__start_km": [-4.0, 1.0], "airspace__radius_km": 5.0,
      "environment__wind__correlation_km": 20_000.0}, "environment.wind.correlation_km"),
    ({"decomposition__sectors": [4] * 100}, "decomposition.sectors"),
    ({"planner__seed": 2**64}, "planner.seed"),
    ({"environment__elevation__seed": -1}, "environment.elevation.seed"),
    ({"limits": {"max_cells": 0}}, "limits.max_cells"),
    ({"limits": {"max_evaluations": 10**15}}, "limits.max_evaluations"),
]  # fmt: skip


@pytest.mark.parametrize(("changes", "field"), SIZE_BOMBS + SIZE_OTHER)
def test_sizes_are_refused_from_the_settings(run_cli, tmp_path, changes, field):
    path = write_scene(tmp_path, scene(**changes))
    one_line(run_cli("scenario", "check", str(path)), field)


@pytest.mark.parametrize(("changes", "field"), SIZE_BOMBS[:10:3])
def test_map_refuses_sizes_before_writing_anything(run_cli, tmp_path, changes, field):
    path = write_scene(tmp_path, scene(**changes))
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("older")
    before = files(tmp_path)
    one_line(run_cli("map", str(path), "--out", str(out)), field)
    assert files(tmp_path) == before and (out / "keep.txt").read_text() == "older"


def test_limits_can_be_raised_and_lowered_per_process(run_cli, tmp_path, monkeypatch):
    fine = scene(environment__resolution_km=0.02)  # 4500 x 4500 cells
    path = write_scene(tmp_path, fine)
    one_line(run_cli("scenario", "check", str(path)), "environment.resolution_km", "10,000,000")
    monkeypatch.setenv("VASTPATH_MAX_CELLS", str(4500**2))
    assert run_cli("scenario", "check", str(path)).returncode == 0
    fine["limits"] = {"max_cells": 4500**2 - 1}  # the scenario's own limit wins
    one_line(run_cli("scenario", "check", str(write_scene(tmp_path, fine))), "4,500 x 4,500")
    monkeypatch.setenv("VASTPATH_MAX_CELLS", "lots")
    one_line(run_cli("scenario", "check", str(write_scene(tmp_path, scene()))),
             "VASTPATH_MAX_CELLS")  # fmt: skip


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (("--iters", "1000000000000"), "iters"),
        (("--iters", "100001"), "iters"),
        (("--runs", "1000000000"), "runs"),
        (("--iters", "1" * 5000), "iters"),
        (("--seed", str(2**64)), "seed"),
    ],
)
def test_experiment_refuses_huge_counts_before_any_run(run_cli, tmp_path, args, field):
    out = tmp_path / "res"
    one_line(run_cli("experiment", "fig9", *args, "--out", str(out), "--executor", "serial"),
             field)  # fmt: skip
    assert not out.exists()


BOMB_SCRIPT = textwrap.dedent(
    """
    import json, resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2**30, 2 * 2**30))
    from vastpath.cli import main
    codes = []
    for path in sys.argv[2:]:
        sys.argv = ["vastpath", "map", path, "--out", sys.argv[1]]
        try:
            main()
            codes.append(0)
        except SystemExit as e:
            codes.append(e.code)
        except MemoryError:
            codes.append("MemoryError")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    print(json.dumps({"codes": codes, "maxrss": rss}))
    """
)


def test_size_bombs_stay_under_1_gb_in_a_2_gb_address_space(tmp_path):
    """The real process, address space capped at 2 GB: every bomb exits 2, one line each,
    peak RSS under 1 GB, nothing written."""
    paths = [str(write_scene(tmp_path, scene(**c), f"b{i}.toml"))
             for i, (c, _) in enumerate(SIZE_BOMBS)]  # fmt: skip
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-c", BOMB_SCRIPT, str(out), *paths],
                          capture_output=True, text=True, timeout=120)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["codes"] == [2] * len(SIZE_BOMBS)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == len(SIZE_BOMBS) and "Traceback" not in proc.stderr
    for line, (_, field) in zip(lines, SIZE_BOMBS, strict=True):
        assert line.startswith(f"error: {field}: "), line
    assert result["maxrss"] < GB
    assert not out.exists()


# --------------------------------------------------------------------------- 2. nesting, plan.json

DEEP = 5000


def deep_toml(kind: str) -> str:
    if kind == "array":
        return BASE + f"extra = {'[' * DEEP}1{']' * DEEP}\n"
    return BASE.replace('name = "tiny"', f"name = {'{a = ' * DEEP}1{'}' * DEEP}")


@pytest.mark.parametrize("kind", ["array", "table"])
@pytest.mark.parametrize("command", ["scenario check", "map", "scenario show"])
def test_deep_toml_is_one_line(run_cli, tmp_path, kind, command):
    path = tmp_path / "deep.toml"
    path.write_text(deep_toml(kind), encoding="utf-8")
    before = files(tmp_path)
    extra = ("--out", str(tmp_path / "out")) if command == "map" else ()
    one_line(run_cli(*command.split(), str(path), *extra), str(path), "nested")
    assert files(tmp_path) == before


WP = {"x_km": -40.0, "y_km": 10.0, "alt_m": 2500.0}


def plan_text(**changes: Any) -> str:
    data: dict[str, Any] = {"scenario": "tiny", "method": "two-layer", "seed": 0, "status": "safe",
                            "waypoints": [dict(WP), dict(WP, x_km=0.0)]}  # fmt: skip
    data.update(changes)
    return json.dumps(data)


BAD_PLANS = [  # (plan.json text, names in the line); {path} is the file
    ("[" * 100_000 + "]" * 100_000, ["{path}", "nested"]),
    ('{"waypoints": ' + "[" * 100_000 + "]" * 100_000 + "}", ["{path}", "nested"]),
    (plan_text().replace("2500.0", "NaN", 1), ["{path}", "NaN"]),
    (plan_text().replace("2500.0", "Infinity", 1), ["{path}", "Infinity"]),
    ("[1, 2]", ["{path}", "not a plan"]),
    ("{", ["{path}", "not valid JSON"]),
    (plan_text(waypoints=[dict(WP, alt_m="700"), WP]), ["plan.waypoints[0].alt_m", "'700'"]),
    (plan_text(waypoints=[dict(WP, alt_m=True), WP]), ["plan.waypoints[0].alt_m", "true"]),
    (plan_text(waypoints=[WP, dict(WP, x_km=[[400]])]), ["plan.waypoints[1].x_km", "a list"]),
    (plan_text(waypoints=[WP, dict(WP, y_km={"a": 1})]), ["plan.waypoints[1].y_km"]),
    (plan_text(waypoints=[WP, dict(WP, alt_m=None)]), ["plan.waypoints[1].alt_m", "null"]),
    (plan_text(waypoints=[WP, {"x_km": 1.0, "y_km": 2.0}]), ["plan.waypoints[1].alt_m"]),
    (plan_text(waypoints=[1, 2]), ["plan.waypoints[0]", "object"]),
    (plan_text(waypoints="many"), ["{path}", "waypoints"]),
    (plan_text(waypoints=[]), ["{path}", "no waypoints"]),
    (plan_text().replace("2500.0", "1e400", 1), ["plan.waypoints[0].alt_m", "finite"]),
    (plan_text(replan=[]), ["plan.replan", "object"]),
    (plan_text(replan={"updates": [{"source": 3}]}), ["plan.replan.updates"]),
]  # fmt: skip


@pytest.mark.parametrize(("text", "names"), BAD_PLANS)
def test_replan_reads_plan_json_strictly(run_cli, tmp_path, text, names):
    path = tmp_path / "plan.json"
    path.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    before = files(tmp_path)
    proc = run_cli("replan", str(path), "--from", "1", "--out", str(out))
    one_line(proc, *(n.format(path=path) for n in names))
    assert files(tmp_path) == before


# --------------------------------------------------------------------------- 3. rich markup

MARKUP = ["[/]", "[bold]b[/bold]", "[red]", "a[/]b[link=x]c"]


@pytest.mark.parametrize("text", MARKUP)
def test_markup_in_paths_is_printed_literally(run_cli, tmp_path, text):
    folder = tmp_path / text.replace("/", "%")  # "[%]": a folder name with brackets
    folder.mkdir()
    bad = folder / f"x{text.replace('/', '')}.toml"  # missing file
    one_line(run_cli("scenario", "check", str(bad)), str(bad))
    (folder / "x[").mkdir()
    taken = folder / "x[" / "]taken"  # its path holds "[/]"
    taken.write_text("a file")
    one_line(run_cli("map", "m1", "--out", str(taken)), "--out", str(taken))
    one_line(run_cli("replan", str(bad), "--from", "1", "--out", str(folder / "o")), str(bad))
    one_line(run_cli("plan-batch", str(bad), "--out", str(folder / "b")), str(bad))
    one_line(run_cli("experiment", "fig9", "--out", str(taken)), str(taken))
    assert not (folder / "o").exists() and not (folder / "b").exists()


@pytest.mark.parametrize("name", ["tiny [/] [bold]x", "[red]red[/red] and [/]"])
def test_markup_in_a_scenario_name_is_kept(run_cli, tmp_path, name):
    path = write_scene(tmp_path, scene(name=name))
    proc = run_cli("scenario", "check", str(path))
    assert proc.returncode == 0 and proc.stdout.strip() == f"ok: {name}"
    bad = write_scene(tmp_path, scene(name=name, environment__resolution_km="1"))
    one_line(run_cli("scenario", "check", str(bad)), "environment.resolution_km")


# --------------------------------------------------------------------------- 4. accepted but wrong

STRICT = [  # (changes, field): a string, bool or float that is not meant
    ({"airspace__radius_km": "700"}, "airspace.radius_km"),
    ({"airspace__start_km": ["-40", 10.0]}, "airspace.start_km[0]"),
    ({"environment__resolution_km": "1.5"}, "environment.resolution_km"),
    ({"environment__resolution_km": True}, "environment.resolution_km"),
    ({"environment__elevation__mean": "2000"}, "environment.elevation.mean"),
    ({"environment__elevation__seed": "3"}, "environment.elevation.seed"),
    ({"obstacles": {"elevation_m": "5200"}}, "obstacles.elevation_m"),
    ({"decomposition__sectors": ["8", 16]}, "decomposition.sectors[0]"),
    ({"planner__adapt_corridor": "yes"}, "planner.adapt_corridor"),
    ({"planner__passable_corridor": 1}, "planner.passable_corridor"),
    ({"planner__seed": "3"}, "planner.seed"),
    ({"planner__seed": 3.0}, "planner.seed"),
    ({"planner__heading__ants": "50"}, "planner.heading.ants"),
    ({"planner__heading__ants": 50.5}, "planner.heading.ants"),
    ({"planner__route__population": True}, "planner.route.population"),
    ({"planner__route__weights": ["0.4", 0.3, 0.3]}, "planner.route.weights[0]"),
    ({"uav": {"max_pitch_deg": "30"}}, "uav.max_pitch_deg"),
    ({"planner__heading__method": "nope"}, "planner.heading.method"),
    ({"planner__heading__method": "amdbo"}, "planner.heading.method"),
    ({"planner__route__method": "nope"}, "planner.route.method"),
    ({"planner__route__method": ""}, "planner.route.method"),
    ({"planner__route__method": "iaco"}, "planner.route.method"),
]  # fmt: skip


@pytest.mark.parametrize(("changes", "field"), STRICT)
def test_scenario_check_refuses_what_would_be_coerced_or_unknown(run_cli, tmp_path, changes,
                                                                 field):  # fmt: skip
    path = write_scene(tmp_path, scene(**changes))
    one_line(run_cli("scenario", "check", str(path)), field)


def test_ints_are_still_floats_and_known_methods_pass():
    s = sc.from_dict(scene(airspace__radius_km=45, planner__heading__method="aco",
                           planner__route__method="pso"))  # fmt: skip
    assert s.airspace.radius_km == 45.0 and isinstance(s.airspace.radius_km, float)
    assert (s.planner.heading.method, s.planner.route.method) == ("aco", "pso")


# --------------------------------------------------------------------------- 5. leftovers

SIGTERM_SCRIPT = textwrap.dedent(
    """
    import sys, time
    import vastpath.viz.environment as viz
    from vastpath.atomic import atomic_path
    from vastpath.cli import main

    def slow_figure(ds, path, *args, **kwargs):
        with atomic_path(path) as tmp:
            tmp.write_bytes(b"half a figure")
            print("writing", flush=True)
            time.sleep(60)
        return path

    viz.plot_environment = slow_figure
    sys.argv = ["vastpath", "map", sys.argv[1], "--out", sys.argv[2]]
    main()
    """
)


def test_sigterm_during_outputs_leaves_no_temporary(tmp_path):
    path = write_scene(tmp_path, scene())
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-c", SIGTERM_SCRIPT, str(path), str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    try:
        for line in proc.stdout:
            if "writing" in line:
                break
        assert any(p.name.startswith(".fig11") for p in out.iterdir())  # the temporary
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=30)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "aborted"
    left = {p.name for p in out.iterdir()}
    assert not any(n.startswith(".") for n in left), left
    assert "fig11_environment.png" not in left and MANIFEST not in left


def _quick_figures(monkeypatch) -> None:
    """Figures as small files (drawing them is tested elsewhere; here only names matter)."""
    from vastpath.atomic import write_text

    def figure(*args: Any, **kwargs: Any) -> Path:
        path = next(a for a in args if isinstance(a, Path))
        return write_text(path, "figure")

    for module, names in (("environment", ["plot_environment"]), ("headings",
                          ["plot_heading_sequence"]), ("maps", ["plot_subregions",
                          "plot_probability"])):  # fmt: skip
        for name in names:
            monkeypatch.setattr(f"vastpath.viz.{module}.{name}", figure)


def test_map_writes_a_manifest_and_removes_stale_outputs(run_cli, tmp_path, monkeypatch):
    _quick_figures(monkeypatch)
    path = write_scene(tmp_path, scene())
    out = tmp_path / "out"
    out.mkdir()
    (out / "fig99_old.png").write_text("older run")
    (out / "notes.txt").write_text("by hand")
    (out / MANIFEST).write_text(json.dumps({"files": [{"name": "fig99_old.png"},
                                                      {"name": "../outside.txt"}]}))  # fmt: skip
    (tmp_path / "outside.txt").write_text("outside")
    proc = run_cli("map", str(path), "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    m = read_manifest(out)
    assert m["command"] == "map" and m["seed"] == 0 and m["vastpath"]
    assert m["scenario_sha256"] == scenario_hash(sc.load(path))
    names = [f["name"] for f in m["files"]]
    assert "map.json" in names and "fig13b_headings.png" in names
    for f in m["files"]:
        assert (out / f["name"]).stat().st_size == f["bytes"]
    assert m["removed_stale"] == ["fig99_old.png"] and not (out / "fig99_old.png").exists()
    assert m["unlisted"] == ["notes.txt"] and (out / "notes.txt").exists()
    assert (tmp_path / "outside.txt").exists()  # a name with a folder part is never removed


def test_manifest_ignores_a_broken_old_manifest_and_keeps_symlinks(tmp_path):
    s = sc.from_dict(scene())
    out = tmp_path / "out"
    out.mkdir()
    target = tmp_path / "elsewhere.txt"
    target.write_text("not ours")
    os.symlink(target, out / "link.txt")
    (out / "a.json").write_text("{}")
    (out / MANIFEST).write_text(json.dumps({"files": [{"name": "link.txt"}, "junk", {}]}))
    write_manifest(out, command="test", scenario=s, seed=None, files=[out / "a.json"])
    assert (out / "link.txt").is_symlink() and target.read_text() == "not ours"
    (out / MANIFEST).write_text("[" * 100_000)
    m = read_manifest(out)
    assert m is None
    write_manifest(out, command="test", scenario=s, seed=1, files=[out / "a.json"])
    m = read_manifest(out)
    assert m["seed"] == 1 and m["removed_stale"] == [] and m["unlisted"] == ["link.txt"]


@pytest.mark.parametrize("text", MARKUP)
def test_markup_in_a_warning_is_printed_whole(run_cli, tmp_path, monkeypatch, text):
    import warnings

    real = sc.resolve

    def resolve_with_warning(name: str | None) -> sc.Scenario:
        warnings.warn(f"odd file {text} here", UserWarning, stacklevel=1)
        return real(name)

    monkeypatch.setattr(sc, "resolve", resolve_with_warning)
    path = write_scene(tmp_path, scene())
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        proc = run_cli("scenario", "check", str(path))
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.strip().splitlines() == [f"warning: odd file {text} here"]


@pytest.mark.parametrize(("changes", "field"), [SIZE_BOMBS[0], SIZE_BOMBS[11], SIZE_BOMBS[14]])
def test_plan_refuses_sizes_before_writing_anything(run_cli, tmp_path, changes, field):
    path = write_scene(tmp_path, scene(**changes))
    before = files(tmp_path)
    one_line(run_cli("plan", str(path), "--out", str(tmp_path / "out")), field)
    assert files(tmp_path) == before
