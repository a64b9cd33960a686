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
   per-span weights (all 1 at first) and the end conditions exact linear constraints.  One
   banded Cholesky factor of the normal matrix serves x, y and the constraints' Schur
   complement, so a solve is O(N) (a periodic curve's matrix wraps around: SuperLU there).
   After each solve the anchor parameters u_i move to the closest points of the new curve
   (``REPROJECTIONS`` rounds of parameter correction), so the anchor measures geometric
   distance, not parametric: the curve may slide along itself.  The jerk energy (derivative
   order ``ENERGY_ORDER`` = 3) came out fairer than the fourth derivative on rounded airfoil
   coordinates (docs/fairing.md).
2. **The largest λ within δ.**  λ is bracketed in steps of ``_BRACKET_STEP`` decades and
   bisected on log λ (``BISECTION_STEPS``); every trial's deviation is *measured*
   (:func:`fairspline.analysis.deviation`, both ways, plus the given points' distances),
   never bounded through the control points.
3. **Span reweighting** (``REWEIGHT_ROUNDS``).  A global λ is limited by the tightest place
   (an airfoil's leading edge) and leaves ripples elsewhere: each round raises the weight of
   the spans whose anchors kept well inside δ and lowers it where they touch δ
   (:func:`_reweighted`), then re-bisects λ.
4. **The fairest feasible trial.**  The most smoothed feasible trials of each round are
   ranked by (curvature extrema, ∫ (dκ/ds)² ds); a trial with more significant inflections
   than the input is skipped; the winner is checked once more on a denser sampling.

The result keeps the knots and degree, so it goes back to CAD unchanged in kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

from . import _banded
from ._numeric import basis_function_derivatives, find_spans, gauss_legendre
from .analysis import _closest_parameters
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
#: Bisection steps on log10 λ once the feasible boundary is bracketed (a factor 10**(3/2**k)).
BISECTION_STEPS = 10
#: Bracketing: log10 λ starts at 0 (data and energy terms of equal weight) and moves in steps
#: of this many decades, within [_LOG_MIN, _LOG_MAX].
_BRACKET_STEP = 3.0
_LOG_MIN, _LOG_MAX = -15.0, 30.0
#: Rounds of span reweighting (step 4) after the plain bisection, each re-bisecting the weight
#: within ±_REWEIGHT_STEP decades in _REWEIGHT_BISECTION steps.
REWEIGHT_ROUNDS = 5
_REWEIGHT_STEP = 1.0
_REWEIGHT_BISECTION = 5
#: Reweighting: neighbourhood (spans each side), the anchor distance aimed at (fraction of δ),
#: the largest change of a weight per round and the largest ratio to the geometric mean.
_SPREAD = 2
_SLACK_TARGET = 0.8
_WEIGHT_STEP = 30.0
_WEIGHT_RANGE = 1e4
#: Feasible trials ranked by fairness per round (the most smoothed ones; each costs one analyze()).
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
    trials : tuple of (log10 λ, deviation)
        Every trial, in order.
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
    """Inflections of ``curve`` by the one rule (:data:`fairspline.analysis.INFLECTION_RTOL`):
    ``analyze(curve).n_inflections``, the count the result reports and the guarantee keeps."""
    from .analysis import analyze

    return analyze(curve).n_inflections


def _design(curve: BSpline, t: np.ndarray, nu: int) -> scipy.sparse.csr_matrix:
    """Rows of the nu-th derivative of the basis at parameters t (len(t) x N, banded)."""
    knots, p, n = curve.knots, curve.degree, curve.n_control_points
    span = find_spans(knots, p, n, t)
    vals = basis_function_derivatives(knots, p, span, t, nu)[nu]
    rows = np.repeat(np.arange(t.size), p + 1)
    cols = (span[:, None] - p + np.arange(p + 1)).ravel()
    return scipy.sparse.csr_matrix((vals.ravel(), (rows, cols)), shape=(t.size, n))


def _energy_rows(curve: BSpline, nu: int) -> tuple[scipy.sparse.csr_matrix, np.ndarray]:
    """Basis rows of the nu-th derivative at Gauss–Legendre nodes, and their weights per span.

    ``D.T @ diag(w) @ D`` is the Gram matrix of the integral of N_i^(nu) N_j^(nu) dt, exact
    (degree + 1 nodes per span integrate the degree 2 (p - nu) products exactly); ``w`` has
    shape (n_segments, nodes) so that each span's share can be weighted.
    """
    x, w = gauss_legendre(curve.degree + 1)
    bp = curve.breakpoints
    lo, hi = bp[:-1], bp[1:]
    t = (lo[:, None] + (hi - lo)[:, None] * (x[None] + 1.0) / 2.0).ravel()
    wt = (hi - lo)[:, None] / 2.0 * w[None]
    return _design(curve, t, nu), wt


def _end_rows(curve: BSpline, ends: str) -> tuple[scipy.sparse.csr_matrix, np.ndarray]:
    """Linear constraints on the flattened control points (x0, y0, x1, y1, ..., or x, y, z) for ``ends``.

    The same conditions :func:`fairspline.fair` keeps: ``"G0"`` end points; ``"G1"`` end
    points and tangent directions (the normal part of R' is zero: one normal in 2D, two in
    3D); ``"G2"`` end points, R' and the normal part of R''; ``"G3"`` (3D) also
    (R' x R'') . R'3, which with the rest kept keeps the torsion; ``"fixed-control-points"``
    q_0 and q_{N-1}.  Still a second
    copy of :func:`fairspline._fair_ends.end_rows`: built from those rows (C v = C v_0) the
    right-hand sides and the near-zero basis entries differ in the last digits, and the
    bisection of :class:`_Search` turns that into different choices (31 of the 289 fingerprint
    results of scripts/fingerprint.py); merging them waits for a change allowed to move results.
    """
    n, dim = curve.n_control_points, curve.dimension
    unit = np.eye(dim)
    rows: list[scipy.sparse.csr_matrix] = []
    rhs: list[float] = []

    def add(basis_row: scipy.sparse.csr_matrix, direction: np.ndarray, value: float) -> None:
        rows.append(scipy.sparse.kron(basis_row, scipy.sparse.csr_matrix(direction[None, :])).tocsr())
        rhs.append(value)

    if ends == "fixed-control-points":
        for i in (0, n - 1):
            e = scipy.sparse.csr_matrix(([1.0], ([0], [i])), shape=(1, n))
            q = curve.control_points[i]
            for k in range(dim):
                add(e, unit[k], float(q[k]))
        return scipy.sparse.vstack(rows).tocsr(), np.array(rhs)
    a, b = curve.domain
    for t in (a, b):
        tt = np.array([t])
        d = curve.derivatives(tt, 3 if ends == "G3" else 2)[:, 0]
        b0 = _design(curve, tt, 0)
        for k in range(dim):
            add(b0, unit[k], float(d[0, k]))
        if ends in ("G1", "G2", "G3"):
            tangent = d[1] / np.linalg.norm(d[1])
            normals = [np.array([-tangent[1], tangent[0]])] if dim == 2 else list(normal_pair(tangent))
            b1 = _design(curve, tt, 1)
            if ends == "G1":
                for normal in normals:
                    add(b1, normal, 0.0)
            else:
                for k in range(dim):
                    add(b1, unit[k], float(d[1, k]))
                b2 = _design(curve, tt, 2)
                for normal in normals:
                    add(b2, normal, float(d[2] @ normal))
                if ends == "G3":  # R' and the normal part of R'' kept: (R' x R'') . R'3 keeps the torsion
                    binormal = np.cross(d[1], d[2])
                    add(_design(curve, tt, 3), binormal, float(d[3] @ binormal))
    return scipy.sparse.vstack(rows).tocsr(), np.array(rhs)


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
    unknown, so the seam stays C^(p-1)); ``weights`` scale the energy span by span (step 4).
    """

    def __init__(self, curve: BSpline, ends: str) -> None:
        self.curve = curve
        a, b = curve.domain
        n = curve.n_control_points
        self.n_free = _periodic_size(curve) or n
        # control point j is unknown j, or j mod n_free on a periodic curve
        cols = np.arange(n) % self.n_free
        self.fold = scipy.sparse.csr_matrix((np.ones(n), (np.arange(n), cols)), shape=(n, self.n_free))
        self.u0 = np.linspace(a, b, ANCHORS_PER_SPAN * curve.n_segments + 1)
        self.anchors = curve.evaluate(self.u0)
        spans = np.searchsorted(curve.breakpoints, self.u0, side="right") - 1
        self.span_of_anchor = np.clip(spans, 0, curve.n_segments - 1)
        self._energy_rows, self._energy_w = _energy_rows(curve, ENERGY_ORDER)
        self.set_weights(np.ones(curve.n_segments))
        if self.n_free < n:  # a closed curve has no ends: its seam is an interior point
            self.c_rows, self.c_rhs = scipy.sparse.csr_matrix((0, curve.dimension * self.n_free)), np.empty(0)
        else:
            self.c_rows, self.c_rhs = _end_rows(curve, ends)
        b0 = _design(curve, self.u0, 0) @ self.fold
        data_scale = float((b0.T @ b0).diagonal().mean()) / self.u0.size
        energy_scale = float(self.energy.diagonal().mean())
        # log10 λ = 0 weighs the two terms alike whatever the parametrization's units.
        self.unit = data_scale / energy_scale if energy_scale > 0 else 1.0

    def set_weights(self, weights: np.ndarray) -> None:
        """Energy weight per knot span (ones: the plain jerk energy)."""
        self.weights = weights
        wt = (self._energy_w * weights[:, None]).ravel()
        d = self._energy_rows @ self.fold
        self.energy = (d.T @ scipy.sparse.diags(wt) @ d).tocsr()

    def solve(self, log_lambda: float) -> tuple[BSpline, np.ndarray]:
        """The smoothed curve and each span's largest anchor distance (after reprojection)."""
        u = self.u0
        new = self.curve
        for _ in range(REPROJECTIONS + 1):
            new = self._solve_at(u, self.unit * 10.0**log_lambda)
            u = _closest_parameters(new, self.anchors, u, iterations=_ANCHOR_NEWTON)
        dist = np.linalg.norm(new.evaluate(u) - self.anchors, axis=1)
        per_span = np.zeros(self.curve.n_segments)
        np.maximum.at(per_span, self.span_of_anchor, dist)
        return new, per_span

    def _solve_at(self, u: np.ndarray, lam: float) -> BSpline:
        n = self.n_free
        b0 = _design(self.curve, u, 0) @ self.fold
        a = (b0.T @ b0) / u.size + lam * self.energy
        rhs = (b0.T @ self.anchors) / u.size  # (n, d): the coordinates decouple in A
        free = None
        if self.n_free == self.curve.n_control_points:
            try:
                free = _constrained_band_solve(a, rhs, self.c_rows, self.c_rhs, self.curve.degree)
            except np.linalg.LinAlgError:
                free = None  # heavy smoothing left A only semi-definite to rounding: LU below
        if free is None:  # also periodic curves, whose A wraps around and is not banded
            dim = self.curve.dimension
            a2 = scipy.sparse.kron(a, scipy.sparse.identity(dim)).tocsc()
            full = np.concatenate([rhs.ravel(), self.c_rhs])
            kkt = scipy.sparse.bmat([[a2, self.c_rows.T], [self.c_rows, None]]).tocsc() if self.c_rows.shape[0] else a2
            free = scipy.sparse.linalg.splu(kkt).solve(full)[: dim * n]
        return self.curve.with_control_points(self.fold @ free.reshape(n, self.curve.dimension))


def _constrained_band_solve(a: scipy.sparse.csr_matrix, rhs: np.ndarray, c_rows: scipy.sparse.csr_matrix,
                            c_rhs: np.ndarray, width: int) -> np.ndarray:
    """min ½ vᵀ (A ⊗ I_d) v - vᵀ rhs subject to C v = c, with A banded SPD (half-bandwidth ``width``),
    ``rhs`` of shape (n, d) (d = 2 planar, 3 space).

    One banded Cholesky factor of A (the coordinates share it) serves the right-hand side and
    the few constraint columns; the constraints enter through their k x k Schur complement
    C (A ⊗ I_d)⁻¹ Cᵀ (k <= 6 end conditions in 2D, 18 in 3D), so a solve is O(N).
    """
    n, dim = a.shape[0], rhs.shape[1]
    coo = scipy.sparse.triu(a).tocoo()
    band = _banded.to_band(coo.row, coo.col, coo.data, n, form="upper")
    assert band is not None  # no max_width: every matrix fits
    ab = band[0]
    if ab.shape[0] < width + 1:  # the same layout whatever the entries that happen to be zero
        ab = np.vstack([np.zeros((width + 1 - ab.shape[0], n)), ab])
    chol = _banded.cholesky(ab)
    v0 = _banded.cho_solve(chol, rhs).ravel()
    k = c_rows.shape[0]
    if k == 0:
        return v0
    cd = c_rows.toarray()  # (k, 2n): the end rows are few
    z = _banded.cho_solve(chol, cd.reshape(k, n, dim).transpose(1, 0, 2).reshape(n, dim * k))
    zt = z.reshape(n, k, dim).transpose(1, 0, 2).reshape(k, dim * n)  # row i: (A ⊗ I_d)⁻¹ c_i
    mu = np.linalg.solve(cd @ zt.T, cd @ v0 - c_rhs)
    return v0 - zt.T @ mu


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
        brackets and bisects λ, each further round reweights the spans and bisects again, up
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
    """Steps 2–4 of the method: bisection on the weight, span reweighting, the ranking."""

    def __init__(self, curve: BSpline, tolerance: float, ends: str, points: np.ndarray | None,
                 callback: Callable[[int, float, float], Any] | None, max_rounds: int | None = None) -> None:
        from .analysis import analyze, deviation_limit

        self.curve, self.tolerance, self.points, self.callback = curve, tolerance, points, callback
        self.limit = deviation_limit(tolerance)  # what trials must measure within
        self.smoother = _Smoother(curve, ends)
        rep0 = analyze(curve)
        self.inflections0 = rep0.n_inflections
        self.torsion0 = rep0.n_torsion_sign_changes  # None for a planar curve
        self.key0 = (len(rep0.curvature_extrema_s), float(rep0.curvature_variation_energy))
        self.trials: list[tuple[float, float]] = []
        self.feasible: list[tuple[int, float, BSpline]] = []  # (round, log10 λ, curve) within δ
        self.round = 0
        self.cancelled = False
        self.max_rounds = max_rounds
        self.stopped = False  # the round budget ended the search before the method did
        self.last_per_span = np.zeros(curve.n_segments)

    def measure(self, new: BSpline, samples: int) -> float:
        from .analysis import deviation

        return deviation(new, self.curve, samples=samples, points=self.points)

    def trial(self, lg: float) -> bool:
        try:
            new, per_span = self.smoother.solve(lg)
        except (np.linalg.LinAlgError, RuntimeError):  # a singular system (SuperLU): too much smoothing
            self.trials.append((lg, math.inf))
            return False
        dev = self.measure(new, 8)
        self.trials.append((lg, dev))
        ok = math.isfinite(dev) and dev <= self.limit
        if ok:
            self.feasible.append((self.round, lg, new))
            self.last_per_span = per_span
        if self.callback is not None and self.callback(len(self.trials), lg, dev) is False:
            self.cancelled = True
        return ok

    def boundary(self, lg: float, step: float, steps: int) -> float | None:
        """The largest feasible log10 λ near ``lg``: bracket in ``step`` decades, then bisect."""
        ok = self.trial(lg)
        direction = step if ok else -step
        while not self.cancelled and ok == (direction > 0) and _LOG_MIN < lg < _LOG_MAX:
            lg += direction
            ok = self.trial(lg)
        if self.cancelled:
            return None
        if ok and direction > 0:
            return lg  # smoothing without limit stays within δ: as fair as it gets
        lo, hi = (lg - direction, lg) if direction > 0 else (lg, lg - direction)
        if not ok and direction < 0:
            return None  # not even the lightest smoothing fits
        for _ in range(steps):
            if self.cancelled:
                break
            mid = 0.5 * (lo + hi)
            if self.trial(mid):
                lo = mid
            else:
                hi = mid
        return lo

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
            self.smoother.set_weights(weights)
            nxt = self.boundary(lg, _REWEIGHT_STEP, _REWEIGHT_BISECTION)
            lg = lg if nxt is None else nxt

    def outcome(self) -> AutoFairOutcome:
        from .analysis import analyze

        best: tuple[tuple[int, float], float, BSpline, float] | None = None
        # per round, the most smoothed feasible trials (weights differ between rounds)
        ranked = []
        for r in range(self.round + 1):
            ranked += sorted((f for f in self.feasible if f[0] == r), key=lambda f: -f[1])[:_CANDIDATES]
        for _, lg, cand in ranked:
            rep = analyze(cand)
            if rep.n_inflections > self.inflections0:  # no inflection (3D: zero of kappa) added (the one rule)
                continue
            changes = rep.n_torsion_sign_changes
            if self.torsion0 is not None and changes is not None and changes > self.torsion0:  # no torsion sign change added
                continue
            key = (len(rep.curvature_extrema_s), float(rep.curvature_variation_energy))
            if not (key < self.key0 and (best is None or key < best[0])):
                continue
            dev = self.measure(cand, _CHECK_SAMPLES)
            if dev <= self.limit:
                best = (key, lg, cand, dev)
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
