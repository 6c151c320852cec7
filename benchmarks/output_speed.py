"""Speed of the outputs of ``vastpath plan`` (figures, report.html, JSON), old and new side by side.

    .venv/bin/python benchmarks/output_speed.py [--baseline COMMIT] [--repeats 5] [--keep DIR]
        [--profile]

Plans the ``paper`` scenario once with the working tree and pickles what the outputs need.
Then, alternately for the baseline commit (its ``src/`` extracted with ``git archive``) and the
working tree, each in a fresh process as in ``vastpath plan``:

* **outputs**: plan.json, map.json, Figs. 13b, 14a, 14b, 16 and report.html, timed from before
  the first viz import (so matplotlib's and plotly's imports count); the environment is built
  first in the same process, as the CLI does, so whatever that step imports is not counted;
* **environment**: ``build_dataset`` of the scenario in a fresh process, imports included
  (where xarray imported dask, dask.array and pint before);
* **worker**: the figure worker as ``vastpath plan`` runs it (forked once the plan's modules
  are imported and the heap frozen): the CPU of its warm-up (matplotlib's import) and of the
  four figures drawn there, by the worker's own ``getrusage``;
* **imports**: which of matplotlib, plotly, dask, dask.array, pint the outputs and
  ``vastpath plan --no-figures`` import.

Prints medians over ``--repeats``, the ratios old / new, the report sizes and the commit.
``--keep DIR`` keeps both variants' outputs (``DIR/old``, ``DIR/new``) to compare the PNGs;
``--profile`` adds a cProfile (top entries by own and cumulative time) of one more run of each.
"""

from __future__ import annotations

import argparse
import cProfile
import inspect
import io
import json
import os
import pickle
import pstats
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_BASELINE = "c6a5b0c"
"""The commit before the output speed-ups (the viz modules, env/build.py)."""

PROFILE_VAR, PROFILE_TOP = "OUTPUT_SPEED_PROFILE", 25
WATCHED = ("matplotlib", "plotly", "dask", "dask.array", "pint")
"""Modules whose import the benchmark reports."""

FIGURES = ("fig13b_route_map.png", "fig14a_route_2d.png", "fig14b_route_3d.png",
           "fig16_convergence.png")  # fmt: skip


def pieces(path: Path) -> None:
    """Plan the paper scenario and pickle the pieces the outputs need to ``path``."""
    from vastpath import scenario as sc
    from vastpath.pipeline import plan

    r = plan(sc.builtin("paper"), "two-layer", rng=0)
    data = {
        "method": r.method, "route": r.route, "sequence": r.heading.sequence,
        "env": r.dataset, "prob_map": r.prob_map, "corridor": r.corridor,
        "cylinders": r.cylinders, "history": r.optimisation.history,
        "plan": r.to_json_dict(), "map": r.prob_map.to_json_dict(),
    }  # fmt: skip
    path.write_bytes(pickle.dumps(data))


def build_paper_grids() -> None:
    """Build the paper scenario's grids in this tree (``build_dataset``; the baseline's
    ``build_environment``, its name before)."""
    from vastpath import scenario as sc
    from vastpath.env import build

    (getattr(build, "build_dataset", None) or build.build_environment)(sc.builtin("paper"))


