"""Shape modification toward a specified radius-of-curvature distribution (paper §4, Eqs. 17–20).

:func:`fair` moves the control points of a planar B-spline so that its curvature at m stations
equally spaced in arc length follows a :class:`~fairspline.targets.Target`.

Method
------
The paper minimizes S = sum_i (rho_i - rho_hat_i)**2 (Eqs. 17–18) by repeated linearization
(Taylor, Eq. 19) and the normal equations dS / d(Delta q) = 0 (Eq. 20), computing in curvature
because the radius is infinite on straight parts and at inflections.  Here:

* Residuals are relative curvature errors
  ``r_i = (kappa_i - kappa_hat_i) / max(|kappa_hat_i|, 1 / radius_limit) / sqrt(m)``; for small
  errors |r_i| sqrt(m) is the relative radius error |rho_i - rho_hat_i| / |rho_hat_i|, and the
  cost ``sum r_i**2`` is the mean squared relative error.
* The stations are re-sampled at equal normalized arc length on every evaluation (the
  paper rescales the perimeter to 1), so the cost is always the true one, and the Jacobian
  (Eq. 19) is the exact, analytic derivative of these re-sampled residuals.  At fixed
  parameters, kappa = (x'y'' - y'x'') / |R'|**3 with R' = sum B'_j q_j, R'' = sum B''_j q_j
  gives d kappa / d q_j = (B'_j (y'', -x'') + B''_j (-y', x')) / |R'|**3
  - 3 kappa B'_j R' / |R'|**2: each station touches degree + 1 control points.  Moving the
  control points also slides the stations along the curve (s(t_i) = s_bar_i L); that adds
  kappa'(t_i) dt_i / dq, which couples every station to the running arc length.  Kept as
  running-sum unknowns with local constraints, the damped step is still a banded system
  (bandwidth about 4 (degree + 1), plus a border of two), so one iteration costs O(N + m)
  (LAPACK ``gbtrf`` / ``gbtrs``; no dense N x N matrix).  Holding the stations fixed in the
  linearization, as the paper's Eq. (19) reads, makes the iteration settle 30–100 % above the
  true minimum (measured against ``scipy.optimize.least_squares``).
* Plain Gauss–Newton diverges (SPEC §10), so steps are damped (Levenberg–Marquardt with a
  uniform diagonal, since all unknowns are positions in curve units) and a step is accepted
  only if it lowers the cost: the cost never rises and the result is never worse than the
  input.  After a rejected trial, a geodesic-acceleration correction (Transtrum & Sethna) is
  added to the steps; it follows the curved valleys this problem has near an exact match.
* Stop: ``"converged"`` when an accepted step lowers the cost by less than ``ftol`` of it, the
  gradient vanishes, or the target is matched (rms relative error below 1e-4 with the cost
  no longer falling quickly); ``"stalled"`` when no damped step lowers the cost;
  ``"max_iterations"``; ``"cancelled"`` by the callback.

End conditions and the deviation bound enter as affine constraints on the control points that
the original curve satisfies: the control points are ``Q = Q_0 + P z`` with a banded P whose
end blocks span the null space of the end constraints (exact elimination), and the banded step
carries the same constraints as rows of its KKT system.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np
import scipy.linalg
import scipy.linalg.lapack
import scipy.sparse

from . import _validate
from ._numeric import basis_function_derivatives, find_spans, gauss_legendre, span_bounds
from .bspline import BSpline
from .errors import InvalidInputError
from .geometry import _check_curve, cap_radius, default_radius_limit
from .targets import Target

__all__ = [
    "fair",
    "FairingResult",
    "IterationInfo",
    "ENDS",
    "DEFAULT_MAX_ITERATIONS",
    "DEFAULT_FTOL",
    "DEFAULT_GTOL",
    "default_samples",
]

ENDS = ("fixed-control-points", "G0", "G1", "G2")
#: Outer iterations (each solves one damped linear system; rejected trials do not count).
DEFAULT_MAX_ITERATIONS = 100
#: Converged when an accepted step lowers the cost by less than this fraction of it.
DEFAULT_FTOL = 1e-6
#: Converged when the gradient is this small relative to |J| |r| (a stationary point).
DEFAULT_GTOL = 1e-10
#: Arc-length rule used to place stations during the iteration (see _StationPlacer): pieces
#: per knot span, Gauss nodes per piece, Newton steps for t(s).
_SUB_PER_SPAN = 4
_GL_STATIONS = 10
_NEWTON_STATIONS = 4
#: Damping limits and trial budget (Nielsen's update multiplies by 2, 4, 8, ...).
_LAMBDA0 = 1e-3
_LAMBDA_MAX = 1e16
_LAMBDA_MIN = 1e-12
#: lambda is divided by 100 after a step the linear model predicted well (gain ratio > 0.75),
#: halved after a fair one (> 0.25) and doubled otherwise: measured on spirals, clothoids and
#: natural-end fillets, the strong decrease reaches Gauss–Newton steps soonest.
_LAM_GOOD = 0.01
_MAX_TRIALS = 30
#: A cost this small is exact to rounding (rms relative error 1e-7): stop.
_COST_FLOOR = 1e-14
#: Below this cost (rms relative error 1e-4, far below what a designer can see) the iteration
#: also stops once a step lowers the cost by less than _MATCHED_DECREASE of it: near an exact
#: match the problem is ill-conditioned (the geometry barely changes along some control-point
#: moves) and the last digits creep down by about 1 % per step.
_MATCHED_COST = 1e-8
_MATCHED_DECREASE = 0.1


def default_samples(curve: BSpline) -> int:
    """Stations used when ``samples`` is not given: max(101, 8 n_segments + 1)."""
    return max(101, 8 * curve.n_segments + 1)


@dataclass(frozen=True, slots=True)
class IterationInfo:
    """One record of the iteration, as handed to ``callback`` and kept in ``history``.

    Attributes
    ----------
    iteration : int
        0 for the input curve, then 1, 2, ...
    cost : float
        Mean squared relative curvature error over the stations (see :func:`fair`).
    rms_relative_error, max_relative_error : float
        Relative radius error |rho - rho_hat| / |rho_hat| over the stations (radii capped at
        the limit value), root mean square and maximum.
    damping : float
        Levenberg–Marquardt parameter lambda after the iteration.
    status : str
        ``"running"`` while iterating.
    """

    iteration: int
    cost: float
    rms_relative_error: float
    max_relative_error: float
    damping: float
    status: str = "running"

    def to_dict(self) -> dict:
        return {
            "iteration": self.iteration,
            "cost": self.cost,
            "rms_relative_error": self.rms_relative_error,
            "max_relative_error": self.max_relative_error,
            "damping": self.damping,
            "status": self.status,
        }


@dataclass(frozen=True, slots=True, eq=False)
class FairingResult:
    """The outcome of :func:`fair`.

    Attributes
    ----------
    curve : BSpline
        The modified curve (same knots and degree as the input).
    status : str
        ``"converged"`` (cost, step or gradient test met), ``"max_iterations"``, ``"stalled"``
        (no step lowered the cost however strongly damped) or ``"cancelled"`` (the callback
        returned False).
    iterations : int
        Outer iterations performed.
    history : tuple of IterationInfo
        Entry 0 is the input, entry k the state after iteration k.
    initial : IterationInfo
        Metrics of the input curve (``history[0]``).
    cost, rms_relative_error, max_relative_error : float
        Final metrics (see :class:`IterationInfo`).
    s_bar, relative_errors : ndarray, shape (m,)
        The stations and the final relative radius error at each.
    max_deviation : float
        Distance between the modified and the original curve (Hausdorff, measured by
        :func:`fairspline.analysis.deviation`, curve units).  Computed on first access.
    original : BSpline
        The input curve.
    max_control_point_displacement : float
        The largest control-point move; by the convex hull property it bounds
        |R_new(t) - R_original(t)| for every t, hence also ``max_deviation``.
    ends : str
    message : str
    """

    curve: BSpline
    status: str
    iterations: int
    history: tuple
    cost: float
    rms_relative_error: float
    max_relative_error: float
    s_bar: np.ndarray
    relative_errors: np.ndarray
    original: BSpline
    max_control_point_displacement: float
    ends: str
    target: Target
    message: str
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def max_deviation(self) -> float:
        if "deviation" not in self._cache:
            from .analysis import deviation

            moved = self.max_control_point_displacement > 0
            self._cache["deviation"] = deviation(self.curve, self.original, samples=8) if moved else 0.0
        return self._cache["deviation"]

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def initial(self) -> IterationInfo:
        return self.history[0]

    def __repr__(self) -> str:
        return (
            f"<FairingResult status={self.status!r}, iterations={self.iterations}, "
            f"rms_relative_error={self.rms_relative_error:.3g} (initial {self.initial.rms_relative_error:.3g})>"
        )


# ---------------------------------------------------------------------- kernels
def _gauss_antiderivative(g: int) -> np.ndarray:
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


class _StationPlacer:
    """Stations at equal arc length, fast: composite Gauss–Legendre on a fixed subdivision.

    Every knot span is cut into _SUB_PER_SPAN equal pieces; on each, the speed |R'| at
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
        u = np.linspace(0.0, 1.0, _SUB_PER_SPAN + 1)
        lo, hi = knots[spans], knots[spans + 1]
        edges = lo[:, None] + (hi - lo)[:, None] * u[None, :]
        self.a = edges[:, :-1].ravel()
        self.h = (edges[:, 1:] - edges[:, :-1]).ravel()
        self.span = np.repeat(spans, _SUB_PER_SPAN)
        x, _ = gauss_legendre(_GL_STATIONS)
        nodes = (self.a[:, None] + self.h[:, None] * x[None, :]).ravel()
        sp = np.repeat(self.span, x.shape[0])
        self.g = x.shape[0]
        self.b1 = basis_function_derivatives(knots, degree, sp, nodes, 1)[1]
        self.idx = sp[:, None] - degree + np.arange(degree + 1)
        # R' at the nodes is one sparse product with the control points (the knots are fixed)
        indptr = np.arange(0, self.b1.size + 1, degree + 1)
        self.node_matrix = scipy.sparse.csr_matrix((self.b1.ravel(), self.idx.ravel(), indptr), shape=(nodes.shape[0], n_cp))
        self.anti = _gauss_antiderivative(self.g)
        self.anti_t = np.ascontiguousarray(self.anti.T)
        weights = self.anti.sum(axis=0)  # the antiderivative at u = 1: Gauss–Legendre weights
        # B'_j at the nodes per piece as (piece, function, node); times weight and piece length
        self.b1_t = np.ascontiguousarray(self.b1.reshape(-1, self.g, degree + 1).transpose(0, 2, 1))
        self.b1_whole = self.b1_t * (weights[None, None, :] * self.h[:, None, None])
        self.span_functions = (spans[:, None] - degree + np.arange(degree + 1)).ravel()
        self.slopes = np.arange(1.0, self.g + 1)
        self._grids: dict[int, np.ndarray] = {}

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


