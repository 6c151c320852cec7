"""Cylinders cover every obstacle cell; clearances in closed form match a dense oracle."""

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from vastpath.env.build import environment_dataset, grid_axis_km
from vastpath.env.factors import cause_masks
from vastpath.env.obstacles import (
    Cylinders,
    cylinders_from_mask,
    point_clearance_km,
    segment_clearance_km,
)
from vastpath.errors import InputError
from vastpath.scenario import ObstacleThresholds


def _cells_covered(ds, cyl, mask, need_top):
    """For each cell of ``mask``: is its whole square inside one cylinder whose top is at
    least ``need_top`` of the cell (corners in the disc suffice: the disc is convex)?"""
    iy, ix = np.nonzero(mask)
    half = 0.5 * ds.attrs["resolution_km"]
    x, y = ds["x"].values[ix], ds["y"].values[iy]
    inside = np.ones((len(ix), len(cyl)), dtype=bool)
    for sx in (-half, half):
        for sy in (-half, half):
            d = np.hypot(x[:, None] + sx - cyl.xy_km[:, 0], y[:, None] + sy - cyl.xy_km[:, 1])
            inside &= d <= cyl.radius_km + 1e-9
    inside &= cyl.top_m >= need_top[iy, ix][:, None]
    return inside.any(axis=1)


def _check_cover(ds, cyl, max_radius):
    assert np.all(cyl.radius_km <= max_radius + 1e-9)
    weather = (ds["visibility"].values < ds.attrs["visibility_threshold_km"]) | (
        ds["wind"].values > ds.attrs["wind_threshold_ms"]
    )
    terrain = ds["elevation"].values > ds.attrs["elevation_threshold_m"]
    # weather cells need a full-column cylinder; terrain cells one that reaches their height
    assert np.all(_cells_covered(ds, cyl, weather, np.full(weather.shape, np.inf)))
    assert np.all(_cells_covered(ds, cyl, terrain, ds["elevation"].values.astype(float)))


@pytest.mark.parametrize("max_radius", [8.0, 20.0, 3.6])
def test_cylinders_cover_every_obstacle_cell_of_a_planted_scene(planted_env, max_radius):
    cyl = cylinders_from_mask(planted_env, max_radius_km=max_radius)
    _check_cover(planted_env, cyl, max_radius)
    assert set(np.unique(cyl.cause)) == {"elevation", "visibility", "wind"}
    assert np.all(np.isinf(cyl.top_m[cyl.cause != "elevation"]))
    terrain = cyl.top_m[cyl.cause == "elevation"]
    assert np.all((terrain > 5200.0) & (terrain <= planted_env["elevation"].values.max()))


def test_cylinders_cover_every_obstacle_cell_of_the_paper_scene(paper_env):
    _check_cover(paper_env, cylinders_from_mask(paper_env), 8.0)


def _dataset(elevation, visibility, wind, res):
    n = elevation.shape[0]
    x = grid_axis_km(n * res / 2, res)
    grids = {"elevation": elevation, "visibility": visibility, "wind": wind}
    return environment_dataset(x, x, grids, ObstacleThresholds(), (x[0], x[0]), n * res / 2)


@settings(max_examples=40, deadline=None)
@given(
    arrays(np.float32, (24, 24), elements=st.sampled_from([1000.0, 5300.0, 7000.0])),
    arrays(np.bool_, (24, 24)),
    arrays(np.bool_, (24, 24)),
    st.sampled_from([1.0, 1.5, 4.0]),
    st.floats(1.0, 12.0),
)
def test_cylinders_cover_random_masks(elevation, low_vis, high_wind, res, max_radius):
    assume(max_radius >= res / np.sqrt(2))
    visibility = np.where(low_vis & (np.arange(24) % 3 == 0), 0.5, 5.0).astype(np.float32)
    wind = np.where(high_wind & (np.arange(24)[:, None] % 4 == 0), 30.0, 5.0).astype(np.float32)
    ds = _dataset(elevation, visibility, wind, res)
    cyl = cylinders_from_mask(ds, max_radius_km=max_radius)
    _check_cover(ds, cyl, max_radius)
    assert len(cyl) <= int(ds["obstacle"].values.sum())


