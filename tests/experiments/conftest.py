"""The paper's text for the tests that check numbers copied from it: ``VASTPATH_PAPER``, or
``shared/paper/`` beside the checkout; a test that needs it is skipped where it is absent."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

PAPER_NAME = "two-layer-uav-path-planning.txt"


def paper_path() -> Path:
    """Where the paper's text is looked for."""
    if os.environ.get("VASTPATH_PAPER"):
        return Path(os.environ["VASTPATH_PAPER"])
    return Path(__file__).resolve().parents[2] / ".." / "shared" / "paper" / PAPER_NAME


@pytest.fixture
def paper_text() -> str:
    """The paper's text; skips the test where it is absent."""
    path = paper_path()
    if not path.is_file():
        pytest.skip(f"needs the paper's text: not found at {path} (set VASTPATH_PAPER)")
    return path.read_text(encoding="utf-8")
