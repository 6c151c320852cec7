"""``vastpath replan``: repair a plan in flight after a weather or airspace update."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vastpath.cli import imported, root
from vastpath.cli.flags import in_flags
from vastpath.cli.root import app, check_output_folder, console, shown
from vastpath.errors import InputError

if TYPE_CHECKING:
    import numpy as np

    from vastpath import scenario as sc
    from vastpath.env.environment import Environment
    from vastpath.planfile import PlanFile
    from vastpath.replanning import ReplanResult


def parse_position(text: str, env: Environment) -> int | np.ndarray:
    """``INDEX`` (a waypoint of the plan) or ``LAT,LON,ALT`` -> local ``(x_km, y_km, alt_m)``."""
    import numpy as np

    text = text.strip()
    if text.lstrip("-").isdigit():
        return int(text)
    parts = text.split(",")
    try:
        lat, lon, alt = (float(v) for v in parts)
    except ValueError:
        problem = f"{text!r} is neither a waypoint index nor LAT,LON,ALT"
        raise InputError("--from", problem) from None
    if not all(math.isfinite(v) for v in (lat, lon, alt)) or abs(lat) > 90 or abs(lon) > 180:
        raise InputError("--from", f"{text!r} is not a finite LAT,LON,ALT in degrees and metres")
    if env.frame is None:
        raise InputError("--from", "LAT,LON,ALT needs a geo-referenced scenario (target_latlon)")
    x, y = env.frame.from_latlon(np.array([lat]), np.array([lon]))
    return np.array([float(x[0]), float(y[0]), alt])


def _scenario(plan: PlanFile, given: str | None) -> sc.Scenario:
    """The plan's scenario (``--scenario``, else its built-in name), started where the plan
    starts."""
    from vastpath import scenario as sc

    name = given or plan.scenario
    if given is None and name not in sc.builtin_names():
        raise InputError("--scenario", f"the plan's scenario {name!r} is not built in; pass it")
    import numpy as np

    from vastpath.replanning.driver import scenario_started_at

    wp = plan.waypoints[0]
    return scenario_started_at(sc.resolve(name), np.array([wp.x_km, wp.y_km, wp.alt_m]))


@app.command("replan")
def replan_command(
    plan_file: Annotated[Path, typer.Argument(metavar="PLAN.JSON", help="The plan in flight.")],
    start: Annotated[
        str, typer.Option("--from", help="Waypoint INDEX the UAV is at, or LAT,LON,ALT.")
    ],
    update: Annotated[
        list[Path] | None,
        typer.Option(help="Weather raster or TOML fragment (repeat for several)."),
    ] = None,
    scenario: Annotated[
        str | None, typer.Option(help="The plan's scenario (default: its built-in name).")
    ] = None,
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")] = Path("replan"),
    seed: Annotated[
        int | None, typer.Option(min=0, help="Seed of the replan (default: the plan's).")
    ] = None,
) -> None:
    """Replan PLAN.JSON from where the UAV is, after the updates: the flown part stays, the
    rest is repaired (layer 1 from the current ring, layer 2 warm-started). Writes OUT/plan.json
    (with a replan section) and route.geojson; exits 3 unless the plan is safe."""
    with in_flags("replan"):
        replan_plan(plan_file, start, update or [], scenario, out, seed)


def _environment(
    plan_file: Path, plan: PlanFile, scenario: str | None, earlier: list[str]
) -> Environment:
    """The environment the plan was flying in: its scenario's, with a replanned plan's
    ``earlier`` updates applied."""
    from vastpath.batch import build_dataset
    from vastpath.pipeline import prepare_environment
    from vastpath.replanning import apply_updates, load_update

    s = _scenario(plan, scenario)
    env = prepare_environment(s, build_dataset(s))  # forecast-aware with [forecast]
    if earlier:  # a replanned plan: its environment had these updates
        missing = [p for p in earlier if not Path(p).is_file()]
        if missing:
            raise InputError(str(plan_file), f"its earlier update {missing[0]} is gone")
        env, _ = apply_updates(env, [load_update(p, env) for p in earlier])
    return env


def _earlier_updates(plan: PlanFile) -> list[str]:
    """The update files a replanned plan was replanned with."""
    return [] if plan.replan is None else [u.source for u in plan.replan.updates if u.source]


def replan_plan(
    plan_file: Path,
    start: str,
    update: list[Path],
    scenario: str | None,
    out: Path,
    seed: int | None,
) -> None:
    """``vastpath replan`` with the options as given: write OUT/plan.json (and route.geojson)
    and a one-line summary; exit 3 unless the replanned plan is safe."""
    from vastpath.atomic import json_text, write_text
    from vastpath.errors import PlanInfeasible
    from vastpath.exports import export_plan
    from vastpath.planfile import read_plan_file
    from vastpath.replanning import load_update, plan_from_json, replan

    imported()
    check_output_folder(out)
    plan = read_plan_file(plan_file)
    if plan.status in ("infeasible", "invalid") or len(plan.waypoints) < 2:
        raise InputError(str(plan_file), "holds no route (an infeasible plan): nothing to replan")
    earlier = _earlier_updates(plan)
    env = _environment(plan_file, plan, scenario, earlier)
    previous = plan_from_json(env, plan)
    updates = [load_update(p, env) for p in update]
    position = parse_position(start, env)
    rng = seed if seed is not None else previous.seed
    try:
        result = replan(previous, position, updates, rng)
    except PlanInfeasible as err:
        console.print(f"[bold red]infeasible:[/] {shown(err.reason)}", highlight=False)
        raise typer.Exit(3) from None
    plan_json = result.document(earlier).to_json_dict()
    written = [write_text(out / "plan.json", json_text(plan_json))]
    if "lat" in plan_json["waypoints"][0]:
        written.append(export_plan(plan_json, "geojson", out / "route.geojson"))
    _report(result, written, out)


def _report(result: ReplanResult, written: list[Path], out: Path) -> None:
    """The replan in one line on stdout, the files written; exit 3 unless safe."""
    r = result.repair
    stdout = root.results_console()
    style = "green" if result.status == "safe" else "bold red"
    stdout.print(
        f"[{style}]{result.status}[/]: {shown(result.plan.status_reason)}; "
        f"flown {len(result.flown)} waypoints kept; layer 1 {r.action} "
        f"({len(r.changed_subregions)} sub-regions recomputed); remaining cost "
        f"{result.remaining_terms['F']:.4g}; {result.timings_s['total']:.2f} s",
        highlight=False,
    )
    stdout.print(shown(f"wrote {', '.join(p.name for p in written)} to {out}"))
    if result.status != "safe":
        console.print(f"[bold red]{result.status}:[/] {shown(result.plan.status_reason)}",
                      highlight=False, soft_wrap=True)  # fmt: skip
        raise typer.Exit(3)
