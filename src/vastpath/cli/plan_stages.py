"""The stages of ``vastpath plan`` with their progress bars on stderr: the environment, the two
layers, the outputs (plan.json, route.geojson, map.json, figures, report.html)."""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from rich.progress import (
    BarColumn,
    Progress,
    TaskID,
    TaskProgressColumn,
    TextColumn,
    TimeElapsedColumn,
)

from vastpath.cli import root
from vastpath.cli.root import console

if TYPE_CHECKING:
    from vastpath import scenario as sc
    from vastpath.env.environment import Environment
    from vastpath.pipeline import PlanResult
    from vastpath.viz.workers import FigureWorkers, Job

log = logging.getLogger("vastpath.cli.plan")


@contextmanager
def stage_bars() -> Iterator[Progress]:
    """Stage bars on stderr, removed when done; none with ``vastpath -q``."""
    columns = (TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(),
               TextColumn("{task.fields[info]}"), TimeElapsedColumn())  # fmt: skip
    with Progress(*columns, console=console, transient=True, disable=root.verbosity < 0) as bar:
        yield bar


def environment_stage(s: sc.Scenario, bar: Progress) -> tuple[Environment, float]:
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


def run_stage(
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
    layer2 = bar.add_task(f"{label}layer 2", total=1, info="starting")

    def progress(done: float, best: float) -> None:
        while layer1:  # layer 2 reports: layer 1 is done
            bar.update(layer1.pop(), completed=1, info="done")
        bar.update(layer2, completed=done, info=f"best F {best:.4g}")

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


def write_outputs(
    result: PlanResult,
    out: Path,
    geo_origin: tuple[float, float] | None,
    workers: FigureWorkers | None,
    bar: Progress,
    note: bool = True,
) -> list[Path]:
    """Write plan.json, route.geojson, map.json and, given figure ``workers``, the figures
    (drawn by the workers while the other files are written here) and report.html, with a
    bar; returns the files written. ``note``: say why route.geojson is skipped."""
    # the figures first: the workers draw them while everything else is written here
    figures = None if workers is None else workers.start(figure_jobs(result, out))
    from vastpath.atomic import write_json
    from vastpath.exports import export_plan

    data = result.to_json_dict()
    geo = "lat" in data["waypoints"][0] or geo_origin is not None
    steps = 1 + geo + (result.prob_map is not None) + (5 if figures is not None else 0)
    task = bar.add_task("outputs", total=steps, info="plan.json")

    def step(path: Path) -> Path:
        bar.advance(task)
        bar.update(task, info=path.name)
        log.debug("wrote %s", path)
        return path

    written: list[Path] = []
    try:  # on an error or an abort, none of this run's files is left behind
        written.append(step(write_json(out / "plan.json", data)))
        if geo:
            written.append(
                step(export_plan(data, "geojson", out / "route.geojson", origin=geo_origin))
            )
        elif note and root.verbosity >= 0:
            console.print(
                "route.geojson skipped: the scenario is not geo-referenced (pass --origin)"
            )
        if result.prob_map is not None:
            written.append(step(write_json(out / "map.json", result.prob_map.to_json_dict())))
        if figures is not None:
            report = report_stage(result, data, out)
            written += [step(p) for p in figures()]
            written.append(step(report))
    except BaseException:
        for path in written:
            path.unlink(missing_ok=True)
        raise
    bar.remove_task(task)
    return written


def write_infeasible(s: sc.Scenario, method: str, seed: int | None, reason: str, out: Path) -> Path:
    """Write the plan.json of a run without a route."""
    from vastpath.atomic import write_json
    from vastpath.planfile import infeasible_document

    run_seed = s.planner.seed if seed is None else seed
    plan = infeasible_document(s, method, run_seed, reason)
    return write_json(out / "plan.json", plan.to_json_dict())


def figure_jobs(result: PlanResult, out: Path) -> list[Job]:
    """Figs. 13b (with a probability map), 14a, 14b and 16 of a plan, as drawing jobs."""
    from vastpath.viz.route import (
        plot_convergence,
        plot_route_2d,
        plot_route_3d,
        plot_route_on_map,
        terrain_window,
    )

    routes = {result.method: result.route}
    ds, cyl = result.dataset[["elevation"]], result.cylinders  # what the figures draw
    jobs: list[Job] = []
    if result.prob_map is not None:
        jobs.append((plot_route_on_map, (result.prob_map, result.heading.sequence, result.route,
                                         out / "fig13b_route_map.png")))  # fmt: skip
    jobs.append((plot_route_2d, (ds, routes, cyl, out / "fig14a_route_2d.png",
                                 f"{result.method}: route over the terrain")))  # fmt: skip
    window = terrain_window(ds, routes)  # the cells Fig. 14b draws: less to send to a worker
    jobs.append((plot_route_3d, (window, routes, cyl, out / "fig14b_route_3d.png",
                                 f"{result.method}: route in 3D")))  # fmt: skip
    history = result.optimisation.history
    curves = {result.method: (range(1, len(history) + 1), history)}
    jobs.append((plot_convergence, (curves, out / "fig16_convergence.png")))
    return jobs


def report_stage(result: PlanResult, data: dict, out: Path) -> Path:
    from vastpath.viz.report import write_report

    return write_report(
        out / "report.html",
        ds=result.dataset,
        prob_map=result.prob_map,
        corridor=result.corridor,
        cylinders=result.cylinders,
        plan=data,
        histories={result.method: data["history"]["best_cost"]},
    )
