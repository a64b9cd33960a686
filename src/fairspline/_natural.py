"""The natural-end solves of curve generation (paper §3.1, Eqs. 11–14) and the knot layout
every generation method uses.

Internal to :mod:`fairspline.generation`, which builds on it, and to the gradient rules
(:mod:`fairspline._gradients`), whose ``"natural"`` magnitude is the speed of the natural-end
interpolant.
"""

from __future__ import annotations

import numpy as np

from . import _rows, _solve
from .bspline import BSpline

__all__ = ["DEGREE", "knot_layout", "natural_rows", "natural_solve"]

#: Degree of every generated curve: the paper's quintic.
DEGREE = 5


def knot_layout(params: np.ndarray, parametrization: str, closed: bool) -> tuple[np.ndarray, np.ndarray | None, int]:
    """Knot vector, column map and number of unknowns for the curve through ``params``."""
    p = DEGREE
    if closed:
        m = params.shape[0] - 1
        period = params[-1] - params[0]
        k = np.arange(-p, m + p + 1)
        knots = params[k % m] + (k // m) * period
        n_basis = m + p
        return knots, np.arange(n_basis) % m, m
    m = params.shape[0]
    if parametrization == "uniform":
        return np.arange(-p, m + p, dtype=float), None, m + 4
    # scipy's layout for derivative end conditions (_augknt): clamped ends, a knot at every point.
    knots = np.concatenate([np.full(p, params[0]), params, np.full(p, params[-1])])
    return knots, None, m + 4


def natural_rows(P: np.ndarray, t: np.ndarray) -> _rows.Rows:
    """Eq. (11) at every point and R'' = R'''' = 0 at both ends (Eqs. 12-13), in band order.

    Order matters for the band: at each end, position, R'', R'''' nearest the end point.
    Filled field by field (one array each) rather than from five concatenated blocks, which
    cost more than the solve for a million points.
    """
    m, d = P.shape
    k = m + 4
    ends = [1, 2, m + 1, m + 2]  # R'', R'''' at t_0, then R'''', R'' at t_{m-1}
    params = np.empty(k)
    params[:3] = t[0]
    params[3 : m + 1] = t[1:-1]
    params[m + 1 :] = t[-1]
    orders = np.zeros(k, dtype=np.int64)
    orders[ends] = [2, 4, 4, 2]
    values = np.zeros((k, d))
    values[0] = P[0]
    values[3 : m + 1] = P[1:-1]
    values[m + 3] = P[-1]
    kinds = np.zeros(k, dtype=np.int64)
    kinds[ends] = 2
    refs = np.empty(k, dtype=np.int64)
    refs[:3] = 0
    refs[3 : m + 1] = np.arange(1, m - 1)
    refs[m + 1 :] = m - 1
    return _rows.Rows(params, orders, values, np.ones(k), np.zeros(k, dtype=bool), kinds, refs)


def natural_solve(P: np.ndarray, t: np.ndarray, parametrization: str, closed: bool) -> tuple[BSpline, _solve.Solution]:
    """The natural-end interpolant of ``P`` at ``t`` (periodic when ``closed``) and its solution:
    Eq. (11) at every point with R'' = R'''' = 0 at both ends (Eqs. 12-14)."""
    knots, cmap, n_unknowns = knot_layout(t, parametrization, closed)
    m = P.shape[0]
    if closed:
        rows = _rows.Rows.make(t[:m], 0, P, kind=0, refs=np.arange(m))
        sol = _solve.solve_constraints(knots, DEGREE, rows, column_map=cmap, n_unknowns=n_unknowns)
    elif parametrization == "uniform":
        q, cond = _solve.natural_uniform(P)
        sol = _solve.Solution(
            control_points=q, system="determined", rank=m + 4, n_equations=m + 4, n_unknowns=m + 4, exact=True,
            method="banded Cholesky of the SPD pentadiagonal system (Eq. 14 substituted)", _condition=cond,
        )
    else:
        sol = _solve.natural_banded(knots, P, t, lambda: natural_rows(P, t))
    # the knots and the solver's control points are fresh arrays: taken over, not copied
    return BSpline._unchecked(knots, sol.control_points, DEGREE, copy=False), sol

