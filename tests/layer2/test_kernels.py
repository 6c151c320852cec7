"""The compiled cost measures against independent array code: Eq. 28's band violation against
the sums over :func:`band_profile`'s pieces, Eq. 25's near clearances against every
segment-cylinder pair in closed form (:func:`segment_clearance_km`), Eq. 21-27's sums against
the geometry and cost functions bit for bit."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.env.obstacles import Cylinders, segment_clearance_km
from vastpath.env.terrain import TerrainGrid
from vastpath.layer2.band import band_profile
from vastpath.layer2.constraints import pitch_excess, yaw_excess
from vastpath.layer2.cost import safety_cost, smoothness_cost
from vastpath.layer2.geometry import pitch_angles, route_length_km, yaw_angles
from vastpath.layer2.kernels import (
    _sorted_index,
    band_violation,
    eq20_sums,
    near_clearance_km,
)
from vastpath.vehicle import AltitudeBand


def profile_violation(routes, terrain, band, cell_km, unit_km):
    """The oracle: Eq. 28's measure summed over the pieces of the array code's profile."""
    prof = band_profile(routes, terrain, band)
    pc = prof.pieces
    length = (pc.t1 - pc.t0) * prof.segment_km[pc.segment]
    route, n = prof.route_of_piece(), len(routes)
    outside = np.bincount(route, weights=length * (prof.excess_m > 0), minlength=n)
    graded = np.bincount(route, weights=length * prof.excess_m * 1e-3, minlength=n)
    return outside / cell_km + graded / unit_km


def scene(seed: int, n_cells: int, block: int):
    gen = np.random.default_rng(seed)
    rough = gen.uniform(0.0, 3000.0, (n_cells, n_cells))
    smooth = np.add.outer(np.linspace(0, 1500, n_cells), np.linspace(0, 1000, n_cells))
    values = rough if seed % 2 else smooth + 0.1 * rough  # noisy and gently sloped grounds
    grid = TerrainGrid(-0.5 * (n_cells - 1), -0.5 * (n_cells - 1), 1.0, 1.0, values, block=block)
    band = AltitudeBand(200.0, gen.uniform(400, 3000), gen.uniform(2000, 6000))
    return gen, grid, band


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.integers(2, 24), st.sampled_from([1, 2, 4, 5]))
def test_the_band_kernel_equals_the_sums_over_the_exact_profile(seed, n_cells, block):
    gen, grid, band = scene(seed, n_cells, block)
    half = 0.5 * n_cells + 2.0  # waypoints beyond the outer centres too
    xy = gen.uniform(-half, half, (40, 5, 2))
    xy[:5, :, 1] = np.round(xy[:5, :, 1])  # tracks along grid lines and through grid nodes
    xy[5:10, :, :] = np.round(xy[5:10, :, :])
    xy[10:13, 2] = xy[10:13, 1]  # a stacked waypoint: a segment with no horizontal extent
    xy[13:16, :, 0] = xy[13:16, :1, 0]  # due north-south tracks
    z = gen.uniform(0.0, 7000.0, (40, 5, 1))
    routes = np.concatenate([xy, z], axis=-1)
    got = band_violation(routes, grid, band, 1.0, 50.0)
    want = profile_violation(routes, grid, band, 1.0, 50.0)
    assert np.array_equal(got == 0, want == 0)  # the same routes are clean
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=0)


def test_the_band_kernel_is_zero_exactly_for_routes_inside_the_band():
    values = np.random.default_rng(3).uniform(0.0, 300.0, (12, 12))
    grid = TerrainGrid(-5.5, -5.5, 1.0, 1.0, values)
    band = AltitudeBand(200.0, 3000.0, 6000.0)
    x = np.linspace(-4.0, 4.0, 6)
    inside = np.stack([x, 0.5 * x, np.full(6, 1000.0)], -1)  # 500-1000 m above the ground
    low = inside.copy()
    low[2, 2] = 100.0  # one waypoint under the 200 m floor
    routes = np.stack([inside, low])
    got = band_violation(routes, grid, band, 1.0, 10.0)
    want = profile_violation(routes, grid, band, 1.0, 10.0)
    assert want[0] == 0.0 and got[0] == 0.0
    assert got[1] > 0.0 and np.isclose(got[1], want[1], rtol=1e-9)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.integers(0, 60), st.floats(0.1, 3.0))
def test_near_clearances_equal_every_pair_in_closed_form(seed, m, within_km):
    gen = np.random.default_rng(seed)
    xy = gen.uniform(-20, 20, (m, 2))
    xy[: m // 3, 0] = np.round(xy[: m // 3, 0])  # ties in x for the sorted window
    floor = np.where(gen.random(m) < 0.3, gen.uniform(0, 800, m), -np.inf)  # zones flown under
    cyl = Cylinders(xy, gen.uniform(0.2, 4.0, m), gen.uniform(500, 4000, m),
                    np.full(m, "elevation"), bottom_m=floor)  # fmt: skip
    routes = np.concatenate([gen.uniform(-25, 25, (30, 6, 2)), gen.uniform(0, 5000, (30, 6, 1))],
                            axis=-1)  # fmt: skip
    routes[:4, 3, :] = routes[:4, 2, :]  # a segment of no length
    routes[4:8, 3, 2] = routes[4:8, 2, 2]  # level segments
    got = near_clearance_km(routes, cyl, within_km)
    every = segment_clearance_km(routes[:, :-1], routes[:, 1:], cyl).min(axis=1)
    near = every < within_km
    assert got.shape == (30, m)
    assert np.array_equal(got[near], every[near])  # every clearance below the reach, exactly
    assert np.all(got[~near] >= within_km)  # the others are at least the reach (or +inf)
    assert np.all(got >= every)  # a min over some of the segments, never below the true one


def test_near_clearance_of_one_hand_computed_pair():
    # a segment along y = 0 at 1000 m passes 3 km from the axis of a 1 km cylinder: 2 km
    cyl = Cylinders(np.array([[5.0, 3.0], [5.0, 30.0]]), np.array([1.0, 1.0]),
                    np.array([2000.0, 2000.0]), np.array(["elevation", "elevation"]))  # fmt: skip
    route = np.array([[[0.0, 0.0, 1000.0], [10.0, 0.0, 1000.0]]])
    d = near_clearance_km(route, cyl, 2.5)
    assert d[0, 0] == 2.0 and d[0, 1] == np.inf
    over = route.copy()
    over[..., 2] = 2500.0  # above the top: no clearance to keep
    assert near_clearance_km(over, cyl, 2.5)[0, 0] == np.inf


@settings(derandomize=True, max_examples=200, deadline=None)
@given(
    xs=st.lists(st.sampled_from([-2.0, -1.0, 0.0, 0.5, 1.0, 3.0, np.inf, np.nan]), max_size=12),
    v=st.sampled_from([-3.0, -1.0, 0.0, 0.25, 0.5, 1.0, 4.0, np.inf, -np.inf, np.nan]),
)
def test_sorted_index_is_numpys_searchsorted(xs, v):
    # ties, infinities and NaN (numpy sorts NaN last) on both sides
    a = np.sort(np.asarray(xs, dtype=float))
    for side in ("left", "right"):
        assert _sorted_index(a, v, side == "right") == np.searchsorted(a, v, side=side)


def test_two_node_and_longer_routes_share_one_compiled_clearance_kernel(monkeypatch):
    # the segment ends of a two-node route are strided views; they are copied to C order, so
    # numba compiles the kernel once, not once per layout (a first run's compile time), and
    # the ahead-of-time extension takes both (its one signature)
    from vastpath.layer2.kernels import _near_clearance

    monkeypatch.setattr(_near_clearance, "_native", None)  # numba's dispatcher, always

    cyl = Cylinders(np.array([[1.0, 1.0]]), np.array([0.5]), np.array([900.0]), np.array(["zone"]))
    two = np.array([[[0.0, 0.0, 100.0], [3.0, 0.0, 100.0]]] * 2)  # two routes of one segment
    four = np.array([[[0.0, 0.0, 100.0], [1.0, 0.0, 100.0], [2.0, 0.0, 100.0], [3.0, 0.0, 100.0]]])
    assert np.all(near_clearance_km(two, cyl, 1.0) == near_clearance_km(four, cyl, 1.0)[0, 0])
    assert len(_near_clearance.jitted.signatures) == 1


def awkward_routes(gen: np.random.Generator, n: int, nodes: int) -> np.ndarray:
    """Random routes with stacked waypoints, vertical climbs, U-turns and straight runs."""
    xy = gen.uniform(-20, 20, (n, nodes, 2))
    z = gen.uniform(0, 6000, (n, nodes, 1))
    routes = np.concatenate([xy, z], axis=-1)
    if nodes > 3:
        routes[: n // 5, 2] = routes[: n // 5, 1]  # a segment of no length
        routes[n // 5 : 2 * n // 5, 3, :2] = routes[n // 5 : 2 * n // 5, 2, :2]  # vertical
        back = slice(2 * n // 5, 3 * n // 5)
        routes[back, 2] = 2 * routes[back, 1] - routes[back, 0]  # straight on
        routes[back, 3, :2] = routes[back, 1, :2]  # and straight back
    return routes


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3, 5, 12, 40, 140]),
       st.sampled_from([0, 1, 9, 178, 300]))  # fmt: skip
def test_eq20_sums_equal_the_array_code_bit_for_bit(seed, nodes, m):
    gen = np.random.default_rng(seed)
    routes = awkward_routes(gen, 20, nodes)
    d = gen.uniform(-1.0, 3.0, (20, m))
    d[gen.random((20, m)) < 0.4] = np.inf  # beyond the reach or above the top
    d[:, : m // 4] = 0.0  # on the surface: penetrated
    margins = gen.uniform(0.3, 1.5, m)
    max_pitch, max_yaw = 0.4, 1.0
    got = np.stack(eq20_sums(routes, d, margins, max_pitch, max_yaw))
    yaw, pitch_change = smoothness_cost(routes)
    want = np.stack([
        route_length_km(routes), yaw, pitch_change,
        pitch_excess(pitch_angles(routes), max_pitch), yaw_excess(yaw_angles(routes), max_yaw),
        *safety_cost(d, margins),
    ])  # fmt: skip
    assert got.tobytes() == want.tobytes()


def test_two_node_and_longer_routes_share_one_compiled_eq20_kernel_each(monkeypatch):
    from vastpath.layer2.kernels import _route_terms, _segment_geometry

    for k in (_route_terms, _segment_geometry):
        monkeypatch.setattr(k, "_native", None)  # numba's dispatcher, always

    two = np.array([[[0.0, 0.0, 100.0], [3.0, 4.0, 100.0]]])
    four = np.array([[[0.0, 0.0, 100.0], [3.0, 4.0, 100.0], [3.0, 4.0, 100.0], [6.0, 8.0, 100.0]]])
    for routes, length in ((two, 5.0), (four, 10.0), (four[:, ::-1], 10.0)):  # strided: copied
        sums = np.stack(eq20_sums(routes, np.zeros((1, 0)), np.zeros(0), 0.5, 1.0))
        assert sums[0, 0] == length
        assert np.all(sums[1:] == 0.0)  # straight and level; the stacked waypoint does not turn
    assert len(_segment_geometry.jitted.signatures) == 1
    assert len(_route_terms.jitted.signatures) == 1
