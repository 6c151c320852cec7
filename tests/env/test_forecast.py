"""Forecast mode: ring times, the step each ring reads (hand-computed), a moving front."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.env.build import build_dataset
from vastpath.env.ends import require_open_ends
from vastpath.env.forecast import forecast_dataset, ring_intervals, steps_for
from vastpath.env.frame import Frame
from vastpath.errors import InputError, PlanInfeasible
from vastpath.pipeline import plan, prepare_environment

HOUR = 3600.0
TARGET = (30.0, 90.0)
START_KM = float(np.hypot(-90.0, 20.0))  # 92.20 km


def test_ring_intervals_by_hand() -> None:
    """Start 90 km out at 25 km/h: 1.2 h per 30 km ring; the ring beyond the start from 0."""
    t = ring_intervals(np.array([0.0, 30.0, 60.0, 95.0]), 90.0, 25 / 3.6) / HOUR
    np.testing.assert_allclose(t, [[2.4, 3.6], [1.2, 2.4], [0.0, 1.2]], atol=1e-12)


@pytest.mark.parametrize(
    ("t0", "t1", "steps"),
    [
        (0.0, 1.2, [0, 1]),  # outer ring: steps valid 0-1 h and 1-2 h
        (1.2, 2.4, [1, 2]),
        (2.4, 3.6, [2, 3]),
        (3.2, 9.0, [3]),  # past the last step: the last
        (-1.0, -0.5, [0]),  # before the first: the first
        (2.0, 2.0, [2]),  # on a step's valid time: that step
    ],
)
def test_steps_valid_during_an_interval(t0, t1, steps) -> None:
    offsets = np.array([0.0, 1.0, 2.0, 3.0]) * HOUR
    assert steps_for(offsets, t0 * HOUR, t1 * HOUR).tolist() == steps


def weather_file(path: Path, fog_steps: tuple[int, ...]) -> Path:
    """Visibility at 4 hourly steps: 20 - k km, and 0.3 km within 25 km of the target at
    ``fog_steps``, on a lat/lon grid around the small scenario's airspace."""
    lon = np.arange(88.5, 91.5, 0.05)
    lat = np.arange(31.25, 28.75, -0.05)
    glon, glat = np.meshgrid(lon, lat)
    x, y = Frame(*TARGET).from_latlon(glat, glon)
    near = np.hypot(x, y) < 25.0
    vis = np.stack([np.where(near & (k in fog_steps), 0.3, 20.0 - k) for k in range(4)])
    times = np.datetime64("2026-05-01T06:00", "s") + np.arange(4) * np.timedelta64(1, "h")
    ds = xr.Dataset(
        {"visibility": (("time", "latitude", "longitude"), vis, {"units": "km"})},
        coords={"time": times, "latitude": ("latitude", lat, {"units": "degrees_north"}),
                "longitude": ("longitude", lon, {"units": "degrees_east"})},
    )  # fmt: skip
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def scene(path: Path, speed_kmh: float | None, departure: str | None = None) -> sc.Scenario:
    d = small_scenario(target_latlon=list(TARGET)).model_dump(mode="json", exclude_none=True)
    d["environment"]["visibility"] = {"source": "file", "path": str(path)}
    if speed_kmh is not None:
        d["uav"]["cruise_speed_ms"] = speed_kmh / 3.6
        d["forecast"] = {} if departure is None else {"departure": departure}
    return sc.from_dict(d)


def test_each_ring_reads_the_step_valid_when_the_uav_is_there(tmp_path) -> None:
    """92.2 km at 36.88 km/h takes 2.5 h: the target's ring ends in step 2 (valid 2-3 h)."""
    path = weather_file(tmp_path / "vis.nc", fog_steps=())
    speed = START_KM / 2.5  # km/h
    ds = forecast_dataset(scene(path, speed))
    rec = json.loads(ds.attrs["forecast"])
    assert rec["visibility_steps"][0][-1] == 2  # the innermost ring's last step
    assert rec["intervals_s"][0][1] == pytest.approx(2.5 * HOUR)
    centre = ds["visibility"].sel(x=0.0, y=0.0, method="nearest").item()
    assert centre == pytest.approx(18.0)  # worst (least) over its steps: 20 - 2
    edges = np.asarray(rec["edges_km"])
    for r, (_t0, t1) in enumerate(rec["intervals_s"]):  # by hand: 20 - floor(t1)
        rho = np.hypot(*np.meshgrid(ds["x"].values, ds["y"].values))
        cells = (rho >= edges[r]) & (rho < edges[r + 1])
        expected = 20.0 - min(3, int(np.floor(t1 / HOUR + 1e-9)))
        np.testing.assert_allclose(ds["visibility"].values[cells], expected, atol=1e-6)
    later = forecast_dataset(scene(path, speed, departure="2026-05-01T07:00"))
    assert later["visibility"].sel(x=0.0, y=0.0, method="nearest").item() == pytest.approx(17.0)
    worst = build_dataset(scene(path, None))
    assert worst["visibility"].sel(x=0.0, y=0.0, method="nearest").item() == pytest.approx(17.0)


