"""Time, energy and wind along a route (vastpath.flight): the wind triangle and both power
models by hand, the population measures against a per-route oracle, the pieces' error."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.env.terrain import TerrainGrid
from vastpath.flight import (
    GRAVITY,
    Flight,
    PowerModel,
    WindField,
    flight_energy_wh,
    flight_legs,
    flight_time_s,
    wind_triangle,
)

AXIS = np.arange(-50.0, 50.01, 1.0)


def grid(fn):
    return TerrainGrid.from_function(fn, AXIS, AXIS)


def const(value):
    return grid(lambda x, y: np.full(np.broadcast(x, y).shape, float(value)))


def uniform_wind(u, v):
    return WindField(const(u), const(v), const(math.hypot(u, v)))


def fixed_wing(speed=10.0, mass=20.0, ld=10.0, eta=0.8):
    return PowerModel("fixed-wing", mass, speed, 1.225, eta, ld, 1.0, 0.7, 0.05)


def flight(wind, power=None, piece_km=0.5, usable=None, reserve=None):
    return Flight(power or fixed_wing(), wind, piece_km, usable, reserve)


EAST_10KM = np.array([[[0.0, 0.0, 1000.0], [10.0, 0.0, 1000.0]]])


@pytest.mark.parametrize(
    ("u", "v", "ground", "heading"),
    [
        (0.0, 6.0, 8.0, 180.0 - math.degrees(math.atan2(8.0, 6.0))),  # cross wind from the south
        (-4.0, 0.0, 6.0, 90.0),  # head wind
        (4.0, 0.0, 14.0, 90.0),  # tail wind
    ],
)
def test_wind_triangle_by_hand(u, v, ground, heading):
    # V = 10 m/s east along the track: g = w_a + sqrt(V^2 - w_c^2); air vector g e - w
    legs = flight_legs(EAST_10KM, flight(uniform_wind(u, v)))
    assert legs.ground_speed_ms[0, 0] == pytest.approx(ground)
    assert legs.heading_deg[0, 0] == pytest.approx(heading)
    assert legs.time_s[0, 0] == pytest.approx(10_000.0 / ground)
    assert (legs.wind_u_ms[0, 0], legs.wind_v_ms[0, 0]) == pytest.approx((u, v))


def test_cross_wind_heading_points_into_the_wind():
    # wind from the south (v = +6) on an east track: steer south of east, 126.87 deg
    legs = flight_legs(EAST_10KM, flight(uniform_wind(0.0, 6.0)))
    assert legs.heading_deg[0, 0] == pytest.approx(126.8698976, abs=1e-6)


def test_no_way_against_a_wind_stronger_than_the_air_speed():
    for u, v in ((-12.0, 0.0), (0.0, 11.0)):  # head wind, cross wind above V = 10
        legs = flight_legs(EAST_10KM, flight(uniform_wind(u, v)))
        assert np.isinf(legs.time_s[0, 0]) and np.isnan(legs.ground_speed_ms[0, 0])
        assert legs.worst_wind_ms[0, 0] == pytest.approx(math.hypot(u, v))
    assert np.isnan(wind_triangle(10.0, np.array([-10.0]), np.array([0.0])))[0]


def test_unknown_direction_is_flown_as_a_head_wind():
    nan = const(np.nan)
    wind = WindField(nan, nan, const(4.0))
    legs = flight_legs(EAST_10KM, flight(wind))
    assert legs.ground_speed_ms[0, 0] == pytest.approx(6.0)
    assert (legs.wind_u_ms[0, 0], legs.wind_v_ms[0, 0]) == pytest.approx((-4.0, 0.0))


TWO_LEGS = np.array([[[0.0, 0.0, 1000.0], [18.0, 0.0, 1500.0], [18.0, 36.0, 1300.0]]])
"""18 km east climbing 500 m, then 36 km north descending 200 m."""


def test_fixed_wing_energy_by_hand_on_two_legs():
    # still air, V = 20: legs of 900 s and 1800 s; P = m g V / (L/D eta) = 490.3325 W
    power = fixed_wing(speed=20.0, mass=20.0, ld=10.0, eta=0.8)
    legs = flight_legs(TWO_LEGS, flight(uniform_wind(0.0, 0.0), power))
    p = 20 * 9.80665 * 20 / (10 * 0.8)
    assert p == pytest.approx(490.3325)
    assert legs.time_s[0] == pytest.approx([900.0, 1800.0])
    climb_j = 20 * 9.80665 * 500 / 0.8  # the descent is free
    assert legs.energy_wh[0] == pytest.approx([(p * 900 + climb_j) / 3600, p * 1800 / 3600])
    assert flight_energy_wh(TWO_LEGS, flight(uniform_wind(0, 0), power))[0] == pytest.approx(
        (p * 2700 + climb_j) / 3600
    )


def test_multirotor_energy_by_hand_on_two_legs():
    # hover (m g)^1.5 / (FM sqrt(2 rho A)) + 0.5 rho CdA V^3 / eta, V = 10: 1800 s and 3600 s
    power = PowerModel("multirotor", 5.0, 10.0, 1.2, 0.8, 12.0, 0.5, 0.6, 0.04)
    hover = (5 * GRAVITY) ** 1.5 / (0.6 * math.sqrt(2 * 1.2 * 0.5))
    parasite = 0.5 * 1.2 * 0.04 * 10.0**3 / 0.8
    assert parasite == pytest.approx(30.0)
    assert power.level_w == pytest.approx(hover + parasite)
    legs = flight_legs(TWO_LEGS, flight(uniform_wind(0.0, 0.0), power))
    assert legs.time_s[0] == pytest.approx([1800.0, 3600.0])
    climb_j = 5 * GRAVITY * 500 / 0.8
    expected = [((hover + parasite) * 1800 + climb_j) / 3600, (hover + parasite) * 3600 / 3600]
    assert legs.energy_wh[0] == pytest.approx(expected)


def test_tail_wind_shortens_the_time_and_head_wind_lengthens_it():
    route = np.array([[[-20.0, 0.0, 1000.0], [0.0, 5.0, 1000.0], [20.0, 0.0, 1000.0]]])
    still, tail, head = (
        flight_time_s(route, flight(uniform_wind(u, 0.0))) for u in (0.0, 5.0, -5.0)
    )
    assert tail < still < head
    e_still, e_tail = (flight_energy_wh(route, flight(uniform_wind(u, 0.0))) for u in (0, 5))
    assert e_tail < e_still


def swirl():
    """A smooth wind that turns and strengthens over the grid (up to ~6 m/s)."""
    u, v = (
        grid(lambda x, y: 4 * np.sin(x / 15.0) + 0 * y),
        grid(lambda x, y: 3 * np.cos(y / 9.0) + 0 * x),
    )
    return WindField(u, v, grid(lambda x, y: np.hypot(4 * np.sin(x / 15.0), 3 * np.cos(y / 9.0))))


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_population_measures_equal_one_route_at_a_time(seed):
    rng = np.random.default_rng(seed)
    routes = np.concatenate(
        [rng.uniform(-40, 40, (6, 5, 2)), rng.uniform(500, 2000, (6, 5, 1))], axis=-1
    )
    f = flight(swirl(), piece_km=2.0)
    times, energies = flight_time_s(routes, f), flight_energy_wh(routes, f)
    # each route alone, its legs one at a time at the same piece count (the population's K)
    k = math.ceil(np.hypot(*np.diff(routes[..., :2], axis=1).transpose(2, 0, 1)).max() / 2.0)
    for r, t, e in zip(routes, times, energies, strict=True):
        total_t = total_e = 0.0
        for a, b in itertools.pairwise(r):
            length = math.hypot(*(b[:2] - a[:2]))
            ex, ey = (b[:2] - a[:2]) / length
            leg_t = 0.0
            for i in range(k):
                p = a[:2] + (i + 0.5) / k * (b[:2] - a[:2])
                u, v = float(f.wind.u(p[0], p[1])), float(f.wind.v(p[0], p[1]))
                along, across = u * ex + v * ey, v * ex - u * ey
                g = along + math.sqrt(10.0**2 - across**2)
                leg_t += length * 1e3 / k / g
            total_t += leg_t
            climb = max(b[2] - a[2], 0.0)
            total_e += (f.power.level_w * leg_t + 20 * GRAVITY * climb / 0.8) / 3600
        assert t == pytest.approx(total_t, rel=1e-12)
        assert e == pytest.approx(total_e, rel=1e-12)


def test_midpoint_pieces_converge_within_the_stated_bound():
    # pieces of half a cell against 16 times finer: the midpoint rule's h^2 error is small
    route = np.array([[[-45.0, -30.0, 1000.0], [10.0, 35.0, 1200.0], [44.0, -44.0, 900.0]]])
    coarse = flight_time_s(route, flight(swirl(), piece_km=0.5))[0]
    fine = flight_time_s(route, flight(swirl(), piece_km=0.5 / 16))[0]
    assert abs(coarse - fine) / fine < 1e-4
    uniform = [flight_time_s(route, flight(uniform_wind(3, -2), piece_km=p))[0] for p in (50, 0.1)]
    assert uniform[0] == pytest.approx(uniform[1], rel=1e-12)  # exact for a uniform wind


def test_an_environment_without_components_flies_its_wind_as_a_head_wind():
    from vastpath.env.build import environment_dataset
    from vastpath.scenario import UAV, ObstacleThresholds

    x = np.arange(-10.0, 10.01, 1.0)
    grids = {"elevation": np.zeros((21, 21)), "visibility": np.full((21, 21), 10.0),
             "wind": np.full((21, 21), 5.0)}  # fmt: skip
    uav = UAV(cruise_speed_ms=20.0)
    route = np.array([[[-5.0, 0.0, 500.0], [5.0, 0.0, 500.0]]])
    for wind_from, ground in ((None, 15.0), (np.full((21, 21), 270.0), 25.0)):  # unknown, west
        ds = environment_dataset(x, x, grids, ObstacleThresholds(), (-9.0, 0.0), 10.0,
                                 wind_from=wind_from)  # fmt: skip
        legs = flight_legs(route, Flight.of(ds, uav))
        assert legs.ground_speed_ms[0, 0] == pytest.approx(ground)
        assert legs.time_s[0, 0] == pytest.approx(10_000.0 / ground)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(
    st.floats(-15.0, 15.0), st.floats(-15.0, 15.0), st.floats(0.0, 2 * math.pi),
    st.floats(1.0, 30.0),
)  # fmt: skip
def test_the_air_vector_has_the_air_speed_and_the_ground_vector_follows_the_track(u, v, a, V):
    ex, ey = math.sin(a), math.cos(a)  # track bearing a from north
    along, across = u * ex + v * ey, v * ex - u * ey
    g = wind_triangle(V, np.array([along]), np.array([across]))[0]
    if abs(across) >= V or along + math.sqrt(max(V * V - across * across, 0.0)) <= 0:
        assert np.isnan(g)
        return
    air = (g * ex - u, g * ey - v)  # ground = air + wind, along the track
    assert math.hypot(*air) == pytest.approx(V, rel=1e-9)
    assert g > 0
