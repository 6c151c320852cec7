"""The documentation site (mkdocs.yml, docs/site/) builds in strict mode: every page, every
link between pages, and the API reference generated from the docstrings."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOOLS = ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python")

pytestmark = pytest.mark.skipif(
    any(importlib.util.find_spec(t.split(".")[0]) is None for t in TOOLS)
    or importlib.util.find_spec("mkdocstrings_handlers") is None,
    reason="docs tools not installed (pip install -e '.[docs]')",
)


def test_docs_site_builds_strict_with_the_api_reference(tmp_path):
    out = tmp_path / "site"
    env = os.environ | {"NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(ROOT / "mkdocs.yml"),
         "-d", str(out)],
        capture_output=True, text=True, timeout=300, cwd=ROOT, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    index = (out / "index.html").read_text(encoding="utf-8")
    assert "safety contract" in index.lower() and "Python API" in index and "plan_route" in index
    pages = {
        "api/api": ("load_scenario", "export"),
        "api/pipeline": ("prepare_environment", "plan_route"),
        "api/planfile": ("PlanFile", "read_plan_file", "plan_document", "constraints"),
        "api/scenario": ("RouteSettings", "preferred_agl_m", "start_agl_m", "RasterField"),
        "api/cost": ("RouteCost", "height_cost", "from_settings"),
        "api/constraints": ("band_profile", "check_route"),
        "api/kernels": ("band_violation", "near_clearance_km"),
        "cost": ("turn_km_per_rad", "clearance_km_per_unit", "scale_smoothness", "penalty"),
        "scenes": ("small-multirotor", "start_agl_m", "units"),
    }
    for page, names in pages.items():
        html = (out / page / "index.html").read_text(encoding="utf-8")
        for name in names:
            assert name in html, (page, name)
