"""The SPSO port of benchmarks/spso_compare.py against the rules of duongpm/SPSO, by hand:
SPSO_MAIN.m (commit c752b81) lines 46-70 (position and velocity bounds), 74-81 (parameters),
98-125 (the initialisation loop), 137-217 (each particle's update in turn: velocity, clamp,
position, mirroring, bounds; personal and global best at once), 223-224 (inertia damping);
SphericalToCart.m lines 15-68; MyCost.m lines 38-44 (J1), 46-74 (J2, with DistP2S.m),
76-90 (J3), 92-126 (J4), 128-135 (the weights)."""

import math

import numpy as np
import pytest
from benchmarks import spso_compare as sp
from tests.helpers.layer2_scenes import cylinders, grid_of, limits

from vastpath.layer2.objective import RouteView


def test_bounds_as_spso_main_sets_them():
    box = sp.Box.of(sp.START, sp.END, sp.NODES)
    r_max = 2 * math.hypot(600, 700) / 10  # VarMax.r = 2 |start - end| / nVar, z equal
    phi0 = math.atan2(700, 600)
    assert box.lo == pytest.approx([0.0, -math.pi / 4, phi0 - math.pi / 4])
    assert box.hi == pytest.approx([r_max, math.pi / 4, phi0 + math.pi / 4])
    assert box.vmax == pytest.approx([r_max / 2, math.pi / 4, math.pi / 4])  # alpha = 0.5


def test_spherical_to_cart_steps_and_carries_clamps():
    start = np.array([200.0, 100.0, 150.0])
    # r rows, psi rows, phi rows for 3 nodes: east 10 (x += r cos psi sin phi), a climb that
    # the band clamps at 200, then a descent of 50 sin(pi/4) from the clamped 200
    pos = np.array([[10.0, 184.0, 50.0], [0.0, math.pi / 4, -math.pi / 4],
                    [math.pi / 2, 0.0, 0.0]])  # fmt: skip
    nodes = sp.spherical_to_cart(pos[None], start)[0]
    c = 184 * math.cos(math.pi / 4)
    assert nodes[0] == pytest.approx([210.0, 100.0, 150.0])
    assert nodes[1] == pytest.approx([210.0, 100.0 + c, 200.0])
    assert nodes[2] == pytest.approx([210.0, 100.0 + c + 50 * math.cos(math.pi / 4),
                                      200.0 - 50 * math.sin(math.pi / 4)])  # fmt: skip
    far = np.array([[900.0], [0.0], [math.pi / 2]])  # x = 1100 -> the map's edge 1000
    assert sp.spherical_to_cart(far[None], start)[0, 0, 0] == 1000.0


def test_cart_to_spherical_inverts_spherical_to_cart_inside_the_box():
    # positions drawn inside the box (heights kept in the band) come back exactly; a step
    # beyond r_max is clipped to it
    box = sp.Box.of(sp.START, sp.END, sp.NODES)
    gen = np.random.default_rng(3)
    for _ in range(5):
        pos = gen.uniform(box.lo[:, None], box.hi[:, None], (3, sp.NODES))
        pos[0] /= 3  # short steps and small climbs: neither the map nor the band clamps
        pos[1] *= 0.05
        nodes = sp.spherical_to_cart(pos[None], sp.START)[0]
        assert np.all((nodes[:, 2] > sp.Z_MIN) & (nodes[:, 2] < sp.Z_MAX))
        assert np.all((nodes[:, :2] > 1) & (nodes[:, :2] < sp.MAP))
        assert sp.cart_to_spherical(nodes, sp.START, box) == pytest.approx(pos, abs=1e-9)
    far = sp.START[None] + np.array([[0.0, 500.0, 0.0]])
    assert sp.cart_to_spherical(far, sp.START, box)[0, 0] == pytest.approx(box.hi[0])


def test_particle_update_clamp_mirror_and_bounds():
    box = sp.Box(np.zeros(3), np.ones(3))  # vmax 0.5 on every part
    one = np.ones((3, 1))
    half = np.full((2, 3, 1), 0.5)
    # v = w v + c1 u1 (best - x) + c2 u2 (gbest - x) = 0.2 + 0.375 - 0.375
    x, v = sp.pso_step(0.5 * one, 0.2 * one, one, 0 * one, 1.0, half, box)
    assert v == pytest.approx(0.2 * one) and x == pytest.approx(0.7 * one)
    # a velocity past vmax is clamped; a position pushed out mirrors the velocity, is clamped
    x, v = sp.pso_step(0.9 * one, 0.4 * one, one, one, 1.0, half, box)
    assert v == pytest.approx(-0.5 * one) and x == pytest.approx(one)
    # 0.5 * 0.2 - 0.225 - 0.225 = -0.35: out below, mirrored to +0.35, clamped to 0
    x, v = sp.pso_step(0.3 * one, 0.2 * one, 0 * one, 0 * one, 0.5, half, box)
    assert v == pytest.approx(0.35 * one) and x == pytest.approx(0 * one)


def test_swarm_budget_seed_and_the_initialisation_loop():
    calls = []

    def cost(pos):  # infinite on the first call: the whole swarm is drawn again
        calls.append(len(pos))
        f = np.sum((pos[:, 0] - 50.0) ** 2, axis=-1)
        return np.full(len(pos), np.inf) if len(calls) == 1 else f

    best, f, nfev = sp.spso(cost, sp.START, np.random.default_rng(1), n_pop=6, max_it=4)
    assert calls[:2] == [6, 6] and nfev == 12 + 4 * 6 == sum(calls)
    assert f == pytest.approx(np.sum((best[0] - 50.0) ** 2))
    calls.clear()
    again = sp.spso(cost, sp.START, np.random.default_rng(1), n_pop=6, max_it=4)
    assert again[1] == f and np.array_equal(again[0], best)  # seeded
    calls.clear()
    assert sp.spso(cost, sp.START, np.random.default_rng(1), n_pop=6, max_evals=25)[2] == 24


