"""Degree reduction for CAD: a lower-degree B-spline with the fewest knots found within a tolerance.

:func:`approximate` turns a curve (the quintics fairspline makes) into a B-spline of degree 1 to
``curve.degree - 1`` (cubic by default) whose measured two-sided distance from the curve (the
measure of :func:`fairspline.analysis.deviation`, closest points seeded at the shared parameter:
:func:`_deviation`) is within ``tolerance``, for systems that take degree 3
only.  It keeps the curve's parameter t, so the result is a reparametrization-free approximation
R̃(t) ≈ R(t); its knots are

* *forced*: where the curve is less smooth than C^degree -- at an interior knot of multiplicity m
  the curve is C^(q - m) (q its degree), so the result gets the knot with multiplicity
  ``degree - q + m`` and the same continuity; at the curve's G0/G1 breaks
  (:func:`fairspline.runs.curve_breaks`) at least once.  A corner (multiplicity q: C0) becomes a
  knot of multiplicity ``degree`` through which the result passes exactly, so corners stay
  corners.  A curve that is a lower-degree spline written in degree q (degree elevation) is
  given back exactly, with its own knots;
* *free*: ``n`` more knots placed between the forced ones by de Boor's rule (de Boor, *A
  Practical Guide to Splines*, ch. XII): the error of the best degree-p approximation on a span
  of width h is about h^(p+1) |R^(p+1)| / (p+1)!, so spans equidistribute
  ∫ |R^(p+1)(t)|^(1/(p+1)) dt (the density is floored at a twentieth of its mean so that no
  region goes without knots).

For a given knot vector the control points are the continuous least-squares (L2 in t) fit:
Gauss-Legendre samples on every span of the union of both knot vectors, the ends (or, on a closed
curve, the seam point) and the corners interpolated exactly.  An open result is clamped: the fixed
control points are eliminated and the banded normal equations (bandwidth ``degree``) are solved by
banded Cholesky (:func:`fairspline._banded.solveh`).  A closed curve
(:func:`fairspline.analysis.is_closed`) gives a periodic result, C^(degree - 1) at the seam: its
normal equations are cyclic-banded and are solved, with the seam row, as a sparse KKT system
(SuperLU).  No dense n x n matrix is formed.

The count ``n`` is searched: n = 0, then doubling until the deviation is within the tolerance,
then bisection between the last failure and the first success -- O(log n) fits and deviation
measurements.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.interpolate import BSpline as _ScipyBSpline

from . import _banded
from .analysis import _refined_max, deviation_limit, is_closed
from .bspline import BSpline, curve_limits
from .errors import ConvergenceError, InvalidInputError, SingularSystemError
from .runs import curve_breaks

__all__ = ["approximate"]

#: Density floor of the free-knot placement, as a fraction of the mean density.
DENSITY_FLOOR = 0.05

#: Grid points per span of the curve on which the knot density is tabulated.
_DENSITY_PER_SPAN = 16

#: Rounds of error equidistribution after the first placement (:meth:`_Search._reweighted`).
_REWEIGHTS = 2

#: Doublings without the deviation falling below 0.9 of the best so far before the search gives
#: up (round-off floor reached).
_STALL_DOUBLINGS = 4


@dataclass(frozen=True)
class _Fit:
    """One trial of the search: the free-knot count, the curve, its measured deviation."""

    n_free: int
    curve: BSpline
    deviation: float


def _check_degree(degree: Any, curve: BSpline) -> int:
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)):
        raise InvalidInputError(f"degree must be an integer 1 <= degree < curve.degree = {curve.degree}; got {degree!r}")
    d = int(degree)
    if not 1 <= d < curve.degree:
        raise InvalidInputError(f"degree must be 1 <= degree < curve.degree = {curve.degree}; got {d}")
    return d


def _check_tolerance(tolerance: Any) -> float:
    try:
        tol = float(tolerance)
    except (TypeError, ValueError):
        raise InvalidInputError(f"tolerance must be a positive number (curve units); got {tolerance!r}") from None
    if not (tol > 0.0 and math.isfinite(tol)):
        raise InvalidInputError(f"tolerance must be a positive number (curve units); got {tolerance!r}")
    return tol


def _forced_knots(curve: BSpline, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Interior knot values the result must have, with their multiplicities (module docstring)."""
    a, b = curve.domain
    values, counts = np.unique(np.asarray(curve.knots), return_counts=True)
    inside = (values > a) & (values < b)
    values, counts = values[inside], counts[inside]
    mult = p - curve.degree + counts
    mult = np.where(np.isin(values, curve_breaks(curve)), np.maximum(mult, 1), mult)
    mult = np.minimum(mult, p)
    keep = mult > 0
    return values[keep], mult[keep].astype(int)


