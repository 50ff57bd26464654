"""The ELM's random hidden layer, fast for the few rows of one frame: the product with the input
weights, the biases and tanh.

A frame's candidates reach the committee a few rows at a time (1-8), where two things cost more
than the arithmetic:

- numpy's float32 ``tanh`` runs at about 6.5 ns an element on this machine's AVX2 (it took half
  of the hidden layer's time); :func:`bias_tanh` adds the biases and evaluates a rational
  approximation in one compiled, vectorised pass at about 1.6 ns an element;
- OpenBLAS's sgemm multiplies 4 rows at a time and takes the 1-3 rows left over on a slow path:
  3 rows by a 67 x 2500 layer cost 55 us, 4 rows 36 us, 7 rows 72 us, 8 rows 50 us, and one row
  (its gemv) 13 us.  :func:`layer_product` takes 1 or 2 rows one by one and pads 3 or more to
  a multiple of 4 with zero rows.

Both change a hidden activation by at most a few float32 ulps (the rows' products are summed in
another order; the approximation is within 3.2e-7 of tanh), which is below what the output layer
can tell apart; training goes through the same functions.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# tanh(x) ~ x p(x^2) / q(x^2) on |x| <= TANH_CLAMP, +-1 beyond.  p has degree 6 and q degree 3 in
# x^2 (an odd 13 / even 6 rational).  The coefficients are a fit made for this project (session
# 18): iterated weighted linear least squares for the relative error (Sanathanan & Koerner 1963)
# in u = x / 9, with Lawson's reweighting toward the minimax, on 60000 points of (0, 9],
# converted back to powers of x.  In float64 the fit is within 6.7e-9 of tanh (relative); in
# float32 (the Horner sums below) within 3.2e-7 (absolute) on [-10, 10], against 6e-8 for
# numpy's own float32 tanh (tests/perception/test_hidden_layer.py holds ours to 3.5e-7).
TANH_P = (9.9999999339630941e-01, 1.3084048080373362e-01, 3.1039986567104596e-03, 1.1154753000571510e-05,
          -2.0227036240645142e-08, 5.2788240561280902e-11, -8.4909694546165935e-14)  # fmt: skip
TANH_Q = (1.0, 4.6417375189844096e-01, 2.4495347358736097e-02, 2.5462070679755202e-04)
TANH_CLAMP = 9.0  # float32 tanh(9) rounds to 1: beyond, the approximation's inputs are clamped
SMALL_ROWS = 16  # at most this many rows go through layer_product's row handling; more (training
#   blocks of thousands) are one plain product
GEMM_ROWS = 4  # OpenBLAS's float32 kernel on this machine multiplies this many rows at a time

_P0, _P1, _P2, _P3, _P4, _P5, _P6 = (np.float32(v) for v in TANH_P)
_Q0, _Q1, _Q2, _Q3 = (np.float32(v) for v in TANH_Q)
_CLAMP = np.float32(TANH_CLAMP)
_ONE = np.float32(1.0)


@njit(cache=True, nogil=True, fastmath={"contract"}, error_model="numpy")
def _bias_tanh_rows(z: np.ndarray, b: np.ndarray) -> None:
    """z[r, j] = tanh(z[r, j] + b[j]) in place, row by row (the inner loop is vectorised for
    contiguous rows).  error_model "numpy": no zero-division check in the loop, which would stop
    the vectorising (q >= 1 everywhere)."""
    n, m = z.shape
    for r in range(n):
        row = z[r]
        for j in range(m):
            x = row[j] + b[j]
            x = _CLAMP if x > _CLAMP else (-_CLAMP if x < -_CLAMP else x)
            x2 = x * x
            p = (((((_P6 * x2 + _P5) * x2 + _P4) * x2 + _P3) * x2 + _P2) * x2 + _P1) * x2 + _P0
            q = ((_Q3 * x2 + _Q2) * x2 + _Q1) * x2 + _Q0
            y = x * p / q
            row[j] = _ONE if y > _ONE else (-_ONE if y < -_ONE else y)


def bias_tanh(z: np.ndarray, biases: np.ndarray) -> np.ndarray:
    """``tanh(z + biases)`` in place for float32 rows ``z`` (n, m) and ``biases`` (m,); returns ``z``."""
    if z.dtype != np.float32 or biases.dtype != np.float32 or z.ndim != 2 or z.shape[1] != biases.shape[0]:
        raise ValueError(f"bias_tanh needs float32 (n, m) and (m,), got {z.dtype} {z.shape} and "
                         f"{biases.dtype} {biases.shape}")  # fmt: skip
    _bias_tanh_rows(z, biases)
    return z


def tanh(z: np.ndarray) -> np.ndarray:
    """The approximation of tanh :func:`bias_tanh` uses, of float32 ``z`` (a new array)."""
    z = np.array(z, dtype=np.float32, ndmin=1, order="C")
    _bias_tanh_rows(z.reshape(1, -1), np.zeros(z.size, np.float32))
    return z


def layer_product(z: np.ndarray, weights: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """``z @ weights`` (float32), taken the fast way for a few rows (module docstring): 1-2 rows
    one at a time, 3 to SMALL_ROWS padded with zero rows to a multiple of GEMM_ROWS; more rows,
    or an ``out`` given, as one product into ``out``."""
    n = len(z)
    if out is not None or n > SMALL_ROWS or n == 0 or n % GEMM_ROWS == 0:
        return np.matmul(z, weights, out=out)
    if n <= 2:
        res = np.empty((n, weights.shape[1]), np.float32)
        for i in range(n):
            np.matmul(z[i], weights, out=res[i])
        return res
    padded = np.zeros((-(-n // GEMM_ROWS) * GEMM_ROWS, z.shape[1]), np.float32)
    padded[:n] = z
    return np.matmul(padded, weights)[:n]


def compile_kernels() -> None:
    """Compile (or load from numba's cache) the kernels now, not at the first frame."""
    bias_tanh(np.zeros((2, 3), np.float32), np.zeros(3, np.float32))
    bias_tanh(np.zeros((3, 2), np.float32).T, np.zeros(3, np.float32))
