"""Automatic fairing: the fairest curve within a deviation tolerance (``fair(curve, tolerance=δ)``).

A designer who brings a digitized or interpolated curve usually has no target distribution in
mind; they want the wiggles out, and the curve to stay where it is to within their tolerance
δ.  :func:`fair_within` answers that: among the curves with the same knots and degree, kept at
the ends as ``ends`` says, whose distance from the original curve (and from the given points,
where they are known) is at most δ, it returns the fairest it finds — first the fewest
curvature extrema, then the least ∫ (dκ/ds)² ds — and adds no inflection the input does not
have.

Method
------
1. **Smoothing with a geometric anchor.**  For a smoothing weight λ the control points Q
   minimize

       (1/n) Σ_i |R(u_i) - P_i|²  +  λ Σ_j w_j ∫_(span j) |R'''(t)|² dt

   where P_i are n samples of the original curve (``ANCHORS_PER_SPAN`` per knot span), w_j
   per-span weights (all 1 at first) and the end conditions exact linear constraints.  The
   normal matrix is assembled straight into band storage; one banded Cholesky factor serves
   every coordinate and the constraints' Schur complement, and a periodic curve's wrap-around
   is eliminated as a small border, so a solve is O(N).  After each solve the anchor
   parameters u_i move to the closest points of the new curve (``REPROJECTIONS`` rounds of
   parameter correction), so the anchor measures geometric distance, not parametric: the
   curve may slide along itself.  A whole trial (assembly, solves, reprojection) is one call
   to the compiled core (``rust/src/smooth.rs``; the numpy code here is its reference).  The
   jerk energy (derivative order ``ENERGY_ORDER`` = 3) came out fairer than the fourth
   derivative on rounded airfoil coordinates (docs/fairing.md).
2. **The largest λ within δ.**  The log of the anchors' (and the given points') largest
   distance is close to linear in log λ near the boundary: λ is bracketed (steps of
   ``_BRACKET_STEP`` decades, or the predicted move once a slope is known) and the boundary
   found by a safeguarded secant search (Illinois), at most ``BISECTION_STEPS`` steps, until
   the feasible end is within 1 % of the aim (``_AIM`` of the limit).
3. **Span reweighting** (``REWEIGHT_ROUNDS``).  A global λ is limited by the tightest place
   (an airfoil's leading edge) and leaves ripples elsewhere: each round raises the weight of
   the spans whose anchors kept well inside δ and lowers it where they touch δ
   (:func:`_reweighted`), then searches λ again from the last boundary.
4. **The fairest feasible trial.**  The most smoothed feasible trials of each round are
   ranked by (curvature extrema, ∫ (dκ/ds)² ds), the counts first and the energy only among
   equal counts; in that order the first that adds no inflection (the one rule of
   :func:`fairspline.analyze`) and whose deviation, *measured* both ways on a denser sampling
   (:func:`fairspline.analysis.deviation`, plus the given points' distances), is within δ
   wins.  Trials are judged by the anchors' distances; only the result is measured.
5. **No shrinkage.**  Smoothing pulls a curve toward its centres of curvature (by an amount of
   order λ: a noisy ellipse 50 x 25 faired within 1.0 lay 0.23–0.25 inside the truth, its
   perimeter 240.0 of 242.2).  Each candidate is first tried with that pull taken out by
   twicing (:meth:`_Smoother.unbiased`: the anchors' residuals smoothed by the same operator
   and added back, ``_UNBIAS_ROUNDS`` times), which keeps the fairness the smoothing bought
   (the correction is used only when it adds no curvature extremum, else half of it) and
   leaves a bias of order λ²: the ellipse's mean offset became +0.003 to +0.03, its
   perimeter 242.1.

The result keeps the knots and degree, so it goes back to CAD unchanged in kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import _banded
from ._numeric import basis_function_derivatives, find_spans, gauss_legendre, span_bounds
from .analysis import _closest_parameters, _grid, _sample_tree
from .bspline import BSpline
from .space import normal_pair

__all__ = [
    "AutoFairOutcome",
    "fair_within",
    "significant_inflections",
    "ANCHORS_PER_SPAN",
    "ENERGY_ORDER",
    "REPROJECTIONS",
    "BISECTION_STEPS",
    "REWEIGHT_ROUNDS",
]

#: Samples of the original curve per knot span that anchor the smoothed curve.
ANCHORS_PER_SPAN = 8
#: Derivative order of the smoothing energy ∫ |R^(k)|² dt (3: jerk; see the module notes).
ENERGY_ORDER = 3
#: Rounds of parameter correction (anchors moved to the closest points) per trial.
REPROJECTIONS = 2
#: Newton steps per reprojection (:func:`fairspline.analysis._closest_parameters`, from the last
#: parameters, so a few suffice).
_ANCHOR_NEWTON = 4
#: Newton steps from the nearest dense sample to the given points' closest parameters on the input.
_CLOSEST_NEWTON = 12
#: Taking the shrinkage out (step 5): Newton steps from the anchors' own parameters to their
#: closest points on the curve, rounds of twicing (a second round halved the bias left on the
#: noisy corpus curves, a third gained nothing), and the fractions of the correction tried when
#: the whole one adds curvature extrema.
_UNBIAS_NEWTON = 8
_UNBIAS_ROUNDS = 2
_UNBIAS_FRACTIONS = (1.0, 0.5)
#: Most secant steps on log10 λ once the boundary is bracketed (the name is older than the
#: secant search: each step usually gains digits where a bisection gained one bit).
BISECTION_STEPS = 10
#: The search stops once the feasible end of the bracket is this close to the aim (log of the
#: distance ratio) or the bracket is this narrow (decades).
_CLOSE = math.log(0.99)
_LOG_RESOLUTION = 1e-3
#: Secant guard: a step lands at least this fraction of the bracket inside it.
_GUARD = 0.05
#: Bracketing with a known slope: the predicted move to the boundary times _OVERSHOOT, at
#: least _MIN_MOVE of the step; slopes below _MIN_SLOPE (log distance per decade) are not trusted.
_OVERSHOOT = 1.5
_MIN_MOVE = 0.1
_MIN_SLOPE = 1e-2
#: Trials aim the anchors' (and given points') largest distance at this fraction of the
#: limit: the exact measure of the result (refined between samples, both ways) is a little
#: larger than the distance at the anchors.
_AIM = 0.995
_TINY = 1e-300
#: Bracketing: log10 λ starts at 0 (data and energy terms of equal weight) and moves in steps
#: of this many decades, within [_LOG_MIN, _LOG_MAX].
_BRACKET_STEP = 3.0
_LOG_MIN, _LOG_MAX = -15.0, 30.0
#: Rounds of span reweighting (step 3) after the first search, each searching the weight again
#: from the last boundary in moves of at most _REWEIGHT_STEP decades and _REWEIGHT_BISECTION
#: secant steps.
REWEIGHT_ROUNDS = 5
_REWEIGHT_STEP = 1.0
_REWEIGHT_BISECTION = 5
#: Reweighting: neighbourhood (spans each side), the anchor distance aimed at (fraction of δ),
#: the largest change of a weight per round and the largest ratio to the geometric mean.
_SPREAD = 2
_SLACK_TARGET = 0.8
_WEIGHT_STEP = 30.0
_WEIGHT_RANGE = 1e4
#: Feasible trials ranked by fairness per round (the most smoothed ones).
_CANDIDATES = 3
#: Samples per span of the final deviation check (denser than the trials' 8).
_CHECK_SAMPLES = 32


@dataclass(frozen=True, slots=True, eq=False)
class AutoFairOutcome:
    """What :func:`fair_within` found.

    Attributes
    ----------
    curve : BSpline
        The fairest curve found within the tolerance (the input when none is fairer).
    deviation : float
        Its measured distance from the original (and the given points), curve units.
    smoothing : float
        The weight λ of the chosen trial (0.0 when the input is returned).
    trials : tuple of (log10 λ, distance)
        Every trial, in order, with the largest distance of the anchors and the given points
        from its curve (what the search judges trials by; the result's ``deviation`` is measured).
    status, reason : str
        ``"converged"`` when the search bracketed the tolerance boundary and found a fairer
        curve; ``"constrained"`` when the tolerance left no room (the input is returned);
        ``"cancelled"`` when the callback stopped it.
    """

    curve: BSpline
    deviation: float
    smoothing: float
    trials: tuple
    status: str
    reason: str


def significant_inflections(curve: BSpline) -> int:
    """Inflections of ``curve`` by the one rule (:func:`fairspline.analysis.inflections`: sign changes of
    kappa between lobes that turn by at least :data:`fairspline.analysis.INFLECTION_MIN_TURN`):
    ``analyze(curve).n_inflections``, the count the result reports and the guarantee keeps."""
    from .analysis import analyze

    return analyze(curve).n_inflections


def _basis_row(curve: BSpline, t: float, nu: int) -> np.ndarray:
    """The nu-th derivatives of every basis function at t (a dense row of length N)."""
    knots, p, n = curve.knots, curve.degree, curve.n_control_points
    tt = np.array([t])
    span = find_spans(knots, p, n, tt)
    row = np.zeros(n)
    row[span[0] - p : span[0] + 1] = basis_function_derivatives(knots, p, span, tt, nu)[nu, 0]
    return row


def _end_rows(curve: BSpline, ends: str) -> tuple[np.ndarray, np.ndarray]:
    """Linear constraints C v = c on the flattened control points (x0, y0, x1, y1, ..., or x, y, z) for ``ends``.

    The conditions :func:`fairspline.fair` keeps: ``"G0"`` end points; ``"G1"`` end
    points and tangent directions (the normal part of R' is zero: one normal in 2D, two in
    3D; the planar target fairing keeps R' itself, :mod:`fairspline._fair_ends`); ``"G2"`` end points, R' and the normal part of R''; ``"G3"`` (3D) also
    (R' x R'') . R'3, which with the rest kept keeps the torsion; ``"fixed-control-points"``
    q_0 and q_{N-1}.  Dense rows (k <= 18 of them): planar and space curves alike, where
    :func:`fairspline._fair_ends.end_rows` builds the planar target fairing's end blocks.
    """
    n, dim = curve.n_control_points, curve.dimension
    unit = np.eye(dim)
    rows: list[np.ndarray] = []
    rhs: list[float] = []

    def add(basis_row: np.ndarray, direction: np.ndarray, value: float) -> None:
        rows.append(np.outer(basis_row, direction).ravel())
        rhs.append(value)

    if ends == "fixed-control-points":
        for i in (0, n - 1):
            e = np.zeros(n)
            e[i] = 1.0
            for k in range(dim):
                add(e, unit[k], float(curve.control_points[i, k]))
        return np.array(rows), np.array(rhs)
    a, b = curve.domain
    for t in (a, b):
        d = curve.derivatives(np.array([t]), 3 if ends == "G3" else 2)[:, 0]
        b0 = _basis_row(curve, t, 0)
        for k in range(dim):
            add(b0, unit[k], float(d[0, k]))
        if ends in ("G1", "G2", "G3"):
            tangent = d[1] / np.linalg.norm(d[1])
            normals = [np.array([-tangent[1], tangent[0]])] if dim == 2 else list(normal_pair(tangent))
            b1 = _basis_row(curve, t, 1)
            if ends == "G1":
                for normal in normals:
                    add(b1, normal, 0.0)
            else:
                for k in range(dim):
                    add(b1, unit[k], float(d[1, k]))
                b2 = _basis_row(curve, t, 2)
                for normal in normals:
                    add(b2, normal, float(d[2] @ normal))
                if ends == "G3":  # R' and the normal part of R'' kept: (R' x R'') . R'3 keeps the torsion
                    binormal = np.cross(d[1], d[2])
                    add(_basis_row(curve, t, 3), binormal, float(d[3] @ binormal))
    return np.array(rows), np.array(rhs)


def _periodic_size(curve: BSpline) -> int | None:
    """Distinct control points of a periodic curve (the last ``degree`` repeat the first), else None."""
    p, q, k = curve.degree, curve.control_points, curve.knots
    n = q.shape[0]
    if n <= 2 * p:
        return None
    d = np.diff(k)
    size = curve.size()
    if not (np.allclose(q[n - p :], q[:p], rtol=0, atol=1e-12 * size) and np.allclose(d[: 2 * p], d[n - p : n + p])):
        return None
    return n - p


class _Smoother:
    """The anchored smoothing problem of step 1 for one curve and end condition.

    Unknowns are the distinct control points (a periodic curve's repeated ones are one
    unknown, so the seam stays C^(p-1)); ``weights`` scale the energy span by span (step 3).
    The normal matrix is assembled straight into band storage from the degree + 1 basis
    functions of each anchor and each span's energy Gram block; a periodic curve's first
    ``degree`` unknowns couple both ends (the matrix wraps around) and are eliminated as a
    border (:func:`_bordered_solve`), so every solve is O(N) on the compiled banded Cholesky.
    """

    def __init__(self, curve: BSpline, ends: str) -> None:
        self.curve = curve
        p, n, dim = curve.degree, curve.n_control_points, curve.dimension
        self.n_free = _periodic_size(curve) or n
        self.periodic = self.n_free < n
        self.border = p if self.periodic else 0
        u0 = _grid(curve, ANCHORS_PER_SPAN)  # ANCHORS_PER_SPAN per knot span, and the end
        self.u0 = u0[:-1] if self.periodic else u0  # the end of a closed curve is its start
        self.anchors = curve._evaluate(self.u0)
        self._bounds = span_bounds(curve.knots, p, n)
        spans = np.searchsorted(curve.breakpoints, self.u0, side="right") - 1
        self.span_of_anchor = np.clip(spans, 0, curve.n_segments - 1)
        # energy: each span's Gram block of the ENERGY_ORDER-th derivatives (exact Gauss–Legendre)
        x, w = gauss_legendre(p + 1)
        bp = curve.breakpoints
        lo, hi = bp[:-1], bp[1:]
        t = (lo[:, None] + (hi - lo)[:, None] * x[None]).ravel()
        span = find_spans(curve.knots, p, n, t, self._bounds)
        der = basis_function_derivatives(curve.knots, p, span, t, ENERGY_ORDER)[ENERGY_ORDER]
        der = der.reshape(curve.n_segments, p + 1, p + 1)  # (span, node, basis)
        wt = (hi - lo)[:, None] * w[None]
        self._gram = np.einsum("jq,jqr,jqs->jrs", wt, der, der)
        self._gram_index = (span.reshape(curve.n_segments, p + 1)[:, 0, None] - p + np.arange(p + 1)) % self.n_free
        if self.periodic:  # a closed curve has no ends: its seam is an interior point
            self.c_rows, self.c_rhs = np.zeros((0, dim * self.n_free)), np.empty(0)
        else:
            self.c_rows, self.c_rhs = _end_rows(curve, ends)
        self._kernel = None
        from . import _backend

        if _backend.core is not None:  # the same trial, compiled (rust/src/smooth.rs)
            self._kernel = _backend.core.Smoother(curve.knots, p, n, self.n_free, self.border, self.anchors, self.u0,
                                                  np.ascontiguousarray(self.c_rows, dtype=float), self.c_rhs)
        self.set_weights(np.ones(curve.n_segments))
        data = self._assemble(*self._basis(self.u0), 1.0 / self.u0.size)
        # log10 λ = 0 weighs the two terms alike whatever the parametrization's units.
        data_scale = float(np.r_[np.diag(data[2]), data[0][0]].mean())
        energy_scale = float(np.r_[np.diag(self._energy[2]), self._energy[0][0]].mean())
        self.unit = data_scale / energy_scale if energy_scale > 0 else 1.0

    def _basis(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Basis values (m, p + 1) and the unknowns they multiply (m, p + 1) at parameters u."""
        c = self.curve
        span = find_spans(c.knots, c.degree, c.n_control_points, u, self._bounds)
        vals = basis_function_derivatives(c.knots, c.degree, span, u, 0)[0]
        return vals, (span[:, None] - c.degree + np.arange(c.degree + 1)) % self.n_free

    def _assemble(self, blocks: np.ndarray, index: np.ndarray, scale: float | np.ndarray,
                  outer: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Σ_k scale_k B_k scattered to (lower band of the interior, border-interior, border-border).

        ``blocks`` are vectors v_k (B_k = v_k v_kᵀ) when ``outer``, else (p + 1)² blocks.
        """
        p, nb = self.curve.degree, self.border
        m = self.n_free - nb
        local = np.einsum("kr,ks->krs", blocks, blocks) if outer else blocks
        vals = (local * (np.asarray(scale)[..., None, None] if np.ndim(scale) else scale)).ravel()
        i = np.repeat(index, p + 1, axis=1).ravel()
        j = np.tile(index, (1, p + 1)).ravel()
        inner = (i >= nb) & (j >= nb) & (i >= j)
        ii, jj = i[inner] - nb, j[inner] - nb
        band = np.bincount((ii - jj) * m + jj, weights=vals[inner], minlength=(p + 1) * m).reshape(p + 1, m)
        if not nb:
            return band, np.zeros((0, m)), np.zeros((0, 0))
        bi = (i < nb) & (j >= nb)
        cross = np.bincount(i[bi] * m + (j[bi] - nb), weights=vals[bi], minlength=nb * m).reshape(nb, m)
        bb = (i < nb) & (j < nb)
        corner = np.bincount(i[bb] * nb + j[bb], weights=vals[bb], minlength=nb * nb).reshape(nb, nb)
        return band, cross, corner

    def set_weights(self, weights: np.ndarray) -> None:
        """Energy weight per knot span (ones: the plain jerk energy)."""
        self.weights = weights
        self._energy = self._assemble(self._gram, self._gram_index, weights, outer=False)
        if self._kernel is not None:
            self._kernel.set_energy(*(np.ascontiguousarray(b) for b in self._energy))

    def solve(self, log_lambda: float, u: np.ndarray | None = None,
              rounds: int = REPROJECTIONS + 1) -> tuple[BSpline, np.ndarray, np.ndarray]:
        """The smoothed curve, each span's largest anchor distance and the anchors' parameters on it.

        ``rounds`` solves, each followed by the anchors' move to their closest points on the
        new curve, from the parameters ``u`` (default: the anchors' own).
        """
        lam = self.unit * 10.0**log_lambda
        if self._kernel is not None and u is None:
            found = self._kernel.solve(lam, rounds, _ANCHOR_NEWTON)
            if found is None:
                raise np.linalg.LinAlgError("a band matrix that is not positive definite")
            q, u, dist = found
            new = BSpline._unchecked(self.curve.knots, q, self.curve.degree)
        else:
            new, u, dist = self._solve_python(lam, self.u0 if u is None else u, rounds)
        per_span = np.zeros(self.curve.n_segments)
        np.maximum.at(per_span, self.span_of_anchor, dist)
        return new, per_span, u

    def _solve_python(self, lam: float, u: np.ndarray, rounds: int) -> tuple[BSpline, np.ndarray, np.ndarray]:
        """:meth:`solve` in numpy (the reference of the compiled trial)."""
        new = self.curve
        for _ in range(rounds):
            new = self._solve_at(u, lam)
            u = _closest_parameters(new, self.anchors, u, iterations=_ANCHOR_NEWTON)
        return new, u, np.linalg.norm(new._evaluate(u) - self.anchors, axis=1)

    def unbiased(self, smoothed: BSpline, log_lambda: float, weights: np.ndarray) -> BSpline:
        """``smoothed`` with its shrinkage taken out (twicing): the anchors' residuals from it,
        smoothed by the same operator (weight λ, span ``weights``, the end conditions kept), added back.

        Smoothing pulls a curve toward its centres of curvature by an amount of order λ; the
        residuals hold that pull plus the noise, and smoothing them again keeps the pull and
        drops the noise, so the sum is biased only at order λ² (Tukey's twicing).
        """
        self.set_weights(weights)
        lam = self.unit * 10.0**log_lambda
        fixed = smoothed
        for _ in range(_UNBIAS_ROUNDS):
            u, _ = _follow(fixed, self.anchors, self.u0, _UNBIAS_NEWTON)
            residual = self.anchors - fixed._evaluate(u)
            if self._kernel is not None:
                dq = self._kernel.solve_for(u, lam, np.ascontiguousarray(residual), True)
                if dq is None:
                    raise np.linalg.LinAlgError("a band matrix that is not positive definite")
            else:
                dq = self._solve_at(u, lam, residual, np.zeros_like(self.c_rhs)).control_points
            fixed = fixed.with_control_points(fixed.control_points + dq)
        return fixed

    def _solve_at(self, u: np.ndarray, lam: float, anchors: np.ndarray | None = None,
                  c_rhs: np.ndarray | None = None) -> BSpline:
        anchors = self.anchors if anchors is None else anchors
        c_rhs = self.c_rhs if c_rhs is None else c_rhs
        vals, index = self._basis(u)
        inv = 1.0 / u.size
        band, cross, corner = self._assemble(vals, index, inv)
        eb, ec, ecc = self._energy
        band, cross, corner = band + lam * eb, cross + lam * ec, corner + lam * ecc
        dim, n = self.curve.dimension, self.n_free
        rhs = np.zeros((n, dim))
        np.add.at(rhs, index.ravel(), (vals[:, :, None] * anchors[:, None, :]).reshape(-1, dim) * inv)
        k = self.c_rows.shape[0]
        cd = self.c_rows.reshape(k, n, dim).transpose(1, 0, 2).reshape(n, dim * k)
        sol = _bordered_solve(band, cross, corner, np.hstack([rhs, cd]))
        v0 = sol[:, :dim].ravel()
        if k:  # the end conditions through their k x k Schur complement C (A ⊗ I)⁻¹ Cᵀ
            zt = sol[:, dim:].reshape(n, k, dim).transpose(1, 0, 2).reshape(k, dim * n)
            mu = np.linalg.solve(self.c_rows @ zt.T, self.c_rows @ v0 - c_rhs)
            v0 = v0 - zt.T @ mu
        free = v0.reshape(n, dim)
        q = free[np.arange(self.curve.n_control_points) % n]
        return BSpline._unchecked(self.curve.knots, q, self.curve.degree)


def _follow(curve: BSpline, points: np.ndarray, t: np.ndarray, iterations: int = _ANCHOR_NEWTON) -> tuple[np.ndarray, np.ndarray]:
    """The points' closest parameters on ``curve`` from ``t`` (``iterations`` Newton steps) and their distances."""
    from . import _backend

    if _backend.core is not None:
        u, dist = _backend.core.closest_parameters(curve.knots, curve.degree, np.ascontiguousarray(curve.control_points),
                                                   points, t, iterations)
        return np.asarray(u), np.asarray(dist)
    u = _closest_parameters(curve, points, t, iterations=iterations)
    return u, np.linalg.norm(curve._evaluate(u) - points, axis=1)


def _bordered_solve(band: np.ndarray, cross: np.ndarray, corner: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A X = B for A = [[corner, cross], [crossᵀ, band]] SPD, ``band`` in lower band storage.

    The border (the first rows; none on an open curve) is eliminated through its Schur
    complement corner - cross band⁻¹ crossᵀ: one banded Cholesky factor and solve of every
    column in one compiled call, O(N) for a border of fixed size.
    """
    nb = corner.shape[0]
    if not nb:
        return _banded.solveh_lower(band, b)
    z = _banded.solveh_lower(band, np.hstack([b[nb:], cross.T]))
    cols = b.shape[1]
    x, y = z[:, :cols], z[:, cols:]
    xb = np.linalg.solve(corner - cross @ y, b[:nb] - cross @ x)
    return np.vstack([xb, x - y @ xb])


def fair_within(
    curve: BSpline,
    tolerance: float,
    *,
    ends: str = "G0",
    points: np.ndarray | None = None,
    callback: Callable[[int, float, float], Any] | None = None,
    max_rounds: int | None = None,
) -> AutoFairOutcome:
    """The fairest curve within ``tolerance`` of ``curve`` (see the module notes).

    Parameters
    ----------
    curve : BSpline
        A planar curve of degree >= 3 (checked by :func:`fairspline.fair`, the public entry).
    tolerance : float
        δ > 0, curve units: the largest allowed distance between the result and ``curve``
        (both ways) and from each of ``points`` to the result.
    ends : {"G0", "G1", "G2", "fixed-control-points"}
        Ignored on a periodic (closed) curve, which has no ends.
    points : ndarray, shape (m, 2), optional
        Given points the result must also stay within δ of.
    callback : callable, optional
        ``callback(trial, log10_lambda, deviation)`` after every trial; returning False
        stops the search (status ``"cancelled"``, the fairest feasible trial so far is kept).
    max_rounds : int, optional
        The most rounds of the search (``fair``'s ``max_iterations`` on this path): round 1
        brackets and searches λ, each further round reweights the spans and searches again, up
        to ``1 + REWEIGHT_ROUNDS`` rounds in all, so any budget of 6 or more never stops it.
        A smaller budget ends the search early with status ``"max_iterations"`` (the fairest
        feasible trial so far is kept); 0 runs no trial and returns ``curve`` unchanged.

    Returns
    -------
    AutoFairOutcome
    """
    search = _Search(curve, tolerance, ends, points, callback, max_rounds)
    search.run()
    return search.outcome()


class _Search:
    """Steps 2–5 of the method: the search on the weight, span reweighting, the ranking, twicing."""

    def __init__(self, curve: BSpline, tolerance: float, ends: str, points: np.ndarray | None,
                 callback: Callable[[int, float, float], Any] | None, max_rounds: int | None = None) -> None:
        from .analysis import _energy, analyze, deviation_limit, extrema_count, inflection_count

        self.curve, self.tolerance, self.callback = curve, tolerance, callback
        self.points = None if points is None else np.ascontiguousarray(points, dtype=float)
        self.limit = deviation_limit(tolerance)  # what the result must measure within
        self.smoother = _Smoother(curve, ends)
        if curve.dimension == 2:  # analyze's counts, without locating anything
            self.inflections0, self.torsion0 = inflection_count(curve), None
            self.key0 = (extrema_count(curve), _energy(curve))
        else:
            rep0 = analyze(curve)
            self.inflections0 = rep0.n_inflections
            self.torsion0 = rep0.n_torsion_sign_changes
            self.key0 = (len(rep0.curvature_extrema_s), float(rep0.curvature_variation_energy))
        self.trials: list[tuple[float, float]] = []
        self.feasible: list[tuple[int, float, BSpline]] = []  # (round, log10 λ, curve) within the aim
        self.round = 0
        self.cancelled = False
        self.max_rounds = max_rounds
        self.stopped = False  # the round budget ended the search before the method did
        self.last_per_span = np.zeros(curve.n_segments)
        self.weights = [np.ones(curve.n_segments)]  # the span weights of each round
        self.aim = self.limit * _AIM  # what the anchors' largest distance aims at
        self.slope: float | None = None  # d log(distance) / d log10 λ near the boundary
        if points is not None:  # the given points' closest parameters on the input
            grid, tree = _sample_tree(curve, 4 * ANCHORS_PER_SPAN)
            _, near = tree.query(points)
            self.pu = _closest_parameters(curve, points, grid[near], iterations=_CLOSEST_NEWTON)

    def measure(self, new: BSpline, samples: int) -> float:
        from .analysis import deviation

        return deviation(new, self.curve, samples=samples, points=self.points)

    def trial(self, lg: float) -> float:
        """log(distance / aim) of the smoothed curve at log10 λ = lg (> 0: beyond the aim; inf: failed)."""
        try:
            new, per_span, u = self.smoother.solve(lg)
        except (np.linalg.LinAlgError, RuntimeError):  # a singular system: too much smoothing
            self.trials.append((lg, math.inf))
            return math.inf
        dist = float(per_span.max())
        if self.points is not None:  # the given points, followed along like the anchors
            pu, pd = _follow(new, self.points, self.pu)
            dist = max(dist, float(pd.max()))
        self.trials.append((lg, dist))
        ok = math.isfinite(dist) and dist <= self.aim
        if ok:
            self.feasible.append((self.round, lg, new))
            self.last_per_span = per_span
        if math.isfinite(dist) and self.points is not None:
            self.pu = pu
        if self.callback is not None and self.callback(len(self.trials), lg, dist) is False:
            self.cancelled = True
        return math.log(max(dist, _TINY) / self.aim) if math.isfinite(dist) else math.inf

    def boundary(self, lg: float, step: float, steps: int) -> float | None:
        """The largest log10 λ near ``lg`` whose curve keeps within the aim: bracket in steps of
        at most ``step`` decades, then a safeguarded secant (Illinois) search on the log of the
        distance, which is close to linear in log10 λ near the boundary."""
        f = self.trial(lg)
        lo = hi = None  # (log10 λ, log distance ratio) at the feasible and infeasible ends
        while not self.cancelled:
            if f <= 0:
                lo = (lg, f)
            else:
                hi = (lg, f)
            if lo is not None and hi is not None or not _LOG_MIN < lg < _LOG_MAX:
                break
            move = step
            if self.slope is not None and math.isfinite(f):  # the predicted crossing, overshot so that it brackets
                move = min(step, max(_MIN_MOVE * step, _OVERSHOOT * abs(f) / self.slope))
            lg += move if f <= 0 else -move
            f = self.trial(lg)
        if self.cancelled or lo is None:
            return None  # not even the lightest smoothing fits
        if hi is None:
            return lo[0]  # smoothing without limit stays within the aim: as fair as it gets
        f_lo, f_hi = lo[1], hi[1]  # the values the secant uses (Illinois halves a stale end's)
        side = 0
        for _ in range(steps):
            width = hi[0] - lo[0]
            if self.cancelled or width <= _LOG_RESOLUTION or lo[1] >= _CLOSE:
                break
            if math.isfinite(f_hi) and f_hi > f_lo:
                x = lo[0] + width * -f_lo / (f_hi - f_lo)
                x = min(max(x, lo[0] + _GUARD * width), hi[0] - _GUARD * width)
            else:  # the heavier end failed: halve the bracket
                x = lo[0] + 0.5 * width
            fx = self.trial(x)
            if fx <= 0:
                lo, f_lo = (x, fx), fx
                f_hi = 0.5 * f_hi if side == -1 else f_hi
                side = -1
            else:
                hi, f_hi = (x, fx), fx
                f_lo = 0.5 * f_lo if side == 1 else f_lo
                side = 1
        if math.isfinite(hi[1]) and hi[0] > lo[0] and math.isfinite(lo[1]):
            self.slope = max((hi[1] - lo[1]) / (hi[0] - lo[0]), _MIN_SLOPE)
        return lo[0]

    def run(self) -> None:
        if self.max_rounds is not None and self.max_rounds < 1:
            self.stopped = True
            return
        lg = self.boundary(0.0, _BRACKET_STEP, BISECTION_STEPS)
        weights = np.ones(self.curve.n_segments)
        for _ in range(REWEIGHT_ROUNDS):
            if lg is None or self.cancelled:
                return
            if self.max_rounds is not None and self.round + 1 >= self.max_rounds:
                self.stopped = True
                return
            self.round += 1
            weights = _reweighted(weights, self.last_per_span, self.limit)
            self.weights.append(weights)
            self.smoother.set_weights(weights)
            nxt = self.boundary(lg, _REWEIGHT_STEP, _REWEIGHT_BISECTION)
            lg = lg if nxt is None else nxt

    def _unbiased(self, cand: BSpline, lg: float, count: int) -> list[BSpline]:
        """Step 5: ``cand`` with its shrinkage taken out (the whole correction, or half of it) when
        that keeps its count of curvature extrema, then ``cand`` itself."""
        from .analysis import analyze, extrema_count

        round_ = next(r for r, x, c in self.feasible if c is cand)
        try:
            fixed = self.smoother.unbiased(cand, lg, self.weights[round_])
        except np.linalg.LinAlgError:  # pragma: no cover - the candidate's own system solved
            return [cand]
        q0, dq = cand.control_points, fixed.control_points - cand.control_points
        for fraction in _UNBIAS_FRACTIONS:
            trial = cand.with_control_points(q0 + fraction * dq)
            n = extrema_count(trial) if trial.dimension == 2 else len(analyze(trial).curvature_extrema_s)
            if n <= count:
                return [trial, cand]
        return [cand]

    def _acceptable(self, cand: BSpline) -> float | None:
        """The measured deviation of ``cand`` when it adds no inflection (nor torsion sign change) and is within δ."""
        from .analysis import analyze, inflection_count

        if cand.dimension == 2:
            if inflection_count(cand) > self.inflections0:  # no inflection added (the one rule)
                return None
        else:
            rep = analyze(cand)
            if rep.n_inflections > self.inflections0:  # no zero of kappa added
                return None
            changes = rep.n_torsion_sign_changes
            if self.torsion0 is not None and changes is not None and changes > self.torsion0:  # no torsion sign change added
                return None
        dev = self.measure(cand, _CHECK_SAMPLES)
        return dev if dev <= self.limit else None

    def outcome(self) -> AutoFairOutcome:
        from .analysis import _energy, analyze, extrema_count

        best: tuple[tuple[int, float], float, BSpline, float] | None = None
        # per round, the most smoothed feasible trials (weights differ between rounds)
        ranked = []
        for r in range(self.round + 1):
            ranked += sorted((f for f in self.feasible if f[0] == r), key=lambda f: -f[1])[:_CANDIDATES]
        counted = []  # (curvature extrema, log10 λ, curve): the cheap half of the fairness key first
        for _, lg, cand in ranked:
            count = extrema_count(cand) if cand.dimension == 2 else len(analyze(cand).curvature_extrema_s)
            if count <= self.key0[0]:
                counted.append((count, lg, cand))
        for count in sorted({c[0] for c in counted}):
            # the energy only among equal counts; sorts are stable: among equals, the ranked order
            group = [((count, _energy(cand)), lg, cand) for c, lg, cand in counted if c == count]
            group.sort(key=lambda g: g[0])
            for key, lg, cand in group:  # the fairest that is fairer than the input, adds no inflection and measures within δ
                if not key < self.key0:
                    continue
                for trial in self._unbiased(cand, lg, key[0]):
                    dev = self._acceptable(trial)
                    if dev is not None:
                        best = (key, lg, trial, dev)
                        break
                if best is not None:
                    break
            if best is not None:
                break
        tol = self.tolerance
        budget = f"stopped after max_iterations = {self.max_rounds} rounds of the search"
        if best is None:
            if self.stopped:
                return AutoFairOutcome(self.curve, 0.0, 0.0, tuple(self.trials), "max_iterations",
                                       f"{budget}; no fairer curve found within {tol:.6g} so far, the input is returned")
            if self.cancelled:
                return AutoFairOutcome(self.curve, 0.0, 0.0, tuple(self.trials), "cancelled",
                                       "cancelled before a fairer curve was found")
            return AutoFairOutcome(self.curve, 0.0, 0.0, tuple(self.trials), "constrained",
                                   f"tolerance: no fairer curve with these knots and ends stays within {tol:.6g}")
        _, lg_best, chosen, dev = best
        if self.cancelled:
            status, reason = "cancelled", "cancelled by the callback; the fairest curve found so far is returned"
        elif self.stopped:
            status = "max_iterations"
            reason = f"{budget}: the fairest curve found within the tolerance: deviation {dev:.6g} of {tol:.6g} after {len(self.trials)} trials"
        else:
            status = "converged"
            reason = f"the fairest curve found within the tolerance: deviation {dev:.6g} of {tol:.6g} after {len(self.trials)} trials"
        return AutoFairOutcome(chosen, dev, self.smoother.unit * 10.0**lg_best, tuple(self.trials), status, reason)


def _reweighted(weights: np.ndarray, per_span: np.ndarray, tolerance: float) -> np.ndarray:
    """Step 4: more smoothing on spans whose anchors kept well inside δ, less where they touch it.

    Each span's slack is the largest anchor distance over it and its ``_SPREAD`` neighbours on
    each side (a smoothing acts over a few spans); the weight is multiplied by
    (``_SLACK_TARGET`` δ / distance)², clipped to [1 / _WEIGHT_STEP, _WEIGHT_STEP], smoothed in
    log space over the same neighbourhood, and kept within _WEIGHT_RANGE of its geometric mean
    (wider ranges made the system lose digits).
    """
    d = np.maximum(per_span, 1e-4 * tolerance)
    pad = np.pad(d, _SPREAD, mode="edge")
    near = np.lib.stride_tricks.sliding_window_view(pad, 2 * _SPREAD + 1).max(axis=1)
    logw = np.log(weights) + np.clip(2.0 * np.log(_SLACK_TARGET * tolerance / near), -math.log(_WEIGHT_STEP), math.log(_WEIGHT_STEP))
    pad = np.pad(logw, _SPREAD, mode="edge")
    logw = np.lib.stride_tricks.sliding_window_view(pad, 2 * _SPREAD + 1).mean(axis=1)
    logw -= logw.mean()
    return np.exp(np.clip(logw, -math.log(_WEIGHT_RANGE), math.log(_WEIGHT_RANGE)))
