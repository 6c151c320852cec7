"""The package's imports run one way: scenario -> environment -> flight -> layer 1 / layer 2 ->
refine -> finder -> plan file -> pipeline -> replanning / figures -> experiments / batch -> API
-> CLI.

Every import of every module (lazy ones inside functions too; those under ``TYPE_CHECKING``
are annotations, not dependencies) is read with ``ast``; an import may name its own package
or one on a lower floor. The few that run back up are listed with their reason."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "vastpath"

FLOORS = [
    {"errors"},
    {"atomic", "compiled", "rng", "registry", "worker_server"},
    {"optim"},
    {"scenario"},
    {"vehicle", "manifest"},
    {"env"},
    {"flight"},
    {"layer1"},
    {"layer2"},
    {"exports"},
    {"refine"},
    {"finder"},
    {"planfile"},
    {"pipeline"},
    {"replanning", "viz", "runs", "precompile"},
    {"experiments", "batch"},
    {"api"},
    {"__init__"},
    {"cli"},
    {"__main__"},
]
"""Top-level modules and packages of ``vastpath``, from the ground floor up."""

BACK_UP = {
    ("scenario", "layer1"): "scenario validation looks planner names up in layer 1's registry",
    ("scenario", "optim"): "scenario validation looks optimiser names up in optim's registry",
    ("env", "layer1"): "forecast mode times each of layer 1's rings (Sec. 3.2.1) to pick the "
    "weather step the UAV meets there",
    ("scenario", "layer2"): "scenario validation checks added cost terms against layer 2's "
    "term kinds",
}
"""Imports that run back up (or across a floor), each with why."""


def _floor(unit: str) -> int:
    return next(i for i, names in enumerate(FLOORS) if unit in names)


UNITS = {p.name.removesuffix(".py") for p in SRC.iterdir()
         if p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists())}  # fmt: skip
"""The top-level modules and packages of ``vastpath`` (``__init__`` among them)."""


def _unit(module: str) -> str:
    """The top-level unit ``module`` lies in; a name of the package itself
    (``vastpath.__version__``) is ``__init__``'s."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in UNITS else "__init__"


def _type_checking_lines(tree: ast.AST) -> set[int]:
    lines: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for inner in node.body:
                lines.update(range(inner.lineno, (inner.end_lineno or inner.lineno) + 1))
    return lines


def imported(path: Path) -> list[str]:
    """The ``vastpath`` modules (or package names) that the file at ``path`` imports, lazy
    imports included, those under ``TYPE_CHECKING`` not."""
    tree = ast.parse(path.read_text())
    skip = _type_checking_lines(tree)
    out = []
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        names = []
        if isinstance(node, ast.ImportFrom) and node.module == "vastpath":
            # from vastpath import env; the version is the package's, imported first anyway
            names = [f"vastpath.{a.name}" for a in node.names if a.name != "__version__"]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        out += [n for n in names if n == "vastpath" or n.startswith("vastpath.")]
    return out


def imports() -> list[tuple[str, str, str]]:
    """``(file, importing unit, imported unit)`` for every ``vastpath`` import."""
    out = []
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC)
        unit = rel.parts[0].removesuffix(".py")
        out += [(str(rel), unit, _unit(name)) for name in imported(path)]
    return out


def test_every_module_has_a_floor() -> None:
    assert UNITS <= set().union(*FLOORS), sorted(UNITS - set().union(*FLOORS))


def test_imports_run_down_the_floors() -> None:
    wrong = sorted(
        f"{file}: {unit} -> {target}"
        for file, unit, target in imports()
        if target != unit and _floor(target) >= _floor(unit) and (unit, target) not in BACK_UP
    )
    assert not wrong, "\n".join(wrong)


def test_every_listed_exception_is_still_needed() -> None:
    seen = {(unit, target) for _, unit, target in imports()}
    assert set(BACK_UP) <= seen, sorted(set(BACK_UP) - seen)


REPLANNING_LAYER1 = {"vastpath.layer1.stage", "vastpath.layer1.corridor", "vastpath.layer1.probmap"}
"""What replanning may import of layer 1: its stage's public functions and the data types the
stage hands over (the corridor, the probability map)."""


def test_replanning_uses_layer_1_through_its_stage_only() -> None:
    wrong = sorted(
        f"{path.name}: {name}"
        for path in (SRC / "replanning").rglob("*.py")
        for name in imported(path)
        if name.startswith("vastpath.layer1") and name not in REPLANNING_LAYER1
    )
    assert not wrong, "\n".join(wrong)
