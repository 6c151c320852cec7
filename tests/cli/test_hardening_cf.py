"""Issue 23, weather files named by CF convention: the x / y coordinates are found by name
(``lon`` / ``lat`` too), ``axis``, ``standard_name`` or units (``degrees_east`` /
``degrees_north``), and read exactly as the same file with rioxarray's ``longitude`` /
``latitude`` (the oracle); a file whose axes none of these marks is refused, naming it."""

from __future__ import annotations

import numpy as np
import pytest
import tomli_w
import xarray as xr
from tests.cli.test_bad_inputs import files, one_line

from vastpath import scenario as sc
from vastpath.env.frame import Frame
from vastpath.env.io import read_field

LAT = np.arange(30.6, 29.4, -0.05)
LON = np.arange(89.4, 90.6, 0.05)
WIND = 4.0 + 3.0 * np.add.outer(LAT - 30.0, LON - 90.0)  # a linear field, m/s
AXIS = np.arange(-30.0, 30.1, 3.0)
FRAME = Frame(30.0, 90.0)


def wind_file(path, ydim, xdim, yattrs, xattrs):
    ds = xr.Dataset({"wind_speed": ((ydim, xdim), WIND, {"units": "m s-1"})},
                    coords={ydim: (ydim, LAT, yattrs), xdim: (xdim, LON, xattrs)})  # fmt: skip
    ds.to_netcdf(path, engine="h5netcdf")
    return path


N, E = {"units": "degrees_north"}, {"units": "degrees_east"}
NAMED = [  # (y name, x name, y attributes, x attributes)
    ("lat", "lon", N, E),
    ("lat", "lon", {}, {}),
    ("LAT", "LON", N, E),
    ("nav_lat", "nav_lon", {"standard_name": "latitude"}, {"standard_name": "longitude"}),
    ("j", "i", {"axis": "Y", "units": "degrees_north"}, {"axis": "X", "units": "degrees_east"}),
    ("rows", "cols", {"units": "degree_north"}, {"units": "degree_east"}),
    ("yy", "xx", {"units": "degrees_N"}, {"units": "degrees_E"}),
    ("la", "lo", {"units": "degreeN"}, {"units": "degreeE"}),
    ("gridlat", "gridlon", {"standard_name": "latitude", "axis": "Y"},
     {"standard_name": "longitude", "axis": "X"}),
    ("lat", "longitude", N, E),
    ("latitude", "lon", N, {}),
]  # fmt: skip


@pytest.fixture(scope="module")
def oracle(tmp_path_factory):
    path = wind_file(tmp_path_factory.mktemp("cf") / "ref.nc", "latitude", "longitude", N, E)
    return read_field(sc.RasterField(path=path), "wind", AXIS, AXIS, FRAME)


@pytest.mark.parametrize(("ydim", "xdim", "yattrs", "xattrs"), NAMED)
def test_cf_axes_read_as_latitude_longitude(tmp_path, oracle, ydim, xdim, yattrs, xattrs):
    path = wind_file(tmp_path / "w.nc", ydim, xdim, yattrs, xattrs)
    got = read_field(sc.RasterField(path=path), "wind", AXIS, AXIS, FRAME)
    np.testing.assert_array_equal(got, oracle)
    assert 0.5 < got.min() < got.max() < 8.0  # the linear field, not a default


UNMARKED = [
    ("a", "b", {}, {}),
    ("a", "b", E, E),  # two x axes, no y
    ("a", "b", {"axis": "Y"}, {"axis": "Y"}),
    ("rlat", "rlon", {"standard_name": "grid_latitude", "units": "degrees"},
     {"standard_name": "grid_longitude", "units": "degrees"}),  # rotated pole, no grid_mapping
]  # fmt: skip


@pytest.mark.parametrize(("ydim", "xdim", "yattrs", "xattrs"), UNMARKED)
def test_unmarked_axes_are_refused_by_file(run_cli, tmp_path, planned, ydim, xdim, yattrs,
                                           xattrs):  # fmt: skip
    path = wind_file(tmp_path / "w.nc", ydim, xdim, yattrs, xattrs)
    data = sc.load(planned[0]).model_dump(mode="json", exclude_none=True)
    data["environment"]["wind"] = {"source": "file", "path": str(path)}
    scenario = tmp_path / "s.toml"
    scenario.write_text(tomli_w.dumps(data))
    before = files(tmp_path)
    one_line(run_cli("map", str(scenario), "--out", str(tmp_path / "out")), "environment.wind",
             str(path))  # fmt: skip
    assert files(tmp_path) == before
