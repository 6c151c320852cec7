"""The exact checks: the band on the bilinear terrain in closed form against dense 1 m
sampling and hand-computed cases; turns that zero-length segments cannot hide."""

import math

import numpy as np
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.layer2_scenes import BAND, limits

from vastpath.env.sampling import bilinear
from vastpath.env.terrain import TerrainGrid
from vastpath.layer2.band import band_profile
from vastpath.layer2.constraints import check_route
from vastpath.layer2.geometry import pitch_changes, yaw_angles
from vastpath.layer2.kernels import band_violation
from vastpath.layer2.repair import drop_stacked, repair_route
from vastpath.vehicle import AltitudeBand

DENSE_KM = 1e-3


def random_grid(gen: np.random.Generator, n: int = 8, res: float = 0.2) -> TerrainGrid:
    values = gen.uniform(0.0, 3000.0, (n, n))
    return TerrainGrid(-0.5 * res * (n - 1), -0.5 * res * (n - 1), res, res, values)


def dense_excess(grid: TerrainGrid, band: AltitudeBand, p0: np.ndarray, p1: np.ndarray):
    """Worst metres below and above the band on 1 m samples of one segment (the oracle)."""
    n = max(2, math.ceil(np.hypot(*(p1[:2] - p0[:2])) / DENSE_KM) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    pts = p0 + t * (p1 - p0)
    lo, hi = band.limits(grid(pts[:, 0], pts[:, 1]))
    return np.maximum(lo - pts[:, 2], 0).max(), np.maximum(pts[:, 2] - hi, 0).max()


def test_terrain_grid_is_the_bilinear_interpolation_of_the_dataset():
    gen = np.random.default_rng(0)
    x, y = np.arange(5) * 1.5 - 3.0, np.arange(4) * 1.5 - 2.0
    da = xr.DataArray(gen.uniform(0, 5000, (4, 5)), coords={"y": y, "x": x}, dims=("y", "x"))
    grid = TerrainGrid.from_dataset(xr.Dataset({"elevation": da}))
    px, py = gen.uniform(-5, 5, 500), gen.uniform(-5, 5, 500)  # inside and beyond the centres
    np.testing.assert_allclose(grid(px, py), bilinear(da, px, py), rtol=0, atol=1e-9)


def test_a_peak_on_a_grid_node_between_samples_is_found():
    # one 1000 m waypoint at the origin on a 1 km grid; a segment over it at 1000 m whose samples
    # 1.5 km apart (its two ends) only see 250 m of terrain
    values = np.zeros((5, 5))
    values[2, 2] = 1000.0
    grid = TerrainGrid(-2.0, -2.0, 1.0, 1.0, values)
    route = np.array([[-0.75, 0.0, 1000.0], [0.75, 0.0, 1000.0]])
    (rec,) = check_route(route, limits(terrain=grid, step_km=1.5))
    assert rec.kind == "band" and "below" in rec.detail
    assert rec.value == 200.0  # h = 1000 at x = 0, floor 1000 + 200, flown at 1000
    assert "worst at 0.750 km" in rec.detail


def test_the_vertex_of_a_quadratic_piece_inside_a_cell():
    # h = 1000 u w on the unit cell; along the anti-diagonal u = 1 - s, w = s: h = 1000 s (1 - s)
    grid = TerrainGrid(0.0, 0.0, 1.0, 1.0, np.array([[0.0, 0.0], [0.0, 1000.0]]))
    route = np.array([[[1.0, 0.0, 400.0], [0.0, 1.0, 400.0]]])
    prof = band_profile(route, grid, BAND)
    assert len(prof.pieces.segment) == 1  # one cell; its bounds 0..1000 m do not clear 400 m
    assert prof.below_m.max() == np.float64(50.0)  # floor 250 + 200 = 450 at s = 0.5
    assert prof.t_below[0] == 0.5
    assert prof.above_m.max() == 0.0


def test_the_ceiling_is_checked_where_it_starts_to_bind():
    # the band top min(h + 3000, 3500) switches from terrain-following to the ceiling at h = 500
    grid = TerrainGrid(0.0, 0.0, 1.0, 1.0, np.array([[0.0, 1000.0], [0.0, 1000.0]]))
    band = AltitudeBand(200.0, 3000.0, 3500.0)
    route = np.array([[[0.0, 0.5, 3100.0], [1.0, 0.5, 4000.0]]])
    prof = band_profile(route, grid, band)
    below, above = dense_excess(grid, band, route[0, 0], route[0, 1])
    assert prof.above_m.max() >= above - 1e-9 and prof.above_m.max() == 500.0
    assert below == prof.below_m.max() == 0.0


def test_one_thousand_random_routes_match_dense_sampling():
    gen = np.random.default_rng(2026)
    worst_gap = 0.0
    for _ in range(10):
        grid = random_grid(gen)
        band = AltitudeBand(200.0, gen.uniform(400, 3000), gen.uniform(2000, 6000))
        n, waypoints = 100, 4
        xy = gen.uniform(-0.9, 0.9, (n, waypoints, 2))  # beyond the outer centres too
        z = gen.uniform(0.0, 6000.0, (n, waypoints, 1))
        routes = np.concatenate([xy, z], axis=-1)
        prof = band_profile(routes, grid, band)
        seg_below, seg_above = (v.ravel() for v in prof.segment_max())
        slope = np.abs(np.diff(grid.values, axis=0)).max() + np.abs(np.diff(grid.values)).max()
        for k, (p0, p1) in enumerate(zip(routes[:, :-1].reshape(-1, 3),
                                         routes[:, 1:].reshape(-1, 3), strict=True)):  # fmt: skip
            below, above = dense_excess(grid, band, p0, p1)
            # 1 m samples may stop short of a kink by up to 1 m: terrain slope plus climb rate
            climb = abs(p1[2] - p0[2]) / max(np.hypot(*(p1[:2] - p0[:2])), DENSE_KM)
            tolerance = (slope / grid.dx + climb) * DENSE_KM + 1e-6
            assert seg_below[k] >= below - 1e-6 and seg_above[k] >= above - 1e-6  # no miss
            assert seg_below[k] <= below + tolerance and seg_above[k] <= above + tolerance
            worst_gap = max(worst_gap, seg_below[k] - below, seg_above[k] - above)
        # the reported worst points are real: the band there is exceeded by what is reported
        seg = prof.pieces.segment
        p0 = routes[:, :-1].reshape(-1, 3)[seg]
        p1 = routes[:, 1:].reshape(-1, 3)[seg]
        at = p0 + prof.t_below[:, None] * (p1 - p0)
        lo, _ = band.limits(grid(at[:, 0], at[:, 1]))
        np.testing.assert_allclose(np.maximum(lo - at[:, 2], 0), prof.below_m, atol=1e-6)
        at = p0 + prof.t_above[:, None] * (p1 - p0)
        _, hi = band.limits(grid(at[:, 0], at[:, 1]))
        np.testing.assert_allclose(np.maximum(at[:, 2] - hi, 0), prof.above_m, atol=1e-6)
        # the cost's band measure is zero exactly for the routes the check finds clean
        clean = (seg_below + seg_above).reshape(n, waypoints - 1).max(axis=1) == 0
        measure = band_violation(routes, grid, band, grid.dx, 1.0)
        assert np.array_equal(measure == 0, clean)
    assert worst_gap > 0  # the oracle does miss peaks between its samples, by little


@settings(max_examples=200, deadline=None, derandomize=True)
@given(
    st.integers(0, 2**32 - 1),
    st.lists(st.integers(1, 3), min_size=1, max_size=3),
)
def test_stacked_waypoints_cannot_hide_a_turn(seed, stacks):
    gen = np.random.default_rng(seed)
    route = np.concatenate([gen.uniform(-20, 20, (6, 2)), gen.uniform(500, 900, (6, 1))], 1)
    stacked = route.copy()
    for count in stacks:  # repeat an inner waypoint, at its place or straight above it
        k = int(gen.integers(1, len(stacked) - 1))
        copies = np.repeat(stacked[k : k + 1], count, axis=0)
        copies[:, 2] += gen.choice([0.0, 300.0], count)
        stacked = np.insert(stacked, k + 1, copies, axis=0)
    assert math.isclose(yaw_angles(stacked[None]).sum(), yaw_angles(route[None]).sum(),
                        rel_tol=1e-12, abs_tol=1e-12)  # fmt: skip
    lim = limits(step_km=1.0)
    yaw_records = [v for v in check_route(route, lim) if v.kind == "yaw"]
    assert len([v for v in check_route(stacked, lim) if v.kind == "yaw"]) == len(yaw_records)
    assert np.array_equal(drop_stacked(stacked)[:, :2], route[:, :2])


def test_a_turn_behind_a_zero_length_segment_is_measured_and_reported():
    route = np.array([[0, 0, 500], [10, 0, 500], [10, 0, 500], [3, 5, 500]], dtype=float)
    turn = math.degrees(yaw_angles(route[None]).sum())
    assert math.isclose(turn, 180.0 - math.degrees(math.atan2(5.0, 7.0)))
    (rec,) = [v for v in check_route(route, limits()) if v.kind == "yaw"]
    assert math.isclose(rec.value, turn) and rec.segment == 2
    # a vertical climb on the spot pitches by 90 degrees and hides no turn either
    climb = np.array([[0, 0, 500], [10, 0, 500], [10, 0, 900], [3, 5, 900]], dtype=float)
    kinds = sorted(v.kind for v in check_route(climb, limits()))
    assert kinds == ["pitch", "yaw"]
    assert pitch_changes(climb[None])[0].tolist() == [math.pi / 2, math.pi / 2]


def test_the_repair_drops_stacked_waypoints_and_keeps_the_target():
    route = np.array([[0, 0, 500], [5, 1, 600], [5, 1, 700], [0.0, 0.0, 400], [0, 0, 500]])
    cleaned = drop_stacked(route)
    assert cleaned.tolist() == [[0, 0, 500], [5, 1, 600], [0, 0, 500]]
    assert np.array_equal(repair_route(route, limits())[[0, -1]], route[[0, -1]])
