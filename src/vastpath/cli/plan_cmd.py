"""``vastpath plan``: the main job: plan a route and write plan.json, route.geojson, figures.

Every long stage shows progress on stderr (environment, layer 1, layer 2, outputs; hidden by
``vastpath -q``). ``--json`` prints the summary as JSON on stdout instead of the table.
``--seeds 0-9`` (a range or a list) plans each seed on one environment, built once, writing
``OUT/seed-N/plan.json`` and a table of the runs; the exit status is 3 when any run is not safe.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)
from rich.table import Table

from vastpath import cli
from vastpath import scenario as sc
from vastpath.cli import app, check_output_folder, console
from vastpath.errors import InputError

if TYPE_CHECKING:
    from vastpath.env.environment import Environment
    from vastpath.pipeline import PlanResult

log = logging.getLogger("vastpath.cli.plan")

SMALL_SCENE_KM = 50.0
"""Scenes of a smaller radius show lengths in metres."""

MAX_SEEDS = 1000
"""Most runs one ``--seeds`` may ask for."""


def parse_seeds(text: str) -> list[int]:
    """``--seeds``: ``"0-9"``, ``"1,4,7"`` or a mix (``"0-3,10"``) -> distinct seeds in order."""
    seeds: list[int] = []
    for part in text.split(","):
        lo_text, dash, hi_text = part.strip().partition("-")
        try:
            lo = int(lo_text)
            hi = int(hi_text) if dash else lo
        except ValueError:
            raise InputError(
                "--seeds", f"{text!r} is not a range or list of seeds (e.g. 0-9 or 1,4,7)"
            ) from None
        if lo < 0 or hi < lo:
            raise InputError("--seeds", f"{part.strip()!r} is not a range of non-negative seeds")
        if len(seeds) + hi - lo + 1 > MAX_SEEDS:
            raise InputError("--seeds", f"more than {MAX_SEEDS} seeds")
        for seed in range(lo, hi + 1):
            if seed in seeds:
                raise InputError("--seeds", f"seed {seed} is given twice")
            seeds.append(seed)
    return seeds


def resolve_scenario(name: str) -> sc.Scenario:
    """A built-in scenario or a TOML file; neither is an error listing the built-in names."""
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
) -> None:
    """Plan a 3D route (layer 1 + layer 2) and write plan.json, route.geojson, map.json,
    Figs. 13b, 14, 15 (2D and 3D route) and 16 (convergence) and report.html."""
    from vastpath.missions.mission import parse_latlon
    from vastpath.pipeline import METHODS

    if method not in METHODS:
        raise InputError("--method", f"unknown planner {method!r} (known: {', '.join(METHODS)})")
    if seed is not None and seeds is not None:
        raise InputError("--seeds", "give --seed or --seeds, not both")
    seed_list = parse_seeds(seeds) if seeds is not None else None
    check_output_folder(out)
    s = resolve_scenario(scenario)
    geo_origin = parse_latlon(origin, "--origin") if origin else None
    if seed_list is None:
        _plan_one(s, method, seed, out, geo_origin, True if figures is None else figures, as_json)
    else:
        _plan_seeds(s, method, seed_list, out, geo_origin, bool(figures), as_json)


# --------------------------------------------------------------------------- stages


@contextmanager
def _progress() -> Iterator[Progress]:
    """Stage bars on stderr, removed when done; none with ``vastpath -q``."""
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[info]}"), TimeElapsedColumn())  # fmt: skip
    with Progress(*columns, console=console, transient=True, disable=cli.verbosity < 0) as bar:
        yield bar


def _environment(s: sc.Scenario, bar: Progress) -> tuple[Environment, float]:
    """The environment of ``s``, built once, and the seconds it took."""
    from vastpath.pipeline import prepare_environment

    task = bar.add_task("environment", total=1, info="terrain, weather, obstacles")
    t0 = time.perf_counter()
    env = prepare_environment(s)
    seconds = time.perf_counter() - t0
    bar.update(task, completed=1, info=f"{len(env.cylinders.radius_km)} obstacle cylinders")
    sizes = " x ".join(str(n) for n in env.dataset.sizes.values())
    log.info("environment: %s cells, %d cylinders, %.2f s", sizes, len(env.cylinders.radius_km),
             seconds)  # fmt: skip
    return env, seconds


def _run(
    s: sc.Scenario,
    method: str,
    seed: int | None,
    env: Environment,
    t_env: float,
    bar: Progress,
    label: str = "",
) -> PlanResult:
    """Layer 1 and layer 2 on the built ``env``, each with its bar; the timings count the
    environment once built (``t_env``). Raises PlanInfeasible as :func:`vastpath.pipeline.plan`."""
    from vastpath.pipeline import plan

    layer1: list[TaskID] = []
    if method == "two-layer":
        layer1.append(bar.add_task(f"{label}layer 1", total=1, info="heading corridor"))
    layer2 = bar.add_task(f"{label}layer 2", total=s.planner.path.iterations, info="starting")

    def progress(nit: int, total: int, best: float) -> None:
        while layer1:  # layer 2 reports: layer 1 is done
            bar.update(layer1.pop(), completed=1, info="done")
        bar.update(layer2, completed=nit, total=total, info=f"best F {best:.4g}")

    t0 = time.perf_counter()
    try:
        result = plan(s, method, rng=seed, progress=progress, environment=env)
    finally:
        for task in (*layer1, layer2):
            if label:  # many runs: keep only the current run's bars
                bar.remove_task(task)
    log.info("%s%s: %s in %.2f s (layer 1 %.2f s, layer 2 %.2f s)", label, method, result.status,
             time.perf_counter() - t0, result.timings_s.get("layer1", 0.0),
             result.timings_s["layer2"])  # fmt: skip
    timings = result.timings_s | {"environment": t_env, "total": result.timings_s["total"] + t_env}
    return dataclasses.replace(result, timings_s=timings)


def _outputs(
    result: PlanResult,
    out: Path,
    geo_origin: tuple[float, float] | None,
    figures: bool,
    bar: Progress,
    note: bool = True,
) -> tuple[dict[str, Any], list[Path]]:
    """Write plan.json, route.geojson, map.json and, with ``figures``, the figures and
    report.html, with a bar; returns the plan.json data and the files written. ``note``: say
    why route.geojson is skipped."""
    from vastpath.atomic import write_json
    from vastpath.missions import export_plan

    data = result.to_json_dict()
    geo = "lat" in data["waypoints"][0] or geo_origin is not None
    steps = 1 + geo + (result.prob_map is not None) + (5 if figures else 0)
    task = bar.add_task("outputs", total=steps, info="plan.json")

    def step(path: Path) -> Path:
        bar.advance(task)
        bar.update(task, info=path.name)
        log.debug("wrote %s", path)
        return path

    written = [step(write_json(out / "plan.json", data))]
    if geo:
        written.append(step(export_plan(data, "geojson", out / "route.geojson", origin=geo_origin)))
    elif note and cli.verbosity >= 0:
        console.print("route.geojson skipped: the scenario is not geo-referenced (pass --origin)")
    if result.prob_map is not None:
        written.append(step(write_json(out / "map.json", result.prob_map.to_json_dict())))
    if figures:
        written += [step(p) for p in _figures(result, out)]
        written.append(step(_report(result, data, out)))
    bar.remove_task(task)
    return data, written


def _infeasible(s: sc.Scenario, method: str, seed: int | None, reason: str, out: Path) -> Path:
    """Write the plan.json of a run without a route."""
    from vastpath.atomic import write_json
    from vastpath.pipeline import infeasible_json

    run_seed = s.planner.seed if seed is None else seed
    return write_json(out / "plan.json", infeasible_json(s, method, run_seed, reason))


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

    with _progress() as bar:
        env, t_env = _environment(s, bar)
        try:
            result = _run(s, method, seed, env, t_env, bar)
        except PlanInfeasible as err:
            path = _infeasible(s, method, seed, err.reason, out)
            write_manifest(out, command="plan", scenario=s, seed=seed, files=[path])
            if as_json:
                typer.echo(_json({"status": "infeasible", "status_reason": err.reason}))
            _exit_unsafe("infeasible", err.reason)
        t0 = time.perf_counter()
        _, written = _outputs(result, out, geo_origin, figures, bar)
        # the manifest names this run's files; an older run's other outputs are removed
        written.append(write_manifest(out, command="plan", scenario=s, seed=result.seed,
                                      files=written))  # fmt: skip
        t_out = time.perf_counter() - t0
    if as_json:
        typer.echo(_json(summary_dict(s.name, result, t_out, written)))
    elif cli.verbosity >= 0:
        _summary(s.name, result, t_out, written)
    if result.status != "safe":
        _exit_unsafe(result.status, result.status_reason)


def _json(data: dict[str, Any]) -> str:
    from vastpath.atomic import json_text

    return json_text(data).rstrip("\n")


def _exit_unsafe(status: str, reason: str) -> None:
    """One line on stderr, exit status 3: the plan is not ``safe``."""
    console.print(f"[bold red]{status}:[/] {escape(reason)}", highlight=False, soft_wrap=True)
    raise typer.Exit(3)


def _figures(result: PlanResult, out: Path) -> list[Path]:
    from vastpath.viz.route import (
        plot_convergence,
        plot_route_2d,
        plot_route_3d,
        plot_route_on_map,
    )

    routes = {result.method: result.route}
    ds, cyl = result.environment, result.cylinders
    paths = []
    if result.prob_map is not None:
        paths.append(plot_route_on_map(result.prob_map, result.heading.sequence, result.route,
                                       out / "fig13b_route_map.png"))  # fmt: skip
    paths.append(plot_route_2d(ds, routes, cyl, out / "fig14a_route_2d.png",
                               title=f"{result.method}: route over the terrain"))  # fmt: skip
    paths.append(plot_route_3d(ds, routes, cyl, out / "fig14b_route_3d.png",
                               title=f"{result.method}: route in 3D"))  # fmt: skip
    opt = result.optimisation
    x = range(1, len(opt.history) + 1)
    paths.append(plot_convergence({result.method: (x, opt.history)}, out / "fig16_convergence.png"))
    return paths


def _report(result: PlanResult, data: dict, out: Path) -> Path:
    from vastpath.viz.report import write_report

    return write_report(
        out / "report.html",
        env=result.environment,
        prob_map=result.prob_map,
        corridor=result.corridor,
        cylinders=result.cylinders,
        plan=data,
        histories={result.method: data["history"]["best_cost"]},
    )


def _length(km: float | None, small: bool) -> str:
    """A length for the table: metres on a small scene, else km."""
    if km is None:
        return "none below"
    return f"{km * 1000:.0f}" if small else f"{km:.2f}" if km < 10 else f"{km:.1f}"


def summary_dict(
    name: str, result: PlanResult, t_out: float, written: list[Path]
) -> dict[str, Any]:
    """The run's summary as JSON-ready data (what ``--json`` prints)."""
    from vastpath.layer2.constraints import count_kinds

    return {
        "scenario": name,
        "method": result.method,
        "optimiser": result.optimiser,
        "seed": result.seed,
        "status": result.status,
        "status_reason": result.status_reason,
        "metrics": result.metrics,
        "cost": result.terms["F"],
        "optimiser_best_cost": result.optimisation.f,
        "nodes_searched": len(result.searched),
        "nodes_returned": len(result.route),
        "iterations": result.optimisation.nit,
        "evaluations": result.optimisation.nfev,
        "violations": count_kinds(result.violations),
        "violation_list": [v.to_json_dict() for v in result.violations],
        "timings_s": result.timings_s | {"outputs": t_out},
        "written": [str(p) for p in written],
    }


