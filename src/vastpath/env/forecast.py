"""Forecast-aware weather: each ring reads the forecast valid when the UAV is expected there.

:mod:`vastpath.env.io` reduces a weather file with a time axis to its worst case over all
times. With a ``[forecast]`` table in the scenario this module keeps the time axis instead:

1. the rings come from the layer-1 decomposition of the worst-case environment (Sec. 3.2.1);
2. the UAV leaves the start at ``forecast.departure`` (default: the file's first time) and
   flies at ``uav.cruise_speed_ms`` (a flight outside the forecast's times is refused,
   :func:`check_coverage`); on the straight line to the target it is at distance
   ``rho`` from the target at ``t(rho) = (d0 - rho) / v`` (d0: the start's distance), so it
   is in ring ``[a, b)`` during ``[t(min(b, d0)), t(min(a, d0))]`` (:func:`ring_intervals`);
3. forecast step ``k`` at valid time ``T_k`` holds from ``T_k`` until ``T_{k+1}`` (the first
   also before ``T_0``, the last for ever after); a ring takes the steps whose validity
   overlaps its interval (:func:`steps_for`) and, if several, their worst case per cell
   (minimum visibility, maximum wind), as io does over the whole axis; a wind of u / v
   components blows, in each cell, from where the wind of that worst step blows from;
4. the cells of each ring get their ring's values, and the obstacle factor follows.

The straight line is the shortest route, so the times are the earliest the UAV can be in
each ring; a route longer by a factor f arrives later by f. Only :mod:`vastpath.env.io`'s
public functions are used to read and resample the file: each time step is written to a
one-step NetCDF copy and read with :func:`~vastpath.env.io.read_field`.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from vastpath.env.build import build_dataset, environment_dataset, wind_from_deg
from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.scenario import RasterField, Scenario

WEATHER = ("visibility", "wind")


@dataclass(frozen=True)
class TimeSlices:
    """One weather field at every forecast time on the local grid: ``valid`` (T,) datetime64,
    ``values`` (T, ny, nx) in the base unit; for a wind of u / v components, ``wind_from``
    (T, ny, nx) where it blows from (deg, :func:`vastpath.env.io.read_wind_direction`)."""

    valid: np.ndarray
    values: np.ndarray
    wind_from: np.ndarray | None = None


def ring_intervals(edges_km: np.ndarray, start_km: float, speed_ms: float) -> np.ndarray:
    """``(n_rings, 2)`` seconds after departure when the UAV is in each ring (straight line
    at ``speed_ms`` from ``start_km`` away from the target); rings beyond the start: 0."""
    edges = np.minimum(np.asarray(edges_km, dtype=float), start_km)
    t = (start_km - edges) * 1e3 / speed_ms  # time at each edge
    return np.stack([t[1:], t[:-1]], axis=-1)


def steps_for(offsets_s: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Indices of the forecast steps (valid ``offsets_s`` seconds after departure, ascending)
    whose validity ``[T_k, T_{k+1})`` overlaps ``[t0, t1]``."""
    offsets = np.asarray(offsets_s, dtype=float)
    first = max(int(np.searchsorted(offsets, t0, side="right")) - 1, 0)
    last = max(int(np.searchsorted(offsets, t1, side="right")) - 1, 0)
    return np.arange(first, last + 1)


def time_axis(ds: xr.Dataset) -> tuple[str, np.ndarray] | None:
    """The dimension of ``ds`` that holds more than one forecast time and the valid times
    along it (a datetime coordinate, or GRIB's ``step`` with its ``valid_time``)."""
    for d in ds.dims:
        if ds.sizes[d] < 2 or d not in ds.coords:
            continue
        c = ds[d]
        if np.issubdtype(c.dtype, np.datetime64):
            return str(d), np.asarray(c.values, dtype="datetime64[s]")
        if np.issubdtype(c.dtype, np.timedelta64) and "valid_time" in ds.coords:
            vt = ds["valid_time"]
            if vt.dims == (d,):
                return str(d), np.asarray(vt.values, dtype="datetime64[s]")
    return None


def read_slices(
    src: RasterField, kind: str, x_km: np.ndarray, y_km: np.ndarray, frame: Frame
) -> TimeSlices | None:
    """Every time step of a weather file on the local grid, each read by
    :func:`vastpath.env.io.read_field` (its sampling, units, coverage and gap rules) from a
    one-step copy of the file; None when the file has no time axis or lacks the field."""
    from vastpath.env import io

    field = f"environment.{kind}"
    with io.open_raster(Path(src.path), field) as ds:
        if io.select(ds, src, kind, field) is None:
            return None
        axis = time_axis(ds)
        if axis is None:
            return None
        tdim, valid = axis
        out, directions = [], []
        with tempfile.TemporaryDirectory(prefix="vastpath-forecast-") as tmp:
            for k in range(ds.sizes[tdim]):
                step = ds.isel({tdim: k}).load()
                for v in step.variables.values():
                    v.encoding = {}
                path = Path(tmp) / f"step{k}.nc"
                step.to_netcdf(path, engine="h5netcdf")
                one = src.model_copy(update={"path": path})
                out.append(np.asarray(io.read_field(one, kind, x_km, y_km, frame), dtype=float))
                if kind == "wind":
                    directions.append(io.read_wind_direction(one, x_km, y_km, frame))
    order = np.argsort(valid, kind="stable")
    wind_from = None
    if directions and directions[0] is not None:
        wind_from = np.stack(directions)[order]
    return TimeSlices(valid[order], np.stack(out)[order], wind_from)


