"""Fixtures of the real-world tests."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable

import pytest


@pytest.fixture
def run_cli() -> Callable[..., subprocess.CompletedProcess]:
    """Run ``vastpath ARGS...`` in a fresh interpreter."""

    def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "-m", "vastpath", *args],
            capture_output=True,
            text=True,
            timeout=timeout,
        )

    return run
