"""``vastpath plan``: the main job: plan a route and write plan.json, route.geojson, figures.

Every long stage shows progress on stderr (environment, layer 1, layer 2, outputs; hidden by
``vastpath -q``). ``--json`` prints the summary as JSON on stdout instead of the table.
``--seeds 0-9`` (a range or a list) plans each seed on one environment, built once, writing
``OUT/seed-N/plan.json`` and a table of the runs; the exit status is 3 when any run is not safe.
"""

from __future__ import annotations

import contextlib
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from vastpath.cli import imported, root
from vastpath.cli.flags import in_flags
from vastpath.cli.options import parse_latlon, parse_seeds
from vastpath.cli.plan_stages import (
    environment_stage,
    run_stage,
    stage_bars,
    write_infeasible,
    write_outputs,
)
from vastpath.cli.plan_summary import (
    SMALL_SCENE_KM,
    exit_unsafe,
    json_line,
    print_seeds_table,
    print_summary,
    summary_dict,
)
from vastpath.cli.root import app, check_output_folder
from vastpath.errors import InputError

if TYPE_CHECKING:
    from vastpath import scenario as sc
    from vastpath.viz.workers import FigureWorkers


def resolve_scenario(name: str) -> sc.Scenario:
    """A built-in scenario or a TOML file; neither is an error listing the built-in names."""
    from vastpath import scenario as sc

    if name not in sc.builtin_names() and not Path(name).exists():
        raise InputError(
            "scenario",
            f"{name!r} is neither a built-in scenario ({', '.join(sc.builtin_names())}) nor a file",
        )
    return sc.resolve(name)


@app.command("plan")
def plan_command(
    scenario: Annotated[str, typer.Argument(help="Built-in name or TOML path.")] = "paper",
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")] = Path("out"),
    method: Annotated[
        str, typer.Option(help="two-layer | direct-amdbo | direct-dbo.")
    ] = "two-layer",
    seed: Annotated[
        int | None,
        typer.Option(min=0, help="Seed of the run (default: the scenario's planner.seed)."),
    ] = None,
    seeds: Annotated[
        str | None,
        typer.Option(help="Plan each of these seeds (0-9, 1,4,7) on one environment: OUT/seed-N/."),
    ] = None,
    origin: Annotated[
        str | None,
        typer.Option(help="LAT,LON of the target, to geo-reference route.geojson of a local plan."),
    ] = None,
    figures: Annotated[
        bool | None,
        typer.Option(
            help="Draw the PNG figures and the interactive report.html (default: on for one "
            "seed, off with --seeds)."
        ),
    ] = None,
    as_json: Annotated[
        bool, typer.Option("--json", help="Print the summary as JSON on stdout.")
    ] = False,
    refine: Annotated[
        bool,
        typer.Option(help="Pull the route taut after the search (off: the paper's method)."),
    ] = True,
    iterations: Annotated[
        int | None,
        typer.Option(
            min=1,
            max=1_000_000,
            metavar="N",
            help="Layer-2 iterations, for a quick look (default: the scenario's "
            "planner.route.iterations).",
        ),
    ] = None,
) -> None:
    """Plan a 3D route (layer 1 + layer 2) and write plan.json, route.geojson, map.json,
    Figs. 13b (corridor), 14a / 14b (2D and 3D route) and 16 (convergence) and report.html."""
    from vastpath.cli.scenario_checks import dem_warnings
    from vastpath.pipeline import METHODS

    if method not in METHODS:
        raise InputError("--method", f"unknown planner {method!r} (known: {', '.join(METHODS)})")
    if seed is not None and seeds is not None:
        raise InputError("--seeds", "give --seed or --seeds, not both")
    seed_list = parse_seeds(seeds) if seeds is not None else None
    check_output_folder(out)
    s = resolve_scenario(scenario)
    for text in dem_warnings(s):
        root.warn(text)
    if not refine or iterations is not None:
        s = s.model_copy(deep=True)
        if not refine:
            s.planner.route.refine = False
        if iterations is not None:
            s.planner.route.iterations = iterations
    geo_origin = parse_latlon(origin, "--origin") if origin else None
    with in_flags("plan"):
        if seed_list is None:
            _plan_one(s, method, seed, out, geo_origin, figures is not False, as_json)
        else:
            _plan_seeds(s, method, seed_list, out, geo_origin, bool(figures), as_json)


def figure_workers(figures: bool) -> contextlib.AbstractContextManager[FigureWorkers | None]:
    """Figure workers, started now (before the bars' thread) so that they warm up while the
    plan runs; none without figures."""
    from vastpath.viz.workers import FigureWorkers

    imported()  # the imported heap: no collection in this process or the workers walks it
    return FigureWorkers() if figures else contextlib.nullcontext()


