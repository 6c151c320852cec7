"""The build backend (build_backend/precompiling.py) is setuptools' with an editable install
that compiles the kernels (vastpath.precompile: the ahead-of-time extension, or numba's cache
without a compiler); it leaves nothing for a default plan to compile, imports only what the
editable build asks for and never fails an install."""

from __future__ import annotations

import base64
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
from build_backend import precompiling
from setuptools import build_meta

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_pyproject_names_this_backend_and_it_exports_every_setuptools_hook() -> None:
    system = PYPROJECT["build-system"]
    assert (system["build-backend"], system["backend-path"]) == ("precompiling", ["build_backend"])
    ours = {"build_editable", "build_wheel", "get_requires_for_build_editable",
            "get_requires_for_build_wheel"}  # fmt: skip
    for hook in build_meta.__all__:
        assert hook in precompiling.__all__
        assert (getattr(precompiling, hook) is getattr(build_meta, hook)) == (hook not in ours)


def test_an_editable_build_asks_for_the_plan_s_dependencies_as_the_project_writes_them(
    tmp_path, monkeypatch
) -> None:
    pyproject = tmp_path / "pyproject.toml"
    pyproject.write_text(
        '[project]\ndependencies = ["numba>=0.61", "dask[array]>=2024.1", "tomli_w>=1",'
        ' "matplotlib>=3.8", "NumPy==2.1.*"]\n'
    )
    assert precompiling.plan_requirements(pyproject) == [
        "numba>=0.61",
        "tomli_w>=1",
        "NumPy==2.1.*",
    ]
    plan = precompiling.plan_requirements()  # this project's: every name listed, once
    assert sorted(map(precompiling.requirement_name, plan)) == sorted(precompiling.PLAN_IMPORTS)
    assert set(plan) <= set(PYPROJECT["project"]["dependencies"])
    monkeypatch.setattr(build_meta, "get_requires_for_build_editable", lambda settings: ["wheel"])
    assert precompiling.get_requires_for_build_editable() == ["wheel", *plan]


def _fake_tree(tmp_path: Path, body: str) -> Path:
    """A ``src`` whose ``vastpath.precompile`` runs ``body``."""
    package = tmp_path / "src" / "vastpath"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "precompile.py").write_text(body)
    return tmp_path / "src"


def test_a_failing_warm_up_prints_one_warning_line(tmp_path, capsys) -> None:
    src = _fake_tree(tmp_path, "print('noise')\nraise RuntimeError('no compiler here')\n")
    assert precompiling.precompile_kernels(src) is False
    lines = capsys.readouterr().err.splitlines()
    assert lines == [f"{precompiling.WARNING} RuntimeError: no compiler here"]


def test_a_warm_up_failing_in_bytes_that_are_no_text_still_prints_one_line(tmp_path, capsys):
    src = _fake_tree(
        tmp_path, "import sys\nsys.stderr.buffer.write(b'bad \\xff\\n')\nsys.exit(3)\n"
    )
    assert precompiling.precompile_kernels(src) is False
    assert capsys.readouterr().err == f"{precompiling.WARNING} bad \ufffd\n"


def test_a_hung_warm_up_times_out_with_one_warning_line(tmp_path, capsys) -> None:
    src = _fake_tree(tmp_path, "import time\ntime.sleep(60)\n")
    assert precompiling.precompile_kernels(src, timeout=0.5) is False
    [line] = capsys.readouterr().err.splitlines()
    assert line.startswith(precompiling.WARNING) and "timed out" in line


def test_the_warm_up_runs_this_src_first_on_the_build_path(tmp_path, capsys) -> None:
    src = _fake_tree(
        tmp_path,
        "import pathlib, sys, vastpath\n"
        "pathlib.Path('seen.json').write_text("
        "__import__('json').dumps([vastpath.__file__, sys.path]))\n",
    )
    assert precompiling.precompile_kernels(src) is True
    package, path = json.loads((src / "seen.json").read_text())
    assert Path(package) == src / "vastpath" / "__init__.py"  # run in src, this src first
    assert set(p for p in sys.path if p) <= set(path)  # the build environment's packages
    assert capsys.readouterr().err.startswith("vastpath: kernels precompiled")


