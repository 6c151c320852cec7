"""Issue 23, signals late in ``vastpath plan`` (the full run: benchmarks/signals.py): SIGTERM
while the outputs are written exits 130 with ``aborted`` and leaves no temporary; SIGKILL
leaves no figure worker alive; either way, the rerun into the folder works and is whole."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from tests.cli.test_bad_inputs import scene, write_scene
from tests.helpers.processes import half_written, leftovers, session_pids

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="/proc and fork workers")


def _start(scenario: Path, out: Path, log: Path) -> subprocess.Popen:
    with log.open("w") as err:  # a file: an orphan holding a pipe would block the read
        return subprocess.Popen([sys.executable, "-m", "vastpath", "plan", str(scenario),
                                 "--out", str(out)], stdout=subprocess.DEVNULL, stderr=err,
                                start_new_session=True)  # fmt: skip


def _until(condition, timeout_s: float = 120.0) -> None:
    end = time.monotonic() + timeout_s
    while not condition():
        assert time.monotonic() < end, "timed out"
        time.sleep(0.005)


def _rerun_is_whole(scenario: Path, out: Path) -> None:
    rerun = subprocess.run([sys.executable, "-m", "vastpath", "-q", "plan", str(scenario),
                            "--out", str(out), "--no-figures"], capture_output=True, text=True,
                           timeout=300)  # fmt: skip
    assert rerun.returncode == 0, rerun.stderr
    assert half_written(out) == []


def _signalled(proc: subprocess.Popen, ready, signum: int) -> list[int]:
    """Send ``signum`` to the command once ``ready()``, wait for it to end, and return the
    processes of its session still alive then (killed, so no test leaves any behind)."""
    try:
        _until(ready)
        proc.send_signal(signum)
        proc.wait(timeout=60)
    finally:
        alive = leftovers(proc.pid)
        for pid in alive:
            os.kill(pid, signal.SIGKILL)
    return alive


def test_sigterm_while_writing_the_outputs_exits_130(tmp_path):
    scenario = write_scene(tmp_path, scene(airspace__target_latlon=[30.0, 90.0]))
    out, log = tmp_path / "out", tmp_path / "stderr.txt"
    proc = _start(scenario, out, log)
    alive = _signalled(proc, lambda: out.is_dir() and any(out.iterdir()), signal.SIGTERM)
    assert proc.returncode == 130, log.read_text()
    assert log.read_text().strip().splitlines() == ["aborted"]
    assert alive == []
    assert half_written(out) == [] and not (out / "manifest.json").exists()
    _rerun_is_whole(scenario, out)


@pytest.mark.skipif((os.cpu_count() or 1) < 2, reason="figure workers need two cores")
def test_sigkill_leaves_no_figure_worker(tmp_path):
    scenario = write_scene(tmp_path, scene(airspace__target_latlon=[30.0, 90.0]))
    out, log = tmp_path / "out", tmp_path / "stderr.txt"
    proc = _start(scenario, out, log)
    workers: set[int] = set()

    def workers_started() -> bool:  # the command and its figure worker
        workers.update(set(session_pids(proc.pid)) - {proc.pid})
        return len(workers) >= 1

    alive = _signalled(proc, workers_started, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    assert workers and alive == []
    assert half_written(out, temporaries=False) == []  # hidden temporaries may stay till the rerun
    _rerun_is_whole(scenario, out)
