"""The library raises InputError in its own words: an argument or a file field, never a
command-line option (the CLI maps them to its options in one table, ``cli/flags.py``)."""

import ast
from pathlib import Path

import pytest

from vastpath.cli.flags import FLAGS, flag_of, in_flags
from vastpath.errors import InputError

SRC = Path(__file__).resolve().parents[1] / "src" / "vastpath"
RAISERS = {"InputError", "ExportRefused"}


def _field_texts(tree: ast.AST) -> list[tuple[int, str]]:
    """The literal text that names the field of every InputError-like call (the first argument,
    or ``field=``), and every ``field`` parameter's default."""
    found = []
    for node in ast.walk(tree):
        args: list[ast.expr] = []
        if isinstance(node, ast.Call):
            name = getattr(node.func, "id", getattr(node.func, "attr", ""))
            if name in RAISERS:
                args = [kw.value for kw in node.keywords if kw.arg == "field"]
                args += node.args[:1] if name != "ExportRefused" else node.args[1:2]
        elif isinstance(node, ast.arguments):
            named = node.posonlyargs + node.args + node.kwonlyargs
            defaults = [None] * (len(node.posonlyargs + node.args) - len(node.defaults))
            defaults += node.defaults + node.kw_defaults
            args = [d for a, d in zip(named, defaults, strict=True) if a.arg == "field" and d]
        for arg in args:
            if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                found.append((arg.lineno, arg.value))
            elif isinstance(arg, ast.JoinedStr) and isinstance(arg.values[0], ast.Constant):
                found.append((arg.lineno, str(arg.values[0].value)))
    return found


def test_the_library_never_names_a_command_line_option():
    modules = [p for p in SRC.rglob("*.py") if "cli" not in p.relative_to(SRC).parts]
    assert len(modules) > 100  # the whole library is scanned
    flags = [
        f"{p.relative_to(SRC)}:{line} {text}"
        for p in modules
        for line, text in _field_texts(ast.parse(p.read_text()))
        if text.startswith("-")
    ]
    assert flags == []


def test_the_scan_sees_a_flag_where_one_is_raised():
    code = 'def f(x, field="--x"):\n    raise InputError("--from", "p")\nExportRefused("p", "--y")'
    assert sorted(t for _, t in _field_texts(ast.parse(code))) == ["--from", "--x", "--y"]


def test_the_table_maps_only_library_names_to_options():
    for command, table in FLAGS.items():
        assert table, command
        for field, flag in table.items():
            assert not field.startswith("-") and flag.startswith("--"), (command, field)
            assert flag_of(command, field) == flag
    assert flag_of("scenario new", "environment.wind", "units 'km' ...") == "--wind-units"
    assert flag_of("export", "plan.waypoints") == "plan.waypoints"  # a file field stays


@pytest.mark.parametrize(
    ("command", "field", "flag"),
    [("replan", "position", "--from"), ("replan", "updates", "--update"),
     ("export", "fmt", "--format"), ("export", "cruise_speed_ms", "--cruise-speed"),
     ("export", "plan.status", "plan.status"), ("plan", "origin", "--origin")],
)  # fmt: skip
def test_a_command_re_raises_in_its_options(command, field, flag):
    with pytest.raises(InputError) as err, in_flags(command):
        raise InputError(field, "the problem")
    assert (err.value.field, err.value.problem) == (flag, "the problem")
