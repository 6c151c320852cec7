"""``vastpath scenario``: list, show and check scenarios."""

from typing import Annotated

import typer
from rich.table import Table

from vastpath.cli.root import app, printable, shown, warn

scenario_app = typer.Typer(help="Built-in and user scenarios.", no_args_is_help=True)
app.add_typer(scenario_app, name="scenario")


@scenario_app.command("list")
def list_scenarios() -> None:
    """List the built-in scenarios."""
    from rich.console import Console

    from vastpath import scenario as sc

    table = Table("name", "description")
    for name in sc.builtin_names():
        table.add_row(shown(name), shown(sc.builtin(name).description))
    Console().print(table)


@scenario_app.command("show")
def show(
    name: Annotated[str, typer.Argument(help="Built-in name or TOML path.")] = "paper",
) -> None:
    """Print a scenario as TOML (a built-in one, or a file after validation)."""
    from vastpath import scenario as sc

    typer.echo(sc.resolve(name).to_toml(), nl=False)


@scenario_app.command("check")
def check(path: Annotated[str, typer.Argument(help="Scenario TOML file.")]) -> None:
    """Validate a scenario file and its sizes against the limits; prints 'ok' or the first
    bad field (exit 2)."""
    from vastpath import scenario as sc
    from vastpath.cli.scenario_checks import dem_warnings
    from vastpath.env.build import check_scenario_sizes

    s = sc.resolve(path)
    check_scenario_sizes(s)
    for text in dem_warnings(s):
        warn(text)
    typer.echo(f"ok: {printable(s.name)}")
