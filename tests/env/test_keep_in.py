"""The keep-in region: every decoded waypoint lies inside the geofence and over the data."""

import numpy as np
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.pipeline_scenes import small_scenario

from vastpath import scenario as sc
from vastpath.env.environment import prepare_environment
from vastpath.env.keep_in import KeepIn
from vastpath.env.zones import Geofence
from vastpath.pipeline import plan

# an L-shaped (non-convex) fence: the inner corner cuts the straight line start -> target
L_FENCE = [[-95.0, -12.0], [6.0, -12.0], [6.0, 8.0], [-40.0, 8.0], [-40.0, 32.0], [-95.0, 32.0]]


def grid(radius: float = 10.0, step: float = 1.0, no_data: np.ndarray | None = None):
    x = np.arange(-radius, radius + step / 2, step)
    ds = xr.Dataset(coords={"x": x, "y": x}, attrs={"radius_km": radius})
    if no_data is not None:
        ds["no_data"] = (("y", "x"), no_data)
    return ds


def test_nothing_to_keep_in_without_a_fence_or_a_data_gap():
    assert KeepIn.of(grid(), None) is None
    assert KeepIn.of(grid(no_data=np.zeros((21, 21), bool)), None) is None


def test_points_inside_stay_and_points_outside_go_a_cell_inside_the_edge():
    # fence: the square [-5.2, 5.2]^2; kept cells: centres in [-5, 5]^2; targets (kept cells
    # with eight kept neighbours): centres in [-4, 4]^2
    keep = KeepIn.of(grid(), Geofence.from_vertices([[-5.2, -5.2], [5.2, -5.2], [5.2, 5.2],
                                                      [-5.2, 5.2]]))  # fmt: skip
    inside = np.array([[0.3, -0.4], [4.9, 4.9]])
    np.testing.assert_array_equal(keep.project(inside), inside)
    # (9.2, 0.1) lies in cell (9, 0): nearest target (4, 0); (5.3, 5.3) is in kept cell (5, 5)
    # but past the fence: the target nearest that cell, (4, 4)
    out = keep.project(np.array([[9.2, 0.1], [5.3, 5.3], [-9.0, -9.0]]))
    np.testing.assert_array_equal(out, [[4.0, 0.0], [4.0, 4.0], [-4.0, -4.0]])


def test_uncovered_ground_is_left_for_the_nearest_covered_cell():
    no_data = np.zeros((21, 21), bool)
    no_data[:, 15:] = True  # x >= 5 has no data: kept x <= 4, targets x <= 3
    keep = KeepIn.of(grid(no_data=no_data), None)
    np.testing.assert_array_equal(keep.project(np.array([[7.4, 2.2]])), [[3.0, 2.0]])


@settings(max_examples=200, derandomize=True)
@given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=1, max_size=30))
def test_projected_points_lie_inside_the_fence_and_projection_is_idempotent(points):
    fence = Geofence.from_vertices([[-9.3, -9.1], [8.7, -9.6], [8.9, 1.3], [0.4, 0.2],
                                    [0.7, 9.4], [-9.5, 8.8]])  # fmt: skip
    no_data = np.zeros((21, 21), bool)
    no_data[:4, :] = True
    keep = KeepIn.of(grid(no_data=no_data), fence)
    p = keep.project(np.array(points))
    assert fence.contains(p).all()
    assert keep.contains(p).all()
    np.testing.assert_array_equal(keep.project(p), p)


def fenced() -> sc.Scenario:
    d = small_scenario().model_dump(mode="json", exclude_none=True)
    return sc.from_dict(d | {"geofence": {"vertices_km": L_FENCE}})


def test_every_direct_search_box_decodes_inside_the_fence():
    from vastpath.layer2.encoding import DirectEncoding

    env = prepare_environment(fenced())
    veh = env.vehicle
    enc = DirectEncoding(6, env.radius_km, env.start[:2], env.target[:2], env.terrain, veh.band,
                         veh.approach_km, env.keep_in)  # fmt: skip
    X = np.random.default_rng(0).random((500, enc.dim))
    waypoints = enc.decode(X)
    assert env.geofence.contains(waypoints[..., :2]).all()
    # without the keep-in, the same vectors put waypoints outside the fence
    free = DirectEncoding(6, env.radius_km, env.start[:2], env.target[:2], env.terrain, veh.band,
                          veh.approach_km)  # fmt: skip
    assert not env.geofence.contains(free.decode(X)[..., :2]).all()


def test_a_direct_plan_searches_inside_the_fence():
    res = plan(fenced(), "direct-dbo", rng=3)
    assert res.env.geofence.contains(res.searched[:, :2]).all()


def test_direct_search_boxes_stay_over_the_data(tmp_path):
    from tests.env.test_outside_data import SOUTH_EDGE, scene

    from vastpath.env.frame import Frame
    from vastpath.layer2.encoding import DirectEncoding

    env = prepare_environment(scene(tmp_path))
    veh = env.vehicle
    enc = DirectEncoding(8, env.radius_km, env.start[:2], env.target[:2], env.terrain, veh.band,
                         veh.approach_km, env.keep_in)  # fmt: skip
    xy = enc.decode(np.random.default_rng(1).random((400, enc.dim)))[..., :2]
    lat, _ = Frame(49.0, -124.0).to_latlon(xy[..., 0], xy[..., 1])
    assert lat.min() > SOUTH_EDGE - 0.005  # within half a cell (0.5 km) of the DEM's edge
    assert env.keep_in.contains(xy).all()


def test_a_fence_smaller_than_a_cell_is_an_input_error_naming_it():
    import pytest

    from vastpath.errors import InputError

    tiny = Geofence.from_vertices([[0.1, 0.1], [0.4, 0.1], [0.4, 0.4]])  # between centres
    with pytest.raises(InputError, match=r"^geofence: no cell centre"):
        KeepIn.of(grid(), tiny)