def test_a_front_gone_before_the_uav_arrives_is_no_obstacle(tmp_path) -> None:
    """Fog around the target in the first hour only: worst case closes it, forecast mode not
    (the UAV reaches 25 km from the target after 1.8 h at 36.88 km/h)."""
    path = weather_file(tmp_path / "front.nc", fog_steps=(0,))
    speed = START_KM / 2.5
    forecast = forecast_dataset(scene(path, speed))
    worst = build_dataset(scene(path, None))
    rho = np.hypot(*np.meshgrid(forecast["x"].values, forecast["y"].values))
    near = rho < 20.0
    assert worst["obstacle"].values[near].all()
    assert not forecast["obstacle"].values[near].any()
    rec = json.loads(forecast.attrs["forecast"])
    assert 0 not in rec["visibility_steps"][0]
    with pytest.raises(PlanInfeasible, match=r"^the target lies inside obstacle"):  # worst case
        require_open_ends(prepare_environment(scene(path, None), worst))  # it is in the fog
    s = scene(path, speed)
    result = plan(s, rng=0, environment=prepare_environment(s, forecast))
    assert result.status == "safe", result.status_reason


def test_forecast_mode_needs_a_cruise_speed_and_a_time_axis(tmp_path) -> None:
    path = weather_file(tmp_path / "vis.nc", fog_steps=())
    s = scene(path, 30.0)
    s = s.model_copy(update={"uav": s.uav.model_copy(update={"cruise_speed_ms": None})})
    with pytest.raises(InputError, match="cruise_speed_ms"):
        forecast_dataset(s)
    plain = small_scenario().model_copy(update={"forecast": sc.Forecast()})
    plain = plain.model_copy(update={"uav": plain.uav.model_copy(update={"cruise_speed_ms": 9.0})})
    with pytest.raises(InputError, match="time axis"):
        forecast_dataset(plain)


def wind_file(path: Path) -> Path:
    """u / v at 4 hourly steps: step k blows from 90 k deg at 5 + k m/s (the last step of a
    ring is its worst), on the grid of :func:`weather_file`."""
    lon = np.arange(88.5, 91.5, 0.05)
    lat = np.arange(31.25, 28.75, -0.05)
    theta = np.radians(90.0 * np.arange(4))[:, None, None]
    speed = (5.0 + np.arange(4))[:, None, None] + np.zeros((4, len(lat), len(lon)))
    times = np.datetime64("2026-05-01T06:00", "s") + np.arange(4) * np.timedelta64(1, "h")
    dims = ("time", "latitude", "longitude")
    ds = xr.Dataset(
        {"u10": (dims, -speed * np.sin(theta), {"units": "m s-1"}),
         "v10": (dims, -speed * np.cos(theta), {"units": "m s-1"})},
        coords={"time": times, "latitude": ("latitude", lat, {"units": "degrees_north"}),
                "longitude": ("longitude", lon, {"units": "degrees_east"})},
    )  # fmt: skip
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def test_each_ring_blows_from_the_direction_of_its_worst_step(tmp_path) -> None:
    """Ring r's worst step is its last, floor(t1 / 1 h): its wind blows from 90 deg times
    that step, turned by the grid's convergence (pyproj), at the step's speed."""
    import pyproj

    from vastpath.env.build import wind_from_deg

    s = scene(weather_file(tmp_path / "vis.nc", fog_steps=()), START_KM / 2.5)
    d = s.model_dump(mode="json", exclude_none=True)
    d["environment"]["wind"] = {"source": "file", "path": str(wind_file(tmp_path / "uv.nc"))}
    ds = forecast_dataset(sc.from_dict(d))
    rec = json.loads(ds.attrs["forecast"])
    gx, gy = np.meshgrid(ds["x"].values, ds["y"].values)
    frame = Frame(*TARGET)
    lat, lon = frame.to_latlon(gx, gy)
    turn = -pyproj.Proj(frame.crs).get_factors(lon, lat).meridian_convergence
    theta, rho, edges = wind_from_deg(ds), np.hypot(gx, gy), np.asarray(rec["edges_km"])
    for r, (_t0, t1) in enumerate(rec["intervals_s"]):
        cells = (rho >= edges[r]) & (rho < edges[r + 1])
        step = min(3, int(np.floor(t1 / HOUR + 1e-9)))
        np.testing.assert_allclose(ds["wind"].values[cells], 5.0 + step, atol=1e-6)
        off = (theta[cells] - 90.0 * step - turn[cells] + 180.0) % 360.0 - 180.0
        np.testing.assert_allclose(off, 0.0, atol=1e-4)
