"""Polygonal no-fly prisms and the geofence: closed form against hand values and dense
sampling."""

from unittest import mock

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.env import zones
from vastpath.env.zones import Geofence, Prisms, segment_distance

SQUARE = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])
L_SHAPE = np.array([[0, 0], [6, 0], [6, 2], [2, 2], [2, 6], [0, 6]], dtype=float)


def prisms(*polys, bottom=-np.inf, top=np.inf):
    n = len(polys)
    return Prisms.from_polygons(list(polys), [bottom] * n, [top] * n, [np.nan] * n, ["z"] * n)


def test_segment_distance_by_hand():
    d, cross = segment_distance(np.array([0.0, 0]), np.array([2.0, 0]), np.array([3.0, 1]),
                                np.array([3.0, 5]))  # fmt: skip
    assert np.isclose(d, np.hypot(1, 1)) and not cross
    d, cross = segment_distance(np.array([0.0, 0]), np.array([2.0, 2]), np.array([0.0, 2]),
                                np.array([2.0, 0]))  # fmt: skip
    assert d == 0 and cross


def test_prism_clearance_by_hand():
    z = prisms(SQUARE, bottom=1000.0, top=3000.0)
    p0 = np.array([[-3.0, 2.0, 2000.0], [-3.0, 2.0, 2000.0], [-3, 2, 4000.0], [1, 1, 500.0]])
    p1 = np.array([[-1.0, 2.0, 2000.0], [8.0, 2.0, 2000.0], [8, 2, 3500.0], [3, 1, 500.0]])
    d = z.clearance_km(p0, p1)[:, 0]
    assert d[0] == 1.0  # outside, 1 km short of the left edge
    assert d[1] == 0.0  # straight through: a penetration (both ends outside)
    assert np.isinf(d[2])  # above the ceiling all along
    assert np.isinf(d[3])  # below the floor: flown under the zone
    inside = z.clearance_km(np.array([[1.0, 2, 2000]]), np.array([[3.0, 2, 2000]]))[0, 0]
    assert inside == -1.0  # both ends 1 km deep


def test_a_segment_climbing_into_the_slab_is_clipped_to_it():
    z = prisms(SQUARE, bottom=1200.0, top=3000.0)
    # z = 200 (x + 1): over the square the segment is below the floor; 1200 m at x = 5
    d = z.clearance_km(np.array([[-1.0, 2, 0.0]]), np.array([[9.0, 2, 2000.0]]))[0, 0]
    assert np.isclose(d, 1.0)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_prism_clearance_matches_dense_sampling(seed):
    gen = np.random.default_rng(seed)
    z = prisms(L_SHAPE, bottom=1000.0, top=3000.0)
    p0 = np.column_stack([gen.uniform(-3, 9, 20), gen.uniform(-3, 9, 20), gen.uniform(0, 4000, 20)])
    p1 = np.column_stack([gen.uniform(-3, 9, 20), gen.uniform(-3, 9, 20), gen.uniform(0, 4000, 20)])
    d = z.clearance_km(p0, p1)[:, 0]
    t = np.linspace(0, 1, 4001)[:, None]
    for i in range(20):
        pts = p0[i] + t * (p1[i] - p0[i])
        inslab = (pts[:, 2] >= 1000) & (pts[:, 2] <= 3000)
        if not inslab.any():
            assert np.isinf(d[i])
            continue
        q = pts[inslab, :2]
        inside = z.contains(q)[:, 0]
        if inside.any():
            assert d[i] <= 0  # the sampled penetration is found
        else:
            a, b = L_SHAPE, np.roll(L_SHAPE, -1, axis=0)
            from vastpath.env.zones import _point_segment_distance

            dense = _point_segment_distance(q[:, None, :], a, b).min()
            step = np.hypot(*(p1[i, :2] - p0[i, :2])) / 4000
            assert d[i] <= dense + 1e-9 and (d[i] > 0 or dense <= step)
            assert d[i] >= dense - step - 1e-9


