"""`vastpath export` on bad or unsafe plans: exit 2 (bad input) or 3 (refused), exactly one
stderr line naming the option, file or field, no traceback, and nothing new in the folder."""

from __future__ import annotations

import copy
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from tests.exports.test_export import geo_plan, local_plan
from tests.helpers.cli import one_line

from vastpath.atomic import json_text, write_json


def files(folder: Path) -> set[str]:
    """Every name in ``folder``, hidden temporaries included."""
    return {p.name for p in folder.iterdir()}


def with_wp(key: str, value, index: int = 2, plan: dict | None = None) -> dict:
    plan = copy.deepcopy(plan or geo_plan())
    plan["waypoints"][index][key] = value
    return plan


def without(key: str, index: int = 1) -> dict:
    plan = local_plan()
    del plan["waypoints"][index][key]
    return plan


def unsafe(**extra) -> dict:
    plan = geo_plan()
    plan.update(status="unsafe", status_reason="2 wind-cylinder penetrations",
                violations=[{"kind": "cylinder"}, {"kind": "cylinder"}], **extra)  # fmt: skip
    return plan


def legacy(violations) -> dict:
    plan = geo_plan()
    del plan["status"], plan["status_reason"]
    if violations is None:
        del plan["violations"]
    else:
        plan["violations"] = violations
    return plan


def run_export(run_cli, tmp_path: Path, plan_text: str, *args: str):
    path = tmp_path / "plan.json"
    path.write_text(plan_text, encoding="utf-8")
    before = files(tmp_path)
    proc = run_cli("export", str(path), *args)
    return proc, before


# --------------------------------------------------------------------------- exit 2

BAD_WAYPOINTS = [
    (with_wp("alt_m", True), "plan.waypoints[2].alt_m"),
    (with_wp("alt_m", False), "plan.waypoints[2].alt_m"),
    (with_wp("alt_m", "700"), "plan.waypoints[2].alt_m"),
    (with_wp("alt_m", None), "plan.waypoints[2].alt_m"),
    (with_wp("alt_m", [400.0]), "plan.waypoints[2].alt_m"),
    (with_wp("alt_m", {"value": 400.0}), "plan.waypoints[2].alt_m"),
    (with_wp("lat", True, 0), "plan.waypoints[0].lat"),
    (with_wp("lat", 95.0, 4), "plan.waypoints[4].lat"),
    (with_wp("lon", "east", 3), "plan.waypoints[3].lon"),
    (with_wp("x_km", [[1.0]], 1), "plan.waypoints[1].x_km"),
    (without("y_km", 1), "plan.waypoints[1].y_km"),
    ({**geo_plan(), "waypoints": geo_plan()["waypoints"][:1]}, "plan.waypoints"),
    ({**geo_plan(), "waypoints": {"0": {}}}, "plan.waypoints"),
    ({**geo_plan(), "waypoints": [1, 2, 3]}, "plan.waypoints[0]"),
    ({**geo_plan(), "status": "maybe"}, "plan.status"),
    ({**geo_plan(), "status": 1}, "plan.status"),
    ({**geo_plan(), "violations": [{"kind": "band"}]}, "plan.status"),  # "safe" with violations
    ({**legacy([]), "violations": "none"}, "plan.violations"),
    ({**geo_plan(), "status_reason": ["x"]}, "plan.status_reason"),
    ({**geo_plan(), "terrain": "moon"}, "plan.terrain"),
    ({**geo_plan(), "terrain": 1}, "plan.terrain"),
    (with_wp("ground_m", "low", 0), "plan.waypoints[0].ground_m"),
    (with_wp("ground_m", 1e5, 0), "plan.waypoints[0].ground_m"),
]


@pytest.mark.parametrize(("plan", "field"), BAD_WAYPOINTS)
def test_bad_plan_values_name_the_waypoint_and_field(tmp_path, run_cli, plan, field):
    args = ("--origin", "49.165,-123.94") if "lat" not in str(plan["waypoints"]) else ()
    proc, before = run_export(run_cli, tmp_path, json.dumps(plan), "-f", "qgc", *args)
    one_line(proc, field)
    assert files(tmp_path) == before


