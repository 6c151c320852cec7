"""``vastpath scenario new``: a geo-referenced scenario from a DEM and optional weather files."""

from __future__ import annotations

import math
import warnings
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.markup import escape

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

VEHICLES: dict[str, dict[str, float]] = {
    # the paper's vehicle (Sec. 4.1): 200-3000 m band, 30 deg pitch, 60 deg yaw, S = 800 m
    "fixed-wing-long-range": {
        "altitude_min_m": 200.0, "altitude_max_m": 3000.0, "ceiling_m": 9000.0,
        "max_pitch_deg": 30.0, "max_yaw_deg": 60.0, "safety_distance_m": 800.0,
        "cruise_speed_ms": 25.0,
    },
    # a small survey fixed-wing (1-3 m span): low band, gentle climbs, tighter turns than above
    "fixed-wing-small": {
        "altitude_min_m": 60.0, "altitude_max_m": 400.0, "ceiling_m": 4000.0,
        "max_pitch_deg": 20.0, "max_yaw_deg": 75.0, "safety_distance_m": 100.0,
        "cruise_speed_ms": 18.0,
    },
    # a VTOL fixed-wing hybrid: hovers at the ends, cruises as a plane
    "vtol": {
        "altitude_min_m": 50.0, "altitude_max_m": 400.0, "ceiling_m": 4000.0,
        "max_pitch_deg": 30.0, "max_yaw_deg": 90.0, "safety_distance_m": 50.0,
        "cruise_speed_ms": 22.0,
    },
    # a small multirotor under the common 120 m above-ground limit: climbs steeply, turns freely
    "small-multirotor": {
        "altitude_min_m": 20.0, "altitude_max_m": 120.0, "ceiling_m": 3000.0,
        "max_pitch_deg": 45.0, "max_yaw_deg": 180.0, "safety_distance_m": 20.0,
        "cruise_speed_ms": 10.0,
    },
}  # fmt: skip
"""Vehicle profiles of ``scenario new --vehicle``: ``uav`` fields (Eq. 25-28 limits, m and
degrees; cruise ground speed m/s). The default profile is the paper's (first)."""

DEFAULT_VEHICLE = "fixed-wing-long-range"

SCALE_SHARE = 0.1
"""A safety distance or approach radius above this share of the airspace radius is out of
proportion to the scene (``scenario new`` warns)."""