def _density(curve: BSpline, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Grid and cumulative integral of de Boor's density |R^(p+1)(t)|^(1/(p+1)), floored."""
    br = curve.breakpoints
    u = np.linspace(0.0, 1.0, _DENSITY_PER_SPAN + 1)[:-1]
    t = np.append((br[:-1, None] + np.diff(br)[:, None] * u[None, :]).ravel(), br[-1])
    # one-sided at the knots: evaluate just inside each span (the derivative jumps there)
    d = np.linalg.norm(curve._evaluate(t, p + 1), axis=1)
    rho = d ** (1.0 / (p + 1))
    mean = float(np.mean(rho)) if np.isfinite(rho).all() else 0.0
    rho = rho + DENSITY_FLOOR * mean + (1.0 if mean == 0.0 else 0.0)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (rho[1:] + rho[:-1]) * np.diff(t))])
    return t, cum


def _free_knots(grid: np.ndarray, cum: np.ndarray, fences: np.ndarray, n: int) -> np.ndarray:
    """``n`` knots between the ``fences`` (ends and forced knots), equidistributing ``cum``.

    Each region between two fences gets s_r >= 1 spans; the n extra spans go, one at a time, to
    the region whose spans are widest in the density (so the widest span is as narrow as it can
    be), and inside a region the knots are equally spaced in the cumulative density.
    """
    if n == 0:
        return np.empty(0)
    mass = np.diff(np.interp(fences, grid, cum))
    spans = np.ones(mass.size, dtype=int)
    heap = [(-float(m), r) for r, m in enumerate(mass)]
    heapq.heapify(heap)
    for _ in range(n):
        _, r = heapq.heappop(heap)
        spans[r] += 1
        heapq.heappush(heap, (-float(mass[r]) / int(spans[r]), r))
    out = []
    lo_c = np.interp(fences[:-1], grid, cum)
    for j in np.flatnonzero(spans > 1):
        levels = lo_c[j] + mass[j] * np.arange(1, spans[j]) / spans[j]
        out.append(np.interp(levels, cum, grid))
    return np.sort(np.concatenate(out))


