"""A tiny tests-only experiment: seeded random walks that log every execution."""

from __future__ import annotations

import csv
import functools
import io
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vastpath.atomic import write_text
from vastpath.runs import Campaign, Settings
from vastpath.runs.campaign import run_key


@dataclass(frozen=True)
class ToyRun:
    group: str
    index: int


def runs(settings: Settings) -> list[ToyRun]:
    return [ToyRun(group, i) for group in ("a", "b") for i in range(settings.runs)]


def execute(
    spec: ToyRun, settings: Settings, seed: np.random.SeedSequence, log: str = "", sleep: float = 0
) -> dict:
    """A seeded walk of ``iters`` steps; appends the run's key to ``log`` when it executes."""
    if log:
        with open(log, "a") as handle:
            handle.write(run_key(spec) + "\n")
    time.sleep(sleep)
    steps = np.random.default_rng(seed).standard_normal(settings.iters)
    return {"final": float(steps.sum()), "history": np.cumsum(steps).tolist()}


def summarize(settings: Settings, results, out: Path) -> list[Path]:
    buffer = io.StringIO()
    writer = csv.writer(buffer)
    writer.writerow(["group", "index", "final"])
    for spec, record in results:
        writer.writerow([spec.group, spec.index, repr(record["final"])])
    return [write_text(out / "toy.csv", buffer.getvalue())]


def toy(log: str = "", sleep: float = 0.0) -> Campaign:
    """The toy experiment; ``log`` collects one line per execution."""
    return Campaign(
        name="toy",
        description="tests only",
        runs=runs,
        execute=functools.partial(execute, log=log, sleep=sleep),
        summarize=summarize,
        default_runs=3,
        default_iters=8,
    )


def executions(log: str | Path) -> list[str]:
    path = Path(log)
    return path.read_text().split() if path.exists() else []


def main(argv: list[str]) -> None:
    """The resume test's runner process: ``OUT LOG RUNS`` on two local worker processes."""
    from vastpath.runs import run_campaign
    from vastpath.runs.executors import ProcessExecutor

    out, log, n = argv[0], argv[1], int(argv[2])
    experiment = toy(log=log, sleep=0.02)
    run_campaign(experiment, experiment.settings(runs=n), out, ProcessExecutor(2), False)


def shared(argv: list[str]) -> None:
    """A sharing runner process: ``OUT LOG RUNS``, serial, claiming runs one at a time."""
    from vastpath.runs import run_campaign
    from vastpath.runs.executors import SerialExecutor

    out, log, n = argv[0], argv[1], int(argv[2])
    experiment = toy(log=log, sleep=0.05)
    settings = experiment.settings(runs=n)
    run_campaign(experiment, settings, out, SerialExecutor(), False, share=True)
