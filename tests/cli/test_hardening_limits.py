"""Issue 23, size limits overridden by ``VASTPATH_<NAME>`` or ``[limits]``: above the hard
ceiling (for cells, what this machine's memory holds) an override is refused by name before
anything is allocated; at or below it, it is taken."""

from __future__ import annotations

import pytest
from tests.cli.test_bad_inputs import files, one_line, scene, write_scene

from vastpath.scenario.limits import BYTES_PER_CELL, CEILINGS, ceiling, memory_bytes

MEMORY_CELLS = memory_bytes() // BYTES_PER_CELL

ENV_OVERRIDES = [  # (variable, value, scenario changes): each refused, naming the variable
    ("VASTPATH_MAX_CELLS", str(10**30), {"environment__resolution_km": 0.01}),
    ("VASTPATH_MAX_CELLS", str(10**13), {"environment__resolution_km": 0.01}),
    ("VASTPATH_MAX_CELLS", str(MEMORY_CELLS + 1), {"environment__resolution_km": 0.01}),
    ("VASTPATH_MAX_CELLS", str(2**63), {}),
    ("VASTPATH_MAX_CELLS", "1e30", {}),
    ("VASTPATH_MAX_CELLS", "-4", {}),
    ("VASTPATH_MAX_CELLS", "0", {}),
    ("VASTPATH_MAX_SUBREGIONS", str(10**9 + 1), {}),
    ("VASTPATH_MAX_SUBREGIONS", str(10**20), {}),
    ("VASTPATH_MAX_EVALUATIONS", str(10**12 + 1), {}),
    ("VASTPATH_MAX_EVALUATIONS", str(10**40), {}),
]


@pytest.mark.parametrize(("var", "value", "changes"), ENV_OVERRIDES)
def test_an_override_above_the_ceiling_is_refused(run_cli, tmp_path, monkeypatch, var, value,
                                                  changes):  # fmt: skip
    path = write_scene(tmp_path, scene(**changes))
    monkeypatch.setenv(var, value)
    before = files(tmp_path)
    one_line(run_cli("scenario", "check", str(path)), var)
    one_line(run_cli("map", str(path), "--out", str(tmp_path / "out")), var)
    assert files(tmp_path) == before


@pytest.mark.parametrize("excess", [1, 10**6, MEMORY_CELLS])
def test_a_scenario_limit_above_this_machines_memory_is_refused(run_cli, tmp_path, excess):
    path = write_scene(tmp_path, scene(limits={"max_cells": MEMORY_CELLS + excess}))
    one_line(run_cli("scenario", "check", str(path)), "limits.max_cells", "memory")


def test_the_ceiling_is_what_memory_holds(run_cli, tmp_path, monkeypatch):
    """At the ceiling the override is taken: 0.02 km over 45 km is 4500**2 cells."""
    assert ceiling("max_cells") == min(CEILINGS["max_cells"], MEMORY_CELLS)
    assert ceiling("max_subregions") == CEILINGS["max_subregions"]
    path = write_scene(tmp_path, scene(environment__resolution_km=0.02))
    monkeypatch.setenv("VASTPATH_MAX_CELLS", str(ceiling("max_cells")))
    assert run_cli("scenario", "check", str(path)).returncode == 0
    monkeypatch.setenv("VASTPATH_MAX_CELLS", str(4500**2 - 1))
    one_line(run_cli("scenario", "check", str(path)), "environment.resolution_km")
