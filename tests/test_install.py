"""The plain install reads what the built-in scenarios and the quickstart read, and every
extra is listed where a new user looks (README, docs site)."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def requirement_names(requirements: list[str]) -> set[str]:
    return {re.split(r"[\[<>=~! ;]", r, maxsplit=1)[0].lower() for r in requirements}


def test_the_geotiff_reader_needs_no_extra():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    core = requirement_names(project["dependencies"])
    # the GeoTIFF reader (env/io/opening.py: rioxarray, in dask chunks) and unit conversion
    assert {"rioxarray", "dask", "pint"} <= core
    sources = (ROOT / "src/vastpath/env/io/opening.py").read_text()
    assert "import rioxarray" in sources and "chunks=" in sources
    salish = (ROOT / "src/vastpath/scenarios/salish.toml").read_text()
    assert ".tif" in salish  # the built-in scenario that needs it


def test_every_extra_is_listed_in_the_readme_and_the_docs():
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    for page in ("README.md", "docs/site/index.md"):
        text = (ROOT / page).read_text()
        for extra in extras["optional-dependencies"]:
            assert f"`{extra}`" in text, (page, extra)
