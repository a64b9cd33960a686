"""Banded linear algebra: band storage, banded LU and Cholesky solves, condition estimates.

Every linear system of the constraint engine (:mod:`fairspline._solve`) and of the fairing
step is banded once its unknowns are ordered along the curve: a row touches degree + 1
consecutive control points.  This module holds the one implementation of

* band storage -- :func:`to_band` (from coordinate triplets) and :func:`from_sparse` (from a
  scipy sparse matrix) fill LAPACK's layouts: ``"general"`` (``A[i, j]`` at ``ab[ku + i - j,
  j]``, as ``scipy.linalg.solve_banded`` takes it), ``"lu"`` (the same with ``kl`` extra rows on
  top, which ``dgbtrf`` needs for the row interchanges) and ``"upper"`` (a symmetric matrix by
  its upper triangle, ``A[i, j]`` at ``ab[u + i - j, j]`` for j >= i, as ``dpbtrf`` and
  ``scipy.linalg.solveh_banded`` take it);
* banded LU -- :func:`lu_factor`, :func:`lu_solve` (LAPACK ``dgbtrf`` / ``dgbtrs``) and
  :func:`solve_lu`, which also judges the rank by the pivots;
* banded Cholesky -- :func:`cholesky`, :func:`cho_solve` (``dpbtrf`` / ``dpbtrs``) and
  :func:`solveh` (``dpbsv`` through ``scipy.linalg.solveh_banded``);
* the 2 x 2 Schur complement that eliminates a two-row border from a band matrix --
  :func:`solve2x2`;
* the normal equations of banded least squares -- :func:`solve_normal`, for rows given by
  their stencils (:class:`StencilRows`) or as a sparse matrix (:class:`SparseRows`);
* condition estimates -- :func:`lu_condition` and :func:`sym_condition`, Higham's 1-norm
  estimator (``scipy.sparse.linalg.onenormest``) run on band solves, O(N) per estimate.

Failures raise ``numpy.linalg.LinAlgError`` whose message is the "got ..." part of an error
message (``"an LU pivot ratio 3e-15"``): the caller says which rule the data broke.  Shared by
:mod:`fairspline._solve` and the fairing module.
"""

from __future__ import annotations

from typing import Callable, Literal, Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

__all__ = [
    "SparseRows",
    "StencilRows",
    "band_norm1",
    "check_pivots",
    "cho_solve",
    "cholesky",
    "from_sparse",
    "lu_condition",
    "lu_factor",
    "lu_pivots",
    "lu_solve",
    "solve_lu",
    "solve2x2",
    "solve_normal",
    "solveh",
    "solveh_lower",
    "sym_condition",
    "to_band",
]

Form = Literal["general", "lu", "upper"]


# ---------------------------------------------------------------------------- band storage
def to_band(
    row: np.ndarray, col: np.ndarray, data: np.ndarray, n: int, *, form: Form = "general", max_width: int | None = None
) -> tuple[np.ndarray, int, int] | None:
    """LAPACK band storage of the n-column matrix with entries ``A[row[e], col[e]] = data[e]``.

    Parameters
    ----------
    row, col : ndarray of int
    data : ndarray of float
        Entries; repeated (row, col) pairs are summed.
    n : int
        Number of columns (and rows: the matrix is square).
    form : {"general", "lu", "upper"}
        Layout (module docstring).  ``"upper"`` keeps only the entries with col >= row.
    max_width : int, optional
        Return None when ``kl + ku`` exceeds it (the matrix is not usefully banded).

    Returns
    -------
    (ab, kl, ku) or None
        ``kl`` and ``ku`` are the lower and upper bandwidths (``kl = 0`` for ``"upper"``).
    """
    row = np.asarray(row)
    col = np.asarray(col)
    data = np.asarray(data, dtype=float)
    if form == "upper":
        keep = col >= row
        row, col, data = row[keep], col[keep], data[keep]
    off = col - row
    ku = int(max(off.max(), 0)) if off.size else 0
    kl = int(max(-off.min(), 0)) if off.size and form != "upper" else 0
    if max_width is not None and kl + ku > max_width:
        return None
    extra = kl if form == "lu" else 0
    height = extra + kl + ku + 1
    # One bincount over the flattened storage index: duplicates are summed, in input order.
    flat = (extra + ku - off) * n + col
    ab = np.bincount(flat, weights=data, minlength=height * n).reshape(height, n)
    return ab, kl, ku


