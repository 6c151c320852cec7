"""Decision vectors decode to waypoints inside the corridor (or the box), in flying order."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from tests.helpers.layer2_scenes import BAND, grid_of

from vastpath.layer1.corridor import Corridor
from vastpath.layer1.graph import successor_table
from vastpath.layer1.probmap import ProbabilityMap
from vastpath.layer2.encoding import CorridorEncoding, DirectEncoding, full_route

EPS = 1e-9


def hilly(x, y):
    return 1500.0 + 1000.0 * np.sin(np.asarray(x) / 37.0) * np.cos(np.asarray(y) / 23.0)


def random_corridor(seed: int) -> tuple[ProbabilityMap, Corridor]:
    """A random map and a random Eq. 11 walk from the start's sub-region to ring 0."""
    rng = np.random.default_rng(seed)
    pm = ProbabilityMap.random(rng, blocked_fraction=0.0)
    succ = successor_table(pm.sectors)
    seq = [pm.start_subregion]
    while pm.ring_of[seq[-1]] > 0:
        options = succ[seq[-1]][succ[seq[-1]] >= 0]
        seq.append(int(rng.choice(options)))
    return pm, Corridor.from_sequence(pm, np.asarray(seq))


def unit_population(seed: int, n: int, dim: int) -> np.ndarray:
    """Uniform points of [0, 1]^dim with about a third of the entries pinned to 0 or 1."""
    rng = np.random.default_rng(seed)
    X = rng.random((n, dim))
    pick = rng.integers(0, 6, size=X.shape)
    return np.where(pick == 0, 0.0, np.where(pick == 1, 1.0, X))


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    per_region=st.integers(1, 4),
    n=st.integers(1, 6),
    x_seed=st.integers(0, 2**32 - 1),
)
def test_corridor_decoding_lands_inside_the_corridor(seed, per_region, n, x_seed):
    pm, corridor = random_corridor(seed)
    enc = CorridorEncoding(corridor, per_region, hilly, BAND)
    wp = enc.decode(unit_population(x_seed, n, enc.dim))
    assert wp.shape == (n, len(corridor) * per_region, 3)

    b = np.repeat(corridor.bounds, per_region, axis=0)
    rho = np.hypot(wp[..., 0], wp[..., 1])
    phi = np.mod(np.arctan2(wp[..., 1], wp[..., 0]), 2 * np.pi)
    assert np.all(rho >= b[:, 0] - EPS) and np.all(rho <= b[:, 1] + EPS)
    # the sector [phi0, phi1] may end at 2 pi, where arctan2 wraps to 0; a waypoint on the
    # target itself (innermost ring, radial fraction 1) has no angle
    dphi = np.mod(phi - b[:, 2] + EPS, 2 * np.pi)
    assert np.all((dphi <= b[:, 3] - b[:, 2] + 2 * EPS) | (rho < EPS))
    # inward order: never farther out than the waypoint before, never behind the start
    assert np.all(np.diff(rho, axis=1) <= EPS)
    assert np.all(rho <= pm.start_distance_km + EPS)
    h_f = hilly(wp[..., 0], wp[..., 1])
    assert np.all(wp[..., 2] >= h_f + BAND.h_min_m - EPS)
    assert np.all(wp[..., 2] <= h_f + BAND.h_max_m + EPS)


def test_corridor_decoding_of_the_unit_corners():
    _, corridor = random_corridor(3)
    enc = CorridorEncoding(corridor, 2, hilly, BAND)
    X = np.stack([np.zeros(enc.dim), np.ones(enc.dim)])
    wp = enc.decode(X)
    rho = np.hypot(wp[..., 0], wp[..., 1])
    s = enc.slices
    assert np.allclose(rho[0], s[:, 0]) and np.allclose(rho[1], s[:, 1])
    h_f = hilly(wp[..., 0], wp[..., 1])
    assert np.allclose(wp[0, :, 2], h_f[0] + 200.0) and np.allclose(wp[1, :, 2], h_f[1] + 3000.0)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1))
def test_direct_decoding_stays_in_the_disc_in_axis_order_off_the_target(x_seed):
    start, target = np.array([-674.0, 156.0]), np.zeros(2)
    enc = DirectEncoding(5, 700.0, start, target, grid_of(hilly, 5.0, 720.0), BAND, 4.0)
    wp = enc.decode(unit_population(x_seed, 4, enc.dim))
    assert np.all(np.hypot(wp[..., 0], wp[..., 1]) <= 700.0 + EPS)
    assert np.all(np.hypot(wp[..., 0], wp[..., 1]) >= 4.0 - EPS)
    progress = (wp[..., :2] - start) @ (target - start) / np.hypot(*(target - start))
    assert np.all(np.diff(progress, axis=1) >= -EPS)
    # waypoint k in slice k of the axis from the start to the approach radius
    run = np.hypot(*(target - start)) - 4.0
    k = np.arange(5)
    assert np.all((progress >= k * run / 5 - EPS) & (progress <= (k + 1) * run / 5 + EPS))
    h_f = enc.terrain(wp[..., 0], wp[..., 1])
    assert np.all((wp[..., 2] >= h_f + 200.0 - EPS) & (wp[..., 2] <= h_f + 3000.0 + EPS))


def test_direct_decoding_by_hand_and_the_straight_population():
    start, target = np.array([-30.0, 40.0]), np.zeros(2)  # 50 km, axis (0.6, -0.8)
    enc = DirectEncoding(2, 60.0, start, target, grid_of(lambda x, y: 0 * x, 1.0, 70.0), BAND)
    wp = enc.decode(np.array([[0.5, 0.5, 0.0, 0.0, 1.0, 1.0]]))[0]
    assert np.allclose(wp[0], [-30 + 0.6 * 12.5, 40 - 0.8 * 12.5, 200.0])  # on the line
    # waypoint 1 at the start of slice 1 (25 km along), at the end of the chord there
    foot = start + 25.0 * np.array([0.6, -0.8])  # 25 km from the target
    half = np.sqrt(60.0**2 - 25.0**2)
    assert np.allclose(wp[1], [*(foot + half * np.array([0.8, 0.6])), 3000.0])
    assert np.isclose(np.hypot(*wp[1, :2]), 60.0)  # on the airspace's edge
    X = enc.initial_population(2000, np.random.default_rng(0)).reshape(2000, 2, 3)
    assert abs(X[..., 1].mean() - 0.5) < 0.005 and 0.045 < X[..., 1].std() < 0.055
    assert 0.45 < X[..., 0].mean() < 0.55 and np.all((X >= 0) & (X <= 1))


def test_full_route_adds_the_fixed_ends():
    wp = np.ones((2, 3, 3))
    r = full_route(wp, np.array([9.0, 9.0, 9.0]), np.array([0.0, 0.0, 0.0]))
    assert r.shape == (2, 5, 3)
    assert np.all(r[:, 0] == 9.0) and np.all(r[:, -1] == 0.0) and np.all(r[:, 1:-1] == 1.0)
