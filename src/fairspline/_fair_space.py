"""The fairing of space curves toward a curvature and torsion distribution (SPEC §5–6).

:func:`fairspline.fair` on a 3D curve comes here with a :class:`~fairspline.targets.SpaceTarget`
(a curvature target alone is one with the torsion free).  The method is the planar one's
(paper §4, Eqs. 17–20: repeated linearization and damped normal equations), with these
residuals at m stations equally spaced in arc length (re-placed on every evaluation):

* curvature, as in 2D: ``r_i = w_i (kappa_i - kappa_hat_i)``,
  ``w_i = 1 / (max(|kappa_hat_i|, 1 / radius_limit) sqrt(m))`` (kappa unsigned);
* torsion, in the bounded form (never divided by a vanishing kappa, :mod:`fairspline.space`):
  ``r_i = c_i (kappa_i**2 tau_i - kappa_i**2 tau_hat_i)`` with
  ``kappa_i**2 tau_i = det(R', R'', R''') / |R'|**6`` and
  ``c_i = sqrt(torsion_weight / m) / (k_i**2 max(|tau_hat_i|, k_i))``, k_i the curvature scale
  (the curvature target's ``max(|kappa_hat_i|, 1 / radius_limit)``, else the input's rms
  curvature).  Where kappa = k_i this is the relative torsion error sqrt(weight / m)
  (tau - tau_hat) / max(|tau_hat|, k_i); where kappa -> 0, where tau means nothing, it fades;
* a curvature the target leaves free: the one-sided ``w_i min(kappa_i - FREE_CURVATURE_FLOOR
  kappa0_i, 0)`` (kappa0 the input's), so a torsion target is not met by straightening;
* a planar target (tau_hat = 0) also: ``(R(t_i) - p) . n / (PLANE_RTOL extent sqrt(m))``, the
  distance from the plane through the ends (tau = 0 where defined is not planarity), with the
  free curvature held at ``FREE_CURVATURE_HOLD`` instead of floored.

Derivatives at fixed parameters (a, b, c = R', R'', R''', X = a x b, B_j^(k) the basis):

* d kappa / d q_j = (B''_j (X x a) - B'_j (X x b)) / (|X| |a|**3) - 3 kappa B'_j a / |a|**2
  (kappa has a kink where X = 0: where kappa counts as zero, the first term is taken as 0);
* d det / d q_j = B'_j (b x c) - B''_j (a x c) + B'''_j X, and
  d(kappa**2 tau) / d q_j = (d det / d q_j) / |a|**6 - 6 kappa**2 tau B'_j a / |a|**2;
* d kappa**2 / d q_j = 2 (B''_j (X x a) - B'_j (X x b)) / |a|**6 - 6 kappa**2 B'_j a / |a|**2.

Each station touches degree + 1 control points, so J^T J is banded (half-bandwidth
3 (degree + 1) - 1 in interleaved x, y, z) and one damped step is a banded Cholesky solve, O(N).
The end conditions are linear in the control points and are kept exactly through a Schur
complement of their few rows: ``"G0"`` the end points; ``"G1"`` also the tangent directions
(R' . n = 0 for the two normals); ``"G2"`` also R' and the normal part of R'' (the curvature
vector); ``"G3"`` also (R' x R'') . R''' (with the rest fixed, the torsion); a closed curve
keeps its repeated control points equal.  Unlike the planar fairing, the linearization holds
the stations' parameters fixed (the slide of the stations along the curve is not in J; the
cost of every trial is the re-sampled one, so a step is still accepted only if it lowers the
true cost): where the target is out of reach the iteration may settle somewhat above the
least cost.  Internal: :mod:`fairspline.fairing` reports the run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
import scipy.sparse

from . import _banded
from ._fair_step import _converged
from ._numeric import basis_function_derivatives, find_spans
from ._torsion import kappa_zero
from .bspline import BSpline
from .errors import InvalidInputError
from .geometry import ArcLength, cap_radius, curve_extent
from .space import normal_pair
from .targets import SpaceTarget

__all__ = ["SpaceProblem", "SpaceState", "run_space", "SPACE_ENDS", "FREE_CURVATURE_FLOOR", "FREE_CURVATURE_HOLD", "PLANE_RTOL"]

#: A curvature the target leaves free may change, but not fall below this fraction of the
#: input's at a station (a one-sided residual, active only there, not part of the reported
#: error): without it the cheapest way to meet a torsion target is to straighten the curve in
#: places (kappa -> 0 makes kappa**2 tau vanish whatever tau).
FREE_CURVATURE_FLOOR = 0.5
#: With a planar target (whose plane residuals already rule out that way) the free curvature is
#: instead held, this weakly against 1 for a curvature target, at the input's: the free
#: directions then have a cost, and the damped steps settle in a few iterations.
FREE_CURVATURE_HOLD = 0.1
#: A planar target's distances from its plane are measured in this fraction of the curve's
#: extent (the rms relative error 1e-2 that counts as met is then 1e-4 of the extent).
PLANE_RTOL = 1e-2
#: End conditions of a space-curve fairing.
SPACE_ENDS = ("fixed-control-points", "G0", "G1", "G2", "G3")
#: Damping trials per iteration before the run counts as stalled (each multiplies by _UP).
_TRIALS = 30
_UP, _DOWN = 4.0, 3.0
_INITIAL_DAMPING = 1e-3
#: Converged once the reported rms error is this small and an accepted step lowers the cost by
#: less than _MATCHED_DECREASE of it (the planar fairing's rule, on the error the result reports).
_MATCHED_RMS, _MATCHED_DECREASE = 1e-4, 1e-2


@dataclass(slots=True)
class SpaceState:
    """One evaluated set of control points: stations, derivatives there, residuals, cost."""

    cp: np.ndarray
    cost: float
    t: np.ndarray | None = None
    span: np.ndarray | None = None
    basis: np.ndarray | None = None  # (4, m, p + 1): orders 0..3
    d: np.ndarray | None = None  # (3, m, 3): R', R'', R'''
    kappa: np.ndarray | None = None
    k2tau: np.ndarray | None = None
    r: np.ndarray | None = None


class SpaceProblem:
    """Residuals, their Jacobian and the constrained damped step of one space-curve fairing."""

    def __init__(self, curve: BSpline, target: SpaceTarget, m: int, limit: float, ends: str, resample: bool) -> None:
        from .autofair import _periodic_size

        self.curve = curve
        self.kzero = kappa_zero(curve)
        self.knots, self.p, self.n = np.asarray(curve.knots), curve.degree, curve.n_control_points
        self.m, self.limit, self.ends, self.resample = m, limit, ends, resample
        self.target = target
        self.s_bar = np.linspace(0.0, 1.0, m)
        ct, tt = target.curvature_target, target.torsion_target
        self.kappa_hat = None if ct is None else np.asarray(ct.curvature(self.s_bar), dtype=float)
        if self.kappa_hat is not None and np.any(self.kappa_hat < 0):
            raise InvalidInputError("target must have a curvature >= 0 on a space curve (its curvature is unsigned); "
                                    f"got {float(self.kappa_hat.min()):.6g}")
        self.fixed_t = None if resample else ArcLength(curve).equal_stations(m)
        if self.kappa_hat is not None:
            scale = np.maximum(np.abs(self.kappa_hat), 1.0 / limit)
            self.w = 1.0 / (scale * math.sqrt(m))
        else:
            # the curvature left free may not collapse below FREE_CURVATURE_FLOOR of the input's
            st = self.evaluate(curve.control_points, residuals=False)
            if st.kappa is None:
                raise InvalidInputError("curve must have non-zero speed |R'(t)| at every station (curvature is undefined at a cusp); got a cusp")
            rms = float(np.sqrt(np.mean(st.kappa**2)))
            scale = np.full(m, max(rms, 1.0 / limit))
            self.kappa_hat = st.kappa.copy()
            self.w = 1.0 / (np.maximum(st.kappa, 1.0 / limit) * math.sqrt(m))
        self.curvature_free = ct is None
        self.k_scale = scale
        self.tau_hat = None if tt is None else np.asarray(tt.torsion(self.s_bar), dtype=float)
        if self.tau_hat is not None:
            self.tau_scale = np.maximum(np.abs(self.tau_hat), scale)
            self.c = math.sqrt(target.torsion_weight / m) / (scale**2 * self.tau_scale)
        self.periodic = _periodic_size(curve) is not None
        # tau = 0 wherever it is defined does not make a curve planar (planar pieces may meet in
        # different planes at zeros of kappa, where kappa**2 tau vanishes), so a planar target
        # also draws the curve to a plane: residuals (R(t_i) - p) . n / (PLANE_RTOL extent)
        self.plane: tuple[np.ndarray, np.ndarray] | None = None
        if self.tau_hat is not None and not np.any(self.tau_hat):
            self.plane = self._target_plane(curve)
            self.plane_scale = PLANE_RTOL * curve_extent(curve)
        self.rows = self._constraint_rows(curve)
        self.tangent_checks = self._tangent_checks(curve)

    def _target_plane(self, curve: BSpline) -> tuple[np.ndarray, np.ndarray]:
        """(point, unit normal) of the plane a planar target draws the curve to: the best-fit
        plane of the curve (arc-length weighted stations), turned about the chord to contain
        both end points when the ends are kept (G0 ... G3) and the curve is open."""
        t = ArcLength(curve).equal_stations(max(self.m, 201))
        pts = curve.evaluate(t)
        centre = pts.mean(axis=0)
        normal = np.linalg.svd(pts - centre, full_matrices=False)[2][-1]
        if self.ends in ("G0", "G1", "G2", "G3") and not self.periodic:
            a, b = pts[0], pts[-1]
            chord = b - a
            if np.linalg.norm(chord) > 1e-9 * curve_extent(curve):
                u = chord / np.linalg.norm(chord)
                turned = normal - u * float(normal @ u)
                if np.linalg.norm(turned) > 1e-9:
                    return a, turned / np.linalg.norm(turned)
        return centre, normal

    # ------------------------------------------------------------------ constraints
    def _basis_row(self, t: float, order: int) -> np.ndarray:
        x = np.array([t])
        span = find_spans(self.knots, self.p, self.n, x)
        ders = basis_function_derivatives(self.knots, self.p, span, x, order)[order, 0]
        row = np.zeros(self.n)
        row[int(span[0]) - self.p : int(span[0]) + 1] = ders
        return row

    def _constraint_rows(self, curve: BSpline) -> np.ndarray:
        """The end conditions (and a closed curve's wrap) as rows on the interleaved coordinates."""
        n, e = self.n, np.eye(3)
        rows: list[np.ndarray] = []

        def vec(basis: np.ndarray, direction: np.ndarray) -> np.ndarray:
            return np.kron(basis, direction)

        if self.periodic:
            p = self.p
            for j in range(p):
                for k in range(3):
                    r = np.zeros(3 * n)
                    r[3 * (n - p + j) + k], r[3 * j + k] = 1.0, -1.0
                    rows.append(r)
        elif self.ends == "fixed-control-points":
            for i in (0, n - 1):
                for k in range(3):
                    r = np.zeros(3 * n)
                    r[3 * i + k] = 1.0
                    rows.append(r)
        else:
            a, b = curve.domain
            for t in (a, b):
                d = curve.derivatives(t, 3)
                b0, b1, b2, b3 = (self._basis_row(t, k) for k in range(4))
                rows += [vec(b0, e[k]) for k in range(3)]
                if self.ends in ("G1", "G2", "G3"):
                    n1, n2 = normal_pair(d[1])
                    if self.ends == "G1":
                        rows += [vec(b1, n1), vec(b1, n2)]
                    else:
                        rows += [vec(b1, e[k]) for k in range(3)]
                        rows += [vec(b2, n1), vec(b2, n2)]
                        if self.ends == "G3":
                            rows.append(vec(b3, np.cross(d[1], d[2])))
        if not rows:
            return np.zeros((0, 3 * n))
        c = np.array(rows)
        # independent rows only (the blocks of a short curve overlap): an orthonormal basis of the row space
        _, s, vh = np.linalg.svd(c, full_matrices=False)
        rank = int(np.sum(s > s.max() * 1e-12 * max(c.shape)))
        return vh[:rank]

    def _tangent_checks(self, curve: BSpline) -> list[tuple[float, np.ndarray]]:
        if self.periodic or self.ends not in ("G1", "G2", "G3"):
            return []
        a, b = curve.domain
        return [(t, curve.derivatives(t, 1)[1]) for t in (a, b)]

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, cp: np.ndarray, residuals: bool = True) -> SpaceState:
        """Stations, derivatives, residuals and cost of the curve with control points ``cp``."""
        s = SpaceState(cp=cp, cost=math.inf)
        if not np.all(np.isfinite(cp)):
            return s
        curve = BSpline._unchecked(self.knots, cp, self.p)
        for t_end, d_end in getattr(self, "tangent_checks", []):
            if float(curve._evaluate(np.array([t_end]), 1)[0] @ d_end) <= 0:
                return s  # an end tangent turned against the input's
        try:
            t = self.fixed_t if self.fixed_t is not None else ArcLength(curve).equal_stations(self.m)
        except (InvalidInputError, FloatingPointError, ValueError):  # pragma: no cover - a degenerate trial
            return s
        span = find_spans(self.knots, self.p, self.n, t)
        basis = basis_function_derivatives(self.knots, self.p, span, t, 3)
        local = cp[span[:, None] - self.p + np.arange(self.p + 1)]  # (m, p + 1, 3)
        d = np.einsum("kij,ijd->kid", basis[1:], local)
        a, b, c = d
        sp2 = np.einsum("ij,ij->i", a, a)
        if not np.all(sp2 > 1e-20 * sp2.max()):
            return s  # a cusp at a station: no curvature
        x = np.cross(a, b)
        s.t, s.span, s.basis, s.d = t, span, basis, d
        s.kappa = np.sqrt(np.einsum("ij,ij->i", x, x)) / (sp2 * np.sqrt(sp2))
        s.k2tau = np.einsum("ij,ij->i", x, c) / (sp2 * sp2 * sp2)
        if not residuals:
            return s
        parts = []
        if self.kappa_hat is not None:
            if self.curvature_free and self.plane is None:
                parts.append(self.w * np.minimum(s.kappa - FREE_CURVATURE_FLOOR * self.kappa_hat, 0.0))
            elif self.curvature_free:
                parts.append(FREE_CURVATURE_HOLD * self.w * (s.kappa - self.kappa_hat))
            else:
                parts.append(self.w * (s.kappa - self.kappa_hat))
        if self.tau_hat is not None:
            parts.append(self.c * (s.k2tau - s.kappa**2 * self.tau_hat))
        if self.plane is not None:
            parts.append(self._plane_distance(s) / (self.plane_scale * math.sqrt(self.m)))
        s.r = np.concatenate(parts)
        cost = float(s.r @ s.r)
        s.cost = cost if math.isfinite(cost) else math.inf
        return s

    def _plane_distance(self, s: SpaceState) -> np.ndarray:
        assert self.plane is not None and s.basis is not None and s.span is not None
        local = s.cp[s.span[:, None] - self.p + np.arange(self.p + 1)]
        pos = np.einsum("ij,ijd->id", s.basis[0], local)
        return (pos - self.plane[0]) @ self.plane[1]

    def error_parts(self, s: SpaceState) -> dict[str, np.ndarray | None]:
        """The errors per station that :meth:`errors` combines, each None when the target has
        no such part: ``radius`` |rho - rho_hat| / |rho_hat| (capped radii, as
        ``Target.relative_error``), ``torsion`` |tau - tau_hat| / max(|tau_hat|, k) times
        min(kappa / k, 1)**2 (0 where tau is undefined: where the curve is nearly straight the
        torsion means little, and the error fades there as the residual does) and ``plane`` the
        distance from a planar target's plane in PLANE_RTOL of the extent."""
        assert s.kappa is not None and s.k2tau is not None
        out: dict[str, np.ndarray | None] = {"radius": None, "torsion": None, "plane": None}
        if self.kappa_hat is not None and not self.curvature_free:
            rho, rho_hat = cap_radius(np.concatenate([s.kappa, self.kappa_hat]), self.limit).reshape(2, -1)
            with np.errstate(divide="ignore", invalid="ignore"):
                out["radius"] = np.abs(rho - rho_hat) / np.abs(rho_hat)
        if self.tau_hat is not None:
            ok = s.kappa > self.kzero
            tau = np.zeros(self.m)
            tau[ok] = s.k2tau[ok] / s.kappa[ok] ** 2
            fade = np.minimum(s.kappa / self.k_scale, 1.0) ** 2
            out["torsion"] = np.where(ok, fade * np.abs(tau - self.tau_hat) / self.tau_scale, 0.0)
        if self.plane is not None:
            out["plane"] = np.abs(self._plane_distance(s)) / self.plane_scale
        return out

    def errors(self, s: SpaceState) -> np.ndarray:
        """Per station, the largest of :meth:`error_parts` (the figure fs.fair reports)."""
        err = np.zeros(self.m)
        for part in self.error_parts(s).values():
            if part is not None:
                err = np.maximum(err, part)
        return err

    def error_stats(self, s: SpaceState) -> tuple[float, float]:
        if not math.isfinite(s.cost):
            return math.inf, math.inf
        e = self.errors(s)
        return float(np.sqrt(np.mean(e * e))), float(e.max())

    # ------------------------------------------------------------------ linearization
    def local_jacobian(self, s: SpaceState) -> np.ndarray:
        """d r / d q_j for each residual's degree + 1 control points, (rows, p + 1, 3)."""
        assert s.d is not None and s.basis is not None and s.kappa is not None and s.k2tau is not None
        a, b, c = s.d
        b1, b2, b3 = s.basis[1][:, :, None], s.basis[2][:, :, None], s.basis[3][:, :, None]
        sp2 = np.einsum("ij,ij->i", a, a)[:, None, None]
        x = np.cross(a, b)
        nx = np.sqrt(np.einsum("ij,ij->i", x, x))[:, None, None]
        xa, xb = np.cross(x, a)[:, None, :], np.cross(x, b)[:, None, :]
        dx2 = 2.0 * (b2 * xa - b1 * xb)  # d |X|^2 / d q_j
        aa = a[:, None, :]
        kappa = s.kappa[:, None, None]
        out = []
        if self.kappa_hat is not None:
            # |X| has a kink at X = 0, and where kappa counts as zero the direction of X is
            # rounding: there the derivative taken is 0 (a subgradient), never a division by it
            live = (s.kappa > self.kzero)[:, None, None]
            dk = np.where(live, 0.5 * dx2 / (np.where(live, nx, 1.0) * sp2 * np.sqrt(sp2)), 0.0) - 3.0 * kappa * b1 * aa / sp2
            if self.curvature_free and self.plane is None:
                out.append(np.where(s.kappa < FREE_CURVATURE_FLOOR * self.kappa_hat, self.w, 0.0)[:, None, None] * dk)
            elif self.curvature_free:
                out.append(FREE_CURVATURE_HOLD * self.w[:, None, None] * dk)
            else:
                out.append(self.w[:, None, None] * dk)
        if self.tau_hat is not None:
            ddet = b1 * np.cross(b, c)[:, None, :] - b2 * np.cross(a, c)[:, None, :] + b3 * x[:, None, :]
            sp6 = sp2 * sp2 * sp2
            k2t = s.k2tau[:, None, None]
            dk2t = ddet / sp6 - 6.0 * k2t * b1 * aa / sp2
            dk2 = dx2 / sp6 - 6.0 * kappa**2 * b1 * aa / sp2
            out.append(self.c[:, None, None] * (dk2t - self.tau_hat[:, None, None] * dk2))
        if self.plane is not None:
            b0 = s.basis[0][:, :, None]
            out.append(b0 * self.plane[1][None, None, :] / (self.plane_scale * math.sqrt(self.m)))
        return np.concatenate(out)

    def normal_equations(self, s: SpaceState) -> tuple[np.ndarray, np.ndarray, float]:
        """(upper band of J^T J, J^T r, mean diagonal) on the interleaved coordinates."""
        assert s.span is not None and s.r is not None
        jl = self.local_jacobian(s)
        reps = jl.shape[0] // self.m
        first = np.tile(s.span - self.p, reps)
        k = 3 * (self.p + 1)
        v = jl.reshape(-1, k)
        cols = 3 * first[:, None] + np.arange(k)[None, :]
        rows = v.shape[0]
        jac = scipy.sparse.csr_matrix((v.ravel(), cols.ravel(), np.arange(0, rows * k + 1, k)), shape=(rows, 3 * self.n))
        g = jac.T @ s.r
        ata = scipy.sparse.triu(jac.T @ jac).tocoo()
        u = k - 1
        band = _banded.to_band(ata.row, ata.col, ata.data, 3 * self.n, form="upper")
        assert band is not None
        ab = band[0]
        if ab.shape[0] < u + 1:  # the same layout whatever entries happen to be zero
            ab = np.vstack([np.zeros((u + 1 - ab.shape[0], ab.shape[1])), ab])
        diag = ab[-1]
        return ab, g, float(diag.mean()) if diag.size else 1.0

    def step(self, ab: np.ndarray, g: np.ndarray, damping: float, scale: float) -> np.ndarray:
        """min 1/2 dz^T (A + damping scale I) dz + g^T dz subject to C dz = 0 (banded Cholesky + Schur)."""
        a = ab.copy()
        a[-1] += damping * scale
        c = self.rows
        x = _banded.solveh_columns(a, np.column_stack([g, c.T]) if c.shape[0] else g[:, None])
        dz = -x[:, 0]
        if c.shape[0]:
            z = x[:, 1:]
            mu = np.linalg.solve(c @ z, c @ dz)
            dz = dz - z @ mu
        return dz - c.T @ (c @ dz) if c.shape[0] else dz  # the rows are orthonormal: rounding off them removed


