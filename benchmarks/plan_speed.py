"""Speed of layer 2 on the ``paper`` scenario, against a baseline commit, side by side in one run.

    .venv/bin/python benchmarks/plan_speed.py [--repeats 30] [--rounds 3]
        [--baseline c6a5b0c] [--end-to-end] [--profile]

Part 1: one cost evaluation of a population of 30 random decision vectors in the two-layer
corridor (median CPU ms over ``--repeats``, and microseconds per route), with its parts
(decoding, obstacle clearances, the exact band check; "band array" is the array-code profile that
the exact report and the repair read, not part of the cost). With ``--baseline REV`` (default: the
last commit before the exact checks and the staged pipeline), a git worktree of REV runs its own
``benchmarks/plan_speed.py`` in a subprocess (its timer switched to CPU time), alternating with
this one ``--rounds`` times, and the ratio of the medians is printed. Part 2
(``--end-to-end``): wall time of the whole default ``vastpath plan --out DIR`` of this tree and
of the baseline, alternating, and their ratio; the same for the outputs' seconds that the
command prints (its figures are drawn by warmed-up worker processes now, in the baseline in
the main process).
``--profile`` adds a cProfile of one two-layer plan (the top entries by own time, then the
stages and the cost by cumulative time). BLAS runs on one thread.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import contextlib
import cProfile
import io
import pstats
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from vastpath import scenario as sc
from vastpath.layer2.band import band_profile
from vastpath.layer2.constraints import Limits, obstacle_clearance_km
from vastpath.layer2.cost import RouteCost, RouteProblem, Weights
from vastpath.layer2.encoding import CorridorEncoding
from vastpath.layer2.geometry import straight_km
from vastpath.layer2.kernels import band_violation
from vastpath.pipeline import (
    plan,
    plan_corridor,
    prepare_environment,
    stage_generators,
)

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "c6a5b0c"
"""The last commit before the exact checks and the staged pipeline."""


def median_ms(fn: Callable[[], object], repeats: int) -> float:
    """Median CPU time of ``fn`` in ms (after one warm-up call)."""
    fn()
    times = []
    for _ in range(repeats):
        t = time.process_time()
        fn()
        times.append(time.process_time() - t)
    return 1e3 * float(np.median(times))


def corridor_problem() -> tuple[RouteProblem, np.ndarray]:
    """The paper scenario's two-layer problem (seed 0) and 30 random decision vectors."""
    s = sc.builtin("paper")
    env = prepare_environment(s)
    cp = plan_corridor(env, stage_generators(s, 0)[0])
    veh, settings = env.vehicle, s.planner.route
    lo, hi = cp.corridor.box(env.start)
    near = env.cylinders.near_box(lo, hi, margin_km=veh.safety_km)
    limits = Limits.of(env, near)
    weights = Weights.from_settings(settings, straight_km(env.start, env.target))
    encoding = CorridorEncoding.of(env, cp.corridor)
    problem = RouteProblem(encoding, RouteCost(env.start, env.target, limits, weights))
    return problem, np.random.default_rng(0).random((settings.population, problem.dim))


def cost_rows(repeats: int) -> list[tuple[str, float]]:
    problem, X = corridor_problem()
    routes = problem.routes(X)
    lim = problem.cost.limits
    return [
        ("total", median_ms(lambda: problem(X), repeats)),
        ("decode", median_ms(lambda: problem.routes(X), repeats)),
        ("clearance", median_ms(
            lambda: obstacle_clearance_km(routes, lim.cylinders, lim.safety_km), repeats)),
        ("band", median_ms(lambda: band_violation(routes, lim.terrain, lim.band, lim.step_km,
                                                  problem.cost.straight_km), repeats)),
        ("band array", median_ms(lambda: band_profile(routes, lim.terrain, lim.band), repeats)),
    ]  # fmt: skip


def clean_share() -> float:
    """Share of the routes' one-block stretches that the band check proves clean without
    cutting them into pieces (the random population of :func:`corridor_problem`)."""
    problem, X = corridor_problem()
    routes = problem.routes(X)
    lim = problem.cost.limits
    p0, p1 = routes[:, :-1].reshape(-1, 3), routes[:, 1:].reshape(-1, 3)
    total = len(lim.terrain.blocks_along(p0[:, :2], p1[:, :2])[0])
    cut = len(np.unique(band_profile(routes, lim.terrain, lim.band).pieces.stretch))
    return 1.0 - cut / total


