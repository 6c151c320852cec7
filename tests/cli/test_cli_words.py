"""The library cites its arguments in backticks; a command shows them as its options.

`vastpath.cli.flags.in_cli_words` rewrites what a command has an option for and leaves the
rest; errors, refusals and warnings of a command all go through it."""

from __future__ import annotations

import json
import warnings

import pytest
from tests.exports.test_bad_exports import unsafe
from tests.exports.test_export import local_plan

from vastpath.cli.flags import in_cli_words, in_flags
from vastpath.errors import InputError
from vastpath.exports import ExportRefused, export_plan


def test_cited_arguments_become_the_commands_options_and_nothing_else_changes():
    text = "give `home_alt_m`, or use `altitude` amsl; `fmt` qgc; `position` stays; home_alt_m"
    assert in_cli_words(text, "export") == (
        "give --home-alt, or use --altitude amsl; --format qgc; `position` stays; home_alt_m"
    )
    assert in_cli_words(text, "replan") == text.replace("`position`", "--from")
    assert in_cli_words(text) == text  # outside any command: the library's words


def test_inside_a_command_errors_and_warnings_speak_its_options():
    with pytest.raises(InputError) as info, in_flags("export"):
        raise InputError("home_alt_m", "give `home_alt_m`")
    assert (info.value.field, info.value.problem) == ("--home-alt", "give --home-alt")
    with pytest.raises(InputError) as info, in_flags("plan-batch"):
        raise InputError("plan.waypoints", "needs `executor` dask")
    assert (info.value.field, info.value.problem) == ("plan.waypoints", "needs --executor dask")
    with in_flags("export"):
        assert in_cli_words("`allow_violations`") == "--allow-violations"
    assert in_cli_words("`allow_violations`") == "`allow_violations`"  # the block is over


def test_the_api_names_its_arguments_and_the_command_line_its_options(tmp_path, run_cli):
    plan = tmp_path / "unsafe.json"
    plan.write_text(json.dumps(unsafe()))
    with pytest.raises(ExportRefused, match="`allow_violations` exports it") as info:
        export_plan(unsafe(), "geojson", tmp_path / "r.geojson", allow_violations=False)
    assert "--" not in str(info.value)
    proc = run_cli("export", str(plan), "-f", "geojson")
    assert proc.returncode == 3 and "--allow-violations exports it" in proc.stdout + proc.stderr
    local = tmp_path / "local.json"
    local.write_text(json.dumps(local_plan()))
    with warnings.catch_warnings(), pytest.raises(InputError, match="give `origin`"):
        export_plan(local_plan(), "geojson", tmp_path / "l.geojson")
    proc = run_cli("export", str(local), "-f", "geojson")
    assert proc.returncode == 2 and "give --origin (lat, lon)" in proc.stderr
    assert "`" not in proc.stderr
