"""Time of vastpath's optimisers on F1 (30-D sphere, pop 30, 500 iterations) beside mealpy and
niapy, and beside a baseline source tree, measured in one run.

    .venv/bin/python benchmarks/optim_speed.py [--runs 20] [--peer-runs 5] [--profile]
    .venv/bin/python benchmarks/optim_speed.py --baseline /tmp/base/src --rounds 3 --no-peers

The peers run in their own venv (mealpy pins an older numpy), by default
``/tmp/vastpath-venv-peers`` (``--peer-venv`` or ``VASTPATH_PEER_VENV`` to change it, never
inside the repository); the script creates it from ``benchmarks/peers/requirements.txt`` when
missing. Every time is the median over runs of one whole run (initial population included), as
wall time and as CPU time of the process (the machine may be shared: CPU time is the steadier of
the two); BLAS runs on one thread on both sides. A speed-up is the peer's median over ours, for
the same algorithm and for our DBO.

``--baseline SRC`` times the same runs of another source tree (for example a commit unpacked
with ``git archive COMMIT src | tar -x -C /tmp/base``) in a child process with
``PYTHONPATH=SRC``, alternating round by round with this tree's (also in a child process), and
prints the ratios (``--baseline-methods igwo@batch`` compares ``minimize_batch`` of 30 runs
on F1 and F3, time per run). ``--batched`` adds the time per run of ``minimize_batch`` (30
runs at once).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import cProfile
import io
import json
import pstats
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from vastpath.optim import BATCHED, FUNCTIONS, Problem, minimize, minimize_batch
from vastpath.optim.functions import sphere

HERE = Path(__file__).resolve().parent
DEFAULT_PEER_VENV = Path(os.environ.get("VASTPATH_PEER_VENV", "/tmp/vastpath-venv-peers"))
DIM, POP, ITERS = 30, 30, 500
OURS = ["dbo", "amdbo", "ssa", "igwo", "gwo", "pso", "ga"]
#: peer -> our algorithm of the same name
PEERS = {
    "mealpy GWO": "gwo",
    "mealpy SSA": "ssa",
    "mealpy PSO": "pso",
    "niapy GWO": "gwo",
    "niapy PSO": "pso",
}

#: a child process timing this or a baseline tree: argv methods, dims, runs -> JSON medians
_CHILD = r"""
import os, sys, json, time
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import numpy as np
from vastpath.optim import FUNCTIONS, Problem, minimize, minimize_batch
from vastpath.optim.functions import sphere
methods, runs = sys.argv[1].split(","), int(sys.argv[3])
dims = [int(d) for d in sys.argv[2].split(",")]
out = {}
for d in dims:
    box = FUNCTIONS.get("F1") if d == 30 else Problem(sphere, np.full(d, -100.0), np.full(d, 100.0))
    for m in (m for m in methods if not m.endswith("@batch")):
        minimize(box, m, pop_size=30, max_iter=500, rng=0)
        ts = []
        for seed in range(runs):
            w, c = time.perf_counter(), time.process_time()
            minimize(box, m, pop_size=30, max_iter=500, rng=seed)
            ts.append((time.perf_counter() - w, time.process_time() - c))
        out[f"{m} d={d}"] = np.median(ts, axis=0).tolist()
for m in (m for m in methods if m.endswith("@batch")):  # 30 runs at once, time per run
    for name in ("F1", "F3"):
        box = FUNCTIONS.get(name)
        minimize_batch(box, m[:-6], range(30), pop_size=30, max_iter=5)
        ts = []
        for _ in range(3):
            w, c = time.perf_counter(), time.process_time()
            minimize_batch(box, m[:-6], range(30), pop_size=30, max_iter=500)
            ts.append(((time.perf_counter() - w) / 30, (time.process_time() - c) / 30))
        out[f"{m} {name}"] = np.median(ts, axis=0).tolist()
print(json.dumps(out))
"""


def ensure_peer_venv(venv: Path) -> Path:
    python = venv / "bin" / "python"
    if python.exists():
        return python
    print(f"creating {venv} ...", file=sys.stderr)
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    requirements = HERE / "peers" / "requirements.txt"
    pip = [str(python), "-m", "pip", "install", "-q", "-r", str(requirements)]
    subprocess.run(pip, check=True)
    return python


def time_peers(runs: int, venv: Path) -> dict[str, np.ndarray]:
    """Median (wall, CPU) seconds per peer."""
    python = ensure_peer_venv(venv)
    script = HERE / "peers" / "time_peers.py"
    args = [str(python), str(script), str(DIM), str(POP), str(ITERS), str(runs)]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    return {name: np.median(times, axis=0) for name, times in json.loads(out).items()}


def time_ours(method: str, runs: int, problem: Problem | None = None) -> np.ndarray:
    """Median (wall, CPU) seconds of one run of ours (on F1 unless ``problem`` is given)."""
    problem = problem or FUNCTIONS.get("F1")
    minimize(problem, method, pop_size=POP, max_iter=ITERS, rng=0)  # warm-up
    times = []
    for seed in range(runs):
        wall, cpu = time.perf_counter(), time.process_time()
        minimize(problem, method, pop_size=POP, max_iter=ITERS, rng=seed)
        times.append((time.perf_counter() - wall, time.process_time() - cpu))
    return np.median(times, axis=0)


def time_batched(method: str, n_runs: int = 30) -> np.ndarray:
    """(wall, CPU) seconds per run of one ``minimize_batch`` of ``n_runs`` runs on F1."""
    wall, cpu = time.perf_counter(), time.process_time()
    minimize_batch(FUNCTIONS.get("F1"), method, range(n_runs), pop_size=POP, max_iter=ITERS)
    return np.array([time.perf_counter() - wall, time.process_time() - cpu]) / n_runs


def time_tree(src: str | None, methods: list[str], dims: list[int], runs: int) -> dict:
    """Medians of a child process on ``src`` (None: this tree)."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src
    args = [sys.executable, "-c", _CHILD, ",".join(methods), ",".join(map(str, dims)), str(runs)]
    out = subprocess.run(args, check=True, capture_output=True, text=True, env=env).stdout
    return json.loads(out)


