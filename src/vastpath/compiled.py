"""Compiled kernels: loaded from an extension built ahead of time, else compiled by numba.

A kernel is a numba-compilable function decorated with :func:`kernel`. The kernels a plan
calls from Python carry an ``aot`` signature; :func:`build` compiles those into one extension
module beside the sources (``vastpath/_kernels_<fingerprint>.so``, numba's ahead-of-time
compiler), which the editable install runs (``python -m vastpath.precompile``). Importing a
kernel then loads the extension: no numba import, no LLVM, no compilation (numba and its
CPU target are about 0.3 s of CPU and 100 MiB of a plan otherwise). The extension is built for
any x86-64 (numba's default target for it), not for this machine's CPU: a tree copied to
another machine still runs. The fingerprint hashes the
sources of :data:`KERNEL_MODULES` and of the vastpath modules they import, so an edited
kernel or constant never runs stale code: its extension is not found, and numba compiles.

A compiled extension checks nothing: an argument of another dtype, layout or rank would be
read as the signature says. A call goes to the extension only when every argument matches
the signature exactly (C-contiguous, aligned, writeable arrays of its dtype and rank; Python
or numpy scalars of its kind); any other call goes to the numba dispatcher of the same function,
compiled at its first use (``cache=True``), as a call without the extension does.
"""

from __future__ import annotations

import hashlib
import importlib
import re
import types
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

KERNEL_MODULES = (
    "vastpath.env.coverage",
    "vastpath.finder.blocking",
    "vastpath.finder.search",
    "vastpath.layer2.kernels",
    "vastpath.optim.batch",
    "vastpath.optim.batched.gwo",
    "vastpath.optim.optimisers.dbo_rules",
    "vastpath.optim.problem",
)
"""The modules that define kernels, the ones :func:`fingerprint` hashes."""
OPTIONS = {"cache": True, "nogil": True, "error_model": "numpy"}
"""numba's options for every kernel (the extension is compiled with the same error model)."""
PACKAGE = Path(__file__).resolve().parent
_IMPORTS = re.compile(r"^from (vastpath(?:\.\w+)+) import", re.MULTILINE)


def _source(module: str) -> Path:
    path = PACKAGE.parent.joinpath(*module.split("."))
    return path / "__init__.py" if path.is_dir() else path.with_suffix(".py")


def fingerprint() -> str:
    """Hash of the kernel modules' sources and of the vastpath modules they import (whose
    constants a compiled kernel holds), and of this module: 12 hex digits."""
    modules = {*KERNEL_MODULES, __name__}
    for name in KERNEL_MODULES:
        modules.update(_IMPORTS.findall(_source(name).read_text()))
    digest = hashlib.sha256()
    for name in sorted(modules):
        digest.update(name.encode() + b"\0" + _source(name).read_bytes() + b"\0")
    return digest.hexdigest()[:12]


def _extension_name() -> str:
    return f"_kernels_{fingerprint()}"


def _load() -> Any | None:
    try:
        return importlib.import_module(f"vastpath.{_extension_name()}")
    except (ImportError, OSError):  # not built, built for other sources, no sources to hash
        return None


_UNLOADED = object()
_extension: Any = _UNLOADED


def extension() -> Any | None:
    """The ahead-of-time extension of these sources, or None where it is not built."""
    global _extension
    if _extension is _UNLOADED:
        _extension = _load()
    return _extension


_SCALARS = {"f8": (float, np.float64), "i8": (int, np.int64), "b1": (bool, np.bool_)}
_DTYPES = {"f8": np.dtype(np.float64), "i8": np.dtype(np.int64), "b1": np.dtype(np.bool_)}
_TOKEN = re.compile(r"UniTuple\((\w+), (\d+)\)|(\w+)\[([^\]]*)\]|(\w+)")


@dataclass(frozen=True)
class _Arg:
    """What one argument of an ``aot`` signature accepts: a C-contiguous, aligned, writeable
    array of ``dtype`` and ``ndim``, or a scalar whose type is one of ``kinds`` (exactly:
    numba would type another scalar otherwise), or a tuple of ``length`` such scalars."""

    dtype: np.dtype | None = None
    ndim: int = 0
    kinds: tuple[type, ...] = ()
    length: int = 0

    def accepts(self, value: object) -> bool:
        if self.dtype is not None:  # carray: C-contiguous, aligned and writeable
            return (
                type(value) is np.ndarray
                and value.ndim == self.ndim
                and (value.dtype is self.dtype or value.dtype == self.dtype)
                and value.flags.carray
            )
        if self.length:
            return (
                type(value) is tuple
                and len(value) == self.length
                and all(type(v) in self.kinds for v in value)
            )
        return type(value) in self.kinds