def test_an_unwritable_tree_is_skipped_without_numba_cache_dir(tmp_path, capsys, monkeypatch):
    src = _fake_tree(tmp_path, "raise SystemExit('must not run')\n")
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.setattr(precompiling.os, "access", lambda path, mode: False)
    assert precompiling.precompile_kernels(src) is False
    assert capsys.readouterr().err == f"{precompiling.WARNING} {src / 'vastpath'} is not writable\n"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))  # numba writes there instead
    assert precompiling.precompile_kernels(src) is False
    assert "must not run" in capsys.readouterr().err


def test_build_editable_builds_as_setuptools_then_warms(monkeypatch) -> None:
    calls = []
    monkeypatch.setattr(
        build_meta, "build_editable", lambda *args: calls.append(("build", args)) or "x.whl"
    )
    monkeypatch.setattr(precompiling, "precompile_kernels", lambda: calls.append(("warm", ())))
    assert precompiling.build_editable("dist", {"k": "v"}, "meta") == "x.whl"
    assert calls == [("build", ("dist", {"k": "v"}, "meta")), ("warm", ())]


_AFTER_WARM_UP = """
import json, sys
from importlib.metadata import packages_distributions
from vastpath import compiled, precompile, scenario
from vastpath.pipeline import plan

if sys.argv[1].startswith("warm-up"):
    if sys.argv[1] == "warm-up-without-compiler":
        def no_compiler():
            raise OSError("unable to execute 'gcc'")
        compiled.build = no_compiler
    precompile.main()
    found = packages_distributions()
    top = {name.split(".")[0] for name in sys.modules}
    print(json.dumps(sorted({d.lower() for t in top for d in found.get(t, [])})))
else:
    plan(scenario.builtin("paper"))
    stats = {k.export_name: k._dispatcher.stats for k in compiled.kernels() if k._dispatcher}
    print(json.dumps({
        "numba": "numba" in sys.modules,
        "native": [k.export_name for k in compiled.kernels() if k.native is not None],
        "cache": {k: [len(s.cache_hits), len(s.cache_misses)] for k, s in stats.items()},
    }))
"""


@pytest.mark.slow
@pytest.mark.parametrize("compiler", [True, False], ids=["ahead-of-time", "numba-cache"])
def test_after_the_warm_up_a_default_plan_compiles_nothing(tmp_path, compiler) -> None:
    src = tmp_path / "src"
    ignore = shutil.ignore_patterns("__pycache__", "_kernels_*")
    shutil.copytree(ROOT / "src" / "vastpath", src / "vastpath", ignore=ignore)
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "PYTHONPATH": str(src)}

    def run(step: str) -> object:
        cmd = [sys.executable, "-c", _AFTER_WARM_UP, step]
        return json.loads(subprocess.run(cmd, env=env, check=True, capture_output=True).stdout)

    name = precompiling.requirement_name
    imported = {name(d) for d in run("warm-up" if compiler else "warm-up-without-compiler")}
    runtime = {name(r) for r in PYPROJECT["project"]["dependencies"]}
    assert imported & runtime <= set(precompiling.PLAN_IMPORTS), imported & runtime
    after = run("plan")
    assert (src / "vastpath" / "__pycache__").is_dir()  # the bytecode, written once
    assert list((src / "vastpath" / "layer2" / "__pycache__").glob("kernels.*.pyc"))
    if compiler:  # the extension: numba is not even imported
        assert not after["numba"] and not after["cache"]
        assert "vastpath__layer2__kernels___band_sums" in after["native"]
    else:  # numba's cache: every kernel loaded, none compiled
        assert after["numba"] and not after["native"]
        assert all(misses == 0 for _, misses in after["cache"].values()), after["cache"]
        loaded = {k for k, (hits, _) in after["cache"].items() if hits}
        assert {"vastpath__finder__search___lazy_theta",
                "vastpath__layer2__kernels___band_sums"} <= loaded  # fmt: skip


