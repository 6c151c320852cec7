"""What ``vastpath plan`` prints: the run's summary (a table, or JSON), the table of a
``--seeds`` run, and the one line of a plan that is not safe (exit status 3)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer
from rich.console import Console
from rich.table import Table

from vastpath.cli.root import console, shown

if TYPE_CHECKING:
    from vastpath.pipeline import PlanResult

SMALL_SCENE_KM = 50.0
"""Scenes of a smaller radius show lengths in metres."""


def json_line(data: dict[str, Any]) -> str:
    from vastpath.atomic import json_text

    return json_text(data).rstrip("\n")


def exit_unsafe(status: str, reason: str) -> None:
    """One line on stderr, exit status 3: the plan is not ``safe``."""
    console.print(f"[bold red]{status}:[/] {shown(reason)}", highlight=False, soft_wrap=True)
    raise typer.Exit(3)


def length_text(km: float | None, small: bool) -> str:
    """A length for the table: metres on a small scene, else km."""
    if km is None:
        return "none below"
    return f"{km * 1000:.0f}" if small else f"{km:.2f}" if km < 10 else f"{km:.1f}"


def flight_total(result: PlanResult) -> dict[str, float | None]:
    """The route's time (s), energy (Wh) and energy left of the usable (Wh, None: unset)."""
    from vastpath.flight import Flight
    from vastpath.planfile.io import flight_record

    env = result.env
    return flight_record(result.route, Flight.of(env.dataset, env.scenario.uav))["total"]


def flight_text(total: dict[str, float | None]) -> str:
    """``1 h 02 min / 812 Wh / 388 Wh left`` for the summary (``-`` where not finite)."""
    t, e, left = total["time_s"], total["energy_wh"], total["reserve_wh"]
    if t is None or not t < float("inf"):
        time = "no way against the wind"
    else:
        h, rem = divmod(round(t / 60.0), 60)
        time = f"{h} h {rem:02d} min" if h else f"{rem} min"
    energy = "-" if e is None or not e < float("inf") else f"{e:.0f} Wh"
    reserve = "no usable energy set" if left is None else f"{left:.0f} Wh left"
    return f"{time} / {energy} / {reserve}"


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
        "route_from": result.route_from,
        "metrics": result.metrics,
        "cost": result.terms["F"],
        "optimiser_best_cost": result.optimisation.f,
        "nodes_searched": len(result.searched),
        "nodes_returned": len(result.route),
        "iterations": result.optimisation.nit,
        "evaluations": result.optimisation.nfev,
        "violations": count_kinds(result.violations),
        "violation_list": [v.to_json_dict() for v in result.violations],
        "flight": flight_total(result),
        "timings_s": result.timings_s | {"outputs": t_out},
        "written": [str(p) for p in written],
    }


def print_summary(name: str, result: PlanResult, t_out: float, written: list[Path]) -> None:
    from vastpath.layer2.constraints import count_kinds

    stdout = Console()
    m = result.metrics
    small = result.env.radius_km < SMALL_SCENE_KM
    unit = "m" if small else "km"
    title = (f"{name}: {result.method} ({result.optimiser}, seed {result.seed}); lengths in "
             f"{unit}, heights in m, angles in rad")  # fmt: skip
    table = Table(title=shown(title))
    table.add_column("metric")
    table.add_column("value", justify="right")
    style = "green" if result.status == "safe" else "bold red"
    rows = [
        ("status", f"[{style}]{result.status}[/]: {shown(result.status_reason)}"),
        ("route from", result.route_from + (", refined" if result.refined else "")),
        (f"L ({unit})", length_text(m["L_km"], small)),
        ("H (m)", f"{m['H_m']:.0f}"),
        ("T (rad)", f"{m['T']:.3f}"),
        (f"Df ({unit})", length_text(m["Df_km"], small)),
        ("cost F of the returned route", f"{result.terms['F']:.4g}"),
        ("optimiser best F (before repair)", f"{result.optimisation.f:.4g}"),
        ("waypoints (searched -> returned)", f"{len(result.searched)} -> {len(result.route)}"),
        ("iterations / evaluations", f"{result.optimisation.nit} / {result.optimisation.nfev}"),
        ("time / energy / reserve", shown(flight_text(flight_total(result)))),
    ]  # fmt: skip
    counts = count_kinds(result.violations)
    rows.append(("violations", ", ".join(f"{k} {n}" for k, n in counts.items())))
    timings = result.timings_s | {"outputs": t_out}
    rows.append(("timings (s)", ", ".join(f"{k} {v:.2f}" for k, v in timings.items())))
    for row in rows:
        table.add_row(*row)
    stdout.print(table)
    for v in result.violations:
        stdout.print(f"  [red]{shown(str(v))}[/]")
    stdout.print(shown(f"wrote {', '.join(p.name for p in written)} to {written[0].parent}"))


def print_seeds_table(
    name: str, method: str, runs: list[dict[str, Any]], small: bool, path: Path
) -> None:
    """The runs of ``--seeds`` as a table on stdout."""
    stdout = Console()
    unit = "m" if small else "km"
    table = Table(title=shown(f"{name}: {method}, {len(runs)} seeds; L in {unit}, T in rad"))
    for column in ("seed", "status", f"L ({unit})", "T (rad)", "violations"):
        table.add_column(column, justify="left" if column == "status" else "right")
    for r in runs:
        style = "green" if r["status"] == "safe" else "bold red"
        counts = ", ".join(f"{k} {n}" for k, n in r["violations"].items() if n) or "none"
        t = "-" if r["T"] is None else f"{r['T']:.3f}"
        length = "-" if r["L_km"] is None else length_text(r["L_km"], small)
        table.add_row(str(r["seed"]), f"[{style}]{r['status']}[/]", length, t, shown(counts))
    stdout.print(table)
    safe = sum(r["status"] == "safe" for r in runs)
    stdout.print(shown(f"{safe} of {len(runs)} safe; wrote seed-N/plan.json and {path.name} "
                        f"to {path.parent}"))  # fmt: skip
