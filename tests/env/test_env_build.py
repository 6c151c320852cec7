"""The environment Dataset: grid, attributes, obstacle factor, NetCDF round trip."""

import math

import h5netcdf
import numpy as np
import pytest

from vastpath.env.build import (
    FRAME,
    build_dataset,
    environment_dataset,
    grid_axis_km,
    read_environment,
    write_environment,
)
from vastpath.env.factors import cause_masks, factor_masks
from vastpath.env.frame import Frame
from vastpath.errors import InputError
from vastpath.scenario import Airspace, Feature, ObstacleThresholds


@pytest.mark.parametrize(
    ("radius", "res", "n"), [(700.0, 1.5, 934), (10.0, 2.0, 10), (10.0, 3.0, 7), (1.0, 5.0, 1)]
)
def test_grid_axis_covers_the_square_symmetrically(radius, res, n):
    x = grid_axis_km(radius, res)
    assert len(x) == n
    assert np.allclose(np.diff(x), res)
    assert np.allclose(x, -x[::-1])
    assert x[0] - res / 2 <= -radius and x[-1] + res / 2 >= radius
    assert x[0] + res / 2 > -radius  # no cell wholly outside the square


def test_dataset_layout(paper_env):
    ds = paper_env
    assert set(ds.data_vars) == {"elevation", "visibility", "wind", "wind_u", "wind_v", "obstacle"}
    for name in ds.data_vars:
        assert ds[name].dims == ("y", "x")
    assert ds["obstacle"].dtype == bool
    assert {ds[v].attrs["units"] for v in ("elevation", "visibility", "wind")} == {"m", "km", "m/s"}
    assert ds["wind_u"].attrs["units"] == ds["wind_v"].attrs["units"] == "m/s"
    assert ds["x"].attrs["units"] == "km" and ds["y"].attrs["units"] == "km"
    assert np.all(np.diff(ds["x"].values) > 0) and np.all(np.diff(ds["y"].values) > 0)
    a = ds.attrs
    assert a["resolution_km"] == 5.0 and a["radius_km"] == 700.0
    assert (a["start_x_km"], a["start_y_km"]) == (-674.0, 156.0)
    assert a["frame"] == FRAME
    assert (a["target_lat"], a["target_lon"]) == (31.0, 88.0)  # the nominal geo-reference


def _grids_2x3(elevation_row):
    """A 2 x 3 scene: row 0 carries ``elevation_row`` under calm clear weather, row 1 is low
    ground with visibility 0.7 / 0.8 / 5 km and wind 5 / 25 / 25.1 m/s."""
    return {
        "elevation": np.array([elevation_row, [100.0, 100.0, 100.0]], dtype=np.float32),
        "visibility": np.array([[5.0, 5.0, 5.0], [0.7, 0.8, 5.0]], dtype=np.float32),
        "wind": np.array([[5.0, 5.0, 5.0], [5.0, 25.0, 25.1]], dtype=np.float32),
    }


def test_obstacle_is_the_or_of_the_three_strict_thresholds_by_hand():
    # defaults 5200 m, 0.8 km, 25 m/s; a cell at a threshold is free
    grids = _grids_2x3([5200.0, 5201.0, 9000.0])
    ds = environment_dataset([-1.0, 0.0, 1.0], [-0.5, 0.5], grids, ObstacleThresholds(),
                             (-1.0, -0.5), 1.5)  # fmt: skip
    assert ds["obstacle"].values.tolist() == [[False, True, True], [True, False, True]]
    masks = cause_masks(ds)
    assert masks["elevation"].tolist() == [[False, True, True], [False, False, False]]
    assert masks["visibility"].tolist() == [[False, False, False], [True, False, False]]
    assert masks["wind"].tolist() == [[False, False, False], [False, False, True]]


def test_thresholds_are_the_given_ones_by_hand():
    grids = _grids_2x3([5200.0, 6200.0, 8000.0])
    obstacles = ObstacleThresholds(elevation_m=6300.0, visibility_km=0.75, wind_ms=25.05)
    ds = environment_dataset([-1.0, 0.0, 1.0], [-0.5, 0.5], grids, obstacles, (-1.0, -0.5), 1.5)
    assert ds["obstacle"].values.tolist() == [[False, False, True], [True, False, True]]
    assert (ds.attrs["elevation_threshold_m"], ds.attrs["visibility_threshold_km"],
            ds.attrs["wind_threshold_ms"]) == (6300.0, 0.75, 25.05)  # fmt: skip