def _summary(name: str, result: PlanResult, t_out: float, written: list[Path]) -> None:
    from vastpath.layer2.constraints import count_kinds

    stdout = Console()
    m = result.metrics
    small = result.env.radius_km < SMALL_SCENE_KM
    unit = "m" if small else "km"
    title = f"{name}: {result.method} ({result.optimiser}, seed {result.seed})"
    table = Table(title=escape(title))
    table.add_column("metric")
    table.add_column("value", justify="right")
    style = "green" if result.status == "safe" else "bold red"
    rows = [
        ("status", f"[{style}]{result.status}[/]: {escape(result.status_reason)}"),
        (f"L ({unit})", _length(m["L_km"], small)),
        ("H (m)", f"{m['H_m']:.0f}"),
        ("T (rad)", f"{m['T']:.3f}"),
        (f"Df ({unit})", _length(m["Df_km"], small)),
        ("cost F of the returned route", f"{result.terms['F']:.4g}"),
        ("optimiser best F (before repair)", f"{result.optimisation.f:.4g}"),
        ("nodes (searched -> returned)", f"{len(result.searched)} -> {len(result.route)}"),
        ("iterations / evaluations", f"{result.optimisation.nit} / {result.optimisation.nfev}"),
    ]  # fmt: skip
    counts = count_kinds(result.violations)
    rows.append(("violations", ", ".join(f"{k} {n}" for k, n in counts.items())))
    timings = result.timings_s | {"outputs": t_out}
    rows.append(("timings (s)", ", ".join(f"{k} {v:.2f}" for k, v in timings.items())))
    for row in rows:
        table.add_row(*row)
    stdout.print(table)
    for v in result.violations:
        stdout.print(f"  [red]{escape(str(v))}[/]")
    stdout.print(escape(f"wrote {', '.join(p.name for p in written)} to {written[0].parent}"))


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
    with _progress() as bar:
        env, t_env = _environment(s, bar)
        overall = bar.add_task("seeds", total=len(seeds), info="")
        for k, seed in enumerate(seeds):
            folder = out / f"seed-{seed}"
            bar.update(overall, info=f"seed {seed}")
            try:
                result = _run(s, method, seed, env, t_env if k == 0 else 0.0, bar, f"seed {seed}: ")
            except PlanInfeasible as err:
                path = _infeasible(s, method, seed, err.reason, folder)
                runs.append({"seed": seed, "status": "infeasible", "status_reason": err.reason,
                             "L_km": None, "T": None, "cost": None, "violations": {},
                             "plan": str(path)})  # fmt: skip
            else:
                from vastpath.layer2.constraints import count_kinds

                _, written = _outputs(result, folder, geo_origin, figures, bar, note=k == 0)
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
        typer.echo(_json(summary))
    elif cli.verbosity >= 0:
        _seeds_table(s.name, method, runs, env.radius_km < SMALL_SCENE_KM, path)
    if not_safe:
        shown = ", ".join(str(n) for n in not_safe)
        _exit_unsafe("unsafe", f"{len(not_safe)} of {len(runs)} runs not safe (seeds {shown})")


def _seeds_table(
    name: str, method: str, runs: list[dict[str, Any]], small: bool, path: Path
) -> None:
    """The runs of ``--seeds`` as a table on stdout."""
    stdout = Console()
    unit = "m" if small else "km"
    table = Table(title=escape(f"{name}: {method}, {len(runs)} seeds"))
    for column in ("seed", "status", f"L ({unit})", "T (rad)", "violations"):
        table.add_column(column, justify="left" if column == "status" else "right")
    for r in runs:
        style = "green" if r["status"] == "safe" else "bold red"
        counts = ", ".join(f"{k} {n}" for k, n in r["violations"].items() if n) or "none"
        t = "-" if r["T"] is None else f"{r['T']:.3f}"
        length = "-" if r["L_km"] is None else _length(r["L_km"], small)
        table.add_row(str(r["seed"]), f"[{style}]{r['status']}[/]", length, t, escape(counts))
    stdout.print(table)
    safe = sum(r["status"] == "safe" for r in runs)
    stdout.print(escape(f"{safe} of {len(runs)} safe; wrote seed-N/plan.json and {path.name} "
                        f"to {path.parent}"))  # fmt: skip
