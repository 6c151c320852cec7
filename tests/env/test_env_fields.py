"""Synthetic fields: seeded, correlated as specified, free background, features where planted."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.env.build import build_dataset, grid_axis_km
from vastpath.env.factors import FACTORS, factor_masks
from vastpath.env.fields import (
    arc_distance_km,
    feature_weight,
    gaussian_random_field,
    lattice_noise,
    soft_limit,
    synthetic_field,
)
from vastpath.errors import InputError
from vastpath.scenario import Feature, RasterField, SyntheticField


def test_same_spec_same_field_bit_for_bit_and_seed_matters():
    x = grid_axis_km(100.0, 2.0)
    spec = SyntheticField(seed=3, mean=2000.0, std=800.0, correlation_km=20.0)
    elevation = FACTORS["elevation"]
    a = synthetic_field(spec, elevation, 5200.0, x, x)
    b = synthetic_field(spec, elevation, 5200.0, x, x)
    c = synthetic_field(spec.model_copy(update={"seed": 4}), elevation, 5200.0, x, x)
    assert a.dtype == np.float32 and a.shape == (len(x), len(x))
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)


def test_build_environment_is_deterministic(paper_scenario, paper_env):
    again = build_dataset(paper_scenario)
    assert again.identical(paper_env)


def test_background_has_the_requested_mean_and_std_when_the_threshold_is_far():
    x = grid_axis_km(150.0, 1.5)
    for factor in (FACTORS["wind"], FACTORS["elevation"]):  # Gaussian and ridged backgrounds
        spec = SyntheticField(seed=1, mean=90.0, std=4.0, correlation_km=15.0)
        f = synthetic_field(spec, factor, 1e6, x, x).astype(float)
        assert f.mean() == pytest.approx(90.0, abs=1e-4)
        assert f.std() == pytest.approx(4.0, abs=1e-4)


def test_gaussian_field_correlation_follows_exp_minus_r2_over_2l2():
    n, ell = 600, 6.0
    axis = np.arange(n, dtype=float)  # 1 km spacing
    g = gaussian_random_field(axis, axis, ell, seed=0).astype(float)
    assert abs(g.mean()) < 0.1  # lag 0 below checks the unit variance set by Parseval
    for lag in (0, 3, 6, 12):
        along_x = np.mean(g[:, : n - lag] * g[:, lag:])
        along_y = np.mean(g[: n - lag, :] * g[lag:, :])
        expected = np.exp(-(lag**2) / (2 * ell**2))
        assert 0.5 * (along_x + along_y) == pytest.approx(expected, abs=0.05), lag


def test_gaussian_field_is_the_same_at_a_point_whatever_the_grid():
    small = np.arange(-100.0, 100.0, 1.0)
    big = np.arange(-300.0, 250.0, 0.5)  # other extent, other resolution, same points inside
    a = gaussian_random_field(small, small, 10.0, seed=3)
    b = gaussian_random_field(big, big, 10.0, seed=3)
    i = np.searchsorted(big, small)
    assert np.array_equal(big[i], small)
    assert np.abs(a - b[np.ix_(i, i)]).max() < 1e-3
    # and a different seed or stream is a different field
    other = gaussian_random_field(small, small, 10.0, seed=3, stream=1)
    assert abs(np.corrcoef(a.ravel(), other.ravel())[0, 1]) < 0.2


def test_lattice_noise_is_standard_normal_and_position_determined():
    iy, ix = np.arange(-200, 200), np.arange(50, 450)
    z = lattice_noise(5, 0, iy, ix)
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1.0) < 0.01
    assert abs(np.mean(z[:, :-1] * z[:, 1:])) < 0.01  # white: neighbours uncorrelated
    assert np.array_equal(lattice_noise(5, 0, iy[10:20], ix[::7]), z[10:20, ::7])


def test_lattice_noise_is_the_same_in_any_blocks(monkeypatch):
    import vastpath.env.fields as fields

    iy, ix = np.arange(-20, 17), np.arange(3, 41)
    monkeypatch.setattr(fields, "NOISE_BLOCK", 10**9)
    whole = lattice_noise(2, 1, iy, ix)  # one block
    for block in (1, 3 * len(ix) + 5, 10 * len(ix)):  # rows one by one, 3 and 10 rows a block
        monkeypatch.setattr(fields, "NOISE_BLOCK", block)
        assert np.array_equal(lattice_noise(2, 1, iy, ix), whole)


def test_paper_scene_is_the_same_landscape_at_two_resolutions(make_scenario):
    coarse = build_dataset(make_scenario(resolution_km=10.0))
    fine = build_dataset(make_scenario(resolution_km=5.0))
    # the 10 km centres lie on cell corners of the 5 km grid: average the four cells around
    f = fine["elevation"].values.astype(float)
    quad = 0.25 * (f[:-1, :-1] + f[1:, :-1] + f[:-1, 1:] + f[1:, 1:])
    i = np.searchsorted(0.5 * (fine["x"].values[:-1] + fine["x"].values[1:]), coarse["x"].values)
    c = coarse["elevation"].values.astype(float)
    # 0.997 measured; another elevation seed (same features) gives 0.42
    assert np.corrcoef(c.ravel(), quad[np.ix_(i, i)].ravel())[0, 1] > 0.99


def test_arc_distance_hand_computed():
    east = Feature(range_km=100.0, bearing_deg=90.0, arc_deg=60.0, value=1.0)
    x = np.array([100.0, 150.0, 0.0, 0.0, 100 * np.sin(np.radians(120.0))])
    y = np.array([0.0, 0.0, 100.0, 0.0, 100 * np.cos(np.radians(120.0))])
    # on the arc; 50 km outward; due north: 60 deg past the arc's end at bearing 60,
    # chord 2 R sin(30 deg) = 100; the centre: R; the arc's end point itself
    assert np.allclose(arc_distance_km(x, y, east), [0.0, 50.0, 100.0, 100.0, 0.0], atol=1e-9)
    ring = Feature(range_km=50.0, bearing_deg=0.0, arc_deg=360.0, value=1.0)
    assert np.allclose(arc_distance_km(np.array([-30.0]), np.array([-40.0]), ring), [0.0])


def test_feature_weight_profile():
    d = np.array([0.0, 5.0, 7.5, 10.0, 12.5, 15.0, 40.0])
    w = feature_weight(d, width_km=10.0)
    assert np.allclose(w, [1.0, 1.0, 0.84375, 0.5, 0.15625, 0.0, 0.0])
    assert np.all(np.diff(w) <= 0)


@given(
    st.floats(-1e4, 1e4),
    st.floats(1e-3, 1e4),
    st.booleans(),
    st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=50),
)
def test_soft_limit_never_reaches_the_limit_and_keeps_order(knee, gap, upward, values):
    limit = knee + gap if upward else knee - gap
    v = np.sort(np.asarray(values, dtype=np.float32))
    out = soft_limit(v, knee, limit)
    # float32 may round onto the limit itself, never past it
    assert not np.any(out > np.float32(limit) if upward else out < np.float32(limit))
    assert np.all(np.diff(out) >= 0)
    untouched = v <= knee if upward else v >= knee
    assert np.array_equal(out[untouched], v[untouched])


def test_background_alone_never_makes_an_obstacle():
    # a wide, rough background whose raw tail crosses every threshold by far
    x = grid_axis_km(200.0, 2.0)
    for kind, factor, mean, std in (
        ("elevation", FACTORS["elevation"], 3000.0, 3000.0),
        ("visibility", FACTORS["visibility"], 4.0, 5.0),
        ("wind", FACTORS["wind"], 12.0, 15.0),
    ):
        spec = SyntheticField(seed=5, mean=mean, std=std, correlation_km=20.0)
        th = {"elevation": 5200.0, "visibility": 0.8, "wind": 25.0}[kind]
        f = synthetic_field(spec, factor, th, x, x)
        assert not np.any(f > th if factor.obstacle_above else f < th), kind
        assert not np.any(f.astype(float) > th if factor.obstacle_above else f.astype(float) < th)


def _footprints(scenario, x, y):
    """Per factor: distance of every cell to each planted feature's centre curve."""
    out = {}
    for kind in FACTORS:
        spec = getattr(scenario.environment, kind)
        out[kind] = [(f, arc_distance_km(x[None, :], y[:, None], f)) for f in spec.features]
    return out


