"""Data coverage as cells: points, segment supercovers and their measure, against hand values
and a per-cell clipping oracle."""

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from vastpath.env.coverage import TOUCH_MEASURE_KM, Coverage


def hole() -> Coverage:
    """A 3 x 3 grid of 1 km cells around the origin, the centre cell [-0.5, 0.5]^2 uncovered."""
    covered = np.ones((3, 3), bool)
    covered[1, 1] = False
    return Coverage.from_mask(np.array([-1.0, 0.0, 1.0]), np.array([-1.0, 0.0, 1.0]), covered, 1.0)


def test_no_coverage_without_a_data_gap():
    x = np.arange(3.0)
    ds = xr.Dataset(coords={"x": x, "y": x}, attrs={"resolution_km": 1.0})
    assert Coverage.of(ds) is None
    ds["no_data"] = (("y", "x"), np.zeros((3, 3), bool))
    assert Coverage.of(ds) is None
    ds["no_data"][0, 2] = True
    cov = Coverage.of(ds)
    assert cov.contains(np.array([[0.0, 0.0], [2.0, 0.0]])).tolist() == [True, False]


def test_a_point_is_covered_when_every_cell_it_touches_is():
    cov = hole()
    pts = np.array([[0.0, 0.0], [0.5, 0.2], [-0.5, -0.5], [0.7, 0.0], [1.2, 1.2], [1.6, 0.0]])
    # inside the hole, on its edge, on its corner, beside it, in a corner cell, off the grid
    assert cov.contains(pts).tolist() == [False, False, False, True, True, False]


@pytest.mark.parametrize(
    ("a", "b", "km"),
    [
        ((-1.4, 0.0), (1.4, 0.0), 1.0),  # straight through the hole
        ((-1.4, -1.4), (1.4, 1.4), np.sqrt(2.0)),  # its diagonal
        ((-1.4, -0.5), (1.4, -0.5), 1.0),  # along its south edge: touching counts
        ((-1.4, -0.7), (1.4, -0.7), 0.0),  # past it
        ((-1.5, -0.7), (1.4, -0.7), TOUCH_MEASURE_KM),  # from the grid's west edge
        ((-1.4, 0.4), (0.4, -1.4), TOUCH_MEASURE_KM),  # through its corner (-0.5, -0.5) only
        ((1.0, 1.0), (2.5, 1.0), 1.0),  # 1 km beyond the grid's east edge x = 1.5
        ((0.1, 0.1), (0.1, 0.1), TOUCH_MEASURE_KM),  # a point in the hole
    ],
)
def test_uncovered_length_by_hand(a, b, km):
    got = hole().uncovered_km(np.array([a]), np.array([b]))
    assert got == pytest.approx([km], abs=1e-12)


def test_the_uncovered_stretch_by_hand():
    _, first, last = hole().uncovered(np.array([[-1.4, 0.0], [-1.4, -0.7]]),
                                      np.array([[1.4, 0.0], [1.4, -0.7]]))  # fmt: skip
    assert first[0] == pytest.approx(0.9 / 2.8) and last[0] == pytest.approx(1.9 / 2.8)
    assert first[1] > last[1]  # covered


def clip_length(a: np.ndarray, b: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float | None:
    """Length of segment ``a -> b`` inside the closed box ``[lo, hi]`` (Liang-Barsky), None
    when it misses the box."""
    t0, t1, d = 0.0, 1.0, b - a
    for k in range(2):
        if d[k] == 0:
            if not lo[k] <= a[k] <= hi[k]:
                return None
            continue
        ta, tb = sorted(((lo[k] - a[k]) / d[k], (hi[k] - a[k]) / d[k]))
        t0, t1 = max(t0, ta), min(t1, tb)
    return None if t0 > t1 else (t1 - t0) * float(np.hypot(*d))


coords = st.floats(-4.0, 4.0, allow_nan=False)


@settings(max_examples=150, derandomize=True, deadline=None)
@given(st.lists(st.booleans(), min_size=30, max_size=30),
       st.lists(st.tuples(coords, coords, coords, coords), min_size=1, max_size=8))  # fmt: skip
def test_uncovered_length_matches_clipping_every_cell(mask, segments):
    # 6 x 5 cells of 0.7 km, grid lines off the round numbers hypothesis likes
    step, x0, y0 = 0.7, -2.0137, -1.7713
    covered = np.array(mask).reshape(5, 6)
    x = x0 + step * (np.arange(6) + 0.5)
    y = y0 + step * (np.arange(5) + 0.5)
    cov = Coverage.from_mask(x, y, covered, step)
    seg = np.array(segments, dtype=float)
    a, b = seg[:, :2], seg[:, 2:]
    got = cov.uncovered_km(a, b)
    grid_lo, grid_hi = np.array([x0, y0]), np.array([x0 + 6 * step, y0 + 5 * step])
    for i in range(len(seg)):
        length = float(np.hypot(*(b[i] - a[i])))
        inside = clip_length(a[i], b[i], grid_lo, grid_hi)
        touched = inside is None or inside < length - 1e-12
        want = length - (inside or 0.0)  # beyond the grid
        for iy, ix in zip(*np.nonzero(~covered), strict=True):
            lo = np.array([x0 + ix * step, y0 + iy * step])
            part = clip_length(a[i], b[i], lo, lo + step)
            if part is not None:
                touched, want = True, want + part
        assert (got[i] > 0) == touched
        assert got[i] == pytest.approx(max(want, TOUCH_MEASURE_KM) if touched else 0.0,
                                       rel=1e-9, abs=1e-9)  # fmt: skip


def test_many_segments_at_once_equal_one_at_a_time():
    rng = np.random.default_rng(3)
    cov = hole()
    a, b = rng.uniform(-2, 2, (40, 2)), rng.uniform(-2, 2, (40, 2))
    one = [cov.uncovered_km(a[i : i + 1], b[i : i + 1])[0] for i in range(40)]
    np.testing.assert_allclose(cov.uncovered_km(a, b), one, rtol=0, atol=1e-12)
