"""Run a campaign: skip the stored runs, execute the rest in chunks, store each, summarise.

Under a batching executor (``--executor batched``), runs that a campaign can batch (its
``execute`` is filed with :func:`register_batching`) go to the workers group by group, each
group computed as one array (``vastpath.optim.minimize_batch``). Batched runs use another
random stream than single runs: they are stored in their own namespace,
``<namespace>@<stream>``, and every record names its stream, so a store resumed under the
other executor recomputes instead of mixing the two.
"""

from __future__ import annotations

import functools
import json
import math
import sys
import time
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass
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

from vastpath.runs.campaign import Campaign, Execute, Record, Settings, run_key, run_seed
from vastpath.runs.claims import Claims
from vastpath.runs.executors import Executor, ProcessExecutor
from vastpath.runs.store import FILENAME, ResultStore

MAX_CHUNK = 16
"""At most this many runs travel to a worker together (and are redone if it is killed)."""
POLL_S = 0.5
"""How often a shared campaign looks again for runs that other processes hold."""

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


BatchExecute = Callable[[Sequence[Any], Settings, Sequence[np.random.SeedSequence]], list[Record]]


@dataclass(frozen=True)
class Batching:
    """How a campaign's runs are batched: ``execute(specs, settings, seeds)`` computes a
    group of runs whose specs share ``group(spec)``; ``stream`` names their random stream;
    ``cost(spec)``, a rough relative cost of one run, sends the dearest groups first (so the
    last task to finish is a cheap one)."""

    execute: BatchExecute
    group: Callable[[Any], Hashable]
    stream: str
    cost: Callable[[Any], float] | None = None


BATCHINGS: dict[Execute, Batching] = {}
"""Batched forms, by the single-run ``execute`` function they stand in for."""


def register_batching(
    execute: Execute,
    batch_execute: BatchExecute,
    group: Callable[[Any], Hashable],
    stream: str,
    cost: Callable[[Any], float] | None = None,
) -> None:
    """File ``batch_execute`` as the batched form of ``execute``."""
    BATCHINGS[execute] = Batching(batch_execute, group, stream, cost)


def run_batch(task: tuple[BatchExecute, Settings, list[Job]]) -> list[tuple[str, str, float]]:
    """Execute a group of runs as one batch in a worker: ``(key, record as JSON, seconds)``
    for each run, the batch's seconds shared equally."""
    execute, settings, jobs = task
    start = time.perf_counter()
    records = execute([spec for _, spec, _ in jobs], settings, [seed for _, _, seed in jobs])
    seconds = (time.perf_counter() - start) / len(jobs)
    return [(key, json.dumps(r), seconds) for (key, _, _), r in zip(jobs, records, strict=True)]


def batching_of(campaign: Campaign, executor: Executor) -> Batching | None:
    """The batching used for ``campaign`` under ``executor`` (None: runs one by one)."""
    if not getattr(executor, "batched", False):
        return None
    return BATCHINGS.get(campaign.execute)


def chunk_size(pending: int, workers: int) -> int:
    """Runs per task: one at a time alone, else about 16 tasks per worker, at most MAX_CHUNK."""
    if workers <= 1:
        return 1
    return max(1, min(MAX_CHUNK, math.ceil(pending / (16 * workers))))