@pytest.mark.parametrize("name", ["paper", "m1", "m2"])
def test_obstacle_cells_are_exactly_the_cores_of_the_walls(name, make_scenario):
    scenario = make_scenario(name)
    ds = build_dataset(scenario)
    x, y = ds["x"].values, ds["y"].values
    masks = factor_masks(ds)
    walls_any = np.zeros(ds["obstacle"].shape, dtype=bool)
    for kind, features in _footprints(scenario, x, y).items():
        factor = FACTORS[kind]
        cores = np.zeros_like(walls_any)
        for feature, d in features:
            if factor.breaks(np.float64(feature.value), ds.attrs[factor.threshold_attr]):
                cores |= d <= 0.5 * feature.width_km
        assert np.array_equal(masks[kind], cores), kind
        walls_any |= cores
    assert ds["obstacle"].values.sum() > 0
    assert np.array_equal(ds["obstacle"].values, walls_any)


def test_a_wall_runs_from_the_threshold_at_its_core_edge_to_its_value_on_the_centre_line():
    x = grid_axis_km(150.0, 0.5)
    wall = Feature(range_km=60.0, bearing_deg=90.0, arc_deg=120.0, width_km=20.0, value=7000.0)
    spec = SyntheticField(seed=1, mean=2600.0, std=1200.0, correlation_km=30.0, features=[wall])
    e = synthetic_field(spec, FACTORS["elevation"], 5200.0, x, x).astype(float)
    d = arc_distance_km(x[None, :], x[:, None], wall)
    core = d <= 10.0
    expected = 5200.0 + (7000.0 - 5200.0) * (1.0 - (d[core] / 10.0) ** 2)
    assert np.allclose(e[core], expected, atol=0.1)  # the hair past the threshold: 0.052 m
    assert e[core].min() > 5200.0 and e[core].max() == pytest.approx(7000.0, abs=5.0)
    ring = (d > 10.0) & (d < 30.0)  # the foothills rise towards the threshold, never past it
    assert e[ring].max() < 5200.0 and e[ring].max() > 5150.0


