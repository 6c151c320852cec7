"""Zones and fences of many vertices: rasterised in memory bounded by cells + vertices,
clearances beyond the margins left out, results those of brute force."""

from __future__ import annotations

import pickle
import tracemalloc

import numpy as np
import shapely
from tests.env.test_zones import dense, even_odd, indexed, star

from vastpath.env.zones import Geofence, Prisms, _point_segment_distance
from vastpath.layer2.constraints import zone_clearance_km

N = 20_000  # edges: every cell against every edge would be 120 x 120 x 20,000 pairs (2.3 GB)


def test_a_large_fence_and_zone_rasterise_in_bounded_memory():
    gen = np.random.default_rng(7)
    ring = star(gen, N, scale=50.0)
    fence = Geofence.from_vertices(ring)
    zone = Prisms.from_polygons([ring], [0.0], [1000.0], [np.nan], ["z"])
    x = y = np.linspace(-60.0, 60.0, 120)
    fence.contains(np.zeros((1, 2)))  # the index is built once (O(vertices)), then measured
    tracemalloc.start()
    inside = fence.contains(np.stack(np.meshgrid(x, y), axis=-1))
    near = zone.cells_within(x, y, 1.5)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 40e6, peak
    cells = gen.integers(0, 120, (100, 2))
    p = np.column_stack([x[cells[:, 1]], y[cells[:, 0]]])
    a, b = ring, np.roll(ring, -1, axis=0)
    brute_inside = even_odd(ring, p)
    brute_near = brute_inside | (_point_segment_distance(p[:, None], a, b).min(axis=1) < 1.5)
    assert (inside[cells[:, 0], cells[:, 1]] == brute_inside).all()
    assert (near[cells[:, 0], cells[:, 1]] == brute_near).all()
    assert 0 < brute_inside.sum() < 100  # the sample holds cells on both sides


def test_zone_clearances_beyond_the_largest_margin_read_inf():
    gen = np.random.default_rng(3)
    rings = [star(gen, 5000, scale=20.0), star(gen, 3000, centre=(30.0, 0.0), scale=5.0)]
    unset = Prisms.from_polygons(rings, [-np.inf] * 2, [np.inf] * 2, [np.nan, 2.0], ["a", "b"])
    resolved = unset.with_margins(1.0)
    assert resolved.index is unset.index and resolved.margins(5.0).tolist() == [1.0, 2.0]
    assert unset.with_margins(1.0) is resolved and resolved.with_margins(3.0) is resolved
    routes = np.concatenate([gen.uniform(-30, 40, (30, 6, 2)), np.full((30, 6, 1), 500.0)], -1)
    exact = dense(zone_clearance_km, routes, unset)  # a margin unset: exact everywhere
    assert np.allclose(zone_clearance_km(routes, unset), exact, rtol=0, atol=1e-12)
    cut = zone_clearance_km(routes, resolved)
    assert np.allclose(cut, np.where(exact <= 2.0, exact, np.inf), rtol=0, atol=1e-12)
    assert np.isinf(cut).any() and (cut <= 0).any()  # both far and entering routes occur


def test_prisms_pickle_without_their_index_and_rebuild_it():
    z = Prisms.from_polygons([star(np.random.default_rng(1), 50)], [0.0], [1.0], [0.2], ["z"])
    p = np.random.default_rng(2).uniform(-6, 6, (200, 2))
    inside = z.contains(p)
    again = pickle.loads(pickle.dumps(z))
    assert again.index.edges is None  # nothing of GEOS travels
    assert (again.contains(p) == inside).all() and shapely.is_prepared(again._shapes[0][1])


def test_a_segment_with_a_non_finite_end_reads_as_the_closed_form_does():
    z = Prisms.from_polygons([star(np.random.default_rng(4), 40)], [0.0], [1.0], [0.2], ["z"])
    a = np.array([[[np.nan, 0.0]], [[9.0, 9.0]], [[0.0, 0.0]]])
    b = np.array([[[1.0, 1.0]], [[np.inf, 9.0]], [[9.0, 0.0]]])
    want = dense(z.boundary_distance, a, b)
    got = indexed(z.boundary_distance, a, b)
    assert np.array_equal(got[0], want[0], equal_nan=True) and (got[1] == want[1]).all()
