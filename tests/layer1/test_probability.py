"""Table 1 grades and Eq. 12 on hand-computed values, crisp and fuzzy."""

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st

from vastpath.layer1.decomposition import subregion_statistics, subregion_sums
from vastpath.layer1.probability import grade, is_blocked, selection_probability
from vastpath.scenario import Probability

GRADES = [0.8, 0.6, 0.4, 0.2]
ELEV = [600.0, 2700.0, 4800.0]
VIS = [1.5, 2.5, 6.0]
WIND = [1.5, 10.0, 20.0]


def crisp(v, edges, low_is_good=True):
    return grade(np.asarray(v, float), edges, GRADES, low_is_good=low_is_good).tolist()


def fuzzy(v, edges, low_is_good=True):
    return grade(np.asarray(v, float), edges, GRADES, low_is_good=low_is_good, grading="fuzzy")


def test_table1_crisp_altitude_classes_and_edges():
    # < 600: 0.8; 600-2700: 0.6; 2700-4800: 0.4; > 4800: 0.2
    assert crisp([0, 599.9, 600, 2699, 2700, 4800, 4800.1, 8000], ELEV) == pytest.approx(
        [0.8, 0.8, 0.6, 0.6, 0.4, 0.4, 0.2, 0.2]
    )


def test_table1_crisp_visibility_classes_and_edges():
    # > 6: 0.8; 2.5-6: 0.6; 1.5-2.5: 0.4; < 1.5: 0.2
    got = crisp([0.3, 1.49, 1.5, 2.4, 2.5, 6.0, 6.01, 30], VIS, low_is_good=False)
    assert got == pytest.approx([0.2, 0.2, 0.4, 0.4, 0.6, 0.6, 0.8, 0.8])


def test_table1_crisp_wind_classes_and_edges():
    # < 1.5: 0.8; 1.5-10: 0.6; 10-20: 0.4; > 20: 0.2
    assert crisp([0, 1.5, 9.9, 10, 20, 20.5], WIND) == pytest.approx([0.8, 0.6, 0.6, 0.4, 0.4, 0.2])


def test_fuzzy_altitude_interpolates_between_class_centres():
    # knots (600, 0.8), (1650, 0.6), (3750, 0.4), (4800, 0.2)
    got = fuzzy([0, 600, 1125, 1650, 2700, 3750, 4275, 4800, 7000], ELEV)
    assert got == pytest.approx([0.8, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.2])


def test_fuzzy_visibility_rises_with_visibility():
    # knots (1.5, 0.2), (2.0, 0.4), (4.25, 0.6), (6.0, 0.8)
    got = fuzzy([0.5, 1.75, 2.0, 3.125, 5.125, 9.0], VIS, low_is_good=False)
    assert got == pytest.approx([0.2, 0.3, 0.4, 0.5, 0.7, 0.8])


@given(st.lists(st.floats(-1000, 10000), min_size=2, max_size=30))
def test_fuzzy_is_monotone_and_bounded(values):
    v = np.sort(np.asarray(values))
    g = fuzzy(v, ELEV)
    assert np.all(np.diff(g) <= 1e-12)
    assert np.all((g >= 0.2) & (g <= 0.8))


@given(st.floats(0, 10000))
def test_fuzzy_and_crisp_differ_by_at_most_one_grade_step(v):
    assert abs(fuzzy([v], ELEV)[0] - crisp([v], ELEV)[0]) <= 0.2 + 1e-12


def test_eq12_hand_computed_sub_region():
    # 6 cells, 2 obstacles; free cells: Pe = (0.8+0.6+0.4+0.2)/4 = 0.5, Pv = 0.4, Pw = 0.45
    # P = 4/6 * (0.4*0.5 + 0.3*0.4 + 0.3*0.45) = 2/3 * 0.455
    P = selection_probability(np.array([4 / 6]), np.array([0.5]), np.array([0.4]), [0.45])
    assert P[0] == pytest.approx(2 / 3 * 0.455)


def test_eq12_weights_are_configurable():
    P = selection_probability(1.0, 0.8, 0.2, 0.6, weights=(1.0, 0.0, 0.0))
    assert P == pytest.approx(0.8)


