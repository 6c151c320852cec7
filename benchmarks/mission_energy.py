"""Time, energy and wind along a 100+ km mission on the bundled DEM, with a forecast wind file.

    .venv/bin/python benchmarks/mission_energy.py [--wind-ms 12] [--usable-wh 9000]

The mission crosses Vancouver Island from the west coast to Nanaimo (the bundled Salish DEM,
``salish``'s target, a start 110 km west of it). A forecast wind file is written for it (u10 /
v10 on a lat/lon grid, three hourly steps, CF units), once blowing from the east (a head wind)
and once from the west (a tail wind), and the scenario reads it in forecast mode
(``[forecast]``, ``uav.cruise_speed_ms``). Printed for each: the status, every leg's ground speed,
heading, time and energy, the totals and the energy left, the endurance violations.
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr

import vastpath
from vastpath import scenario as sc


def wind_file(path: Path, from_deg: float, speed_ms: float) -> Path:
    """Three hourly steps of a uniform wind blowing from ``from_deg`` (clockwise from north)."""
    lat = np.arange(50.0, 47.99, -0.05)
    lon = np.arange(-126.0, -121.99, 0.05)
    to = np.radians(from_deg + 180.0)
    u = np.full((3, len(lat), len(lon)), speed_ms * np.sin(to))
    v = np.full((3, len(lat), len(lon)), speed_ms * np.cos(to))
    times = np.datetime64("2026-12-24T06:00", "s") + np.arange(3) * np.timedelta64(1, "h")
    ds = xr.Dataset(
        {"u10": (("time", "latitude", "longitude"), u, {"units": "m s-1"}),
         "v10": (("time", "latitude", "longitude"), v, {"units": "m s-1"})},
        coords={"time": times, "latitude": ("latitude", lat, {"units": "degrees_north"}),
                "longitude": ("longitude", lon, {"units": "degrees_east"})},
    )  # fmt: skip
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def mission(wind: Path, usable_wh: float) -> sc.Scenario:
    d = sc.builtin("salish").model_dump(mode="json", exclude_none=True)
    d["name"] = "island crossing"
    d["airspace"] = {"target_latlon": [49.165, -123.94], "start_latlon": [49.05, -125.45],
                     "radius_km": 115.0}  # fmt: skip
    d["environment"]["elevation"]["path"] = str(
        Path(vastpath.__file__).parent / "data" / "salish_sea_topobathy.tif")
    d["environment"]["resolution_km"] = 1.0
    d["environment"]["wind"] = {"source": "file", "path": str(wind)}
    d["uav"] |= {"cruise_speed_ms": 22.0, "profile": "fixed-wing", "mass_kg": 25.0,
                 "usable_energy_wh": usable_wh, "reserve_fraction": 0.2}  # fmt: skip
    d["forecast"] = {}
    d["planner"]["route"]["iterations"] = 60
    return sc.from_dict(d)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wind-ms", type=float, default=12.0)
    ap.add_argument("--usable-wh", type=float, default=2000.0)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        for label, from_deg in (("head wind (from the east)", 90.0),
                                ("tail wind (from the west)", 270.0)):  # fmt: skip
            path = wind_file(Path(tmp) / f"wind{int(from_deg)}.nc", from_deg, args.wind_ms)
            result = vastpath.plan(mission(path, args.usable_wh), seed=0)
            flight = result.to_json_dict()["flight"]
            total = flight["total"]
            print(f"{label}: {result.status}; {result.metrics['L_km']:.1f} km, "
                  f"{total['time_s'] / 3600:.2f} h, {total['energy_wh']:.0f} Wh, "
                  f"{total['reserve_wh']:.0f} Wh left of {args.usable_wh:.0f}")
            for i, leg in enumerate(flight["legs"]):
                print(f"  leg {i:2d}: ground {leg['ground_speed_ms']:5.1f} m/s, heading "
                      f"{leg['heading_deg']:5.1f} deg, {leg['time_s'] / 60:6.1f} min, "
                      f"{leg['energy_wh']:6.1f} Wh")
            for v in result.violations:
                print(f"  violation: {v}")


if __name__ == "__main__":
    main()