@contextlib.contextmanager
def worktree(rev: str) -> Iterator[Path]:
    """A temporary detached git worktree of ``rev``."""
    path = Path(tempfile.mkdtemp(prefix="vastpath-baseline-"))
    subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(path), rev],
                   check=True)  # fmt: skip
    try:
        yield path
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(path)],
                       check=True)  # fmt: skip


def baseline_total_ms(tree: Path, repeats: int) -> float:
    """The baseline's own benchmark: its 'corridor, cylinders near it' total (ms), timed in
    CPU time as here (its script times wall clock, which a loaded machine inflates)."""
    env = os.environ | {"PYTHONPATH": str(tree / "src")}
    script = str(tree / "benchmarks" / "plan_speed.py")
    code = ("import runpy, sys, time; time.perf_counter = time.process_time; "
            f"sys.argv = [{script!r}, '--repeats', '{repeats}']; "
            f"runpy.run_path({script!r}, run_name='__main__')")  # fmt: skip
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=env, cwd=tree, check=True).stdout  # fmt: skip
    match = re.search(r"^corridor, cylinders near it\s+\d+\s+([\d.]+)", out, re.MULTILINE)
    if match is None:
        raise SystemExit(f"cannot read the baseline's output:\n{out}")
    return float(match.group(1))


def plan_wall_s(src: Path) -> tuple[float, float]:
    """Wall time of ``vastpath plan --out DIR`` (the default job) with the package in ``src``,
    and the seconds of its outputs as the command prints them (figures, report, JSON)."""
    with tempfile.TemporaryDirectory() as out:
        env = os.environ | {"PYTHONPATH": str(src)}
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "vastpath", "plan", "--out", out],
                              capture_output=True, text=True, env=env, cwd=out)  # fmt: skip
        wall = time.perf_counter() - t
    if proc.returncode not in (0, 3):
        raise SystemExit(f"vastpath plan failed ({proc.returncode}):\n{proc.stderr}")
    outputs = re.search(r"outputs[\s│]*([\d.]+)", proc.stdout)
    return wall, float(outputs.group(1)) if outputs else float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--baseline", default=BASELINE, help="git revision ('' to skip)")
    parser.add_argument("--end-to-end", action="store_true")
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()

    with contextlib.ExitStack() as stack:
        tree = stack.enter_context(worktree(args.baseline)) if args.baseline else None
        totals, base = [], []
        for _ in range(args.rounds):
            rows = cost_rows(args.repeats)
            totals.append(rows[0][1])
            if tree is not None:
                base.append(baseline_total_ms(tree, args.repeats))
        print("one cost evaluation of 30 routes, paper two-layer corridor (median CPU ms):")
        for name, ms in rows:
            print(f"  {name:10s} {ms:8.3f}")
        print(f"  stretches proven clean by the terrain's block bounds: {clean_share():.0%}")
        now = float(np.median(totals))
        print(f"  total, median of {args.rounds} rounds: {now:.3f} ms = {1e3 * now / 30:.0f} us "
              "per route")  # fmt: skip
        if base:
            old = float(np.median(base))
            print(f"  baseline {args.baseline}: {old:.3f} ms = {1e3 * old / 30:.0f} us per route;"
                  f" ratio {old / now:.2f}x fewer CPU seconds now")  # fmt: skip

        if args.end_to_end:
            new_s, old_s = [], []
            for _ in range(args.rounds):
                new_s.append(plan_wall_s(ROOT / "src"))
                if tree is not None:
                    old_s.append(plan_wall_s(tree / "src"))
            for k, what in enumerate(("wall", "outputs (as the command times them)")):
                new = float(np.median([t[k] for t in new_s]))
                line = f"vastpath plan (default job), median {what} of {args.rounds}: {new:.2f} s"
                if old_s:
                    old = float(np.median([t[k] for t in old_s]))
                    line += f"; baseline {old:.2f} s; ratio {old / new:.2f}x"
                print(line)

    if args.profile:
        s = sc.builtin("paper")
        prof = cProfile.Profile()
        prof.runcall(plan, s, "two-layer", 0)
        buf = io.StringIO()
        stats = pstats.Stats(prof, stream=buf)
        stats.sort_stats("tottime").print_stats(12)
        stats.sort_stats("cumulative").print_stats(r"pipeline|minimize|run_dbo|cost\.py", 12)
        print(buf.getvalue())


if __name__ == "__main__":
    main()
