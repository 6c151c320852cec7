"""Chunked layer-1 statistics equal the in-memory pass, on dask threads and a dask cluster."""

from __future__ import annotations

import numpy as np
import pytest
import rasterio
from rasterio.transform import from_origin

from vastpath import scenario as sc
from vastpath.env.build import build_dataset
from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.layer1.chunked import chunked_map, open_local_dem, with_weather
from vastpath.layer1.decomposition import build_map


@pytest.fixture(scope="module")
def salish():
    s = sc.builtin("salish")
    ds = build_dataset(s)
    return s, ds, build_map(ds, s)


def assert_same_map(a, b):
    np.testing.assert_allclose(a.edges_km, b.edges_km)
    np.testing.assert_array_equal(a.sectors, b.sectors)
    np.testing.assert_allclose(a.P, b.P, rtol=1e-12)
    np.testing.assert_array_equal(a.blocked, b.blocked)
    for name in a.stats:
        np.testing.assert_allclose(a.stats[name], b.stats[name], rtol=1e-10, err_msg=name)


def test_chunked_pass_equals_build_map(salish):
    s, ds, expected = salish
    got = chunked_map(ds.chunk({"x": 70, "y": 50}), s, tuple(expected.start_km),
                      ds.attrs["radius_km"])  # fmt: skip
    assert_same_map(got, expected)


def test_chunked_pass_on_a_dask_cluster(salish):
    distributed = pytest.importorskip("distributed")
    s, ds, expected = salish
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=2,
                            dashboard_address=None) as client:  # fmt: skip
        got = chunked_map(ds.chunk({"x": 128, "y": 128}), s, tuple(expected.start_km),
                          ds.attrs["radius_km"], client=client)  # fmt: skip
    assert_same_map(got, expected)


def local_geotiff(path, frame: Frame, n: int = 300, cell_m: float = 500.0):
    half = n * cell_m / 2
    x = -half + cell_m * (np.arange(n) + 0.5)
    xx, yy = np.meshgrid(x, x[::-1])
    elev = 900.0 + 800.0 * np.sin(xx / 9000.0) * np.cos(yy / 13000.0)
    with rasterio.open(path, "w", driver="GTiff", height=n, width=n, count=1, dtype="float32",
                       crs=frame.crs.to_wkt(), transform=from_origin(-half, half, cell_m, cell_m),
                       tiled=True, blockxsize=64, blockysize=64) as dst:  # fmt: skip
        dst.write(elev.astype("float32"), 1)
    return x / 1e3, elev[::-1]


def test_local_frame_geotiff_read_in_chunks(tmp_path):
    s = sc.builtin("salish")
    s.obstacles.elevation_m = 1500.0
    frame = Frame(*s.airspace.target_latlon)
    x_km, elev = local_geotiff(tmp_path / "dem.tif", frame)
    ds = open_local_dem(tmp_path / "dem.tif", frame, chunk=64)
    np.testing.assert_allclose(ds["x"].values, x_km)
    np.testing.assert_allclose(ds["y"].values, x_km)
    np.testing.assert_allclose(ds["elevation"].values, elev, rtol=1e-6)
    assert max(ds["elevation"].chunks[0]) == 64 and len(ds["elevation"].chunks[1]) == 5
    ds = with_weather(ds, s, visibility_km=10.0, wind_ms=5.0)
    start = (-60.0, 20.0)
    chunked = chunked_map(ds, s, start, 70.0)
    loaded = ds.load()  # the in-memory pass of build_map, an independent implementation
    loaded.attrs.update(radius_km=70.0, resolution_km=0.5, start_x_km=start[0], start_y_km=start[1])
    s.airspace.start_km = None
    assert_same_map(chunked, build_map(loaded, s))
    assert 0 < chunked.stats["free_fraction"].min() < 1  # the 1500 m threshold bites


def test_raster_off_the_local_frame_is_refused(tmp_path):
    frame = Frame(49.0, -124.0)
    local_geotiff(tmp_path / "dem.tif", Frame(10.0, 10.0))
    with pytest.raises(InputError, match="not on the target-centred frame"):
        open_local_dem(tmp_path / "dem.tif", frame)
