"""The Eq. 28 band: the floor above the terrain, the top capped by the ceiling but never below
the floor (hand values)."""

import numpy as np

from vastpath.vehicle import AltitudeBand


def test_the_ceiling_caps_the_top_but_never_below_the_floor():
    band = AltitudeBand(h_min_m=100.0, h_max_m=3000.0, ceiling_m=1000.0)
    lo, hi = band.limits(np.array([0.0, 500.0, 900.0, 950.0, 1200.0]))
    np.testing.assert_array_equal(lo, [100.0, 600.0, 1000.0, 1050.0, 1300.0])
    np.testing.assert_array_equal(hi, [1000.0, 1000.0, 1000.0, 1050.0, 1300.0])
    high = AltitudeBand(h_min_m=100.0, h_max_m=300.0, ceiling_m=9000.0)
    np.testing.assert_array_equal(high.limits(np.array([950.0]))[1], [1250.0])  # no cap


def test_altitude_runs_across_the_band():
    band = AltitudeBand(h_min_m=100.0, h_max_m=300.0, ceiling_m=1000.0)
    h_f = np.array([0.0, 0.0, 0.0, 800.0, 950.0])
    u = np.array([0.0, 0.5, 2.0, 0.5, 0.5])  # u is clipped to [0, 1]
    np.testing.assert_array_equal(band.altitude(h_f, u), [100.0, 200.0, 300.0, 950.0, 1050.0])
