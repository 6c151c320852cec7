"""The experiment runner: seeds, the resumable store, and executors that agree bit for bit."""

from __future__ import annotations

import contextlib
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.exp_toy import ToyRun, executions, toy

from vastpath.errors import InputError
from vastpath.runs import Settings, run_campaign
from vastpath.runs.campaign import run_key, run_seed
from vastpath.runs.executors import (
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    make_executor,
)
from vastpath.runs.runner import chunk_size
from vastpath.runs.store import FILENAME, ResultStore
from vastpath.worker_server import start_worker_server

ROOT = Path(__file__).parents[2]  # tests.helpers is importable from here


def stored(out: Path, experiment, s: Settings) -> dict[str, str]:
    """Stored record JSON by run key."""
    with ResultStore(out, experiment.namespace, s) as store:
        keys = sorted(store.done_keys())
        return dict(zip(keys, store.records(keys), strict=True))


@given(st.lists(st.integers(0, 50), min_size=1, max_size=20, unique=True), st.randoms())
@settings(max_examples=30, deadline=None)
def test_a_runs_seed_depends_only_on_its_key(indices, random):
    keys = [run_key(ToyRun("a", i)) for i in indices]
    shuffled = random.sample(keys, len(keys))
    first = {k: run_seed(7, "toy", k).generate_state(4).tolist() for k in keys}
    again = {k: run_seed(7, "toy", k).generate_state(4).tolist() for k in shuffled}
    assert first == again
    assert len({tuple(v) for v in first.values()}) == len(keys)