def from_sparse(a: sp.spmatrix, *, form: Form = "general", max_width: int | None = None) -> tuple[np.ndarray, int, int] | None:
    """:func:`to_band` of a square scipy sparse matrix (``"upper"``: its upper triangle)."""
    c = a.tocoo()
    return to_band(c.row, c.col, c.data, a.shape[1], form=form, max_width=max_width)


def band_norm1(ab: np.ndarray, *, symmetric: bool = False) -> float:
    """The 1-norm (largest absolute column sum) of a matrix in band storage.

    Storage column j holds column j of the matrix in every layout, so the column sums are
    sums over the storage rows (the zero rows of the ``"lu"`` layout add nothing).  With
    ``symmetric=True`` ``ab`` is in ``"upper"`` form and the mirrored lower triangle counts too.
    """
    u = ab.shape[0] - 1
    n = ab.shape[1]
    if not symmetric:
        colsum = np.zeros(n)
        for r in range(ab.shape[0]):  # row by row: no temporary of the whole band
            colsum += np.abs(ab[r])
        return float(colsum.max()) if n else 0.0
    colsum = np.abs(ab[u]).copy()
    for d in range(1, u + 1):  # entry A[i, i + d] sits in column i + d (upper) and column i (lower)
        colsum[d:] += np.abs(ab[u - d, d:])
        colsum[: n - d] += np.abs(ab[u - d, d:])
    return float(colsum.max()) if n else 0.0


def check_pivots(pivots: np.ndarray, rtol: float, name: str) -> None:
    """Judge the numerical rank by a factor's pivots: raise when min |d| <= rtol max |d|.

    ``name`` starts the message, e.g. ``"an LU"`` gives ``"an LU pivot ratio 3e-15"``.
    """
    d = np.abs(pivots)
    if d.min() <= rtol * d.max():
        raise np.linalg.LinAlgError(f"{name} pivot ratio {d.min() / d.max():.3g}")


