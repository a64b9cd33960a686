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

Layout: station placement in :mod:`fairspline._fair_stations`, end conditions in
:mod:`fairspline._fair_ends`, residuals and Jacobians in :mod:`fairspline._fair_model`, the
damped step and the iteration in :mod:`fairspline._fair_step`; this module checks the options
and reports.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from . import _validate
from ._fair_model import Problem, State
from ._fair_step import Iteration, levenberg_marquardt, stop_rule
from .bspline import BSpline
from .errors import InvalidInputError
from .geometry import _check_curve, default_radius_limit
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


# ---------------------------------------------------------------------- options and checks
@dataclass(frozen=True, slots=True)
class _Options:
    """The checked options of one :func:`fair` run."""

    ends: str
    samples: int
    max_iterations: int
    radius_limit: float
    tolerance: float | None
    ftol: float
    gtol: float


def _check_ends(ends: Any) -> str:
    if isinstance(ends, str) and ends.upper() in ("G0", "G1", "G2"):
        ends = ends.upper()  # the CLI spells them g0, g1, g2
    return _validate.as_choice(ends, "ends", ENDS)


def _check_options(curve: BSpline, target: Any, callback: Any, **options: Any) -> _Options:
    """Refuse bad input with a message naming the rule; the options normalized."""
    _check_curve(curve, planar="", min_degree=3, degree_reason=" (curvature must vary continuously)")
    if not curve.size() > 0:
        raise InvalidInputError("curve must have control points that are not all equal; got a single point")
    if not isinstance(target, Target):
        raise InvalidInputError(f"target must be a fairspline.targets.Target; got {type(target).__name__}")
    samples, limit, tolerance = options["samples"], options["radius_limit"], options["tolerance"]
    checked = _Options(
        ends=_check_ends(options["ends"]),
        samples=default_samples(curve) if samples is None else _validate.as_int(samples, "samples", minimum=2),
        max_iterations=_validate.as_int(options["max_iterations"], "max_iterations", minimum=0),
        radius_limit=default_radius_limit(curve) if limit is None else _validate.as_positive_float(limit, "radius_limit"),
        tolerance=None if tolerance is None else _validate.as_positive_float(tolerance, "tolerance"),
        ftol=_validate.as_positive_float(options["ftol"], "ftol", allow_zero=True),
        gtol=_validate.as_positive_float(options["gtol"], "gtol", allow_zero=True),
    )
    if callback is not None and not callable(callback):
        raise InvalidInputError(f"callback must be callable; got {type(callback).__name__}")
    return checked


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
def _record(prob: Problem, iteration: int, state: State, damping: float) -> IterationInfo:
    """The history entry of ``state``: cost and relative radius errors."""
    e = prob.errors(state)
    return IterationInfo(iteration, state.cost, float(np.sqrt(np.mean(e**2))), float(e.max()), damping)


def _result(
    prob: Problem, curve: BSpline, target: Target, ends: str, history: list, last: Iteration, verdict: tuple
) -> FairingResult:
    """The result of a run that ended at ``last`` with ``verdict`` = (status, message)."""
    final, state = history[-1], last.state
    disp = state.cp - prob.q0
    return FairingResult(
        curve=BSpline(prob.knots, state.cp, prob.p),
        status=verdict[0],
        iterations=len(history) - 1,
        history=tuple(history),
        cost=final.cost,
        rms_relative_error=final.rms_relative_error,
        max_relative_error=final.max_relative_error,
        s_bar=prob.s_bar.copy(),
        relative_errors=prob.errors(state),
        original=curve,
        max_control_point_displacement=float(np.max(np.hypot(disp[:, 0], disp[:, 1]))),
        ends=ends,
        target=target,
        message=verdict[1],
    )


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
    opts = _check_options(
        curve, target, callback, ends=ends, samples=samples, max_iterations=max_iterations,
        radius_limit=radius_limit, tolerance=tolerance, ftol=ftol, gtol=gtol,
    )
    _check_no_cusp(curve)
    prob = Problem(curve, target, opts.samples, opts.radius_limit, opts.ends, bool(resample))
    start = prob.evaluate(np.zeros(prob.nz))
    if not np.isfinite(start.cost):
        raise InvalidInputError(
            "curve must have non-zero speed |R'(t)| at every station (curvature is undefined at a cusp); got a cusp"
        )
    history: list[IterationInfo] = []
    for k, record in enumerate(levenberg_marquardt(prob, start, tolerance=opts.tolerance, gtol=opts.gtol)):
        if record.outcome in ("start", "step"):  # a new state: one more entry in the history
            history.append(_record(prob, k, record.state, record.damping))
        cancelled = record.outcome == "step" and callback is not None and callback(history[-1]) is False
        verdict = stop_rule(k, record, ftol=opts.ftol, max_iterations=opts.max_iterations, cancelled=cancelled)
        if verdict is not None:
            return _result(prob, curve, target, opts.ends, history, record, verdict)
    raise AssertionError("levenberg_marquardt ends only through stop_rule")  # pragma: no cover
