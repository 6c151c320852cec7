"""Adaptive rings on planted obstacle bands, and the vectorised statistics against a slow loop."""

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.env.build import build_dataset
from vastpath.errors import InputError
from vastpath.layer1.decomposition import (
    SUMS,
    band_boundaries,
    build_map,
    merge_boundaries,
    row_blocks,
    sector_counts,
    subregion_statistics,
    subregion_sums,
)
from vastpath.layer1.graph import successor_table
from vastpath.layer1.probability import grade, selection_probability
from vastpath.layer1.probmap import ProbabilityMap, subregion_labels
from vastpath.scenario import Probability, builtin


def planted(radius_km, cell_km, obstacle_of, start=(-0.9, 0.3), seed=0):
    """A Dataset shaped like the environment: random fields, obstacles ``obstacle_of(rho, deg)``.

    ``start`` is given as a fraction of the radius.
    """
    n = int(np.ceil(2 * radius_km / cell_km))
    c = -radius_km + cell_km * (np.arange(n) + 0.5)
    X, Y = np.meshgrid(c, c)
    rho, deg = np.hypot(X, Y), np.degrees(np.mod(np.arctan2(Y, X), 2 * np.pi))
    rng = np.random.default_rng(seed)
    return xr.Dataset(
        {
            "elevation": (("y", "x"), rng.uniform(0, 6000, X.shape)),
            "visibility": (("y", "x"), rng.uniform(0.5, 10, X.shape)),
            "wind": (("y", "x"), rng.uniform(0, 30, X.shape)),
            "obstacle": (("y", "x"), obstacle_of(rho, deg)),
        },
        coords={"x": c, "y": c},
        attrs={
            "resolution_km": cell_km,
            "radius_km": radius_km,
            "start_x_km": start[0] * radius_km,
            "start_y_km": start[1] * radius_km,
        },
    )


def scenario_for(ds, **decomposition):
    s = builtin("paper").model_copy(deep=True)
    s.airspace.target_latlon = (10.0, 11.0)
    s.airspace.start_latlon = (10.0, 10.0)
    s.airspace.start_km = None  # geo-referenced: the start comes from the Dataset
    for k, v in decomposition.items():
        setattr(s.decomposition, k, v)
    return s


# ------------------------------------------------------------------ ring rule, hand cases


def test_band_boundaries_are_run_starts_and_ends():
    fraction = np.array([0, 0, 0.1, 0.2, 0, 0, 0.06, 0.01])
    assert band_boundaries(fraction, 2.0, 0.05).tolist() == [4, 8, 12, 14]


def test_band_reaching_the_outer_bin_ends_at_the_last_bin_edge():
    assert band_boundaries(np.array([0, 0.5, 0.5]), 1.0, 0.05).tolist() == [1, 3]


def test_merge_collapses_narrow_band_keeps_wide_band_and_splits_wide_ring():
    # band 100-110 (narrower than 60) -> 105; band 300-400 keeps both ends;
    # ring 400-700 is wider than 200 -> split in two at 550
    edges = merge_boundaries(np.array([100, 110, 300, 400]), 700, 60, 200)
    assert edges.tolist() == pytest.approx([0, 105, 300, 400, 550, 700])


def test_merge_chains_close_bands_into_one_zone():
    # 30 km gaps chain 200..290 into one group wider than 60 km: its two ends stay
    edges = merge_boundaries(np.array([200, 230, 260, 290]), 500, 60, 300)
    assert edges.tolist() == pytest.approx([0, 200, 290, 500])


def test_merge_drops_boundaries_near_the_target_and_the_rim():
    edges = merge_boundaries(np.array([30, 40, 680, 690]), 700, 60, 200)
    assert edges.tolist() == pytest.approx([0, 175, 350, 525, 700])


@given(
    st.lists(st.floats(0, 1000), max_size=20),
    st.floats(100, 1000),
    st.floats(1, 100),
    st.floats(1, 3),
)
def test_merge_invariants(candidates, radius, min_ring, stretch):
    max_ring = min_ring * stretch
    edges = merge_boundaries(np.array(candidates), radius, min_ring, max_ring)
    widths = np.diff(edges)
    assert edges[0] == 0 and edges[-1] == pytest.approx(radius)
    assert np.all(widths <= max_ring * (1 + 1e-9))
    # rings are at least min_ring wide unless the rim is closer, or a split halved them
    assert np.all(widths >= min(min_ring, max_ring / 2, radius) * (1 - 1e-9))


def test_sector_counts_repeat_the_last_entry():
    assert sector_counts(6, [8, 16, 32]).tolist() == [8, 16, 32, 32, 32, 32]
    assert sector_counts(2, [8, 16, 32]).tolist() == [8, 16]


# ------------------------------------------------------------------ planted bands