def test_blocked_when_at_or_below_threshold():
    P = np.array([0.0, 0.05, 0.1, 0.3])
    assert is_blocked(P, 0.0).tolist() == [True, False, False, False]
    assert is_blocked(P, 0.1).tolist() == [True, True, True, False]


# ------------------------------------------------------------ Eq. 12 on a hand-worked 4 x 4 grid
#
# Cells 1 km wide, centres at -1.5, -0.5, 0.5, 1.5 km; rings [0, 1.2) with 1 sector and
# [1.2, 2.2] with 2 sectors (sector 0: y > 0, sector 1: y < 0).
#   ring 0: the 4 centre cells, 1 obstacle; free cells 100 m, 10 km, 5 m/s.
#   ring 1, sector 0: 6 cells, 2 obstacles; free cells 100, 1000, 3000, 5000 m, 2 km,
#     0, 15, 15, 22 m/s.
#   ring 1, sector 1: 6 cells, all obstacles.


def hand_grid(grading):
    c = np.array([-1.5, -0.5, 0.5, 1.5])

    def at(x, y):
        return int(np.flatnonzero(c == y)[0]), int(np.flatnonzero(c == x)[0])

    elev = np.full((4, 4), 9999.0)
    vis = np.full((4, 4), 0.1)
    wind = np.full((4, 4), 40.0)
    obstacle = np.ones((4, 4), bool)
    for x, y in [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5)]:
        elev[at(x, y)], vis[at(x, y)], wind[at(x, y)], obstacle[at(x, y)] = 100, 10, 5, False
    free1 = [(1.5, 0.5, 100, 0), (-1.5, 0.5, 1000, 15), (-0.5, 1.5, 3000, 15), (0.5, 1.5, 5000, 22)]
    for x, y, e, w in free1:
        elev[at(x, y)], vis[at(x, y)], wind[at(x, y)], obstacle[at(x, y)] = e, 2.0, w, False
    ds = xr.Dataset(
        {
            "elevation": (("y", "x"), elev),
            "visibility": (("y", "x"), vis),
            "wind": (("y", "x"), wind),
            "obstacle": (("y", "x"), obstacle),
        },
        coords={"x": c, "y": c},
    )
    settings = Probability(grading=grading)
    stats = subregion_statistics(
        subregion_sums(ds, np.array([0.0, 1.2, 2.2]), np.array([1, 2]), settings)
    )
    P = selection_probability(stats["free_fraction"], stats["Pe"], stats["Pv"], stats["Pw"])
    return stats, P


def test_eq12_crisp_on_hand_grid():
    stats, P = hand_grid("crisp")
    assert stats["free_fraction"] == pytest.approx([3 / 4, 4 / 6, 0])
    assert stats["Pe"] == pytest.approx([0.8, 0.5, 0])
    assert stats["Pv"] == pytest.approx([0.8, 0.4, 0])
    assert stats["Pw"] == pytest.approx([0.6, 0.45, 0])
    assert P == pytest.approx([0.75 * 0.74, 2 / 3 * 0.455, 0])
    # mean fields run over all cells, obstacles included
    assert stats["mean_elevation_m"][1] == pytest.approx((100 + 1000 + 3000 + 5000 + 2 * 9999) / 6)


def test_eq12_fuzzy_on_hand_grid():
    stats, P = hand_grid("fuzzy")
    pe1 = (0.8 + (0.8 - 0.2 * 400 / 1050) + (0.6 - 0.2 * 1350 / 2100) + 0.2) / 4
    pw0 = 0.8 - 0.2 * 3.5 / 4.25  # wind knots 1.5, 5.75, 15, 20
    assert stats["Pe"] == pytest.approx([0.8, pe1, 0])
    assert stats["Pv"] == pytest.approx([0.8, 0.4, 0])  # 2 km sits on a knot
    assert stats["Pw"] == pytest.approx([pw0, 0.45, 0])
    assert P == pytest.approx(
        [0.75 * (0.32 + 0.24 + 0.3 * pw0), 2 / 3 * (0.4 * pe1 + 0.12 + 0.135), 0]
    )