def child_outputs(pickled: Path, out: Path) -> dict[str, object]:
    """In a fresh process: build the environment (as the CLI does before), then time the
    outputs; the viz API is the same in both trees."""
    build_paper_grids()
    d = pickle.loads(pickled.read_bytes())
    out.mkdir(parents=True, exist_ok=True)
    before = {m for m in WATCHED if m in sys.modules}
    profile = cProfile.Profile() if os.environ.get(PROFILE_VAR) else None
    if profile:
        profile.enable()
    t0, c0 = time.perf_counter(), time.process_time()
    (out / "plan.json").write_text(json.dumps(d["plan"], indent=1) + "\n")
    (out / "map.json").write_text(json.dumps(d["map"], indent=1) + "\n")
    from vastpath.viz.report import write_report

    # the Dataset's keyword: ``ds`` now, ``env`` in older trees
    grids = "ds" if "ds" in inspect.signature(write_report).parameters else "env"
    from vastpath.viz.route import (
        plot_convergence,
        plot_route_2d,
        plot_route_3d,
        plot_route_on_map,
    )

    t_import = time.perf_counter() - t0
    routes = {d["method"]: d["route"]}
    steps = {
        "fig13b": lambda: plot_route_on_map(d["prob_map"], d["sequence"], d["route"],
                                            out / FIGURES[0]),
        "fig14a": lambda: plot_route_2d(d["env"], routes, d["cylinders"], out / FIGURES[1],
                                        title=f"{d['method']}: route over the terrain"),
        "fig14b": lambda: plot_route_3d(d["env"], routes, d["cylinders"], out / FIGURES[2],
                                        title=f"{d['method']}: route in 3D"),
        "fig16": lambda: plot_convergence(
            {d["method"]: (range(1, len(d["history"]) + 1), d["history"])}, out / FIGURES[3]),
        "report": lambda: write_report(out / "report.html", **{grids: d["env"]},
                                       prob_map=d["prob_map"], corridor=d["corridor"],
                                       cylinders=d["cylinders"], plan=d["plan"],
                                       histories={d["method"]: d["plan"]["history"]["best_cost"]}),
    }  # fmt: skip
    times: dict[str, float] = {"viz imports": t_import}
    cpu: dict[str, float] = {"viz imports": time.process_time() - c0}
    for name, step in steps.items():
        t, c = time.perf_counter(), time.process_time()
        step()
        times[name] = time.perf_counter() - t
        cpu[name] = time.process_time() - c
    times["outputs"] = time.perf_counter() - t0
    cpu["outputs"] = time.process_time() - c0
    text = ""
    if profile:
        profile.disable()
        stream = io.StringIO()
        stats = pstats.Stats(profile, stream=stream).strip_dirs()
        stats.sort_stats("tottime").print_stats(PROFILE_TOP)
        stats.sort_stats("cumulative").print_stats(PROFILE_TOP)
        text = stream.getvalue()
    return {
        "times": times,
        "cpu": cpu,
        "profile": text,
        "report_bytes": (out / "report.html").stat().st_size,
        "imported during outputs": sorted({m for m in WATCHED if m in sys.modules} - before),
    }


def rusage_cpu() -> float:
    """CPU seconds of this process so far (a job for a figure worker)."""
    import resource

    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def child_worker(pickled: Path, out: Path) -> dict[str, object]:
    """In a fresh process that imported what ``vastpath plan`` imports before it forks its
    figure worker: the worker's warm-up CPU, then the four figures' CPU and wall time there."""
    import gc

    import vastpath.cli
    import vastpath.pipeline  # noqa: F401
    from vastpath.viz.route import (
        plot_convergence,
        plot_route_2d,
        plot_route_3d,
        plot_route_on_map,
    )
    from vastpath.viz.workers import FigureWorkers

    d = pickle.loads(pickled.read_bytes())
    out.mkdir(parents=True, exist_ok=True)
    routes, ds, m = {d["method"]: d["route"]}, d["env"][["elevation"]], d["method"]
    history = (range(1, len(d["history"]) + 1), d["history"])
    jobs = [
        (plot_route_on_map, (d["prob_map"], d["sequence"], d["route"], out / FIGURES[0])),
        (plot_route_2d, (ds, routes, d["cylinders"], out / FIGURES[1],
                         f"{m}: route over the terrain")),
        (plot_route_3d, (ds, routes, d["cylinders"], out / FIGURES[2], f"{m}: route in 3D")),
        (plot_convergence, ({m: history}, out / FIGURES[3])),
    ]  # fmt: skip
    gc.freeze()  # as `vastpath plan` does before the fork
    with FigureWorkers() as workers:
        (warm,) = workers.start([(rusage_cpu, ())])()  # runs once the warm-up is done
        t0 = time.perf_counter()
        workers.start(jobs)()
        wall = time.perf_counter() - t0
        (done,) = workers.start([(rusage_cpu, ())])()
    return {"times": {"worker figures": wall},
            "cpu": {"worker warm-up": warm, "worker figures": done - warm}}  # fmt: skip


def child_environment() -> dict[str, object]:
    """In a fresh process: import and build the paper environment."""
    t0, c0 = time.perf_counter(), time.process_time()
    build_paper_grids()
    return {"times": {"environment": time.perf_counter() - t0},
            "cpu": {"environment": time.process_time() - c0},
            "imported": [m for m in WATCHED if m in sys.modules]}  # fmt: skip


