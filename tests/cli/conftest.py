"""Fixtures of the CLI hardening tests."""

from __future__ import annotations

import json
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def planned(tmp_path_factory) -> tuple[Path, dict]:
    """A geo-referenced scenario file (target 30 N 90 E, 45 km airspace, 1.5 km cells) and
    the plan.json data of a plan of it."""
    from tests.cli.test_bad_inputs import scene, write_scene
    from tests.helpers.cli import run_cli

    folder = tmp_path_factory.mktemp("planned")
    path = write_scene(folder, scene(airspace__target_latlon=[30.0, 90.0]))
    assert run_cli("plan", str(path), "--out", str(folder / "p"), "--no-figures").returncode == 0
    return path, json.loads((folder / "p" / "plan.json").read_text())
