"""The checks of ``vastpath scenario new`` before it writes: every raster read on a coarse
grid, what was read of it, and settings out of proportion to the scene."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from vastpath import scenario as sc

PROBE_CELLS = 101
"""Grid cells across the airspace of the coverage / terrain check run before writing."""

SCALE_SHARE = 0.1
"""A safety distance or approach radius above this share of the airspace radius is out of
proportion to the scene (``scenario new`` warns)."""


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


MAX_RISE_PIXELS = 4_000_000
"""Most DEM samples the neighbour-difference check reads (a larger window is strided)."""


def dem_warnings(s: sc.Scenario) -> list[str]:
    """A DEM coarser than the planning grid, or whose neighbouring samples over the airspace
    differ by more than the band floor (``uav.altitude_min_m``: the ground between samples is
    then unknown to about the height the route keeps above it); the numbers said, each naming
    the scenario fields. Nothing for a synthetic DEM."""
    src = s.environment.elevation
    if not isinstance(src, sc.RasterField) or s.airspace.target_latlon is None:
        return []
    from pyproj import Geod, Transformer

    from vastpath.env.frame import Frame
    from vastpath.env.io import open_raster, raster_crs, reading, select, spatial_dims
    from vastpath.env.io.grid import horizontal

    field, path = "environment.elevation", Path(src.path)
    lat0, lon0 = s.airspace.target_latlon
    with reading(path, field), open_raster(path, field) as ds:
        (da,) = select(ds, src, "elevation", field)[:1]
        xdim, ydim = spatial_dims(da, path, field)
        crs = horizontal(raster_crs(da, path, field))
        to_dem = Transformer.from_crs("EPSG:4326", crs, always_xy=True)
        to_geo = Transformer.from_crs(crs, "EPSG:4326", always_xy=True)
        xs, ys = da[xdim].values.astype(float), da[ydim].values.astype(float)
        dx, dy = xs[1] - xs[0], ys[1] - ys[0]
        x0, y0 = to_dem.transform(lon0, lat0)
        lon, lat = to_geo.transform([x0, x0 + dx, x0], [y0, y0, y0 + dy])
        geod = Geod(ellps="WGS84")
        cell_km = [geod.inv(lon[0], lat[0], lon[k], lat[k])[2] / 1e3 for k in (1, 2)]
        # the DEM window over the airspace: its bounding box in the DEM's CRS
        frame, r = Frame(lat0, lon0), s.airspace.radius_km
        ring = np.linspace(0, 2 * np.pi, 73)
        blat, blon = frame.to_latlon(r * np.cos(ring), r * np.sin(ring))
        bx, by = to_dem.transform(blon, blat)
        ix = np.flatnonzero((xs >= np.min(bx)) & (xs <= np.max(bx)))
        iy = np.flatnonzero((ys >= np.min(by)) & (ys <= np.max(by)))
        rise = None
        if len(ix) >= 2 and len(iy) >= 2:
            window = da.isel({xdim: slice(ix[0], ix[-1] + 1), ydim: slice(iy[0], iy[-1] + 1)})
            window = window.squeeze(drop=True) if window.ndim > 2 else window
            stride = max(1, int(np.ceil(np.sqrt(window.size / MAX_RISE_PIXELS))))
            z = np.asarray(window.values[::stride, ::stride], dtype=float)
            steps = [np.abs(np.diff(z, axis=a)) for a in (0, 1)]
            rise = max(float(np.nanmax(v)) if np.isfinite(v).any() else 0.0 for v in steps)
    out = []
    grid_km = s.environment.resolution_km
    coarse = max(cell_km)
    if coarse > grid_km:
        out.append(
            f"environment.elevation: the DEM's cells are {cell_km[0]:.3g} x {cell_km[1]:.3g} km "
            f"at the target, coarser than the {grid_km:g} km planning grid "
            "(environment.resolution_km): the terrain is interpolated between samples"
        )
    floor = s.uav.altitude_min_m
    if rise is not None and rise > floor:
        out.append(
            f"environment.elevation: neighbouring DEM samples ({coarse:.3g} km apart) differ "
            f"by up to {rise:.0f} m over the airspace, more than the band floor "
            f"uav.altitude_min_m {floor:g} m: the ground between samples is known no better "
            "than the height the route keeps above it (a finer DEM, or a higher floor)"
        )
    return out