def test_one_cell_and_a_full_block_by_hand():
    elevation = np.full((6, 6), 100.0, dtype=np.float32)
    elevation[1, 1] = 6000.0
    free = np.full((6, 6), 5.0, dtype=np.float32)
    ds = _dataset(elevation, free, free, 2.0)
    cyl = cylinders_from_mask(ds, max_radius_km=8.0)
    assert len(cyl) == 1
    assert np.allclose(cyl.xy_km[0], [ds["x"].values[1], ds["y"].values[1]])
    assert cyl.radius_km[0] == pytest.approx(np.sqrt(2.0))  # half the cell's diagonal
    assert cyl.top_m[0] == 6000.0 and cyl.cause[0] == "elevation"
    # a 4 x 4 km block of low visibility: one cylinder, radius half its diagonal
    vis = free.copy()
    vis[2:4, 2:4] = 0.1
    cyl = cylinders_from_mask(_dataset(np.full((6, 6), 100.0, np.float32), vis, free, 2.0))
    assert len(cyl) == 1 and cyl.cause[0] == "visibility" and np.isinf(cyl.top_m[0])
    assert np.allclose(cyl.xy_km[0], [0.0, 0.0])
    assert cyl.radius_km[0] == pytest.approx(np.hypot(2.0, 2.0))


def test_no_obstacles_gives_no_cylinders():
    free = np.full((5, 5), 5.0, dtype=np.float32)
    cyl = cylinders_from_mask(_dataset(free, free, free, 1.0))
    assert len(cyl) == 0
    p = np.zeros((3, 3))
    assert point_clearance_km(p, cyl).shape == (3, 0)
    assert segment_clearance_km(p, p, cyl).shape == (3, 0)


@pytest.mark.parametrize("bad", [3.0, 0.0, -1.0, np.inf, np.nan])
def test_max_radius_below_half_a_cell_diagonal_is_an_input_error(paper_env, bad):
    with pytest.raises(InputError, match=r"^max_radius_km: "):
        cylinders_from_mask(paper_env, max_radius_km=bad)  # cells are 5 km


