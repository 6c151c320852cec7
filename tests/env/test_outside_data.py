"""A DEM that covers only part of the airspace: the rest is no-fly, and the route avoids it."""

import itertools

import numpy as np
from tests.helpers.rasters import geotiff, lonlat_grid

from vastpath import scenario as sc
from vastpath.env.frame import Frame
from vastpath.pipeline import plan

SOUTH_EDGE = 48.93  # the DEM stops ~7.8 km south of the start-target line


WEATHER = {"source": "synthetic", "mean": 10.0, "std": 0.0, "correlation_km": 5.0}


def dem_scenario(name: str, dem, start_latlon, radius_km: float, resolution_km: float,
                 rings_km: tuple[float, float], iterations: int) -> sc.Scenario:  # fmt: skip
    """A scenario around the target (49, -124) on the GeoTIFF ``dem``, calm weather, small
    planner budgets."""
    return sc.from_dict({
        "name": name,
        "airspace": {"target_latlon": [49.0, -124.0], "start_latlon": start_latlon,
                     "radius_km": radius_km},
        "environment": {"resolution_km": resolution_km,
                        "elevation": {"source": "file", "path": str(dem)},
                        "visibility": WEATHER, "wind": WEATHER | {"mean": 5.0}},
        "decomposition": {"sectors": [8, 16], "min_ring_km": rings_km[0],
                          "max_ring_km": rings_km[1]},
        "planner": {"heading": {"ants": 10, "iterations": 10},
                    "route": {"population": 12, "iterations": iterations}},
    })  # fmt: skip


def scene(tmp_path) -> sc.Scenario:
    lon, lat = lonlat_grid(-124.6, -123.4, SOUTH_EDGE, 49.4, 0.005)
    hills = 300.0 + 200.0 * np.sin(lon[None, :] * 40.0) * np.cos(lat[:, None] * 30.0)
    dem = geotiff(tmp_path / "north.tif", hills, west=-124.6, north=49.4, step=0.005, units="m")
    return dem_scenario("partial-dem", dem, [49.0, -124.4], 32.0, 0.5, (5.0, 10.0), 40)


def test_cells_outside_the_dem_are_no_fly_and_the_route_keeps_out(tmp_path):
    res = plan(scene(tmp_path), "two-layer", rng=2)
    ds = res.dataset
    frame = Frame(49.0, -124.0)
    x, y = np.meshgrid(ds["x"].values, ds["y"].values)
    lat, _ = frame.to_latlon(x, y)
    in_disc = np.hypot(x, y) <= 32.0  # the airspace
    outside = ds["no_data"].values
    assert outside[in_disc & (lat < SOUTH_EDGE - 0.01)].all()  # well south of the DEM
    assert not outside[in_disc & (lat > SOUTH_EDGE + 0.01)].any()  # well inside it
    assert ds["obstacle"].values[outside].all()  # layer 1's map sees them as obstacle cells
    assert "no-data" not in set(res.env.cylinders.cause)  # layer 2 checks them as cells
    assert not res.env.coverage.covered[outside].any()
    assert res.status == "safe", res.status_reason
    route_lat, _ = frame.to_latlon(res.route[:, 0], res.route[:, 1])
    assert route_lat.min() > SOUTH_EDGE


def small_disc(tmp_path) -> sc.Scenario:
    """A 5 km airspace on a 0.1 km grid whose DEM (55 m pixels) stops 1.1 km south of the
    target: the uncovered cells form one region wider than the disc."""
    lon, lat = lonlat_grid(-124.08, -123.92, 48.99, 49.05, 0.0005)
    hills = 200.0 + 80.0 * np.sin(lon[None, :] * 300.0) * np.cos(lat[:, None] * 200.0)
    dem = geotiff(tmp_path / "dem.tif", hills, west=-124.08, north=49.05, step=0.0005, units="m")
    return dem_scenario("partial-dem-5km", dem, [49.01, -124.06], 5.0, 0.1, (1.0, 2.0), 30)


def test_a_disc_past_the_dem_plans_over_the_covered_part(tmp_path):
    # once, every uncovered cell became one cylinder of radius 5.27 km over the whole disc:
    # "target lies inside an obstacle (no-data cylinder ...)", exit 2
    res = plan(small_disc(tmp_path), "two-layer", rng=0)
    assert res.env.coverage is not None and not res.env.coverage.covered.all()
    assert len(res.env.cylinders) == 0
    assert res.status == "safe", res.status_reason
    # oracle: 10 m samples of the route's track lie north of the DEM's southern edge
    pts = np.concatenate([a + np.linspace(0, 1, 500)[:, None] * (b - a)
                          for a, b in itertools.pairwise(res.route)])  # fmt: skip
    lat, lon = Frame(49.0, -124.0).to_latlon(pts[:, 0], pts[:, 1])
    assert lat.min() > 48.99 and -124.08 < lon.min() and lon.max() < -123.92
