"""ProbabilityMap geometry, indexing and serialisation against independent computations."""

import json

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.layer1.corridor import Corridor
from vastpath.layer1.probmap import (
    ProbabilityMap,
    annular_sector_geometry,
    grid_labels,
    subregion_labels,
)


def test_annular_sector_area_and_centroid_match_monte_carlo():
    rng = np.random.default_rng(0)
    r_in, r_out, phi0, phi1 = 100.0, 250.0, 0.3, 1.1
    # uniform samples in the bounding annulus, kept inside the sector
    n = 400_000
    r = np.sqrt(rng.uniform(r_in**2, r_out**2, n))
    phi = rng.uniform(phi0, phi1, n)
    pts = np.stack([r * np.cos(phi), r * np.sin(phi)], axis=-1)
    area, centroid = annular_sector_geometry(
        np.array(r_in), np.array(r_out), np.array(phi0), np.array(phi1)
    )
    assert np.isclose(area, 0.5 * (phi1 - phi0) * (r_out**2 - r_in**2))
    assert np.allclose(centroid, pts.mean(axis=0), atol=0.5)


def test_full_disc_sector_areas_add_up():
    m = ProbabilityMap.random(3)
    assert np.isclose(m.area_km2.sum(), np.pi * m.edges_km[-1] ** 2)


def test_locate_inverts_bounds():
    m = ProbabilityMap.random(1)
    b = m.bounds
    mid_r = 0.5 * (b[:, 0] + b[:, 1])
    mid_phi = 0.5 * (b[:, 2] + b[:, 3])
    pts = np.stack([mid_r * np.cos(mid_phi), mid_r * np.sin(mid_phi)], axis=-1)
    assert np.array_equal(m.locate(pts), np.arange(m.n_subregions))
    assert m.locate(np.array([1000.0, 0.0])) == -1


@settings(max_examples=50, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_start_subregion_is_free_and_in_the_outer_ring(seed):
    m = ProbabilityMap.random(seed)
    assert not m.blocked[m.start_subregion]
    assert m.start_ring == m.n_rings - 1
    assert np.all(m.P[m.blocked] == 0)


def test_json_round_trip_and_public_keys():
    m = ProbabilityMap.random(2)
    d = json.loads(json.dumps(m.to_json_dict()))
    assert {"rings", "subregions", "connectivity"} <= set(d)
    assert set(d["rings"][0]) == {"r_inner_km", "r_outer_km", "sectors"}
    assert {"ring", "sector", "P", "blocked", "centroid_km", "area_km2"} <= set(d["subregions"][0])
    back = ProbabilityMap.from_json_dict(d)
    assert np.array_equal(back.P, m.P) and np.array_equal(back.blocked, m.blocked)
    assert np.array_equal(back.edges_km, m.edges_km)


def test_corridor_round_trip():
    m = ProbabilityMap.random(4)
    seq = [m.start_subregion, m.index(4, 20), m.index(3, 20), m.index(2, 20), 20 // 2 + 8, 5]
    c = Corridor.from_sequence(m, seq)
    back = Corridor.from_json_dict(json.loads(json.dumps(c.to_json_dict())))
    assert np.array_equal(back.subregions, c.subregions)
    assert np.allclose(back.bounds, m.bounds[seq])


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    n=st.integers(1, 120),
    half_km=st.sampled_from([80.0, 200.0, 310.0, 700.0, 731.5]),
    shift=st.sampled_from([0.0, 0.5]),
    rows=st.integers(1, 90),
    sectors=st.sampled_from([(8, 16, 32, 32, 32, 32), (4, 4, 8, 8, 8, 16), (1, 2, 2, 4, 4, 4)]),
)
def test_grid_labels_equal_subregion_labels_cell_for_cell(n, half_km, shift, rows, sectors):
    # cell centres on the axes, on ring edges (80, 200, 310 km) and past the rim are included
    x = np.linspace(-half_km, half_km, 2 * n + 1) + shift * half_km / n
    y = np.linspace(-half_km, half_km, rows)
    edges = np.asarray(ProbabilityMap.random(0).edges_km)
    want = subregion_labels(x[None, :], y[:, None], edges, np.asarray(sectors))
    assert np.array_equal(grid_labels(x, y, edges, np.asarray(sectors)), want)


def test_grid_labels_on_the_diagonals_and_axes_of_a_symmetric_grid():
    # x = y = 0 and |x| = |y| lie on sector rays of 8 sectors: every tie is resolved as by
    # subregion_labels, and a 1 x 1 raster at the target is sub-region 0
    c = np.arange(-50.0, 51.0, 5.0)
    edges, sectors = np.array([0.0, 20.0, 70.0]), np.array([8, 8])
    want = subregion_labels(c[None, :], c[:, None], edges, sectors)
    assert np.array_equal(grid_labels(c, c, edges, sectors), want)
    assert grid_labels(np.zeros(1), np.zeros(1), edges, sectors).tolist() == [[0]]


def test_grid_labels_on_rows_within_rounding_of_the_x_axis():
    # phi = pi - y / |x| rounds to pi for some cells of such a row and not for others
    x = np.linspace(-700.0, 700.0, 4001)
    y = np.array([-1e-13, -0.0, 0.0, 1e-15, 1e-13, 3e-11])
    edges, sectors = np.array([0.0, 300.0, 700.0]), np.array([16, 32])
    want = subregion_labels(x[None, :], y[:, None], edges, sectors)
    assert {7, 8} <= set(want[-2].tolist())  # the inner ring's sectors 7 and 8 in one row
    assert np.array_equal(grid_labels(x, y, edges, sectors), want)
