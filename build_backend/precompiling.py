"""The build backend: setuptools' own, and an editable install that leaves numba's cache warm.

pip builds ``pip install -e .`` in an isolated environment that holds ``[build-system]
requires``: setuptools, and numba with what a plan imports, under the specifiers of ``[project]
dependencies`` (so the numba the cache was written by is, as a rule, the runtime's; numba
ignores a cache of another version). :func:`build_editable` builds as setuptools does, then
runs ``python -m vastpath.precompile`` on this tree's ``src`` in a subprocess, so the first
``vastpath plan`` loads the kernels from numba's cache instead of compiling them. The warm-up
never fails the build (an error or a timeout prints one warning line) and writes only into
``src`` (numba's cache and Python's bytecode beside the sources) or into ``NUMBA_CACHE_DIR``
when that is set; without it, it is skipped where ``src/vastpath`` is not writable (numba
would cache in the user's home instead). Every other hook is setuptools'.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from setuptools import build_meta
from setuptools.build_meta import (
    SetupRequirementsError,
    __legacy__,
    build_sdist,
    build_wheel,
    get_requires_for_build_editable,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

__all__ = [
    "SetupRequirementsError",
    "__legacy__",
    "build_editable",
    "build_sdist",
    "build_wheel",
    "get_requires_for_build_editable",
    "get_requires_for_build_sdist",
    "get_requires_for_build_wheel",
    "prepare_metadata_for_build_editable",
    "prepare_metadata_for_build_wheel",
    "warm_numba_cache",
]

SRC = Path(__file__).resolve().parents[1] / "src"
TIMEOUT_S = 900.0
"""The warm-up's wall-clock limit: it takes 5-15 s of CPU; a hung one must not hang pip."""

WARNING = "warning: vastpath's numba kernels were not precompiled (the first plan compiles them):"


def warm_numba_cache(src: Path = SRC, timeout: float = TIMEOUT_S) -> bool:
    """Run ``python -m vastpath.precompile`` with ``src`` first on the path; True when it ran to
    the end, else False after one warning line on stderr (never an exception)."""
    if "NUMBA_CACHE_DIR" not in os.environ and not os.access(src / "vastpath", os.W_OK):
        print(f"{WARNING} {src / 'vastpath'} is not writable", file=sys.stderr)
        return False
    path = os.pathsep.join([str(src), *(p for p in sys.path if p)])
    t0 = time.monotonic()
    try:
        subprocess.run(
            [sys.executable, "-m", "vastpath.precompile"],
            cwd=src,
            env={**os.environ, "PYTHONPATH": path},
            capture_output=True,
            text=True,
            timeout=timeout,
            check=True,
        )
    except subprocess.CalledProcessError as error:
        lines = [line for line in (error.stderr or "").splitlines() if line.strip()]
        print(f"{WARNING} {lines[-1] if lines else error}", file=sys.stderr)
        return False
    except (OSError, subprocess.SubprocessError) as error:
        print(f"{WARNING} {error}", file=sys.stderr)
        return False
    print(f"vastpath: numba kernels precompiled ({time.monotonic() - t0:.0f} s)", file=sys.stderr)
    return True


def build_editable(
    wheel_directory: str,
    config_settings: dict[str, str | list[str]] | None = None,
    metadata_directory: str | None = None,
) -> str:
    """setuptools' editable wheel, then :func:`warm_numba_cache` of this tree."""
    name = build_meta.build_editable(wheel_directory, config_settings, metadata_directory)
    warm_numba_cache()
    return name