@pytest.mark.parametrize(
    "text",
    [
        json.dumps(geo_plan()).replace('"alt_m": 400.0', '"alt_m": NaN', 1),
        json.dumps(geo_plan()).replace('"alt_m": 400.0', '"alt_m": Infinity', 1),
        json.dumps(geo_plan()).replace('"alt_m": 400.0', '"alt_m": -Infinity', 1),
        json.dumps(geo_plan()).replace('"alt_m": 400.0', '"alt_m": 1e400', 1),  # parses as inf
        "[" * 100_000 + "]" * 100_000,
        "{not json",
        "[1, 2]",
        "",
    ],
    ids=["nan", "inf", "-inf", "1e400", "deep", "broken", "list", "empty"],
)
def test_non_finite_broken_or_deep_plan_json_is_refused(tmp_path, run_cli, text):
    assert '"alt_m": 400.0' in json.dumps(geo_plan())
    proc, before = run_export(run_cli, tmp_path, text)
    line = one_line(proc)
    assert ("plan.waypoints[0].alt_m" if "1e400" in text else "plan.json") in line
    assert files(tmp_path) == before


@pytest.mark.parametrize(
    ("args", "option"),
    [
        (["--home-alt", "nan", "--altitude", "relative", "-f", "qgc"], "--home-alt"),
        (["--home-alt", "inf", "--altitude", "relative", "-f", "qgc"], "--home-alt"),
        (["--home-alt", "-inf", "-f", "wpl"], "--home-alt"),
        (["--home-alt", "NaN", "-f", "kml"], "--home-alt"),
        (["--home-alt", "tall", "-f", "qgc"], "--home-alt"),
        (["--home-alt", "1e6", "--altitude", "relative", "-f", "qgc"], "--home-alt"),
        (["--altitude", "relative", "-f", "qgc"], "--home-alt"),  # needed, not given
        (["--altitude", "agl", "-f", "qgc"], "--altitude"),
        (["--altitude", "relative", "--home-alt", "10", "-f", "kml"], "--altitude"),
        (["--format", "shp"], "--format"),
        (["--origin", "nan,nan"], "--origin"),
        (["--origin", "49,-123"], "--origin"),  # the plan has lat/lon already
        (["-o", "plan.json"], "--out"),  # would overwrite the plan
        (["-o", "."], "--out"),  # a folder
        (["-o", "m.kml", "-f", "qgc"], "--out"),  # another format's suffix
        (["--altitude", "terrain", "-f", "qgc"], "--altitude"),  # the plan has no agl_m
        (["--vehicle", "blimp", "-f", "qgc"], "--vehicle"),
        (["--firmware", "inav", "-f", "qgc"], "--firmware"),
        (["--cruise-speed", "0", "-f", "qgc"], "--cruise-speed"),
        (["--cruise-speed", "fast", "-f", "qgc"], "--cruise-speed"),
        (["--hover-speed", "nan", "-f", "qgc"], "--hover-speed"),
        (["--hover-speed", "1e9", "-f", "qgc"], "--hover-speed"),
    ],
)
def test_bad_options_name_the_option(tmp_path, run_cli, monkeypatch, args, option):
    monkeypatch.chdir(tmp_path)
    proc, before = run_export(run_cli, tmp_path, json.dumps(geo_plan()), *args)
    one_line(proc, option)
    assert files(tmp_path) == before
    assert json.loads((tmp_path / "plan.json").read_text()) == geo_plan()


def test_unreadable_plans_name_the_file(tmp_path, run_cli):
    (tmp_path / "latin1.json").write_bytes(b'{"method": "\xe9"}')
    (tmp_path / "folder.json").mkdir()
    before = files(tmp_path)
    for name in ("latin1.json", "folder.json", "missing.json"):
        one_line(run_cli("export", str(tmp_path / name)), name)
    assert files(tmp_path) == before


# --------------------------------------------------------------------------- exit 3


@pytest.mark.parametrize("fmt", ["geojson", "kml", "qgc", "wpl"])
def test_unsafe_plan_is_refused_without_allow_violations(tmp_path, run_cli, fmt):
    proc, before = run_export(run_cli, tmp_path, json.dumps(unsafe()), "-f", fmt)
    one_line(proc, "unsafe", "2 violations", "--allow-violations", code=3)
    assert files(tmp_path) == before


