"""``vastpath plan``: the main job: plan a route and write plan.json, route.geojson, figures."""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from vastpath import scenario as sc
from vastpath.cli import app, check_output_folder, console
from vastpath.errors import InputError

if TYPE_CHECKING:
    from vastpath.pipeline import PlanResult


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
    origin: Annotated[
        str | None,
        typer.Option(help="LAT,LON of the target, to geo-reference route.geojson of a local plan."),
    ] = None,
    figures: Annotated[
        bool, typer.Option(help="Draw the PNG figures and the interactive report.html.")
    ] = True,
) -> None:
    """Plan a 3D route (layer 1 + layer 2) and write plan.json, route.geojson, map.json,
    Figs. 13b, 14, 15 (2D and 3D route) and 16 (convergence) and report.html."""
    from vastpath.atomic import write_json
    from vastpath.errors import PlanInfeasible
    from vastpath.missions import export_plan
    from vastpath.missions.mission import parse_latlon
    from vastpath.pipeline import METHODS, infeasible_json, plan

    if method not in METHODS:
        raise InputError("--method", f"unknown planner {method!r} (known: {', '.join(METHODS)})")
    check_output_folder(out)
    s = sc.resolve(scenario)
    geo_origin = parse_latlon(origin, "--origin") if origin else None
    columns = (TextColumn("layer 2 ({task.fields[best]})"), BarColumn(), MofNCompleteColumn(),
               TimeElapsedColumn())  # fmt: skip
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task("layer 2", total=s.planner.path.iterations, best="starting")

        def progress(nit: int, total: int, best: float) -> None:
            bar.update(task, completed=nit, total=total, best=f"best F {best:.4g}")

        try:
            result = plan(s, method, rng=seed, progress=progress)
        except PlanInfeasible as err:
            run_seed = s.planner.seed if seed is None else seed
            data = infeasible_json(s, method, run_seed, err.reason)
            write_json(out / "plan.json", data)
            _exit_unsafe("infeasible", err.reason)

    t0 = time.perf_counter()
    data = result.to_json_dict()
    written = [write_json(out / "plan.json", data)]
    if "lat" in data["waypoints"][0] or geo_origin is not None:
        written.append(export_plan(data, "geojson", out / "route.geojson", origin=geo_origin))
    else:
        console.print("route.geojson skipped: the scenario is not geo-referenced (pass --origin)")
    if result.prob_map is not None:
        written.append(write_json(out / "map.json", result.prob_map.to_json_dict()))
    if figures:
        written += _figures(result, out)
        written.append(_report(result, data, out))
    t_out = time.perf_counter() - t0
    _summary(s.name, result, t_out, written)
    if result.status != "safe":
        _exit_unsafe(result.status, result.status_reason)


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


def _summary(name: str, result: PlanResult, t_out: float, written: list[Path]) -> None:
    from vastpath.layer2.constraints import count_kinds

    stdout = Console()
    m = result.metrics
    title = f"{name}: {result.method} ({result.optimiser}, seed {result.seed})"
    table = Table(title=escape(title))
    table.add_column("metric")
    table.add_column("value", justify="right")
    df = "none below" if m["Df_km"] is None else f"{m['Df_km']:.2f}"
    style = "green" if result.status == "safe" else "bold red"
    rows = [
        ("status", f"[{style}]{result.status}[/]: {escape(result.status_reason)}"),
        ("L (km)", f"{m['L_km']:.1f}"),
        ("H (m)", f"{m['H_m']:.0f}"),
        ("T (rad)", f"{m['T']:.3f}"),
        ("Df (km)", df),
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
