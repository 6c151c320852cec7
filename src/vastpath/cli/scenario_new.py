"""``vastpath scenario new``: a geo-referenced scenario from a DEM and optional weather files."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from vastpath import scenario as sc
from vastpath.cli import console
from vastpath.cli.scenario_cmd import scenario_app
from vastpath.errors import InputError

CELLS_ACROSS = 400
"""Grid cells across the airspace diameter that the default resolution aims at."""

PAPER_RADIUS_KM, PAPER_MIN_RING_KM, PAPER_MAX_RING_KM = 700.0, 60.0, 200.0
"""Ring widths scale with the airspace as in the paper's scene (Sec. 4.3)."""

PROBE_CELLS = 101
"""Grid cells across the airspace of the coverage / terrain check run before writing."""


def _round2(value: float) -> float:
    """``value`` to two significant digits."""
    return float(f"{value:.2g}")


def new_scenario(
    target: tuple[float, float],
    start: tuple[float, float],
    dem: Path,
    wind: Path | None = None,
    visibility: Path | None = None,
    name: str = "scenario",
    radius_km: float | None = None,
    resolution_km: float | None = None,
) -> sc.Scenario:
    """A scenario with the target-centred frame at ``target``; missing weather is constant
    (:data:`vastpath.env.io.DEFAULTS`). Ring widths and resolution scale with the radius."""
    from vastpath.env.frame import Frame
    from vastpath.env.io import DEFAULTS

    frame = Frame(*target)
    x, y = frame.from_latlon(np.array(start[0]), np.array(start[1]))
    distance = float(np.hypot(x, y))
    radius = radius_km or math.ceil(distance * 10) / 10
    if radius < distance:
        raise InputError("--radius-km", f"{radius:g} km is less than the start distance "
                         f"{distance:.1f} km")  # fmt: skip
    fields: dict[str, dict] = {"elevation": {"source": "file", "path": str(dem.resolve())}}
    for kind, path in (("visibility", visibility), ("wind", wind)):
        if path is None:
            fields[kind] = {"source": "synthetic", "mean": DEFAULTS[kind], "std": 0.0}
        else:
            fields[kind] = {"source": "file", "path": str(path.resolve())}
    scale = radius / PAPER_RADIUS_KM
    return sc.from_dict(
        {
            "name": name,
            "description": f"From {dem.name}: start {start} to target {target}, {distance:.1f} km.",
            "airspace": {"target_latlon": target, "start_latlon": start, "radius_km": radius},
            "environment": {
                "resolution_km": resolution_km or _round2(2 * radius / CELLS_ACROSS),
                **fields,
            },
            "decomposition": {
                "min_ring_km": _round2(PAPER_MIN_RING_KM * scale),
                "max_ring_km": _round2(PAPER_MAX_RING_KM * scale),
            },
        }
    )


def check_scenario(scenario: sc.Scenario) -> dict[str, float]:
    """Read every file field on a coarse grid (coverage, CRS, units) after naming a start or
    target outside a raster; returns each field's maximum over the airspace."""
    from vastpath.env.frame import Frame
    from vastpath.env.io import check_points, read_field

    air = scenario.airspace
    frame = Frame(*air.target_latlon)
    radius = air.radius_km
    axis = (np.arange(PROBE_CELLS) - (PROBE_CELLS - 1) / 2) * (2 * radius / PROBE_CELLS)
    peaks = {}
    for kind in ("elevation", "visibility", "wind"):
        src = getattr(scenario.environment, kind)
        if isinstance(src, sc.RasterField):
            points = {"--target": air.target_latlon, "--start": air.start_latlon}
            check_points(src, kind, frame, points)
            peaks[kind] = float(read_field(src, kind, axis, axis, frame).max())
    return peaks


@scenario_app.command("new")
def new(
    target: Annotated[str, typer.Option(help="LAT,LON of the target (the frame's centre).")],
    start: Annotated[str, typer.Option(help="LAT,LON of the start.")],
    dem: Annotated[Path, typer.Option(help="DEM raster (GeoTIFF, any CRS).")],
    wind: Annotated[Path | None, typer.Option(help="Wind NetCDF / GRIB / GeoTIFF.")] = None,
    visibility: Annotated[
        Path | None, typer.Option(help="Visibility NetCDF / GRIB / GeoTIFF.")
    ] = None,
    name: Annotated[str, typer.Option(help="Scenario name.")] = "scenario",
    radius_km: Annotated[
        float | None, typer.Option(help="Airspace radius (default: start distance).")
    ] = None,
    resolution_km: Annotated[
        float | None, typer.Option(help=f"Grid cell (default: {CELLS_ACROSS} cells across).")
    ] = None,
) -> None:
    """Write a scenario TOML to stdout: `vastpath scenario new --target ... > my.toml`."""
    from vastpath.env.io import DEFAULTS, DataWarning
    from vastpath.missions.mission import parse_latlon

    s = new_scenario(
        parse_latlon(target, "--target"),
        parse_latlon(start, "--start"),
        dem,
        wind,
        visibility,
        name,
        radius_km,
        resolution_km,
    )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", DataWarning)
        peaks = check_scenario(s)
    for w in caught:
        console.print(f"[yellow]warning:[/] {w.message}", highlight=False, soft_wrap=True)
    for kind, path in (("visibility", visibility), ("wind", wind)):
        if path is None:
            console.print(
                f"[yellow]warning:[/] no --{kind}: {kind} is the constant {DEFAULTS[kind]:g} "
                f"{'km' if kind == 'visibility' else 'm/s'}",
                highlight=False,
            )
    threshold = s.obstacles.elevation_m
    if peaks["elevation"] <= threshold:
        console.print(
            f"[yellow]note:[/] terrain peaks at {peaks['elevation']:.0f} m, below the "
            f"{threshold:g} m obstacle threshold: obstacles come from weather only "
            "(set obstacles.elevation_m to make high ground an obstacle)",
            highlight=False,
            soft_wrap=True,
        )
    typer.echo(s.to_toml(), nl=False)