def test_rings_start_and_end_at_planted_bands():
    # a full obstacle annulus 200-300 km, an arc band 450-470 km over 60 degrees,
    # sparse noise below the band threshold
    cell = 2.0

    def obstacles(rho, deg):
        noise = np.random.default_rng(1).random(rho.shape) < 0.01
        return noise | ((rho >= 200) & (rho < 300)) | ((rho >= 450) & (rho < 470) & (deg < 60))

    ds = planted(600.0, cell, obstacles)
    edges = build_map(ds, scenario_for(ds, min_ring_km=60, max_ring_km=200)).edges_km
    assert len(edges) == 5
    assert edges[[0, -1]].tolist() == [0, 600]
    assert np.abs(edges[1:-1] - [200, 300, 460]).max() <= cell


def test_wide_airspace_without_obstacles_is_split_evenly():
    ds = planted(500.0, 5.0, lambda rho, deg: np.zeros(rho.shape, bool))
    edges = build_map(ds, scenario_for(ds, min_ring_km=60, max_ring_km=200)).edges_km
    assert edges.tolist() == pytest.approx([0, 500 / 3, 1000 / 3, 500])


# ------------------------------------------------------------------ vectorised pass vs slow loop


def slow_statistics(ds, edges, sectors, settings):
    """Reference: one sub-region at a time, membership by explicit polar bounds."""
    X, Y = np.meshgrid(ds.x.values, ds.y.values)
    rho, phi = np.hypot(X, Y), np.mod(np.arctan2(Y, X), 2 * np.pi)
    f = {v: ds[v].values for v in ("elevation", "visibility", "wind")}
    obstacle = ds.obstacle.values
    p = settings
    spec = {
        "Pe": ("elevation", p.elevation_edges_m, True),
        "Pv": ("visibility", p.visibility_edges_km, False),
        "Pw": ("wind", p.wind_edges_ms, True),
    }
    out = {k: [] for k in ("free_fraction", "Pe", "Pv", "Pw", "mean_elevation_m")}
    for r, n in enumerate(sectors):
        outer = rho <= edges[r + 1] if r == len(sectors) - 1 else rho < edges[r + 1]
        for j in range(n):
            inside = (
                (rho >= edges[r])
                & outer
                & (phi >= 2 * np.pi * j / n)
                & (phi < 2 * np.pi * (j + 1) / n)
            )
            free = inside & ~obstacle
            out["free_fraction"].append(free.sum() / inside.sum())
            for key, (name, e, low) in spec.items():
                g = grade(f[name][free], e, p.grades, low_is_good=low, grading=p.grading)
                out[key].append(g.mean() if free.any() else 0.0)
            out["mean_elevation_m"].append(f["elevation"][inside].mean())
    return {k: np.asarray(v) for k, v in out.items()}


@pytest.mark.parametrize("grading", ["crisp", "fuzzy"])
def test_vectorised_statistics_equal_slow_loop(grading):
    ds = planted(60.0, 1.0, lambda rho, deg: (rho > 20) & (rho < 30) & (deg > 90) | (rho > 55))
    edges, sectors = np.array([0.0, 15.0, 32.0, 60.0]), np.array([4, 8, 8])
    settings = Probability(grading=grading)
    fast = subregion_statistics(subregion_sums(ds, edges, sectors, settings))
    slow = slow_statistics(ds, edges, sectors, settings)
    for key, want in slow.items():
        np.testing.assert_allclose(fast[key], want, rtol=1e-12, atol=1e-12, err_msg=key)
    assert np.any(slow["free_fraction"] < 1) and np.any(slow["free_fraction"] == 1)


def test_sums_are_additive_over_row_blocks():
    ds = planted(40.0, 1.0, lambda rho, deg: rho > 35)
    edges, sectors = np.array([0.0, 20.0, 40.0]), np.array([8, 16])
    whole = subregion_sums(ds, edges, sectors, Probability())
    parts = sum(subregion_sums(b, edges, sectors, Probability()) for b in row_blocks(ds, 250))
    assert len(list(row_blocks(ds, 250))) > 3
    np.testing.assert_allclose(parts, whole)


@settings(max_examples=30)
@given(st.lists(st.tuples(st.floats(-700, 700), st.floats(-700, 700)), min_size=1, max_size=40))
def test_labels_agree_with_probability_map_locate(points):
    pm = ProbabilityMap.random(0)
    pts = np.asarray(points)
    want = pm.locate(pts)
    got = subregion_labels(pts[:, 0], pts[:, 1], pm.edges_km, pm.sectors)
    near_rim = np.isclose(np.hypot(pts[:, 0], pts[:, 1]), pm.edges_km[-1])
    assert np.array_equal(got[~near_rim], want[~near_rim])


# ------------------------------------------------------------------ build_map


