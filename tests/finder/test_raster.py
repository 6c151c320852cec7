"""The passable raster: grown by half a cell diagonal, every point of an open cell keeps its
clearances (exact point checks as the oracle); at the margins themselves every open cell's
centre does; the closures name what closes each cell."""

import functools
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.finder_scenes import RES_KM, S_KM, box, flat_env

from vastpath.env.obstacles import point_clearance_km
from vastpath.finder.raster import closures, passable_cells, safe_growth_km

FENCE = {"vertices_km": [[-19, -12], [8, -15], [12, 10], [-5, 14], [-19, 6]]}
ZONES = [
    {"name": "mast", "kind": "cylinder", "center_km": [-6.0, 1.0], "radius_m": 1500.0},
    {"name": "hut", "kind": "cylinder", "center_km": [3.0, -4.0], "radius_m": 300.0,
     "margin_m": 1500.0},
    box("range", -12.0, -9.0, -8.0, -2.0, margin_m=500.0),
    {"name": "kite", "kind": "polygon", "vertices_km": [[2, 3], [6, 5], [3, 9], [1, 6]]},
]  # fmt: skip


@functools.cache
def scene():
    return flat_env(zones=ZONES, geofence=FENCE)


@functools.cache
def grown_open():
    env = scene()
    return passable_cells(env, safe_growth_km(env))


def clear_everywhere(env, points):
    """Exact oracle: points ``(P, 2)`` keep every margin (cylinders, zones) and lie in the
    fence and the disc."""
    p = np.column_stack([points, np.full(len(points), 500.0)])
    cyl = env.cylinders
    ok = (point_clearance_km(p, cyl) >= cyl.margins(S_KM)).all(axis=1)
    ok &= (env.prisms.clearance_km(p, p) >= env.prisms.margins(S_KM)).all(axis=1)
    ok &= env.geofence.contains(points) & (np.hypot(points[:, 0], points[:, 1]) <= 20.0)
    return ok


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_every_point_of_a_grown_open_cell_is_clear(seed):
    env = scene()
    is_open = grown_open()
    iy, ix = np.nonzero(is_open)
    rng = np.random.default_rng(seed)
    k = rng.integers(len(iy), size=2000)
    jitter = rng.uniform(-0.5, 0.5, size=(len(k), 2)) * RES_KM
    x, y = env.dataset["x"].values, env.dataset["y"].values
    points = np.column_stack([x[ix[k]], y[iy[k]]]) + jitter
    assert clear_everywhere(env, points).all()


def test_open_centres_are_clear_and_closed_centres_are_not():
    env = scene()
    is_open = passable_cells(env)
    x, y = np.meshgrid(env.dataset["x"].values, env.dataset["y"].values)
    clear = clear_everywhere(env, np.column_stack([x.ravel(), y.ravel()])).reshape(x.shape)
    # flat ground, zones from the ground up: the raster is exact at the centres
    assert np.array_equal(is_open, clear)
    assert 0.3 < is_open.mean() < 0.9


def test_closures_name_what_closes_each_cell():
    env = scene()
    found = {c.name: c for c in closures(env)}
    assert set(found) == {"zone mast", "zone hut", "range", "kite", "geofence", "airspace edge"}
    assert found["zone hut"].margin_km == 1.5 and found["range"].margin_km == 0.5
    assert found["kite"].margin_km == S_KM and found["geofence"].margin_km == 0.0
    x, y = env.dataset["x"].values, env.dataset["y"].values
    col, row = np.searchsorted(x, 3.0 + 1.5), np.searchsorted(y, -4.0)  # 1.63 km from the hut
    assert found["zone hut"].cells[row, col] and not found["zone mast"].cells[row, col]
    core = {c.name: c for c in closures(env, core=True)}
    assert not core["zone hut"].cells[row, col]  # the hut itself is 0.3 km wide
    assert core["zone hut"].cells.sum() < found["zone hut"].cells.sum()


def test_without_a_fence_the_disc_edge_closes_the_centres_beyond_the_shrunk_radius():
    env = flat_env()  # no fence, no zone: the disc is the only closure
    x, y = env.dataset["x"].values, env.dataset["y"].values
    for grow in (0.0, safe_growth_km(env)):
        (edge,) = closures(env, grow)
        assert edge.name == "airspace edge"
        by_cell = [[math.hypot(a, b) > 20.0 - grow for a in x] for b in y]
        assert (edge.cells == np.array(by_cell)).all()
