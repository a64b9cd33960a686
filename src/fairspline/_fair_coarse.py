"""The coarse-to-fine start of :func:`fairspline.fair` on curves of many segments.

Why: the damped Gauss–Newton step of Eq. (20) resolves a bend of the whole curve (a normal
displacement of wavelength L segments) only where the damping lambda d is small against that
bend's own stiffness, which falls like (1 / L)^4 of the mean diagonal d: curvature is a second
derivative.  On a curve of thousands of segments the long bends sit near the damping floor and
the rounding of the KKT solve (measured on a 4,000-segment spiral: steps below lambda = 1e-12
are rounding noise, and at 1e-12 each step moves the curve by about half a unit and lowers the
cost by 1.4 %, a hundred iterations still 25 % above the optimum).  On a curve with an eighth of
the segments the same bends are 4,096 times stiffer relative to d and converge in about a dozen
iterations.  So the long bends are found there and carried over exactly:

1. :func:`coarse_knots`: every ``factor``-th breakpoint of the curve (clamped ends).  The coarse
   spline space is a subspace of the fine one on the domain (the same degree; breakpoints a
   subset), so knot insertion represents any coarse curve exactly.
2. :func:`coarse_curve`: the least-squares fit of the curve in that space with R, R' and R''
   kept at both ends, so every end condition of :data:`fairspline.fairing.ENDS` (G0, G1, G2
   and the end point of the paper's fixed control points) is the same for both curves.
   It is used unless its cost is well above the fine curve's (:func:`represents`); well
   below is a noisy curve, whose noise the fit drops.
3. The coarse curve is faired to the same target (recursively coarse-to-fine again if it is
   long itself).
4. :func:`fine_displacement`: the coarse displacement (faired minus fitted, a spline of the
   coarse space) in the fine control points, exact to rounding (:func:`least_squares_in`).
   The fine curve keeps its own detail; only the long bends come from the coarse level, and
   the fine iteration then converges in a few steps.  The faired coarse curve itself (the
   fine detail dropped) is the other candidate start; the one of lower fine cost is taken.
   Where the fine detail is noise the target does not have, the second is far lower (a large
   residual, on which the damped Gauss–Newton step of the fine curve would crawl).

Internal: the names here are used by :mod:`fairspline.fairing` and the tests.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ._banded import StencilRows, solve_normal
from ._fair_ends import end_basis
from ._numeric import basis_functions, find_spans, gauss_legendre
from .bspline import BSpline

__all__ = ["COARSE_MIN_SEGMENTS", "COARSE_FACTOR", "COST_RATIO", "coarse_knots", "coarse_curve", "fine_displacement",
           "least_squares_in", "represents"]

#: Curves with fewer segments are faired directly: measured on spirals of 200 to 8,000 segments,
#: 200 segments converge in 13 iterations, 1,000 in 23, 4,000 not in 100.
COARSE_MIN_SEGMENTS = 400
#: One coarse breakpoint per this many fine ones (the coarse level of 4,000 segments has 500,
#: which converges in 11 iterations and puts the fine level 3 iterations from its optimum).
COARSE_FACTOR = 8
#: The coarse level is not used when its fitted curve's cost exceeds the fine curve's by more
#: than this factor: the coarse space then misses what the target asks for.  A fit of lower
#: cost is used: the fine curve's extra cost is fine-scale content the target does not have
#: (noise), which the coarse fit drops.  Measured fitted / fine cost: clean spirals of 400 to
#: 8,000 segments 1.2–1.3 (the coarse start then lowers the fine cost 10–40x); spirals through
#: points with noise 0.02 on a radius of 60, 2e-4 at 4,000 segments to 0.02 at 400 (the coarse
#: start lowers the fine cost 100x or more; at 4,000 segments the run ends 1.05 to 14 times
#: lower than the direct one over six noise seeds).  Airfoils of 500–800 points (rounded
#: coordinates, a smoothed target): 0.01 to 0.15; their coarse displacement carried over
#: raised the fine cost (the coarse optimum lands the fine curve's features at other arc
#: lengths), the faired coarse curve itself lowered it 10^4 times.  A coarse start that does
#: not lower the fine cost is dropped (:func:`fairspline.fairing._coarse_start`).
COST_RATIO = 1.5
#: Gauss–Legendre nodes per fine knot span for the fits: more than the degree + 1 a span's
#: polynomial has coefficients, so every fit is exact for a spline of the space.
_NODES_PER_SPAN = 8
#: Rank threshold of the fits' normal equations (pivot ratio): far below the conditioning of a
#: B-spline least-squares fit with several nodes per span.
_RTOL = 1e-14


def _span_nodes(breakpoints: np.ndarray) -> np.ndarray:
    """Gauss–Legendre nodes in every span between consecutive ``breakpoints``, in order."""
    x, _ = gauss_legendre(_NODES_PER_SPAN)
    lo, h = breakpoints[:-1], np.diff(breakpoints)
    return (lo[:, None] + h[:, None] * x[None, :]).ravel()


def coarse_knots(curve: BSpline, factor: int = COARSE_FACTOR) -> np.ndarray:
    """Clamped knots on every ``factor``-th breakpoint of ``curve`` (both domain ends kept)."""
    bp = curve.breakpoints
    last = bp.shape[0] - 1
    keep = np.unique(np.r_[np.arange(0, last, factor), last])
    if last - keep[-2] < factor // 2 and keep.shape[0] > 2:  # no sliver span at the end
        keep = np.delete(keep, -2)
    p = curve.degree
    return np.concatenate([np.full(p + 1, bp[0]), bp[keep[1:-1]], np.full(p + 1, bp[-1])])


def least_squares_in(
    knots: np.ndarray, degree: int, t: np.ndarray, values: np.ndarray, fixed: dict[int, np.ndarray] | None = None
) -> np.ndarray:
    """Control points of the spline on ``knots`` closest to ``values`` at ``t`` (least squares),
    with the control points ``fixed`` (index -> point) held: banded normal equations, O(n).

    A fixed control point gets a row of its own (the identity) and leaves every other row:
    its normal equation then reads x_j = fixed[j] exactly.
    """
    n = len(knots) - degree - 1
    span = find_spans(knots, degree, n, t)
    vals = basis_functions(knots, degree, span, t)
    first = span - degree
    rhs = np.array(values, dtype=float)
    fixed = fixed or {}
    rows_first, rows_vals, rows_rhs = [first], [vals], [rhs]
    for j, point in fixed.items():
        col = j - first
        hit = (col >= 0) & (col <= degree)
        r = np.nonzero(hit)[0]
        rhs[r] -= vals[r, col[r]][:, None] * np.asarray(point, dtype=float)[None, :]
        vals[r, col[r]] = 0.0
        f = min(j, n - degree - 1)
        row = np.zeros((1, degree + 1))
        row[0, j - f] = 1.0
        rows_first.append(np.array([f]))
        rows_vals.append(row)
        rows_rhs.append(np.asarray(point, dtype=float)[None, :])
    rows = StencilRows(
        np.concatenate(rows_first), np.concatenate(rows_vals), np.ones(sum(a.shape[0] for a in rows_first)), n
    )
    x, _ = solve_normal(rows, np.concatenate(rows_rhs), _RTOL)
    return x


def coarse_curve(curve: BSpline, knots: np.ndarray) -> BSpline:
    """The least-squares fit of ``curve`` on the clamped ``knots`` keeping R, R', R'' at both ends.

    With clamped knots the first three control points are fixed by R(a), R'(a), R''(a) (a
    triangular system of the end basis derivatives), the last three by the other end.
    """
    p = curve.degree
    n = len(knots) - p - 1
    a, b = curve.domain
    ends = curve._derivatives(np.array([a, b]), 2)  # (3, 2, d): orders 0..2 at a and b
    fixed: dict[int, np.ndarray] = {}
    for at_start, k, cols in ((True, 0, np.arange(3)), (False, 1, np.arange(n - 3, n))):
        span, ders = end_basis(knots, p, n, at_start)
        local = cols - (span - p)
        pts = np.linalg.solve(ders[:3][:, local], ends[:, k])
        fixed.update({int(j): pts[i] for i, j in enumerate(cols)})
    t = _span_nodes(curve.breakpoints)
    cp = least_squares_in(knots, p, t, curve._evaluate(t), fixed)
    return BSpline(knots, cp, p)


def represents(coarse_cost: float, fine_cost: float) -> bool:
    """Whether a coarse fitted curve of cost ``coarse_cost`` can stand for a fine one of
    ``fine_cost``: its cost is at most :data:`COST_RATIO` times the fine one's.

    A much lower cost is no reason to refuse it: the fine curve's cost is then mostly
    fine-scale noise that the target does not have and the coarse fit drops (a large-residual
    start, on which the damped Gauss–Newton step crawls)."""
    return coarse_cost <= fine_cost * COST_RATIO


def fine_displacement(curve: BSpline, displacement: Callable[[np.ndarray], np.ndarray]) -> np.ndarray:
    """The control-point displacement (n, d) of ``curve`` whose curve is ``displacement(t)`` on
    the domain (exact to rounding when ``displacement`` is a spline of a coarser subspace)."""
    t = _span_nodes(curve.breakpoints)
    return least_squares_in(np.asarray(curve.knots), curve.degree, t, displacement(t))
