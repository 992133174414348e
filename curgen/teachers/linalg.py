"""Small dense linear algebra for the teachers' Bayesian models, single-threaded.

NumPy's LAPACK calls run on OpenBLAS's threads; on a machine whose cores are already busy (a study runs two
worker processes on two cores) a 200 x 200 Cholesky factorisation then takes tens of milliseconds instead of
well under one. These numba kernels do the same arithmetic on one thread. Kernels take and return float64
arrays and are tested against NumPy (tests/test_literature_teachers.py).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def cholesky(a: np.ndarray) -> np.ndarray:
    """Lower Cholesky factor L of a symmetric positive-definite a (n, n): a = L L^T."""
    n = a.shape[0]
    lower = np.zeros((n, n))
    for j in range(n):
        total = a[j, j]
        for k in range(j):
            total -= lower[j, k] * lower[j, k]
        if total <= 0.0:
            raise ValueError("matrix is not positive definite")
        lower[j, j] = np.sqrt(total)
        for i in range(j + 1, n):
            total = a[i, j]
            for k in range(j):
                total -= lower[i, k] * lower[j, k]
            lower[i, j] = total / lower[j, j]
    return lower


@numba.njit(cache=True)
def solve_lower(lower: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with L x = b, L lower triangular (n, n), b (n,) or (n, m)."""
    x = b.copy()
    n = lower.shape[0]
    for i in range(n):
        for k in range(i):
            x[i] -= lower[i, k] * x[k]
        x[i] /= lower[i, i]
    return x


@numba.njit(cache=True)
def solve_upper_transposed(lower: np.ndarray, b: np.ndarray) -> np.ndarray:
    """x with L^T x = b, L lower triangular (n, n), b (n,) or (n, m)."""
    x = b.copy()
    n = lower.shape[0]
    for i in range(n - 1, -1, -1):
        for k in range(i + 1, n):
            x[i] -= lower[k, i] * x[k]
        x[i] /= lower[i, i]
    return x
