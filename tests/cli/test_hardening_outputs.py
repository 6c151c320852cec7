"""Issue 23, where outputs go: ``export --out DIR/`` names a folder (refused, nothing written,
no ``DIR.kml``), a read-only file is not replaced, a permission error names the target (not
its temporary), and ``experiment`` into an unwritable folder prints one error line before any
progress. Each: exit 2, one stderr line naming the file."""

from __future__ import annotations

import json
import os
import stat
import tempfile
from pathlib import Path

import pytest
from tests.cli.test_bad_inputs import files, one_line

from vastpath.atomic import atomic_path, write_text

FORMATS = [("geojson", ".geojson"), ("kml", ".kml"), ("qgc", ".plan"), ("wpl", ".waypoints")]


@pytest.fixture
def plan_file(tmp_path, planned) -> Path:
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(planned[1]))
    return path


def export(run_cli, plan: Path, fmt: str, out: str):
    return run_cli("export", str(plan), "--format", fmt, "--out", out, "--allow-synthetic")


@pytest.fixture
def unwritable(tmp_path) -> Path:
    """A folder no file can be created in: ``/sys/kernel`` (refused even to root), else a
    folder without write permission."""
    for folder in (Path("/sys/kernel"), tmp_path / "locked"):
        folder.mkdir(exist_ok=True)
        if folder.parent == tmp_path:
            folder.chmod(0o555)
        try:
            with tempfile.TemporaryFile(dir=folder):
                pass
        except OSError:
            return folder
    pytest.skip("every folder here is writable")


@pytest.mark.parametrize("out", ["newdir/", "a/b/", "newdir" + os.sep, "./", "x.kml/"])
def test_an_out_that_names_a_folder_is_refused(run_cli, tmp_path, plan_file, out, monkeypatch):
    monkeypatch.chdir(tmp_path)
    before = files(tmp_path)
    one_line(export(run_cli, plan_file, "kml", out), "--out", out, "names a folder")
    assert files(tmp_path) == before  # no newdir.kml, no newdir/


@pytest.mark.parametrize(("fmt", "suffix"), FORMATS)
def test_a_read_only_file_is_not_replaced(run_cli, tmp_path, plan_file, fmt, suffix):
    target = tmp_path / f"mission{suffix}"
    target.write_text("keep me")
    target.chmod(stat.S_IRUSR | stat.S_IRGRP | stat.S_IROTH)
    before = files(tmp_path)
    one_line(export(run_cli, plan_file, fmt, str(target)), str(target), "read-only")
    assert target.read_text() == "keep me" and files(tmp_path) == before


@pytest.mark.parametrize(("fmt", "suffix"), FORMATS)
def test_a_permission_error_names_the_target(run_cli, plan_file, unwritable, fmt, suffix):
    target = unwritable / f"mission{suffix}"
    line = one_line(export(run_cli, plan_file, fmt, str(target)), f"{target}:")
    assert f".{target.name}." not in line  # not the temporary


@pytest.mark.parametrize("sub", ["", "results", "a/b"])
def test_experiment_into_an_unwritable_folder_is_one_line(run_cli, unwritable, sub):
    out = unwritable / sub if sub else unwritable
    proc = run_cli("experiment", "table3", "--runs", "1", "--iters", "2", "--executor", "serial",
                   "--out", str(out))  # fmt: skip
    one_line(proc, str(unwritable))
    assert proc.stdout == ""


def test_atomic_writes_name_the_target(unwritable, tmp_path):
    with pytest.raises(PermissionError) as err, atomic_path(unwritable / "f.txt"):
        pass
    assert err.value.filename == str(unwritable / "f.txt")
    ro = write_text(tmp_path / "ro.txt", "old")
    ro.chmod(0o444)
    with pytest.raises(PermissionError, match="read-only"):
        write_text(ro, "new")
    assert ro.read_text() == "old"
    ro.chmod(0o644)
    assert write_text(ro, "new").read_text() == "new"
