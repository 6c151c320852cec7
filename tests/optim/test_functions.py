"""F1-F6 of Table 3: values at their optima and at hand-computed points."""

import numpy as np
import pytest

from vastpath.optim import FUNCTIONS
from vastpath.optim.functions import SCHWEFEL_X


def value(name: str, point) -> float:
    return float(FUNCTIONS.get(name).func(np.atleast_2d(np.asarray(point, float)))[0])


def test_registry_holds_table3():
    assert FUNCTIONS.names() == ["F1", "F2", "F3", "F4", "F5", "F6"]
    dims = {name: FUNCTIONS.get(name).dim for name in FUNCTIONS}
    assert dims == {"F1": 30, "F2": 30, "F3": 30, "F4": 30, "F5": 2, "F6": 2}
    assert FUNCTIONS.get("F3").upper[0] == 500 and FUNCTIONS.get("F5").lower[0] == -65.536


@pytest.mark.parametrize(
    ("name", "point"),
    [
        ("F1", np.zeros(30)),
        ("F2", np.ones(30)),
        ("F3", np.full(30, SCHWEFEL_X)),
        ("F4", np.zeros(30)),
        ("F5", [-31.97833, -31.97833]),
        ("F6", [0.0898420, -0.7126564]),
    ],
)
def test_value_at_optimum(name, point):
    assert value(name, point) == pytest.approx(FUNCTIONS.get(name).optimum, abs=1e-9)


def test_table3_optima_as_printed():
    assert FUNCTIONS.get("F3").optimum == pytest.approx(-12569.5, abs=0.02)
    assert FUNCTIONS.get("F5").optimum == pytest.approx(0.998, abs=1e-3)
    assert FUNCTIONS.get("F6").optimum == pytest.approx(-1.0316285, abs=1e-7)


def test_hand_computed_points():
    assert value("F1", np.arange(30)) == sum(i * i for i in range(30))
    # F2 at 0: each of the 29 terms is (0 - 1)^2
    assert value("F2", np.zeros(30)) == 29.0
    # F2 at (2, 0, ..., 0): 100 (0 - 4)^2 + (2 - 1)^2 + 28 more terms of 1
    assert value("F2", np.r_[2.0, np.zeros(29)]) == 1600 + 1 + 28
    # F3 at x_i = 1: -30 sin(1)
    assert value("F3", np.ones(30)) == pytest.approx(-30 * np.sin(1.0))
    # F4 with one coordinate pi sqrt(2) at i = 2 and the rest 0: (2 pi^2)/4000 - (-1) + 1
    x = np.zeros(30)
    x[1] = np.pi * np.sqrt(2)
    assert value("F4", x) == pytest.approx(2 * np.pi**2 / 4000 + 2.0)
    # F6 at (1, 1): 4 - 2.1 + 1/3 + 1 - 4 + 4
    assert value("F6", [1.0, 1.0]) == pytest.approx(4 - 2.1 + 1 / 3 + 1 - 4 + 4)
    # F5 at a foxhole centre (0, 0), hole j = 13: the other 24 terms are tiny but not zero
    holes = np.stack([np.tile([-32, -16, 0, 16, 32], 5), np.repeat([-32, -16, 0, 16, 32], 5)])
    terms = [1 / (j + 1 + np.sum((0 - holes[:, j]) ** 6.0)) for j in range(25)]
    assert value("F5", [0.0, 0.0]) == pytest.approx(1 / (1 / 500 + sum(terms)))


@pytest.mark.parametrize("name", ["F1", "F2", "F3", "F4", "F5", "F6"])
def test_vectorised_rows_match_single_calls(name):
    problem = FUNCTIONS.get(name)
    x = np.random.default_rng(0).uniform(problem.lower, problem.upper, (7, problem.dim))
    together = problem.func(x)
    alone = [problem.func(row[None])[0] for row in x]
    assert together.shape == (7,)
    np.testing.assert_allclose(together, alone, rtol=1e-12)
    assert np.all(together >= problem.optimum - 1e-9)


def test_foxholes_equal_the_direct_sum_over_all_25_holes_bit_for_bit():
    """F5 takes its sixth powers on the 5 grid values per coordinate; the values must be the
    same numbers as the direct formula on (n, 2, 25), for single points and populations."""
    from vastpath.optim.functions import FOXHOLES, shekel_foxholes

    x = np.random.default_rng(5).uniform(-65.536, 65.536, (20_000, 2))
    x[:25] = FOXHOLES.T
    diff6 = np.sum((x[:, :, None] - FOXHOLES[None, :, :]) ** 6, axis=1)
    direct = 1.0 / (1.0 / 500.0 + np.sum(1.0 / (np.arange(1, 26) + diff6), axis=1))
    np.testing.assert_array_equal(shekel_foxholes(x), direct)
    np.testing.assert_array_equal(np.concatenate([shekel_foxholes(p[None]) for p in x[:50]]),
                                  direct[:50])  # fmt: skip
