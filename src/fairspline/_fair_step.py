"""The damped step of :func:`fairspline.fair` and its Levenberg–Marquardt iteration (Eq. 20).

Each iteration linearizes the residuals of :class:`fairspline._fair_model.Problem` and solves
the damped normal equations (J^T J + lambda d I) dz = -J^T r, d the mean diagonal of J^T J:

* at fixed stations, J is banded and so is J^T J (:class:`FixedLinearization`);
* with re-sampled stations, the exact J is dense through the running arc length, but with the
  running sums as extra unknowns under local constraints the step is a banded KKT system
  bordered by two unknowns (:class:`ResampledLinearization`, laid out by :class:`KKTLayout`).
* on the compiled core (``Problem.kernel``), the same bordered KKT step is linearized,
  assembled and factored in one call per iteration (:class:`CompiledLinearization`); the numpy
  classes stay the reference.

:func:`levenberg_marquardt` yields the accepted iterations; :func:`stop_rule` decides when
and with which status the run ends.  Internal: the names here are shared with
:mod:`fairspline.fairing` and the tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator, Union

import numpy as np

from . import _banded
from ._fair_model import KKTLayout, Problem, State

__all__ = [
    "KKTLayout",
    "StationLayout",
    "FixedLinearization",
    "ResampledLinearization",
    "CompiledLinearization",
    "Iteration",
    "levenberg_marquardt",
    "stop_rule",
    "INITIAL_DAMPING",
]

#: Initial damping lambda, its limits and the trial budget (Nielsen's update multiplies the
#: damping by 2, 4, 8, ... after rejected trials).
INITIAL_DAMPING = 1e-3
_DAMPING_MAX = 1e16
_DAMPING_MIN = 1e-12
_MAX_TRIALS = 30
#: lambda is divided by 100 after a step the linear model predicted well (gain ratio > 0.75),
#: halved after a fair one (> 0.25) and doubled otherwise: measured on spirals, clothoids and
#: natural-end fillets, the strong decrease reaches Gauss–Newton steps soonest.
_DAMPING_GOOD = 0.01
#: A cost this small is exact to rounding (rms relative error 1e-7): stop.
_COST_FLOOR = 1e-14
#: Below this cost (rms relative error 1e-4, far below what a designer can see) the iteration
#: also stops once a step lowers the cost by less than _MATCHED_DECREASE of it: near an exact
#: match the problem is ill-conditioned (the geometry barely changes along some control-point
#: moves) and the last digits creep down by about 1 % per step.
_MATCHED_COST = 1e-8
_MATCHED_DECREASE = 0.1
#: Geodesic acceleration (Transtrum & Sethna 2012): finite-difference step for the directional
#: second derivative, and the largest accepted ratio 2 |a| / |v|.
_ACCEL_H = 0.1
_ACCEL_ALPHA = 0.75


@dataclass(frozen=True, slots=True, eq=False)
class StationLayout:
    """Band positions of the station rows of the KKT matrix, for stations on ``span``.

    ``pos``: the w = 2 (degree + 1) + 1 unknowns each station row touches (x, y of its control
    points, then its running sum u_{k(i)}); ``has_u``: whether it has one; ``flat``: the flat
    LAPACK band-storage index of every product pair followed by the constraint entries.  They
    depend only on the spans, which change rarely between iterations, so a layout is reused
    while they stay (:meth:`reuse`).
    """

    span: np.ndarray
    pos: np.ndarray
    has_u: np.ndarray
    flat: np.ndarray

    @classmethod
    def for_spans(cls, kkt: KKTLayout, degree: int, span: np.ndarray) -> "StationLayout":
        p, off = degree, kkt.offset
        idx = span[:, None] - p + np.arange(p + 1)
        kk = span - p - 1
        w = 2 * (p + 1) + 1
        pos = np.empty((span.shape[0], w), dtype=np.int64)
        pos[:, 0 : 2 * (p + 1) : 2] = off + 4 * idx
        pos[:, 1 : 2 * (p + 1) : 2] = off + 4 * idx + 1
        has_u = kk >= 0
        pos[:, -1] = np.where(has_u, off + 4 * np.maximum(kk, 0) + 2, pos[:, 0])
        rows_all = np.concatenate([np.repeat(pos, w, axis=1).ravel(), kkt.rows])
        cols_all = np.concatenate([np.tile(pos, (1, w)).ravel(), kkt.cols])
        flat = (kkt.upper + rows_all - cols_all) * kkt.size + cols_all
        return cls(span.copy(), pos, has_u, flat)

    @classmethod
    def reuse(cls, previous: "StationLayout | None", kkt: KKTLayout, degree: int, span: np.ndarray) -> "StationLayout":
        """``previous`` if it was laid out for the same spans, else a new layout."""
        if previous is not None and np.array_equal(previous.span, span):
            return previous
        return cls.for_spans(kkt, degree, span)


# ---------------------------------------------------------------------- linearizations
class FixedLinearization:
    """Damped normal equations at fixed stations: (J^T J + lambda d I) dz = -J^T r, banded SPD."""

    def __init__(self, prob: Problem, s: State) -> None:
        self.jac = prob.jacobian(s)
        self.r = s.r
        self.gradient = self.jac.T @ s.r
        jtj = (self.jac.T @ self.jac).tocsr()
        self.scale = max(float(jtj.diagonal().mean()), np.finfo(float).tiny)
        band = _banded.from_sparse(jtj, form="upper")
        assert band is not None  # no max_width: every matrix fits
        self.ab = band[0]

    def solve(self, damping: float, res: np.ndarray | None = None) -> np.ndarray:
        """The damped step -(J^T J + lambda d I)^-1 J^T res (res defaults to the residuals)."""
        ab = self.ab.copy()
        ab[-1] += damping * self.scale
        rhs = -self.gradient if res is None else -(self.jac.T @ res)
        return _banded.solveh(ab, rhs)

    def model_change(self, dz: np.ndarray) -> np.ndarray:
        return self.jac @ dz


class ResampledLinearization:
    """The damped step of the re-sampled problem, banded through the running-sum unknowns.

    Unknowns: the control-point displacements dq (x, y each), the running sums u_k with the
    constraints u_k - u_{k-1} = c_k . dq_k, U = u_{N-1} (see :meth:`Problem.resampled_parts`)
    and the end constraints E dq = 0 (fixed control points or G0/G1/G2 rows, which the current
    curve satisfies).  The step minimizes |r + M y|^2 + lambda d |dq|^2 under them.  Ordered
    per control point as (x_j, y_j, u_j, multiplier_j) (:class:`KKTLayout`), the KKT matrix is
    banded (bandwidth about 4 (degree + 1)) except for U and its multiplier, which border it
    and are eliminated by a 2 x 2 Schur complement.  The matrix is assembled straight into
    LAPACK band storage with one ``bincount`` and solved by ``gbtrf`` / ``gbtrs``:
    O((N + m) w^2), w the bandwidth.
    """

    def __init__(self, prob: Problem, s: State, kkt: KKTLayout, layout: StationLayout) -> None:
        parts = prob.resampled_parts(s)
        m, n = prob.m, prob.n
        beta, kk, c = parts["beta"], parts["k"], parts["c"]
        vals = prob.local_jacobian(s) - beta[:, None, None] * parts["g"]  # (m, p + 1, 2)
        self.prob, self.kkt, self.n = prob, kkt, n
        self.vals, self.idx, self.beta, self.kk, self.c, self.r = vals, s.st.idx, beta, kk, c, s.r
        # station rows: local coordinates and the running sum u_{k(i)} (U goes to the border)
        v = np.empty((m, layout.pos.shape[1]))
        v[:, :-1] = vals.reshape(m, -1)
        v[:, -1] = np.where(layout.has_u, -beta, 0.0)
        self.ab = self._band(kkt, layout, v, c)
        self.scale = max(float(self.ab[kkt.upper, kkt.coord_pos].mean()), np.finfo(float).tiny)
        # border: U (dense column from the s_bar_i beta_i dL terms) and the multiplier of U = u_{N-1}
        bU = beta * prob.s_bar
        k12 = np.zeros((kkt.size, 2))
        k12[:, 0] = np.bincount(layout.pos.ravel(), weights=(bU[:, None] * v).ravel(), minlength=kkt.size)
        k12[kkt.offset + 4 * (n - 1) + 2, 1] = -1.0
        self.k12 = k12
        self.k22 = np.array([[float(bU @ bU), 1.0], [1.0, 0.0]])
        self.pos, self.v, self.bU = layout.pos, v, bU
        self._factor: tuple | None = None
        self.gradient = self._gradient(s, layout.has_u)

    @staticmethod
    def _band(kkt: KKTLayout, layout: StationLayout, v: np.ndarray, c: np.ndarray) -> np.ndarray:
        """The band part: all pairs (a, b) of each station row's w entries, plus the constraint
        entries (mirrored: the KKT matrix is symmetric), summed into LAPACK band storage at once."""
        m, w = v.shape
        vals_all = np.empty(layout.flat.shape[0])
        np.multiply(v[:, :, None], v[:, None, :], out=vals_all[: m * w * w].reshape(m, w, w))
        cv = vals_all[m * w * w :]
        cv[:] = kkt.values
        half = kkt.slots.shape[0] // 2
        cv[kkt.slots[:half]] = -c.ravel()
        cv[kkt.slots[half:]] = cv[kkt.slots[:half]]
        rows = kkt.lower + kkt.upper + 1
        return np.bincount(layout.flat, weights=vals_all, minlength=rows * kkt.size).reshape(rows, kkt.size)

    def _gradient(self, s: State, has_u: np.ndarray) -> np.ndarray:
        """The gradient in the free unknowns z (through P), for the stationarity test."""
        n, kk, beta = self.n, self.kk, self.beta
        g_q = np.zeros((n, 2))
        rv = s.r[:, None, None] * self.vals
        for j in range(2):
            g_q[:, j] = np.bincount(self.idx.ravel(), weights=rv[:, :, j].ravel(), minlength=n)
        g_u = np.bincount(kk[has_u], weights=-(beta * s.r)[has_u], minlength=n)
        back = np.cumsum(g_u[::-1])[::-1] + float(self.bU @ s.r)
        g_q += self.c * back[:, None]
        return self.prob.constraints.apply_t(g_q.ravel())

    def _factorize(self, damping: float) -> tuple:
        """LU of the band part for this damping and the Schur complement of the border, kept
        for further right-hand sides."""
        if self._factor is not None and self._factor[0] == damping:
            return self._factor
        kkt = self.kkt
        lo, up = kkt.lower, kkt.upper
        work = np.zeros((2 * lo + up + 1, self.ab.shape[1]))  # "lu" storage: lo rows for the interchanges
        work[lo:] = self.ab
        work[lo + up, kkt.coord_pos] += damping * self.scale
        lu, piv = _banded.lu_factor(work, lo, up, overwrite=True)
        y = _banded.lu_solve(lu, piv, lo, up, self.k12)
        schur = self.k22 - self.k12.T @ y
        self._factor = (damping, lu, piv, y, schur)
        return self._factor

    def solve(self, damping: float, res: np.ndarray | None = None) -> np.ndarray:
        """The damped step for the residual vector ``res`` (default: the current residuals)."""
        res = self.r if res is None else res
        _, lu, piv, y, schur = self._factorize(damping)
        kkt = self.kkt
        rhs = -np.bincount(self.pos.ravel(), weights=(res[:, None] * self.v).ravel(), minlength=kkt.size)
        rhs_border = np.array([-float(self.bU @ res), 0.0])
        x1 = _banded.lu_solve(lu, piv, kkt.lower, kkt.upper, rhs)
        x2 = _banded.solve2x2(schur, rhs_border - self.k12.T @ x1)
        dq = (x1 - y @ x2)[kkt.coord_pos]
        if not np.all(np.isfinite(dq)):
            raise np.linalg.LinAlgError("non-finite step")
        return self.prob.constraints.apply_t(dq)  # dq lies in the range of P, whose columns are orthonormal

    def model_change(self, dz: np.ndarray) -> np.ndarray:
        dq = self.prob.constraints.apply(dz).reshape(self.n, 2)
        u = np.cumsum(np.einsum("ij,ij->i", self.c, dq))
        out = np.einsum("ijk,ijk->i", self.vals, dq[self.idx])
        out -= np.where(self.kk >= 0, self.beta * u[np.maximum(self.kk, 0)], 0.0)
        return out + self.beta * self.prob.s_bar * u[-1]


class CompiledLinearization:
    """:class:`ResampledLinearization` on the compiled kernel (``Problem.kernel``).

    One call linearizes (arc-length gradients, the Jacobian rows with the sliding of the
    stations, the band assembly of the same bordered KKT matrix, the gradient); the damped
    solves factor it by a banded LU with partial pivoting (as ``gbtrf``) kept per damping.
    """

    def __init__(self, prob: Problem, s: State) -> None:
        self.prob, self.n, self.r = prob, prob.n, s.r
        self.step = prob.kernel.linearize(s.core)
        self.scale = float(self.step.scale)
        self.gradient = prob.constraints.apply_t(self.step.gradient_q.ravel())

    def solve(self, damping: float, res: np.ndarray | None = None) -> np.ndarray:
        """The damped step for the residual vector ``res`` (default: the current residuals)."""
        dq = self.step.solve(damping, self.r if res is None else np.ascontiguousarray(res, dtype=float))
        if dq is None:
            raise np.linalg.LinAlgError("singular KKT matrix or non-finite step")
        return self.prob.constraints.apply_t(dq.ravel())

    def model_change(self, dz: np.ndarray) -> np.ndarray:
        return self.step.model_change(self.prob.constraints.apply(dz).reshape(self.n, 2))


Linearization = Union[FixedLinearization, ResampledLinearization, CompiledLinearization]


def _dot(a: np.ndarray, b: np.ndarray) -> float:
    """a . b by numpy's own loop: ``@`` hands long vectors (the m residuals) to a threaded BLAS
    whose idle threads keep spinning on the other core (measured: half the CPU time of a
    4,000-segment fair, and a second core taken from whatever else runs)."""
    return float(np.einsum("i,i->", a, b))


def _accelerate(prob: Problem, lin: Linearization, state: State, v: np.ndarray, damping: float) -> np.ndarray:
    """Add the second-order correction a / 2 to the step v along the curved valley.

    r''(v) ~ (2 / h) ((r(z + h v) - r(z)) / h - J v); a solves the same damped system with
    r''(v) in place of r.  The correction is used only when 2 |a| <= alpha |v|.
    """
    probe = prob.evaluate(state.z + _ACCEL_H * v)
    if not np.isfinite(probe.cost):
        return v
    rpp = (2.0 / _ACCEL_H) * ((probe.r - state.r) / _ACCEL_H - lin.model_change(v))
    try:
        a = lin.solve(damping, rpp)
    except (np.linalg.LinAlgError, ValueError):
        return v
    if 2.0 * np.sqrt(_dot(a, a)) <= _ACCEL_ALPHA * np.sqrt(_dot(v, v)):
        return v + 0.5 * a
    return v


# ---------------------------------------------------------------------- the iteration
@dataclass(frozen=True, slots=True, eq=False)
class Iteration:
    """One record of :func:`levenberg_marquardt`.

    Attributes
    ----------
    state : State
        The current point: after the step for ``"step"``, unchanged otherwise.
    damping : float
        The damping lambda after the iteration.
    previous_cost : float
        The cost before the step (inf for ``"start"``).
    outcome : str
        ``"start"`` (the input, first record), ``"step"`` (a step lowered the cost),
        ``"stationary"`` (the gradient vanished) or ``"stalled"`` (no damped step lowered the
        cost); the last two end the iteration.
    """

    state: State
    damping: float
    previous_cost: float
    outcome: str


def _damping_after(damping: float, gain: float) -> float:
    """The damping after an accepted step whose gain ratio (actual / predicted decrease) is ``gain``.

    Trust the model more when it predicted well: towards Gauss–Newton steps, which is what
    converges in the flat valleys of this problem.
    """
    damping *= _DAMPING_GOOD if gain > 0.75 else (0.5 if gain > 0.25 else 2.0)
    return max(damping, _DAMPING_MIN)


#: The constants of :func:`_damped_trials` as the compiled ``FairStep.trials`` takes them.
_RULE = (_MAX_TRIALS, _DAMPING_MAX, _DAMPING_MIN, _DAMPING_GOOD, _ACCEL_H, _ACCEL_ALPHA)


def _damped_trials(
    prob: Problem, lin: Linearization, state: State, damping: float, hull_slack: float | None, accelerate: bool
) -> tuple[State | None, float, int]:
    """Raise the damping until a trial step lowers the cost.

    Returns (the accepted trial or None, the damping after it, the number of rejected trials).
    ``hull_slack``: each trial is retracted so that no control point moves further than this
    (:meth:`Parametrization.retract`).  On the compiled core without a hull slack the whole
    loop is one call (``FairStep.trials``: the same rule, the same arithmetic).
    """
    if isinstance(lin, CompiledLinearization) and hull_slack is None:
        found, damping, rejected = lin.step.trials(prob.kernel, state.core, state.z, damping, accelerate, _RULE)
        return (None if found is None else prob.compiled_state(found[1], found[0])), damping, rejected
    growth = 2.0  # Nielsen: after each rejection the damping grows by 2, 4, 8, ...
    for trial_index in range(_MAX_TRIALS):
        try:
            step = lin.solve(damping)
        except (np.linalg.LinAlgError, ValueError):
            damping *= growth
            growth *= 2.0
            continue
        if accelerate:  # in a curved valley: worth one more evaluation per trial
            step = _accelerate(prob, lin, state, step, damping)
        z_new = state.z + step
        if hull_slack is not None:
            z_new = prob.constraints.retract(z_new, hull_slack)
        trial = prob.evaluate(z_new)
        if trial.cost < state.cost:
            jd = lin.model_change(z_new - state.z)
            predicted = -(2.0 * _dot(lin.r, jd) + _dot(jd, jd))
            gain = (state.cost - trial.cost) / predicted if predicted > 0 else 0.0
            return trial, _damping_after(damping, gain), trial_index
        damping *= growth
        growth *= 2.0
        if damping > _DAMPING_MAX:
            break
    return None, damping, _MAX_TRIALS


def levenberg_marquardt(prob: Problem, state: State, *, hull_slack: float | None, gtol: float,
                        damping: float | None = None) -> Iterator[Iteration]:
    """Damped Gauss–Newton from ``state``: yields the start, then every accepted step.

    Ends after yielding a ``"stationary"`` (gradient below ``gtol``, relative to |J| |r|) or
    ``"stalled"`` record; otherwise runs as long as the caller asks (see :func:`stop_rule`).
    ``hull_slack`` (curve units) bounds every control point's move from ``state``'s problem
    input (:meth:`Parametrization.retract`), hence the curve's move (convex hull property);
    ``damping`` is the initial lambda (default :data:`INITIAL_DAMPING`).
    """
    damping = INITIAL_DAMPING if damping is None else max(damping, _DAMPING_MIN)
    yield Iteration(state, damping, np.inf, "start")
    kkt = prob.kkt
    layout = None
    accelerate = False
    while True:
        if prob.kernel is not None:
            lin: Linearization = CompiledLinearization(prob, state)
        elif kkt is not None:
            layout = StationLayout.reuse(layout, kkt, prob.p, state.st.span)
            lin = ResampledLinearization(prob, state, kkt, layout)
        else:
            lin = FixedLinearization(prob, state)
        if np.sqrt(_dot(lin.gradient, lin.gradient)) / np.sqrt(lin.scale) <= gtol * np.sqrt(state.cost):
            yield Iteration(state, damping, state.cost, "stationary")
            return
        trial, damping, rejected = _damped_trials(prob, lin, state, damping, hull_slack, accelerate)
        if trial is None:
            yield Iteration(state, damping, state.cost, "stalled")
            return
        # Switch the geodesic acceleration on once a trial was rejected: the sign of a
        # narrow curved valley, where it saves many iterations.
        accelerate = rejected > 0
        previous, state = state.cost, trial
        yield Iteration(state, damping, previous, "step")


def stop_rule(
    iteration: int, record: Iteration, *, ftol: float, max_iterations: int, cancelled: bool = False
) -> tuple[str, str] | None:
    """The status and message that end the run after ``record`` (number ``iteration``), or None.

    ``"converged"``: the input or a step matches the target to rounding, the gradient vanished,
    an accepted step lowered the cost by less than ``ftol`` of it, or the target is matched
    (cost below 1e-8, rms relative error 1e-4) with the cost no longer falling quickly.
    ``"stalled"``: no damped step lowered the cost.  ``"cancelled"``: the callback said so.
    ``"max_iterations"``: ``max_iterations`` reached with none of these.
    """
    cost, old = record.state.cost, record.previous_cost
    if record.outcome == "start":
        if cost <= _COST_FLOOR:
            return "converged", "the input already matches the target to rounding"
    elif record.outcome == "stationary":
        return "converged", "gradient vanished (stationary point)"
    elif record.outcome == "stalled":
        return "stalled", "no damped step lowered the cost"
    elif cancelled:
        return "cancelled", f"cancelled by the callback after iteration {iteration}"
    else:
        verdict = _converged(cost, old, ftol)
        if verdict is not None:
            return "converged", verdict
    if iteration >= max_iterations:
        return "max_iterations", f"stopped after max_iterations = {max_iterations}"
    return None


def _converged(cost: float, old: float, ftol: float) -> str | None:
    """Why an accepted step from cost ``old`` to ``cost`` ends the run, or None."""
    if cost <= _COST_FLOOR:
        return "the target is matched to rounding (rms relative error <= 1e-7)"
    if old - cost <= ftol * old:
        return "the cost stopped decreasing (relative decrease <= ftol)"
    if cost <= _MATCHED_COST and old - cost <= _MATCHED_DECREASE * old:
        return "the target is matched (rms relative error <= 1e-4) and the cost falls only slowly"
    return None
