"""What a campaign is: settings, run specs with stable keys and seeds, execute and summarise.

A campaign (a paper experiment, or the missions of a batch) is a set of independent runs. It
declares

- ``runs(settings) -> list[spec]``: small frozen dataclasses of str/int fields (picklable);
- ``execute(spec, settings, seed) -> dict``: a module-level function doing one run, returning a
  JSON-serialisable record;
- ``summarize(settings, results, out) -> list[Path]``: writes the outputs from all
  ``(spec, record)`` pairs, in the order ``runs`` declared them.

A run's seed depends only on its store namespace, its key and the base seed, never on the
order of the runs or on how many there are.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, TypeVar, cast

import numpy as np

from vastpath import __version__
from vastpath.errors import InputError

Budget = Literal["iterations", "evals"]
BUDGETS: tuple[Budget, ...] = ("iterations", "evals")
Record = dict[str, Any]
MAX_SETTINGS = {"runs": 10_000, "iters": 100_000, "seed": 2**63 - 1}
"""Largest ``runs``, ``iters`` (per run; the paper's are 30 and 500) and ``seed`` accepted, so
``--iters 1000000000000`` is refused before any run starts."""


@dataclass(frozen=True)
class Settings:
    """Options shared by every campaign; all but ``runs`` change what a run computes."""

    runs: int
    iters: int
    budget: Budget = "iterations"
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("runs", "iters"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < 1:
                raise InputError(name, f"must be a positive integer, got {value!r}")
            if value > MAX_SETTINGS[name]:
                raise InputError(name, f"{value:,} is more than the limit {MAX_SETTINGS[name]:,}")
        if self.budget not in BUDGETS:
            raise InputError("budget", f"must be one of {', '.join(BUDGETS)}, got {self.budget!r}")
        if not isinstance(self.seed, int) or not 0 <= self.seed <= MAX_SETTINGS["seed"]:
            raise InputError("seed", f"must be an integer in 0..2**63-1, got {self.seed!r}")

    @property
    def budget_suffix(self) -> str:
        """Output-name suffix, so both budgets' tables can share a folder: ``""`` under the
        paper's iteration budget, ``"_evals"`` under the evaluation budget."""
        return "" if self.budget == "iterations" else "_evals"

    def identity(self) -> str:
        """JSON of what a record depends on besides its run: these settings (``runs`` only says
        how many there are), the vastpath version and :func:`code_fingerprint`, so runs stored
        by other code (an edited algorithm or built-in scenario) are never reused."""
        fixed = {"iters": self.iters, "budget": self.budget, "seed": self.seed}
        return json.dumps({**fixed, "vastpath": __version__, "code": code_fingerprint()})

    def fingerprint(self) -> str:
        """Short hash of :meth:`identity`: the settings part of a stored run's key."""
        return hashlib.sha256(self.identity().encode()).hexdigest()[:16]


@functools.cache
def code_fingerprint() -> str:
    """Short hash of every ``.py`` and ``.toml`` file of the installed vastpath package."""
    root = Path(__file__).resolve().parents[1]
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in (".py", ".toml")):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0" + path.read_bytes())
    return digest.hexdigest()[:16]


def run_key(spec: Any) -> str:
    """Stable text key of a run spec: ``field=value`` pairs joined by ``/``."""
    return "/".join(f"{f.name}={getattr(spec, f.name)}" for f in dataclasses.fields(spec))


def run_seed(base_seed: int, namespace: str, key: str) -> np.random.SeedSequence:
    """Seed of one run: ``SeedSequence(base_seed)`` with a spawn key hashed from the run's key."""
    digest = hashlib.sha256(f"{namespace}\0{key}".encode()).digest()
    words = tuple(int.from_bytes(digest[i : i + 4], "little") for i in range(0, 16, 4))
    return np.random.SeedSequence(base_seed, spawn_key=words)


Spec = TypeVar("Spec")

Results = Sequence[tuple[Spec, Record]]
"""What a summary gets: ``(spec, record)`` pairs in the order ``runs`` declared them."""
Execute = Callable[[Any, Settings, np.random.SeedSequence], Record]
Summarize = Callable[[Settings, Results[Any], Path], list[Path]]


@dataclass(frozen=True)
class Campaign:
    """Runs plus a summary: one paper table or figure, or the missions of a batch.

    ``store`` names the namespace of the stored runs: campaigns that declare the same runs
    with the same ``store`` and ``execute`` share them (Fig. 10 reuses Table 4's runs).
    """

    name: str
    description: str
    runs: Callable[[Settings], list[Any]]
    execute: Execute
    summarize: Summarize
    default_runs: int = 30
    default_iters: int = 500
    store: str = ""

    @property
    def namespace(self) -> str:
        return self.store or self.name

    def settings(
        self,
        runs: int | None = None,
        iters: int | None = None,
        budget: str = "iterations",
        seed: int = 0,
    ) -> Settings:
        """Settings with this campaign's defaults for the options left as ``None``; a bad
        value is an InputError."""
        return Settings(
            runs=self.default_runs if runs is None else runs,
            iters=self.default_iters if iters is None else iters,
            budget=cast(Budget, budget),
            seed=seed,
        )
