"""SIGTERM and SIGKILL of ``vastpath plan`` at random moments (issue 23).

Each trial starts ``vastpath plan SCENARIO --out DIR`` in a new session, sends the signal to
the command (its main process only, as ``kill PID`` does) at a seeded random moment of a full
run's time (after :data:`START_S`), and checks: SIGTERM exits 130 with the one line
``aborted`` (0 or 3 when the run had finished); no process of the session is left 5 s after
the command ended (the figure workers die with it); no half-written file (every JSON file
parses, every file the manifest names is as it says, and after SIGTERM no temporary beside
the outputs; after SIGKILL the writers' hidden temporaries stay); and a rerun into the same
folder works and leaves the folder whole (a killed run's temporaries removed):

    .venv/bin/python benchmarks/signals.py [--trials 20] [--scenario paper] [--seed 0]
        [--out signals.json]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the tests' helpers
from tests.helpers.processes import half_written, leftovers

START_S = 0.2
"""The earliest signal: before it Python starts and imports ``vastpath`` (about 0.1 s), and a
SIGTERM then ends the process by its default action (nothing is written by then)."""


def command(scenario: str, out: Path) -> list[str]:
    return [sys.executable, "-m", "vastpath", "plan", scenario, "--out", str(out)]


def trial(scenario: str, out: Path, sig: int, delay_s: float) -> dict:
    """One run signalled after ``delay_s``; what the checks found."""
    log = out.with_name(out.name + ".stderr")  # a file: an orphan holding a pipe blocks no read
    with log.open("w") as stderr:
        proc = subprocess.Popen(command(scenario, out), stdout=subprocess.DEVNULL, stderr=stderr,
                                start_new_session=True)  # fmt: skip
        time.sleep(delay_s)
        proc.send_signal(sig)
        proc.wait(timeout=120)
    err = log.read_text()
    alive = leftovers(proc.pid)
    for pid in alive:  # leave nothing behind, whatever the verdict
        os.kill(pid, signal.SIGKILL)
    lines = err.strip().splitlines()
    if sig == signal.SIGTERM:
        ok_exit = proc.returncode in (0, 3) or (proc.returncode == 130 and lines == ["aborted"])
    else:
        ok_exit = proc.returncode in (0, 3, -signal.SIGKILL)  # 0 / 3: it had finished
    killed = sig == signal.SIGKILL  # its hidden temporaries stay until the rerun
    broken = half_written(out, temporaries=not killed) if out.exists() else []
    debris = len(half_written(out)) - len(broken) if out.exists() else 0
    rerun = subprocess.run(command(scenario, out), capture_output=True, text=True, timeout=300)
    return {"signal": signal.Signals(sig).name, "delay_s": round(delay_s, 3),
            "exit": proc.returncode, "stderr_tail": lines[-1:], "exit_ok": ok_exit,
            "orphans": len(alive), "half_written": broken, "temporaries_left": debris,
            "rerun_exit": rerun.returncode, "rerun_whole": not half_written(out)}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=20, help="trials per signal")
    ap.add_argument("--scenario", default="paper")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("signals.json"))
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory(prefix="vastpath-signals-") as tmp:
        t0 = time.perf_counter()
        full = subprocess.run(command(args.scenario, Path(tmp) / "full"), capture_output=True,
                              timeout=300)  # fmt: skip
        full_s = time.perf_counter() - t0
        assert full.returncode in (0, 3), full.stderr
        rows = []
        for sig in (signal.SIGTERM, signal.SIGKILL):
            for k in range(args.trials):
                out = Path(tmp) / f"{signal.Signals(sig).name}-{k}"
                delay = float(rng.uniform(START_S, full_s))
                rows.append(trial(args.scenario, out, sig, delay))
                print(json.dumps(rows[-1]), flush=True)
    good = [r["exit_ok"] and not r["orphans"] and not r["half_written"]
            and r["rerun_exit"] in (0, 3) and r["rerun_whole"] for r in rows]  # fmt: skip
    summary = {"scenario": args.scenario, "full_run_s": round(full_s, 2), "trials": len(rows),
               "passed": int(sum(good)), "rows": rows}  # fmt: skip
    args.out.write_text(json.dumps(summary, indent=1) + "\n", encoding="utf-8")
    print(f"{sum(good)} of {len(rows)} trials passed (full run {full_s:.1f} s) -> {args.out}")
    sys.exit(0 if all(good) else 1)


if __name__ == "__main__":
    main()