def run_campaign(
    campaign: Campaign,
    settings: Settings,
    out: str | Path,
    executor: Executor | None = None,
    progress: bool = True,
    share: bool = False,
    on_stored: Callable[[str], None] | None = None,
) -> list[Path]:
    """Compute the runs of ``campaign`` not yet stored in ``out``, then write its outputs.

    Every finished run is stored at once in ``out/results.sqlite``; returns the written files.
    With ``share``, processes running the same campaign into ``out`` share its runs: each
    claims a few runs at a time (:mod:`vastpath.runs.claims`), computes them, and waits for
    the runs others hold until they are stored (or their claimant is gone). ``on_stored(key)``
    is called for every run this process computed and stored.
    """
    out = Path(out)
    specs = campaign.runs(settings)
    keys = [run_key(spec) for spec in specs]
    if len(set(keys)) != len(keys):
        raise ValueError(f"campaign {campaign.name!r} declares the same run twice")
    executor = executor or ProcessExecutor()
    batching = batching_of(campaign, executor)
    namespace = campaign.namespace
    if batching is not None:
        namespace = f"{namespace}@{batching.stream}"
    with ResultStore(out, namespace, settings) as store:
        done = store.done_keys()
        pending = [
            (key, spec, run_seed(settings.seed, campaign.namespace, key))
            for key, spec in zip(keys, specs, strict=True)
            if key not in done
        ]
        if pending:
            _note_other_stream(out, campaign, settings, namespace, keys, len(pending))
            already = len(keys) - len(pending)
            with executor, _progress_bar(progress) as bar:
                task = bar.add_task(campaign.name, total=len(keys), completed=already)

                def stored(key: str) -> None:
                    bar.advance(task, 1)
                    if on_stored is not None:
                        on_stored(key)

                compute = functools.partial(
                    _compute, campaign.execute, settings, batching, executor, store, stored
                )
                if not share:
                    compute(pending)
                else:
                    claims = Claims(out, namespace)
                    while pending:
                        _compute_claimed(pending, claims, store, compute, executor.workers)
                        done = store.done_keys()
                        pending = [job for job in pending if job[0] not in done]
                        bar.update(task, completed=len(keys) - len(pending))
        records = store.records(keys)
    return campaign.summarize(settings, list(zip(specs, records, strict=True)), out)


def _compute(
    execute: Execute,
    settings: Settings,
    batching: Batching | None,
    executor: Executor,
    store: ResultStore,
    stored: Callable[[str], None],
    pending: list[Job],
) -> None:
    """Compute ``pending`` on ``executor`` in chunks (or batches), storing each result (and
    telling ``stored`` its key)."""
    tasks: list[Any]
    if batching is None:
        size = chunk_size(len(pending), executor.workers)
        work: Callable[[Any], Any] = run_chunk
        tasks = [(execute, settings, pending[i : i + size]) for i in range(0, len(pending), size)]
    else:
        groups: dict[Hashable, list[Job]] = {}
        for job in pending:
            groups.setdefault(batching.group(job[1]), []).append(job)
        work = run_batch
        batches = list(groups.values())
        if batching.cost is not None:
            cost = batching.cost
            batches.sort(key=lambda jobs: -cost(jobs[0][1]) * len(jobs))
        tasks = [(batching.execute, settings, jobs) for jobs in batches]
    for results in executor.map_unordered(work, tasks):
        for key, record_json, seconds in results:
            store.add(key, record_json, seconds)
            stored(key)


def _compute_claimed(
    pending: list[Job],
    claims: Claims,
    store: ResultStore,
    compute: Callable[[list[Job]], None],
    workers: int,
) -> None:
    """One round of a shared campaign: claim up to a round of the pending runs (a chunk for
    every worker), compute those not stored meanwhile, release; wait a moment when another
    process holds every pending run."""
    size = max(1, workers) * chunk_size(len(pending), workers)
    mine: list[Job] = []
    try:
        for job in pending:
            if len(mine) == size:
                break
            if claims.take(job[0]):
                mine.append(job)
        done = store.done_keys()  # stored by the claimant that released it just now
        todo = [job for job in mine if job[0] not in done]
        if todo:
            compute(todo)
        else:
            time.sleep(POLL_S)
    finally:
        claims.release([key for key, _, _ in mine])


def _note_other_stream(
    out: Path,
    campaign: Campaign,
    settings: Settings,
    namespace: str,
    keys: Sequence[str],
    pending: int,
) -> None:
    """Say on stderr when runs of the other stream (single or batched) are stored for these
    keys: they are not reused, the pending runs are computed in this stream."""
    if not (out / FILENAME).exists():
        return
    others = [campaign.namespace] if namespace != campaign.namespace else []
    others += [f"{campaign.namespace}@{b.stream}" for b in {*BATCHINGS.values()}]
    wanted = set(keys)
    for other in others:
        if other == namespace:
            continue
        with ResultStore(out, other, settings) as store:
            found = len(store.done_keys() & wanted)
        if found:
            print(
                f"note: {found} runs of {campaign.name} are stored under {other!r}, another "
                f"random stream; computing {pending} runs under {namespace!r} instead",
                file=sys.stderr,
            )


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