def test_overlapping_walls_make_the_union_of_their_cores():
    x = grid_axis_km(150.0, 1.0)
    walls = [
        Feature(range_km=r, bearing_deg=0.0, arc_deg=360.0, width_km=20.0, value=0.3)
        for r in (60.0, 75.0)  # cores 50-70 and 65-85 km: one band 50-85 km
    ]
    spec = SyntheticField(seed=2, mean=8.0, std=3.0, correlation_km=30.0, features=walls)
    blocked = synthetic_field(spec, FACTORS["visibility"], 0.8, x, x) < 0.8
    rho = np.hypot(x[None, :], x[:, None])
    assert np.array_equal(blocked, (rho >= 50.0) & (rho <= 85.0))


def test_a_later_free_feature_overrides_an_earlier_one():
    x = grid_axis_km(100.0, 1.0)
    first = Feature(range_km=40.0, bearing_deg=0.0, arc_deg=360.0, width_km=20.0, value=1000.0)
    later = first.model_copy(update={"value": 3000.0})
    spec = SyntheticField(seed=2, mean=2600.0, std=500.0, features=[first, later])
    e = synthetic_field(spec, FACTORS["elevation"], 5200.0, x, x)
    d = arc_distance_km(x[None, :], x[:, None], first)
    assert np.all(e[d <= 10.0] == np.float32(3000.0))


def test_a_free_feature_value_makes_no_obstacle(make_scenario):
    s = make_scenario()
    s.environment.elevation.features = [
        Feature(range_km=300.0, bearing_deg=45.0, arc_deg=90.0, width_km=40.0, value=300.0)
    ]
    ds = build_dataset(s)
    d = arc_distance_km(
        ds["x"].values[None, :], ds["y"].values[:, None], s.environment.elevation.features[0]
    )
    assert np.all(ds["elevation"].values[d <= 20.0] == np.float32(300.0))
    assert not factor_masks(ds)["elevation"].any()


def test_clip_to_min_and_max_and_the_physical_floor():
    x = grid_axis_km(100.0, 2.0)
    feature = Feature(range_km=50.0, bearing_deg=0.0, arc_deg=360.0, width_km=10.0, value=24.0)
    spec = SyntheticField(seed=2, mean=9.0, std=6.0, max=20.0, features=[feature])
    with pytest.raises(InputError, match=r"^environment\.wind\.features\[0\]\.value: "):
        synthetic_field(spec, FACTORS["wind"], 25.0, x, x)
    spec.max = 24.0
    f = synthetic_field(spec, FACTORS["wind"], 25.0, x, x)
    assert f.min() == 0.0 and f.max() == 24.0  # no negative wind speed without a min


