"""Numerical kernels: B-spline basis evaluation and Gauss–Legendre tables.

Small array-in/array-out functions that the hot loops of fairspline go through, so a compiled
backend could replace them without touching callers.  Nothing here validates its input: the
public entry points have done that.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

__all__ = ["gauss_legendre", "find_spans", "basis_functions", "evaluate_spline"]


@lru_cache(maxsize=None)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss–Legendre rule on [0, 1] (read-only arrays)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x = 0.5 * (x + 1.0)
    w = 0.5 * w
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def find_spans(knots: np.ndarray, degree: int, n_coef: int, t: np.ndarray) -> np.ndarray:
    """Index ``s`` with ``knots[s] <= t < knots[s + 1]`` and ``degree <= s < n_coef``.

    The right end of the domain belongs to the last non-empty span (curves are closed on the
    right), and parameters outside the domain go to the first or last span, which evaluates the
    polynomial piece there (extrapolation).
    """
    s = np.searchsorted(knots, t, side="right") - 1
    s = np.clip(s, degree, n_coef - 1)
    # At the right end (or beyond) searchsorted lands on a trailing repeated knot: walk back to
    # the last span of positive length.
    last = n_coef - 1
    while knots[last] == knots[last + 1] and last > degree:
        last -= 1
    return np.minimum(s, last)


def basis_functions(knots: np.ndarray, degree: int, span: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The ``degree + 1`` non-zero basis functions at each ``t``, shape (len(t), degree + 1).

    Column r holds N_{span - degree + r, degree}(t): the triangular Cox–de Boor scheme
    (Piegl & Tiller, Algorithm A2.2), vectorized over t.  The denominators are sums of the span
    length and non-negative terms, hence positive for a span of positive length, so the 0/0 = 0
    rule of the recursion (paper Eq. 2) never has to be applied.
    """
    m = t.shape[0]
    basis = np.zeros((m, degree + 1))
    basis[:, 0] = 1.0
    left = np.empty((degree + 1, m))
    right = np.empty((degree + 1, m))
    for j in range(1, degree + 1):
        left[j] = t - knots[span + 1 - j]
        right[j] = knots[span + j] - t
        saved = np.zeros(m)
        for r in range(j):
            temp = basis[:, r] / (right[r + 1] + left[j - r])
            basis[:, r] = saved + right[r + 1] * temp
            saved = left[j - r] * temp
        basis[:, j] = saved
    return basis


def evaluate_spline(
    knots: np.ndarray, coefficients: np.ndarray, degree: int, t: np.ndarray, chunk: int = 131072
) -> np.ndarray:
    """Evaluate sum_i N_{i,degree}(t) c_i for a 1-D array t; coefficients of shape (n, d)."""
    n_coef, dim = coefficients.shape
    out = np.empty((t.shape[0], dim))
    offsets = np.arange(degree + 1)
    for start in range(0, t.shape[0], chunk):
        tt = t[start : start + chunk]
        span = find_spans(knots, degree, n_coef, tt)
        basis = basis_functions(knots, degree, span, tt)
        idx = span[:, None] - degree + offsets
        # Sum over the degree + 1 local coefficients, one coordinate at a time: far less memory
        # traffic than gathering an (m, degree + 1, d) block.
        for k in range(dim):
            out[start : start + chunk, k] = np.einsum("ij,ij->i", basis, coefficients[idx, k])
    return out
