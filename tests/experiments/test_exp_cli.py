"""``vastpath experiment``: outputs on a tiny setting, one-line errors with exit status 2."""

from __future__ import annotations

import csv
import sys

import pytest

from vastpath.cli import main
from vastpath.experiments.comparison import CSV_COLUMNS


def vastpath(monkeypatch, *args: str) -> int:
    monkeypatch.setattr(sys, "argv", ["vastpath", *args])
    try:
        main()
    except SystemExit as exit_:
        return int(exit_.code or 0)
    return 0


def test_table4_writes_the_exact_columns(monkeypatch, tmp_path, capsys):
    out = tmp_path / "out"
    args = ("experiment", "table4", "--runs", "2", "--iters", "20", "--out", str(out))
    assert vastpath(monkeypatch, *args, "--executor", "serial") == 0
    with (out / "table4.csv").open() as handle:
        rows = list(csv.reader(handle))
    assert tuple(rows[0]) == CSV_COLUMNS
    assert len(rows) == 1 + 6 * 4
    assert {(r[0], r[1]) for r in rows[1:]} == {
        (f, a)
        for f in ("F1", "F2", "F3", "F4", "F5", "F6")
        for a in ("dbo", "ssa", "igwo", "amdbo")
    }
    assert all((r[8] == "") == (r[1] == "amdbo") for r in rows[1:])
    assert "20 iterations per run" in (out / "table4.md").read_text()
    assert str(out / "table4.csv") in capsys.readouterr().out


def test_list_names_the_paper_experiments(monkeypatch, capsys):
    assert vastpath(monkeypatch, "experiment", "--list") == 0
    listed = capsys.readouterr().out
    assert all(name in listed for name in ("table3", "table4", "table5", "fig10"))


@pytest.mark.parametrize(
    ("args", "field"),
    [
        (("nope",), "experiment"),
        (("table4", "--runs", "0"), "runs"),
        (("table4", "--runs", "abc"), "runs"),
        (("table4", "--iters", "-5"), "iters"),
        (("table4", "--seed", "x"), "seed"),
        (("table4", "--budget", "seconds"), "budget"),
        (("table4", "--executor", "threads"), "--executor"),
        (("table4", "--executor", "serial", "--scheduler", "tcp://h:1"), "--scheduler"),
        ((), "name"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(monkeypatch, tmp_path, capsys, args, field):
    assert vastpath(monkeypatch, "experiment", *args, "--out", str(tmp_path)) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"error: {field}:") and "\n" not in err
    assert not (tmp_path / "results.sqlite").exists()
