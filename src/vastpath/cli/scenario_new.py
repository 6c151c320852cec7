"""``vastpath scenario new``: a geo-referenced scenario from a DEM and optional weather files,
built by :mod:`~vastpath.cli.scenario_build`, checked by :mod:`~vastpath.cli.scenario_checks`."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from vastpath.cli.flags import flag_of
from vastpath.cli.options import parse_latlon
from vastpath.cli.root import console, shown
from vastpath.cli.scenario_build import (
    CELLS_ACROSS,
    DEFAULT_SAFETY_SHARE,
    DEFAULT_VEHICLE,
    VEHICLES,
    new_scenario,
)
from vastpath.cli.scenario_cmd import scenario_app
from vastpath.errors import InputError

if TYPE_CHECKING:
    from vastpath import scenario as sc


def _opt(help_text: str) -> typer.models.OptionInfo:
    return typer.Option(help=help_text)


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
    vehicle: Annotated[
        str, typer.Option(help=f"Vehicle profile: {', '.join(VEHICLES)}.")
    ] = DEFAULT_VEHICLE,
    altitude_min_m: Annotated[float | None, _opt("Band floor above ground (m, Eq. 28).")] = None,
    altitude_max_m: Annotated[float | None, _opt("Band top above ground (m, Eq. 28).")] = None,
    ceiling_m: Annotated[float | None, _opt("Absolute ceiling (m above sea level).")] = None,
    max_pitch_deg: Annotated[float | None, _opt("Pitch limit (deg, Eq. 26).")] = None,
    max_yaw_deg: Annotated[float | None, _opt("Turn limit per waypoint (deg, Eq. 27).")] = None,
    safety_distance_m: Annotated[
        float | None,
        _opt(
            "Safety distance S (m, Eq. 25; default: the profile's, at most "
            f"{DEFAULT_SAFETY_SHARE:.0%} of the radius)."
        ),
    ] = None,
    approach_radius_m: Annotated[
        float | None, _opt("No decision waypoint closer to the target (m).")
    ] = None,
    cruise_speed_ms: Annotated[float | None, _opt("Cruise ground speed (m/s).")] = None,
    start_agl_m: Annotated[
        float | None, _opt("Start height above ground (m; default: the band floor).")
    ] = None,
    target_agl_m: Annotated[
        float | None, _opt("Target height above ground (m; default: the band floor).")
    ] = None,
    dem_units: Annotated[
        str | None, _opt("Unit of the DEM's values when it has no tag (m, ft, US survey foot).")
    ] = None,
    wind_units: Annotated[str | None, _opt("Unit of the wind file (m/s, km/h, knot).")] = None,
    visibility_units: Annotated[str | None, _opt("Unit of the visibility file (km, m).")] = None,
    zones: Annotated[
        Path | None,
        typer.Option(
            metavar="FILE",
            help="No-fly zones: TOML (zones tables, as in a scenario) "
            "or GeoJSON polygons (lat/lon).",
        ),
    ] = None,
    fence: Annotated[
        Path | None,
        typer.Option(
            metavar="FILE", help="Geofence: TOML (a geofence table) or one GeoJSON polygon."
        ),
    ] = None,
) -> None:
    """Write a scenario TOML to stdout: `vastpath scenario new --target ... > my.toml`."""
    uav = {"altitude_min_m": altitude_min_m, "altitude_max_m": altitude_max_m,
           "ceiling_m": ceiling_m, "max_pitch_deg": max_pitch_deg, "max_yaw_deg": max_yaw_deg,
           "safety_distance_m": safety_distance_m, "approach_radius_m": approach_radius_m,
           "cruise_speed_ms": cruise_speed_ms}  # fmt: skip
    units = {k: v for k, v in (("elevation", dem_units), ("wind", wind_units),
                               ("visibility", visibility_units)) if v is not None}  # fmt: skip
    airspace = {"start_agl_m": start_agl_m, "target_agl_m": target_agl_m}
    from vastpath.scenario.zone_files import read_fence, read_zones

    files = {"dem": dem, "wind": wind, "visibility": visibility}
    areas = (None if zones is None else read_zones(zones, "--zones"),
             None if fence is None else read_fence(fence, "--fence"))  # fmt: skip
    s = _checked_scenario(target, start, files, name, radius_km, resolution_km, vehicle, uav,
                          airspace, units, areas)  # fmt: skip
    typer.echo(s.to_toml(), nl=False)


def _checked_scenario(
    target: str,
    start: str,
    files: dict[str, Path | None],
    name: str,
    radius_km: float | None,
    resolution_km: float | None,
    vehicle: str,
    uav: dict[str, float | None],
    airspace: dict[str, float | None],
    units: dict[str, str],
    areas: tuple[list[sc.Zone] | None, sc.GeofenceSettings | None] = (None, None),
) -> sc.Scenario:
    """The scenario of ``scenario new``, its rasters read on a coarse grid (each is opened for
    the point check, the read and the summary); what was read and every warning on stderr. An
    error names the command-line option."""
    from vastpath.cli.scenario_checks import check_scenario, describe_field
    from vastpath.env.io import DataWarning

    try:
        s = new_scenario(parse_latlon(target, "--target"), parse_latlon(start, "--start"),
                         files["dem"], files["wind"], files["visibility"], name, radius_km,
                         resolution_km, vehicle, uav, airspace, units, *areas)  # fmt: skip
    except InputError as err:
        raise InputError(flag_of("scenario new", err.field, err.problem), err.problem) from None
    with warnings.catch_warnings(record=True) as caught, console.status("reading the rasters"):
        warnings.simplefilter("always", DataWarning)
        try:
            extremes = check_scenario(s)
        except InputError as err:
            raise InputError(flag_of("scenario new", err.field, err.problem), err.problem) from None
        read = {k: describe_field(getattr(s.environment, k), k) for k in extremes}
    for w in caught:
        console.print(f"[yellow]warning:[/] {shown(str(w.message))}", highlight=False,
                      soft_wrap=True)  # fmt: skip
    _report(s, vehicle, uav["safety_distance_m"] is not None, files, extremes, read)
    return s


def _report(
    s: sc.Scenario,
    vehicle: str,
    safety_given: bool,
    files: dict[str, Path | None],
    extremes: dict[str, tuple[float, float]],
    read: dict[str, str],
) -> None:
    """On stderr: constant weather, what was read of each raster, the vehicle's limits, the
    proportion warnings and a terrain below the obstacle threshold."""
    from vastpath.cli.scenario_checks import dem_warnings, proportion_warnings
    from vastpath.env.io import BASE_UNITS, DEFAULTS

    for kind in ("visibility", "wind"):
        if files[kind] is None:
            console.print(
                f"[yellow]warning:[/] no --{kind}: {kind} is the constant {DEFAULTS[kind]:g} "
                f"{BASE_UNITS[kind]}",
                highlight=False,
            )
    for kind, (lo, hi) in extremes.items():
        span = f"{lo:.4g} to {hi:.4g} {BASE_UNITS[kind]}"
        line = f"read {kind}: {read[kind]}; over the airspace {span}"
        console.print(shown(line), highlight=False, soft_wrap=True)
    u = s.uav
    console.print(
        f"vehicle {vehicle}: band {u.altitude_min_m:g}-{u.altitude_max_m:g} m above ground, "
        f"ceiling {u.ceiling_m:g} m, pitch {u.max_pitch_deg:g} deg, yaw {u.max_yaw_deg:g} deg, "
        f"S {u.safety_distance_m:g} m"
        + ("" if safety_given
           or u.safety_distance_m == VEHICLES[vehicle]["safety_distance_m"]
           else f" (the profile's {VEHICLES[vehicle]['safety_distance_m']:g} m capped at "
                f"{DEFAULT_SAFETY_SHARE:.0%} of the radius)"),
        highlight=False, soft_wrap=True,
    )  # fmt: skip
    for text in [*proportion_warnings(s, extremes), *dem_warnings(s)]:
        console.print(f"[yellow]warning:[/] {shown(text)}", highlight=False, soft_wrap=True)
    threshold = s.obstacles.elevation_m
    if extremes["elevation"][1] <= threshold:
        console.print(
            f"[yellow]note:[/] terrain peaks at {extremes['elevation'][1]:.0f} m, below the "
            f"{threshold:g} m obstacle threshold: obstacles come from weather only "
            "(set obstacles.elevation_m to make high ground an obstacle)",
            highlight=False,
            soft_wrap=True,
        )