def check_coverage(valid: np.ndarray, departure: np.datetime64, flight_s: float) -> None:
    """Refuse a flight ``[departure, departure + flight_s]`` outside the forecast: before the
    first valid time, or past the last step's validity (the last spacing after it)."""
    valid = np.asarray(valid, dtype="datetime64[s]")
    end = valid[-1] + (valid[-1] - valid[-2])
    arrival = departure + np.timedelta64(int(np.ceil(flight_s)), "s")
    if departure < valid[0] or arrival > end:
        raise InputError(
            "forecast.departure",
            f"the flight {departure} .. {arrival} is not covered by the forecast, valid "
            f"{valid[0]} .. {end}",
        )


def compose(
    slices: TimeSlices,
    kind: str,
    x_km: np.ndarray,
    y_km: np.ndarray,
    edges_km: np.ndarray,
    intervals_s: np.ndarray,
    departure: np.datetime64,
) -> tuple[np.ndarray, list[list[int]], np.ndarray | None]:
    """The field whose ring ``r`` cells hold the worst case over the steps valid during
    ``intervals_s[r]``, those steps per ring, and (a wind with directions) where the wind of
    each cell's worst step blows from."""
    offsets = (slices.valid - departure).astype("timedelta64[s]").astype(float)
    rho = np.hypot(x_km[None, :], y_km[:, None])
    ring = np.clip(np.searchsorted(edges_km[1:-1], rho, side="right"), 0, len(edges_km) - 2)
    reduce = np.min if kind == "visibility" else np.max
    pick = np.argmin if kind == "visibility" else np.argmax
    out = np.empty(rho.shape)
    wind_from = None if slices.wind_from is None else np.empty(rho.shape)
    chosen = []
    for r, (t0, t1) in enumerate(intervals_s):
        steps = steps_for(offsets, float(t0), float(t1))
        chosen.append([int(k) for k in steps])
        cells = ring == r
        out[cells] = reduce(slices.values[steps][:, cells], axis=0)
        if wind_from is not None:
            worst = steps[pick(slices.values[steps][:, cells], axis=0)]
            wind_from[cells] = np.take_along_axis(slices.wind_from[:, cells], worst[None], 0)[0]
    return out, chosen, wind_from


def forecast_dataset(scenario: Scenario) -> xr.Dataset:
    """The environment of ``scenario`` with its time-dependent weather read per ring (see the
    module docstring); ``attrs["forecast"]`` records, as JSON, the departure, the speed, the
    ring edges, their time intervals and the steps each ring used."""
    from vastpath.layer1.decomposition import build_map

    if scenario.forecast is None:
        return build_dataset(scenario)
    speed = scenario.uav.cruise_speed_ms
    if speed is None:
        raise InputError("uav.cruise_speed_ms", "forecast mode needs the UAV's cruise speed")
    worst = build_dataset(scenario)
    frame = None
    if "target_lat" in worst.attrs:
        frame = Frame(float(worst.attrs["target_lat"]), float(worst.attrs["target_lon"]))
    x, y = worst["x"].values, worst["y"].values
    read: dict[str, TimeSlices] = {}
    for kind in WEATHER:
        src = getattr(scenario.environment, kind)
        if isinstance(src, RasterField) and frame is not None:
            slices = read_slices(src, kind, x, y, frame)
            if slices is not None:
                read[kind] = slices
    if not read:
        raise InputError("forecast", "no weather source of the scenario has a time axis")
    edges = build_map(worst, scenario).edges_km
    start = float(np.hypot(worst.attrs["start_x_km"], worst.attrs["start_y_km"]))
    intervals = ring_intervals(edges, start, speed)
    first = min(s.valid[0] for s in read.values())
    dep = scenario.forecast.departure
    departure = first if dep is None else np.datetime64(dep, "s")
    for slices in read.values():
        check_coverage(slices.valid, departure, float(intervals.max(initial=0.0)))
    grids = {k: worst[k].values for k in ("elevation", *WEATHER)}
    record: dict[str, object] = {
        "departure": str(departure), "cruise_speed_ms": speed, "edges_km": edges.tolist(),
        "intervals_s": intervals.tolist(),
    }  # fmt: skip
    wind_from = wind_from_deg(worst)
    for kind, slices in read.items():
        grids[kind], chosen, step_from = compose(slices, kind, x, y, edges, intervals, departure)
        wind_from = wind_from if step_from is None else step_from
        record[f"{kind}_steps"] = chosen
        record[f"{kind}_valid"] = [str(v) for v in slices.valid]
    attrs = {"resolution_km": float(worst.attrs["resolution_km"]),
             "scenario": scenario.name, "forecast": json.dumps(record)}  # fmt: skip
    for key in ("target_lat", "target_lon"):
        if key in worst.attrs:
            attrs[key] = worst.attrs[key]
    start_xy = (float(worst.attrs["start_x_km"]), float(worst.attrs["start_y_km"]))
    return environment_dataset(x, y, grids, scenario.obstacles, start_xy,
                               float(worst.attrs["radius_km"]), attrs,
                               wind_from=wind_from)  # fmt: skip