def compare_baseline(src: str, rounds: int, runs: int, methods: list[str]) -> None:
    """This tree against ``src``, alternating child processes round by round."""
    dims = [1, 30]
    ours: list[dict] = []
    base: list[dict] = []
    for _ in range(rounds):
        base.append(time_tree(src, methods, dims, runs))
        ours.append(time_tree(None, methods, dims, runs))
    print(f"\nagainst the baseline {src} ({rounds} alternating rounds x {runs} runs; CPU ms,")
    print("median over rounds of each round's median; ratio = baseline / ours)")
    print(f"{'run':<14}{'baseline':>10}{'ours':>9}{'ratio':>8}   per-round ratios")
    for key in ours[0]:
        b = np.array([r[key][1] for r in base]) * 1e3
        o = np.array([r[key][1] for r in ours]) * 1e3
        per = " ".join(f"{x:.2f}" for x in b / o)
        ratio = np.median(b / o)
        print(f"{key:<14}{np.median(b):>10.1f}{np.median(o):>9.1f}{ratio:>7.2f}x   {per}")


def profile_dbo(lines: int = 15) -> str:
    profiler = cProfile.Profile(time.process_time)
    profiler.runcall(minimize, FUNCTIONS.get("F1"), "dbo", pop_size=POP, max_iter=ITERS, rng=0)
    text = io.StringIO()
    pstats.Stats(profiler, stream=text).sort_stats("tottime").print_stats(lines)
    return text.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="runs per algorithm of ours")
    parser.add_argument("--peer-runs", type=int, default=5, help="runs per peer algorithm")
    parser.add_argument("--no-peers", action="store_true", help="time ours only")
    parser.add_argument("--peer-venv", type=Path, default=DEFAULT_PEER_VENV)
    parser.add_argument("--profile", action="store_true", help="also cProfile one DBO run")
    parser.add_argument("--baseline", metavar="SRC", help="source tree to compare with")
    parser.add_argument("--rounds", type=int, default=3, help="alternating rounds (baseline)")
    parser.add_argument(
        "--baseline-methods",
        default="dbo",
        help="comma-separated; NAME@batch: minimize_batch of 30 runs on F1, F3",
    )
    parser.add_argument("--batched", action="store_true", help="also time minimize_batch")
    args = parser.parse_args()

    print(f"F1 sphere, {DIM}-D, pop {POP}, {ITERS} iterations; median time of one run")
    ours = {m: time_ours(m, args.runs) for m in OURS}
    peers = {} if args.no_peers else time_peers(args.peer_runs, args.peer_venv)
    # ours again after the peers, so that load from other processes shows as a drift
    ours_after = {m: time_ours(m, args.runs) for m in OURS}

    slow = {m: np.maximum(ours[m], ours_after[m]) for m in OURS}
    print(f"\n{'ours':<8}{'wall ms':>10}{'CPU ms':>9}   (before / after the peers)")
    for m in OURS:
        (w0, c0), (w1, c1) = ours[m] * 1e3, ours_after[m] * 1e3
        print(f"{m:<8}{w0:>6.1f} / {w1:<6.1f}{c0:>6.1f} / {c1:<6.1f}")
    if peers:
        print(f"\n{'peer':<12}{'wall ms':>9}{'CPU ms':>9}{'same alg.':>14}{'vs our DBO':>14}")
        for name, (wall, cpu) in peers.items():
            mine, dbo = slow[PEERS[name]], slow["dbo"]
            same = f"{wall / mine[0]:.0f}x/{cpu / mine[1]:.0f}x"
            vs_dbo = f"{wall / dbo[0]:.0f}x/{cpu / dbo[1]:.0f}x"
            print(f"{name:<12}{wall * 1e3:>9.0f}{cpu * 1e3:>9.0f}{same:>14}{vs_dbo:>14}")
        print("(speed-ups wall/CPU, against the slower of our two medians)")
    if args.batched:
        print("\nminimize_batch, 30 runs at once: time per run (wall / CPU ms) and the single")
        print("run's CPU median over it")
        for m in OURS:
            if m in BATCHED:
                wall, cpu = time_batched(m) * 1e3
                print(f"  {m:<8}{wall:>7.1f} /{cpu:>6.1f}   {slow[m][1] * 1e3 / cpu:5.1f}x")
    print("\nDBO on the sphere by dimension (pop 30, 500 iterations): the d = 1 time is the")
    print("fixed per-call overhead of the loop")
    for d in (1, 30, 100):
        box = Problem(sphere, np.full(d, -100.0), np.full(d, 100.0))
        wall, cpu = time_ours("dbo", args.runs, box) * 1e3
        print(f"  d = {d:<4} wall {wall:6.1f} ms   CPU {cpu:6.1f} ms")
    if args.baseline:
        methods = args.baseline_methods.split(",")
        compare_baseline(args.baseline, args.rounds, min(args.runs, 10), methods)
    if args.profile:
        print("\ncProfile of one DBO run (tottime, CPU clock):")
        print(profile_dbo())


if __name__ == "__main__":
    main()
