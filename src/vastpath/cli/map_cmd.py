"""``vastpath map``: build the environment and the layer-1 map, write files and figures."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, TypeVar

import typer
from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn
from rich.table import Table

from vastpath.cli import imported, root
from vastpath.cli.root import app, check_output_folder, console, shown

if TYPE_CHECKING:
    from vastpath.layer1.probmap import ProbabilityMap

T = TypeVar("T")

MAP_FILES = (
    "map.json",
    "environment.nc",
    "fig11_environment.png",
    "fig12_subregions.png",
    "fig13a_probability.png",
    "corridor.json",
    "fig13b_headings.png",
)


@app.command("map")
def map_command(
    scenario: Annotated[str, typer.Argument(help="Built-in name or TOML path.")] = "paper",
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")] = Path("out"),
) -> None:
    """Build the environment and the layer-1 probability map; write map.json, environment.nc,
    Figs. 11, 12 and 13a, then plan the heading sequence: corridor.json and Fig. 13b; last
    manifest.json (seed, scenario hash, files; an older run's stale outputs are removed)."""
    from vastpath import scenario as sc
    from vastpath.atomic import write_json
    from vastpath.env.build import check_scenario_sizes, write_environment
    from vastpath.manifest import write_manifest
    from vastpath.pipeline import plan_corridor, prepare_environment, stage_generators
    from vastpath.viz.environment import plot_environment
    from vastpath.viz.headings import plot_heading_sequence
    from vastpath.viz.maps import plot_probability, plot_subregions

    imported()
    s = sc.resolve(scenario)
    check_output_folder(out)
    check_scenario_sizes(s)  # from the settings, before any progress line or allocation
    timings: dict[str, float] = {}
    columns = (SpinnerColumn(), TextColumn("{task.description}"), TimeElapsedColumn())
    # transient: the summary has the timings; an error stays one line
    with Progress(
        *columns, console=console, transient=True, disable=root.verbosity < 0
    ) as progress:

        def step(name: str, fn: Callable[[], T]) -> T:
            task = progress.add_task(name, total=1)
            t0 = time.perf_counter()
            result = fn()
            timings[name] = time.perf_counter() - t0
            progress.update(task, completed=1)
            return result

        env = step("environment", lambda: prepare_environment(s))
        ds = env.dataset
        # the same stage and layer-1 stream as `vastpath plan`, so the corridor is the same
        found = step("map and headings", lambda: plan_corridor(env, stage_generators(s)[0]))
        prob_map, heading = found.prob_map, found.heading
        step("map.json", lambda: write_json(out / MAP_FILES[0], prob_map.to_json_dict()))
        step("environment.nc", lambda: write_environment(ds, out / MAP_FILES[1]))
        step("Fig. 11", lambda: plot_environment(ds, out / MAP_FILES[2]))
        step("Fig. 12", lambda: plot_subregions(prob_map, out / MAP_FILES[3]))
        step("Fig. 13a", lambda: plot_probability(prob_map, out / MAP_FILES[4]))
        corridor = found.corridor.to_json_dict()
        step("corridor.json", lambda: write_json(out / MAP_FILES[5], corridor))
        step(
            "Fig. 13b",
            lambda: plot_heading_sequence(
                prob_map, heading.sequence, out / MAP_FILES[6], heading.method
            ),
        )
    files = [out / name for name in MAP_FILES]
    write_manifest(out, command="map", scenario=s, seed=s.planner.seed, files=files)
    _summary(s.name, prob_map, timings, out)
    if found.passable is False:
        console.print(
            "[bold yellow]warning:[/] no passable corridor: every sequence tried crosses a "
            "closed raster cell", highlight=False,
        )  # fmt: skip


def _summary(name: str, prob_map: ProbabilityMap, timings: dict[str, float], out: Path) -> None:
    """Rings with radii, sector counts and P range; blocked count; timings."""
    table = Table("ring", "r_in km", "r_out km", "sectors", "blocked", "P min", "P max")
    for r in range(prob_map.n_rings):
        sel = prob_map.ring_of == r
        table.add_row(
            str(r),
            f"{prob_map.edges_km[r]:.1f}",
            f"{prob_map.edges_km[r + 1]:.1f}",
            str(prob_map.sectors[r]),
            str(int(prob_map.blocked[sel].sum())),
            f"{prob_map.P[sel].min():.2f}",
            f"{prob_map.P[sel].max():.2f}",
        )
    stdout = root.results_console()
    stdout.print(
        f"[bold]{shown(name)}[/]: {prob_map.n_rings} rings, {prob_map.n_subregions} sub-regions"
    )
    stdout.print(table)
    stdout.print(
        f"blocked sub-regions: {int(prob_map.blocked.sum())} of {prob_map.n_subregions}; "
        f"start in ring {prob_map.start_ring}"
    )
    stdout.print("timings: " + ", ".join(f"{k} {v:.2f} s" for k, v in timings.items()))
    stdout.print(shown(f"wrote {', '.join(MAP_FILES)}, manifest.json to {out}"))