def _arguments(signature: str) -> tuple[_Arg, ...]:
    """The arguments of ``signature`` (``"f8(f8[:, ::1], i8, UniTuple(i8, 2))"``, the return
    type first): C-contiguous arrays (``::1`` last) and scalars ``f8``, ``i8``, ``b1``."""
    depth, start = 0, len(signature) - 1
    for start in range(len(signature) - 1, -1, -1):
        depth += {")": 1, "(": -1}.get(signature[start], 0)
        if depth == 0:
            break
    args: list[_Arg] = []
    for tup, n, dtype, dims, scalar in _TOKEN.findall(signature[start + 1 : -1]):
        if tup:
            args.append(_Arg(kinds=_SCALARS[tup], length=int(n)))
        elif dtype:
            axes = dims.split(",")
            if axes[-1].strip() != "::1":
                raise ValueError(f"{signature}: arrays must be C-contiguous (::1 last)")
            args.append(_Arg(dtype=_DTYPES[dtype], ndim=len(axes)))
        else:
            args.append(_Arg(kinds=_SCALARS[scalar]))
    return tuple(args)


@dataclass(eq=False)
class Kernel:
    """A compiled function: the extension's where it is built and the call matches its
    ``aot`` signature, else numba's dispatcher, created at the first such call."""

    py_func: Callable[..., Any]
    aot: str | None
    options: dict[str, Any]
    _dispatcher: Any = field(default=None, repr=False)
    _native: Callable[..., Any] | None = field(default=None, repr=False)
    _args: tuple[_Arg, ...] = field(default=(), repr=False)

    def __post_init__(self) -> None:
        self.__name__ = self.py_func.__name__
        self.__doc__ = self.py_func.__doc__
        self.__module__ = self.py_func.__module__
        self.__wrapped__ = self.py_func
        if self.aot:
            self._args = _arguments(self.aot)
            self._native = getattr(extension(), self.export_name, None)

    @property
    def export_name(self) -> str:
        """The kernel's name in the extension: module and function, dots as ``__``."""
        return f"{self.__module__}.{self.__name__}".replace(".", "__")

    @property
    def native(self) -> Callable[..., Any] | None:
        """The extension's function, or None where it is not built."""
        return self._native

    def accepts(self, args: tuple[object, ...]) -> bool:
        """Whether the extension may take ``args`` (each exactly of the signature's type)."""
        if len(args) != len(self._args):
            return False
        for a, v in zip(self._args, args, strict=True):  # a loop: a few microseconds a call
            if not a.accepts(v):
                return False
        return True

    def __call__(self, *args: object) -> Any:
        if self._native is not None and self.accepts(args):
            return self._native(*args)
        return self.jitted(*args)

    @property
    def jitted(self) -> Any:
        """numba's dispatcher of :attr:`py_func` (created at the first use)."""
        if self._dispatcher is None:
            import numba

            self._dispatcher = numba.njit(**self.options)(_compilable(self.py_func))
        return self._dispatcher


def _compilable(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` reading the kernels it calls as their dispatchers, which numba compiles into it
    (a copy of its globals: the module's own Python callers keep each :class:`Kernel`)."""
    namespace = dict(fn.__globals__)
    for name in fn.__code__.co_names:
        if isinstance(value := namespace.get(name), Kernel):
            namespace[name] = value.jitted
    clone = types.FunctionType(fn.__code__, namespace, fn.__name__, fn.__defaults__,
                               fn.__closure__)  # fmt: skip
    clone.__qualname__, clone.__doc__ = fn.__qualname__, fn.__doc__
    return clone


def kernel(fn: Callable[..., Any] | None = None, *, aot: str | None = None, **options: Any) -> Any:
    """Decorate a numba-compilable function (``options`` added to :data:`OPTIONS`); ``aot``,
    its signature in numba's notation, puts it in the ahead-of-time extension."""

    def wrap(f: Callable[..., Any]) -> Kernel:
        return Kernel(f, aot, {**OPTIONS, **options})

    return wrap if fn is None else wrap(fn)


def kernels() -> list[Kernel]:
    """Every kernel defined in :data:`KERNEL_MODULES` (imported), in module order, once (not
    again where another kernel module imports it)."""
    found: list[Kernel] = []
    for name in KERNEL_MODULES:
        module = importlib.import_module(name)
        found.extend(v for v in vars(module).values()
                     if isinstance(v, Kernel) and v.__module__ == name)  # fmt: skip
    return found


def build(directory: Path = PACKAGE) -> Path:
    """Compile every kernel with an ``aot`` signature into ``directory``'s extension for
    these sources (the error model of :data:`OPTIONS`), remove the extensions of older
    sources there, and return the new one's path."""
    import numba.pycc.compiler as pycc_compiler
    from numba.pycc import CC

    exported = [k for k in kernels() if k.aot]
    cc = CC(_extension_name(), __name__.rpartition(".")[0])
    cc.output_dir = str(directory)
    for k in exported:
        cc.export(k.export_name, k.aot)(_compilable(k.py_func))
    plain_flags = pycc_compiler.Flags

    class Flags(plain_flags):
        def __init__(self, *copied: Any) -> None:
            super().__init__(*copied)
            self.error_model = OPTIONS["error_model"]

    pycc_compiler.Flags = Flags
    try:
        cc.compile()
    finally:
        pycc_compiler.Flags = plain_flags
    built = directory / cc.output_file
    for old in directory.glob("_kernels_*"):
        if old.name != built.name:
            old.unlink()
    return built
