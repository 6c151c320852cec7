"""Figures drawn by worker processes that start before the planning.

matplotlib's import and its first drawing (fonts, projections) cost about half a second of
CPU, more than any of ``vastpath plan``'s figures. :class:`FigureWorkers` forks its workers
when the command starts, so that this warm-up runs on the other core while the environment and
the two layers are computed; the figures are then drawn by the workers in parallel. Each figure
is the same function call as a serial drawing, so the PNG files are byte-identical
(``tests/viz/test_workers.py``). Where fork is not the platform's way (not Linux) or there is
one core, :meth:`FigureWorkers.draw` draws in this process.
"""

from __future__ import annotations

import io
import multiprocessing
import os
import sys
from collections.abc import Callable, Sequence
from multiprocessing.pool import Pool
from pathlib import Path
from types import TracebackType
from typing import Any

Job = tuple[Callable[..., Path], tuple[Any, ...]]
"""One figure: a drawing function of :mod:`vastpath.viz` and its arguments."""


def _warm_up() -> None:
    """Import what the figures draw with and draw once (loads fonts and projections)."""
    from matplotlib.figure import Figure
    from mpl_toolkits import mplot3d  # noqa: F401

    import vastpath.viz.route  # noqa: F401

    fig = Figure(figsize=(2, 2))
    fig.add_subplot(121, projection="polar").set_title("warm-up")
    fig.add_subplot(122, projection="3d")
    fig.savefig(io.BytesIO(), format="png")


class FigureWorkers:
    """Up to ``processes`` warmed-up workers for drawing figures (a context manager)."""

    def __init__(self, processes: int = 2) -> None:
        n = min(processes, os.cpu_count() or 1)
        fork = sys.platform == "linux" and n > 1
        self._pool: Pool | None = None
        if fork:
            self._pool = multiprocessing.get_context("fork").Pool(n, initializer=_warm_up)

    def start(self, jobs: Sequence[Job]) -> Callable[[], list[Path]]:
        """Start drawing every job in parallel on the workers; returns the call that waits for
        them and gives their paths in job order, raising a job's error (without workers, that
        call draws them here)."""
        if self._pool is None:
            return lambda: [fn(*args) for fn, args in jobs]
        pending = [self._pool.apply_async(fn, args) for fn, args in jobs]
        return lambda: [p.get() for p in pending]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.terminate()
            self._pool.join()
            self._pool = None

    def __enter__(self) -> FigureWorkers:
        return self

    def __exit__(
        self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()
