"""Issue 23, weather rasters given to ``replan --update``: a local-grid NetCDF's axes must be
1-D, numeric, finite and strictly monotonic (descending is read, sorted), its variables real
numbers on (y, x), in a unit of their kind (converted) and a plausible range; a single-band
GeoTIFF updates the one field its unit tag (or its file name) says. Each bad file: exit 2,
one line naming the file, nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from tests.cli.test_bad_inputs import files, one_line
from tests.helpers.rasters import geotiff

from vastpath import scenario as sc
from vastpath.pipeline import prepare_environment
from vastpath.replanning.updates import load_update

AXIS = np.arange(-45.0, 45.1, 1.5)  # wider than the 1.5 km grid of the 45 km airspace


def local_nc(path: Path, values=None, *, x=AXIS, y=AXIS, kind="visibility", units="km",
             dims=("y", "x")) -> Path:  # fmt: skip
    """A local-grid NetCDF of one variable on km axes ``x`` / ``y``."""
    if values is None:
        values = 10.0 + 0.01 * np.add.outer(np.arange(len(y)), np.arange(len(x)))
    attrs = {"units": units} if units else {}
    coords = {"x": ("x", x), "y": ("y", y)}
    if "time" in dims:
        coords["time"] = ("time", np.arange(values.shape[0]))
    xr.Dataset({kind: (dims, values, attrs)}, coords=coords).to_netcdf(path, engine="h5netcdf")
    return path


def _dup(a):
    a = np.array(a)
    a[5] = a[4]
    return a


def _shuffled(a):
    a = np.array(a)
    a[[3, 7]] = a[[7, 3]]
    return a


def _nan(a):
    a = np.array(a)
    a[2] = np.nan
    return a


GRID = (len(AXIS), len(AXIS))
BAD_LOCAL = [  # (local_nc keywords, words of the error line)
    ({"y": _dup(AXIS)}, ["axis y", "repeated"]),
    ({"x": _dup(AXIS)}, ["axis x"]),
    ({"x": _shuffled(AXIS)}, ["axis x", "ascending or descending"]),
    ({"y": _shuffled(AXIS)[::-1]}, ["axis y"]),
    ({"x": _nan(AXIS)}, ["axis x", "finite"]),
    ({"x": np.array([f"{v:g}" for v in AXIS])}, ["axis x", "one-dimensional km"]),
    ({"values": np.full(GRID, "ab")}, ["visibility", "not numbers"]),
    ({"values": np.ones(GRID, dtype=bool)}, ["visibility", "not numbers"]),
    ({"values": np.full(GRID, 9 + 1j)}, ["visibility", "not numbers"]),
    ({"values": np.full((2, *GRID), 9.0), "dims": ("time", "y", "x")}, ["dimensions"]),
    ({"kind": "wind", "units": "km"}, ["unit tag 'km' is not a wind unit (e.g. m/s, km/h, kt)"]),
    ({"units": "m/s"}, ["'m/s' is not a visibility unit (e.g. m, km"]),
    ({"values": np.full(GRID, 1e6)}, ["visibility", "plausible"]),
    ({"kind": "wind", "units": "kt", "values": np.full(GRID, 400.0)}, ["wind", "plausible"]),
]


def _replan(run_cli, tmp_path, planned, update: Path):
    scenario, data = planned
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(data))
    return run_cli("replan", str(plan), "--from", "2", "--scenario", str(scenario),
                   "--update", str(update), "--out", str(tmp_path / "r"))  # fmt: skip


@pytest.mark.parametrize(("kw", "words"), BAD_LOCAL)
def test_a_bad_local_raster_is_refused(run_cli, tmp_path, planned, kw, words):
    update = local_nc(tmp_path / "u.nc", **kw)
    before = files(tmp_path) | {"plan.json"}
    proc = _replan(run_cli, tmp_path, planned, update)
    one_line(proc, str(update), *words)
    assert files(tmp_path) == before


def band(tmp_path: Path, name: str, value: float, units: str | None) -> Path:
    """A single-band GeoTIFF over the scenario's airspace (30 N 90 E, 45 km)."""
    return geotiff(tmp_path / name, np.full((40, 40), value), west=89.3, north=30.5, step=0.03,
                   units=units)  # fmt: skip


@pytest.mark.parametrize(
    ("name", "units", "words"),
    [("b.tif", "kg", ["neither a visibility unit", "nor a wind unit"]),
     ("b.tif", None, ["single band holds one field"]),
     ("vis_and_wind.tif", None, ["single band holds one field"])],
)  # fmt: skip
def test_a_single_band_that_names_no_field_is_refused(run_cli, tmp_path, planned, name, units,
                                                      words):  # fmt: skip
    update = band(tmp_path, name, 5.0, units)
    one_line(_replan(run_cli, tmp_path, planned, update), str(update), *words)
    assert not (tmp_path / "r").exists()


@pytest.fixture(scope="module")
def env(planned):
    return prepare_environment(sc.load(planned[0]))


@pytest.mark.parametrize(
    ("name", "units", "value", "kind", "base"),
    [("b.tif", "km", 5.0, "visibility", 5.0), ("b.tif", "m", 5000.0, "visibility", 5.0),
     ("b.tif", "m/s", 7.0, "wind", 7.0), ("b.tif", "km/h", 36.0, "wind", 10.0),
     ("wind.tif", None, 7.0, "wind", 7.0), ("visibility.tif", None, 5.0, "visibility", 5.0)],
)  # fmt: skip
def test_a_single_band_updates_the_one_field_it_names(tmp_path, env, name, units, value, kind,
                                                      base):  # fmt: skip
    update = load_update(band(tmp_path, name, value, units), env)
    assert sorted(update.grids) == [kind]
    np.testing.assert_allclose(update.grids[kind], base, rtol=1e-6)


def test_a_descending_axis_reads_as_the_ascending_one(tmp_path, env):
    up = load_update(local_nc(tmp_path / "a.nc"), env).grids["visibility"]
    values = 10.0 + 0.01 * np.add.outer(np.arange(len(AXIS)), np.arange(len(AXIS)))
    flipped = local_nc(tmp_path / "d.nc", values[::-1, ::-1], x=AXIS[::-1], y=AXIS[::-1])
    np.testing.assert_allclose(load_update(flipped, env).grids["visibility"], up, atol=1e-12)
    # grid centres lie midway between the raster's points: the linear field, by hand
    assert np.allclose(env.dataset["x"].values, AXIS[:-1] + 0.75)
    r, c = np.indices(up.shape)
    np.testing.assert_allclose(up, 10.01 + 0.01 * (r + c), atol=1e-9)


def test_a_local_unit_is_converted(tmp_path, env):
    km = load_update(local_nc(tmp_path / "km.nc"), env).grids["visibility"]
    metres = local_nc(tmp_path / "m.nc", 1e3 * (10.0 + 0.01 * np.add.outer(
        np.arange(len(AXIS)), np.arange(len(AXIS)))), units="m")  # fmt: skip
    np.testing.assert_allclose(load_update(metres, env).grids["visibility"], km, rtol=1e-12)