DEFAULT_SAFETY_SHARE = 0.05
"""Without ``--safety-distance-m`` the profile's S is capped at this share of the radius."""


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
    vehicle: str = DEFAULT_VEHICLE,
    uav: dict[str, float] | None = None,
    airspace: dict[str, float] | None = None,
    units: dict[str, str] | None = None,
) -> sc.Scenario:
    """A scenario with the target-centred frame at ``target``; missing weather is constant
    (:data:`vastpath.env.io.DEFAULTS`). Ring widths and resolution scale with the radius.

    ``vehicle`` names a :data:`VEHICLES` profile; ``uav`` overrides its fields (given ones are
    taken as they are). Unless given, the safety distance is capped at
    :data:`DEFAULT_SAFETY_SHARE` of the radius. ``airspace`` adds fields such as
    ``start_agl_m``; ``units`` maps a field kind to the unit of its raster (``{"elevation":
    "ft"}``)."""
    from vastpath.env.frame import Frame
    from vastpath.env.io import DEFAULTS

    frame = Frame(*target)
    x, y = frame.from_latlon(np.array(start[0]), np.array(start[1]))
    distance = float(np.hypot(x, y))
    radius = radius_km or math.ceil(distance * 10) / 10
    if radius < distance:
        raise InputError("--radius-km", f"{radius:g} km is less than the start distance "
                         f"{distance:.1f} km")  # fmt: skip
    if vehicle not in VEHICLES:
        raise InputError("--vehicle", f"unknown profile {vehicle!r} (known: {', '.join(VEHICLES)})")
    units = units or {}
    fields: dict[str, dict] = {"elevation": {"source": "file", "path": str(dem.resolve())}}
    for kind, path in (("visibility", visibility), ("wind", wind)):
        if path is None:
            if kind in units:
                raise InputError(f"--{kind}-units", f"needs --{kind} (a file to read)")
            fields[kind] = {"source": "synthetic", "mean": DEFAULTS[kind], "std": 0.0}
        else:
            fields[kind] = {"source": "file", "path": str(path.resolve())}
    for kind, unit in units.items():
        fields[kind]["units"] = unit
    given = {k: v for k, v in (uav or {}).items() if v is not None}
    limits = {**VEHICLES[vehicle], **given}
    if "safety_distance_m" not in given:
        cap = _round2(DEFAULT_SAFETY_SHARE * radius * 1e3)
        limits["safety_distance_m"] = min(limits["safety_distance_m"], cap)
    scale = radius / PAPER_RADIUS_KM
    return sc.from_dict(
        {
            "name": name,
            "description": f"From {dem.name}: start {start} to target {target}, {distance:.1f} km.",
            "airspace": {
                "target_latlon": target,
                "start_latlon": start,
                "radius_km": radius,
                **{k: v for k, v in (airspace or {}).items() if v is not None},
            },
            "uav": limits,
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


def check_scenario(scenario: sc.Scenario) -> dict[str, tuple[float, float]]:
    """Read every file field on a coarse grid (coverage, CRS, units) after naming a start or
    target outside a raster; returns each field's (minimum, maximum) over the airspace."""
    from vastpath.env.frame import Frame
    from vastpath.env.io import check_points, read_field

    air = scenario.airspace
    frame = Frame(*air.target_latlon)
    radius = air.radius_km
    axis = (np.arange(PROBE_CELLS) - (PROBE_CELLS - 1) / 2) * (2 * radius / PROBE_CELLS)
    inside = np.hypot(*np.meshgrid(axis, axis)) <= radius
    extremes = {}
    for kind in ("elevation", "visibility", "wind"):
        src = getattr(scenario.environment, kind)
        if isinstance(src, sc.RasterField):
            points = {"--target": air.target_latlon, "--start": air.start_latlon}
            check_points(src, kind, frame, points)
            values = read_field(src, kind, axis, axis, frame)[inside]
            extremes[kind] = (float(values.min()), float(values.max()))
    return extremes


def describe_field(src: sc.RasterField, kind: str) -> str:
    """What is read of ``src``: the variable(s), the unit and where it comes from, the steps
    of the extra axes (time, level) and how they are reduced (:mod:`vastpath.env.io`)."""
    from vastpath.env.io import BASE_UNITS, open_raster, reading, select, unit_factor

    field = f"environment.{kind}"
    path = Path(src.path)
    with reading(path, field), open_raster(path, field) as ds:
        arrays = select(ds, src, kind, field)
        if arrays is None:
            return f"{path.name}: no {kind} variable (constant default)"
        names = " + ".join(str(a.name) for a in arrays)
        if names == "band_data":
            names = "band 1"
        unit, _, assumed = unit_factor(arrays[0], src, kind, field)
        whence = "assumed" if assumed else ("scenario units" if src.units else "file tag")
        extra = {d: n for d, n in arrays[0].sizes.items() if n > 1 and d not in _SPATIAL}
    text = f"{path.name}: {names} in {unit} ({whence}), read as {BASE_UNITS[kind]}"
    if extra:
        steps = ", ".join(f"{n} {d} steps" for d, n in extra.items())
        worst = "minimum" if kind == "visibility" else "maximum"
        text += f"; {steps}, the {worst} over them taken per cell"
    return text


_SPATIAL = {"x", "y", "lat", "lon", "latitude", "longitude"}


def proportion_warnings(s: sc.Scenario, extremes: dict[str, tuple[float, float]]) -> list[str]:
    """Settings out of proportion to the scene: S (Eq. 25) or the approach radius above
    :data:`SCALE_SHARE` of the airspace radius, a band (Eq. 28) the pitch limit (Eq. 26) cannot
    climb through within the scene, a ceiling that empties the band over the highest ground,
    a band much wider than the terrain's relief, a safety distance below the grid cell."""
    u, radius_m = s.uav, s.airspace.radius_km * 1e3
    out = []
    share = f"{SCALE_SHARE:.0%} of the {radius_m:.0f} m airspace radius"
    if u.safety_distance_m > SCALE_SHARE * radius_m:
        out.append(
            f"uav.safety_distance_m {u.safety_distance_m:g} m is more than {share}: "
            "gaps between obstacles narrower than twice it are closed (--safety-distance-m)"
        )
    climb = (u.altitude_max_m - u.altitude_min_m) / math.tan(math.radians(u.max_pitch_deg))
    approach = climb if u.approach_radius_m is None else u.approach_radius_m
    if approach > SCALE_SHARE * radius_m:
        out.append(
            f"approach radius {approach:.0f} m (uav.approach_radius_m"
            f"{'' if u.approach_radius_m is not None else ', from band / tan(pitch)'}) is "
            f"more than {share} (--approach-radius-m, or a narrower band)"
        )
    if climb > radius_m:
        out.append(
            f"the {u.altitude_min_m:g}-{u.altitude_max_m:g} m band takes {climb:.0f} m "
            f"to climb through at {u.max_pitch_deg:g} deg, more than the airspace radius "
            "(--altitude-max-m)"
        )
    if "elevation" in extremes:
        low, high = extremes["elevation"]
        if high + u.altitude_min_m > u.ceiling_m:
            out.append(
                f"terrain peaks at {high:.0f} m: with altitude_min_m "
                f"{u.altitude_min_m:g} m the {u.ceiling_m:g} m ceiling leaves no band over "
                "it (--ceiling-m)"
            )
        relief = high - low
        width = u.altitude_max_m - u.altitude_min_m
        if width > 10 * max(relief, u.altitude_min_m):
            out.append(
                f"the band is {width:.0f} m wide over terrain of {relief:.0f} m relief: "
                "routes may climb far above the ground for nothing (--altitude-max-m)"
            )
    cell_m = s.environment.resolution_km * 1e3
    if u.safety_distance_m < 0.5 * cell_m:
        out.append(
            f"uav.safety_distance_m {u.safety_distance_m:g} m is below half the "
            f"{cell_m:.0f} m grid cell: raster obstacles are resolved more coarsely "
            "(--resolution-km)"
        )
    return out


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
) -> None:
    """Write a scenario TOML to stdout: `vastpath scenario new --target ... > my.toml`."""
    from vastpath.env.io import DEFAULTS, DataWarning
    from vastpath.missions.mission import parse_latlon

    uav = {"altitude_min_m": altitude_min_m, "altitude_max_m": altitude_max_m,
           "ceiling_m": ceiling_m, "max_pitch_deg": max_pitch_deg, "max_yaw_deg": max_yaw_deg,
           "safety_distance_m": safety_distance_m, "approach_radius_m": approach_radius_m,
           "cruise_speed_ms": cruise_speed_ms}  # fmt: skip
    units = {k: v for k, v in (("elevation", dem_units), ("wind", wind_units),
                               ("visibility", visibility_units)) if v is not None}  # fmt: skip
    try:
        s = new_scenario(
            parse_latlon(target, "--target"),
            parse_latlon(start, "--start"),
            dem,
            wind,
            visibility,
            name,
            radius_km,
            resolution_km,
            vehicle,
            uav,
            {"start_agl_m": start_agl_m, "target_agl_m": target_agl_m},
            units,
        )
    except InputError as err:
        raise InputError(_option_of(err.field, err.problem), err.problem) from None
    with warnings.catch_warnings(record=True) as caught, console.status("reading the rasters"):
        warnings.simplefilter("always", DataWarning)
        try:
            extremes = check_scenario(s)
        except InputError as err:
            raise InputError(_option_of(err.field, err.problem), err.problem) from None
        read = {k: describe_field(getattr(s.environment, k), k) for k in extremes}
    for w in caught:
        console.print(f"[yellow]warning:[/] {escape(str(w.message))}", highlight=False,
                      soft_wrap=True)  # fmt: skip
    for kind, path in (("visibility", visibility), ("wind", wind)):
        if path is None:
            console.print(
                f"[yellow]warning:[/] no --{kind}: {kind} is the constant {DEFAULTS[kind]:g} "
                f"{'km' if kind == 'visibility' else 'm/s'}",
                highlight=False,
            )
    unit = {"elevation": "m", "visibility": "km", "wind": "m/s"}
    for kind, (lo, hi) in extremes.items():
        line = f"read {kind}: {read[kind]}; over the airspace {lo:.4g} to {hi:.4g} {unit[kind]}"
        console.print(escape(line), highlight=False, soft_wrap=True)
    u = s.uav
    console.print(
        f"vehicle {vehicle}: band {u.altitude_min_m:g}-{u.altitude_max_m:g} m above ground, "
        f"ceiling {u.ceiling_m:g} m, pitch {u.max_pitch_deg:g} deg, yaw {u.max_yaw_deg:g} deg, "
        f"S {u.safety_distance_m:g} m"
        + ("" if safety_distance_m is not None
           or u.safety_distance_m == VEHICLES[vehicle]["safety_distance_m"]
           else f" (the profile's {VEHICLES[vehicle]['safety_distance_m']:g} m capped at "
                f"{DEFAULT_SAFETY_SHARE:.0%} of the radius)"),
        highlight=False, soft_wrap=True,
    )  # fmt: skip
    for text in proportion_warnings(s, extremes):
        console.print(f"[yellow]warning:[/] {escape(text)}", highlight=False, soft_wrap=True)
    threshold = s.obstacles.elevation_m
    if extremes["elevation"][1] <= threshold:
        console.print(
            f"[yellow]note:[/] terrain peaks at {extremes['elevation'][1]:.0f} m, below the "
            f"{threshold:g} m obstacle threshold: obstacles come from weather only "
            "(set obstacles.elevation_m to make high ground an obstacle)",
            highlight=False,
            soft_wrap=True,
        )
    typer.echo(s.to_toml(), nl=False)


_OPTIONS = {
    **{f"uav.{k}": "--" + k.replace("_", "-") for k in VEHICLES[DEFAULT_VEHICLE]},
    "uav.approach_radius_m": "--approach-radius-m",
    "airspace.start_agl_m": "--start-agl-m",
    "airspace.target_agl_m": "--target-agl-m",
    "environment.elevation.units": "--dem-units",
    "environment.wind.units": "--wind-units",
    "environment.visibility.units": "--visibility-units",
}


def _option_of(field: str, problem: str = "") -> str:
    """The command-line option that sets a scenario field (else the field); a raster's unit
    problem (``environment.wind``: ``units ...``) names its ``--...-units`` option."""
    if problem.startswith("units") and f"{field}.units" in _OPTIONS:
        return _OPTIONS[f"{field}.units"]
    return _OPTIONS.get(field, field)
