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
* Curves of many segments (``multilevel``, from :data:`COARSE_MIN_SEGMENTS` on) start from
  the fair of a coarser curve (every eighth breakpoint): its displacement, carried over
  exactly, brings the long bends of the whole curve, which the damped step resolves only
  slowly on the fine curve (:mod:`fairspline._fair_coarse`).  On a noisy curve (a large
  residual: the cost is mostly fine-scale noise the target does not have) the coarse fit
  drops the noise, and the faired coarse curve itself is the better start; the damped
  Gauss–Newton step alone crawls there (measured: a 4,000-segment spiral through points with
  noise 0.02 on a radius of 60, faired toward a linear curvature fit, 100 iterations from a
  cost of 1e5 to 2.7; from the coarse start 9 iterations to 0.19).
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

import math
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import numpy as np

from . import _validate
from ._fair_coarse import COARSE_MIN_SEGMENTS, coarse_curve, coarse_knots, fine_displacement, represents
from ._fair_model import Problem, State
from ._fair_step import INITIAL_DAMPING, Iteration, levenberg_marquardt, stop_rule
from ._jsonable import jsonable
from .analysis import deviation, deviation_limit
from .bspline import BSpline
from .errors import InvalidInputError
from .geometry import default_radius_limit
from .targets import SpaceTarget, Target

__all__ = [
    "fair",
    "FairingResult",
    "IterationInfo",
    "ENDS",
    "DEFAULT_MAX_ITERATIONS",
    "COARSE_MIN_SEGMENTS",
    "DEFAULT_FTOL",
    "DEFAULT_GTOL",
    "DEFAULT_ENDS",
    "DEFAULT_TARGET_RTOL",
    "default_samples",
    "measured_deviation",
    "space_target_errors",
]

ENDS = ("fixed-control-points", "G0", "G1", "G2", "G3")
#: The end condition when none is given: the end points stay (the paper's fixed end control
#: points let the ends and the perimeter drift with floating knots).
DEFAULT_ENDS = "G0"
#: The target counts as met when the rms relative radius error is at most this (1 %: a radius
#: difference a designer does not see in a comb).
DEFAULT_TARGET_RTOL = 1e-2
#: Bisection steps for the scale-back under a tolerance (a factor of 2**-12 of the change).
_BLEND_STEPS = 12

