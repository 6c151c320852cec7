"""Run an experiment: skip the stored runs, execute the rest in chunks, store each, summarise."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from vastpath.experiments.executors import Executor, ProcessExecutor
from vastpath.experiments.experiment import Execute, Experiment, Settings, run_key, run_seed
from vastpath.experiments.store import ResultStore

MAX_CHUNK = 16
"""At most this many runs travel to a worker together (and are redone if it is killed)."""

Job = tuple[str, Any, np.random.SeedSequence]


def run_chunk(task: tuple[Execute, Settings, list[Job]]) -> list[tuple[str, str, float]]:
    """Execute a chunk of runs in a worker: ``(key, record as JSON, seconds)`` for each."""
    execute, settings, jobs = task
    done = []
    for key, spec, seed in jobs:
        start = time.perf_counter()
        record = execute(spec, settings, seed)
        done.append((key, json.dumps(record), time.perf_counter() - start))
    return done


def chunk_size(pending: int, workers: int) -> int:
    """Runs per task: one at a time alone, else about 16 tasks per worker, at most MAX_CHUNK."""
    if workers <= 1:
        return 1
    return max(1, min(MAX_CHUNK, math.ceil(pending / (16 * workers))))


def run_experiment(
    experiment: Experiment,
    settings: Settings,
    out: str | Path,
    executor: Executor | None = None,
    progress: bool = True,
) -> list[Path]:
    """Compute the runs of ``experiment`` not yet stored in ``out``, then write its outputs.

    Every finished run is stored at once in ``out/results.sqlite``; returns the written files.
    """
    out = Path(out)
    specs = experiment.runs(settings)
    keys = [run_key(spec) for spec in specs]
    if len(set(keys)) != len(keys):
        raise ValueError(f"experiment {experiment.name!r} declares the same run twice")
    with ResultStore(out, experiment.namespace, settings) as store:
        done = store.done_keys()
        pending = [
            (key, spec, run_seed(settings.seed, experiment.namespace, key))
            for key, spec in zip(keys, specs, strict=True)
            if key not in done
        ]
        if pending:
            executor = executor or ProcessExecutor()
            size = chunk_size(len(pending), executor.workers)
            tasks = [
                (experiment.execute, settings, pending[i : i + size])
                for i in range(0, len(pending), size)
            ]
            with executor, _progress_bar(progress) as bar:
                already = len(keys) - len(pending)
                task = bar.add_task(experiment.name, total=len(keys), completed=already)
                for results in executor.map_unordered(run_chunk, tasks):
                    for key, record_json, seconds in results:
                        store.add(key, record_json, seconds)
                    bar.advance(task, len(results))
        records = store.records(keys)
    return experiment.summarize(settings, list(zip(specs, records, strict=True)), out)


def _progress_bar(enabled: bool) -> Progress:
    return Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("runs"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        disable=not enabled,
    )
