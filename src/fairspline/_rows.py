"""Constraint rows on the control points of a B-spline with a fixed knot vector (paper §3).

A generation method states each condition as one *row*: a position R(t) = P (Eq. 11), a
derivative dⁿR/dtⁿ(t) = v of order 1–4 (a gradient, Eq. 15; an end condition R''(t) = 0,
Eqs. 12–13).  The row of order n at parameter t holds the n-th derivatives of the degree + 1
basis functions that are non-zero at t, so it touches degree + 1 consecutive control points.
:class:`Rows` carries a block of such rows with their values, weights and labels;
:func:`basis_derivative_rows` gives their coefficients, :func:`assemble` the sparse matrix.

Shared with :mod:`fairspline._solve` (the engine) and :mod:`fairspline.generation` (which states
the rows and evaluates fitted curves through :func:`evaluate_rows`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import scipy.sparse as sp

from ._numeric import basis_function_derivatives, find_spans

__all__ = [
    "KIND_NAMES",
    "Rows",
    "assemble",
    "basis_derivative_rows",
    "evaluate_rows",
    "grouped_rows",
]

#: Labels of the row kinds used by the generation methods (``Rows.kinds`` holds the codes).
KIND_NAMES = ("position", "gradient", "second derivative", "third derivative", "fourth derivative", "derivative")


@dataclass(frozen=True, slots=True, eq=False)
class Rows:
    """A block of constraint rows  dⁿR/dtⁿ(params[r]) = values[r]  (n = orders[r]).

    Attributes
    ----------
    params : ndarray, shape (k,)
    orders : ndarray of int, shape (k,)
        Derivative order 0 ... 4 (0 = position).
    values : ndarray, shape (k, d)
    weights : ndarray, shape (k,)
        Least-squares weights (used only when the system is overdetermined).
    hard : ndarray of bool, shape (k,)
        Rows kept exactly even when the system is overdetermined.
    kinds, refs : ndarray of int, shape (k,)
        Label of each row: ``KIND_NAMES[kinds[r]]`` and the index of the given point it belongs to.
    """

    params: np.ndarray
    orders: np.ndarray
    values: np.ndarray
    weights: np.ndarray
    hard: np.ndarray
    kinds: np.ndarray
    refs: np.ndarray

    @classmethod
    def make(
        cls,
        params: Any,
        orders: Any,
        values: Any,
        *,
        kind: int,
        refs: Any,
        weights: Any = 1.0,
        hard: bool = False,
    ) -> "Rows":
        p = np.atleast_1d(np.asarray(params, dtype=float))
        k = p.shape[0]
        vals = np.asarray(values, dtype=float)
        vals = vals.reshape(k, vals.shape[-1] if vals.ndim else 1)
        return cls(
            params=p,
            orders=np.broadcast_to(np.asarray(orders, dtype=np.int64), (k,)).copy(),
            values=vals,
            weights=np.broadcast_to(np.asarray(weights, dtype=float), (k,)).copy(),
            hard=np.broadcast_to(np.asarray(hard, dtype=bool), (k,)).copy(),
            kinds=np.full(k, kind, dtype=np.int64),
            refs=np.broadcast_to(np.asarray(refs, dtype=np.int64), (k,)).copy(),
        )

    @classmethod
    def concat(cls, blocks: Sequence["Rows"]) -> "Rows":
        return cls(*(np.concatenate([getattr(b, f) for b in blocks]) for f in cls.__slots__))

    def take(self, index: np.ndarray) -> "Rows":
        """The rows at ``index`` (an integer or boolean array), in that order."""
        return Rows(*(getattr(self, f)[index] for f in Rows.__slots__))

    def __len__(self) -> int:
        return int(self.params.shape[0])

    def label(self, r: int) -> str:
        kind = KIND_NAMES[int(self.kinds[r])]
        return f"{kind} at point {int(self.refs[r])} (t={self.params[r]:g})"


def basis_derivative_rows(
    knots: np.ndarray, degree: int, params: np.ndarray, orders: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Row coefficients of dⁿR/dtⁿ(t) = sum_j c_j q_j: first column and the degree + 1 values.

    See :func:`grouped_rows`, which also says which rows share one stencil.
    """
    first, vals, _, _ = grouped_rows(knots, degree, params, orders)
    return first, vals


