"""CLI habits: global options anywhere, -q the same on every command, --iterations, help with
real metavars and no markup, and user text printed without terminal control sequences."""

from __future__ import annotations

import json
import re

import pytest
from tests.exports.test_export import ground_plan

from vastpath.cli.root import hoist_global_options, printable

COMMANDS = [["plan"], ["map"], ["export"], ["replan"], ["plan-batch"], ["experiment"],
            ["scenario", "list"], ["scenario", "show"], ["scenario", "check"],
            ["scenario", "new"], []]  # fmt: skip


@pytest.mark.parametrize(
    ("args", "hoisted"),
    [(["plan", "m1", "-q"], ["-q", "plan", "m1"]),
     (["export", "p.json", "-vv", "-f", "qgc"], ["-vv", "export", "p.json", "-f", "qgc"]),
     (["-v", "plan", "--verbose"], ["-v", "--verbose", "plan"]),
     (["plan", "--", "-q"], ["plan", "--", "-q"]),  # after --: an argument
     (["plan", "--quietly"], ["plan", "--quietly"])],
)  # fmt: skip
def test_global_flags_move_before_the_sub_command(args, hoisted):
    assert hoist_global_options(args) == hoisted


@pytest.mark.parametrize(
    ("text", "expected"),
    [("\x1b[31mred\x1b[0m", "red"), ("\x1b]0;title\x07name", "name"),
     ("\x1b]8;;http://x\x1b\\link", "link"), ("a\x9b2Jb", "ab"), ("bell\x07", "bell?"),
     ("tab\tnew\nline é", "tab\tnew\nline é"), ("nul\x00del\x7f", "nul?del?")],
)  # fmt: skip
def test_printable_strips_escape_sequences_and_controls(text, expected):
    assert printable(text) == expected


def test_q_after_the_sub_command_silences_export(tmp_path, run_cli):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(ground_plan()))
    proc = run_cli("export", str(path), "-f", "qgc", "-q")
    assert proc.returncode == 0 and proc.stdout == "" and proc.stderr == ""
    proc = run_cli("export", str(path), "-f", "kml")
    assert proc.returncode == 0 and "wrote" in proc.stderr


def test_a_file_name_with_escape_sequences_is_printed_harmless(tmp_path, run_cli):
    bad = tmp_path / "evil\x1b[2J\x1b]0;pwned\x07.json"
    proc = run_cli("export", str(bad))
    assert proc.returncode == 2 and "evil" in proc.stderr
    assert "\x1b" not in proc.stderr and "\x07" not in proc.stderr


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: " ".join(c) or "root")
def test_help_has_real_metavars_and_no_markup(command, run_cli):
    proc = run_cli(*command, "--help")
    assert proc.returncode == 0
    text = proc.stdout
    for leak in ("<bool>", "<str>", "<int>", "<float>", "<path>", "``", ":func:", ":class:"):
        assert leak not in text, (leak, text)
    assert not re.search(r"--help\s+HELP", text)  # a flag takes no value


def test_plan_help_promises_only_what_plan_writes(run_cli):
    text = " ".join(run_cli("plan", "--help").stdout.split())
    assert "--iterations" in text and "N" in text
    assert "15" not in text.replace("Figs. 13b", "")  # no Fig. 15: plan never writes it


def test_iterations_and_q_on_plan_and_replan(tmp_path, run_cli):
    out = tmp_path / "o"
    proc = run_cli("plan", "m1", "--iterations", "3", "--no-figures", "--out", str(out), "-q")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""
    assert json.loads((out / "plan.json").read_text())["history"]["iterations"] == 3
    proc = run_cli("replan", str(out / "plan.json"), "--from", "2", "--out", str(tmp_path / "r"),
                   "-q")  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""
    proc = run_cli("plan", "m1", "--iterations", "0", "--out", str(out))
    assert proc.returncode == 2 and "--iterations" in proc.stderr


def test_the_summary_title_names_the_units(tmp_path, run_cli):
    proc = run_cli("plan", "m1", "--iterations", "2", "--no-figures", "--out", str(tmp_path))
    assert proc.returncode == 0, proc.stderr
    text = " ".join(proc.stdout.split())
    unit = "m" if "lengths in m," in text else "km"
    assert f"lengths in {unit}, heights in m, angles in rad" in text
    assert f"L ({unit})" in text and f"Df ({unit})" in text


def test_q_silences_an_experiment_but_keeps_its_files(tmp_path, run_cli):
    args = ("experiment", "table4", "--runs", "1", "--iters", "5", "--executor", "serial")
    proc = run_cli(*args, "--out", str(tmp_path), "-q")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "" and proc.stderr == ""
    assert (tmp_path / "table4.csv").is_file()
    proc = run_cli(*args, "--out", str(tmp_path / "loud"))
    assert str(tmp_path / "loud" / "table4.csv") in proc.stdout
