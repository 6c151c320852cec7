"""Polygonal no-fly prisms and the geofence: closed form against hand values and dense
sampling."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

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
