"""Numerical kernels: B-spline basis evaluation, Gauss–Legendre tables and curvature.

Small array-in/array-out functions that the hot loops of fairspline go through, so a compiled
backend could replace them without touching callers.  Nothing here validates its input: the
public entry points have done that.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

__all__ = [
    "gauss_legendre",
    "find_spans",
    "span_bounds",
    "basis_functions",
    "basis_function_derivatives",
    "basis_triangle",
    "evaluate_spline",
    "PiecewisePolynomial",
    "kappa_from_derivatives",
    "kappa_rate_from_derivatives",
    "curvature_vector_from_derivatives",
]


@lru_cache(maxsize=None)
def gauss_legendre(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Nodes and weights of the n-point Gauss–Legendre rule on [0, 1] (read-only arrays)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x = 0.5 * (x + 1.0)
    w = 0.5 * w
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def span_bounds(knots: np.ndarray, degree: int, n_coef: int) -> tuple[int, int]:
    """First and last knot span of positive length in the domain (the clip range of :func:`find_spans`)."""
    # At the right end (or beyond) searchsorted lands on a trailing repeated knot: walk back to
    # the last span of positive length.  Before the left end, walk forward to the first one
    # (knots[degree] may be repeated inside the domain, and an empty span has no basis).
    last = n_coef - 1
    while knots[last] == knots[last + 1] and last > degree:
        last -= 1
    first = degree
    while knots[first] == knots[first + 1] and first < last:
        first += 1
    return first, last


def find_spans(
    knots: np.ndarray, degree: int, n_coef: int, t: np.ndarray, bounds: tuple[int, int] | None = None
) -> np.ndarray:
    """Index ``s`` with ``knots[s] <= t < knots[s + 1]`` and ``degree <= s < n_coef``.

    The right end of the domain belongs to the last non-empty span (curves are closed on the
    right), and parameters outside the domain go to the first or last span, which evaluates the
    polynomial piece there (extrapolation).  ``bounds`` may pass :func:`span_bounds` of the
    knots when the caller keeps it (the same knots searched again and again).
    """
    s = np.searchsorted(knots, t, side="right") - 1
    first, last = span_bounds(knots, degree, n_coef) if bounds is None else bounds
    if not isinstance(s, np.ndarray) or s.ndim == 0:  # a scalar parameter
        return np.clip(s, first, last)
    np.maximum(s, first, out=s)
    np.minimum(s, last, out=s)
    return s


def basis_functions(knots: np.ndarray, degree: int, span: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The ``degree + 1`` non-zero basis functions at each ``t``, shape (len(t), degree + 1).

    Column r holds N_{span - degree + r, degree}(t): the last row of :func:`basis_triangle`
    (Piegl & Tiller, Algorithm A2.2, vectorized over t).  The denominators are sums of the span
    length and non-negative terms, hence positive for a span of positive length, so the 0/0 = 0
    rule of the recursion (paper Eq. 2) never has to be applied.
    """
    return np.ascontiguousarray(basis_triangle(knots, degree, span, t)[degree].T)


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


def basis_function_derivatives(
    knots: np.ndarray, degree: int, span: np.ndarray, t: np.ndarray, n_ders: int
) -> np.ndarray:
    """Non-zero basis functions and their derivatives, shape (n_ders + 1, len(t), degree + 1).

    ``out[k, :, r]`` is the k-th derivative of N_{span - degree + r, degree} at t (Piegl &
    Tiller, Algorithm A2.3, vectorized over t; orders above the degree are zero).  The basis
    functions of every lower degree and the knot differences come from :func:`basis_triangle`
    (A2.3's table ``ndu``: ``ndu[r, j]`` is ``tri[j, r]``, ``ndu[j, r]`` is ``dif[j, r]``).
    Every branch of the algorithm depends only on the orders, never on t, so the whole table is
    a fixed sequence of array operations.  Spans must have positive length.
    """
    p = degree
    m = t.shape[0]
    n = min(n_ders, p)
    tri, dif = basis_triangle(knots, p, span, t, differences=True)
    out = np.zeros((n_ders + 1, m, p + 1))
    out[0] = tri[p].T
    a = np.empty((2, p + 1, m))
    for r in range(p + 1):
        s1, s2 = 0, 1
        a[0, 0] = 1.0
        for k in range(1, n + 1):
            d = np.zeros(m)
            rk, pk = r - k, p - k
            if r >= k:
                a[s2, 0] = a[s1, 0] / dif[pk + 1, rk]
                d += a[s2, 0] * tri[pk, rk]
            j1 = 1 if rk >= -1 else -rk
            j2 = k - 1 if r - 1 <= pk else p - r
            for j in range(j1, j2 + 1):
                a[s2, j] = (a[s1, j] - a[s1, j - 1]) / dif[pk + 1, rk + j]
                d += a[s2, j] * tri[pk, rk + j]
            if r <= pk:
                a[s2, k] = -a[s1, k - 1] / dif[pk + 1, r]
                d += a[s2, k] * tri[pk, r]
            out[k, :, r] = d
            s1, s2 = s2, s1
    factor = float(p)
    for k in range(1, n + 1):
        out[k] *= factor
        factor *= p - k
    return out


