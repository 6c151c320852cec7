"""Where runs execute: in this process, in local processes, or on a Dask cluster.

Every executor maps a picklable module-level function over items and yields the results as
they finish, in any order. The runner chunks runs into items, so the executor sees few, large
tasks; the results do not depend on the executor.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import os
import threading
from collections.abc import Callable, Iterator, Sequence
from multiprocessing.connection import Connection
from types import TracebackType
from typing import Any, Protocol

from vastpath.errors import InputError
from vastpath.worker_server import forkserver_context

EXECUTOR_NAMES = ("serial", "process", "batched", "dask")


class Executor(Protocol):
    """Context manager with a worker count and an unordered map."""

    workers: int

    def __enter__(self) -> Executor: ...

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None: ...

    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]: ...


class SerialExecutor:
    """Runs every item here, one after the other."""

    workers = 1

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        return None

    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        for item in items:
            yield fn(item)


class ProcessExecutor:
    """A ``concurrent.futures`` process pool on this machine (default: one worker per core).

    Workers start with ``forkserver``, so no thread of the parent (a progress bar, a Dask
    client) is ever forked; the server imports the experiments once, and every worker forks
    from it with them loaded.
    """

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        self._pool: cf.ProcessPoolExecutor | None = None
        self._lifeline: Connection | None = None

    def __enter__(self) -> ProcessExecutor:
        context = forkserver_context()
        lifeline, self._lifeline = context.Pipe(duplex=False)
        self._pool = cf.ProcessPoolExecutor(
            self.workers, mp_context=context, initializer=_exit_with, initargs=(lifeline,)
        )
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        assert self._pool is not None and self._lifeline is not None
        self._pool.shutdown(wait=True, cancel_futures=exc_type is not None)
        self._lifeline.close()

    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        assert self._pool is not None, "use the executor as a context manager"
        futures = [self._pool.submit(fn, item) for item in items]
        for future in cf.as_completed(futures):
            yield future.result()


def _exit_with(lifeline: Connection) -> None:
    """Worker initialiser: end this worker once the runner is gone, even if it was killed.

    Only the runner holds the pipe's write end, and a dead process's pipes close at once, so
    the read below returns (EOF) exactly when the runner stops.
    """

    def watch() -> None:
        with contextlib.suppress(EOFError, OSError):
            lifeline.recv_bytes()
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


class DaskExecutor:
    """A Dask cluster: a new ``distributed.LocalCluster``, or the one at ``address``."""

    def __init__(
        self, address: str | None = None, workers: int | None = None, processes: bool = True
    ) -> None:
        self.address = address
        self.workers = workers or os.cpu_count() or 1
        self.processes = processes
        self._client: Any = None
        self._cluster: Any = None

    def __enter__(self) -> DaskExecutor:
        from distributed import Client, LocalCluster

        if self.address is None:
            self._cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=self.processes,
                dashboard_address=None,
                silence_logs=logging.ERROR,
            )
            self._client = Client(self._cluster)
        else:
            try:
                self._client = Client(self.address, timeout=10)
            except (OSError, TimeoutError) as err:
                raise InputError("scheduler", f"cannot reach {self.address!r}: {err}") from None
            self.workers = max(1, sum(self._client.nthreads().values()))
        return self

    def __exit__(self, *exc: object) -> None:
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()

    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        from distributed import as_completed

        futures = [self._client.submit(fn, item, pure=False) for item in items]
        for future in as_completed(futures):
            yield future.result()


class BatchedExecutor:
    """Another executor (default: a process pool) that asks the runner for batched runs: the
    runs of an experiment that can batch them go to the workers group by group, each group as
    one array (``runner.register_batching``); the others run one by one as usual."""

    batched = True

    def __init__(self, inner: Executor | None = None) -> None:
        self.inner = inner if inner is not None else ProcessExecutor()
        self.workers = self.inner.workers

    def __enter__(self) -> BatchedExecutor:
        self.inner.__enter__()
        return self

    def __exit__(self, *exc: Any) -> None:
        self.inner.__exit__(*exc)

    def map_unordered(self, fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
        return self.inner.map_unordered(fn, items)


def make_executor(name: str, scheduler: str | None = None) -> Executor:
    """The executor called ``name``; ``scheduler`` (a Dask address) needs ``dask``."""
    if name not in EXECUTOR_NAMES:
        raise InputError("executor", f"must be one of {', '.join(EXECUTOR_NAMES)}, got {name!r}")
    if scheduler is not None and name != "dask":
        raise InputError("scheduler", f"needs `executor` dask, not {name!r}")
    if name == "serial":
        return SerialExecutor()
    if name == "process":
        return ProcessExecutor()
    if name == "batched":
        return BatchedExecutor()
    return DaskExecutor(address=scheduler)
