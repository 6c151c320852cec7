"""Claims: processes running one campaign into one folder share its runs, each run computed
once; a claim whose process is gone is taken over."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from pathlib import Path

from tests.helpers.exp_toy import executions, toy

from vastpath.runs import run_campaign
from vastpath.runs.campaign import run_key
from vastpath.runs.claims import Claims, started
from vastpath.runs.executors import SerialExecutor

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}


def test_a_claim_is_held_once_and_released(tmp_path):
    mine, other = Claims(tmp_path, "toy"), Claims(tmp_path, "toy")
    assert mine.take("k") and not other.take("k") and not mine.take("k")
    assert other.take("j")  # another key is free
    mine.release(["k"])
    assert other.take("k")
    assert Claims(tmp_path, "other namespace").take("k")  # namespaces do not share claims


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_a_claim_of_a_gone_process_is_taken_over(tmp_path):
    claims = Claims(tmp_path, "toy")
    host = socket.gethostname()
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    time.sleep(0.2)
    alive = f"{host} {holder.pid} {started(holder.pid)}"
    cases = {
        "dead": (f"{host} {_dead_pid()} 1", True),
        "reused id": (f"{host} {os.getpid()} {started(os.getpid())}0", True),
        "other host": (f"not-{host} {os.getpid()} 1", True),
        "alive": (alive, False),
        "being written": ("", False),
    }
    claims.folder.mkdir(parents=True)
    for key, (text, taken) in cases.items():
        claims._path(key).write_text(text)
        assert claims.take(key) == taken, key
        assert (claims._path(key).read_text() == claims.owner) == taken, key
    holder.kill()
    holder.wait()
    assert claims.take("alive")  # its holder is gone now


def test_two_processes_share_the_runs_and_compute_each_once(tmp_path):
    runs = 8  # 16 runs of 0.05 s each
    out = tmp_path / "out"
    logs = [tmp_path / "log1", tmp_path / "log2"]
    code = "import sys; from tests.helpers import exp_toy; exp_toy.shared(sys.argv[1:])"
    procs = [subprocess.Popen([sys.executable, "-c", code, str(out), str(log), str(runs)],
                              env=ENV) for log in logs]  # fmt: skip
    for proc in procs:
        assert proc.wait(timeout=120) == 0
    done = [executions(log) for log in logs]
    exp = toy()
    keys = [run_key(spec) for spec in exp.runs(exp.settings(runs=runs))]
    assert sorted(done[0] + done[1]) == sorted(keys)  # every run once, none twice
    assert done[0] and done[1]  # both did a share
    assert (out / "toy.csv").read_text().count("\n") == len(keys) + 1
    assert [p for p in (out / "claims").rglob("*") if p.is_file()] == []  # all released


def test_a_run_held_by_a_live_process_waits_for_it(tmp_path):
    exp = toy(log=str(tmp_path / "log"))
    settings = exp.settings(runs=1)
    held = run_key(exp.runs(settings)[0])
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1.5)"])
    claims = Claims(tmp_path / "out", exp.namespace)
    claims.folder.mkdir(parents=True)
    claims._path(held).write_text(f"{socket.gethostname()} {holder.pid} {started(holder.pid)}")
    t0 = time.monotonic()
    run_campaign(exp, settings, tmp_path / "out", SerialExecutor(), False, share=True)
    holder.wait()
    assert time.monotonic() - t0 >= 1.0  # waited for the holder to end, then took the run
    assert sorted(executions(tmp_path / "log")) == sorted(
        run_key(spec) for spec in exp.runs(settings)
    )