_FACTORIALS = np.array([float(np.prod(np.arange(1, r + 1))) for r in range(32)])


def basis_triangle(
    knots: np.ndarray, degree: int, span: np.ndarray, t: np.ndarray, differences: bool = False
) -> Any:
    """Non-zero basis functions of every degree 0 ... ``degree`` on the given spans.

    Returns shape (degree + 1, degree + 1, len(t)): ``out[q, r]`` is N_{span - q + r, q}(t) for
    r <= q (zero above).  The triangular Cox–de Boor scheme with the inner loop over r as
    array operations (one pass per degree), so its cost hardly grows with the number of spans.
    With ``differences=True`` it returns ``(out, dif)``, where ``dif[q, r]`` (r < q, zero
    elsewhere) is the denominator of that pass, (knots[span + r + 1] - t) + (t - knots[span + 1 - q + r])
    = knots[span + r + 1] - knots[span + 1 - q + r]: the knot differences the derivatives need.

    Examples
    --------
    >>> import numpy as np
    >>> knots = np.arange(-5.0, 7.0)  # the paper's one-segment quintic; at t = 0, Eq. (11)
    >>> (basis_triangle(knots, 5, np.array([5]), np.array([0.0]))[5, :, 0] * 120).round(9).tolist()
    [1.0, 26.0, 66.0, 26.0, 1.0, 0.0]
    """
    m = t.shape[0]
    out = np.zeros((degree + 1, degree + 1, m))
    out[0, 0] = 1.0
    dif = np.zeros((degree + 1, degree + 1, m)) if differences else None
    if degree > 0:
        j = np.arange(1, degree + 1)
        left = t[None, :] - knots[span[None, :] + 1 - j[:, None]]  # left[j-1] = t - knots[span+1-j]
        right = knots[span[None, :] + j[:, None]] - t[None, :]  # right[j-1] = knots[span+j] - t
        for q in range(1, degree + 1):
            prev = out[q - 1, :q]  # N_{span-q+1+r, q-1}, r = 0 ... q-1
            rr = right[:q]  # right[r+1] for r = 0 ... q-1
            ll = left[q - 1 :: -1][:q]  # left[q-r] for r = 0 ... q-1
            den = rr + ll
            if dif is not None:
                dif[q, :q] = den
            temp = prev / den
            out[q, :q] = rr * temp
            out[q, 1 : q + 1] += ll * temp
    return out if dif is None else (out, dif)


# ---------------------------------------------------------------------- curvature
# The curvature formulas live here once, as kernels on derivative arrays (one row per
# parameter); geometry, analysis and fairing call them with derivatives they computed anyway.