def test_seed_changes_with_base_seed_and_namespace():
    key = run_key(ToyRun("a", 0))
    states = {
        tuple(run_seed(s, ns, key).generate_state(4)) for s in (0, 1) for ns in ("toy", "other")
    }
    assert len(states) == 4
    assert key == "group=a/index=0"


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"runs": 0}, "runs"),
        ({"iters": -3}, "iters"),
        ({"budget": "x"}, "budget"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_settings_are_input_errors(kwargs, field):
    with pytest.raises(InputError) as err:
        Settings(**{"runs": 2, "iters": 5, **kwargs})
    assert err.value.field == field


def test_bad_executor_options_are_input_errors():
    with pytest.raises(InputError, match="executor"):
        make_executor("threads")
    with pytest.raises(InputError, match="scheduler"):
        make_executor("process", scheduler="tcp://127.0.0.1:8786")


def test_rerun_recomputes_nothing_and_settings_never_mix(tmp_path):
    log = tmp_path / "log"
    exp = toy(log=str(log))
    small = exp.settings(runs=2)
    run_campaign(exp, small, tmp_path, SerialExecutor(), progress=False)
    assert len(executions(log)) == 4
    run_campaign(exp, small, tmp_path, SerialExecutor(), progress=False)
    assert len(executions(log)) == 4  # nothing recomputed
    run_campaign(exp, exp.settings(runs=3), tmp_path, SerialExecutor(), progress=False)
    assert executions(log)[4:] == ["group=a/index=2", "group=b/index=2"]  # only the new runs
    other = exp.settings(runs=2, iters=9)
    run_campaign(exp, other, tmp_path, SerialExecutor(), progress=False)
    assert len(executions(log)) == 10  # new settings: all runs again, stored apart
    assert len(stored(tmp_path, exp, small)) == 6
    assert all(len(r["history"]) == 9 for r in stored(tmp_path, exp, other).values())
    assert all(len(r["history"]) == 8 for r in stored(tmp_path, exp, small).values())


def test_seeded_records_are_reproducible_and_differ_between_runs(tmp_path):
    exp = toy()
    s = exp.settings(runs=4)
    run_campaign(exp, s, tmp_path / "one", SerialExecutor(), progress=False)
    run_campaign(exp, s, tmp_path / "two", SerialExecutor(), progress=False)
    one, two = stored(tmp_path / "one", exp, s), stored(tmp_path / "two", exp, s)
    assert one == two
    assert len({r["final"] for r in one.values()}) == len(one)
    other_seed = stored_after(exp, exp.settings(runs=4, seed=1), tmp_path / "three")
    assert not set(r["final"] for r in one.values()) & set(r["final"] for r in other_seed.values())


def stored_after(exp, s, out):
    run_campaign(exp, s, out, SerialExecutor(), progress=False)
    return stored(out, exp, s)


def test_process_executor_matches_serial_bit_for_bit(tmp_path):
    exp = toy()
    s = exp.settings(runs=20, iters=50)
    serial = stored_after(exp, s, tmp_path / "serial")
    run_campaign(exp, s, tmp_path / "process", ProcessExecutor(2), progress=False)
    assert stored(tmp_path / "process", exp, s) == serial
    assert (tmp_path / "serial/toy.csv").read_bytes() == (tmp_path / "process/toy.csv").read_bytes()


def test_a_worker_server_started_early_serves_the_process_executor(tmp_path):
    """``vastpath experiment`` starts the forkserver before its own imports; a pool opened
    after that (or a second start) uses the same server and gives the serial records."""
    exp = toy()
    s = exp.settings(runs=6, iters=20)
    serial = stored_after(exp, s, tmp_path / "serial")
    start_worker_server()
    start_worker_server()
    run_campaign(exp, s, tmp_path / "process", ProcessExecutor(2), progress=False)
    assert stored(tmp_path / "process", exp, s) == serial


def test_dask_local_cluster_and_a_joined_scheduler_match_serial_bit_for_bit(tmp_path):
    from distributed import LocalCluster

    exp = toy()
    s = exp.settings(runs=5, iters=30)
    serial = stored_after(exp, s, tmp_path / "serial")
    dask = DaskExecutor(workers=2, processes=False)
    run_campaign(exp, s, tmp_path / "dask", dask, progress=False)
    assert stored(tmp_path / "dask", exp, s) == serial
    with LocalCluster(n_workers=1, processes=False, dashboard_address=None) as cluster:
        joined = DaskExecutor(address=cluster.scheduler_address)
        run_campaign(exp, s, tmp_path / "joined", joined, progress=False)
    assert stored(tmp_path / "joined", exp, s) == serial


def test_chunks_are_bounded_and_single_worker_runs_one_at_a_time():
    assert chunk_size(720, 1) == 1
    assert chunk_size(720, 2) == 16
    assert chunk_size(40, 2) == 2
    assert chunk_size(1, 8) == 1


def test_duplicate_runs_are_refused(tmp_path):
    exp = toy()
    twice = type(exp)(**{**exp.__dict__, "runs": lambda s: [ToyRun("a", 0)] * 2})
    with pytest.raises(ValueError, match="twice"):
        run_campaign(twice, exp.settings(), tmp_path, SerialExecutor(), progress=False)


def workers_end(group: int, within: float) -> bool:
    """Whether every process of ``group`` is gone within ``within`` seconds."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        try:
            os.killpg(group, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.05)
    return False


def test_killed_runner_resumes_without_losing_or_recomputing_runs(tmp_path):
    runs, total = 30, 60
    out, log1, log2 = tmp_path / "out", tmp_path / "log1", tmp_path / "log2"
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]),
    }
    code = "import sys; from tests.helpers import exp_toy; exp_toy.main(sys.argv[1:])"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(out), str(log1), str(runs)],
        env=env,
        start_new_session=True,
    )
    try:
        rows = 0
        deadline = time.monotonic() + 60
        while rows < 10 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.01)
            if (out / FILENAME).exists():
                try:
                    with sqlite3.connect(out / FILENAME, timeout=5) as db:
                        rows = db.execute("SELECT count(*) FROM runs").fetchone()[0]
                except sqlite3.OperationalError:  # schema not created yet
                    rows = 0
        assert proc.poll() is None, "the runner finished before it could be killed"
        proc.kill()  # the runner only: its workers must notice and end on their own
        proc.wait()
        assert workers_end(proc.pid, within=10), "worker processes outlived the killed runner"
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    exp = toy(log=str(log2))
    s = exp.settings(runs=runs)
    before = set(stored(out, exp, s))
    assert 10 <= len(before) < total
    run_campaign(exp, s, out, SerialExecutor(), progress=False)
    after_kill = executions(log2)
    assert sorted(after_kill) == sorted(set(after_kill))  # each remaining run once
    assert not before & set(after_kill)  # no stored run executed again
    assert len(before) + len(after_kill) == total
    run_campaign(exp, s, tmp_path / "whole", SerialExecutor(), progress=False)
    assert (out / "toy.csv").read_bytes() == (tmp_path / "whole/toy.csv").read_bytes()
    assert stored(out, exp, s) == stored(tmp_path / "whole", exp, s)


def test_runs_stored_by_other_code_are_not_reused(tmp_path, monkeypatch):
    log = tmp_path / "log"
    exp = toy(log=str(log))
    s = exp.settings(runs=1)
    run_campaign(exp, s, tmp_path, SerialExecutor(), progress=False)
    assert len(executions(log)) == 2
    monkeypatch.setattr("vastpath.runs.campaign.code_fingerprint", lambda: "edited")
    run_campaign(exp, s, tmp_path, SerialExecutor(), progress=False)
    assert len(executions(log)) == 4  # the edited code recomputes its runs


def test_batched_executor_runs_unbatchable_experiments_one_by_one(tmp_path):
    """An experiment without a batched form runs as usual under the batched executor, with
    the same records as the serial executor."""
    from vastpath.runs.executors import BatchedExecutor

    exp = toy()
    s = exp.settings(runs=3, iters=10)
    serial = stored_after(exp, s, tmp_path / "serial")
    run_campaign(exp, s, tmp_path / "batched", BatchedExecutor(SerialExecutor()), progress=False)
    assert stored(tmp_path / "batched", exp, s) == serial
    assert make_executor("batched").workers >= 1