def test_build_map_blocks_fully_obstructed_sub_regions():
    # an obstacle zone 99-160.5 km (on radial bin edges) over 0-90 degrees forms its own ring;
    # its two sectors there are fully obstructed and blocked, the rest of the ring is open
    ds = planted(300.0, 1.5, lambda rho, deg: (rho >= 99) & (rho < 160.5) & (deg < 90))
    m = build_map(ds, scenario_for(ds, sectors=[8], min_ring_km=40, max_ring_km=150))
    assert m.edges_km.tolist() == pytest.approx([0, 99, 160.5, 300])
    ring1 = m.ring_of == 1
    assert m.blocked[ring1].tolist() == [True, True] + [False] * 6
    assert np.all(m.P[m.blocked] == 0) and np.all(m.P[~m.blocked] > 0)
    assert set(m.stats) >= {"free_fraction", "Pe", "Pv", "Pw", "mean_elevation_m"}
    assert m.start_km.tolist() == pytest.approx([-270, 90])


def test_build_map_takes_the_start_from_the_scenario():
    ds = planted(300.0, 3.0, lambda rho, deg: np.zeros(rho.shape, bool))
    s = builtin("paper").model_copy(deep=True)
    s.airspace.start_km, s.airspace.radius_km = (-200.0, 100.0), 300.0
    assert build_map(ds, s).start_km.tolist() == [-200, 100]


def test_build_map_rejects_a_blocked_start():
    # the start (bearing 162 degrees) sits in an obstacle zone covering its whole sub-region
    ds = planted(300.0, 1.5, lambda rho, deg: (rho >= 99) & (deg >= 134) & (deg <= 181))
    with pytest.raises(InputError, match=r"airspace\.start_km"):
        build_map(ds, scenario_for(ds, sectors=[8], min_ring_km=40, max_ring_km=300))


def test_build_map_rejects_sub_regions_without_cells():
    ds = planted(50.0, 10.0, lambda rho, deg: np.zeros(rho.shape, bool))
    with pytest.raises(InputError, match="resolution_km"):
        build_map(ds, scenario_for(ds, sectors=[64], min_ring_km=10, max_ring_km=50))


# ------------------------------------------------------------------ built-in scenarios


def open_route(m):
    """Whether a chain of unblocked Eq. 11 successors leads from the start to the innermost ring."""
    succ = successor_table(m.sectors)
    reach = {m.start_subregion}
    for _ in range(m.start_ring):
        reach = {int(k) for s in reach for k in succ[s] if k >= 0 and not m.blocked[k]}
    return bool(reach)


@pytest.mark.parametrize(
    ("name", "edges"),
    [
        ("paper", [0, 80, 200, 310, 460, 540, 700]),  # the paper's Sec. 4.3 decomposition
        ("m1", [0, 150, 330, 520, 700]),
        ("m2", [0, 70, 150, 230, 292, 390, 450, 530, 610, 700]),
    ],
)
def test_builtin_scenarios_rings_free_start_and_open_route(name, edges):
    s = builtin(name)
    ds = build_dataset(s)
    m = build_map(ds, s)
    # the design targets; 10 km leaves room for changes of the synthetic field generator
    assert m.edges_km == pytest.approx(edges, abs=10.0)
    i = np.abs(ds.y.values - m.start_km[1]).argmin()
    j = np.abs(ds.x.values - m.start_km[0]).argmin()
    assert not ds.obstacle.values[i, j]
    assert open_route(m)
    assert not any(m.blocked[m.ring_of == r].all() for r in range(m.n_rings))


def test_build_map_rejects_missing_values_inside_the_airspace():
    ds = planted(50.0, 2.0, lambda rho, deg: np.zeros(rho.shape, bool))
    ds["visibility"][10, 20] = np.nan
    with pytest.raises(InputError, match=r"environment\.visibility"):
        build_map(ds, scenario_for(ds, sectors=[4], min_ring_km=10, max_ring_km=50))


@settings(max_examples=15, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(0.0, 0.9),
    st.integers(40, 800),
    st.sampled_from(["crisp", "fuzzy"]),
)
def test_statistics_invariants_on_random_rasters(seed, obstacle_share, block_cells, grading):
    rng = np.random.default_rng(seed)
    ds = planted(20.0, 1.0, lambda rho, deg: rng.random(rho.shape) < obstacle_share, seed=seed)
    edges, sectors = np.array([0.0, 8.0, 20.0]), np.array([4, 8])
    settings_ = Probability(grading=grading)
    sums = sum(subregion_sums(b, edges, sectors, settings_) for b in row_blocks(ds, block_cells))
    np.testing.assert_allclose(sums, subregion_sums(ds, edges, sectors, settings_))
    X, Y = np.meshgrid(ds.x.values, ds.y.values)
    assert sums[SUMS.index("cells")].sum() == np.sum(np.hypot(X, Y) <= 20.0)
    stats = subregion_statistics(sums)
    P = selection_probability(stats["free_fraction"], stats["Pe"], stats["Pv"], stats["Pw"])
    assert np.all((stats["free_fraction"] >= 0) & (stats["free_fraction"] <= 1))
    for key in ("Pe", "Pv", "Pw"):
        g = stats[key]
        assert np.all((g == 0) | ((g >= 0.2 - 1e-12) & (g <= 0.8 + 1e-12)))
    assert np.all((P >= 0) & (P <= 0.8 * stats["free_fraction"] + 1e-12))
