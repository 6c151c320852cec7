"""Bilinear sampling: exact on linear fields, clamped outside, any shape."""

import numpy as np
import xarray as xr
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from vastpath.env.build import grid_axis_km
from vastpath.env.sampling import bilinear, nearest_index

X = grid_axis_km(30.0, 1.5)
Y = grid_axis_km(20.0, 1.5)


def _grid(values):
    return xr.DataArray(values, dims=("y", "x"), coords={"x": X, "y": Y})


def _linear(x, y):
    return 3.0 + 0.7 * x - 1.9 * y


def _bilinear_form(x, y):
    return 1.0 + 0.5 * x + 0.25 * y + 0.01 * x * y


@given(
    arrays(float, 20, elements=st.floats(float(X[0]), float(X[-1]))),
    arrays(float, 20, elements=st.floats(float(Y[0]), float(Y[-1]))),
)
def test_exact_on_linear_and_bilinear_fields(x, y):
    for f in (_linear, _bilinear_form):
        da = _grid(f(X[None, :], Y[:, None]))
        assert np.allclose(bilinear(da, x, y), f(x, y), rtol=1e-12, atol=1e-9)


def test_cell_centres_return_the_cell_values():
    values = np.random.default_rng(0).normal(size=(len(Y), len(X)))
    got = bilinear(_grid(values), X[None, :], Y[:, None])
    assert np.allclose(got, values, rtol=0, atol=1e-12)


def test_outside_the_centres_clamps_to_the_edge():
    da = _grid(_linear(X[None, :], Y[:, None]))
    got = bilinear(da, np.array([-1e3, 1e3, 0.0]), np.array([0.0, 0.0, 1e3]))
    assert np.allclose(got, [_linear(X[0], 0.0), _linear(X[-1], 0.0), _linear(0.0, Y[-1])])


def test_shapes_broadcast_and_booleans_interpolate_as_fractions():
    mask = np.zeros((len(Y), len(X)), dtype=bool)
    mask[:, len(X) // 2 :] = True
    x_mid = 0.5 * (X[len(X) // 2 - 1] + X[len(X) // 2])
    got = bilinear(_grid(mask), np.full((2, 1, 3), x_mid), np.zeros((4, 1)))
    assert got.shape == (2, 4, 3)
    assert np.allclose(got, 0.5)


def test_float32_grid_and_transposed_dims():
    values = _linear(X[None, :], Y[:, None]).astype(np.float32)
    da = _grid(values).transpose("x", "y")
    assert np.allclose(
        bilinear(da, np.array([1.1]), np.array([-2.3])), _linear(1.1, -2.3), atol=1e-4
    )


def test_nearest_index_rounds_half_up_and_clamps_to_the_axis():
    axis = np.array([-1.5, 0.0, 1.5])
    got = nearest_index(axis, np.array([-9.0, -0.8, -0.75, 0.7, 1.5, 9.0]))
    assert got.tolist() == [0, 0, 1, 1, 2, 2]