def test_background_beyond_the_threshold_is_an_input_error(make_scenario):
    s = make_scenario()
    s.environment.visibility.mean = 0.5
    with pytest.raises(InputError, match=r"^environment\.visibility\.mean: "):
        build_dataset(s)
    s = make_scenario()
    s.environment.elevation.min = 6000.0
    with pytest.raises(InputError, match=r"^environment\.elevation\.min: "):
        build_dataset(s)
    s = make_scenario()
    s.environment.wind.min, s.environment.wind.max = 10.0, 5.0
    with pytest.raises(InputError, match=r"^environment\.wind\.max: "):
        build_dataset(s)


def test_file_source_fails_with_a_one_line_input_error(make_scenario, tmp_path):
    s = make_scenario()
    s.airspace.target_latlon = (30.0, 90.0)
    s.environment.elevation = RasterField(path=tmp_path / "missing-dem.tif")
    with pytest.raises(InputError) as err:
        build_dataset(s)
    assert "\n" not in str(err.value)


@settings(max_examples=25, deadline=None)
@given(
    st.sampled_from(["elevation", "visibility", "wind"]),
    st.floats(0.0, 180.0),
    st.floats(-360.0, 360.0),
    st.floats(5.0, 360.0),
    st.floats(8.0, 40.0),
    st.integers(0, 2**16),
)
def test_any_planted_wall_blocks_exactly_its_core(kind, range_km, bearing, arc, width, seed):
    value = {"elevation": 7000.0, "visibility": 0.2, "wind": 35.0}[kind]
    feature = Feature(
        range_km=range_km, bearing_deg=bearing, arc_deg=arc, width_km=width, value=value
    )
    mean, std = {"elevation": (2600.0, 1500.0), "visibility": (6.0, 4.0), "wind": (12, 8)}[kind]
    spec = SyntheticField(seed=seed, mean=mean, std=std, correlation_km=30.0, features=[feature])
    x = grid_axis_km(250.0, 4.0)
    factor = FACTORS[kind]
    threshold = {"elevation": 5200.0, "visibility": 0.8, "wind": 25.0}[kind]
    blocked = factor.breaks(synthetic_field(spec, factor, threshold, x, x), threshold)
    d = arc_distance_km(x[None, :], x[:, None], feature)
    assert np.array_equal(blocked, d <= 0.5 * width)


def test_pinned_values_of_a_seeded_field():
    """Pins the generator: a change of recipe (noise order, filter, ridges) must be deliberate.
    Tolerance covers ulp differences of float32 exp/tanh between CPUs, not a new field."""
    x = grid_axis_km(200.0, 4.0)
    feature = Feature(range_km=120, bearing_deg=45, arc_deg=90, width_km=20, value=6500)
    spec = SyntheticField(
        seed=7, mean=2600.0, std=1100.0, correlation_km=40.0, min=0.0, features=[feature]
    )
    e = synthetic_field(spec, FACTORS["elevation"], 5200.0, x, x)
    cells = ((0, 0), (50, 50), (99, 10), (80, 80))
    assert [e[c] for c in cells] == pytest.approx([232.49, 2981.114, 1455.552, 359.702], rel=1e-4)
    assert int((e > 5200.0).sum()) == 254  # exactly the wall's core cells
    spec = SyntheticField(seed=8, mean=8.0, std=3.0, correlation_km=60.0)
    v = synthetic_field(spec, FACTORS["visibility"], 0.8, x, x)
    assert [v[c] for c in cells] == pytest.approx([6.9421, 6.849, 9.0702, 13.9159], rel=1e-4)


def test_catmull_rom_weights_reproduce_quadratics():
    from vastpath.env.fields import _cubic_weights

    spacing, first, n = 2.5, -10, 30
    lattice = (first + np.arange(n)) * spacing
    at = np.random.default_rng(4).uniform(lattice[1], lattice[-3], 200)
    w = _cubic_weights(at, first, spacing, n)
    assert np.allclose(w.sum(axis=1), 1.0)
    for f in (lambda t: 3.0 - 2.0 * t, lambda t: 0.3 * t**2 - t):
        assert np.allclose(w @ f(lattice), f(at), atol=1e-9)


def test_equal_seeds_still_give_independent_factors():
    x = grid_axis_km(200.0, 4.0)
    spec = SyntheticField(seed=0, mean=10.0, std=3.0, correlation_km=60.0)
    vis = synthetic_field(spec, FACTORS["visibility"], 0.8, x, x)
    wind = synthetic_field(spec, FACTORS["wind"], 25.0, x, x)
    assert abs(np.corrcoef(vis.ravel(), wind.ravel())[0, 1]) < 0.3
