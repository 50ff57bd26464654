"""The ELM's hidden layer kernels: the tanh approximation, the fused biases, the row handling."""

from __future__ import annotations

import numpy as np
import pytest

from rps_perception import hidden_layer


def test_tanh_approximation_is_within_its_stated_bound_of_tanh_everywhere():
    x = np.linspace(-12.0, 12.0, 400001, dtype=np.float32)
    x = np.concatenate([x, np.float32([0.0, -0.0, 1e-30, -1e-30, 1e-8, 3e38, -3e38])])
    ref = np.tanh(x.astype(np.float64))
    got = hidden_layer.tanh(x)
    assert got.dtype == np.float32 and got.shape == x.shape
    assert np.abs(got - ref).max() <= 3.5e-7  # the module's 3.2e-7, with a margin for other CPUs
    assert np.abs(got).max() <= 1.0  # never beyond the range of tanh
    assert np.all(np.sign(got) == np.sign(x))  # odd, and 0 at 0
    small = x[np.abs(x) < 1e-3]
    np.testing.assert_allclose(got[np.abs(x) < 1e-3], small, rtol=1e-6)  # tanh x ~ x near 0
    assert np.all(np.diff(hidden_layer.tanh(np.linspace(-4, 4, 20001, dtype=np.float32))) >= 0)  # monotone


def test_tanh_passes_nan_through():
    assert np.isnan(hidden_layer.tanh(np.float32([np.nan]))[0])


def test_bias_tanh_equals_tanh_of_the_sum_in_place_for_contiguous_and_strided_rows():
    rng = np.random.default_rng(3)
    b = rng.normal(size=37).astype(np.float32)
    for z in (rng.normal(scale=3, size=(5, 37)).astype(np.float32),
              rng.normal(scale=3, size=(37, 6)).astype(np.float32).T,  # a transposed view
              rng.normal(scale=3, size=(8, 74)).astype(np.float32)[:, ::2]):  # fmt: skip
        ref = np.tanh(z.astype(np.float64) + b)
        out = hidden_layer.bias_tanh(z, b)
        assert out is z
        assert np.abs(z - ref).max() <= 3.5e-7


def test_bias_tanh_rejects_what_it_cannot_take():
    with pytest.raises(ValueError, match="float32"):
        hidden_layer.bias_tanh(np.zeros((2, 3)), np.zeros(3, np.float32))
    with pytest.raises(ValueError, match=r"\(2, 3\)"):
        hidden_layer.bias_tanh(np.zeros((2, 3), np.float32), np.zeros(4, np.float32))


@pytest.mark.parametrize("n", [0, 1, 2, 3, 4, 5, 7, 8, 13, 16, 17, 40])
def test_layer_product_is_the_matrix_product_for_any_number_of_rows(n):
    rng = np.random.default_rng(n)
    z = rng.normal(size=(n, 67)).astype(np.float32)
    w = rng.normal(size=(67, 300)).astype(np.float32)
    got = hidden_layer.layer_product(z, w)
    assert got.shape == (n, 300) and got.dtype == np.float32
    np.testing.assert_allclose(got, z.astype(np.float64) @ w, atol=2e-4, rtol=1e-5)
    again = hidden_layer.layer_product(z.copy(), w)
    np.testing.assert_array_equal(got, again)  # the same rows, the same path, the same bits


def test_layer_product_writes_into_out_when_given():
    rng = np.random.default_rng(1)
    z, w = rng.normal(size=(3, 5)).astype(np.float32), rng.normal(size=(5, 4)).astype(np.float32)
    out = np.empty((3, 4), np.float32)
    assert hidden_layer.layer_product(z, w, out) is out
    np.testing.assert_allclose(out, z @ w, rtol=1e-6)
