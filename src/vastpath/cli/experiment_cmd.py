"""``vastpath experiment``: run a paper table or figure, resumably, and list the experiments."""

import signal
from pathlib import Path
from typing import Annotated

import typer

from vastpath.cli import imported, root
from vastpath.cli.flags import in_flags
from vastpath.cli.root import app, check_output_folder, shown
from vastpath.errors import InputError


def _int(field: str, text: str) -> int:
    """Parse an integer option here, so a bad value is a one-line InputError."""
    try:
        return int(text)
    except ValueError:
        raise InputError(field, f"must be an integer, got {text!r}") from None


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


@app.command("experiment")
def experiment(
    name: Annotated[str | None, typer.Argument(help="Campaign to run (see --list).")] = None,
    runs: Annotated[
        str | None, typer.Option(metavar="N", help="Independent runs (default: the paper's).")
    ] = None,
    iters: Annotated[
        str | None, typer.Option(metavar="N", help="Iterations per run (default: the paper's).")
    ] = None,
    out: Annotated[Path, typer.Option(help="Folder for results.sqlite and the outputs.")] = Path(
        "results"
    ),
    executor: Annotated[
        str | None,
        typer.Option(
            help="serial | process (default) | batched (runs of one cell as one array, "
            "another random stream) | dask."
        ),
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(metavar="ADDRESS", help="Join this Dask scheduler.")
    ] = None,
    budget: Annotated[
        str, typer.Option(help="iterations (as the paper) | evals (pop x iters evaluations).")
    ] = "iterations",
    seed: Annotated[str, typer.Option(metavar="N", help="Base seed of all runs.")] = "0",
    list_all: Annotated[bool, typer.Option("--list", help="List the experiments.")] = False,
) -> None:
    """Run experiment NAME; finished runs are kept in OUT, so a rerun resumes where it stopped."""
    pooled = executor in (None, "process", "batched") and scheduler is None
    if name is not None and not list_all and pooled:
        from vastpath.worker_server import start_worker_server

        start_worker_server()  # its import of the experiments runs beside this process's own
    from rich.console import Console
    from rich.table import Table

    from vastpath.experiments import EXPERIMENTS
    from vastpath.runs import run_campaign
    from vastpath.runs.executors import make_executor

    imported()
    if list_all:
        table = Table("name", "description", "runs", "iters")
        for known in EXPERIMENTS:
            exp = EXPERIMENTS.get(known)
            table.add_row(shown(known), shown(exp.description), str(exp.default_runs),
                          str(exp.default_iters))  # fmt: skip
        Console().print(table)
        return
    if name is None:
        raise InputError("name", "give an experiment name, or --list to see them")
    chosen = EXPERIMENTS.get(name)
    check_output_folder(out)
    settings = chosen.settings(
        runs=None if runs is None else _int("runs", runs),
        iters=None if iters is None else _int("iters", iters),
        budget=budget,
        seed=_int("seed", seed),
    )
    from vastpath.atomic import check_writable

    check_writable(out)  # an unwritable folder: one error line, before any progress line
    if executor is None:
        executor = "dask" if scheduler else "process"
    with in_flags("experiment"):
        pool = make_executor(executor, scheduler)
    signal.signal(signal.SIGTERM, _interrupt)  # stop workers cleanly, as on Ctrl-C
    for path in run_campaign(chosen, settings, out, pool, progress=root.verbosity >= 0):
        if root.verbosity >= 0:
            typer.echo(path)
