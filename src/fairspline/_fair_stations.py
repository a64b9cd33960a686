"""Stations at equal arc length for :func:`fairspline.fair` (shared by the fairing modules).

The fairing residuals are evaluated at m stations equally spaced in normalized arc length,
re-placed on every evaluation (the paper rescales the perimeter to 1).  :class:`StationPlacer`
finds their parameters with a fixed composite Gauss–Legendre rule (so the stations are smooth
functions of the control points), :class:`SpanPolynomials` tabulates the basis derivatives per
knot span, and :class:`Stations` holds the spans and basis derivatives at a set of stations.
Internal: the names here are shared with :mod:`fairspline._fair_model` and the tests.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse

from ._cache import RecentCache
from ._numeric import basis_function_derivatives, find_spans, gauss_legendre, span_bounds

__all__ = ["SUB_PER_SPAN", "gauss_antiderivative", "StationPlacer", "SpanPolynomials", "Stations", "tables_for"]

#: Arc-length rule used to place stations during the iteration (see StationPlacer): pieces
#: per knot span, Gauss nodes per piece, Newton steps for t(s).
SUB_PER_SPAN = 4
_GL_STATIONS = 10
_NEWTON_STATIONS = 4


def gauss_antiderivative(g: int) -> np.ndarray:
    """Matrix A (g x g + 1): speed values at the g Gauss nodes on [0, 1] -> coefficients of the
    antiderivative (in powers of u, constant term 0) of their interpolating polynomial.

    Integrating the interpolant is the Gauss–Legendre rule, so the arc length table built from
    it agrees with composite Gauss–Legendre quadrature, and s(t) and its inverse are cheap
    polynomial evaluations.
    """
    x, _ = gauss_legendre(g)
    vinv = np.linalg.inv(np.vander(x, g, increasing=True))  # values -> coefficients c_k of u^k
    out = np.zeros((g + 1, g))
    out[1:] = vinv / np.arange(1, g + 1)[:, None]
    return out


class StationPlacer:
    """Stations at equal arc length, fast: composite Gauss–Legendre on a fixed subdivision.

    Every knot span is cut into SUB_PER_SPAN equal pieces; on each, the speed |R'| at
    _GL_STATIONS Gauss nodes is interpolated by a polynomial whose antiderivative gives s(t)
    (exactly the Gauss–Legendre value at the piece ends), and t(s) is found by Newton's method
    on that polynomial.  The rule is fixed, so the stations are smooth functions of the
    control points (an adaptive rule would switch and make the cost jump between trials).
    The same interpolatory rule integrates d s / d q_j for the Jacobian.  Checked against
    :class:`fairspline.ArcLength` in the tests.
    """

    def __init__(self, knots: np.ndarray, degree: int, n_cp: int) -> None:
        self.knots, self.p, self.n = knots, degree, n_cp
        spans = np.arange(degree, n_cp)
        spans = spans[knots[spans + 1] > knots[spans]]
        self.spans = spans
        u = np.linspace(0.0, 1.0, SUB_PER_SPAN + 1)
        lo, hi = knots[spans], knots[spans + 1]
        edges = lo[:, None] + (hi - lo)[:, None] * u[None, :]
        self.a = edges[:, :-1].ravel()
        self.h = (edges[:, 1:] - edges[:, :-1]).ravel()
        self.span = np.repeat(spans, SUB_PER_SPAN)
        x, _ = gauss_legendre(_GL_STATIONS)
        nodes = (self.a[:, None] + self.h[:, None] * x[None, :]).ravel()
        sp = np.repeat(self.span, x.shape[0])
        self.g = x.shape[0]
        self.b1 = basis_function_derivatives(knots, degree, sp, nodes, 1)[1]
        self.idx = sp[:, None] - degree + np.arange(degree + 1)
        self._node_matrix: scipy.sparse.csr_matrix | None = None
        self.anti = gauss_antiderivative(self.g)
        self.anti_t = np.ascontiguousarray(self.anti.T)
        weights = self.anti.sum(axis=0)  # the antiderivative at u = 1: Gauss–Legendre weights
        # B'_j at the nodes per piece as (piece, function, node); times weight and piece length
        self.b1_t = np.ascontiguousarray(self.b1.reshape(-1, self.g, degree + 1).transpose(0, 2, 1))
        self.b1_whole = self.b1_t * (weights[None, None, :] * self.h[:, None, None])
        self.span_functions = (spans[:, None] - degree + np.arange(degree + 1)).ravel()
        self.slopes = np.arange(1.0, self.g + 1)
        self._grids: dict[int, np.ndarray] = {}

    @property
    def node_matrix(self) -> scipy.sparse.csr_matrix:
        """R' at the nodes is one sparse product with the control points (the knots are fixed);
        built on first use (the compiled kernel does not need it)."""
        if self._node_matrix is None:
            p = self.p
            indptr = np.arange(0, self.b1.size + 1, p + 1)
            self._node_matrix = scipy.sparse.csr_matrix((self.b1.ravel(), self.idx.ravel(), indptr), shape=(self.b1.shape[0], self.n))
        return self._node_matrix

    def node_derivatives(self, cp: np.ndarray) -> np.ndarray:
        """R'(t) at every Gauss node, shape (pieces * g, 2)."""
        return self.node_matrix @ cp

    def stations(self, cp: np.ndarray, m: int, d1: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, piece index, local coordinate u in [0, 1]) of m stations at equal arc length.

        ``d1`` may pass :meth:`node_derivatives` of ``cp`` when the caller has it already.
        """
        if d1 is None:
            d1 = self.node_derivatives(cp)
        speed = np.hypot(d1[:, 0], d1[:, 1]).reshape(-1, self.g)
        coef = speed @ self.anti_t * self.h[:, None]  # s over each piece, powers of u, (pieces, g + 1)
        piece = coef.sum(axis=1)
        cum = np.empty(piece.shape[0] + 1)
        cum[0] = 0.0
        np.cumsum(piece, out=cum[1:])
        grid = self._grids.get(m)
        if grid is None:
            grid = self._grids[m] = np.linspace(0.0, 1.0, m)
        target = grid * cum[-1]
        k = np.searchsorted(cum, target, side="right") - 1
        np.maximum(k, 0, out=k)
        np.minimum(k, piece.shape[0] - 1, out=k)
        g = self.g
        # s - cum[k] over the piece (row 0) and its derivative (row 1), powers of u, one column
        # per station (the loops below run along the stations, contiguous)
        c = np.zeros((2, g + 1, m))
        c[0] = coef[k].T
        np.multiply(c[0, 1:], self.slopes[:, None], out=c[1, :g])
        rem = target - cum[k]
        pk = piece[k]
        u = np.zeros(m)
        np.divide(rem, pk, out=u, where=pk > 0)
        np.maximum(u, 0.0, out=u)
        np.minimum(u, 1.0, out=u)
        powers = np.empty((g + 1, m))
        powers[0] = 1.0
        step = np.empty(m)
        for _ in range(_NEWTON_STATIONS):
            powers[1:] = u
            np.multiply.accumulate(powers, axis=0, out=powers)  # u**0 ... u**g
            val = np.einsum("em,kem->km", powers, c)
            f = val[0] - rem
            fp = val[1]
            step[:] = 0.0
            np.divide(f, fp, out=step, where=fp > 0)
            u -= step
            np.maximum(u, 0.0, out=u)
            np.minimum(u, 1.0, out=u)
        t = self.a[k] + self.h[k] * u
        t[0], t[-1] = self.knots[self.p], self.knots[self.n]
        u[0], u[-1] = 0.0, 1.0
        return t, k, u


class SpanPolynomials:
    """Each knot span's basis derivatives as polynomials in x = (t - t_span) / h_span.

    The knots never change during fairing, so the 1st–3rd derivatives of the degree + 1 basis
    functions of every span are tabulated once as power-basis coefficients (fitted exactly at
    degree + 1 Chebyshev points); evaluating them at new stations is then one small product
    per order instead of the Cox–de Boor recursion.
    """

    def __init__(self, knots: np.ndarray, degree: int, n_cp: int) -> None:
        p = degree
        spans = np.arange(p, n_cp)
        spans = spans[knots[spans + 1] > knots[spans]]
        x = 0.5 - 0.5 * np.cos(np.pi * (np.arange(p + 1) + 0.5) / (p + 1))
        h = knots[spans + 1] - knots[spans]
        tt = (knots[spans][:, None] + h[:, None] * x[None, :]).ravel()
        sp = np.repeat(spans, p + 1)
        d = basis_function_derivatives(knots, p, sp, tt, 3)  # (4, spans * (p + 1), p + 1)
        vinv = np.linalg.inv(np.vander(x, p + 1, increasing=True))
        coef = np.zeros((n_cp, p + 1, 3, p + 1))  # [span, power, order - 1, function]
        for nu in range(1, 4):
            vals = d[nu].reshape(spans.shape[0], p + 1, p + 1)  # (span, point, function)
            coef[spans, :, nu - 1] = np.einsum("ep,spr->ser", vinv, vals)
        self.coef = coef.reshape(n_cp, p + 1, 3 * (p + 1))
        self.knots, self.p, self.n = knots, p, n_cp
        self.bounds = span_bounds(knots, p, n_cp)
        self.h = np.ones(n_cp)
        self.h[spans] = h

    def derivatives(self, span: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Orders 1, 2, 3 of the basis at t on the given spans, shape (len(t), 3, degree + 1)."""
        p = self.p
        x = (t - self.knots[span]) / self.h[span]
        powers = np.empty((t.shape[0], 1, p + 1))
        powers[:, 0, 0] = 1.0
        powers[:, 0, 1:] = x[:, None]
        np.multiply.accumulate(powers, axis=2, out=powers)
        return np.matmul(powers, self.coef[span]).reshape(t.shape[0], 3, p + 1)