#: The second run keeps control points within this fraction of the remaining slack, so that
#: rounding in the deviation measure never tips the total over the tolerance.
_SLACK_SAFETY = 0.999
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
        ``"running"`` while iterating; ``"coarse"`` for the start taken from the fair of a
        coarser curve (``multilevel``).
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
    """The outcome of :func:`fair`: the curve, what stopped the run, and what changed.

    Attributes
    ----------
    curve : BSpline
        The modified curve (same knots and degree as the input).
    status : str
        ``"converged"`` only when the target is met: the rms relative radius error is at most
        ``target_rtol`` (finite), or, with no target, the search for the fairest curve within
        the tolerance finished.  ``"constrained"``: the ends, the tolerance or an unreachable
        target stopped it (``reason`` says which).  ``"max_iterations"``, ``"stalled"`` (no step
        lowered the cost however strongly damped) or ``"cancelled"`` (the callback returned
        False).
    reason : str
        Why the run ended, in words (``message`` is the same text).
    iterations : int
        Outer iterations performed (the coarse-to-fine start counts as one; see
        ``coarse_iterations``).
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
        :func:`fairspline.analysis.deviation`) and from the given points, if any (curve units).
    original : BSpline
        The input curve.
    max_control_point_displacement : float
        The largest control-point move.
    ends : str
    target : Target
        The target followed; with automatic fairing, the distribution the fairest curve found
        has (curvature space), so it can be applied to other curves.
    tolerance : float or None
        The deviation bound the run honoured (curve units).
    automatic : bool
        True for automatic fairing (no target given).
    coarse_iterations : int
        Iterations run on coarser curves for the coarse-to-fine start (``multilevel``; 0 when
        the curve was faired directly).
    perimeter_before, perimeter_after : float
    extrema_before, extrema_after, inflections_before, inflections_after : int
        Interior curvature extrema and inflections of the input and of the result
        (:func:`fairspline.analyze`); computed on first access.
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
    reason: str
    tolerance: float | None = None
    automatic: bool = False
    coarse_iterations: int = 0
    points: np.ndarray | None = field(default=None, repr=False)
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def message(self) -> str:
        """:attr:`reason`, then ``"; warning: ..."`` when the result is worse than the input on
        a measure :attr:`summary` reports (:attr:`warnings`)."""
        return self.reason + ("; warning: " + "; ".join(self.warnings) if self.warnings else "")

    @property
    def warnings(self) -> tuple[str, ...]:
        """What the result made worse than the input, in words; empty when nothing.

        One entry each for inflections added (on a space curve: zeros of kappa), curvature
        extrema added, and, with a target, an rms or max relative radius error above the
        input's, e.g. ``"1 inflection added (0 -> 1)"``.  :attr:`message`, :attr:`summary`
        and the summary line of ``fairspline fair`` carry them; the result is returned all the
        same (a target may ask for a shape the ends or knots cannot give, see ``reason``).
        """
        if "warnings" not in self._cache:
            self._cache["warnings"] = tuple(_worse(self))
        return self._cache["warnings"]

    @property
    def summary(self) -> str:
        """One line: status and iterations, the rms and max relative radius error (from the
        input's), curvature extrema and inflections before and after, then any :attr:`warnings`."""
        space = self.curve.dimension == 3
        zeros = "zeros of kappa" if space else "inflections"
        if self.automatic:
            line = f"{self.status} after {self.iterations} trials"
        else:
            line = (f"{self.status} after {self.iterations} iterations, rms relative radius "
                    f"{'and torsion ' if space else ''}error "
                    f"{_percent(self.rms_relative_error)} (from {_percent(self.initial.rms_relative_error)}), "
                    f"max {_percent(self.max_relative_error)}")
        line += (f", curvature extrema {self.extrema_before} -> {self.extrema_after}, "
                 f"{zeros} {self.inflections_before} -> {self.inflections_after}")
        return line + ("; warning: " + "; ".join(self.warnings) if self.warnings else "")

    @property
    def max_deviation(self) -> float:
        if "deviation" not in self._cache:
            moved = self.max_control_point_displacement > 0
            self._cache["deviation"] = measured_deviation(self.curve, self.original, self.points) if moved else 0.0
        return self._cache["deviation"]

    def _analysis(self, which: str) -> Any:
        if which not in self._cache:
            from .analysis import analyze

            self._cache[which] = analyze(self.original if which == "before" else self.curve)
        return self._cache[which]

    @property
    def perimeter_before(self) -> float:
        return float(self._analysis("before").perimeter)

    @property
    def perimeter_after(self) -> float:
        return float(self._analysis("after").perimeter)

    @property
    def extrema_before(self) -> int:
        return int(self._analysis("before").curvature_extrema_s.size)

    @property
    def extrema_after(self) -> int:
        return int(self._analysis("after").curvature_extrema_s.size)

    @property
    def inflections_before(self) -> int:
        return int(self._analysis("before").inflections_s.size)

    @property
    def inflections_after(self) -> int:
        return int(self._analysis("after").inflections_s.size)

    @property
    def converged(self) -> bool:
        return self.status == "converged"

    @property
    def initial(self) -> IterationInfo:
        return self.history[0]

    def to_dict(self) -> dict:
        """The report of the run as plain JSON values (NaN becomes None); the curve is not included."""
        return jsonable({
            "status": self.status,
            "reason": self.reason,
            "automatic": self.automatic,
            "iterations": self.iterations,
            "ends": self.ends,
            "tolerance": self.tolerance,
            "target_space": self.target.space,
            "rms_relative_error": self.rms_relative_error,
            "max_relative_error": self.max_relative_error,
            "initial_rms_relative_error": self.initial.rms_relative_error,
            "max_deviation": self.max_deviation,
            "max_control_point_displacement": self.max_control_point_displacement,
            "perimeter_before": self.perimeter_before,
            "perimeter_after": self.perimeter_after,
            "extrema_before": self.extrema_before,
            "extrema_after": self.extrema_after,
            "inflections_before": self.inflections_before,
            "inflections_after": self.inflections_after,
            "warnings": list(self.warnings),
        })

    def _repr_png_(self) -> bytes | None:
        """A small figure for notebooks (Jupyter, VS Code): the curve with its curvature comb
        and curvature graph (:func:`fairspline.plot.repr_png`); None without matplotlib."""
        from ._display import png

        return png(self)

    def __repr__(self) -> str:
        return (
            f"<FairingResult status={self.status!r}, iterations={self.iterations}, "
            f"rms_relative_error={self.rms_relative_error:.3g} (initial {self.initial.rms_relative_error:.3g})>"
        )


def _percent(x: float) -> str:
    """A relative error as a percentage: 0.001%, 486%, 4.6e+305% or inf%."""
    if not math.isfinite(x):
        return f"{x}%"
    return f"{x:.3%}" if abs(x) < 1e4 else f"{100 * x:.3g}%"


def _worse(res: FairingResult) -> list[str]:
    """The entries of :attr:`FairingResult.warnings`."""
    out = []
    zeros = ("zero of kappa", "zeros of kappa") if res.curve.dimension == 3 else ("inflection", "inflections")
    for before, after, (one, many) in ((res.inflections_before, res.inflections_after, zeros),
                                       (res.extrema_before, res.extrema_after, ("curvature extremum", "curvature extrema"))):
        if after > before:
            out.append(f"{after - before} {one if after - before == 1 else many} added ({before} -> {after})")
    error = "relative radius and torsion error" if res.curve.dimension == 3 else "relative radius error"
    if not res.automatic:
        for what, first, last in (("rms", res.initial.rms_relative_error, res.rms_relative_error),
                                  ("max", res.initial.max_relative_error, res.max_relative_error)):
            if last > first * (1 + 1e-9):
                out.append(f"{what} {error} rose ({_percent(first)} -> {_percent(last)})")
    return out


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
    target_rtol: float
    resample: bool = True
    multilevel: bool = True


def _check_ends(ends: Any, dimension: int = 2) -> str:
    if isinstance(ends, str) and ends.upper() in ("G0", "G1", "G2", "G3"):
        ends = ends.upper()  # the CLI spells them g0, g1, g2, g3
    ends = _validate.as_choice(ends, "ends", ENDS)
    if ends == "G3" and dimension != 3:
        raise InvalidInputError("ends must be one of 'fixed-control-points', 'G0', 'G1', 'G2' for a planar curve "
                                "(G3 adds the torsion of a space curve); got 'G3'")
    return ends


def _check_options(curve: BSpline, target: Any, callback: Any, **options: Any) -> _Options:
    """Refuse bad input with a message naming the rule; the options normalized."""
    _validate.check_curve(curve, min_degree=3, degree_reason=" (curvature must vary continuously)")
    if not curve.size() > 0:
        raise InvalidInputError("curve must have control points that are not all equal; got a single point")
    if target is not None and not isinstance(target, (Target, SpaceTarget)):
        what = repr(target) if isinstance(target, str) else type(target).__name__
        raise InvalidInputError(f"target must be a fairspline.targets.Target, 'auto' or None (or a targets.SpaceTarget for a space curve); got {what}")
    if curve.dimension == 2 and (isinstance(target, SpaceTarget) or (isinstance(target, Target) and target.space == "torsion")):
        raise InvalidInputError("target must be a curvature or radius target for a planar curve "
                                "(torsion targets are for space curves, dimension 3); got a torsion target")
    samples, limit, tolerance = options["samples"], options["radius_limit"], options["tolerance"]
    checked = _Options(
        ends=_check_ends(options["ends"], curve.dimension),
        samples=default_samples(curve) if samples is None else _validate.as_samples(samples),
        max_iterations=_validate.as_int(options["max_iterations"], "max_iterations", minimum=0),
        radius_limit=default_radius_limit(curve) if limit is None else _validate.as_positive_float(limit, "radius_limit"),
        tolerance=None if tolerance is None else _validate.as_positive_float(tolerance, "tolerance"),
        ftol=_validate.as_positive_float(options["ftol"], "ftol", allow_zero=True),
        gtol=_validate.as_positive_float(options["gtol"], "gtol", allow_zero=True),
        target_rtol=_validate.as_positive_float(options["target_rtol"], "target_rtol"),
        resample=bool(options["resample"]),
        multilevel=bool(options["multilevel"]),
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
    speed = np.hypot(d1[:, 0], d1[:, 1]) if d1.shape[1] == 2 else np.linalg.norm(d1, axis=1)
    if not speed.min() > 1e-10 * speed.max():
        raise InvalidInputError(
            f"curve must have non-zero speed |R'(t)| everywhere (curvature is undefined at a cusp); "
            f"got a cusp near t = {t[int(np.argmin(speed))]:.6g}"
        )


# ---------------------------------------------------------------------- driver
@dataclass(frozen=True, slots=True)
class _Run:
    """One Levenberg–Marquardt run: its problem, history, last record and (status, reason)."""

    prob: Problem
    history: list
    last: Iteration
    verdict: tuple[str, str]
    coarse_iterations: int = 0

    @property
    def curve(self) -> BSpline:
        return BSpline(self.prob.knots, self.last.state.cp, self.prob.p)


def _record(prob: Problem, iteration: int, state: State, damping: float, status: str = "running") -> IterationInfo:
    """The history entry of ``state``: cost and relative radius errors."""
    rms, worst = prob.error_stats(state)
    return IterationInfo(iteration, state.cost, rms, worst, damping, status=status)


def _begin(curve: BSpline, target: Target, opts: _Options) -> tuple[Problem, State]:
    """The problem of ``curve`` and its evaluated start (refused if a station has no curvature)."""
    prob = Problem(curve, target, opts.samples, opts.radius_limit, opts.ends, opts.resample)
    start = prob.evaluate(np.zeros(prob.nz))
    if not np.isfinite(start.cost):
        raise InvalidInputError(
            "curve must have non-zero speed |R'(t)| at every station (curvature is undefined at a cusp); got a cusp"
        )
    return prob, start


def _run(curve: BSpline, target: Target, opts: _Options, callback: Any, *, hull_slack: float | None,
         first_iteration: int = 0, max_iterations: int | None = None,
         begun: tuple[Problem, State] | None = None) -> _Run:
    """Iterate from ``curve`` until :func:`stop_rule` ends it; ``hull_slack`` (curve units) bounds
    every control point's move from ``curve`` (``begun``: the problem and start :func:`_begin`
    already made)."""
    prob, start = _begin(curve, target, opts) if begun is None else begun
    limit = opts.max_iterations if max_iterations is None else max_iterations
    history: list[IterationInfo] = []
    coarse = _coarse_start(curve, target, opts, prob, start) if hull_slack is None and limit > 0 else None
    skip, note, used, damping = 0, "", 0, None
    if coarse is not None:  # entry 1: the coarse-to-fine start, one outer iteration
        state, damping, used, segments = coarse
        history.append(_record(prob, first_iteration, start, INITIAL_DAMPING))
        history.append(_record(prob, first_iteration + 1, state, damping, status="coarse"))
        note = f"; started from the fair of a {segments}-segment curve ({used} iterations there)"
        record = Iteration(state, damping, start.cost, "step")
        cancelled = callback is not None and callback(history[-1]) is False
        # (no ftol test here: a coarse start that barely lowers the cost says nothing of the fine iteration)
        verdict = stop_rule(1, record, ftol=0.0, max_iterations=limit, cancelled=cancelled)
        if verdict is not None:
            return _Run(prob, history, record, (verdict[0], verdict[1] + note), used)
        start, skip = state, 1
    lm = levenberg_marquardt(prob, start, hull_slack=hull_slack, gtol=opts.gtol, damping=damping)
    for k, record in enumerate(lm):
        if k == 0 and skip:  # the coarse start, already recorded
            continue
        if record.outcome in ("start", "step"):  # a new state: one more entry in the history
            history.append(_record(prob, first_iteration + k + skip, record.state, record.damping))
        cancelled = record.outcome == "step" and callback is not None and callback(history[-1]) is False
        verdict = stop_rule(k + skip, record, ftol=opts.ftol, max_iterations=limit, cancelled=cancelled)
        if verdict is not None:
            return _Run(prob, history, record, (verdict[0], verdict[1] + note), used)
    raise AssertionError("levenberg_marquardt ends only through stop_rule")  # pragma: no cover


def _coarse_start(curve: BSpline, target: Target, opts: _Options, prob: Problem,
                  start: State) -> tuple[State, float, int, int] | None:
    """The coarse-to-fine start (:mod:`fairspline._fair_coarse`) when it applies and lowers the
    cost: (state, damping, iterations on the coarse levels, coarse segments), else None.

    The coarse curve has the same R, R', R'' at both ends, so it is faired with the same end
    condition (the paper's fixed end control points become its clamped end points: G0), and
    every coarse displacement keeps the fine curve's end conditions; the fine start is its
    projection onto them (exact but for rounding).  Of the two fine starts, the coarse
    displacement added to the fine curve (which keeps the fine curve's own detail) and the
    faired coarse curve itself (which drops it), the one of lower cost is taken.  Measured: the
    second, 6 to 600 times lower on clean and noisy spirals of 500 to 4,000 segments and 10^4
    times on airfoils resampled to 500–800 points, where the first raised the cost.
    """
    if not (opts.multilevel and opts.resample and curve.n_segments >= COARSE_MIN_SEGMENTS):
        return None
    fitted = coarse_curve(curve, coarse_knots(curve))
    ends = "G0" if opts.ends == "fixed-control-points" else opts.ends
    coarse_opts = replace(opts, samples=default_samples(fitted), ends=ends, tolerance=None)
    try:
        begun = _begin(fitted, target, coarse_opts)
    except InvalidInputError:  # pragma: no cover - the fit of a curve without cusps has none
        return None
    if not represents(begun[1].cost, start.cost):  # the coarse space misses what the target asks for
        return None
    run = _run(fitted, target, coarse_opts, None, hull_slack=None, begun=begun)
    faired = run.curve
    # two fine starts: the coarse displacement carried over (the fine curve keeps its own detail)
    # and the faired coarse curve itself (the detail dropped: noise the target does not want)
    carried = fine_displacement(curve, lambda t: faired._evaluate(t) - fitted._evaluate(t))
    itself = fine_displacement(curve, lambda t: faired._evaluate(t) - curve._evaluate(t))
    states = [prob.evaluate(prob.constraints.apply_t(d.ravel())) for d in (carried, itself)]
    state = min(states, key=lambda s: s.cost if np.isfinite(s.cost) else np.inf)
    if not state.cost < start.cost:  # never worse than the input: the coarse start is dropped
        return None
    used = run.history[-1].iteration + run.coarse_iterations
    return state, run.history[-1].damping, used, fitted.n_segments


def _honest(verdict: tuple[str, str], rms: float, opts: _Options) -> tuple[str, str]:
    """``"converged"`` only when the target is met: finite rms error within ``target_rtol``."""
    status, reason = verdict
    met = math.isfinite(rms) and rms <= opts.target_rtol
    if status == "converged" and not met:
        what = "infinite or undefined" if not math.isfinite(rms) else f"{rms:.3g} (above target_rtol = {opts.target_rtol:g})"
        ends = {"G2": "; G2 ends keep the end curvature", "G1": "; G1 ends keep the end derivatives (tangents)",
                "fixed-control-points": "; the paper's fixed end control points"}.get(opts.ends, "")
        return "constrained", (f"the target is out of reach with these knots and ends{ends}: the iteration "
                               f"settled ({reason}) at an rms relative radius error of {what}")
    return status, reason


def _finish(run: _Run, curve: BSpline, target: Target, opts: _Options, points: np.ndarray | None, *,
            history: list | None = None, verdict: tuple[str, str] | None = None,
            deviation: float | None = None, automatic: bool = False) -> FairingResult:
    """The result of ``run`` (with the history and verdict given, when several runs made it)."""
    hist = run.history if history is None else history
    final, state = hist[-1], run.last.state
    status, reason = _honest(run.verdict if verdict is None else verdict, final.rms_relative_error, opts)
    disp = state.cp - curve.control_points
    result = FairingResult(
        curve=run.curve,
        status=status,
        iterations=hist[-1].iteration,
        history=tuple(hist),
        cost=final.cost,
        rms_relative_error=final.rms_relative_error,
        max_relative_error=final.max_relative_error,
        s_bar=run.prob.s_bar.copy(),
        relative_errors=run.prob.errors(state),
        original=curve,
        max_control_point_displacement=float(np.max(np.hypot(disp[:, 0], disp[:, 1]))),
        ends=opts.ends,
        target=target,
        reason=reason,
        tolerance=opts.tolerance,
        automatic=automatic,
        coarse_iterations=run.coarse_iterations,
        points=points,
    )
    if deviation is not None:
        result._cache["deviation"] = deviation
    return result


# ---------------------------------------------------------------------- within a tolerance
# Both ways of fairing within ``tolerance`` (a measured curve-to-curve distance) live here:
# without a target, the automatic fairing of :mod:`fairspline.autofair`; with one, the
# scale-back below, whose second run bounds each control point's move by a *hull slack*.
# Both keep the measured deviation within analysis.deviation_limit(tolerance).
def measured_deviation(curve: BSpline, original: BSpline, points: np.ndarray | None = None, *, samples: int = 8) -> float:
    """Hausdorff distance between ``curve`` and ``original``, or from ``points`` to ``curve`` if larger.

    What ``tolerance=`` bounds: measured (:func:`fairspline.analysis.deviation`, ``samples``
    per knot span, refined by Newton's method), never estimated through control-point moves.
    """
    return deviation(curve, original, samples=samples, points=points)


def _scale_back(curve: BSpline, q1: np.ndarray, points: np.ndarray | None, limit: float) -> tuple[float, float]:
    """The largest alpha (bisected, _BLEND_STEPS steps) whose Q(alpha) = Q_0 + alpha (Q_1 - Q_0)
    measures within ``limit`` of ``curve``, and that deviation."""
    q0 = curve.control_points
    lo, hi, dev_lo = 0.0, 1.0, 0.0
    for _ in range(_BLEND_STEPS):
        mid = 0.5 * (lo + hi)
        dev = measured_deviation(curve.with_control_points(q0 + mid * (q1 - q0)), curve, points)
        if dev <= limit:
            lo, dev_lo = mid, dev
        else:
            hi = mid
    return lo, dev_lo


def unconstrained_share(max_iterations: int) -> int:
    """The iterations the unconstrained run of a fairing within a tolerance may use: half the
    budget, rounded up (the rest is for the run within the slack)."""
    return (max_iterations + 1) // 2


def _whole_budget(verdict: tuple[str, str], opts: _Options, rest: int) -> tuple[str, str]:
    """The verdict of the run within the slack, its iteration limit said as the whole budget."""
    status, reason = verdict
    if status == "max_iterations":
        reason = f"stopped after max_iterations = {opts.max_iterations} (the last {rest} within the tolerance's slack)"
    return status, reason


def _fair_within_tolerance(curve: BSpline, target: Target, opts: _Options, points: np.ndarray | None,
                           callback: Any, first: _Run) -> FairingResult:
    """``first`` (the unconstrained modification, Eqs. 17–20, on half the iteration budget:
    :func:`unconstrained_share`) if it is within the tolerance -- continued within the slack
    left when it stopped on its share; otherwise scale back, then fair within the slack on the
    rest of the budget.

    Q(α) = Q_0 + α (Q_1 - Q_0) for the largest α whose measured deviation is within the
    tolerance (bisection), then a second run from Q(α) with every control point kept within
    the remaining slack δ - dev(Q(α)) (the hull slack): by the convex hull property the curve
    moves at most that far, so the total stays within δ.
    """
    assert opts.tolerance is not None
    limit = deviation_limit(opts.tolerance)
    dev_first = measured_deviation(first.curve, curve, points)
    used = len(first.history) - 1
    rest = max(opts.max_iterations - used, 0)
    if dev_first <= limit:
        if first.verdict[0] != "max_iterations" or rest == 0:
            return _finish(first, curve, target, opts, points, deviation=dev_first)
        # within the tolerance when its share of the budget ran out: the rest within the slack left
        more = _run(first.curve, target, opts, callback, hull_slack=(limit - dev_first) * _SLACK_SAFETY,
                    first_iteration=used, max_iterations=rest)
        return _finish(more, curve, target, opts, points, history=first.history + more.history[1:],
                       verdict=_whole_budget(more.verdict, opts, rest), deviation=measured_deviation(more.curve, curve, points))
    q0, q1 = curve.control_points, first.curve.control_points
    lo, dev_lo = _scale_back(curve, q1, points, limit)
    second = _run(curve.with_control_points(q0 + lo * (q1 - q0)), target, opts, callback,
                  hull_slack=(limit - dev_lo) * _SLACK_SAFETY, first_iteration=used, max_iterations=rest)
    if second.history[0].cost > first.history[0].cost:
        # the straight way back crossed a ridge of the cost: start from the input instead, every
        # control point within the tolerance (never worse than the input)
        lo, dev_lo = 0.0, 0.0
        second = _run(curve, target, opts, callback, hull_slack=limit * _SLACK_SAFETY, first_iteration=used,
                      max_iterations=rest)
    history = first.history[:1] + second.history  # the input, then the scaled-back start and its steps
    final_dev = measured_deviation(second.curve, curve, points)
    status, reason = _whole_budget(second.verdict, opts, rest)
    if status in ("converged", "stalled", "max_iterations") and not (
        math.isfinite(history[-1].rms_relative_error) and history[-1].rms_relative_error <= opts.target_rtol
    ):
        status = "constrained"
        then = (f"the unconstrained run used the whole budget (max_iterations = {opts.max_iterations})" if rest == 0
                else f"faired within the remaining slack ({reason})")
        reason = (f"tolerance: the unconstrained result moved {dev_first:.6g} "
                  f"(more than tolerance = {opts.tolerance:.6g}); the change was scaled back to {lo:.3g} of it and "
                  f"{then}, ending at a deviation of {final_dev:.6g}")
    return _finish(second, curve, target, opts, points, history=history, verdict=(status, reason), deviation=final_dev)


def _fair_auto(curve: BSpline, opts: _Options, points: np.ndarray | None, callback: Any) -> FairingResult:
    """Automatic fairing (:func:`fairspline.autofair.fair_within`) reported as a FairingResult."""
    from .autofair import fair_within
    from .geometry import profile
    from .targets import from_samples

    tol = opts.tolerance
    assert tol is not None

    def progress(trial: int, log_lambda: float, dev: float) -> Any:
        if callback is None:
            return None
        nan = float("nan")
        return callback(IterationInfo(trial, nan, nan, nan, 10.0**log_lambda, status="searching"))

    found = fair_within(curve, tol, ends=opts.ends, points=points, callback=progress, max_rounds=opts.max_iterations)
    if curve.dimension == 3:
        return _auto_space_report(found, curve, opts, points)
    # the distribution the fairest curve has is the target it meets exactly: report the input's
    # distance from it, and keep it so that it can be applied to other curves
    prof = profile(found.curve, opts.samples, radius_limit=opts.radius_limit)
    target = from_samples(prof.s_bar, curvature=prof.kappa)
    run = _run(found.curve, target, opts, None, hull_slack=None, max_iterations=0)
    before = _run(curve, target, opts, None, hull_slack=None, max_iterations=0).history[0]
    after = run.history[0]
    history = [before, IterationInfo(len(found.trials), after.cost, after.rms_relative_error,
                                     after.max_relative_error, found.smoothing, status=found.status)]
    return _finish(run, curve, target, opts, points, history=history, verdict=(found.status, found.reason),
                   deviation=found.deviation, automatic=True)


# ---------------------------------------------------------------------- space curves
def space_target_errors(curve: BSpline, target: Target | SpaceTarget, *, samples: int | None = None,
                        radius_limit: float | None = None, ends: str = DEFAULT_ENDS,
                        reference: BSpline | None = None) -> dict:
    """The errors :func:`fair` reports for a space curve against ``target``, per station.

    ``reference`` is the input of a fairing whose result ``curve`` is (same knots; default
    ``curve`` itself): a free curvature's scale and a planar target's plane are taken from it,
    as the fairing takes them.  Returns ``s_bar`` and, each None when the target has no such
    part, ``radius`` (relative radius error), ``torsion`` (relative torsion error, faded where
    the curve is nearly straight) and ``plane`` (a planar target's distance from its plane, in
    ``_fair_space.PLANE_RTOL`` of the extent), and ``relative`` (per station the largest: what
    ``FairingResult.relative_errors`` holds) with its ``rms`` and ``max``.
    """
    from ._fair_space import SpaceProblem

    ref = curve if reference is None else reference
    opts = _check_options(ref, target, None, ends=ends, samples=samples, max_iterations=0, radius_limit=radius_limit,
                          tolerance=None, ftol=DEFAULT_FTOL, gtol=DEFAULT_GTOL, target_rtol=DEFAULT_TARGET_RTOL,
                          resample=True, multilevel=False)
    if ref.dimension != 3:
        raise InvalidInputError(f"curve must be a space curve (dimension 3); got dimension {ref.dimension}")
    if not (np.array_equal(curve.knots, ref.knots) and curve.degree == ref.degree):
        raise InvalidInputError("curve must have the knots and degree of reference (a fairing's result); got others")
    prob = SpaceProblem(ref, _as_space_target(target), opts.samples, opts.radius_limit, opts.ends, True)
    state = prob.evaluate(np.asarray(curve.control_points, dtype=float))
    if not math.isfinite(state.cost):
        raise InvalidInputError("curve must have non-zero speed |R'(t)| at every station (curvature is undefined at a cusp); got a cusp")
    parts = prob.error_parts(state)
    rel = prob.errors(state)
    return {"s_bar": prob.s_bar.copy(), **parts, "relative": rel,
            "rms": float(np.sqrt(np.mean(rel * rel))), "max": float(rel.max())}


def _auto_space_report(found: Any, curve: BSpline, opts: _Options, points: np.ndarray | None) -> FairingResult:
    """Automatic fairing of a space curve reported as a FairingResult: the target is the
    curvature and torsion the fairest curve has (the torsion interpolated where undefined)."""
    from ._fair_space import SpaceProblem, run_space
    from .space import space_profile
    from .targets import from_samples

    prof = space_profile(found.curve, opts.samples, radius_limit=opts.radius_limit)
    ok = np.isfinite(prof.tau)
    tau = np.interp(prof.s_bar, prof.s_bar[ok], prof.tau[ok]) if ok.any() else np.zeros_like(prof.s_bar)
    target = SpaceTarget(from_samples(prof.s_bar, curvature=prof.kappa), from_samples(prof.s_bar, torsion=tau))
    after = SpaceProblem(found.curve, target, opts.samples, opts.radius_limit, opts.ends, opts.resample)
    state, hist_after, _ = run_space(after, max_iterations=0, ftol=opts.ftol, gtol=opts.gtol, callback=None)
    before = SpaceProblem(curve, target, opts.samples, opts.radius_limit, opts.ends, opts.resample)
    _, hist_before, _ = run_space(before, max_iterations=0, ftol=opts.ftol, gtol=opts.gtol, callback=None)
    a = hist_after[0]
    history = [hist_before[0], (len(found.trials), a[1], a[2], a[3], found.smoothing)]
    result = _space_result(after, state, history, (found.status, found.reason), curve, target, opts, points,
                           deviation=found.deviation, automatic=True)
    return replace(result, history=(result.history[0], replace(result.history[1], status=found.status)))


def _as_space_target(target: Any) -> SpaceTarget:
    """A curvature target alone leaves the torsion free; a torsion target alone, the curvature."""
    if isinstance(target, SpaceTarget):
        return target
    return SpaceTarget(None, target) if target.space == "torsion" else SpaceTarget(target, None)


def _space_info(entry: tuple, status: str = "running") -> IterationInfo:
    it, cost, rms, worst, damping = entry
    return IterationInfo(it, cost, rms, worst, damping, status=status)


def _space_result(prob: Any, state: Any, history: list, verdict: tuple[str, str], curve: BSpline, target: Any,
                  opts: _Options, points: np.ndarray | None, *, deviation: float | None = None,
                  automatic: bool = False) -> FairingResult:
    """The FairingResult of a space-curve run (:mod:`fairspline._fair_space`)."""
    hist = [_space_info(e) for e in history]
    status, reason = verdict if automatic else _honest(verdict, hist[-1].rms_relative_error, opts)
    disp = state.cp - curve.control_points
    result = FairingResult(
        curve=BSpline(prob.knots, state.cp, prob.p), status=status, iterations=hist[-1].iteration, history=tuple(hist),
        cost=hist[-1].cost, rms_relative_error=hist[-1].rms_relative_error, max_relative_error=hist[-1].max_relative_error,
        s_bar=prob.s_bar.copy(), relative_errors=prob.errors(state), original=curve,
        max_control_point_displacement=float(np.max(np.linalg.norm(disp, axis=1))), ends=opts.ends, target=target,
        reason=reason, tolerance=opts.tolerance, automatic=automatic, points=points,
    )
    if deviation is not None:
        result._cache["deviation"] = deviation
    return result


def _fair_space_curve(curve: BSpline, target: SpaceTarget, opts: _Options, points: np.ndarray | None,
                      callback: Any) -> FairingResult:
    """:func:`fair` on a space curve toward a curvature and torsion target (within a tolerance:
    the change scaled back, then continued with every control point within the slack)."""
    from ._fair_space import SpaceProblem, run_space

    prob = SpaceProblem(curve, target, opts.samples, opts.radius_limit, opts.ends, opts.resample)

    def report(entry: tuple) -> Any:
        return None if callback is None else callback(_space_info(entry))

    state, history, verdict = run_space(prob, max_iterations=opts.max_iterations, ftol=opts.ftol, gtol=opts.gtol,
                                        callback=report)
    if opts.tolerance is None:
        return _space_result(prob, state, history, verdict, curve, target, opts, points)
    limit = deviation_limit(opts.tolerance)
    dev_first = measured_deviation(BSpline(prob.knots, state.cp, prob.p), curve, points)
    if dev_first <= limit:
        return _space_result(prob, state, history, verdict, curve, target, opts, points, deviation=dev_first)
    q0, q1 = curve.control_points, state.cp
    lo, dev_lo = _scale_back(curve, q1, points, limit)
    start = curve.with_control_points(q0 + lo * (q1 - q0))
    rest = max(opts.max_iterations - (len(history) - 1), 0)
    second = SpaceProblem(start, target, opts.samples, opts.radius_limit, opts.ends, opts.resample)
    state2, history2, verdict2 = run_space(second, max_iterations=rest, ftol=opts.ftol, gtol=opts.gtol, callback=report,
                                           hull=(start.control_points, (limit - dev_lo) * _SLACK_SAFETY))
    final_dev = measured_deviation(BSpline(prob.knots, state2.cp, prob.p), curve, points)
    used = len(history) - 1
    hist = history[:1] + [(used + e[0], *e[1:]) for e in history2]
    status, reason = verdict2
    if status != "cancelled" and not (math.isfinite(hist[-1][2]) and hist[-1][2] <= opts.target_rtol):
        status = "constrained"
        reason = (f"tolerance: the unconstrained result moved {dev_first:.6g} (more than tolerance = {opts.tolerance:.6g}); "
                  f"the change was scaled back to {lo:.3g} of it and faired within the remaining slack "
                  f"({verdict2[1]}), ending at a deviation of {final_dev:.6g}")
    return _space_result(second, state2, hist, (status, reason), curve, target, opts, points, deviation=final_dev)


def fair(
    curve: BSpline,
    target: Target | SpaceTarget | str | None = None,
    *,
    samples: int | None = None,
    ends: str = DEFAULT_ENDS,
    tolerance: float | None = None,
    points: Any = None,
    max_iterations: int = DEFAULT_MAX_ITERATIONS,
    radius_limit: float | None = None,
    callback: Callable[[IterationInfo], Any] | None = None,
    resample: bool = True,
    multilevel: bool = True,
    ftol: float = DEFAULT_FTOL,
    gtol: float = DEFAULT_GTOL,
    target_rtol: float = DEFAULT_TARGET_RTOL,
) -> FairingResult:
    """Modify a curve so its radius of curvature follows ``target`` (paper §4, Eqs. 17–20).

    With no target (or ``target="auto"``) and a ``tolerance``, the fairest curve within the
    tolerance is returned instead (automatic fairing, :mod:`fairspline.autofair`).

    Parameters
    ----------
    curve : BSpline
        Planar or a space curve, non-rational, degree >= 3, any knot vector (the paper's
        uniform quintic, or a clamped non-uniform curve from CAD).  Knots and degree are kept.
    target : Target, SpaceTarget, "auto" or None
        The specified distribution over normalized arc length (:mod:`fairspline.targets`);
        ``None`` or ``"auto"``: automatic fairing (needs ``tolerance``).  On a space curve a
        curvature target leaves the torsion free, a torsion target the curvature, and a
        :class:`~fairspline.targets.SpaceTarget` gives both (docs/space.md).
    samples : int, optional
        Number m of stations equally spaced in arc length, ends included; default
        :func:`default_samples` (max(101, 8 n_segments + 1)).
    ends : {"G0", "G1", "G2", "G3", "fixed-control-points"}, default "G0"
        ``"G0"`` (the default): the end points R(a), R(b) stay.  ``"G1"``: end points and
        end derivatives R'(a), R'(b) stay, hence the tangent directions (on a planar curve the
        end speed is kept too: free, it lets the curve turn between the end and the first
        station, unseen by the stations; see :mod:`fairspline._fair_ends`).  ``"G2"``: end
        points, end derivatives R' and the normal part of R'' stay, hence also the end curvature.
        ``"fixed-control-points"`` (the paper's choice): q_0 and q_{N-1} stay and q_1 ...
        q_{N-2} move; with floating knots that lets the curve's ends and perimeter drift (an
        arch of the demo moved 277 units while meeting its target).  All are linear
        constraints eliminated exactly, so they hold to rounding.  Space curves: ``"G2"``
        keeps the curvature vector, ``"G3"`` also the torsion (3D only).
    tolerance : float, optional
        The largest allowed *measured* distance (curve units) between the result and the
        input curve (Hausdorff, both ways) and from ``points`` to the result.  With a target:
        when the unconstrained result strays further, the control-point change is scaled
        back to the largest fraction within the tolerance and the fairing continues from
        there with every control point kept within the remaining slack (so the convex hull
        property keeps the total within the tolerance); the status is then
        ``"constrained"`` with ``reason`` naming the tolerance.
    points : array_like, shape (k, 2), optional
        The given points the curve was made from, whose distance to the result also counts
        against ``tolerance``.
    max_iterations : int, default DEFAULT_MAX_ITERATIONS
        Outer iterations (>= 0): with a target, Levenberg–Marquardt steps; with automatic
        fairing, rounds of the search (:func:`fairspline.autofair.fair_within`: at most 6, so
        the default never stops it; ``iterations`` then counts its trials).  On both paths a
        budget that ends the run early gives status ``"max_iterations"``, and 0 returns the
        input unchanged.
    radius_limit : float, optional
        The paper's limit value (curve units): |radius| is capped there for reporting, and a
        target curvature below 1 / radius_limit is measured against 1 / radius_limit.  Default
        :func:`fairspline.default_radius_limit`.
    callback : callable, optional
        Called as ``callback(info)`` with an :class:`IterationInfo` after every iteration (with
        automatic fairing: after every trial, ``status="searching"``); if it returns ``False``
        the run stops with status ``"cancelled"``.
    resample : bool, default True
        Re-sample the stations at equal arc length after every step (the paper).  False keeps
        the input curve's station parameters throughout (a fixed least-squares problem).
    multilevel : bool, default True
        On a curve of at least :data:`COARSE_MIN_SEGMENTS` segments (re-sampled, no tolerance
        bound on the run), start from the fair of a coarser curve on every eighth breakpoint
        (same ends, same target): its displacement carried over exactly, or the faired
        coarse curve itself (which drops the fine curve's own detail, such as noise),
        whichever has the lower cost; the fine iteration then only refines.  The long bends
        of the whole curve converge there in a few iterations instead of a hundred.  The
        start is kept only if it lowers the cost; it is iteration 1 of ``history`` (status
        ``"coarse"``), and ``FairingResult.coarse_iterations`` counts the iterations on the
        coarse curves.
    ftol, gtol : float
        Stopping tests on the relative cost decrease and the scaled gradient.
    target_rtol : float, default DEFAULT_TARGET_RTOL
        The target counts as met (status ``"converged"``) when the rms relative radius error
        is at most this; a run that stops above it is ``"constrained"`` (out of reach with
        these knots and ends).

    Returns
    -------
    FairingResult

    Raises
    ------
    InvalidInputError
        Not a planar curve of degree >= 3, a cusp at a station, no target and no tolerance,
        or bad options.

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
    >>> curve = fs.interpolate(np.c_[r * np.cos(a), r * np.sin(a)]).curve
    >>> result = fs.fair(curve, targets.polynomial([12.0, 6.0]))
    >>> result.cost <= result.initial.cost
    True
    >>> bool(np.allclose(result.curve.evaluate(0.0), curve.evaluate(0.0)))  # ends="G0"
    True
    """
    auto = target is None or (isinstance(target, str) and target == "auto")
    opts = _check_options(
        curve, None if auto else target, callback, ends=ends, samples=samples, max_iterations=max_iterations,
        radius_limit=radius_limit, tolerance=tolerance, ftol=ftol, gtol=gtol, target_rtol=target_rtol,
        resample=resample, multilevel=multilevel,
    )
    pts = None if points is None else _validate.as_points(points, "points", min_count=1)
    _check_no_cusp(curve)
    if auto:
        if opts.tolerance is None:
            raise InvalidInputError("tolerance must be given for automatic fairing (no target); got none")
        return _fair_auto(curve, opts, pts, callback)
    if curve.dimension == 3:
        return _fair_space_curve(curve, _as_space_target(target), opts, pts, callback)
    assert isinstance(target, Target)
    if opts.tolerance is None:
        return _finish(_run(curve, target, opts, callback, hull_slack=None), curve, target, opts, pts)
    # within a tolerance the unconstrained run gets half the budget: the run within the slack
    # after it always has iterations left (with the whole budget spent first, a result beyond
    # the tolerance came back as the input, unchanged)
    first = _run(curve, target, opts, callback, hull_slack=None, max_iterations=unconstrained_share(opts.max_iterations))
    return _fair_within_tolerance(curve, target, opts, pts, callback, first)