def _wheel(path: Path, files: dict[str, bytes]) -> Path:
    """A wheel of ``files`` with setuptools' pure-Python WHEEL and a RECORD."""
    info = "vastpath-0.1.0.dist-info"
    wheel = path / "vastpath-0.1.0-py3-none-any.whl"
    body = {**files, f"{info}/WHEEL": b"Wheel-Version: 1.0\nGenerator: x\nRoot-Is-Purelib: true\n"
            b"Tag: py3-none-any\n\n", f"{info}/RECORD": b"stale\n"}  # fmt: skip
    with zipfile.ZipFile(wheel, "w") as z:
        for name, data in body.items():
            z.writestr(name, data)
    return wheel


def test_the_extension_goes_into_a_wheel_tagged_for_this_platform(tmp_path) -> None:
    extension = tmp_path / "_kernels_abc.cpython-311-x86_64-linux-gnu.so"
    extension.write_bytes(b"\x7fELF binary")
    wheel = _wheel(tmp_path, {"vastpath/__init__.py": b"x = 1\n"})
    new = precompiling.add_extension(wheel, extension)
    python = f"cp{sys.version_info.major}{sys.version_info.minor}"
    assert new.name.startswith(f"vastpath-0.1.0-{python}-{python}-") and not wheel.exists()
    with zipfile.ZipFile(new) as z:
        names = set(z.namelist())
        assert z.read(f"vastpath/{extension.name}") == b"\x7fELF binary"
        meta = z.read("vastpath-0.1.0.dist-info/WHEEL").decode()
        record = z.read("vastpath-0.1.0.dist-info/RECORD").decode().splitlines()
        contents = {n: z.read(n) for n in names}
    tag = new.stem.split("-", 2)[2]
    assert "Root-Is-Purelib: false\n" in meta and meta.endswith(f"Tag: {tag}\n\n")
    assert meta.count("Tag:") == 1
    rows = {line.split(",")[0]: line.split(",")[1:] for line in record}
    assert set(rows) == names and rows["vastpath-0.1.0.dist-info/RECORD"] == ["", ""]
    for name, (digest, size) in rows.items():
        if name.endswith("RECORD"):
            continue
        data = contents[name]
        expected = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
        assert (digest, int(size)) == (f"sha256={expected}", len(data))


def test_a_wheel_without_an_extension_is_setuptools_own(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(build_meta, "build_wheel", lambda *args: "vastpath-0.1.0-py3-none-any.whl")
    monkeypatch.setattr(precompiling, "precompile_kernels", lambda: False)
    assert precompiling.build_wheel(str(tmp_path)) == "vastpath-0.1.0-py3-none-any.whl"


@pytest.mark.slow
def test_a_built_wheel_plans_without_numba(tmp_path) -> None:
    tree = tmp_path / "tree"
    ignore = shutil.ignore_patterns("__pycache__", "_kernels_*", "*.egg-info")
    for part in ("src", "build_backend"):
        shutil.copytree(ROOT / part, tree / part, ignore=ignore)
    for name in ("pyproject.toml", "README.md", "MANIFEST.in"):
        shutil.copy(ROOT / name, tree / name)
    pip = [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps"]  # isolated, as pip builds it
    subprocess.run([*pip, "-w", str(tmp_path / "dist"), str(tree)], check=True, capture_output=True)
    [wheel] = (tmp_path / "dist").glob("*.whl")
    assert "-none-any" not in wheel.name
    with zipfile.ZipFile(wheel) as z:
        z.extractall(tmp_path / "site")
    env = {**os.environ, "PYTHONPATH": str(tmp_path / "site"), "NUMBA_CACHE_DIR": str(tmp_path)}
    probe = (
        "import sys\n"
        "from vastpath import compiled, scenario\n"
        "from vastpath.pipeline import plan\n"
        "s = scenario.builtin('paper')\n"
        "s.planner.route.iterations = 3\n"
        "plan(s)\n"
        "print(compiled.extension().__file__, 'numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", probe], env=env, check=True, capture_output=True,
                         text=True, cwd=tmp_path).stdout.split()  # fmt: skip
    assert out[0].startswith(str(tmp_path / "site")) and out[1] == "False"
