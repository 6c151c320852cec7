"""``vastpath export``: a plan.json as GeoJSON, KML, QGroundControl .plan or QGC WPL 110."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from vastpath.cli import app, console
from vastpath.errors import InputError


@app.command("export")
def export_command(
    plan: Annotated[Path, typer.Argument(help="plan.json written by `vastpath plan`.")],
    fmt: Annotated[
        str, typer.Option("--format", "-f", help="geojson | kml | qgc | wpl.")
    ] = "geojson",
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Output file (default: beside the plan).")
    ] = None,
    altitude: Annotated[
        str,
        typer.Option(help="amsl (above mean sea level) | relative (above home; qgc, wpl)."),
    ] = "amsl",
    home_alt: Annotated[
        float | None, typer.Option(help="Ground altitude at home, m AMSL (--altitude relative).")
    ] = None,
    origin: Annotated[
        str | None, typer.Option(help="LAT,LON of the target, for a plan without lat/lon.")
    ] = None,
) -> None:
    """Export a plan's route as a mission file."""
    from vastpath.export import SUFFIXES, export_plan
    from vastpath.export.mission import parse_latlon

    if fmt not in SUFFIXES:
        raise InputError("--format", f"unknown format {fmt!r} (known: {', '.join(SUFFIXES)})")
    try:
        data = json.loads(plan.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(str(plan), f"cannot be read ({err.__class__.__name__})") from None
    except json.JSONDecodeError as err:
        raise InputError(str(plan), f"is not valid JSON ({err})") from None
    target = out or plan.with_suffix(SUFFIXES[fmt])
    written = export_plan(
        data,
        fmt,
        target,
        altitude=altitude,  # type: ignore[arg-type]  (checked by export_plan)
        origin=parse_latlon(origin, "--origin") if origin else None,
        home_alt_m=home_alt,
    )
    console.print(f"wrote {written}")
