"""Shared test configuration and the ``run_cli`` fixture."""

import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture
def run_cli():
    """``vastpath ARGS...`` in this process (:func:`tests.helpers.cli.run_cli`)."""
    from tests.helpers.cli import run_cli

    return run_cli