def run_child(src: Path, *args: str, profile: bool = False) -> dict:
    """Run this file as a child with ``src`` first on the path; returns its JSON answer."""
    env = dict(os.environ, PYTHONPATH=str(src), OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    env.pop(PROFILE_VAR, None)
    if profile:
        env[PROFILE_VAR] = "1"
    proc = subprocess.run([sys.executable, __file__, "--child", *args], env=env,
                          capture_output=True, text=True, check=True)  # fmt: skip
    return json.loads(proc.stdout.strip().splitlines()[-1])


def no_figures_imports(src: Path, out: Path) -> list[str]:
    """Which of :data:`WATCHED` ``vastpath plan --no-figures`` imports."""
    code = (
        "import sys, runpy; sys.argv = ['vastpath', 'plan', '--no-figures', '--out', "
        f"{str(out)!r}]\ntry:\n    runpy.run_module('vastpath', run_name='__main__')\n"
        "except SystemExit:\n    pass\n"
        f"print([m for m in {WATCHED!r} if m in sys.modules])"
    )
    env = dict(os.environ, PYTHONPATH=str(src))
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True)  # fmt: skip
    return json.loads(proc.stdout.strip().splitlines()[-1].replace("'", '"'))


def extract(commit: str, into: Path) -> Path:
    """``src/`` of ``commit`` under ``into``."""
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "src"],
                             capture_output=True, check=True).stdout  # fmt: skip
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into / "src"


def median(values: list[float]) -> float:
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--baseline", default=DEFAULT_BASELINE)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--keep", type=Path, default=None)
    parser.add_argument("--profile", action="store_true", help="cProfile one more run of each")
    parser.add_argument("--child", nargs="*", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        if args.child[0] == "outputs":
            answer = child_outputs(Path(args.child[1]), Path(args.child[2]))
        elif args.child[0] == "worker":
            answer = child_worker(Path(args.child[1]), Path(args.child[2]))
        else:
            answer = child_environment()
        print(json.dumps(answer))
        return

    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", args.baseline],
                            capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                          capture_output=True, text=True, check=True).stdout.strip()  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        keep = args.keep or tmp / "outputs"
        trees = {"old": extract(commit, tmp / "old"), "new": ROOT / "src"}
        pickled = tmp / "pieces.pkl"
        pieces(pickled)
        runs: dict[str, list[dict]] = {"old": [], "new": []}
        envs: dict[str, list[dict]] = {"old": [], "new": []}
        workers: dict[str, list[dict]] = {"old": [], "new": []}
        for _ in range(args.repeats):
            for name, src in trees.items():  # alternate, so that load drifts hit both
                runs[name].append(run_child(src, "outputs", str(pickled), str(keep / name)))
                envs[name].append(run_child(src, "environment"))
                workers[name].append(run_child(src, "worker", str(pickled),
                                               str(tmp / f"worker-{name}")))  # fmt: skip
        imports = {name: no_figures_imports(src, tmp / f"nofig-{name}")
                   for name, src in trees.items()}  # fmt: skip
        profiles = {}
        if args.profile:
            for name, src in trees.items():
                answer = run_child(src, "outputs", str(pickled), str(tmp / f"prof-{name}"),
                                   profile=True)  # fmt: skip
                profiles[name] = answer["profile"]

    print(f"outputs of `vastpath plan` (paper, seed 0), medians of {args.repeats} fresh "
          f"processes; old = {commit}, new = working tree at {head}")  # fmt: skip
    print(f"{'step':<16}{'old s':>8}{'new s':>8}{'ratio':>7}   {'old cpu':>8}{'new cpu':>8}"
          f"{'ratio':>7}")  # fmt: skip
    table = [(step, runs) for step in runs["old"][0]["cpu"]] + [("environment", envs)]
    table += [(step, workers) for step in workers["old"][0]["cpu"]]
    for step, rows in table:
        cells = ""
        for key in ("times", "cpu"):  # wall (when measured), then CPU
            if step in rows["old"][0][key]:
                old, new = (median([r[key][step] for r in rows[k]]) for k in ("old", "new"))
                cells += f"{old:8.3f}{new:8.3f}{old / new:7.2f}   "
            else:
                cells += " " * 26
        print(f"{step:<16}{cells.rstrip()}")
    print(
        "(wall and CPU seconds; environment: a fresh process importing and building it; "
        f"imported there: old {', '.join(envs['old'][0]['imported']) or 'none'}; "
        f"new {', '.join(envs['new'][0]['imported']) or 'none'} of {', '.join(WATCHED)})"
    )
    for name in ("old", "new"):
        r = runs[name][0]
        print(
            f"{name}: report.html {r['report_bytes'] / 1e6:.2f} MB; imported by the outputs: "
            f"{', '.join(r['imported during outputs']) or 'nothing new'}; "
            f"`plan --no-figures` imports: {', '.join(imports[name]) or 'none of them'}"
        )
    if args.keep:
        print(f"outputs kept in {keep}/old and {keep}/new")
    for name, text in profiles.items():
        print(f"\n==== cProfile of the outputs, {name} ====\n{text}")


if __name__ == "__main__":
    main()
