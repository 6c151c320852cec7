"""``vastpath plan-batch``: plan every mission of a missions file, resumably, on any executor."""

from __future__ import annotations

import signal
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from vastpath.cli import imported, root
from vastpath.cli.flags import in_flags
from vastpath.cli.root import app, check_output_folder, console, shown
from vastpath.errors import InputError


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


@app.command("plan-batch")
def plan_batch_command(
    missions: Annotated[Path, typer.Argument(help="missions.toml (see vastpath.batch).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output folder.")] = Path("batch"),
    executor: Annotated[str, typer.Option(help="serial | process | dask.")] = "serial",
    scheduler: Annotated[
        str | None, typer.Option(metavar="ADDRESS", help="Join this Dask scheduler.")
    ] = None,
    workers: Annotated[
        int | None, typer.Option(min=1, help="Local workers (default: one per core).")
    ] = None,
) -> None:
    """Plan every mission of MISSIONS; finished missions are kept in OUT/results.sqlite, so a
    rerun plans only the rest, and several plan-batch processes on one OUT share the missions.
    Prints each mission's seed (seed = "same" in MISSIONS gives every mission the seed of
    vastpath plan). Writes OUT/summary.csv and OUT/missions/NAME/plan.json; exits 3 when a
    mission is not safe."""
    from vastpath.batch import load_missions, run_batch
    from vastpath.runs.executors import DaskExecutor, ProcessExecutor, make_executor

    imported()
    check_output_folder(out)
    with in_flags("plan-batch"):
        pool = make_executor(executor, scheduler)  # checks the names
    if workers is not None:
        if executor == "serial" or scheduler is not None:
            raise InputError("--workers", "needs --executor process or a local dask cluster")
        pool = ProcessExecutor(workers) if executor == "process" else DaskExecutor(None, workers)
    loaded = load_missions(missions)
    signal.signal(signal.SIGTERM, _interrupt)  # stop workers cleanly, as on Ctrl-C
    report = run_batch(loaded, out, pool, progress=root.verbosity >= 0)
    table = Table(title=shown(f"{missions.name}: {len(report.rows)} missions"))
    for col in ("mission", "status", "seed", "L (km)", "cost", "s"):
        table.add_column(col, justify="left" if col in ("mission", "status") else "right")
    for row in report.rows:
        style = "green" if row["status"] == "safe" else "bold red"
        cost = "-" if row["cost"] is None else f"{row['cost']:.4g}"
        length = "-" if row["L_km"] is None else f"{row['L_km']:.1f}"
        table.add_row(shown(row["mission"]), f"[{style}]{row['status']}[/]", str(row["seed"]),
                      length, cost, f"{row['seconds']:.2f}")  # fmt: skip
    stdout = root.results_console()
    stdout.print(table)
    stdout.print(shown(f"planned {report.planned} here (the others were stored, or planned "
                       f"by another process), {report.environments_built} shared environments, "
                        f"{report.seconds:.1f} s; wrote summary.csv and "
                        f"{len(report.rows)} plan.json to {out}"))  # fmt: skip
    bad = [r for r in report.rows if r["status"] != "safe"]
    if bad:
        names = ", ".join(f"{r['mission']} ({r['status']})" for r in bad[:5])
        more = f" and {len(bad) - 5} more" if len(bad) > 5 else ""
        console.print(f"[bold red]not safe:[/] {len(bad)} of {len(report.rows)} missions: "
                      f"{shown(names)}{more}", highlight=False, soft_wrap=True)  # fmt: skip
        raise typer.Exit(3)