INFEASIBLE = {**geo_plan(), "status": "infeasible", "status_reason": "walled", "waypoints": []}


@pytest.mark.parametrize(
    ("plan", "args", "words"),
    [
        (legacy([{"kind": "yaw"}]), [], ["unsafe", "1 violation"]),  # derived from violations
        (legacy(None), [], ["unsafe", "no violations list"]),
        (INFEASIBLE, ["--allow-violations"], ["infeasible", "no route"]),
        (unsafe(), ["--allow-violations", "-f", "wpl"], ["unsafe", "WPL"]),
    ],
    ids=["legacy-violations", "legacy-none", "infeasible", "wpl-allowed"],
)
def test_refusals_say_why(tmp_path, run_cli, plan, args, words):
    proc, before = run_export(run_cli, tmp_path, json.dumps(plan), *args)
    one_line(proc, *words, code=3)
    assert files(tmp_path) == before


def test_legacy_plan_without_violations_exports_as_safe(tmp_path, run_cli):
    proc, _ = run_export(run_cli, tmp_path, json.dumps(legacy([])), "-f", "qgc")
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "plan.plan").read_text())["vastpath"]["status"] == "safe"


# --------------------------------------------------------------------------- allowed, marked


def test_allowed_unsafe_exports_are_marked(tmp_path, run_cli):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(unsafe()))
    for fmt in ("geojson", "kml", "qgc"):
        proc = run_cli("export", str(path), "-f", fmt, "--allow-violations")
        assert proc.returncode == 0, proc.stderr
    qgc = json.loads((tmp_path / "plan.plan").read_text())["vastpath"]
    assert (qgc["status"], qgc["violations"]) == ("unsafe", 2)
    assert qgc["warning"].startswith("UNSAFE ROUTE")
    route = json.loads((tmp_path / "plan.geojson").read_text())["features"][0]["properties"]
    assert (route["status"], route["violations"]) == ("unsafe", 2)
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    doc = ET.parse(tmp_path / "plan.kml").getroot().find("k:Document", ns)
    assert doc.find("k:name", ns).text.endswith("[UNSAFE]")
    assert doc.find("k:description", ns).text.startswith("UNSAFE ROUTE")
    assert "2 wind-cylinder penetrations" in doc.find("k:description", ns).text


@pytest.mark.parametrize(
    "text", ["two\x00layer", "a\x1b[31mred", "x\ud800y", "line\nbreak\x0b", "<b>&amp;</b>"]
)
def test_control_characters_keep_kml_well_formed(tmp_path, run_cli, text):
    plan = unsafe(method=text)
    plan["status_reason"] = text
    proc, _ = run_export(run_cli, tmp_path, json.dumps(plan), "-f", "kml", "--allow-violations")
    assert proc.returncode == 0, proc.stderr
    raw = (tmp_path / "plan.kml").read_bytes()
    root = ET.fromstring(raw)  # well-formed XML 1.0
    name = root.find(
        "{http://www.opengis.net/kml/2.2}Document/{http://www.opengis.net/kml/2.2}name"
    )
    assert "\n" not in name.text and not any(ord(c) < 32 for c in name.text)


# --------------------------------------------------------------------------- strict JSON


def test_json_writer_never_writes_nan_or_infinity(tmp_path):
    import numpy as np

    data = {"cost": 1e308 * 10, "nan": float("nan"), "neg": -np.inf, "f32": np.float32(2.5)}
    data |= {"arr": np.array([1.0, np.inf]), "n": np.int64(3), "ok": [1, True, None, "s"]}
    text = json_text(data)
    assert "Infinity" not in text and "NaN" not in text
    parsed = json.loads(text, parse_constant=lambda c: pytest.fail(c))
    assert parsed == {"cost": None, "nan": None, "neg": None, "f32": 2.5, "arr": [1.0, None],
                      "n": 3, "ok": [1, True, None, "s"]}  # fmt: skip
    write_json(tmp_path / "x.json", data)
    assert json.loads((tmp_path / "x.json").read_text()) == parsed
    assert files(tmp_path) == {"x.json"}
