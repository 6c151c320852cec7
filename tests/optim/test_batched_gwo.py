"""The compiled steps of the batched GWO and IGWO against the single run's array forms
(``optimisers/gwo.py:hunt``, ``optimisers/igwo.py:halfway_repair``) and IGWO's Eq. 12 by
hand."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from vastpath.optim.batched.gwo import dlh_into, halfway_repair, hunt_into
from vastpath.optim.optimisers.gwo import hunt
from vastpath.optim.optimisers.igwo import halfway_repair as halfway_repair_array

LO, HI = np.full(4, -1.0), np.full(4, 2.0)


@given(st.floats(-5, 5), st.floats(-1, 2))
def test_halfway_repair_is_the_array_form(v, x):
    expected = halfway_repair_array(np.array([v]), np.array([x]), LO[:1], HI[:1])[0]
    assert halfway_repair(v, x, -1.0, 2.0) == expected


def test_hunt_is_the_single_runs_eq3_per_run():
    """Two runs of five wolves in 4-D: per run the single run's hunt (the same value up to
    the order of the three leaders' sum), then the halfway repair or the clip."""
    rng = np.random.default_rng(3)
    x, leaders = rng.uniform(-1, 2, (2, 5, 4)), rng.uniform(-1, 2, (2, 3, 4))
    r, a = rng.random((2, 2, 3, 5, 4)), 1.3
    for halfway in (True, False):
        out = hunt_into(x, leaders, a, r, halfway, LO, HI, np.empty_like(x))
        for run in range(2):
            moved = hunt(x[run], leaders[run], a, r[run, 0], r[run, 1])
            if halfway:
                expected = halfway_repair_array(moved, x[run], LO, HI)
            else:
                expected = np.clip(moved, LO, HI)
            np.testing.assert_allclose(out[run], expected, rtol=1e-13, atol=1e-13)
    assert (out >= LO).all() and (out <= HI).all()


def test_dlh_eq12_by_hand():
    """Wolf 0 of one run in 1-D: x = 0.5, neighbour 1 (x = 1.5), partner 2 (x = -0.5), r = 0.25:
    0.5 + 0.25 (1.5 + 0.5) = 1.0; wolf 1 with r = 1 leaves the box (1.5 + 1 (1.5 + 0.5) = 3.5)
    and is repaired halfway to the upper bound: (1.5 + 2) / 2."""
    x = np.array([[[0.5], [1.5], [-0.5]]])
    neighbour = np.array([[[1], [1], [0]]])
    partner = np.array([[2, 2, 1]])
    step = np.array([[[0.25], [1.0], [0.0]]])
    out = dlh_into(x, neighbour, partner, step, LO[:1], HI[:1], np.empty_like(x))
    np.testing.assert_allclose(out[0, :, 0], [1.0, 1.75, -0.5])