def kappa_from_derivatives(d1: np.ndarray, d2: np.ndarray, speed2: np.ndarray | None = None) -> np.ndarray:
    """Curvature from R' and R'' (Eq. 9), shape (m,): signed in 2D, the magnitude in 3D.

    Planar: kappa = cross(R', R'') / |R'|**3 = (x' y'' - y' x'') / |R'|**3, positive where the
    tangent turns counter-clockwise (the sign convention of :mod:`fairspline.geometry`).  Space
    curves: |R' x R''| / |R'|**3.  NaN where R' = 0 (no warning).  ``speed2`` may pass |R'|**2
    when the caller has it.
    """
    if speed2 is None:
        speed2 = np.einsum("ij,ij->i", d1, d1)
    if d1.shape[1] == 2:
        cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    else:
        cross = np.linalg.norm(np.cross(d1, d2), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return cross / (speed2 * np.sqrt(speed2))  # |R'|^3, cheaper than speed2 ** 1.5


def kappa_rate_from_derivatives(
    d1: np.ndarray,
    d2: np.ndarray,
    d3: np.ndarray,
    kappa: np.ndarray | None = None,
    speed2: np.ndarray | None = None,
) -> np.ndarray:
    """d kappa / dt of a planar curve from its first three derivatives, shape (m,).

    d kappa / dt = cross(R', R'3) / |R'|**3 - 3 kappa (R' . R'') / |R'|**2, R'3 the third
    derivative (Eq. 9 differentiated); d kappa / ds is this over |R'|.  ``kappa`` and
    ``speed2`` (|R'|**2) may pass values the caller has.  NaN where R' = 0 (no warning).
    """
    if speed2 is None:
        speed2 = np.einsum("ij,ij->i", d1, d1)
    if kappa is None:
        kappa = kappa_from_derivatives(d1, d2, speed2)
    with np.errstate(divide="ignore", invalid="ignore"):
        # cross(R', R'3) / |R'|^3 is the curvature formula with R'3 in place of R''
        return kappa_from_derivatives(d1, d3, speed2) - 3.0 * kappa * np.einsum("ij,ij->i", d1, d2) / speed2


def curvature_vector_from_derivatives(d1: np.ndarray, d2: np.ndarray, speed2: np.ndarray | None = None) -> np.ndarray:
    """Curvature vector ((R' x R'') x R') / |R'|**4 (Eq. 8) from R' and R'', shape (m, d).

    Uses (a x b) x a = b (a . a) - a (a . b), valid in 2D and 3D; points towards the centre of
    curvature, length |kappa|.  NaN where R' = 0 (no warning).  ``speed2`` may pass |R'|**2.
    """
    aa = np.einsum("ij,ij->i", d1, d1) if speed2 is None else speed2
    ab = np.einsum("ij,ij->i", d1, d2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (d2 * aa[:, None] - d1 * ab[:, None]) / (aa**2)[:, None]


def _hodograph_step(knots: np.ndarray, coefficients: np.ndarray, degree: int) -> np.ndarray:
    """Control points of the derivative of a degree-``degree`` spline (0/0 taken as 0)."""
    n = coefficients.shape[0]
    denom = knots[degree + 1 : degree + n] - knots[1:n]
    scale = np.zeros_like(denom)
    np.divide(degree, denom, out=scale, where=denom > 0)
    return (coefficients[1:] - coefficients[:-1]) * scale[:, None]


class PiecewisePolynomial:
    """A spline as local Taylor polynomials, one per non-empty knot span (scipy's ``PPoly``).

    On piece i, ``R(t) = sum_r coefficients[i, r] * (t - breaks[i])**r``: the coefficients are
    R^(r)(breaks[i]+) / r!, computed exactly from the B-spline by :func:`basis_function_derivatives`.
    Horner's rule on them costs ``degree`` multiply-adds per coordinate and point, far fewer
    array operations than the triangular de Boor scheme, and one table gives the point and
    all its derivatives together.  Pieces are closed on the left (right-continuous
    derivatives at interior knots) except the last, which includes the domain end; parameters
    outside the domain use the end pieces (extrapolation).

    Parameters
    ----------
    knots, coefficients, degree
        A valid B-spline: non-decreasing knots with a non-empty domain, coefficients (n, d).

    Examples
    --------
    >>> import numpy as np
    >>> pp = PiecewisePolynomial(np.arange(-5.0, 7.0), np.c_[np.arange(6.0), np.zeros(6)], 5)
    >>> pp.coefficients[0, :, 0].round(12).tolist()  # x(t) = 2 + t (linear precision)
    [2.0, 1.0, 0.0, 0.0, 0.0, 0.0]
    >>> pp.derivatives(np.array([0.5]), 1)[:, 0, 0].round(12).tolist()
    [2.5, 1.0]
    """

    __slots__ = ("breaks", "coefficients", "degree", "_scaled", "_unit")

    #: Parameters per block: bounds the temporaries to a few block-sized vectors and keeps
    #: them in cache (measured best between 4096 and 65536 on 1e6 parameters).
    block = 16384

    def __init__(self, knots: np.ndarray, coefficients: np.ndarray, degree: int) -> None:
        n_coef = coefficients.shape[0]
        a, b = knots[degree], knots[n_coef]
        inside = knots[(knots >= a) & (knots <= b)]
        breaks = inside[np.concatenate(([True], inside[1:] > inside[:-1]))]  # sorted: no np.unique
        left = breaks[:-1]
        span = np.searchsorted(knots, left, side="right") - 1  # knots[span] <= x < knots[span+1]
        # R^(r)(x+) = sum_j N_{span-p+r+j, p-r}(x) Q^(r)_{span-p+j}: the basis of every lower
        # degree comes from one triangle, the hodograph control points Q^(r) from differences
        # (so a constant curve has exactly zero derivatives).  Equally spaced knots give the
        # same triangle on every piece: compute it once.
        gaps = np.diff(knots)
        if gaps.size and np.all(gaps == gaps[0]):
            tri = basis_triangle(knots, degree, span[:1], left[:1])  # broadcasts over the pieces
        else:
            tri = basis_triangle(knots, degree, span, left)
        # all hodographs in one zero-padded stack, then one gather and one weighted sum
        hodo = np.zeros((degree + 1,) + coefficients.shape)
        hodo[0] = coefficients
        for r in range(1, degree + 1):
            hodo[r, : n_coef - r] = _hodograph_step(
                knots[r - 1 : knots.shape[0] - r + 1], hodo[r - 1, : n_coef - r + 1], degree - r + 1
            )
        idx = span[:, None] - degree + np.arange(degree + 1)  # (pieces, j)
        weights = tri[::-1].transpose(0, 2, 1)  # (r, pieces, j): N_{., degree - r}, zero past j = degree - r
        taylor = (weights[..., None] * hodo[:, idx]).sum(axis=2)  # (r, pieces, d)
        taylor /= _FACTORIALS[: degree + 1, None, None]
        taylor = taylor.transpose(1, 0, 2)
        self.breaks = breaks
        self.coefficients = taylor
        self.degree = degree
        # Coefficient tables per derivative order, laid out (order r, coordinate, piece) so that
        # Horner's rule gathers one contiguous row per step.
        self._scaled: dict[int, np.ndarray] = {}
        # Unit-spaced integer breakpoints (the paper's knots): the piece is floor(t - breaks[0]).
        self._unit = bool(
            breaks[0] == np.floor(breaks[0])
            and np.array_equal(breaks, breaks[0] + np.arange(breaks.shape[0], dtype=float))
        )

    def _coefficients(self, nu: int) -> np.ndarray:
        """Taylor coefficients of the nu-th derivative, shape (degree + 1 - nu, d, pieces)."""
        c = self._scaled.get(nu)
        if c is None:
            k = self.degree
            r = np.arange(nu, k + 1, dtype=float)
            falling = np.ones_like(r)
            for j in range(nu):
                falling *= r - j  # r! / (r - nu)!
            scaled = self.coefficients[:, nu:] * falling[None, :, None]
            c = np.ascontiguousarray(scaled.transpose(1, 2, 0))
            self._scaled[nu] = c
        return c

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Piece index i (breaks[i] <= t < breaks[i + 1], ends clipped) and local u = t - breaks[i]."""
        br = self.breaks
        last = br.shape[0] - 2
        if self._unit:
            # t - breaks[0] never rounds below an integer it reaches, so the guess is right or
            # one too high (within an ulp below a knot); one comparison corrects it.
            i = (t - br[0]).astype(np.intp)
            np.clip(i, 0, last, out=i)
            i -= (t < br[i]) & (i > 0)
        else:
            i = np.searchsorted(br, t, side="right") - 1
            np.clip(i, 0, last, out=i)
        return i, t - br[i]

    def evaluate(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """The nu-th derivative at a 1-D array t, shape (len(t), d); zero above the degree."""
        d = self.coefficients.shape[2]
        m = t.shape[0]
        if nu > self.degree:
            return np.zeros((m, d))
        c = self._coefficients(nu)
        top = c.shape[0] - 1
        out = np.empty((m, d))
        for start in range(0, m, self.block):
            stop = min(start + self.block, m)
            i, u = self._locate(t[start:stop])
            for j in range(d):
                # one coordinate at a time on contiguous vectors: far fewer strided passes
                acc = np.take(c[top, j], i)
                for r in range(top - 1, -1, -1):
                    acc *= u
                    acc += np.take(c[r, j], i)
                out[start:stop, j] = acc
        return out

    def derivatives(self, t: np.ndarray, nu_max: int, nu_min: int = 0) -> np.ndarray:
        """Orders nu_min ... nu_max at a 1-D array t together, shape (nu_max - nu_min + 1, len(t), d).

        One pass of Horner's rule for a polynomial and its derivatives: the j-th accumulator
        holds the j-th derivative divided by j!.  Orders below ``nu_min`` are computed on the
        way but not stored (curvature needs orders 1 and 2 only).
        """
        c = self._coefficients(0)
        k = self.degree
        d = c.shape[1]
        m = t.shape[0]
        out = np.zeros((nu_max - nu_min + 1, m, d))
        top = min(nu_max, k)
        for start in range(0, m, self.block):
            stop = min(start + self.block, m)
            i, u = self._locate(t[start:stop])
            for dim in range(d):
                acc = [np.take(c[k, dim], i)] + [np.zeros(stop - start) for _ in range(top)]
                for r in range(k - 1, -1, -1):
                    for j in range(min(top, k - r), 0, -1):
                        acc[j] *= u
                        acc[j] += acc[j - 1]
                    acc[0] *= u
                    acc[0] += np.take(c[r, dim], i)
                for j in range(nu_min, top + 1):
                    out[j - nu_min, start:stop, dim] = acc[j]
        fact = 1.0
        for j in range(2, top + 1):
            fact *= j
            if j >= nu_min:
                out[j - nu_min] *= fact
        return out
