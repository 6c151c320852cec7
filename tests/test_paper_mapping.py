"""docs/paper-mapping.md cites only functions and tests that exist."""

import ast
import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TEXT = (ROOT / "docs" / "paper-mapping.md").read_text()

FUNCTIONS = sorted(set(re.findall(r"`(vastpath(?:\.\w+)+):([\w.]+)`", TEXT)))
TESTS = sorted(set(re.findall(r"`(tests/[\w/]+\.py)::(\w+)`", TEXT)))


def test_the_mapping_cites_functions_and_tests():
    assert len(FUNCTIONS) > 50 and len(TESTS) > 50


@pytest.mark.parametrize(("module", "name"), FUNCTIONS, ids=[f"{m}:{n}" for m, n in FUNCTIONS])
def test_a_cited_function_exists(module, name):
    obj = importlib.import_module(module)
    for part in name.split("."):
        assert hasattr(obj, part), f"{module}:{name} does not exist"
        obj = getattr(obj, part)


def _test_names(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    return {n.name for n in ast.walk(tree) if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)}


@pytest.mark.parametrize(("path", "name"), TESTS, ids=[f"{p}::{n}" for p, n in TESTS])
def test_a_cited_test_exists(path, name):
    file = ROOT / path
    assert file.exists(), f"{path} does not exist"
    assert name in _test_names(file), f"{path}::{name} does not exist"