def _groups_by_flood_fill(mask: np.ndarray, tile: int) -> set[tuple]:
    """Brute-force oracle of the grouping: the (8-connected region, tile row, tile column)
    of every cell of ``mask``, regions found by a plain flood fill from their first cell."""
    seen = np.zeros(mask.shape, dtype=bool)
    groups = set()
    for first in zip(*np.nonzero(mask), strict=True):
        if seen[first]:
            continue
        seen[first] = True
        stack = [first]
        while stack:
            i, j = stack.pop()
            groups.add((first, i // tile, j // tile))
            for a in range(max(i - 1, 0), min(i + 2, mask.shape[0])):
                for b in range(max(j - 1, 0), min(j + 2, mask.shape[1])):
                    if mask[a, b] and not seen[a, b]:
                        seen[a, b] = True
                        stack.append((a, b))
    return groups


def test_paper_scene_has_one_cylinder_per_region_and_tile(paper_env):
    cyl = cylinders_from_mask(paper_env, max_radius_km=8.0)
    tile = 2  # floor(sqrt(2) 8 km / 5 km)
    masks = cause_masks(paper_env)
    for cause, mask in masks.items():
        assert (cyl.cause == cause).sum() == len(_groups_by_flood_fill(mask, tile)), cause
    # and no cylinder covers only free cells: each holds a cell centre of its own cause
    x, y = np.meshgrid(paper_env["x"].values, paper_env["y"].values)
    for k in range(len(cyl)):
        own = masks[cyl.cause[k]]
        d = np.hypot(x[own] - cyl.xy_km[k, 0], y[own] - cyl.xy_km[k, 1])
        assert d.min() <= cyl.radius_km[k], k


def test_cylinder_count_of_a_planted_scene_by_hand():
    """12 x 12 cells of 1 km, tiles of floor(sqrt(2) 2.9) = 4 cells. A terrain wall along row
    1 crossed by one wind cell at column 5 (weather wins the cell): two terrain regions,
    columns 0-4 (tiles 0, 1) and 6-11 (tiles 1, 2), four cylinders; a diagonal terrain pair
    (5, 5)-(6, 6) in one tile, one more; two low-visibility cells two columns apart, two
    regions, two cylinders; the wind cell, one."""
    elevation = np.full((12, 12), 100.0, dtype=np.float32)
    elevation[1, :] = 6000.0
    elevation[5, 5] = elevation[6, 6] = 6500.0
    visibility = np.full((12, 12), 5.0, dtype=np.float32)
    visibility[10, 0] = visibility[10, 2] = 0.1
    wind = np.full((12, 12), 5.0, dtype=np.float32)
    wind[1, 5] = 30.0
    cyl = cylinders_from_mask(_dataset(elevation, visibility, wind, 1.0), max_radius_km=2.9)
    assert sorted(cyl.cause.tolist()) == ["elevation"] * 5 + ["visibility"] * 2 + ["wind"]
    pair = np.flatnonzero(cyl.top_m == 6500.0)
    assert len(pair) == 1 and cyl.radius_km[pair[0]] == pytest.approx(np.sqrt(2.0))


# --------------------------------------------------------------------------- clearance

CYL = Cylinders(
    xy_km=[[0.0, 0.0], [10.0, 0.0]],
    radius_km=[1.0, 2.0],
    top_m=[1000.0, np.inf],
    cause=["elevation", "wind"],
)


def test_point_clearance_by_hand():
    p = np.array(
        [
            [3.0, 4.0, 500.0],  # 5 km from the first axis: 4 outside it; 7.28 from the second
            [0.5, 0.0, 999.0],  # inside the first: -0.5
            [3.0, 4.0, 1500.0],  # above the first top
            [0.0, 0.0, 1000.0],  # on the axis, exactly at the top: counts
            [10.0, 0.0, 1e5],  # inside the weather column at any altitude
        ]
    )
    d = point_clearance_km(p, CYL)
    assert d.shape == (5, 2)
    assert np.allclose(d[:, 0], [4.0, -0.5, np.inf, -1.0, np.inf])
    assert np.allclose(
        d[:, 1], [np.hypot(7.0, 4.0) - 2.0, 7.5, np.hypot(7.0, 4.0) - 2.0, 8.0, -2.0]
    )


def test_segment_clearance_by_hand():
    p0 = np.array([[-5.0, 3.0, 500.0], [-5.0, 3.0, 1500.0], [-5.0, 3.0, 1500.0], [-5, 0, 500]])
    p1 = np.array([[5.0, 3.0, 500.0], [5.0, 3.0, 500.0], [5.0, 3.0, 1200.0], [5, 0, 500]])
    d = segment_clearance_km(p0, p1, CYL)
    # level pass 3 km north of the first axis: 2; descending through the top at x = 0:
    # below the top only for x >= 0, nearest point (0, 3): 2; wholly above: inf;
    # straight through the axis: -1 (full penetration)
    assert np.allclose(d[:, 0], [2.0, 2.0, np.inf, -1.0])
    assert np.allclose(d[:3, 1], np.hypot(5.0, 3.0) - 2.0)
    # descending, the part below the top starts after the nearest point: clearance grows
    late = segment_clearance_km(np.array([-5.0, 3.0, 1500.0]), np.array([5.0, 3.0, 900.0]), CYL)
    top_x = -5.0 + 10.0 * (1500.0 - 1000.0) / 600.0
    assert late[0] == pytest.approx(np.hypot(top_x, 3.0) - 1.0)


def _oracle(p0, p1, cyl, n=4001):
    """Dense sampling: min over samples at or below each top of axis distance - radius."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = (1.0 - t) * p0 + t * p1  # the end samples are the end points exactly
    d = np.hypot(pts[:, None, 0] - cyl.xy_km[:, 0], pts[:, None, 1] - cyl.xy_km[:, 1])
    d = np.where(pts[:, None, 2] <= cyl.top_m, d - cyl.radius_km, np.inf)
    return d.min(axis=0), np.hypot(*(p1 - p0)[:2]) / (n - 1)


coord = st.floats(-50.0, 50.0, allow_subnormal=False)
alt = st.floats(0.0, 8000.0, allow_subnormal=False)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(
    st.tuples(coord, coord, alt),
    st.tuples(coord, coord, alt),
    st.lists(
        st.tuples(coord, coord, st.floats(0.1, 20.0), st.one_of(alt, st.just(np.inf))),
        min_size=1,
        max_size=6,
    ),
    st.booleans(),
)
@example(p0=(0.0, 0.0, 1.0), p1=(0.0, 0.0, 1.960756934422499e-114),
         rows=[(0.0, 0.0, 1.0, 0.0)], level=False)  # both ends above the top (found)
def test_segment_clearance_against_dense_sampling(p0, p1, rows, level):
    p0, p1 = np.array(p0), np.array(p1)
    if level:
        p1[2] = p0[2]
    a = np.array(rows)
    cyl = Cylinders(a[:, :2], a[:, 2], a[:, 3], np.full(len(a), "elevation"))
    closed = segment_clearance_km(p0, p1, cyl)
    oracle, step_km = _oracle(p0, p1, cyl)
    assert closed.shape == (len(a),)
    # the part below a top always holds an end point, a sample: both see it or neither
    finite = np.isfinite(oracle)
    assert np.array_equal(np.isfinite(closed), finite)
    # the closed form is no larger than the oracle and no more than one sampling step smaller
    assert np.all(closed[finite] <= oracle[finite] + 1e-9)
    assert np.all(oracle[finite] - closed[finite] <= step_km + 1e-9)


@given(st.tuples(coord, coord, alt), st.tuples(coord, coord, alt))
def test_segment_clearance_is_symmetric_and_degenerates_to_points(p0, p1):
    p0, p1 = np.array(p0), np.array(p1)
    assert np.allclose(
        segment_clearance_km(p0, p1, CYL), segment_clearance_km(p1, p0, CYL), atol=1e-9
    )
    assert np.allclose(segment_clearance_km(p0, p0, CYL), point_clearance_km(p0, CYL))


def test_segment_clearance_broadcasts_over_leading_axes():
    rng = np.random.default_rng(0)
    p0 = rng.uniform(-20, 20, (4, 7, 3))
    p1 = rng.uniform(-20, 20, (4, 7, 3))
    p0[..., 2] = p1[..., 2] = 500.0
    d = segment_clearance_km(p0, p1, CYL)
    assert d.shape == (4, 7, 2)
    assert np.allclose(d[2, 3], segment_clearance_km(p0[2, 3], p1[2, 3], CYL))


def test_near_box_keeps_every_cylinder_within_the_margin():
    rng = np.random.default_rng(3)
    cyl = Cylinders(
        rng.uniform(-100, 100, (300, 2)),
        rng.uniform(0.5, 8.0, 300),
        np.full(300, np.inf),
        np.full(300, "wind"),
    )
    lo, hi, margin = np.array([-20.0, -10.0]), np.array([30.0, 15.0]), 5.0
    near = cyl.near_box(lo, hi, margin)
    assert 0 < len(near) < len(cyl)
    # oracle: a dense set of points in the box; every cylinder closer than the margin to one
    gx, gy = np.meshgrid(np.linspace(lo[0], hi[0], 201), np.linspace(lo[1], hi[1], 101))
    pts = np.stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)], axis=-1)
    close = (point_clearance_km(pts, cyl) < margin - 0.3).any(axis=0)
    kept = {tuple(xy) for xy in near.xy_km}
    assert all(tuple(xy) in kept for xy in cyl.xy_km[close])


def test_a_vanishingly_short_segment_is_its_point():
    p0 = np.array([0.0, 0.0, 0.0])
    p1 = np.array([0.0, 1.1626711214392174e-160, 0.0])  # once gave 0 * inf = nan
    for a, b in ((p0, p1), (p1, p0)):
        assert np.allclose(segment_clearance_km(a, b, CYL), point_clearance_km(p0, CYL))