def test_inertia_is_damped_per_iteration():
    # no pull at all (best = gbest = x): the velocity only decays, w_t = 0.98^t
    box = sp.Box(np.zeros(3), np.full(3, 10.0))
    x, v = 5 * np.ones((3, 1)), np.ones((3, 1))
    w = 1.0
    for _ in range(3):
        x, v = sp.pso_step(x, v, x, x, w, np.zeros((2, 3, 1)), box)
        w *= 0.98
    assert v == pytest.approx(0.98**3 * np.ones((3, 1)))


def view_of(points_m, **kw):
    """A view of one route given in map metres ``(x, y, alt)`` about the origin."""
    route = np.asarray(points_m, dtype=float)
    route = np.column_stack([route[:, :2] / 1000.0, route[:, 2]])[None]
    return RouteView(route, limits(**kw), 1.0)


def test_threat_cost_branches():
    threat = {"cyl": cylinders((0.0, 0.0, 0.080, np.inf))}  # R = 80 m
    for y, expected in [(85.0, 91.0 - 85.0), (95.0, 0.0), (80.5, np.inf), (91.0, 0.0)]:
        v = view_of([[-500, y, 500], [500, y, 500]], **threat)
        assert sp.threat_cost(v)[0] == pytest.approx(expected), y
    # the nearest point of a segment is its end when the foot falls outside: 86 m away
    v = view_of([[86, 0, 500], [500, 0, 500]], **threat)
    assert sp.threat_cost(v)[0] == pytest.approx(5.0)


def test_smooth_cost_counts_turns_and_climbs_over_45_degrees():
    flat = [[0, 0, 500], [100, 0, 500], [100, 100, 500]]  # one right angle: 90
    assert sp.smooth_cost(view_of(flat))[0] == pytest.approx(90.0)
    gentle = [[0, 0, 500], [100, 0, 500], [200, 100 * math.tan(math.radians(30)), 500]]
    assert sp.smooth_cost(view_of(gentle))[0] == 0.0
    # a repeated node: both of its copies see the turn between the segments around it
    twice = [[0, 0, 500], [100, 0, 500], [100, 0, 500], [100, 100, 500]]
    assert sp.smooth_cost(view_of(twice))[0] == pytest.approx(180.0)
    # level, then up 200 m over 100 m: the climb angle changes by atan(2) > 45 degrees
    climb = [[0, 0, 500], [100, 0, 500], [200, 0, 700]]
    assert sp.smooth_cost(view_of(climb))[0] == pytest.approx(math.degrees(math.atan(2)))
    climb42 = [[0, 0, 500], [100, 0, 500], [200, 0, 590]]  # atan(0.9): 42 degrees, not counted
    assert sp.smooth_cost(view_of(climb42))[0] == 0.0


def test_the_weighted_sum_of_mycost():
    # ground flat at 0; nodes 150 and 170 m up: J3 = 0 + 20; J1 by Pythagoras; no threat
    lim = limits(terrain=grid_of(lambda x, y: np.zeros(np.broadcast(x, y).shape)))
    pts = np.array([[0, 0, 150], [300, 0, 150], [600, 0, 170], [900, 0, 150]], dtype=float)
    route = np.column_stack([pts[:, :2] / 1000.0, pts[:, 2]])[None]
    j1 = 300 + 2 * math.hypot(300, 20)
    values = sp.spso_objective().values(RouteView(route, lim, 0.9))
    assert values["J1"][0] == pytest.approx(j1) and values["J3"][0] == pytest.approx(0.02)
    assert values["J2"][0] == 0.0 and values["J4"][0] == 0.0
    assert values["F"][0] == pytest.approx(5 * j1 + 10 * 20)


def test_the_direct_seed_recovers_the_waypoints_of_a_direct_route():
    # waypoints at the middles of their slices (u0 = 0.5): the seed reads them back off the route
    ground = sp.terrain()
    start, end = sp.ends(ground)
    enc = sp.DirectEncoding(sp.NODES, 0.5, start[:2], end[:2], ground, sp.scene_limits(ground).band)
    gen = np.random.default_rng(4)
    for _ in range(3):
        U = np.column_stack([np.full(sp.NODES, 0.5), gen.uniform(0.1, 0.9, (2, sp.NODES)).T])
        route = sp.full_route(enc.decode(U.ravel()[None]), start, end)[0]
        assert sp.direct_seed(enc, route) == pytest.approx(U.ravel(), abs=1e-9)


def test_the_direct_seed_at_the_band_middle_keeps_the_ground_track():
    ground = sp.terrain()
    start, end = sp.ends(ground)
    enc = sp.DirectEncoding(sp.NODES, 0.5, start[:2], end[:2], ground, sp.scene_limits(ground).band)
    U = np.column_stack([np.full(sp.NODES, 0.5), np.linspace(0.3, 0.7, sp.NODES),
                         np.linspace(0.0, 1.0, sp.NODES)])  # fmt: skip
    route = sp.full_route(enc.decode(U.ravel()[None]), start, end)[0]
    seed = sp.direct_seed(enc, route, "middle").reshape(-1, 3)
    assert seed[:, :2] == pytest.approx(U[:, :2], abs=1e-9) and np.all(seed[:, 2] == 0.5)


def test_counted_cost_counts_every_route_both_ways():
    counted = sp.CountedCost(lambda routes: routes[:, 0, 0])
    routes = np.zeros((4, 2, 3))
    assert counted(routes[:3]).tolist() == [0.0] * 3 and counted.terms(routes)["F"].shape == (4,)
    assert counted.evals == 7