def test_geofence_excursion():
    fence = Geofence.from_vertices(L_SHAPE)
    p0 = np.array([[1.0, 1.0], [1.0, 5.0], [1.0, 1.0], [5.0, 1.0]])
    p1 = np.array([[1.0, 5.0], [5.0, 1.0], [1.0, 8.0], [5.0, 1.5]])
    e = fence.excursion_km(p0, p1)
    assert e[0] == 0.0 and e[3] == 0.0  # inside the L
    assert e[1] >= 1e-3  # cuts the inner corner: out and back
    assert np.isclose(e[2], 2.0)  # ends 2 km beyond the top edge
    assert fence.contains(np.array([[1.0, 1.0], [5.0, 5.0]])).tolist() == [True, False]


def star(gen, n, centre=(0.0, 0.0), scale=5.0):
    """A random simple polygon: ``n`` vertices at sorted angles and random radii."""
    angles = np.sort(gen.uniform(0, 2 * np.pi, n))
    radii = scale * gen.uniform(0.3, 1.0, n)
    return np.column_stack([centre[0] + radii * np.cos(angles), centre[1] + radii * np.sin(angles)])


def even_odd(poly, p):
    """Brute-force even-odd containment of points ``(P, 2)`` in one vertex ring."""
    a, b = poly, np.roll(poly, -1, axis=0)
    px, py = p[:, None, 0], p[:, None, 1]
    up = (a[:, 1] <= py) != (b[:, 1] <= py)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = a[:, 0] + (py - a[:, 1]) * (b[:, 0] - a[:, 0]) / (b[:, 1] - a[:, 1])
    return (up & (px < x_at)).sum(axis=1) % 2 == 1


def dense(fn, *args):
    with mock.patch.object(zones, "DENSE_PAIRS", np.inf):
        return fn(*args)


def indexed(fn, *args):
    with mock.patch.object(zones, "DENSE_PAIRS", 0):
        return fn(*args)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.integers(3, 300))
def test_indexed_checks_equal_the_dense_ones(seed, n):
    gen = np.random.default_rng(seed)
    polys = [star(gen, n), star(gen, max(3, n // 3), centre=(4.0, 1.0), scale=3.0)]
    z = Prisms.from_polygons(polys, [500.0, -np.inf], [2500.0, np.inf], [np.nan, 0.5], ["a", "b"])
    p0 = np.column_stack([gen.uniform(-7, 9, 200), gen.uniform(-7, 7, 200),
                          gen.uniform(0, 3000, 200)])  # fmt: skip
    p1 = p0 + np.column_stack([gen.normal(0, 3, (200, 2)), gen.normal(0, 500, 200)])
    p1[:20] = p0[:20]  # zero-length segments too
    exact = dense(z.clearance_km, p0, p1)
    assert np.allclose(indexed(z.clearance_km, p0, p1), exact, rtol=0, atol=1e-12)
    near = indexed(z.clearance_km, p0, p1, 0.75)  # only the edges within 0.75 km looked at
    assert np.allclose(near, np.where(exact <= 0.75, exact, np.inf), rtol=0, atol=1e-12)
    fence = Geofence.from_vertices(polys[0])
    assert np.allclose(indexed(fence.excursion_km, p0, p1), dense(fence.excursion_km, p0, p1),
                       rtol=0, atol=1e-12)  # fmt: skip
    inside = z.contains(p0[:, :2])
    assert (inside[:, 0] == even_odd(polys[0], p0[:, :2])).all()
    assert (inside[:, 1] == even_odd(polys[1], p0[:, :2])).all()


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.integers(3, 200), st.floats(0.0, 2.0))
def test_cells_within_equals_the_clearance_of_every_cell(seed, n, reach):
    gen = np.random.default_rng(seed)
    poly = star(gen, n, centre=tuple(gen.uniform(-3, 3, 2)))
    z = prisms(poly, bottom=1000.0, top=2000.0)
    x, y = np.linspace(-10, 10, 41), np.linspace(-9, 9, 37)
    pts = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
    ends = np.column_stack([pts, np.full(len(pts), 1500.0)])
    oracle = dense(z.clearance_km, ends, ends)[:, 0] < reach
    assert (z.cells_within(x, y, reach).ravel() == oracle).all()


def test_the_boundary_is_outside():
    z = prisms(SQUARE)
    on = np.array([[0.0, 2.0], [4.0, 2.0], [2.0, 0.0], [2.0, 4.0], [0.0, 0.0]])
    assert not z.contains(on).any()
    assert z.contains(np.array([[2.0, 2.0]]))[0, 0]