#: Knot vectors whose tables :func:`tables_for` keeps (the editor and automatic fairing fair
#: curves on the same knots again and again; a few entries cover them).
_tables: RecentCache[tuple["StationPlacer", "SpanPolynomials"]] = RecentCache(8)


def tables_for(knots: np.ndarray, degree: int, n_cp: int) -> tuple["StationPlacer", "SpanPolynomials"]:
    """The station placer and span tables of a knot vector, built once per knot vector.

    Both depend on the knots and degree only (never on the control points), and nothing
    writes to them after construction, so one pair is shared by every fair on these knots;
    the 8 most recently used knot vectors are kept.
    """
    knots = np.asarray(knots, dtype=float)

    def build() -> tuple["StationPlacer", "SpanPolynomials"]:
        own = knots.copy()
        own.flags.writeable = False
        pair = (StationPlacer(own, degree, n_cp), SpanPolynomials(own, degree, n_cp))
        for table in pair:  # shared from now on: read-only, so no caller can change another's
            for value in vars(table).values():
                if isinstance(value, np.ndarray):
                    value.flags.writeable = False
        return pair

    return _tables.get((degree, n_cp, knots.tobytes()), build)


class Stations:
    """Station parameters with their spans and basis derivatives (constant while t is fixed)."""

    __slots__ = ("t", "span", "b", "b1", "b2", "b3", "idx", "piece", "u")

    def __init__(self, knots: np.ndarray, degree: int, n_cp: int, t: np.ndarray, piece=None, u=None, table=None) -> None:
        self.t = t
        self.span = find_spans(knots, degree, n_cp, t, None if table is None else table.bounds)
        if table is None:
            d = np.ascontiguousarray(basis_function_derivatives(knots, degree, self.span, t, 3)[1:].transpose(1, 0, 2))
        else:
            d = table.derivatives(self.span, t)
        self.b = d  # (m, 3, degree + 1): orders 1, 2, 3
        self.b1, self.b2, self.b3 = d[:, 0], d[:, 1], d[:, 2]
        self.idx = self.span[:, None] - degree + np.arange(degree + 1)
        self.piece, self.u = piece, u
