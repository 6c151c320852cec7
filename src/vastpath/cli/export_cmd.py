"""``vastpath export``: a plan.json as GeoJSON, KML, QGroundControl .plan or QGC WPL 110.

Exit status: 0 written; 2 bad input (one line naming the option, file or field); 3 the plan is
not ``safe`` and ``--allow-violations`` was not given (or it is ``infeasible``, or WPL was
asked for an unsafe plan, or for a plan over synthetic terrain without ``--allow-synthetic``):
one line naming the status and the number of violations, and nothing written.

The export is named after the plan: ``DIR/NAME.json`` -> ``DIR/NAME.plan`` (qgc),
``.waypoints`` (wpl), ``.geojson``, ``.kml``; an ``--out`` without a suffix gets the format's.
"""

from __future__ import annotations

import logging
import os
import sys
from pathlib import Path
from typing import Annotated, Any

import typer

from vastpath.cli import root
from vastpath.cli.flags import in_cli_words, in_flags
from vastpath.cli.options import parse_home_alt, parse_latlon, parse_number
from vastpath.cli.root import app, console, shown
from vastpath.errors import InputError

log = logging.getLogger("vastpath.cli.export")


@app.command("export")
def export_command(
    plan: Annotated[Path, typer.Argument(help="plan.json written by `vastpath plan`.")],
    fmt: Annotated[
        str, typer.Option("--format", "-f", help="geojson | kml | qgc | wpl.")
    ] = "geojson",
    out: Annotated[
        str | None,
        typer.Option("--out", "-o", metavar="PATH", help="Output file (default: beside the plan)."),
    ] = None,
    altitude: Annotated[
        str,
        typer.Option(
            help="amsl (above mean sea level) | relative (above home) | terrain (above the "
            "ground under each waypoint, MAV_FRAME_GLOBAL_TERRAIN_ALT); relative and terrain: "
            "qgc, wpl."
        ),
    ] = "amsl",
    home_alt: Annotated[
        str | None,
        typer.Option(
            metavar="M",
            help="Ground altitude at home, m AMSL (default: the plan's ground under the start).",
        ),
    ] = None,
    vehicle: Annotated[
        str, typer.Option(help="qgc: fixed-wing | multirotor | vtol | helicopter.")
    ] = "fixed-wing",
    firmware: Annotated[str, typer.Option(help="qgc: generic | ardupilot | px4.")] = "generic",
    cruise_speed: Annotated[
        str | None,
        typer.Option(
            metavar="M/S",
            help="qgc, wpl: cruise speed, m/s (default: the scenario's uav.cruise_speed_ms; "
            "qgc: else 25).",
        ),
    ] = None,
    hover_speed: Annotated[
        str, typer.Option(metavar="M/S", help="qgc: hover speed, m/s (multirotor, vtol).")
    ] = "5",
    end: Annotated[
        str,
        typer.Option(
            metavar="return|land|loiter",
            help="qgc, wpl: the last item: return to launch, land at the target or loiter over it.",
        ),
    ] = "return",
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
    allow_synthetic: Annotated[
        bool,
        typer.Option(
            "--allow-synthetic",
            help="WPL of a plan over synthetic terrain (WPL cannot carry the mark).",
        ),
    ] = False,
) -> None:
    """Export a plan's route for a ground station or a map (a plan not safe only when allowed)."""
    speeds = (cruise_speed, hover_speed)
    with in_flags("export"):
        export(plan, fmt, out, altitude, home_alt, vehicle, firmware, speeds, origin, end=end,
               allow_violations=allow_violations, allow_synthetic=allow_synthetic)  # fmt: skip


def export(
    plan: Path,
    fmt: str,
    out: str | None,
    altitude: str,
    home_alt: str | None,
    vehicle: str,
    firmware: str,
    speeds: tuple[str | None, str],
    origin: str | None,
    *,
    end: str = "return",
    allow_violations: bool,
    allow_synthetic: bool,
) -> None:
    """``vastpath export`` with the options as given (``speeds``: cruise and hover, text; ``out``
    as typed, so that a trailing separator says it names a folder): write the export, or
    exit 3 when the export is refused."""
    from vastpath.exports import ExportRefused, default_path, export_plan, with_suffix
    from vastpath.planfile import read_plan_file

    named = default_path(plan, fmt)
    if out is not None and out.endswith(("/", os.sep)):
        raise InputError("--out", f"{out} names a folder; give the export's file name (e.g. "
                         f"{Path(out) / named.name})")  # fmt: skip
    target = named if out is None else with_suffix(out, fmt)
    home_alt_m = parse_home_alt(home_alt)
    cruise_ms, hover_ms = (None if text is None else parse_number(text, option, "speed in m/s")
                           for text, option in zip(speeds, ("--cruise-speed", "--hover-speed"),
                                                   strict=True))  # fmt: skip
    geo_origin = parse_latlon(origin, "--origin") if origin else None
    data = read_plan_file(plan).to_json_dict()
    if target.is_dir():
        raise InputError("--out", f"{target} is a folder; give the export's file name")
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
            allow_synthetic=allow_synthetic,
            vehicle=vehicle,
            firmware=firmware,
            cruise_speed_ms=cruise_ms,
            hover_speed_ms=hover_ms,
            end=end,
        )
    except ExportRefused as err:
        console.print(f"[bold red]refused:[/] {shown(in_cli_words(str(err)))}", highlight=False,
                      soft_wrap=True)  # fmt: skip
        sys.exit(3)
    _warnings(data, fmt, home_alt_m)
    if root.verbosity >= 0:
        console.print(f"wrote {shown(str(written))}", highlight=False, soft_wrap=True)


def _warnings(data: dict[str, Any], fmt: str, home_alt_m: float | None) -> None:
    """Warn of a plan over synthetic terrain, and of a home altitude the plan cannot give."""
    if data.get("terrain") == "synthetic":
        console.print("[bold yellow]warning:[/] the plan is over synthetic terrain, not real "
                      "ground (marked in the file where the format allows)", highlight=False,
                      soft_wrap=True)  # fmt: skip
    if home_alt_m is None and fmt in ("qgc", "wpl"):
        if "ground_m" in data["waypoints"][0]:
            log.info("home: the plan's ground under the start (waypoints[0].ground_m)")
        else:
            console.print("[bold yellow]warning:[/] the plan records no ground under the start: "
                          "home is the start's altitude (give --home-alt M)", highlight=False,
                          soft_wrap=True)  # fmt: skip