def grouped_rows(
    knots: np.ndarray, degree: int, params: np.ndarray, orders: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """Row coefficients of dⁿR/dtⁿ(t) = sum_j c_j q_j: first column and the degree + 1 values.

    Returns ``(first, vals, group, stencils)`` with ``vals[r, c]`` the coefficient of control point
    ``first[r] + c``: the derivatives of order ``orders[r]`` of the non-zero basis functions
    N_{j,degree} at ``params[r]`` (Piegl & Tiller, Algorithm A2.3, vectorized over rows:
    :func:`fairspline._numeric.basis_function_derivatives`).

    On uniform knots every parameter that sits on a knot has the same stencil per order (the
    integer stencils of Eqs. 11 and 15 for the paper's curve): those rows are filled from one
    evaluation, and ``group[r]`` is the index of that stencil in ``stencils`` (-1 elsewhere).
    """
    p = degree
    n_coef = len(knots) - p - 1
    t = np.asarray(params, dtype=float)
    orders = np.asarray(orders)
    span = find_spans(knots, p, n_coef, t)
    vals = np.zeros((t.shape[0], p + 1))
    group = np.full(t.shape[0], -1, dtype=np.int64)
    stencils: list[np.ndarray] = []
    h = knots[1] - knots[0]
    uniform = t.shape[0] > 64 and h > 0 and bool(np.all(np.diff(knots) == h))
    for nu in np.unique(orders):
        sel = np.nonzero(orders == nu)[0]
        s = span[sel]
        nu = int(nu)
        if nu > p:
            continue
        if uniform:
            # Uniform knots: every parameter on a knot has the same stencil (e.g. Eqs. 11, 15).
            on = t[sel] == knots[s]
            if np.count_nonzero(on) > 64:
                one = basis_derivative_rows(knots, p, t[sel[on][:1]], orders[sel[on][:1]])[1][0]
                vals[sel[on]] = one
                group[sel[on]] = len(stencils)
                stencils.append(one)
                sel, s = sel[~on], s[~on]
                if sel.size == 0:
                    continue
        v = basis_function_derivatives(knots, p, s, t[sel], nu)[nu]
        vals[sel] = v
    return span - p, vals, group, stencils


def evaluate_rows(knots: np.ndarray, degree: int, control_points: np.ndarray, params: np.ndarray, nu: int = 0) -> np.ndarray:
    """dⁿR/dtⁿ at ``params`` through the row stencils (fast for many parameters on uniform knots)."""
    first, vals = basis_derivative_rows(knots, degree, params, np.full(np.shape(params), nu))
    out = np.zeros((first.shape[0], control_points.shape[1]))
    for a in range(degree + 1):
        out += vals[:, a : a + 1] * control_points[first + a]
    return out


def assemble(knots: np.ndarray, degree: int, rows: Rows, column_map: np.ndarray | None, n_unknowns: int) -> sp.csr_matrix:
    """The rows as a sparse (k, n_unknowns) matrix; basis function j goes to column ``column_map[j]``.

    Entries that share a column (periodic curves map two basis functions to one unknown) are
    summed; explicit zeros are dropped.
    """
    first, vals = basis_derivative_rows(knots, degree, rows.params, rows.orders)
    k = len(rows)
    cols = first[:, None] + np.arange(degree + 1)
    if column_map is not None:
        cols = column_map[cols]
    A = sp.csr_matrix((vals.ravel(), (np.repeat(np.arange(k), degree + 1), cols.ravel())), shape=(k, n_unknowns))
    A.sum_duplicates()
    A.eliminate_zeros()
    return A
