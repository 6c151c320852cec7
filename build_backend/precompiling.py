"""The build backend: setuptools' own, and an editable install and a wheel that carry the
kernels compiled ahead of time.

pip builds ``pip install -e .`` in an isolated environment. For an editable build,
:func:`get_requires_for_build_editable` asks for setuptools' needs and for what a plan imports
(:data:`PLAN_IMPORTS`, numba among them) under the specifiers of ``[project] dependencies``, so
pip resolves them as it does the runtime's (numpy's ABI for the extension; numba's version for
its cache, which ignores a cache written by another version). :func:`build_editable` builds as
setuptools does, then runs ``python -m vastpath.precompile`` on this tree's ``src`` in a
subprocess: it builds the kernels' ahead-of-time extension (``vastpath/_kernels_*.so``), or
fills numba's cache where it cannot, so the first ``vastpath plan`` compiles nothing. A wheel
(``pip install .``, :func:`build_wheel`) is setuptools' with that extension added and the tag
of this interpreter and platform, or setuptools' pure wheel where no extension could be built.
The step never fails the build (an error or a timeout prints one warning line) and writes only
into ``src`` (the extension, numba's cache and Python's bytecode beside the sources) or into
``NUMBA_CACHE_DIR`` when that is set; without it, it is skipped where ``src/vastpath`` is not
writable (numba would cache in the user's home instead). Sdists are setuptools'.
"""

from __future__ import annotations

import base64
import hashlib
import os
import re
import subprocess
import sys
import sysconfig
import time
import tomllib
import zipfile
from pathlib import Path

from setuptools import build_meta
from setuptools.build_meta import (
    SetupRequirementsError,
    __legacy__,
    build_sdist,
    get_requires_for_build_sdist,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

__all__ = [
    "SetupRequirementsError",
    "__legacy__",
    "add_extension",
    "build_editable",
    "build_sdist",
    "build_wheel",
    "current_extension",
    "get_requires_for_build_editable",
    "get_requires_for_build_sdist",
    "get_requires_for_build_wheel",
    "plan_requirements",
    "precompile_kernels",
    "prepare_metadata_for_build_editable",
    "prepare_metadata_for_build_wheel",
    "requirement_name",
]

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PLAN_IMPORTS = ("numpy", "scipy", "xarray", "pandas", "pydantic", "tomli-w", "pyproj", "shapely",
                "numba")  # fmt: skip
"""The distributions ``python -m vastpath.precompile`` imports (``[project] dependencies``)."""
TIMEOUT_S = 900.0
"""The warm-up's wall-clock limit: it takes 5-15 s of CPU; a hung one must not hang pip."""

WARNING = "warning: vastpath's kernels were not precompiled (the first plan compiles them):"


def _src_first(src: Path) -> dict[str, str]:
    """This process's environment with ``src`` first on the path, then the build's packages."""
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(src), *(p for p in sys.path if p)])}


def precompile_kernels(src: Path = SRC, timeout: float = TIMEOUT_S) -> bool:
    """Run ``python -m vastpath.precompile`` with ``src`` first on the path; True when it ran to
    the end, else False after one warning line on stderr (never an exception)."""
    if "NUMBA_CACHE_DIR" not in os.environ and not os.access(src / "vastpath", os.W_OK):
        print(f"{WARNING} {src / 'vastpath'} is not writable", file=sys.stderr)
        return False
    t0 = time.monotonic()
    try:
        subprocess.run(
            [sys.executable, "-m", "vastpath.precompile"],
            cwd=src,
            env=_src_first(src),
            capture_output=True,
            text=True,
            errors="replace",
            timeout=timeout,
            check=True,
        )
    except subprocess.CalledProcessError as error:
        lines = [line for line in (error.stderr or "").splitlines() if line.strip()]
        print(f"{WARNING} {lines[-1] if lines else error}", file=sys.stderr)
        return False
    except Exception as error:  # a timeout, no interpreter: whatever it is, the build goes on
        print(f"{WARNING} {error}", file=sys.stderr)
        return False
    print(f"vastpath: kernels precompiled ({time.monotonic() - t0:.0f} s)", file=sys.stderr)
    return True


def plan_requirements(pyproject: Path = ROOT / "pyproject.toml") -> list[str]:
    """The ``[project] dependencies`` of :data:`PLAN_IMPORTS`, as written there."""
    dependencies = tomllib.loads(pyproject.read_text())["project"]["dependencies"]
    return [d for d in dependencies if requirement_name(d) in PLAN_IMPORTS]


