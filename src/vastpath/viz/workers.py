"""Figures drawn by a worker process that starts before the planning.

matplotlib's import costs about a quarter of a second of CPU, about as much as two of
``vastpath plan``'s figures. :class:`FigureWorkers` forks its worker when the command starts,
so that this import runs on the other core while the environment and the two layers are
computed; the figures are then drawn there while this process writes the other files. One
worker, not two: a second one pays matplotlib's import again to save a fraction of the
figures' wall time. Each figure is the same function call as a serial drawing, so the PNG files
are byte-identical (``tests/viz/test_workers.py``). Where fork is not the platform's way (not
Linux), there is one core or this process is a daemonic worker itself, the figures are drawn in
this process. The workers die with the command, also when it is killed (:func:`die_with`).
"""

from __future__ import annotations

import gc
import multiprocessing
import os
import signal
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from types import TracebackType
from typing import Any

Job = tuple[Callable[..., Path], tuple[Any, ...]]
"""One figure: a drawing function of :mod:`vastpath.viz` and its arguments."""


PR_SET_PDEATHSIG = 1
"""Linux ``prctl`` option: the signal this process gets when its parent dies."""


def die_with(parent: int) -> None:
    """End this process when ``parent`` (the process that forked it) dies, even by SIGKILL:
    Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)``; if the parent is already gone, exit now."""
    import ctypes

    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:  # died before the prctl took effect
        os._exit(1)


def _warm_up(parent: int) -> None:
    """Die with the command (:func:`die_with`), leave signals to it (SIGTERM ends a worker,
    Ctrl-C is the command's), import what the figures draw with and freeze the imported heap
    (no collection walks matplotlib's modules while the figures are drawn)."""
    die_with(parent)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import matplotlib.backends.backend_agg
    import matplotlib.figure  # noqa: F401
    from mpl_toolkits import mplot3d  # noqa: F401

    import vastpath.viz.route  # noqa: F401

    gc.freeze()


def _ready() -> None:
    """A first task: makes the pool start its workers (and their warm-up) now."""


def _draw_here(jobs: Sequence[Job]) -> list[Path]:
    return [fn(*args) for fn, args in jobs]


class FigureWorkers:
    """``processes`` warmed-up workers for drawing figures (a context manager); none, so the
    figures are drawn here, with ``processes=0`` or a single core."""

    def __init__(self, processes: int = 1) -> None:
        self._pool: ProcessPoolExecutor | None = None
        daemon = multiprocessing.current_process().daemon  # may not have children
        cores = os.cpu_count() or 1
        if sys.platform == "linux" and processes > 0 and cores > 1 and not daemon:
            self._pool = ProcessPoolExecutor(processes, multiprocessing.get_context("fork"),
                                             initializer=_warm_up,
                                             initargs=(os.getpid(),))  # fmt: skip
            self._pool.submit(_ready)  # with fork, all workers start at the first task

    def start(self, jobs: Sequence[Job]) -> Callable[[], list[Path]]:
        """Start drawing every job in parallel on the workers; returns the call that waits for
        them and gives their paths in job order, raising a job's error. Without workers, or
        if a worker died, that call draws the jobs here."""
        pool = self._pool
        if pool is None:
            return lambda: _draw_here(jobs)
        try:
            pending = [pool.submit(fn, *args) for fn, args in jobs]
        except BrokenProcessPool:
            return lambda: _draw_here(jobs)

        def wait() -> list[Path]:
            try:
                return [p.result() for p in pending]
            except BrokenProcessPool:
                self.close()
                return _draw_here(jobs)

        return wait

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def __enter__(self) -> FigureWorkers:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
