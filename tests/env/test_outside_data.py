"""A DEM that covers only part of the airspace: the rest is no-fly, and the route avoids it."""

import numpy as np
from tests.helpers.rasters import geotiff, lonlat_grid

from vastpath import scenario as sc
from vastpath.env.frame import Frame
from vastpath.pipeline import plan

SOUTH_EDGE = 48.93  # the DEM stops ~7.8 km south of the start-target line


def scene(tmp_path) -> sc.Scenario:
    lon, lat = lonlat_grid(-124.6, -123.4, SOUTH_EDGE, 49.4, 0.005)
    hills = 300.0 + 200.0 * np.sin(lon[None, :] * 40.0) * np.cos(lat[:, None] * 30.0)
    dem = geotiff(tmp_path / "north.tif", hills, west=-124.6, north=49.4, step=0.005, units="m")
    weather = {"source": "synthetic", "mean": 10.0, "std": 0.0, "correlation_km": 5.0}
    return sc.from_dict({
        "name": "partial-dem",
        "airspace": {"target_latlon": [49.0, -124.0], "start_latlon": [49.0, -124.4],
                     "radius_km": 32.0},
        "environment": {"resolution_km": 0.5,
                        "elevation": {"source": "file", "path": str(dem)},
                        "visibility": weather, "wind": weather | {"mean": 5.0}},
        "decomposition": {"sectors": [8, 16], "min_ring_km": 5.0, "max_ring_km": 10.0},
        "planner": {"heading": {"ants": 10, "iterations": 10},
                    "path": {"population": 12, "iterations": 40}},
    })  # fmt: skip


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
    assert ds["obstacle"].values[outside].all()
    assert "no-data" in set(res.env.cylinders.cause)
    assert res.status == "safe", res.status_reason
    route_lat, _ = frame.to_latlon(res.route[:, 0], res.route[:, 1])
    assert route_lat.min() > SOUTH_EDGE
