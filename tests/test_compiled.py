"""Kernels compiled ahead of time (vastpath.compiled): the extension takes only the calls its
signatures describe, gives numba's bits, and goes stale with its sources."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vastpath import compiled, scenario
from vastpath.compiled import _arguments, kernels
from vastpath.optim.batch import keep_personal_bests
from vastpath.pipeline import plan

ROOT = Path(__file__).resolve().parents[1]
BUILT = compiled.extension() is not None
needs_extension = pytest.mark.skipif(
    not BUILT, reason="no extension (python -m vastpath.precompile)"
)


def test_signatures_are_read_argument_by_argument() -> None:
    args = _arguments("Tuple((i8[::1], b1, i8))(b1[:, ::1], f8[::1], f8, UniTuple(i8, 2), i8)")
    assert [(a.dtype, a.ndim) for a in args[:2]] == [(np.dtype(bool), 2), (np.dtype(float), 1)]
    assert args[2].kinds == (float, np.float64)
    assert (args[3].kinds, args[3].length) == ((int, np.int64), 2)
    assert args[4].kinds == (int, np.int64)
    with pytest.raises(ValueError, match="C-contiguous"):
        _arguments("void(f8[:, :])")


def test_only_exact_arguments_are_accepted() -> None:
    (array, scalar, pair) = _arguments("void(f8[:, ::1], i8, UniTuple(i8, 2))")
    good = np.zeros((2, 3))
    frozen = good.copy()
    frozen.flags.writeable = False
    assert array.accepts(good)
    for bad in (good.T, good[:, ::2], good.astype(np.float32), good[0], frozen, good.tolist()):
        assert not array.accepts(bad)
    assert scalar.accepts(3) and scalar.accepts(np.int64(3))
    for bad in (3.0, True, np.int32(3), np.float64(3)):
        assert not scalar.accepts(bad)
    assert pair.accepts((0, 2)) and not pair.accepts((0, 2.0)) and not pair.accepts([0, 2])


def _bests(x, fit, p_x, p_fit, best_x, best_f):
    args = [a.copy() for a in (x, fit, p_x, p_fit, best_x, best_f)]
    return keep_personal_bests(*args), args


def test_a_call_outside_the_signature_goes_to_numba_with_the_same_result() -> None:
    gen = np.random.default_rng(7)
    x, p_x = gen.random((2, 3, 5, 4))
    fit, p_fit = gen.random((2, 3, 5))
    best_x, best_f = p_x[:, 0].copy(), np.full(3, 0.5)
    improved, exact = _bests(x, fit, p_x, p_fit, best_x, best_f)
    fortran = [np.asfortranarray(a) for a in (x, fit, p_x, p_fit, best_x)] + [best_f]
    assert not keep_personal_bests.accepts(tuple(fortran))
    improved_f, moved = _bests(*fortran)
    assert np.array_equal(improved, improved_f)
    for a, b in zip(exact, moved, strict=True):
        assert np.array_equal(a, b)


def test_every_signature_has_one_type_per_parameter() -> None:
    found = kernels()
    assert len({id(k) for k in found}) == len(found)  # each once, where it is defined
    exported = [k for k in found if k.aot]
    assert {k.export_name for k in exported} >= {
        "vastpath__layer2__kernels___band_sums",
        "vastpath__optim__optimisers__dbo_rules__move_by_areas",
        "vastpath__finder__search___lazy_theta",
    }
    for k in exported:
        assert len(k._args) == k.py_func.__code__.co_argcount, k.export_name


@needs_extension
def test_every_kernel_with_a_signature_is_in_the_extension() -> None:
    exported = [k for k in kernels() if k.aot]
    assert len(exported) >= 9
    assert all(k.native is not None for k in exported)


@needs_extension
def test_the_extension_plans_numba_s_bits(monkeypatch) -> None:
    def short_plan():
        s = scenario.builtin("paper")
        s.planner.route.iterations = 15
        return plan(s)

    ahead = short_plan()
    for k in kernels():
        monkeypatch.setattr(k, "_native", None)  # numba's dispatcher for every call
    jitted = short_plan()
    assert np.array_equal(ahead.searched, jitted.searched)  # layer 2's optimiser, bit for bit
    assert np.array_equal(ahead.route, jitted.route)
    assert ahead.terms == jitted.terms and ahead.status == jitted.status


_PLAN_WITHOUT_NUMBA = """
import sys
from vastpath import scenario
from vastpath.pipeline import plan
s = scenario.builtin("paper")
s.planner.route.iterations = 5
plan(s)
print(sorted(m for m in ("numba", "llvmlite") if m in sys.modules))
"""


@needs_extension
def test_a_default_plan_with_the_extension_imports_no_numba() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    run = subprocess.run([sys.executable, "-c", _PLAN_WITHOUT_NUMBA], env=env, check=True,
                         capture_output=True, text=True)  # fmt: skip
    assert run.stdout.strip() == "[]"


def test_an_edited_kernel_or_constant_changes_the_fingerprint(tmp_path, monkeypatch) -> None:
    package = tmp_path / "vastpath"
    shutil.copytree(compiled.PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "*.so"))
    monkeypatch.setattr(compiled, "PACKAGE", package)
    seen = {compiled.fingerprint()}
    assert seen == {compiled.fingerprint()}  # the same sources, the same name
    for edited in ("layer2/kernels.py", "layer2/band.py", "compiled.py"):
        path = package / edited
        path.write_text(path.read_text() + "\n# edited\n")
        seen.add(compiled.fingerprint())
    assert len(seen) == 4
    untouched = package / "viz" / "route.py"  # no kernel reads it
    untouched.write_text(untouched.read_text() + "\n# edited\n")
    assert compiled.fingerprint() in seen


def test_precompile_falls_back_to_numba_s_cache_in_one_line(monkeypatch, capsys) -> None:
    from vastpath import precompile

    def no_compiler() -> None:
        raise OSError("error: command 'gcc' failed\nunable to execute 'gcc': No such file")

    warmed = []
    monkeypatch.setattr(precompile.compileall, "compile_dir", lambda *args, **kwargs: True)
    monkeypatch.setattr(compiled, "build", no_compiler)
    monkeypatch.setattr(precompile, "warm_numba_cache", lambda: warmed.append(True))
    precompile.main()
    assert warmed == [True]
    assert capsys.readouterr().err == (
        "vastpath: kernels not built ahead of time (unable to execute 'gcc': No such file);"
        " numba compiles them\n"
    )
