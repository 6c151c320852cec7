"""Issue 23, a hand-edited or damaged plan.json given to ``replan``: every case exits 2 with
one line naming the file or the field, no traceback, nothing written; a file of millions of
JSON values is refused by a count before it is parsed, in bounded memory."""

from __future__ import annotations

import copy
import json
import subprocess
import sys

import pytest
from tests.cli.test_bad_inputs import files, one_line

from vastpath.planfile.io import MAX_PLAN_BYTES, MAX_PLAN_VALUES


def _set(keys: str, value):
    def edit(d):
        *parents, last = keys.split(".")
        for k in parents:
            d = d[int(k)] if k.isdigit() else d[k]
        d[int(last) if last.isdigit() else last] = value

    return edit


EDITS = [  # (edit of the plan data, names in the error line)
    (_set("heading.sequence", ["a", "b"]), ["plan.heading.sequence[0]", "string"]),
    (_set("heading", 3), ["plan.heading", "object"]),
    (_set("heading.impassable", [10**12]), ["plan.heading.impassable[0]"]),
    (_set("heading.impassable", [10**9 - 1]), ["plan.heading.impassable[0]", "sub-region"]),
    (_set("heading.sequence", [-1, 7, 1]), ["plan.heading.sequence[0]"]),
    (_set("heading.sequence", [15, 300, 1]), ["plan.heading.sequence[1]", "sub-region"]),
    (_set("heading.sequence", []), ["plan.heading.sequence"]),
    (_set("waypoints.1.x_km", "3"), ["plan.waypoints[1].x_km"]),
    (_set("waypoints.1.alt_m", None), ["plan.waypoints[1].alt_m"]),
    (_set("waypoints.1", [1, 2, 3]), ["plan.waypoints[1]"]),
    (lambda d: d.__setitem__("waypoints", d["waypoints"][:1]), ["plan.waypoints", "two"]),
    (lambda d: d.pop("waypoints"), ["plan.waypoints", "missing"]),
    (_set("format_version", 99), ["plan.format_version"]),
    (_set("status", "great"), ["plan.status"]),
    (_set("seed", -3), ["plan.seed"]),
]


@pytest.mark.parametrize(("edit", "names"), EDITS)
def test_a_damaged_plan_is_refused_by_field(run_cli, tmp_path, planned, edit, names):
    scenario, data = planned
    data = copy.deepcopy(data)
    edit(data)
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(data))
    before = files(tmp_path)
    proc = run_cli("replan", str(path), "--from", "2", "--scenario", str(scenario),
                   "--out", str(tmp_path / "r"))  # fmt: skip
    one_line(proc, *names)
    assert files(tmp_path) == before


TEXTS = [  # (file text, words of the error line): the file is named
    ("[" * 100_000 + "]" * 100_000, ["nested too deeply"]),
    ('{"waypoints": [', ["not valid JSON"]),
    ('{"status": NaN}', ["NaN"]),
    ("[1, 2]", ["not a plan"]),
    ('{"waypoints": [' + ",".join(["{}"] * (MAX_PLAN_VALUES // 2)) + "]}", ["JSON values"]),
    ('{"violations": [' + ",".join(["1.5"] * (MAX_PLAN_VALUES + 1)) + "]}", ["JSON values"]),
]


@pytest.mark.parametrize(("text", "words"), TEXTS)
def test_a_broken_file_is_refused_by_name(run_cli, tmp_path, planned, text, words):
    path = tmp_path / "plan.json"
    path.write_text(text)
    proc = run_cli("replan", str(path), "--from", "2", "--scenario", str(planned[0]),
                   "--out", str(tmp_path / "r"))  # fmt: skip
    one_line(proc, str(path), *words)
    assert not (tmp_path / "r").exists()


def test_the_largest_value_bomb_is_refused_in_bounded_memory(tmp_path, planned):
    """64 MB of ``{},`` (22 million objects) peaked near 2 GB when parsed; counted first, the
    process stays under 600 MB (the imports alone take about 200 MB)."""
    path = tmp_path / "plan.json"
    n = (MAX_PLAN_BYTES - 100) // 3
    path.write_text('{"waypoints": [' + ",".join(["{}"] * n) + "]}")
    script = ("import resource, subprocess, sys; rc = subprocess.run(sys.argv[1:]).returncode; "
              "print(rc, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")  # fmt: skip
    cmd = [sys.executable, "-m", "vastpath", "replan", str(path), "--from", "2",
           "--scenario", str(planned[0]), "--out", str(tmp_path / "r")]  # fmt: skip
    proc = subprocess.run([sys.executable, "-c", script, *cmd], capture_output=True, text=True,
                          timeout=120, check=True)  # fmt: skip
    code, peak_kb = (int(v) for v in proc.stdout.split()[-2:])
    assert code == 2 and "JSON values" in proc.stderr, proc.stderr
    assert peak_kb < 600 * 1024, peak_kb