def _samples(curve: BSpline, knots: np.ndarray, p: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on every span of both knot vectors (exact L2 products)."""
    a, b = curve.domain
    br = np.unique(np.concatenate([curve.breakpoints, knots[(knots >= a) & (knots <= b)]]))
    br = br[np.concatenate([[True], np.diff(br) > 1e-14 * (b - a)])]
    br[-1] = b
    m = (p + curve.degree) // 2 + 2
    x, w = np.polynomial.legendre.leggauss(m)
    h = np.diff(br)
    t = (br[:-1, None] + 0.5 * h[:, None] * (x[None, :] + 1.0)).ravel()
    wt = (0.5 * h[:, None] * w[None, :]).ravel()
    return t, wt


def _open_fit(curve: BSpline, p: int, interior: np.ndarray, corners: np.ndarray) -> BSpline:
    """Clamped degree-p least-squares fit with the ends and ``corners`` interpolated."""
    a, b = curve.domain
    knots = np.concatenate([np.full(p + 1, a), interior, np.full(p + 1, b)])
    n = knots.size - p - 1
    t, w = _samples(curve, knots, p)
    y = curve._evaluate(t)
    A = _ScipyBSpline.design_matrix(t, knots, p).tocsr()
    # fixed control points: the ends, and at a knot of multiplicity p the one basis function = 1 there
    fixed = {0: curve._evaluate(np.array([a]))[0], n - 1: curve._evaluate(np.array([b]))[0]}
    for c in corners:
        j = int(np.searchsorted(knots, c, side="left")) - 1  # the control point at the corner
        fixed[j] = curve._evaluate(np.array([c]))[0]
    idx = np.array(sorted(fixed))
    cp = np.zeros((n, curve.dimension))
    cp[idx] = np.array([fixed[i] for i in idx])
    free = np.setdiff1d(np.arange(n), idx)
    if free.size:
        Wa = A.multiply(w[:, None]).tocsr()
        rhs = Wa.T @ (y - A[:, idx] @ cp[idx])
        M = (A[:, free].T @ Wa[:, free]).tocsr()
        band = _banded.from_sparse(M, form="upper")
        if band is None:  # pragma: no cover - from_sparse returns None only with max_width
            raise SingularSystemError("the normal equations must be banded; got none")
        try:
            cp[free] = _banded.solveh(band[0], rhs[free])
        except np.linalg.LinAlgError as exc:
            raise SingularSystemError(f"the least-squares fit must be well posed; got {exc}") from None
    return BSpline._unchecked(knots, cp, p, copy=False)


def _closed_fit(curve: BSpline, p: int, values: np.ndarray, mults: np.ndarray, corners: np.ndarray) -> BSpline:
    """Periodic degree-p least-squares fit (C^(p-1) at the seam) through the seam point and corners."""
    a, b = curve.domain
    period = b - a
    base = np.concatenate([[a], np.repeat(values, mults)])  # one period of knots, seam simple
    N = base.size  # distinct control points
    knots = np.concatenate([base[N - p:] - period, base, base[: p + 1] + period])
    t, w = _samples(curve, knots, p)
    y = curve._evaluate(t)
    A = _ScipyBSpline.design_matrix(t, knots, p).tocoo()
    A = sp.csr_matrix((A.data, (A.row, A.col % N)), shape=(t.size, N))  # wrap c_{j+N} = c_j
    M = (A.T @ A.multiply(w[:, None])).tocsr()
    rhs = A.T @ (w[:, None] * y)
    # equality rows: the seam point and each corner point
    at = np.concatenate([[a], corners])
    C = _ScipyBSpline.design_matrix(at, knots, p).tocoo()
    C = sp.csr_matrix((C.data, (C.row, C.col % N)), shape=(at.size, N))
    scale = float(M.diagonal().mean())
    K = sp.bmat([[M, scale * C.T], [scale * C, None]], format="csc")
    r = np.vstack([rhs, scale * curve._evaluate(at)])
    try:
        sol = spla.splu(K).solve(r)
    except RuntimeError as exc:
        raise SingularSystemError(f"the least-squares fit must be well posed; got {exc}") from None
    cp = sol[:N]
    return BSpline._unchecked(knots, np.vstack([cp, cp[:p]]), p, copy=False)


#: Samples per span (of both curves' breakpoints together) of :func:`_deviation`, and the peaks,
#: sub-samples and rounds of its refinement (as :func:`fairspline.analysis.deviation` does).
_DEV_SAMPLES, _DEV_PEAKS, _DEV_SUB, _DEV_ROUNDS = 32, 6, 17, 4

#: Most Newton steps per closest point of :func:`_distances`.
_NEWTON = 12


def _distances(source: BSpline, target: BSpline, t: np.ndarray) -> np.ndarray:
    """Distance from source(t) to ``target``: Newton from the same parameter t on ``target``.

    The Newton step of :func:`fairspline.analysis._closest_parameters` (none where f' <= 0, t
    kept in the domain), iterated only on the points whose step is still above 1e-9 of the
    domain (the distance is stationary there: its error is of the order of the step squared), at
    most ``_NEWTON`` times; started this close, most points converge in two or three.
    """
    pts = source._evaluate(t)
    a, b = target.domain
    tn = t.copy()
    active = np.arange(t.size)
    for _ in range(_NEWTON):
        d = target._derivatives(tn[active], 2)
        diff = d[0] - pts[active]
        f = np.einsum("ij,ij->i", diff, d[1])
        fp = np.einsum("ij,ij->i", d[1], d[1]) + np.einsum("ij,ij->i", diff, d[2])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.nan_to_num(np.where(fp > 0, f / fp, 0.0))
        tn[active] = np.clip(tn[active] - step, a, b)
        active = active[np.abs(step) > 1e-9 * (b - a)]
        if active.size == 0:
            break
    return np.minimum(np.linalg.norm(target._evaluate(tn) - pts, axis=1), np.linalg.norm(target._evaluate(t) - pts, axis=1))


def _deviation(curve: BSpline, approx: BSpline) -> float:
    """Two-sided distance between ``curve`` and its approximation on the same parameter.

    The measure of :func:`fairspline.analysis.deviation` (samples per span, closest points by
    Newton's method on (R(t) - p) . R'(t) = 0, the largest local maxima refined) with one
    difference: Newton starts from the *same parameter* on the other curve, which the two
    curves share, instead of from the nearest of a dense sampling.  Where a curve passes
    within the tolerance of another part of itself (an airfoil's trailing edge, 1e-5 of its
    size thick near the end), the nearest sample can lie on the wrong side and Newton then
    converges there, which overstates the distance and makes the knot search erratic.
    """
    a, b = curve.domain
    br = np.unique(np.concatenate([curve.breakpoints, approx.breakpoints]))
    u = np.linspace(0.0, 1.0, _DEV_SAMPLES + 1)[:-1]
    t = np.append((br[:-1, None] + np.diff(br)[:, None] * u[None, :]).ravel(), b)

    def both(tt: np.ndarray) -> np.ndarray:
        return np.maximum(_distances(curve, approx, tt), _distances(approx, curve, tt))

    return _refined_max(both, t, peaks=_DEV_PEAKS, sub=_DEV_SUB, rounds=_DEV_ROUNDS, bounds=(a, b))


class _Search:
    """The fits of one curve at one degree, keyed by the free-knot count."""

    def __init__(self, curve: BSpline, p: int):
        self.curve, self.p = curve, p
        self.closed = is_closed(curve)
        self.values, self.mults = _forced_knots(curve, p)
        self.corners = self.values[self.mults == p]
        a, b = curve.domain
        self.fences = np.concatenate([[a], self.values, [b]])
        self.grid, self.cum = _density(curve, p)
        self.trials: dict[int, _Fit] = {}

    def n_control_points(self, n_free: int) -> int:
        forced = int(self.mults.sum())
        return forced + n_free + (1 if self.closed else self.p + 1)

    def _fit_knots(self, free: np.ndarray) -> BSpline:
        values = np.concatenate([self.values, free])
        mults = np.concatenate([self.mults, np.ones(free.size, dtype=int)])
        order = np.argsort(values, kind="stable")
        values, mults = values[order], mults[order]
        if self.closed:
            return _closed_fit(self.curve, self.p, values, mults, self.corners)
        return _open_fit(self.curve, self.p, np.repeat(values, mults), self.corners)

    def _reweighted(self, cum: np.ndarray, c: BSpline) -> np.ndarray:
        """The cumulative density with each span of ``c`` given the mass e^(1/(p+1)) of its error e.

        Equidistribution of the measured error (e ~ (h rho)^(p+1) on a span): the density keeps
        its shape inside each span and the knots are placed again.
        """
        br = c.breakpoints
        span = np.clip(np.searchsorted(br, self.grid, side="right") - 1, 0, br.size - 2)
        err = np.linalg.norm(c._evaluate(self.grid) - self.curve._evaluate(self.grid), axis=1)
        e = np.zeros(br.size - 1)
        np.maximum.at(e, span, err)
        e = np.maximum(e, 1e-3 * e.max() + 1e-300) ** (1.0 / (self.p + 1))
        step = np.diff(cum)
        mid_span = span[:-1]
        mass = np.bincount(mid_span, weights=step, minlength=br.size - 1)
        scale = np.where(mass > 0, e / np.where(mass > 0, mass, 1.0), 0.0)
        return np.concatenate([[0.0], np.cumsum(step * scale[mid_span])])

    def fit(self, n_free: int) -> _Fit:
        if n_free not in self.trials:
            # a periodic basis of degree p needs p + 1 distinct control points per period
            n_eff = max(n_free, self.p - int(self.mults.sum())) if self.closed else n_free
            cum = self.cum
            best: _Fit | None = None
            for _ in range(1 + (_REWEIGHTS if n_eff else 0)):
                c = self._fit_knots(_free_knots(self.grid, cum, self.fences, n_eff))
                f = _Fit(n_free, c, _deviation(self.curve, c))
                if best is None or f.deviation < best.deviation:
                    best = f
                cum = self._reweighted(cum, c)
            assert best is not None
            self.trials[n_free] = best
        return self.trials[n_free]

    def best(self) -> _Fit:
        return min(self.trials.values(), key=lambda f: f.deviation)


def approximate(curve: BSpline, degree: int = 3, tolerance: float | None = None) -> BSpline:
    """A B-spline of lower degree with the fewest knots found within ``tolerance`` of ``curve``.

    Parameters
    ----------
    curve : BSpline
        Planar or space curve, open or closed (a closed periodic curve, as
        ``interpolate(points, closed=True)`` makes, gives a periodic result).
    degree : int, default 3
        Degree of the result, 1 <= degree < ``curve.degree``.
    tolerance : float
        Bound on the measured two-sided distance between ``curve`` and the result, in curve
        units; required.  Measured as :func:`fairspline.analysis.deviation` does, with the
        closest-point search started at the same parameter on the other curve, and kept within
        (1 - ``DEVIATION_MARGIN``) x ``tolerance`` (:func:`fairspline.analysis.deviation_limit`).

    Returns
    -------
    BSpline
        Of degree ``degree`` on the curve's domain and parameter: clamped, with the curve's end
        points as its first and last control points (open), or periodic and C^(degree - 1) at the
        seam and through the seam point (closed); corners of the curve are knots of multiplicity
        ``degree`` and are interpolated.

    Raises
    ------
    InvalidInputError
        For a curve that is not a :class:`BSpline`, a degree outside 1 ... curve.degree - 1, a
        tolerance that is not a positive number.
    ConvergenceError
        When no knot count within ``fairspline.bspline.curve_limits.max_control_points`` reaches
        the tolerance (or the deviation stops falling: round-off); the message gives the best
        deviation found.

    Notes
    -----
    The parameter is the curve's own t, not arc length: on the bundled sample corpus (8 open
    airfoils and glyph runs, chord-length interpolants) an arc-length parametrized copy needed
    155 control points in all against 152 for t at 1e-3 of the size, 287 against 280 at 1e-4.

    The search (module docstring) finds the smallest count of free knots for which the
    deviation is within the tolerance among the counts it tries: 0, 1, 2, 4, ... and then a
    bisection, assuming the deviation falls as knots are added (it nearly always does, de Boor's
    placement being nested-ish; it is not guaranteed to be the global minimum).

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> th = np.linspace(0, np.pi, 9)
    >>> arc = fs.interpolate(np.c_[np.cos(th), np.sin(th)]).curve
    >>> cubic = fs.approximate(arc, 3, tolerance=1e-4)
    >>> cubic.degree, bool(fs.analysis.deviation(arc, cubic) <= 1e-4)
    (3, True)
    """
    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline.BSpline; got {type(curve).__name__}")
    p = _check_degree(degree, curve)
    if tolerance is None:
        raise InvalidInputError("tolerance must be a positive number (curve units); got None")
    tol = _check_tolerance(tolerance)
    return _search(curve, p, deviation_limit(tol)).curve


def _search(curve: BSpline, p: int, tol: float) -> _Fit:
    """Doubling, then bisection, on the free-knot count (module docstring)."""
    s = _Search(curve, p)
    limit = curve_limits.max_control_points
    first = s.fit(0)
    if first.deviation <= tol:
        return first
    lo, hi, stalled, best = 0, 1, 0, first.deviation
    while True:
        if s.n_control_points(hi) > limit:
            raise _unreached(s, tol, f"the control-point limit {limit} (fairspline.bspline.curve_limits)")
        f = s.fit(hi)
        if f.deviation <= tol:
            break
        stalled = stalled + 1 if f.deviation > 0.9 * best else 0
        best = min(best, f.deviation)
        if stalled >= _STALL_DOUBLINGS:
            raise _unreached(s, tol, f"{_STALL_DOUBLINGS} doublings without progress (round-off)")
        lo, hi = hi, 2 * hi
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if s.fit(mid).deviation <= tol:
            hi = mid
        else:
            lo = mid
    return s.fit(hi)


def _unreached(s: _Search, tol: float, why: str) -> ConvergenceError:
    b = s.best()
    return ConvergenceError(
        f"tolerance must be reachable by a degree-{s.p} B-spline within {why}; got a best deviation of "
        f"{b.deviation:.3g} (at {b.curve.n_control_points} control points) against tolerance {tol:.3g}"
    )