def requirement_name(requirement: str) -> str:
    """The distribution ``requirement`` names, normalised (PEP 503: ``tomli_w`` is ``tomli-w``)."""
    return re.sub(r"[-_.]+", "-", re.split(r"[\[<>=~!; ]", requirement, maxsplit=1)[0]).lower()


def get_requires_for_build_editable(
    config_settings: dict[str, str | list[str]] | None = None,
) -> list[str]:
    """setuptools' requirements for an editable build, and :func:`plan_requirements`."""
    return [*build_meta.get_requires_for_build_editable(config_settings), *plan_requirements()]


def build_editable(
    wheel_directory: str,
    config_settings: dict[str, str | list[str]] | None = None,
    metadata_directory: str | None = None,
) -> str:
    """setuptools' editable wheel, then :func:`precompile_kernels` of this tree."""
    name = build_meta.build_editable(wheel_directory, config_settings, metadata_directory)
    precompile_kernels()
    return name


def get_requires_for_build_wheel(
    config_settings: dict[str, str | list[str]] | None = None,
) -> list[str]:
    """setuptools' requirements for a wheel, and :func:`plan_requirements` (the extension's)."""
    return [*build_meta.get_requires_for_build_wheel(config_settings), *plan_requirements()]


def current_extension(src: Path = SRC) -> Path | None:
    """The kernels' extension of ``src``'s sources, where it is built (None otherwise)."""
    code = "from vastpath import compiled; print(compiled._extension_name())"
    try:
        run = subprocess.run([sys.executable, "-c", code], env=_src_first(src), cwd=src,
                             check=True, capture_output=True, text=True)  # fmt: skip
        name = run.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None
    return next((src / "vastpath").glob(f"{name}.*"), None)


def _record_hash(data: bytes) -> str:
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()


def add_extension(wheel: Path, extension: Path) -> Path:
    """``wheel`` again with ``extension`` in its ``vastpath`` package: tagged for this
    interpreter and platform (``cp311-cp311-linux_x86_64``; a pure wheel must hold no
    binary), its ``RECORD`` rewritten. The new wheel replaces ``wheel``; returns its path."""
    python = f"cp{sys.version_info.major}{sys.version_info.minor}"
    tag = f"{python}-{python}-{re.sub(r'[-.]', '_', sysconfig.get_platform())}"
    name, version = wheel.name.split("-")[:2]
    target = wheel.with_name(f"{name}-{version}-{tag}.whl")
    with zipfile.ZipFile(wheel) as old:
        files = {i.filename: old.read(i) for i in old.infolist() if not i.is_dir()}
    info = next(f.rsplit("/", 1)[0] for f in files if f.endswith(".dist-info/WHEEL"))
    files[f"vastpath/{extension.name}"] = extension.read_bytes()
    wheel_file = files[f"{info}/WHEEL"].decode()
    wheel_file = re.sub(r"(?m)^Root-Is-Purelib: true$", "Root-Is-Purelib: false", wheel_file)
    wheel_file = re.sub(r"(?m)^Tag: .*\n", "", wheel_file).rstrip("\n") + f"\nTag: {tag}\n\n"
    files[f"{info}/WHEEL"] = wheel_file.encode()
    record = f"{info}/RECORD"
    files.pop(record, None)
    lines = [f"{path},{_record_hash(data)},{len(data)}" for path, data in files.items()]
    files[record] = ("\n".join([*lines, f"{record},,"]) + "\n").encode()
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as new:
        for path, data in files.items():
            new.writestr(path, data)
    if target != wheel:
        wheel.unlink()
    return target


def build_wheel(
    wheel_directory: str,
    config_settings: dict[str, str | list[str]] | None = None,
    metadata_directory: str | None = None,
) -> str:
    """setuptools' wheel with the kernels' extension of this tree (:func:`precompile_kernels`,
    :func:`add_extension`): a plan from a ``pip install .`` compiles nothing either. Where the
    extension cannot be built, setuptools' wheel as it is (the kernels compile at first use)."""
    name = build_meta.build_wheel(wheel_directory, config_settings, metadata_directory)
    extension = current_extension() if precompile_kernels() else None
    if extension is None:
        return name
    return add_extension(Path(wheel_directory) / name, extension).name