def run_space(prob: SpaceProblem, *, max_iterations: int, ftol: float, gtol: float,
              callback: Callable[[tuple], Any] | None, hull: tuple[np.ndarray, float] | None = None
              ) -> tuple[SpaceState, list[tuple], tuple[str, str]]:
    """Damped Gauss–Newton (Levenberg–Marquardt) from the input: (final state, history, verdict).

    ``history`` holds (iteration, cost, rms, max, damping) per accepted state, entry 0 the
    input; ``callback(entry)`` returning False cancels.  ``hull`` = (q0, slack) keeps every
    control point within ``slack`` of q0 (a trial beyond it is rejected).
    """
    state = prob.evaluate(prob.curve.control_points.copy())
    if not math.isfinite(state.cost):
        raise InvalidInputError("curve must have non-zero speed |R'(t)| at every station (curvature is undefined at a cusp); got a cusp")
    damping = _INITIAL_DAMPING
    history = [(0, state.cost, *prob.error_stats(state), damping)]
    if max_iterations == 0:
        return state, history, ("max_iterations", "max_iterations = 0: the input is returned")
    for it in range(1, max_iterations + 1):
        ab, g, scale = prob.normal_equations(state)
        gnorm = float(np.linalg.norm(g))
        if gnorm <= gtol * max(math.sqrt(scale) * math.sqrt(state.cost), np.finfo(float).tiny) or state.cost == 0.0:
            return state, history, ("converged", f"the gradient vanished after {it - 1} iterations")
        accepted = None
        for _ in range(_TRIALS):
            try:
                dz = prob.step(ab, g, damping, scale)
            except np.linalg.LinAlgError:
                damping *= _UP
                continue
            cp = state.cp + dz.reshape(-1, 3)
            if hull is not None and np.max(np.linalg.norm(cp - hull[0], axis=1)) > hull[1]:
                damping *= _UP
                continue
            trial = prob.evaluate(cp)
            if trial.cost < state.cost:
                accepted = trial
                damping = max(damping / _DOWN, 1e-12)
                break
            damping *= _UP
        if accepted is None:
            return state, history, ("stalled", f"no damped step lowered the cost after {it - 1} iterations")
        old, state = state.cost, accepted
        entry = (it, state.cost, *prob.error_stats(state), damping)
        history.append(entry)
        if callback is not None and callback(entry) is False:
            return state, history, ("cancelled", f"cancelled by the callback after {it} iterations")
        why = _converged(state.cost, old, ftol)
        if why is None and entry[2] <= _MATCHED_RMS and old - state.cost <= _MATCHED_DECREASE * old:
            # the target's own error is met (a free curvature's loose hold may still be settling)
            why = f"the target is matched (rms relative error {entry[2]:.2g} <= {_MATCHED_RMS:g}) and the cost falls only slowly"
        if why is not None:
            return state, history, ("converged", f"{why}, after {it} iterations")
    return state, history, ("max_iterations", f"stopped after max_iterations = {max_iterations} iterations")
