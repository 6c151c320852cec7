"""Eq. 13-14 objective: hand-computed values on a 2-ring map, clipping, the affine form."""

import itertools
import math

import numpy as np
import pytest

from vastpath.layer1.graph import successor_table
from vastpath.layer1.objective import HeadingObjective, course_quality, turn_angles
from vastpath.layer1.planners.base import viable_subregions
from vastpath.layer1.planners.exact import best_sequence
from vastpath.layer1.probmap import ProbabilityMap

Q = math.pi / 4


def two_ring_map() -> ProbabilityMap:
    """Rings 0-100 and 100-200 km, 4 sectors each; the start at 200 km on the 45 degree ray."""
    P = np.array([0.5, 0.6, 0.7, 0.8, 0.3, 0.4, 0.2, 0.1])
    start = 200.0 * np.array([math.cos(Q), math.sin(Q)])
    return ProbabilityMap(
        np.array([0.0, 100.0, 200.0]), np.array([4, 4]), P, np.zeros(8, bool), start
    )


def sector_centroid_radius(r_in: float, r_out: float, dphi: float) -> float:
    """Centroid distance of an annular sector, from its textbook formula."""
    return 2 / 3 * (r_out**3 - r_in**3) / (r_out**2 - r_in**2) * math.sin(dphi / 2) / (dphi / 2)


def test_straight_course_has_full_length_and_tortuosity_scores():
    m = two_ring_map()
    obj = HeadingObjective(m, (0.3, 0.4, 0.3), 2 * math.pi)
    # (ring 1, sector 0) = flat 4, then (ring 0, sector 0) = flat 0: both centroids on the ray
    out = obj.evaluate(np.array([[4, 0]]))
    assert out["HL_km"][0] == pytest.approx(200.0)
    assert out["HT_rad"][0] == pytest.approx(0.0, abs=1e-12)
    assert out["HP"][0] == pytest.approx((0.3 + 0.5) / 2)
    assert out["J"][0] == pytest.approx(0.3 * 1 + 0.4 * 0.4 + 0.3 * 1)


def test_detour_course_by_hand():
    m = two_ring_map()
    theta_max = 3.0
    obj = HeadingObjective(m, (0.5, 0.2, 0.3), theta_max)
    r1 = sector_centroid_radius(100, 200, math.pi / 2)
    r0 = sector_centroid_radius(0, 100, math.pi / 2)
    s = (200 * math.cos(Q), 200 * math.sin(Q))
    a = (r1 * math.cos(3 * Q), r1 * math.sin(3 * Q))  # ring 1 sector 1: flat 5
    b = (r0 * math.cos(Q), r0 * math.sin(Q))  # ring 0 sector 0: flat 0
    pts = [s, a, b, (0.0, 0.0)]
    length = sum(math.dist(p, q) for p, q in itertools.pairwise(pts))
    heads = [math.atan2(q[1] - p[1], q[0] - p[0]) for p, q in itertools.pairwise(pts)]
    turns = [
        abs((h2 - h1 + math.pi) % (2 * math.pi) - math.pi) for h1, h2 in itertools.pairwise(heads)
    ]
    theta = sum(turns)
    l_min = 200.0
    l_max = l_min + 2 * math.pi * l_min
    p_l = (l_max - length) / (l_max - l_min)
    p_cs = (0.4 + 0.5) / 2
    p_t = max(0.0, (theta_max - theta) / theta_max)
    out = obj.evaluate(np.array([[5, 0]]))
    assert out["HL_km"][0] == pytest.approx(length)
    assert out["HT_rad"][0] == pytest.approx(theta)
    assert out["P_L"][0] == pytest.approx(p_l)
    assert out["P_theta"][0] == pytest.approx(p_t)
    assert out["J"][0] == pytest.approx(0.5 * p_l + 0.2 * p_cs + 0.3 * p_t)


def test_tortuosity_beyond_theta_max_is_clipped_to_zero():
    m = two_ring_map()
    obj = HeadingObjective(m, (0.0, 0.0, 1.0), 0.1)
    out = obj.evaluate(np.array([[5, 0], [4, 0]]))
    assert out["HT_rad"][0] > 0.1
    assert out["P_theta"][0] == 0.0 and out["J"][0] == 0.0
    assert out["J"][1] == pytest.approx(1.0)


def test_turn_angles_wrap_and_vanish_on_zero_legs():
    a = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0], [-1.0, 1e-12]])
    b = np.array([[0.0, 1.0], [-1.0, -1e-12], [1.0, 0.0], [-1.0, -1e-12]])
    np.testing.assert_allclose(turn_angles(a, b), [math.pi / 2, math.pi, 0.0, 0.0], atol=1e-9)


def test_course_quality_clips_each_term():
    assert course_quality(np.array(1.5), np.array(0.5), np.array(-2.0), (0.2, 0.5, 0.3)) == (
        pytest.approx(0.2 + 0.25)
    )


def test_affine_form_matches_unclipped_objective():
    m = ProbabilityMap.random(3)
    obj = HeadingObjective(m, (0.3, 0.4, 0.3), 50.0)  # large theta_max: nothing clips
    rng = np.random.default_rng(0)
    rings = np.arange(m.start_ring, -1, -1)
    seqs = m.offsets[rings] + rng.integers(0, m.sectors[rings], (20, len(rings)))
    out = obj.evaluate(seqs)
    a_l, b_l, b_p, a_t, b_t = obj.affine_coefficients()
    cs = m.P[seqs].sum(axis=1)
    assert np.all(out["P_L"] > 0) and np.all(out["P_theta"] > 0)
    np.testing.assert_allclose(
        out["J"], a_l + b_l * out["HL_km"] + b_p * cs + a_t + b_t * out["HT_rad"], rtol=1e-12
    )


def test_mean_turn_measure_divides_ht_and_keeps_the_dp_exact():
    """``turn_measure="mean"``: HT is the turn sum over N, P_theta follows, the DP stays exact."""
    m = ProbabilityMap.random(5, edges_km=(0.0, 100.0, 200.0, 300.0), sectors=(8, 8, 8),
                              start_km=(-290.0, 20.0), blocked_fraction=0.1)  # fmt: skip
    total = HeadingObjective(m, (0.3, 0.4, 0.3), 1.0)
    mean = HeadingObjective(m, (0.3, 0.4, 0.3), 1.0, "mean")
    assert mean.sequence_length == 3
    succ = successor_table(m.sectors)
    seqs = [[m.start_subregion]]
    for _ in range(m.start_ring):
        seqs = [[*q, int(v)] for q in seqs for v in succ[q[-1]] if v >= 0 and not m.blocked[v]]
    a, b = total.evaluate(np.asarray(seqs)), mean.evaluate(np.asarray(seqs))
    np.testing.assert_allclose(b["HT_rad"], a["HT_rad"] / 3)
    np.testing.assert_allclose(b["P_theta"], np.clip(1 - b["HT_rad"] / 1.0, 0, 1))
    assert not np.allclose(a["J"], b["J"])
    seq, _ = best_sequence(mean, viable_subregions(m))
    assert mean(seq[None])[0] == pytest.approx(b["J"].max(), abs=1e-12)
    with pytest.raises(ValueError, match="turn_measure"):
        HeadingObjective(m, (0.3, 0.4, 0.3), 1.0, "median")  # type: ignore[arg-type]
