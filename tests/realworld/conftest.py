"""Fixtures of the real-world tests."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import pytest

from vastpath.cli import main


@pytest.fixture
def run_cli(capsys, monkeypatch) -> Callable[..., subprocess.CompletedProcess]:
    """Run ``vastpath ARGS...`` through the real entry point, in this process (fast: imports
    are shared); returns the exit status and the captured stdout / stderr."""

    def run(*args: str) -> subprocess.CompletedProcess:
        monkeypatch.setattr(sys, "argv", ["vastpath", *args])
        capsys.readouterr()
        try:
            main()
            code = 0
        except SystemExit as exit_:
            code = exit_.code if isinstance(exit_.code, int) else 1
        captured = capsys.readouterr()
        return subprocess.CompletedProcess(args, code, captured.out, captured.err)

    return run


@pytest.fixture(scope="session")
def salish_result():
    """A quick two-layer plan of the built-in real-terrain scenario (small budgets)."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    s = sc.builtin("salish")
    s.planner.heading.ants, s.planner.heading.iterations = 10, 15
    s.planner.path.population, s.planner.path.iterations = 12, 25
    return plan(s, "two-layer", rng=0)