def test_thresholds_come_from_the_scenario(make_scenario):
    s = make_scenario()
    s.environment.elevation.features = [
        Feature(range_km=200.0, bearing_deg=0.0, arc_deg=90.0, width_km=30.0, value=6200.0),
        Feature(range_km=400.0, bearing_deg=180.0, arc_deg=90.0, width_km=30.0, value=8000.0),
    ]
    s.environment.visibility.features = s.environment.wind.features = []
    s.obstacles.elevation_m = 6300.0  # above the 6200 m feature, below the 8000 m one
    ds = build_dataset(s)
    assert ds.attrs["elevation_threshold_m"] == 6300.0
    elevation, obstacle = ds["elevation"].values, ds["obstacle"].values
    # the 8000 m feature's top blocks, the 6200 m feature's plateau (many cells) does not
    assert elevation.max() > 7900.0 and obstacle.flat[np.argmax(elevation)]
    assert (elevation == np.float32(6200.0)).sum() > 10
    assert not obstacle[elevation == np.float32(6200.0)].any()
    s.obstacles.elevation_m = 6100.0
    assert build_dataset(s)["obstacle"].values[elevation == np.float32(6200.0)].all()


def test_radius_defaults_to_the_start_distance(make_scenario):
    s = make_scenario()
    s.airspace.radius_km = None
    ds = build_dataset(s)
    assert ds.attrs["radius_km"] == pytest.approx(math.hypot(-674.0, 156.0))


def test_geo_referenced_scenario(make_scenario):
    s = make_scenario(resolution_km=20.0)
    frame = Frame(30.0, 90.0)
    lat, lon = frame.to_latlon(np.array(-300.0), np.array(100.0))
    s.airspace = Airspace(
        target_latlon=(30.0, 90.0), start_latlon=(float(lat), float(lon)), radius_km=400.0
    )
    ds = build_dataset(s)
    assert (ds.attrs["target_lat"], ds.attrs["target_lon"]) == (30.0, 90.0)
    assert ds.attrs["start_x_km"] == pytest.approx(-300.0, abs=1e-6)
    assert ds.attrs["start_y_km"] == pytest.approx(100.0, abs=1e-6)


def test_start_latlon_outside_the_radius_is_an_input_error(make_scenario):
    s = make_scenario(resolution_km=20.0)
    frame = Frame(30.0, 90.0)
    lat, lon = frame.to_latlon(np.array(-500.0), np.array(0.0))
    s.airspace = Airspace(
        target_latlon=(30.0, 90.0), start_latlon=(float(lat), float(lon)), radius_km=400.0
    )
    with pytest.raises(InputError, match=r"^airspace\.start_latlon: "):
        build_dataset(s)


def test_netcdf_round_trip(paper_env, tmp_path):
    path = write_environment(paper_env, tmp_path / "sub" / "env.nc")
    assert sorted(p.name for p in path.parent.iterdir()) == ["env.nc"]  # no temp file left
    with h5netcdf.File(path, "r") as f:
        assert f.variables["obstacle"].dtype == np.uint8
    back = read_environment(path)
    assert back.identical(paper_env)
    assert back["obstacle"].dtype == bool


def test_failed_write_leaves_the_old_file(paper_env, tmp_path):
    path = write_environment(paper_env, tmp_path / "env.nc")
    before = path.read_bytes()
    broken = paper_env.assign_attrs(bad={"a": 1})  # not storable in NetCDF
    with pytest.raises(TypeError):
        write_environment(broken, path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["env.nc"]


def test_reading_a_non_environment_file_is_an_input_error(paper_env, tmp_path):
    bad = tmp_path / "bad.nc"
    bad.write_text("not netcdf")
    with pytest.raises(InputError, match=r"bad\.nc: "):
        read_environment(bad)
    other = tmp_path / "other.nc"
    paper_env.drop_vars("obstacle").to_netcdf(other, engine="h5netcdf")
    with pytest.raises(InputError, match=r"other\.nc: is not an environment file \(no obstacle\)"):
        read_environment(other)


def test_cause_masks_partition_the_obstacle_factor(planted_env):
    masks = cause_masks(planted_env)
    stacked = np.stack(list(masks.values()))
    assert np.array_equal(stacked.any(axis=0), planted_env["obstacle"].values)
    assert stacked.sum(axis=0).max() == 1  # disjoint
    both = factor_masks(planted_env)["elevation"] & factor_masks(planted_env)["wind"]
    assert both.any()
    assert np.all(masks["wind"][both]) and not masks["elevation"][both].any()  # weather wins


def test_a_grid_too_large_to_build_is_an_input_error(make_scenario):
    s = make_scenario(resolution_km=0.1)  # 14,000 x 14,000 cells
    with pytest.raises(InputError, match=r"^environment\.resolution_km: .*coarser"):
        build_dataset(s)
