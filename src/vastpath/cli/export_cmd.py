"""``vastpath export``: a plan.json as GeoJSON, KML, QGroundControl .plan or QGC WPL 110.

Exit status: 0 written; 2 bad input (one line naming the option, file or field); 3 the plan is
not ``safe`` and ``--allow-violations`` was not given (or it is ``infeasible``, or WPL was
asked for an unsafe plan): one line naming the status and the number of violations, and
nothing written.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape

from vastpath.cli import app, console
from vastpath.errors import InputError

MAX_PLAN_BYTES = 64 * 2**20
"""Largest plan.json read (a plan of the largest allowed route is a few MB)."""


def _reject_constant(name: str) -> Any:
    raise ValueError(f"holds {name}, which JSON does not allow")


def read_plan(path: Path) -> dict[str, Any]:
    """The plan.json at ``path`` as a dict: strict JSON (no NaN / Infinity), bounded size."""
    field = str(path)
    try:
        if path.stat().st_size > MAX_PLAN_BYTES:
            raise InputError(field, f"is larger than {MAX_PLAN_BYTES // 2**20} MB, not a plan")
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(field, f"cannot be read ({err.__class__.__name__})") from None
    try:
        data = json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as err:
        raise InputError(field, f"is not valid JSON ({err})") from None
    except ValueError as err:  # NaN / Infinity
        raise InputError(field, str(err)) from None
    except RecursionError:
        raise InputError(field, "is nested too deeply to be a plan") from None
    if not isinstance(data, dict):
        raise InputError(field, "is not a plan (a JSON object)")
    return data


def parse_home_alt(text: str | None) -> float | None:
    """``--home-alt`` as a finite float (the range is checked by the export)."""
    if text is None:
        return None
    try:
        value = float(text)
    except ValueError:
        raise InputError("--home-alt", f"must be a number of metres, got {text!r}") from None
    if not math.isfinite(value):
        raise InputError("--home-alt", f"must be a finite altitude in m, got {text!r}")
    return value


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
        str | None,
        typer.Option(metavar="M", help="Ground altitude at home, m AMSL (--altitude relative)."),
    ] = None,
    origin: Annotated[
        str | None, typer.Option(help="LAT,LON of the target, for a plan without lat/lon.")
    ] = None,
    allow_violations: Annotated[
        bool,
        typer.Option(
            "--allow-violations",
            help="Export a plan that is not safe, marked UNSAFE in the file (not WPL).",
        ),
    ] = False,
) -> None:
    """Export a plan's route as a mission file (a plan that is not safe only when allowed)."""
    from vastpath.missions import SUFFIXES, ExportRefused, export_plan
    from vastpath.missions.mission import parse_latlon

    if fmt not in SUFFIXES:
        raise InputError("--format", f"unknown format {fmt!r} (known: {', '.join(SUFFIXES)})")
    home_alt_m = parse_home_alt(home_alt)
    geo_origin = parse_latlon(origin, "--origin") if origin else None
    data = read_plan(plan)
    target = out or plan.with_suffix(SUFFIXES[fmt])
    if target.is_dir():
        raise InputError("--out", f"{target} is a folder; give the mission file's name")
    if target.exists() and plan.exists() and target.resolve() == plan.resolve():
        raise InputError("--out", f"{target} is the plan itself; choose another file")
    try:
        written = export_plan(
            data,
            fmt,
            target,
            altitude=altitude,  # type: ignore[arg-type]  (checked by export_plan)
            origin=geo_origin,
            home_alt_m=home_alt_m,
            allow_violations=allow_violations,
        )
    except ExportRefused as err:
        console.print(f"[bold red]refused:[/] {escape(str(err))}", highlight=False, soft_wrap=True)
        sys.exit(3)
    console.print(f"wrote {escape(str(written))}", highlight=False, soft_wrap=True)