def release_freed_memory() -> None:
    """Give the memory that the plan has freed back to the system (glibc's ``malloc_trim``)
    before the outputs allocate theirs, so that the command's peak is the plan's (the pool's
    threads allocate in malloc arenas of their own). A no-op without glibc."""
    import ctypes

    trim = getattr(ctypes.CDLL(None), "malloc_trim", None) if sys.platform == "linux" else None
    if trim is not None:
        trim(0)


# --------------------------------------------------------------------------- one seed


def _plan_one(
    s: sc.Scenario,
    method: str,
    seed: int | None,
    out: Path,
    geo_origin: tuple[float, float] | None,
    figures: bool,
    as_json: bool,
) -> None:
    """One run: the files, the summary (table or JSON), exit 3 unless safe."""
    from vastpath.errors import PlanInfeasible
    from vastpath.manifest import write_manifest

    with figure_workers(figures) as workers, stage_bars() as bar:
        env, t_env = environment_stage(s, bar)
        try:
            result = run_stage(s, method, seed, env, t_env, bar)
        except PlanInfeasible as err:
            path = write_infeasible(s, method, seed, err.reason, out)
            write_manifest(out, command="plan", scenario=s, seed=seed, files=[path])
            if as_json:
                typer.echo(json_line({"status": "infeasible", "status_reason": err.reason}))
            exit_unsafe("infeasible", err.reason)
        t0 = time.perf_counter()
        release_freed_memory()
        written = write_outputs(result, out, geo_origin, workers, bar)
        # the manifest names this run's files; an older run's other outputs are removed
        written.append(write_manifest(out, command="plan", scenario=s, seed=result.seed,
                                      files=written))  # fmt: skip
        t_out = time.perf_counter() - t0
    if as_json:
        typer.echo(json_line(summary_dict(s.name, result, t_out, written)))
    elif root.verbosity >= 0:
        print_summary(s.name, result, t_out, written)
    if result.status != "safe":
        exit_unsafe(result.status, result.status_reason)


# --------------------------------------------------------------------------- many seeds


def _plan_seeds(
    s: sc.Scenario,
    method: str,
    seeds: list[int],
    out: Path,
    geo_origin: tuple[float, float] | None,
    figures: bool,
    as_json: bool,
) -> None:
    """Plan every seed on one environment; OUT/seed-N/ per run, OUT/seeds.json and a table of
    the runs (status, L, T, violations); exit 3 when any run is not safe."""
    from vastpath.atomic import write_json
    from vastpath.errors import PlanInfeasible

    runs: list[dict[str, Any]] = []
    with figure_workers(figures) as workers, stage_bars() as bar:
        env, t_env = environment_stage(s, bar)
        overall = bar.add_task("seeds", total=len(seeds), info="")
        for k, seed in enumerate(seeds):
            folder = out / f"seed-{seed}"
            bar.update(overall, info=f"seed {seed}")
            try:
                result = run_stage(
                    s, method, seed, env, t_env if k == 0 else 0.0, bar, f"seed {seed}: "
                )
            except PlanInfeasible as err:
                path = write_infeasible(s, method, seed, err.reason, folder)
                runs.append({"seed": seed, "status": "infeasible", "status_reason": err.reason,
                             "L_km": None, "T": None, "cost": None, "violations": {},
                             "plan": str(path)})  # fmt: skip
            else:
                from vastpath.layer2.constraints import count_kinds

                written = write_outputs(result, folder, geo_origin, workers, bar, note=k == 0)
                runs.append({"seed": seed, "status": result.status,
                             "status_reason": result.status_reason, "L_km": result.metrics["L_km"],
                             "T": result.metrics["T"], "cost": result.terms["F"],
                             "violations": count_kinds(result.violations),
                             "plan": str(written[0])})  # fmt: skip
            bar.advance(overall)
    not_safe = [r["seed"] for r in runs if r["status"] != "safe"]
    summary = {"scenario": s.name, "method": method, "seeds": seeds,
               "safe": len(runs) - len(not_safe), "environment_s": t_env,
               "runs": runs}  # fmt: skip
    path = write_json(out / "seeds.json", summary)
    if as_json:
        typer.echo(json_line(summary))
    elif root.verbosity >= 0:
        print_seeds_table(s.name, method, runs, env.radius_km < SMALL_SCENE_KM, path)
    if not_safe:
        shown = ", ".join(str(n) for n in not_safe)
        exit_unsafe("unsafe", f"{len(not_safe)} of {len(runs)} runs not safe (seeds {shown})")
