"""Wall time of vastpath's optimisers on F1 (30-D sphere, pop 30, 500 iterations) beside
mealpy and niapy, measured in one run.

    .venv/bin/python benchmarks/optim_speed.py [--runs 20] [--peer-runs 5] [--profile]

The peers run in their own venv, ``benchmarks/.venv-peers`` (mealpy pins an older numpy); the
script creates it from ``benchmarks/peers/requirements.txt`` when missing. Every time is the
median over runs of one whole run (initial population included), as wall time and as CPU time
of the process (the machine may be shared: CPU time is the steadier of the two); BLAS runs on
one thread on both sides. A speed-up is the peer's median over ours, for the same algorithm
and for our DBO.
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

from vastpath.optim import FUNCTIONS, Problem, minimize
from vastpath.optim.functions import sphere

HERE = Path(__file__).resolve().parent
PEER_VENV = HERE / ".venv-peers"
PEER_PYTHON = PEER_VENV / "bin" / "python"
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


def ensure_peer_venv() -> None:
    if PEER_PYTHON.exists():
        return
    print(f"creating {PEER_VENV} ...", file=sys.stderr)
    subprocess.run([sys.executable, "-m", "venv", str(PEER_VENV)], check=True)
    requirements = HERE / "peers" / "requirements.txt"
    pip = [str(PEER_PYTHON), "-m", "pip", "install", "-q", "-r", str(requirements)]
    subprocess.run(pip, check=True)


def time_peers(runs: int) -> dict[str, np.ndarray]:
    """Median (wall, CPU) seconds per peer."""
    ensure_peer_venv()
    script = HERE / "peers" / "time_peers.py"
    args = [str(PEER_PYTHON), str(script), str(DIM), str(POP), str(ITERS), str(runs)]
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


def profile_dbo(lines: int = 15) -> str:
    profiler = cProfile.Profile()
    profiler.runcall(minimize, FUNCTIONS.get("F1"), "dbo", pop_size=POP, max_iter=ITERS, rng=0)
    text = io.StringIO()
    pstats.Stats(profiler, stream=text).sort_stats("tottime").print_stats(lines)
    return text.getvalue()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="runs per algorithm of ours")
    parser.add_argument("--peer-runs", type=int, default=5, help="runs per peer algorithm")
    parser.add_argument("--no-peers", action="store_true", help="time ours only")
    parser.add_argument("--profile", action="store_true", help="also cProfile one DBO run")
    args = parser.parse_args()

    print(f"F1 sphere, {DIM}-D, pop {POP}, {ITERS} iterations; median time of one run")
    ours = {m: time_ours(m, args.runs) for m in OURS}
    peers = {} if args.no_peers else time_peers(args.peer_runs)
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
    print("\nDBO on the sphere by dimension (pop 30, 500 iterations): the d = 1 time is the")
    print("fixed per-call overhead of the loop")
    for d in (1, 30, 100):
        box = Problem(sphere, np.full(d, -100.0), np.full(d, 100.0))
        wall, cpu = time_ours("dbo", args.runs, box) * 1e3
        print(f"  d = {d:<4} wall {wall:6.1f} ms   CPU {cpu:6.1f} ms")
    if args.profile:
        print("\ncProfile of one DBO run (tottime):")
        print(profile_dbo())


if __name__ == "__main__":
    main()