# ---------------------------------------------------------------------------- banded LU
def lu_factor(ab: np.ndarray, kl: int, ku: int, *, overwrite: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """LU factors of a square band matrix in ``"lu"`` storage (LAPACK ``dgbtrf``).

    Returns ``(lu, piv)`` for :func:`lu_solve`.  ``overwrite=True`` lets LAPACK factor ``ab``
    in place (it must then be a Fortran-contiguous float64 array, or a copy is made anyway).

    Raises
    ------
    numpy.linalg.LinAlgError
        A pivot is exactly zero.
    """
    lu, piv, info = sla.lapack.dgbtrf(ab, kl, ku, overwrite_ab=int(overwrite))
    if info > 0:
        raise np.linalg.LinAlgError(f"an exactly singular system (pivot {info})")
    if info < 0:
        raise ValueError(f"dgbtrf argument {-info} must be valid; got an illegal value")
    return lu, piv


def lu_pivots(lu: np.ndarray, kl: int, ku: int) -> np.ndarray:
    """The diagonal of U (row ``kl + ku`` of the factored band)."""
    return lu[kl + ku]


def lu_solve(lu: np.ndarray, piv: np.ndarray, kl: int, ku: int, b: np.ndarray, *, trans: int = 0) -> np.ndarray:
    """Solve A x = b (``trans=1``: Aᵀ x = b) with the factors of :func:`lu_factor` (``dgbtrs``).

    ``b`` has shape (N,) or (N, r); x has the same shape.
    """
    x, _ = sla.lapack.dgbtrs(lu, kl, ku, b, piv, trans=trans)
    return x


def lu_condition(lu: np.ndarray, piv: np.ndarray, kl: int, ku: int, norm1: float) -> float:
    """1-norm condition estimate ``norm1 * est(||A^-1||_1)`` from the band LU factors.

    Higham's estimator (scipy ``onenormest``) on band LU solves; ``norm1`` is ``||A||_1``
    (:func:`band_norm1` of the matrix before factoring).  LAPACK ``dgbcon`` would give it
    directly, but scipy's wrapper of it takes time quadratic in N (4 s at N = 8e4, measured).
    """
    n = lu.shape[1]

    def solve(v: np.ndarray, trans: int = 0) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        return lu_solve(lu, piv, kl, ku, np.array(v.reshape(n, -1), order="F"), trans=trans).reshape(v.shape)

    inv = spla.LinearOperator((n, n), matvec=solve, rmatvec=lambda v: solve(v, 1), matmat=solve, dtype=float)
    return float(norm1 * spla.onenormest(inv))


def solve_lu(ab: np.ndarray, kl: int, ku: int, b: np.ndarray, rtol: float) -> tuple[np.ndarray, Callable[[], float]]:
    """Solve a square band system in ``"lu"`` storage, judging its rank by the pivots of U.

    ``ab`` is overwritten.  Returns x and a function giving :func:`lu_condition`, computed only
    when called.

    Raises
    ------
    numpy.linalg.LinAlgError
        A pivot is zero, or the pivot ratio min |u_ii| / max |u_ii| is at most ``rtol``.
    """
    norm1 = band_norm1(ab)
    lu, piv = lu_factor(ab, kl, ku, overwrite=True)
    check_pivots(lu_pivots(lu, kl, ku), rtol, "an LU")
    x = lu_solve(lu, piv, kl, ku, np.array(b, order="F"))
    return x, lambda: lu_condition(lu, piv, kl, ku, norm1)


def solve2x2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve the 2 x 2 system a x = b by Cramer's rule (b of shape (2,) or (2, r)).

    The Schur complement of a band matrix bordered by two dense rows and columns: the band
    part goes through :func:`lu_factor`, the border through this.

    Raises
    ------
    numpy.linalg.LinAlgError
        ``a`` is exactly singular (or its determinant is NaN).
    """
    det = a[0, 0] * a[1, 1] - a[0, 1] * a[1, 0]
    if not det != 0.0:
        raise np.linalg.LinAlgError("singular Schur complement")
    return np.array([a[1, 1] * b[0] - a[0, 1] * b[1], a[0, 0] * b[1] - a[1, 0] * b[0]]) / det


# ---------------------------------------------------------------------------- banded Cholesky
def cholesky(ab: np.ndarray) -> np.ndarray:
    """Upper Cholesky factor of a symmetric positive-definite band matrix in ``"upper"`` storage.

    LAPACK ``dpbtrf`` (``scipy.linalg.cholesky_banded``); raises ``numpy.linalg.LinAlgError``
    when the matrix is not positive definite.
    """
    return sla.cholesky_banded(ab, check_finite=False)


def solveh_columns(ab: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A X = B for the columns of B, A SPD in ``"upper"`` storage: on the compiled core
    (one factor and every column in one call, single-threaded), else LAPACK ``dpbsv``.

    A multi-threaded BLAS spends more on waking its threads than on the arithmetic of these
    narrow bands (a (18, 132) band took 64 ms instead of 0.1 ms on a loaded 2-core machine), so
    the compiled solve is preferred.  Raises ``numpy.linalg.LinAlgError`` when A is not
    positive definite.
    """
    from . import _backend

    bb = np.ascontiguousarray(b.reshape(b.shape[0], -1), dtype=float)
    if _backend.core is None:
        return sla.solveh_banded(ab, bb, check_finite=False).reshape(b.shape)
    u, n = ab.shape[0] - 1, ab.shape[1]
    lower = np.zeros_like(ab)
    for k in range(u + 1):  # lower[k, j] = A[j + k, j] = upper[u - k, j + k]
        lower[k, : n - k] = ab[u - k, k:]
    return solveh_lower(lower, bb).reshape(b.shape)


def solveh_lower(ab: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A X = B for the columns of B (n, k), A SPD in lower band storage (``ab[i, j] =
    A[j + i, j]``): the compiled core when present, else LAPACK.  Raises
    ``numpy.linalg.LinAlgError`` when A is not positive definite."""
    from . import _backend

    core = _backend.core
    bb = np.ascontiguousarray(b, dtype=float)
    if core is None:
        return sla.solveh_banded(ab, bb, lower=True, check_finite=False)
    x, _, _, ok = core.cholesky_banded_solve(np.ascontiguousarray(ab), bb, 0.0)
    if not ok:
        raise np.linalg.LinAlgError("a band matrix that is not positive definite")
    return np.asarray(x)


def cho_solve(chol: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A x = b with the factor of :func:`cholesky` (LAPACK ``dpbtrs``)."""
    return sla.cho_solve_banded((chol, False), b, check_finite=False)


def solveh(ab: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve A x = b, A SPD in ``"upper"`` storage, factor and solve in one (LAPACK ``dpbsv``)."""
    return sla.solveh_banded(ab, b, check_finite=False)


def sym_condition(ab: np.ndarray) -> float:
    """1-norm condition estimate of an SPD band matrix in ``"upper"`` storage.

    Higham's estimator on ``dpbtrf`` / ``dpbtrs`` solves; ``inf`` when the matrix is not
    positive definite.
    """
    n = ab.shape[1]
    c, info = sla.lapack.dpbtrf(np.asfortranarray(ab))
    if info != 0:
        return float("inf")

    def solve(v: np.ndarray) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        x, _ = sla.lapack.dpbtrs(c, np.array(v.reshape(n, -1), order="F"))
        return x.reshape(v.shape)

    inv = spla.LinearOperator((n, n), matvec=solve, rmatvec=solve, matmat=solve, dtype=float)
    return float(band_norm1(ab, symmetric=True) * spla.onenormest(inv))


# ---------------------------------------------------------------------------- normal equations
class StencilRows:
    """Weighted rows ``sum_a vals[r, a] x[first[r] + a]`` (degree + 1 consecutive unknowns each).

    The form the constraint rows come in (:func:`fairspline._rows.grouped_rows`): rows whose
    ``group[r] = g >= 0`` all have the stencil ``stencils[g]`` (uniform knots, parameters on
    knots: Eqs. 11 and 15) and are handled by one weighted count per stencil.  Nothing of size
    k x N is formed, sparse or dense.

    Parameters
    ----------
    first : ndarray of int, shape (k,)
        Column of each row's first entry; ``first[r] + degree < n``.
    vals : ndarray, shape (k, degree + 1)
    weights : ndarray, shape (k,)
    n : int
        Number of unknowns N.
    group, stencils : optional
        ``group[r]`` the index in ``stencils`` of row r's stencil, -1 for a row of its own.
    """

    def __init__(
        self,
        first: np.ndarray,
        vals: np.ndarray,
        weights: np.ndarray,
        n: int,
        group: np.ndarray | None = None,
        stencils: Sequence[np.ndarray] = (),
    ) -> None:
        self.first, self.vals, self.w, self.n = first, vals, weights, n
        self.p = vals.shape[1] - 1
        group = np.full(first.shape[0], -1) if group is None else group
        self.parts = [(np.nonzero(group == g)[0], st) for g, st in enumerate(stencils)]
        self.rest = np.nonzero(group < 0)[0]

    def _count(self, idx: np.ndarray, weights: np.ndarray, shift: int) -> np.ndarray:
        N = self.n
        c = np.bincount(self.first[idx], weights=weights, minlength=N)
        out = np.zeros(N)
        out[shift:] = c[: N - shift]
        return out

    def normal_band(self) -> np.ndarray:
        """AᵀWA in ``"upper"`` storage (bandwidth degree), accumulated with ``np.bincount``."""
        p, N, first, vals, w, rest = self.p, self.n, self.first, self.vals, self.w, self.rest
        ab = np.zeros((p + 1, N))
        for idx, st in self.parts:
            cw = np.bincount(first[idx], weights=w[idx], minlength=N)
            for a in range(p + 1):
                for c in range(a, p + 1):
                    ab[p - (c - a), c:] += st[a] * st[c] * cw[: N - c]
        if rest.size:
            wv = vals[rest] * w[rest, None]
            for a in range(p + 1):
                for c in range(a, p + 1):
                    ab[p - (c - a)] += self._count(rest, wv[:, a] * vals[rest, c], c)
        return ab

    def at_w(self, res: np.ndarray) -> np.ndarray:
        """AᵀW res for res of shape (k, d)."""
        p, N, first, vals, w, rest = self.p, self.n, self.first, self.vals, self.w, self.rest
        d = res.shape[1]
        out = np.zeros((N, d))
        for j in range(d):
            for idx, st in self.parts:
                cw = np.bincount(first[idx], weights=w[idx] * res[idx, j], minlength=N)
                for a in range(p + 1):
                    out[a:, j] += st[a] * cw[: N - a]
            if rest.size:
                for a in range(p + 1):
                    out[:, j] += self._count(rest, w[rest] * vals[rest, a] * res[rest, j], a)
        return out

    def apply(self, x: np.ndarray) -> np.ndarray:
        """A x for x of shape (N, d)."""
        p, N, first, vals, rest = self.p, self.n, self.first, self.vals, self.rest
        out = np.empty((first.shape[0], x.shape[1]))
        for idx, st in self.parts:  # a correlation of x with the stencil, read at the rows' first columns
            full = np.zeros((N - p, x.shape[1]))
            for a in range(p + 1):
                full += st[a] * x[a : N - p + a]
            out[idx] = full[first[idx]]
        if rest.size:
            acc = np.zeros((rest.size, x.shape[1]))
            for a in range(p + 1):
                acc += vals[rest, a : a + 1] * x[first[rest] + a]
            out[rest] = acc
        return out


class SparseRows:
    """Weighted rows given as a sparse (k, N) matrix A (e.g. periodic rows that wrap around)."""

    def __init__(self, a: sp.spmatrix, weights: np.ndarray) -> None:
        self.a, self.w = a, weights

    def normal_band(self) -> np.ndarray:
        """AᵀWA in ``"upper"`` storage (as wide as its farthest entry from the diagonal)."""
        m = (self.a.T @ (sp.diags(self.w) @ self.a)).tocsr()
        band = from_sparse(m, form="upper")
        assert band is not None  # no max_width: every matrix fits
        return band[0]

    def at_w(self, res: np.ndarray) -> np.ndarray:
        return self.a.T @ (res * self.w[:, None])

    def apply(self, x: np.ndarray) -> np.ndarray:
        return self.a @ x


def solve_normal(rows: StencilRows | SparseRows, b: np.ndarray, rtol: float) -> tuple[np.ndarray, Callable[[], float]]:
    """min sum_r w_r |row_r x - b_r|² by banded Cholesky of the normal equations AᵀWA x = AᵀW b.

    The rank is judged by the Cholesky pivots (ratio of the smallest to the largest squared
    diagonal entry of the factor against ``rtol``).  One step of iterative refinement with the
    true residual follows (semi-normal equations), which brings the answer to the accuracy of a
    QR-based solve for moderately conditioned systems.  Returns x and a function giving
    sqrt(κ₁(AᵀWA)) -- Higham's 1-norm estimate for the normal matrix, square-rooted: an
    estimate of κ₂(W^½ A) -- computed only when called.  O(k + N) for banded rows.

    Raises
    ------
    numpy.linalg.LinAlgError
        The normal matrix is singular or its pivot ratio is at most ``rtol``.
    """
    ab = rows.normal_band()
    rhs = rows.at_w(b)
    try:
        chol = cholesky(ab)
    except np.linalg.LinAlgError as exc:
        raise np.linalg.LinAlgError(f"a singular normal matrix ({exc})") from None
    check_pivots(chol[-1] ** 2, rtol, "a Cholesky")
    x = cho_solve(chol, rhs)
    x = x + cho_solve(chol, rows.at_w(b - rows.apply(x)))
    return x, lambda: float(np.sqrt(sym_condition(ab)))
