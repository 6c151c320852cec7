"""Figure workers: the same PNG bytes as drawing here, job order kept, errors raised here,
the imported heap frozen in a worker, matplotlib's documentation skipped there."""

import gc
import multiprocessing
import os
import subprocess
import sys

import numpy as np
import pytest

from vastpath.viz.route import plot_convergence
from vastpath.viz.workers import FigureWorkers


def jobs(folder):
    x = np.arange(1, 21)
    return [
        (plot_convergence, ({f"run {k}": (x, 10.0 ** (3 - 0.1 * k * x))}, folder / f"c{k}.png"))
        for k in range(1, 4)
    ]


@pytest.mark.skipif(sys.platform != "linux", reason="workers fork on Linux only")
def test_workers_draw_the_same_bytes_as_this_process_in_job_order(tmp_path):
    (tmp_path / "here").mkdir()
    (tmp_path / "workers").mkdir()
    here = FigureWorkers(processes=0).start(jobs(tmp_path / "here"))()
    with FigureWorkers() as workers:
        assert workers._pool is not None  # really in other processes
        paths = workers.start(jobs(tmp_path / "workers"))()
    assert [p.name for p in paths] == ["c1.png", "c2.png", "c3.png"]
    for a, b in zip(here, paths, strict=True):
        assert a.read_bytes() == b.read_bytes()


def failing_job(path):
    raise ValueError(f"cannot draw {path}")


def dies_in_a_worker(path, parent):
    if os.getpid() != parent:
        os._exit(1)  # a worker killed mid-job
    return path


@pytest.mark.skipif(sys.platform != "linux", reason="workers fork on Linux only")
def test_a_worker_that_dies_leaves_its_figures_to_this_process(tmp_path):
    with FigureWorkers(processes=2) as workers:
        paths = workers.start([(dies_in_a_worker, (tmp_path / "a.png", os.getpid()))])()
    assert paths == [tmp_path / "a.png"]


@pytest.mark.parametrize("processes", [0, 1])
def test_a_failing_job_raises_here_and_the_workers_end(tmp_path, processes):
    with FigureWorkers(processes=processes) as workers:
        wait = workers.start([(failing_job, (tmp_path / "x.png",))])
        with pytest.raises(ValueError, match="cannot draw"):
            wait()
    assert workers._pool is None


def draw_in_a_daemon(folder):
    with FigureWorkers(processes=2) as workers:
        (folder / "pool.txt").write_text(str(workers._pool is None))
        workers.start(jobs(folder))()


@pytest.mark.skipif(sys.platform != "linux", reason="workers fork on Linux only")
def test_a_daemonic_process_draws_its_figures_itself(tmp_path):
    proc = multiprocessing.get_context("fork").Process(target=draw_in_a_daemon, args=(tmp_path,),
                                                      daemon=True)  # fmt: skip
    proc.start()
    proc.join(120)
    assert proc.exitcode == 0
    assert (tmp_path / "pool.txt").read_text() == "True"  # no children of a daemon
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["c1.png", "c2.png", "c3.png"]


def freeze_count():
    return gc.get_freeze_count()


@pytest.mark.skipif(sys.platform != "linux", reason="workers fork on Linux only")
def test_a_worker_freezes_the_heap_it_has_imported():
    gc.unfreeze()
    try:
        with FigureWorkers() as workers:
            (frozen,) = workers.start([(freeze_count, ())])()
        assert gc.get_freeze_count() == 0 and frozen > 0  # in the worker, not here
    finally:
        gc.unfreeze()


def gc_enabled():
    return gc.isenabled()


@pytest.mark.skipif(sys.platform != "linux", reason="workers fork on Linux only")
def test_a_worker_collects_again_once_warmed_up():
    with FigureWorkers() as workers:
        assert workers.start([(gc_enabled, ())])() == [True]


DRAW = """
import sys
if sys.argv[1] == "skip":
    from vastpath.viz.workers import skip_artist_docs
    skip_artist_docs()
from matplotlib.artist import Artist
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from vastpath.viz.maps import save_figure
fig = Figure(figsize=(3, 2))
ax = fig.add_subplot()
(line,) = ax.plot([0, 1, 3], [2, 0, 1], "o-", label="route")
line.set(lw=3, color="C1")  # an alias and a property, through Line2D's own set()
ax.legend()
ax.set_title("a title")
save_figure(fig, sys.argv[2])
documented = "Supported properties" in (Line2D.set.__doc__ or "")
tables = "agg_filter" in (ax.plot.__doc__ or "")  # Line2D's property table in plot's docstring
print(line.get_linewidth(), Line2D.set is not Artist.set, documented, tables)
"""


def test_skipping_matplotlibs_documentation_draws_the_same_bytes(tmp_path):
    answers = {}
    for mode in ("skip", "keep"):
        done = subprocess.run([sys.executable, "-c", DRAW, mode, str(tmp_path / f"{mode}.png")],
                              capture_output=True, text=True, check=True, timeout=300)  # fmt: skip
        answers[mode] = done.stdout.split()
    assert answers["skip"] == ["3.0", "True", "False", "False"]  # Line2D's own set() works
    assert answers["keep"] == ["3.0", "True", "True", "True"]
    assert (tmp_path / "skip.png").read_bytes() == (tmp_path / "keep.png").read_bytes()