class _SpanPolynomials:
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
        self.coef = np.zeros((n_cp, p + 1, 3, p + 1))  # [span, power, order - 1, function]
        for nu in range(1, 4):
            vals = d[nu].reshape(spans.shape[0], p + 1, p + 1)  # (span, point, function)
            self.coef[spans, :, nu - 1] = np.einsum("ep,spr->ser", vinv, vals)
        self.coef = self.coef.reshape(n_cp, p + 1, 3 * (p + 1))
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


class _Stations:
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



class _State:
    __slots__ = ("z", "cp", "st", "nodes", "d1", "d2", "d3", "kappa", "r", "cost")


class _Problem:
    """Residuals, Jacobian and the constrained parametrization Q = Q_0 + P z."""

    def __init__(self, curve: BSpline, target: Target, m: int, limit: float, ends: str, resample: bool) -> None:
        self.curve0 = curve
        self.knots = np.asarray(curve.knots)
        self.p = curve.degree
        self.n = curve.n_control_points
        self.q0 = np.array(curve.control_points)
        self.m = m
        self.limit = limit
        self.ends = ends
        self.resample = resample
        self.s_bar = np.linspace(0.0, 1.0, m)
        self.kappa_hat = target._curvature(self.s_bar)
        with np.errstate(divide="ignore"):
            self.rho_hat = cap_radius(self.kappa_hat, limit)
        self.w = 1.0 / (np.maximum(np.abs(self.kappa_hat), 1.0 / limit) * np.sqrt(m))
        self._build_parametrization()
        self._kkt: tuple[np.ndarray, np.ndarray] | None = None
        self._kkt_static: tuple | None = None
        self._layout: tuple | None = None
        self._placer: _StationPlacer | None = None
        self._table: _SpanPolynomials | None = None
        self.fixed_stations: _Stations | None = None
        if not resample:
            self.fixed_stations = self._stations_for(self.q0)

    # -------------------------------------------------------------- constraints
    def _end_rows(self, at_start: bool) -> tuple[np.ndarray, np.ndarray]:
        """(indices of the end block, constraint matrix on its interleaved coordinates)."""
        p, n, knots = self.p, self.n, self.knots
        a, b = self.curve0.domain
        x = np.array([a if at_start else b])
        span = find_spans(knots, p, n, x)
        first = int(span[0]) - p
        local = np.arange(first, first + p + 1)
        if self.ends == "fixed-control-points":
            j = 0 if at_start else n - 1
            rows = np.zeros((2, 2))
            rows[0, 0] = rows[1, 1] = 1.0
            return np.array([j]), rows
        orders = {"G0": 0, "G1": 1, "G2": 2}[self.ends]
        bas = list(basis_function_derivatives(knots, p, span, x, orders)[:, 0])
        used = np.zeros(p + 1, dtype=bool)
        for v in bas:
            used |= np.abs(v) > 1e-14 * np.abs(v).max()
        keep = np.nonzero(used)[0]
        block = local[keep[0] : keep[-1] + 1]
        k = block.shape[0]
        coef = [v[keep[0] : keep[-1] + 1] for v in bas]
        rows = []

        def vec_rows(c: np.ndarray) -> list[np.ndarray]:
            rx = np.zeros(2 * k)
            ry = np.zeros(2 * k)
            rx[0::2] = c
            ry[1::2] = c
            return [rx, ry]

        rows += vec_rows(coef[0])  # the end point R(a) (G0)
        if orders >= 1:
            d1 = coef[1] @ self.q0[block]
            nrm = np.array([-d1[1], d1[0]]) / np.hypot(*d1)
            if orders == 1:  # tangent direction: normal . R'(a) = 0 (it is 0 now)
                r = np.zeros(2 * k)
                r[0::2] = coef[1] * nrm[0]
                r[1::2] = coef[1] * nrm[1]
                rows.append(r)
            else:  # G2: R'(a) and the normal part of R''(a), hence kappa(a), kept
                rows += vec_rows(coef[1])
                r = np.zeros(2 * k)
                r[0::2] = coef[2] * nrm[0]
                r[1::2] = coef[2] * nrm[1]
                rows.append(r)
        return block, np.array(rows)

    def _build_parametrization(self) -> None:
        n = self.n
        bs, rs = self._end_rows(True)
        be, re = self._end_rows(False)
        self.end_rows = ((bs, rs), (be, re))
        self.tangent_checks = []
        if self.ends in ("G1", "G2"):
            a, b = self.curve0.domain
            d = self.curve0._evaluate(np.array([a, b]), 1)
            self.tangent_checks = [(a, d[0]), (b, d[1])]
        if bs[-1] < be[0]:
            blocks = [(bs, scipy.linalg.null_space(rs)), (be, scipy.linalg.null_space(re))]
        else:  # the end blocks overlap (very few control points): one block with every row
            idx = np.arange(min(bs[0], be[0]), max(bs[-1], be[-1]) + 1)
            k = idx.shape[0]
            full = np.zeros((rs.shape[0] + re.shape[0], 2 * k))
            o = 2 * (bs[0] - idx[0])
            full[: rs.shape[0], o : o + rs.shape[1]] = rs
            o = 2 * (be[0] - idx[0])
            full[rs.shape[0] :, o : o + re.shape[1]] = re
            blocks = [(idx, scipy.linalg.null_space(full))]
        in_block = np.zeros(n, dtype=bool)
        for idx, _ in blocks:
            in_block[idx] = True
        interior = np.nonzero(~in_block)[0]
        rows_l, cols_l, vals_l = [], [], []
        col = 0
        # z layout: first block's null-space coordinates, interior points (x, y), last block.
        self.point_slices: list[tuple[np.ndarray, slice]] = []  # (points, z slice) of the blocks
        first_block = blocks[0]
        ordered = [("block", first_block)] + [("interior", interior)] + ([("block", blocks[1])] if len(blocks) > 1 else [])
        for kind, item in ordered:
            if kind == "interior":
                ni = item.shape[0]
                rows_l.append(np.ravel(np.c_[2 * item, 2 * item + 1]))
                cols_l.append(col + np.arange(2 * ni))
                vals_l.append(np.ones(2 * ni))
                self.interior_slice = slice(col, col + 2 * ni)
                col += 2 * ni
            else:
                idx, z = item
                kz = z.shape[1]
                coords = np.ravel(np.c_[2 * idx, 2 * idx + 1])
                rr, cc = np.nonzero(np.abs(z) > 0)
                rows_l.append(coords[rr])
                cols_l.append(col + cc)
                vals_l.append(z[rr, cc])
                self.point_slices.append((idx, slice(col, col + kz)))
                col += kz
        self.nz = col
        self.P = scipy.sparse.csr_matrix(
            (np.concatenate(vals_l), (np.concatenate(rows_l), np.concatenate(cols_l))), shape=(2 * n, col)
        )
        self.PT = self.P.T.tocsr()

    def kkt_order(self) -> tuple[np.ndarray, np.ndarray]:
        """Order of the unknowns (z, u, U, multipliers) that makes the step's KKT matrix banded.

        z unknowns sit at the (mean) index of the control points they move, u_k and its
        constraint's multiplier just after control point k; U and the multiplier of
        U = u_{N-1} form the border.
        """
        if self._kkt is None:
            nz, n = self.nz, self.n
            coo = self.P.tocoo()
            key_z = np.zeros(nz)
            cnt = np.zeros(nz)
            np.add.at(key_z, coo.col, coo.row // 2)
            np.add.at(cnt, coo.col, 1)
            key_z = key_z / np.maximum(cnt, 1)
            keys = np.concatenate([key_z, np.arange(n) + 0.5, [np.inf], np.arange(n) + 0.75, [np.inf]])
            total = keys.shape[0]
            border = np.array([nz + n, total - 1])
            rest = np.setdiff1d(np.arange(total), border)
            perm = rest[np.argsort(keys[rest], kind="stable")]
            self._kkt = (perm, border)
        return self._kkt

    def kkt_static(self) -> tuple:
        """Band widths and the constraint entries of the step's KKT matrix (fixed per problem).

        Returns (lo, up, rows, cols, values, slots, coord_pos): the constraint entries in both
        triangles, with ``values[slots]`` to be filled by -c (the arc-length derivatives, which
        change every iteration), and the band positions of the x, y unknowns.
        """
        if self._kkt_static is None:
            p, n = self.p, self.n
            (bs, rs), (be, re) = self.end_rows
            ns, ne = rs.shape[0], re.shape[0]
            off = ns
            bw = max(4 * p + 3, ns + 4 * (bs[-1] + 1), ne + 4 * (n - be[0]), 5)
            k = np.arange(n)
            # running sums: u_k - u_{k-1} - c_k . dq_k = 0, multiplier at off + 4k + 3
            cr = [np.repeat(off + 4 * k + 3, 3), off + 4 * k[1:] + 3]
            cc = [np.ravel(np.c_[off + 4 * k + 2, off + 4 * k, off + 4 * k + 1]), off + 4 * k[1:] - 2]
            cv = [np.ravel(np.c_[np.ones(n), np.zeros(n), np.zeros(n)]), -np.ones(n - 1)]
            slots = np.ravel(np.c_[3 * k + 1, 3 * k + 2])
            for rows, block, mpos in ((rs, bs, np.arange(ns)), (re, be, off + 4 * n + np.arange(ne))):
                coords = np.ravel(np.c_[off + 4 * block, off + 4 * block + 1])
                rr, ci = np.nonzero(rows)
                cr.append(mpos[rr])
                cc.append(coords[ci])
                cv.append(rows[rr, ci])
            cr, cc, cv = np.concatenate(cr), np.concatenate(cc), np.concatenate(cv)
            half = cv.shape[0]
            rows_both = np.concatenate([cr, cc])
            cols_both = np.concatenate([cc, cr])
            vals_both = np.concatenate([cv, cv])
            slots_both = np.concatenate([slots, slots + half])
            coord_pos = np.ravel(np.c_[off + 4 * k, off + 4 * k + 1])
            self._kkt_static = (bw, bw, rows_both, cols_both, vals_both, slots_both, coord_pos)
        return self._kkt_static

    def station_layout(self, span: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Band positions of the station rows of the step's KKT matrix for stations on ``span``.

        Returns (pos, has_u, flat): the w = 2 (degree + 1) + 1 unknowns each station row touches
        (x, y of its control points, then its running sum u_{k(i)}), whether it has one, and the
        flat LAPACK band-storage index of every product pair followed by the constraint entries.
        They depend only on the spans, which change rarely between iterations: the last layout
        is kept.
        """
        cached = self._layout
        if cached is not None and np.array_equal(cached[0], span):
            return cached[1:]
        p, n = self.p, self.n
        lo, up, cr, cc, _, _, _ = self.kkt_static()
        off = self.end_rows[0][1].shape[0]
        nb = off + 4 * n + self.end_rows[1][1].shape[0]
        idx = span[:, None] - p + np.arange(p + 1)
        kk = span - p - 1
        w = 2 * (p + 1) + 1
        pos = np.empty((span.shape[0], w), dtype=np.int64)
        pos[:, 0 : 2 * (p + 1) : 2] = off + 4 * idx
        pos[:, 1 : 2 * (p + 1) : 2] = off + 4 * idx + 1
        has_u = kk >= 0
        pos[:, -1] = np.where(has_u, off + 4 * np.maximum(kk, 0) + 2, pos[:, 0])
        rows_all = np.concatenate([np.repeat(pos, w, axis=1).ravel(), cr])
        cols_all = np.concatenate([np.tile(pos, (1, w)).ravel(), cc])
        flat = (up + rows_all - cols_all) * nb + cols_all
        self._layout = (span.copy(), pos, has_u, flat)
        return pos, has_u, flat

    def control_points(self, z: np.ndarray) -> np.ndarray:
        return self.q0 + (self.P @ z).reshape(self.n, 2)

    def retract(self, z: np.ndarray, tol: float) -> np.ndarray:
        """Bring every control point within ``tol`` of its original position.

        Interior points: projected onto the disc of radius tol.  End blocks (constrained): the
        block's null-space coordinates scaled down together, which keeps the end constraints.
        """
        z = z.copy()
        si = self.interior_slice
        d = z[si].reshape(-1, 2)
        norm = np.hypot(d[:, 0], d[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(norm > tol, tol / np.where(norm > 0, norm, 1.0), 1.0)
        z[si] = (d * scale[:, None]).ravel()
        for idx, sl in self.point_slices:
            if sl.stop == sl.start:
                continue
            disp = (self.P[np.ravel(np.c_[2 * idx, 2 * idx + 1])] @ z).reshape(-1, 2)
            worst = float(np.hypot(disp[:, 0], disp[:, 1]).max())
            if worst > tol:
                z[sl] *= tol / worst * (1 - 1e-12)
        return z

    # -------------------------------------------------------------- evaluation
    def _stations_for(self, cp: np.ndarray, nodes: np.ndarray | None = None) -> _Stations:
        """Stations of the curve with control points ``cp`` (``nodes``: R' at the placer's nodes)."""
        if self._placer is None:
            self._placer = _StationPlacer(self.knots, self.p, self.n)
        if self._table is None:
            self._table = _SpanPolynomials(self.knots, self.p, self.n)
        t, piece, u = self._placer.stations(cp, self.m, nodes)
        return _Stations(self.knots, self.p, self.n, t, piece, u, self._table)

    def evaluate(self, z: np.ndarray) -> _State:
        s = _State()
        s.z = z
        s.cp = self.control_points(z)
        s.cost = np.inf
        if not np.all(np.isfinite(s.cp)):
            return s
        for t_end, d_end in self.tangent_checks:  # G1/G2: the tangent may not flip
            d = BSpline._unchecked(self.knots, s.cp, self.p)._evaluate(np.array([t_end]), 1)[0]
            if float(d @ d_end) <= 0:
                return s
        s.nodes = None
        if self.fixed_stations is not None:
            st = self.fixed_stations
        else:
            try:
                s.nodes = self._placer.node_derivatives(s.cp) if self._placer is not None else None
                st = self._stations_for(s.cp, s.nodes)
            except (FloatingPointError, ValueError):  # pragma: no cover - degenerate trial
                return s
        s.st = st
        d = np.matmul(st.b, s.cp[st.idx])  # (m, 3, 2): derivatives of orders 1, 2, 3 at the stations
        d1, d2 = d[:, 0], d[:, 1]
        sp2 = d1[:, 0] ** 2 + d1[:, 1] ** 2
        if not np.all(sp2 > 1e-20 * sp2.max()):  # a cusp at a station (speed < 1e-10 max): no curvature
            return s
        kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / (sp2 * np.sqrt(sp2))
        s.d1, s.d2, s.d3, s.kappa = d1, d2, d[:, 2], kappa
        r = self.w * (kappa - self.kappa_hat)
        s.r = r
        cost = float(r @ r)
        s.cost = cost if np.isfinite(cost) else np.inf
        return s

    def local_jacobian(self, s: _State) -> np.ndarray:
        """d r_i / d q_j for the degree + 1 control points of each station, (m, p + 1, 2)."""
        st, d1, d2, kappa = s.st, s.d1, s.d2, s.kappa
        sp2 = d1[:, 0] ** 2 + d1[:, 1] ** 2
        sp3 = sp2 * np.sqrt(sp2)
        b1, b2 = st.b1, st.b2
        a = (self.w / sp3)[:, None]
        c = (3.0 * self.w * kappa / sp2)[:, None]
        out = np.empty(b1.shape + (2,))
        out[:, :, 0] = a * (b1 * d2[:, 1:2] - b2 * d1[:, 1:2]) - c * b1 * d1[:, 0:1]
        out[:, :, 1] = a * (b2 * d1[:, 0:1] - b1 * d2[:, 0:1]) - c * b1 * d1[:, 1:2]
        return out

    def jacobian_q(self, s: _State) -> scipy.sparse.csr_matrix:
        """d r / d Q (m x 2N, interleaved x, y), analytic (Eq. 19's partial derivatives)."""
        return self._station_rows(s.st, self.local_jacobian(s))

    def _station_rows(self, st: _Stations, vals: np.ndarray) -> scipy.sparse.csr_matrix:
        """The m x 2N matrix whose row i holds ``vals[i]`` (p + 1, 2) at station i's control points."""
        m, k = st.idx.shape
        cols = np.empty((m, k, 2), dtype=np.int64)
        cols[:, :, 0] = 2 * st.idx
        cols[:, :, 1] = 2 * st.idx + 1
        indptr = np.arange(0, m * 2 * k + 1, 2 * k)
        return scipy.sparse.csr_matrix((vals.ravel(), cols.ravel(), indptr), shape=(m, 2 * self.n))

    def jacobian(self, s: _State) -> scipy.sparse.csr_matrix:
        """d r / d z = (d r / d Q) P at fixed stations: banded (P is the identity but for the end blocks)."""
        return (self.jacobian_q(s) @ self.P).tocsr()

    # -------------------------------------------------------------- re-sampled Jacobian
    def resampled_parts(self, s: _State) -> dict:
        """The pieces of the exact Jacobian of the re-sampled residuals.

        With the stations at equal arc length, t_i depends on Q through s(t_i) = s_bar_i L:
        dt_i = (s_bar_i dL - ds_i) / |R'(t_i)|, ds_i = sum_j G_j(t_i) . dq_j with
        G_j(t) = int_a^t T B'_j, and dL = sum_j c_j . dq_j, c_j = G_j(b).  So
        dr_i = (w_i dkappa/dQ - beta_i G(t_i)) dQ + beta_i (s_bar_i U - u_{k(i)}), with
        beta_i = w_i kappa'(t_i) / |R'(t_i)|, u_k = sum_{j <= k} c_j . dq_j the running sum
        (k(i) = span_i - degree - 1: the functions that end before t_i) and U = u_{N-1} = dL.
        The running sum is what makes the true Jacobian dense; kept as extra unknowns u with
        the local constraints u_k - u_{k-1} = c_k . dq_k, the step stays banded (plus U).
        """
        p, n, knots = self.p, self.n, self.knots
        st, cp = s.st, s.cp
        pl = self._placer
        # T B'_j at the placer's Gauss nodes, integrated piecewise by the same interpolatory
        # rule that placed the stations: antiderivative coefficients per piece.
        d1n = s.nodes if s.nodes is not None else pl.node_derivatives(cp)
        speed = np.hypot(d1n[:, 0], d1n[:, 1])[:, None]
        tang = np.zeros_like(d1n)
        np.divide(d1n, speed, out=tang, where=speed > 0)
        npieces = pl.h.shape[0]
        tang = tang.reshape(npieces, pl.g, 2)
        # integral over each piece: the antiderivative at u = 1 (the Gauss–Legendre weights)
        whole = np.matmul(pl.b1_whole, tang)  # (pieces, p + 1, 2)
        per_span = whole.reshape(-1, _SUB_PER_SPAN, p + 1, 2)
        full = np.zeros((n, p + 1, 2))  # row: span index
        full[pl.spans] = per_span.sum(axis=1)
        before = (np.cumsum(per_span, axis=1) - per_span).reshape(npieces, p + 1, 2)  # earlier pieces of the span
        c = np.empty((n, 2))
        fs = full[pl.spans]
        for j in range(2):
            c[:, j] = np.bincount(pl.span_functions, weights=fs[:, :, j].ravel(), minlength=n)
        # whole earlier spans: function span - p + r over span - d is full[span - d, r + d]
        prior = np.zeros((n, p + 1, 2))
        for d in range(1, p + 1):
            prior[d:, : p + 1 - d] += full[: n - d, d:]
        # G_j(t_i) = int_a^t_i T B'_j for the functions local to each station
        sig = st.span
        k, u = st.piece, st.u
        move = pl.span[k] != sig  # a station on a knot: use the first piece of find_spans' span
        if np.any(move):
            k = k.copy()
            u = u.copy()
            k[move] = np.searchsorted(pl.span, sig[move], side="left")
            u[move] = 0.0
        powers = np.empty((u.shape[0], pl.g + 1))
        powers[:, 0] = 1.0
        powers[:, 1:] = u[:, None]
        np.multiply.accumulate(powers, axis=1, out=powers)
        # the antiderivative of the interpolant up to u: node weights (powers of u) @ anti
        q = (powers @ pl.anti) * pl.h[k][:, None]
        gij = np.matmul(pl.b1_t[k] * q[:, None, :], tang[k]) + before[k] + prior[sig]
        # d kappa / dt = cross(R', R''') / |R'|^3 - 3 kappa (R' . R'') / |R'|^2
        d1, d2, kappa = s.d1, s.d2, s.kappa
        d3 = s.d3
        sp2 = d1[:, 0] ** 2 + d1[:, 1] ** 2
        sp = np.sqrt(sp2)
        kt = (d1[:, 0] * d3[:, 1] - d1[:, 1] * d3[:, 0]) / (sp2 * sp) - 3.0 * kappa * (d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1]) / sp2
        beta = self.w * kt / sp
        return {"c": c, "g": gij, "beta": beta, "k": sig - p - 1}

    def resampled_system(self, s: _State) -> dict:
        """Sparse blocks of the linearized re-sampled problem in the unknowns (z, u, U)."""
        parts = self.resampled_parts(s)
        n, m = self.n, self.m
        st = s.st
        aq = self._station_rows(st, self.local_jacobian(s) - parts["beta"][:, None, None] * parts["g"])
        az = (aq @ self.P).tocsr()
        c = parts["c"]
        cq = scipy.sparse.csr_matrix((c.ravel(), np.arange(2 * n), np.arange(0, 2 * n + 1, 2)), shape=(n, 2 * n))
        cz = (cq @ self.P).tocsr()
        kk = parts["k"]
        ok = kk >= 0
        mu = scipy.sparse.csr_matrix((-parts["beta"][ok], (np.nonzero(ok)[0], kk[ok])), shape=(m, n))
        mU = scipy.sparse.csr_matrix((parts["beta"] * self.s_bar).reshape(-1, 1))
        return {"az": az, "cz": cz, "mu": mu, "mU": mU}

    def dense_resampled_jacobian(self, s: _State) -> np.ndarray:
        """The exact Jacobian of the re-sampled residuals as a dense m x nz matrix (tests only)."""
        sysm = self.resampled_system(s)
        cz = sysm["cz"].toarray()
        lower = np.tril(np.ones((self.n, self.n)))
        ones = np.ones((1, self.n))
        return sysm["az"].toarray() + sysm["mu"].toarray() @ lower @ cz + sysm["mU"].toarray() @ ones @ cz

    def errors(self, s: _State) -> np.ndarray:
        """Relative radius errors |rho - rho_hat| / |rho_hat| (both capped at the limit)."""
        rho = cap_radius(s.kappa, self.limit)
        return np.abs(rho - self.rho_hat) / np.abs(self.rho_hat)


def _banded_upper(a: scipy.sparse.spmatrix) -> np.ndarray:
    """Upper banded storage of a symmetric sparse matrix, as solveh_banded takes it."""
    coo = a.tocoo()
    up = coo.col >= coo.row
    r, c, v = coo.row[up], coo.col[up], coo.data[up]
    u = int((c - r).max()) if c.size else 0
    ab = np.zeros((u + 1, a.shape[0]))
    np.add.at(ab, (u + r - c, c), v)
    return ab


class _FixedLinearization:
    """Damped normal equations at fixed stations: (J^T J + lambda d I) dz = -J^T r, banded SPD."""

    def __init__(self, prob: "_Problem", s: _State) -> None:
        self.jac = prob.jacobian(s)
        self.r = s.r
        self.gradient = self.jac.T @ s.r
        jtj = (self.jac.T @ self.jac).tocsr()
        self.scale = max(float(jtj.diagonal().mean()), np.finfo(float).tiny)
        self.ab = _banded_upper(jtj)

    def solve(self, lam: float, res: np.ndarray | None = None) -> np.ndarray:
        """The damped step -(J^T J + lambda d I)^-1 J^T res (res defaults to the residuals)."""
        ab = self.ab.copy()
        ab[-1] += lam * self.scale
        rhs = -self.gradient if res is None else -(self.jac.T @ res)
        return scipy.linalg.solveh_banded(ab, rhs, check_finite=False)

    def model_change(self, dz: np.ndarray) -> np.ndarray:
        return self.jac @ dz


def _solve2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve the 2 x 2 system a x = b (Cramer's rule; raises LinAlgError if a is singular)."""
    det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    if not det != 0.0:
        raise np.linalg.LinAlgError("singular Schur complement")
    return np.array([a[1, 1] * b[0] - a[0, 1] * b[1], a[0, 0] * b[1] - a[1, 0] * b[0]]) / det


class _ResampledLinearization:
    """The damped step of the re-sampled problem, banded through the running-sum unknowns.

    Unknowns: the control-point displacements dq (x, y each), the running sums u_k with the
    constraints u_k - u_{k-1} = c_k . dq_k, U = u_{N-1} (see :meth:`_Problem.resampled_parts`)
    and the end constraints E dq = 0 (fixed control points or G0/G1/G2 rows, which the current
    curve satisfies).  The step minimizes |r + M y|^2 + lambda d |dq|^2 under them.  Ordered
    per control point as (x_j, y_j, u_j, multiplier_j), the KKT matrix is banded (bandwidth
    about 4 (degree + 1)) except for U and its multiplier, which border it and are eliminated
    by a 2 x 2 Schur complement.  The matrix is assembled straight into LAPACK band storage
    with one ``bincount`` and solved by ``solve_banded``: O((N + m) w^2), w the bandwidth.
    """

    def __init__(self, prob: "_Problem", s: _State) -> None:
        parts = prob.resampled_parts(s)
        p, n, m = prob.p, prob.n, prob.m
        st = s.st
        vals = prob.local_jacobian(s) - parts["beta"][:, None, None] * parts["g"]  # (m, p + 1, 2)
        beta, kk, c = parts["beta"], parts["k"], parts["c"]
        bs, rs = prob.end_rows[0]
        be, re = prob.end_rows[1]
        ns, ne = rs.shape[0], re.shape[0]
        off = ns
        nb = off + 4 * n + ne
        self.prob, self.off, self.n, self.nb = prob, off, n, nb
        self.vals, self.idx, self.beta, self.kk, self.c, self.r = vals, st.idx, beta, kk, c, s.r
        # station rows: local coordinates and the running sum u_{k(i)} (U goes to the border)
        w = 2 * (p + 1) + 1
        lo, up, cr, cc, cv0, cslot, coord_pos = prob.kkt_static()
        pos, has_u, flat = prob.station_layout(st.span)
        v = np.empty((m, w))
        v[:, :-1] = vals.reshape(m, -1)
        v[:, -1] = np.where(has_u, -beta, 0.0)
        # station rows: all pairs (a, b) of each row's w entries, plus the constraint entries
        # (mirrored: the KKT matrix is symmetric), summed into LAPACK band storage at once
        vals_all = np.empty(flat.shape[0])
        np.multiply(v[:, :, None], v[:, None, :], out=vals_all[: m * w * w].reshape(m, w, w))
        cv = vals_all[m * w * w :]
        cv[:] = cv0
        half = cslot.shape[0] // 2
        cv[cslot[:half]] = -c.ravel()
        cv[cslot[half:]] = cv[cslot[:half]]
        ab = np.bincount(flat, weights=vals_all, minlength=(lo + up + 1) * nb).reshape(lo + up + 1, nb)
        self.coord_pos = coord_pos
        self.scale = max(float(ab[up, coord_pos].mean()), np.finfo(float).tiny)
        # border: U (dense column from the s_bar_i beta_i dL terms) and the multiplier of U = u_{N-1}
        bU = beta * prob.s_bar
        k12 = np.zeros((nb, 2))
        k12[:, 0] = np.bincount(pos.ravel(), weights=(bU[:, None] * v).ravel(), minlength=nb)
        k12[off + 4 * (n - 1) + 2, 1] = -1.0
        self.k12 = k12
        self.k22 = np.array([[float(bU @ bU), 1.0], [1.0, 0.0]])
        self.pos, self.v, self.bU = pos, v, bU
        self.ab, self.shape = ab, (lo, up)
        self._factor: tuple | None = None
        # gradient in the free unknowns z (through P), for the stationarity test
        g_q = np.zeros((n, 2))
        rv = s.r[:, None, None] * vals
        for j in range(2):
            g_q[:, j] = np.bincount(st.idx.ravel(), weights=rv[:, :, j].ravel(), minlength=n)
        g_u = np.bincount(kk[has_u], weights=-(beta * s.r)[has_u], minlength=n)
        back = np.cumsum(g_u[::-1])[::-1] + float(bU @ s.r)
        g_q += c * back[:, None]
        self.gradient = prob.PT @ g_q.ravel()

    def _factorize(self, lam: float) -> tuple:
        """LU of the band part for this lambda (LAPACK gbtrf), kept for further right-hand sides."""
        if self._factor is not None and self._factor[0] == lam:
            return self._factor
        lo, up = self.shape
        ab = np.zeros((2 * lo + up + 1, self.nb))
        ab[lo:] = self.ab
        ab[lo + up, self.coord_pos] += lam * self.scale
        lu, piv, info = scipy.linalg.lapack.dgbtrf(ab, lo, up)
        if info != 0:
            raise np.linalg.LinAlgError("singular KKT matrix")
        y, info = scipy.linalg.lapack.dgbtrs(lu, lo, up, self.k12, piv)
        schur = self.k22 - self.k12.T @ y
        self._factor = (lam, lu, piv, y, schur)
        return self._factor

    def solve(self, lam: float, res: np.ndarray | None = None) -> np.ndarray:
        """The damped step for the residual vector ``res`` (default: the current residuals)."""
        res = self.r if res is None else res
        _, lu, piv, y, schur = self._factorize(lam)
        lo, up = self.shape
        rhs = -np.bincount(self.pos.ravel(), weights=(res[:, None] * self.v).ravel(), minlength=self.nb)
        rhs_border = np.array([-float(self.bU @ res), 0.0])
        x1, info = scipy.linalg.lapack.dgbtrs(lu, lo, up, rhs, piv)
        x2 = _solve2(schur, rhs_border - self.k12.T @ x1)
        dq = (x1 - y @ x2)[self.coord_pos]
        if not np.all(np.isfinite(dq)):
            raise np.linalg.LinAlgError("non-finite step")
        return self.prob.PT @ dq  # dq lies in the range of P, whose columns are orthonormal

    def model_change(self, dz: np.ndarray) -> np.ndarray:
        dq = (self.prob.P @ dz).reshape(self.n, 2)
        u = np.cumsum(np.einsum("ij,ij->i", self.c, dq))
        out = np.einsum("ijk,ijk->i", self.vals, dq[self.idx])
        out -= np.where(self.kk >= 0, self.beta * u[np.maximum(self.kk, 0)], 0.0)
        return out + self.beta * self.prob.s_bar * u[-1]


#: Geodesic acceleration (Transtrum & Sethna 2012): finite-difference step for the directional
#: second derivative, and the largest accepted ratio 2 |a| / |v|.
_ACCEL_H = 0.1
_ACCEL_ALPHA = 0.75


def _accelerate(prob: "_Problem", lin: Any, state: _State, v: np.ndarray, lam: float) -> np.ndarray:
    """Add the second-order correction a / 2 to the step v along the curved valley.

    r''(v) ~ (2 / h) ((r(z + h v) - r(z)) / h - J v); a solves the same damped system with
    r''(v) in place of r.  The correction is used only when 2 |a| <= alpha |v|.
    """
    probe = prob.evaluate(state.z + _ACCEL_H * v)
    if not np.isfinite(probe.cost):
        return v
    rpp = (2.0 / _ACCEL_H) * ((probe.r - state.r) / _ACCEL_H - lin.model_change(v))
    try:
        a = lin.solve(lam, rpp)
    except (np.linalg.LinAlgError, ValueError):
        return v
    if 2.0 * np.linalg.norm(a) <= _ACCEL_ALPHA * np.linalg.norm(v):
        return v + 0.5 * a
    return v


def _check_no_cusp(curve: BSpline) -> None:
    """Refuse a curve whose speed |R'| (nearly) vanishes: its curvature is undefined there.

    Checked on a grid of 32 points per knot span (knots included, where degenerate control
    polygons put their cusps); every evaluation also checks the speed at the stations.
    """
    bp = curve.breakpoints
    u = np.linspace(0.0, 1.0, 33)
    t = (bp[:-1, None] + np.diff(bp)[:, None] * u[None, :]).ravel()
    d1 = curve._evaluate(t, 1)
    speed = np.hypot(d1[:, 0], d1[:, 1])
    if not speed.min() > 1e-10 * speed.max():
        raise InvalidInputError(
            f"curve must have non-zero speed |R'(t)| everywhere (curvature is undefined at a cusp); "
            f"got a cusp near t = {t[int(np.argmin(speed))]:.6g}"
        )


# ---------------------------------------------------------------------- driver
def fair(
    curve: BSpline,
    target: Target,
    *,
    samples: int | None = None,
    ends: str = "fixed-control-points",
    tolerance: float | None = None,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
    radius_limit: float | None = None,
    callback: Callable[[IterationInfo], Any] | None = None,
    resample: bool = True,
    ftol: float = DEFAULT_FTOL,
    gtol: float = DEFAULT_GTOL,
) -> FairingResult:
    """Modify a curve so its radius of curvature follows ``target`` (paper §4, Eqs. 17–20).

    Parameters
    ----------
    curve : BSpline
        Planar, non-rational, degree >= 3, any knot vector (the paper's uniform quintic, or a
        clamped non-uniform curve from CAD).  Knots and degree are kept.
    target : Target
        The specified distribution over normalized arc length (:mod:`fairspline.targets`).
    samples : int, optional
        Number m of stations equally spaced in arc length, ends included; default
        :func:`default_samples` (max(101, 8 n_segments + 1)).
    ends : {"fixed-control-points", "G0", "G1", "G2"}
        ``"fixed-control-points"`` (the paper): q_0 and q_{N-1} stay, q_1 ... q_{N-2} move.
        ``"G0"``: the end points R(a), R(b) stay.  ``"G1"``: end points and tangent
        directions stay (the tangent may not flip).  ``"G2"``: end points, end derivatives
        R' and the normal part of R'' stay, hence also the end curvature.  All are linear
        constraints eliminated exactly, so they hold to rounding.
    tolerance : float, optional
        Bound (curve units) on how far the curve may move: every control point stays within
        ``tolerance`` of where it was, so by the convex hull property
        |R_new(t) - R(t)| <= tolerance for every t, and so does the distance between the two
        curves.  Enforced on every trial step (projection for free points, scaling for
        constrained end blocks).
    max_iterations : int, default DEFAULT_MAX_ITERATIONS
        Outer iterations (>= 0).
    radius_limit : float, optional
        The paper's limit value (curve units): |radius| is capped there for reporting, and a
        target curvature below 1 / radius_limit is measured against 1 / radius_limit.  Default
        :func:`fairspline.default_radius_limit`.
    callback : callable, optional
        Called as ``callback(info)`` with an :class:`IterationInfo` after every iteration; if it
        returns ``False`` the run stops with status ``"cancelled"``.
    resample : bool, default True
        Re-sample the stations at equal arc length after every step (the paper).  False keeps
        the input curve's station parameters throughout (a fixed least-squares problem).
    ftol, gtol : float
        Convergence tests on the relative cost decrease and the scaled gradient.

    Returns
    -------
    FairingResult

    Raises
    ------
    InvalidInputError
        Not a planar curve of degree >= 3, a cusp at a station, or bad options.

    Notes
    -----
    Cost: ``sum_i r_i**2`` with ``r_i = (kappa_i - kappa_hat_i) / max(|kappa_hat_i|,
    1 / radius_limit) / sqrt(m)``, the mean squared relative curvature error.  Each iteration
    solves the damped normal equations of Eq. (20), (J^T J + lambda d I) Delta z = -J^T r
    (d the mean diagonal of J^T J), with J the exact Jacobian of the re-sampled residuals,
    as a banded KKT system in O(N + m); see the module notes.

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> from fairspline import targets
    >>> a = np.linspace(0.0, 1.2, 10)
    >>> r = 10 * np.exp(0.3 * a)  # points on a logarithmic spiral
    >>> from scipy.interpolate import make_interp_spline
    >>> sp = make_interp_spline(np.arange(10), np.c_[r * np.cos(a), r * np.sin(a)], k=5,
    ...                         bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    >>> curve = fs.BSpline.from_scipy(sp)
    >>> result = fs.fair(curve, targets.polynomial([12.0, 6.0]))
    >>> result.cost <= result.initial.cost
    True
    """
    _check_curve(curve, planar="", min_degree=3, degree_reason=" (curvature must vary continuously)")
    if not curve.size() > 0:
        raise InvalidInputError("curve must have control points that are not all equal; got a single point")
    if not isinstance(target, Target):
        raise InvalidInputError(f"target must be a fairspline.targets.Target; got {type(target).__name__}")
    if isinstance(ends, str) and ends.upper() in ("G0", "G1", "G2"):
        ends = ends.upper()  # the CLI spells them g0, g1, g2
    ends = _validate.as_choice(ends, "ends", ENDS)
    m = default_samples(curve) if samples is None else _validate.as_int(samples, "samples", minimum=2)
    max_iterations = _validate.as_int(max_iterations, "max_iterations", minimum=0)
    limit = default_radius_limit(curve) if radius_limit is None else _validate.as_positive_float(radius_limit, "radius_limit")
    tol = None if tolerance is None else _validate.as_positive_float(tolerance, "tolerance")
    ftol = _validate.as_positive_float(ftol, "ftol", allow_zero=True)
    gtol = _validate.as_positive_float(gtol, "gtol", allow_zero=True)
    if callback is not None and not callable(callback):
        raise InvalidInputError(f"callback must be callable; got {type(callback).__name__}")

    _check_no_cusp(curve)
    prob = _Problem(curve, target, m, limit, ends, bool(resample))
    state = prob.evaluate(np.zeros(prob.nz))
    if not np.isfinite(state.cost):
        raise InvalidInputError(
            "curve must have non-zero speed |R'(t)| at every station (curvature is undefined at a cusp); got a cusp"
        )

    def record(it: int, s: _State, lam: float) -> IterationInfo:
        e = prob.errors(s)
        return IterationInfo(it, s.cost, float(np.sqrt(np.mean(e**2))), float(e.max()), lam)

    lam = _LAMBDA0
    nu = 2.0
    slow = False
    history = [record(0, state, lam)]
    status = "max_iterations"
    message = f"stopped after max_iterations = {max_iterations}"
    it = 0
    if state.cost <= _COST_FLOOR:
        status, message = "converged", "the input already matches the target to rounding"
    else:
        for it in range(1, max_iterations + 1):
            lin = _ResampledLinearization(prob, state) if prob.resample else _FixedLinearization(prob, state)
            g = lin.gradient
            gnorm = float(np.linalg.norm(g)) / np.sqrt(lin.scale)
            if gnorm <= gtol * np.sqrt(state.cost):
                it -= 1
                status, message = "converged", "gradient vanished (stationary point)"
                break
            accepted = False
            for _trial in range(_MAX_TRIALS):
                try:
                    step = lin.solve(lam)
                except (np.linalg.LinAlgError, ValueError):
                    lam *= nu
                    nu *= 2.0
                    continue
                if slow:  # in a curved valley: worth one more evaluation per trial
                    step = _accelerate(prob, lin, state, step, lam)
                z_new = state.z + step
                if tol is not None:
                    z_new = prob.retract(z_new, tol)
                trial = prob.evaluate(z_new)
                if trial.cost < state.cost:
                    jd = lin.model_change(z_new - state.z)
                    predicted = -(2.0 * float(lin.r @ jd) + float(jd @ jd))
                    rho = (state.cost - trial.cost) / predicted if predicted > 0 else 0.0
                    # Trust the model more when it predicted well: towards Gauss-Newton steps,
                    # which is what converges in the flat valleys of this problem.
                    lam *= _LAM_GOOD if rho > 0.75 else (0.5 if rho > 0.25 else 2.0)
                    lam = max(lam, _LAMBDA_MIN)
                    nu = 2.0
                    accepted = True
                    break
                lam *= nu
                nu *= 2.0
                if lam > _LAMBDA_MAX:
                    break
            if not accepted:
                it -= 1
                status, message = "stalled", "no damped step lowered the cost"
                break
            old = state.cost
            # Switch the geodesic acceleration on once a trial was rejected: the sign of a
            # narrow curved valley, where it saves many iterations.
            slow = _trial > 0
            state = trial
            info = record(it, state, lam)
            history.append(info)
            if callback is not None and callback(info) is False:
                status, message = "cancelled", f"cancelled by the callback after iteration {it}"
                break
            if state.cost <= _COST_FLOOR:
                status, message = "converged", "the target is matched to rounding (rms relative error <= 1e-7)"
                break
            if old - state.cost <= ftol * old:
                status, message = "converged", "the cost stopped decreasing (relative decrease <= ftol)"
                break
            if state.cost <= _MATCHED_COST and old - state.cost <= _MATCHED_DECREASE * old:
                status, message = "converged", "the target is matched (rms relative error <= 1e-4) and the cost falls only slowly"
                break
    final = history[-1]
    disp = state.cp - prob.q0
    dmax = float(np.max(np.hypot(disp[:, 0], disp[:, 1])))
    result_curve = BSpline(prob.knots, state.cp, prob.p)
    return FairingResult(
        curve=result_curve,
        status=status,
        iterations=len(history) - 1,
        history=tuple(history),
        cost=final.cost,
        rms_relative_error=final.rms_relative_error,
        max_relative_error=final.max_relative_error,
        s_bar=prob.s_bar.copy(),
        relative_errors=prob.errors(state),
        original=curve,
        max_control_point_displacement=dmax,
        ends=ends,
        target=target,
        message=message,
    )
