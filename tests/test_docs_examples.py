"""The Python snippets of the documentation run: every ```python block of a page, in order, in
one namespace per page, in an empty folder, in a fresh interpreter (the snippets file
components in the registries, which must not leak into other tests)."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)

RUN_BLOCKS = """\
import json, sys
namespace = {"__name__": "__main__"}
for name, code in json.load(sys.stdin):
    exec(compile(code, name, "exec"), namespace)
"""
"""The child's program: the blocks ``(name, code)`` from stdin, run one after the other."""


def blocks(page: Path) -> list[tuple[str, str]]:
    """The ```python blocks of ``page`` as ``(name, code)``; the code is padded with blank
    lines so that a traceback gives the page's own line numbers."""
    text = page.read_text(encoding="utf-8")
    found = []
    for match in BLOCK.finditer(text):
        first = text.count("\n", 0, match.start(1))
        found.append((str(page), "\n" * first + match.group(1)))
    return found


def run_blocks(code: list[tuple[str, str]], folder: Path) -> subprocess.CompletedProcess:
    """Run the blocks in a fresh interpreter in ``folder``."""
    return subprocess.run([sys.executable, "-c", RUN_BLOCKS], input=json.dumps(code),
                          capture_output=True, text=True, cwd=folder, timeout=600)  # fmt: skip


@pytest.mark.parametrize("page", ["library.md", "index.md", "cost.md"])
def test_the_python_snippets_of_a_page_run(page, tmp_path):
    code = blocks(ROOT / "docs/site" / page)
    assert len(code) >= (10 if page == "library.md" else 1)
    proc = run_blocks(code, tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]


def test_a_broken_snippet_fails_and_names_its_page_line(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# A page\n\n```python\nx = 1\n```\n\ntext\n\n```python\n"
                    "assert x == 1\nassert x == 2\n```\n", encoding="utf-8")  # fmt: skip
    code = blocks(page)
    assert [c.strip() for _, c in code] == ["x = 1", "assert x == 1\nassert x == 2"]
    proc = run_blocks(code, tmp_path)
    assert proc.returncode != 0
    assert f'File "{page}", line 11' in proc.stderr and "AssertionError" in proc.stderr
