"""The linear-constraint engine behind curve generation (paper §3).

Every generation method states *constraint rows* on the control points of a B-spline with a
fixed knot vector -- a position R(t) = P, a derivative dⁿR/dtⁿ(t) = v of order 1–4, an end
condition R''(t) = 0 -- and hands them to :func:`solve_constraints`, which

1. assembles the rows (each touches degree + 1 consecutive control points, so the matrix is
   banded once the rows are sorted by parameter),
2. classifies the system by *numerical rank* (singular values below
   ``rank_rtol * sigma_max``, ``DEFAULT_RANK_RTOL = 1e-12``, count as zero):

   * ``rank == n_equations < n_unknowns`` -- *underdetermined*: of the infinitely many exact
     solutions it returns the one of least fairness energy E(q) = ∫ |R''(t)|² dt over the
     domain, by Lagrange multipliers (the KKT system [[G, Aᵀ], [A, 0]]).  E is invariant under
     rotation and translation of the data, so the solution moves rigidly with it;
   * ``rank == n_equations == n_unknowns`` -- *determined*: the exact solution;
   * ``n_equations > rank == n_unknowns`` -- *overdetermined*: weighted least squares (rows
     flagged ``hard`` are kept exactly, as equality constraints, the rest are fitted);
   * anything else (rank below both counts) raises :class:`~fairspline.errors.SingularSystemError`
     naming the dependent (and, where the data disagree, conflicting) constraints.

Small systems (at most ``DENSE_MAX_UNKNOWNS`` unknowns) are solved densely through the SVD, which
gives the exact rank and the 2-norm condition number σ_max/σ_min.  Large systems are solved
banded or sparse in O(N) and their rank is judged from the factorization: LAPACK ``dgbtrf`` /
``dgbtrs`` with Higham's 1-norm condition estimator (``onenormest``) for square banded systems, a banded Cholesky
factor of the normal equations for least squares (condition estimated as the square root of the
normal matrix's 1-norm condition), SuperLU for the KKT and periodic cases.

The natural-end interpolation of Eqs. (11)–(14) on uniform knots has its own path,
:func:`natural_uniform`: with Eq. (14) substituted the system is symmetric positive-definite
pentadiagonal and is solved by banded Cholesky in O(m) time and memory (for large m through the
steady state of its Cholesky factor, :func:`_natural_solve_toeplitz`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable, Sequence

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ._numeric import basis_function_derivatives, find_spans, gauss_legendre
from .errors import SingularSystemError

__all__ = [
    "DEFAULT_RANK_RTOL",
    "DENSE_MAX_UNKNOWNS",
    "KIND_NAMES",
    "Rows",
    "Solution",
    "basis_derivative_rows",
    "fairness_gram",
    "solve_constraints",
    "natural_uniform",
    "natural_uniform_matrix",
]

#: Singular values below ``DEFAULT_RANK_RTOL * sigma_max`` count as zero.  A condition number of
#: 1e12 leaves about four significant digits in double precision; the ill-conditioned but
#: legitimate gradient placements of SPEC §10 (about 4e9) stay well inside.
DEFAULT_RANK_RTOL = 1e-12

#: Systems with at most this many unknowns are solved densely through the SVD (exact rank,
#: 2-norm condition, names of dependent rows); larger ones banded or sparse in O(N).
DENSE_MAX_UNKNOWNS = 300

#: Labels of the row kinds used by the generation methods (``Rows.kinds`` holds the codes).
KIND_NAMES = ("position", "gradient", "second derivative", "third derivative", "fourth derivative", "derivative")


# ---------------------------------------------------------------------------- constraint rows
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

    def __len__(self) -> int:
        return int(self.params.shape[0])

    def label(self, r: int) -> str:
        kind = KIND_NAMES[int(self.kinds[r])]
        return f"{kind} at point {int(self.refs[r])} (t={self.params[r]:g})"


def basis_derivative_rows(
    knots: np.ndarray, degree: int, params: np.ndarray, orders: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Row coefficients of dⁿR/dtⁿ(t) = sum_j c_j q_j: first column and the degree + 1 values.

    See :func:`_grouped_rows`, which also says which rows share one stencil.
    """
    first, vals, _, _ = _grouped_rows(knots, degree, params, orders)
    return first, vals


def _grouped_rows(
    knots: np.ndarray, degree: int, params: np.ndarray, orders: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """Row coefficients of dⁿR/dtⁿ(t) = sum_j c_j q_j: first column and the degree + 1 values.

    Returns ``(first, vals)`` with ``vals[r, c]`` the coefficient of control point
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


def _assemble(knots: np.ndarray, degree: int, rows: Rows, column_map: np.ndarray | None, n_unknowns: int) -> sp.csr_matrix:
    first, vals = basis_derivative_rows(knots, degree, rows.params, rows.orders)
    k = len(rows)
    cols = first[:, None] + np.arange(degree + 1)
    if column_map is not None:
        cols = column_map[cols]
    A = sp.csr_matrix((vals.ravel(), (np.repeat(np.arange(k), degree + 1), cols.ravel())), shape=(k, n_unknowns))
    A.sum_duplicates()
    A.eliminate_zeros()
    return A


def fairness_gram(
    knots: np.ndarray, degree: int, *, nu: int = 2, column_map: np.ndarray | None = None, n_unknowns: int | None = None
) -> sp.csr_matrix:
    """Gram matrix G with qᵀ G q = ∫ |dⁿR/dtⁿ|² dt over the domain (per coordinate), exactly.

    Each non-empty knot span is integrated with the Gauss–Legendre rule of ``degree - nu + 1``
    points, exact for the degree 2 (degree - nu) integrand.  G is banded (bandwidth ``degree``)
    and positive semi-definite; its null space holds the polynomials of degree < nu.
    """
    p = degree
    n_coef = len(knots) - p - 1
    a, b = knots[p], knots[n_coef]
    bp = np.unique(knots[(knots >= a) & (knots <= b)])
    lo, hi = bp[:-1], bp[1:]
    x, w = gauss_legendre(max(p - nu + 1, 1))
    nodes = (lo[:, None] + (hi - lo)[:, None] * x[None, :]).ravel()
    weights = ((hi - lo)[:, None] * w[None, :]).ravel()
    first, vals = basis_derivative_rows(knots, p, nodes, np.full(nodes.shape, nu))
    N = n_coef if n_unknowns is None else n_unknowns
    cols = first[:, None] + np.arange(p + 1)
    if column_map is not None:
        cols = column_map[cols]
    B = sp.csr_matrix((vals.ravel(), (np.repeat(np.arange(nodes.size), p + 1), cols.ravel())), shape=(nodes.size, N))
    return (B.T @ sp.diags(weights) @ B).tocsr()


# ---------------------------------------------------------------------------- solution record
@dataclass(frozen=True, slots=True, eq=False)
class Solution:
    """What :func:`solve_constraints` found: control points and the classification.

    ``condition`` is computed on first access when the solve did not produce it for free
    (banded paths), then cached.
    """

    control_points: np.ndarray
    system: str
    rank: int
    n_equations: int
    n_unknowns: int
    exact: bool
    method: str
    _condition: Callable[[], float] | float = field(repr=False, default=float("nan"))
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def condition(self) -> float:
        if "condition" not in self._cache:
            c = self._condition
            self._cache["condition"] = float(c() if callable(c) else c)
        return self._cache["condition"]


# ---------------------------------------------------------------------------- engine
def _dependent_rows(A: np.ndarray, b: np.ndarray, rank: int, rows: Rows) -> str:
    """Describe which rows are linear combinations of others (pivoted QR on Aᵀ)."""
    _, R, piv = sla.qr(A.T, pivoting=True, mode="economic")
    indep = piv[:rank]
    parts = []
    for r in piv[rank:][:3]:
        coef, *_ = np.linalg.lstsq(A[indep].T, A[r], rcond=None)
        big = np.abs(coef) > 1e-8 * max(np.abs(coef).max(), 1e-300)
        others = [rows.label(int(i)) for i in indep[big][:4]]
        mismatch = np.abs(coef @ b[indep] - b[r]).max()
        scale = max(np.abs(b).max(), 1.0)
        verdict = "conflicts with" if mismatch > 1e-9 * scale else "repeats"
        parts.append(f"{rows.label(int(r))} {verdict} {', '.join(others) or 'the others'}")
    more = len(piv) - rank - 3
    tail = f" (and {more} more)" if more > 0 else ""
    return "; ".join(parts) + tail


def _singular(msg_rank: str, detail: str) -> SingularSystemError:
    return SingularSystemError(f"constraints must be linearly independent; got {msg_rank}: {detail}")


def solve_constraints(
    knots: np.ndarray,
    degree: int,
    rows: Rows,
    *,
    column_map: np.ndarray | None = None,
    n_unknowns: int | None = None,
    rank_rtol: float = DEFAULT_RANK_RTOL,
    dense_max: int = DENSE_MAX_UNKNOWNS,
) -> Solution:
    """Solve the constraint rows for the control points (see the module docstring).

    Parameters
    ----------
    knots : ndarray
        Knot vector of the curve; the rows' parameters must lie in its domain.
    degree : int
    rows : Rows
    column_map : ndarray of int, optional
        Basis function j multiplies unknown ``column_map[j]`` (periodic curves share control
        points); default the identity.
    n_unknowns : int, optional
        Number of distinct unknowns when ``column_map`` is given.
    rank_rtol : float
        Relative singular-value threshold of the numerical rank.
    dense_max : int
        Largest number of unknowns solved densely.

    Returns
    -------
    Solution
        ``control_points`` has one row per basis function (``column_map`` expanded).

    Raises
    ------
    SingularSystemError
        Rank below both the number of equations and of unknowns, or a factorization breaks down.
    """
    n_basis = len(knots) - degree - 1
    N = n_basis if n_unknowns is None else int(n_unknowns)
    k = len(rows)
    if N > dense_max and k > N and column_map is None and not np.any(rows.hard):
        # Plain (weighted) least squares on many rows: banded normal equations assembled
        # straight from the row stencils, no sparse matrix (and no need to sort the rows).
        x, info = _banded_least_squares(knots, degree, rows, N, rank_rtol)
        return Solution(control_points=x, n_equations=k, n_unknowns=N, **info)
    # Sort rows by parameter so the matrix is banded (ties keep the caller's order).
    order = np.lexsort((np.arange(len(rows)), rows.params))
    rows = Rows(*(getattr(rows, f)[order] for f in Rows.__slots__))
    if N > dense_max and k == N and column_map is None:
        out = _square_banded_direct(knots, degree, rows, N, rank_rtol)
        if out is not None:
            x, info = out
            return Solution(control_points=x, n_equations=k, n_unknowns=N, **info)
    A = _assemble(knots, degree, rows, column_map, N)
    b = rows.values
    # Equilibrate the rows that must hold exactly (all of them unless the system has more rows
    # than unknowns): scaling an exact equation changes neither the solution nor the rank, but
    # derivative rows on short knot spans (scale 1/h^nu) would otherwise inflate the condition.
    exact_rows = rows.hard | (k <= N)
    if np.any(exact_rows):
        rmax = np.asarray(abs(A).max(axis=1).todense()).ravel()
        scale = np.where(exact_rows & (rmax > 0), 1.0 / np.where(rmax > 0, rmax, 1.0), 1.0)
        A = sp.diags(scale) @ A
        b = b * scale[:, None]
        A = A.tocsr()
    if N <= dense_max:
        x, info = _solve_dense(A.toarray(), b, rows, knots, degree, column_map, N, rank_rtol)
    else:
        x, info = _solve_large(A, b, rows, knots, degree, column_map, N, rank_rtol)
    cp = x if column_map is None else x[column_map]
    return Solution(control_points=cp, n_equations=k, n_unknowns=N, **info)


def _classify(rank: int, k: int, N: int) -> str:
    if rank == k and rank < N:
        return "underdetermined"
    if rank == k == N:
        return "determined"
    if rank == N and k > N:
        return "overdetermined"
    return "singular"


def _solve_dense(A, b, rows, knots, degree, column_map, N, rtol):
    k = A.shape[0]
    s = np.linalg.svd(A, compute_uv=False)
    rank = int(np.sum(s > rtol * s[0])) if s.size and s[0] > 0 else 0
    system = _classify(rank, k, N)
    if system == "singular":
        raise _singular(f"rank {rank} for {k} equations in {N} unknowns", _dependent_rows(A, b, rank, rows))
    cond = float(s[0] / s[-1])
    if system == "determined":
        x = np.linalg.solve(A, b)
        return x, dict(system=system, rank=rank, exact=True, method="dense LU", _condition=cond)
    if system == "underdetermined":
        G = fairness_gram(knots, degree, column_map=column_map, n_unknowns=N).toarray()
        x = _kkt_dense(G, A, b)
        return x, dict(system=system, rank=rank, exact=True, method="dense KKT, min ∫|R''|² dt", _condition=cond)
    # overdetermined
    w = np.sqrt(rows.weights)
    hard = rows.hard
    if not np.any(hard):
        x, *_ = np.linalg.lstsq(A * w[:, None], b * w[:, None], rcond=None)
        sw = np.linalg.svd(A * w[:, None], compute_uv=False)
        return x, dict(system=system, rank=rank, exact=False, method="dense least squares (SVD)", _condition=float(sw[0] / sw[-1]))
    H, h = A[hard], b[hard]
    S, sv = A[~hard] * w[~hard, None], b[~hard] * w[~hard, None]
    sh = np.linalg.svd(H, compute_uv=False)
    rank_h = int(np.sum(sh > rtol * sh[0]))
    if rank_h < H.shape[0]:
        idx = np.nonzero(hard)[0]
        sub = Rows(*(getattr(rows, f)[idx] for f in Rows.__slots__))
        raise _singular(f"rank {rank_h} for {H.shape[0]} exact equations", _dependent_rows(H, h, rank_h, sub))
    x = _kkt_dense(S.T @ S, H, h, rhs_top=S.T @ sv)
    return x, dict(system=system, rank=rank, exact=False, method="dense equality-constrained least squares (KKT)", _condition=cond)


def _kkt_dense(G: np.ndarray, A: np.ndarray, b: np.ndarray, rhs_top: np.ndarray | None = None) -> np.ndarray:
    """Minimize xᵀGx - 2 xᵀ rhs_top subject to A x = b: [[G, Aᵀ], [A, 0]] [x; λ] = [rhs_top; b]."""
    N, k = G.shape[0], A.shape[0]
    # Any positive scaling of G gives the same x; matching ||A||² keeps the KKT matrix balanced.
    scale = (np.abs(A).max() ** 2) / max(np.abs(G).max(), 1e-300)
    K = np.zeros((N + k, N + k))
    K[:N, :N] = G * scale
    K[:N, N:] = A.T
    K[N:, :N] = A
    rhs = np.zeros((N + k, b.shape[1]))
    if rhs_top is not None:
        rhs[:N] = rhs_top * scale
    rhs[N:] = b
    sK = np.linalg.svd(K, compute_uv=False)
    if sK[-1] <= DEFAULT_RANK_RTOL * sK[0]:
        raise SingularSystemError(
            "constraints must fix the curve's linear part (a straight line in t leaves ∫|R''|² dt unchanged); "
            f"got a singular KKT system (condition {sK[0] / max(sK[-1], 1e-300):.3g})"
        )
    return np.linalg.solve(K, rhs)[:N]


# ---------------------------------------------------------------------------- large systems
def _to_band(A: sp.csr_matrix) -> tuple[np.ndarray, int, int] | None:
    """LAPACK general band storage (with kl extra rows for the LU) of a square sparse A."""
    C = A.tocoo()
    off = C.col - C.row
    ku = int(max(off.max(), 0))
    kl = int(max(-off.min(), 0))
    if kl + ku > 64:
        return None
    n = A.shape[1]
    ab = np.zeros((2 * kl + ku + 1, n))
    ab[kl + ku + C.row - C.col, C.col] = C.data
    return ab, kl, ku


def _banded_lu(A: sp.csr_matrix, b: np.ndarray, rtol: float) -> tuple[np.ndarray, Any, str]:
    """Solve a square banded system with LAPACK dgbtrf/dgbtrs; return (x, 1-norm condition)."""
    band = _to_band(A)
    if band is None:  # e.g. periodic rows wrapping around: SuperLU keeps the fill O(N)
        try:
            lu = spla.splu(A.tocsc())
        except RuntimeError as exc:
            raise SingularSystemError(f"constraints must be linearly independent; got a singular system ({exc})") from None
        x = lu.solve(np.ascontiguousarray(b))
        d = np.abs(lu.U.diagonal())
        if d.min() <= rtol * d.max():
            raise SingularSystemError(f"constraints must be linearly independent; got a pivot ratio {d.min() / d.max():.3g}")
        return x, (lambda: _splu_condition(A, lu)), "sparse LU (SuperLU)"
    ab, kl, ku = band
    x, condition = _band_lu_solve(ab, kl, ku, b, rtol, lambda: float(abs(A).sum(axis=0).max()))
    return x, condition, "banded LU (LAPACK dgbtrf)"


def _band_lu_solve(
    ab: np.ndarray, kl: int, ku: int, b: np.ndarray, rtol: float, norm1: Callable[[], float]
) -> tuple[np.ndarray, Callable[[], float]]:
    """Solve a square system in LAPACK band storage (dgbtrf/dgbtrs), judging its rank by the pivots.

    ``ab`` has ``kl`` extra rows for the LU and is overwritten.  Returns x and a function
    giving the 1-norm condition estimate ``norm1() * est(||A^-1||_1)`` (Higham's estimator,
    scipy ``onenormest``, on band LU solves), computed only when called.
    """
    N = ab.shape[1]
    lu, piv, info = sla.lapack.dgbtrf(ab, kl, ku, overwrite_ab=1)
    if info > 0:
        raise SingularSystemError(f"constraints must be linearly independent; got an exactly singular system (pivot {info})")
    # Rank from the pivots of U (row kl + ku of the LU band); the condition itself is estimated
    # on demand.  (LAPACK dgbcon would give it directly, but scipy's wrapper of it takes time
    # quadratic in N: 4 s at N = 8e4, measured.)
    d = np.abs(lu[kl + ku])
    if d.min() <= rtol * d.max():
        raise SingularSystemError(f"constraints must be linearly independent; got an LU pivot ratio {d.min() / d.max():.3g}")
    x, info = sla.lapack.dgbtrs(lu, kl, ku, np.array(b, order="F"), piv)

    def condition() -> float:
        def solve(v: np.ndarray, trans: int = 0) -> np.ndarray:
            v = np.asarray(v, dtype=float)
            y, _ = sla.lapack.dgbtrs(lu, kl, ku, np.array(v.reshape(N, -1), order="F"), piv, trans=trans)
            return y.reshape(v.shape)

        inv = spla.LinearOperator((N, N), matvec=solve, rmatvec=lambda v: solve(v, 1), matmat=solve, dtype=float)
        return float(norm1() * spla.onenormest(inv))

    return x, condition


def _square_banded_direct(knots, degree, rows, N, rtol):
    """Square system straight into LAPACK band storage from the row stencils (no sparse matrix).

    Rows are equilibrated (divided by their largest entry) as in :func:`solve_constraints`.
    Returns None when the rows are not banded (then the sparse path takes over).
    """
    first, vals = basis_derivative_rows(knots, degree, rows.params, rows.orders)
    rmax = np.abs(vals).max(axis=1)
    if np.any(rmax == 0):
        return None
    vals = vals / rmax[:, None]
    b = rows.values / rmax[:, None]
    k = first.shape[0]
    base = first - np.arange(k)  # column offset of each row's first stencil entry
    nz = vals != 0
    offs = [base[nz[:, a]] + a for a in range(degree + 1) if nz[:, a].any()]
    ku = int(max(max(o.max() for o in offs), 0))
    kl = int(max(-min(o.min() for o in offs), 0))
    if kl + ku > 64:
        return None
    ab = np.zeros((2 * kl + ku + 1, N))
    colsum = np.zeros(N)
    rows_idx = np.arange(k)
    for a in range(degree + 1):  # one stencil column at a time: A[r, first_r + a] = vals[r, a]
        sel = nz[:, a]
        c = first[sel] + a
        ab[kl + ku + rows_idx[sel] - c, c] = vals[sel, a]
        colsum += np.bincount(c, weights=np.abs(vals[sel, a]), minlength=N)
    x, condition = _band_lu_solve(ab, kl, ku, b, rtol, lambda: float(colsum.max()))
    return x, dict(system="determined", rank=N, exact=True, method="banded LU (LAPACK dgbtrf)", _condition=condition)


def _splu_condition(A: sp.spmatrix, lu: Any) -> float:
    """1-norm condition estimate ||A||_1 * est(||A^-1||_1) (Higham's estimator, scipy onenormest)."""
    n = A.shape[0]
    inv = spla.LinearOperator((n, n), matvec=lu.solve, rmatvec=lambda v: lu.solve(v, trans="T"), dtype=float)
    return float(abs(A).sum(axis=0).max() * spla.onenormest(inv))


def _sym_band_upper(M: sp.spmatrix, u: int) -> np.ndarray:
    C = sp.triu(M).tocoo()
    n = M.shape[0]
    ab = np.zeros((u + 1, n))
    ab[u + C.row - C.col, C.col] = C.data
    return ab


def _banded_condition_sym(ab_upper: np.ndarray) -> float:
    """1-norm condition estimate of an SPD band matrix given in upper form (LAPACK dpbtrf/dpbtrs solves in Higham's estimator)."""
    u = ab_upper.shape[0] - 1
    n = ab_upper.shape[1]
    colsum = np.abs(ab_upper[u]).copy()
    for d in range(1, u + 1):  # entry A[i, i + d] sits in column i + d (upper) and column i (lower)
        colsum[d:] += np.abs(ab_upper[u - d, d:])
        colsum[: n - d] += np.abs(ab_upper[u - d, d:])
    c, info = sla.lapack.dpbtrf(np.asfortranarray(ab_upper))
    if info != 0:
        return float("inf")

    def solve(v: np.ndarray) -> np.ndarray:
        v = np.asarray(v, dtype=float)
        x, _ = sla.lapack.dpbtrs(c, np.array(v.reshape(n, -1), order="F"))
        return x.reshape(v.shape)

    inv = spla.LinearOperator((n, n), matvec=solve, rmatvec=solve, matmat=solve, dtype=float)
    return float(colsum.max() * spla.onenormest(inv))


def _normal_cholesky(ab: np.ndarray, rtol: float) -> np.ndarray:
    """Banded Cholesky factor (upper form) of a normal matrix, its rank judged by the pivots."""
    try:
        chol = sla.cholesky_banded(ab, check_finite=False)
    except np.linalg.LinAlgError as exc:
        raise SingularSystemError(f"constraints must determine every control point; got a singular normal matrix ({exc})") from None
    dg = chol[-1] ** 2
    if dg.min() <= rtol * dg.max():
        raise SingularSystemError(f"constraints must determine every control point; got a Cholesky pivot ratio {dg.min() / dg.max():.3g}")
    return chol


def _banded_least_squares(knots, degree, rows, N, rtol):
    """min sum_r w_r |row_r q - b_r|² by banded Cholesky of the normal equations, O(k + N).

    The normal matrix AᵀWA has bandwidth ``degree``; its upper band is accumulated with
    ``np.bincount`` straight from the row stencils (no k x N matrix, sparse or dense).  Rows that
    share one stencil (uniform knots, parameters on knots: Eqs. 11 and 15) contribute through a
    single weighted count per stencil.  One step of iterative refinement with the true residual
    follows (semi-normal equations), which brings the answer to the accuracy of a QR-based
    solve for the moderate condition numbers of these systems.  The condition reported is
    sqrt(κ₁(AᵀWA)), Higham's 1-norm estimate for the normal matrix square-rooted: an
    estimate of κ₂(W^½ A).
    """
    p = degree
    first, vals, group, stencils = _grouped_rows(knots, p, rows.params, rows.orders)
    w = rows.weights
    b = rows.values
    d = b.shape[1]
    parts = [(np.nonzero(group == g)[0], st) for g, st in enumerate(stencils)]
    rest = np.nonzero(group < 0)[0]

    def count(idx: np.ndarray, weights: np.ndarray, shift: int) -> np.ndarray:
        c = np.bincount(first[idx], weights=weights, minlength=N)
        out = np.zeros(N)
        out[shift:] = c[: N - shift]
        return out

    ab = np.zeros((p + 1, N))
    for idx, st in parts:
        cw = np.bincount(first[idx], weights=w[idx], minlength=N)
        for a in range(p + 1):
            for c in range(a, p + 1):
                ab[p - (c - a), c:] += st[a] * st[c] * cw[: N - c]
    if rest.size:
        wv = vals[rest] * w[rest, None]
        for a in range(p + 1):
            for c in range(a, p + 1):
                ab[p - (c - a)] += count(rest, wv[:, a] * vals[rest, c], c)

    def at_b(res: np.ndarray) -> np.ndarray:
        out = np.zeros((N, d))
        for j in range(d):
            for idx, st in parts:
                cw = np.bincount(first[idx], weights=w[idx] * res[idx, j], minlength=N)
                for a in range(p + 1):
                    out[a:, j] += st[a] * cw[: N - a]
            if rest.size:
                for a in range(p + 1):
                    out[:, j] += count(rest, w[rest] * vals[rest, a] * res[rest, j], a)
        return out

    def apply(x: np.ndarray) -> np.ndarray:
        out = np.empty((first.shape[0], d))
        for idx, st in parts:  # a correlation of x with the stencil, read at the rows' first columns
            full = sum(st[a] * x[a : N - p + a] for a in range(p + 1))
            out[idx] = full[first[idx]]
        if rest.size:
            acc = np.zeros((rest.size, d))
            for a in range(p + 1):
                acc += vals[rest, a : a + 1] * x[first[rest] + a]
            out[rest] = acc
        return out

    rhs = at_b(b)
    chol = _normal_cholesky(ab, rtol)
    x = sla.cho_solve_banded((chol, False), rhs, check_finite=False)
    x = x + sla.cho_solve_banded((chol, False), at_b(b - apply(x)), check_finite=False)
    return x, dict(
        system="overdetermined", rank=N, exact=False, method="banded normal equations (Cholesky) + refinement",
        _condition=lambda: float(np.sqrt(_banded_condition_sym(ab))),
    )


def _solve_large(A, b, rows, knots, degree, column_map, N, rtol):
    k = A.shape[0]
    if k == N:
        x, cond, method = _banded_lu(A, b, rtol)
        return x, dict(system="determined", rank=N, exact=True, method=method, _condition=cond)
    if k > N and not np.any(rows.hard):
        w = rows.weights
        Aw = sp.diags(w) @ A
        M = (A.T @ Aw).tocsr()
        rhs = A.T @ (b * w[:, None])
        C = M.tocoo()
        u = int((C.col - C.row).max())
        ab = _sym_band_upper(M, u)
        chol = _normal_cholesky(ab, rtol)
        x = sla.cho_solve_banded((chol, False), rhs)
        # One step of iterative refinement with the true residual (the semi-normal equations).
        r = b - A @ x
        x = x + sla.cho_solve_banded((chol, False), A.T @ (r * w[:, None]))
        return x, dict(
            system="overdetermined", rank=N, exact=False, method="banded normal equations (Cholesky) + refinement",
            _condition=lambda: float(np.sqrt(_banded_condition_sym(ab))),
        )
    # Underdetermined, or least squares with exact rows: sparse KKT system through SuperLU.
    if k < N:
        G = fairness_gram(knots, degree, column_map=column_map, n_unknowns=N)
        H, h, top = A, b, np.zeros((N, b.shape[1]))
        system, exact, method = "underdetermined", True, "sparse KKT (SuperLU), min ∫|R''|² dt"
    else:
        w = rows.weights
        hard = rows.hard
        H, h = A[hard], b[hard]
        S = sp.diags(np.sqrt(w[~hard])) @ A[~hard]
        G = (S.T @ S).tocsr()
        top = S.T @ (b[~hard] * np.sqrt(w[~hard])[:, None])
        system, exact, method = "overdetermined", False, "sparse equality-constrained least squares (KKT, SuperLU)"
    scale = (abs(H).max() ** 2) / max(abs(G).max(), 1e-300)
    K = sp.bmat([[G * scale, H.T], [H, None]]).tocsc()
    rhs = np.vstack([top * scale, h])
    try:
        lu = spla.splu(K)
    except RuntimeError as exc:
        raise SingularSystemError(f"constraints must be linearly independent; got a singular KKT system ({exc})") from None
    d = np.abs(lu.U.diagonal())
    if d.min() <= rtol * d.max():
        raise SingularSystemError(f"constraints must be linearly independent; got a KKT pivot ratio {d.min() / d.max():.3g}")
    x = lu.solve(rhs)[:N]
    rank = H.shape[0] if system == "underdetermined" else N
    # Same quantity as the dense path reports, κ₂ of the constraint matrix, estimated on demand
    # as sqrt(κ₁(A Aᵀ)) (underdetermined: A has full row rank) or sqrt(κ₁(Aᵀ A)).
    gram = (A @ A.T) if system == "underdetermined" else (A.T @ A)
    return x, dict(system=system, rank=rank, exact=exact, method=method, _condition=lambda: float(np.sqrt(_gram_condition(gram))))


def _gram_condition(M: sp.spmatrix) -> float:
    """1-norm condition estimate of a symmetric positive-definite sparse matrix."""
    C = M.tocoo()
    u = int(np.abs(C.col - C.row).max())
    if u <= 64:
        return _banded_condition_sym(_sym_band_upper(M, u))
    lu = spla.splu(M.tocsc())
    return _splu_condition(M, lu)


# ---------------------------------------------------------------------------- natural ends, uniform
def natural_uniform_matrix(m: int) -> np.ndarray:
    """Upper band form (3, m - 2) of the SPD pentadiagonal matrix of Eqs. (11)–(14).

    Unknowns q_3 ... q_m (q_2 = P_0 and q_{m+1} = P_{m-1} follow from the first and last rows).
    Row i (given point i = 1 ... m-2) of Eq. (11) times 120 reads
    q_i + 26 q_{i+1} + 66 q_{i+2} + 26 q_{i+3} + q_{i+4}; substituting q_1 = 2 q_2 - q_3 and
    q_{m+2} = 2 q_{m+1} - q_m (Eq. 14) takes 1 off the first and the last diagonal entry, which
    leaves a symmetric, strictly diagonally dominant (65 > 54), hence positive-definite matrix.
    """
    M = m - 2
    ab = np.empty((3, M))
    ab[0] = 1.0
    ab[1] = 26.0
    ab[2] = 66.0
    ab[2, 0] -= 1.0
    ab[2, -1] -= 1.0
    return ab


_HEAD = 64


@lru_cache(maxsize=1)
def _natural_factor_head() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leading rows of the Cholesky factor of :func:`natural_uniform_matrix`.

    The matrix is Toeplitz [1, 26, 66, 26, 1] except for its first and last diagonal entry, so
    its Cholesky factor L (row i: L[i, i-2], L[i, i-1], L[i, i]) converges geometrically to the
    spectral factor of 66 + 52 cos θ + 2 cos 2θ: the rate is the square of the larger root of the
    Euler–Frobenius polynomial z⁴ + 26 z³ + 66 z² + 26 z + 1 (|z| ≈ 0.4306, rate ≈ 0.185), so
    after ``_HEAD`` = 64 rows the entries are constant to the last bit.  The last diagonal entry
    (66 - 1 again) touches nothing but the last row of L.  Returns (diag, sub1, sub2) for rows
    0 ... _HEAD + 1, from LAPACK ``dpbtrf``.
    """
    ab = natural_uniform_matrix(_HEAD + 4)
    c, info = sla.lapack.dpbtrf(np.asfortranarray(ab))
    out = (c[2, : _HEAD + 2].copy(), c[1, : _HEAD + 2].copy(), c[0, : _HEAD + 2].copy())
    for a in out:
        a.setflags(write=False)
    return out


def _zi(a: np.ndarray, prev: np.ndarray) -> np.ndarray:
    """lfilter state continuing a0 y_n + a1 y_{n-1} + a2 y_{n-2} = x_n from prev = (d, 2) rows [y_{n-1}, y_{n-2}]."""
    from scipy.signal import lfiltic

    return np.stack([lfiltic([1.0], a, prev[j]) for j in range(prev.shape[0])], axis=0)


def _natural_solve_toeplitz(rhs: np.ndarray) -> np.ndarray:
    """Solve natural_uniform_matrix(m) x = rhs for rhs of shape (d, M), M >= 2 _HEAD + 4, in O(M).

    Banded Cholesky A = L Lᵀ using the factor's steady state (:func:`_natural_factor_head`):
    the first ``_HEAD`` rows of the forward and back substitutions run with the exact leading
    factor, the rest as constant-coefficient recursions (``scipy.signal.lfilter``, compiled),
    and the last row with its own diagonal.  Agrees with LAPACK ``dpbsv`` to rounding, about
    3–4 times faster (LAPACK's unblocked kd = 2 code makes BLAS calls per column).
    """
    from scipy.signal import lfilter

    d, M = rhs.shape
    K = _HEAD
    diag, off1, off2 = _natural_factor_head()
    D, L1, L2 = diag[K], off1[K], off2[K]
    a = np.array([D, L1, L2])
    y = np.empty_like(rhs)
    for i in range(K):  # forward substitution L y = rhs, transient rows
        v = rhs[:, i].copy()
        if i >= 1:
            v -= off1[i] * y[:, i - 1]
        if i >= 2:
            v -= off2[i] * y[:, i - 2]
        y[:, i] = v / diag[i]
    y[:, K : M - 1], _ = lfilter([1.0], a, rhs[:, K : M - 1], axis=1, zi=_zi(a, np.stack([y[:, K - 1], y[:, K - 2]], axis=1)))
    d_last = np.sqrt(65.0 - L1 * L1 - L2 * L2)
    y[:, M - 1] = (rhs[:, M - 1] - L1 * y[:, M - 2] - L2 * y[:, M - 3]) / d_last
    x = np.empty_like(rhs)  # back substitution Lᵀ x = y
    x[:, M - 1] = y[:, M - 1] / d_last
    x[:, M - 2] = (y[:, M - 2] - L1 * x[:, M - 1]) / D
    seg, _ = lfilter([1.0], a, y[:, K : M - 2][:, ::-1], axis=1, zi=_zi(a, np.stack([x[:, M - 2], x[:, M - 1]], axis=1)))
    x[:, K : M - 2] = seg[:, ::-1]
    for i in range(K - 1, -1, -1):
        x[:, i] = (y[:, i] - off1[i + 1] * x[:, i + 1] - off2[i + 2] * x[:, i + 2]) / diag[i]
    return x


def natural_uniform(points: np.ndarray) -> tuple[np.ndarray, Callable[[], float]]:
    """Control points q_0 ... q_{m+3} of the natural-end interpolant on the paper's uniform knots.

    Eq. (11) at t = 0 ... m-1 with R'' = R'''' = 0 at both ends (Eqs. 12–13), solved through the
    Eq. (14) substitution by banded Cholesky: O(m) time and memory, no m x m matrix (for
    m > 2 _HEAD + 5 with the factor's steady state, :func:`_natural_solve_toeplitz`; below that
    ``scipy.linalg.solveh_banded``).  Returns the control points and a function giving the
    1-norm condition estimate of the factored matrix (Higham's estimator on band solves, computed
    only when called; the matrix is fixed, its condition stays below 120 / 16 = 7.5).
    """
    P = points
    m, d = P.shape
    q = np.empty((m + 4, d))
    q[2] = P[0]
    q[m + 1] = P[m - 1]
    M = m - 2
    if M > 0:
        rhs = 120.0 * P[1 : m - 1].T  # (d, M): one contiguous row per coordinate
        rhs[:, 0] -= 28.0 * P[0]
        rhs[:, -1] -= 28.0 * P[m - 1]
        if M >= 2:
            rhs[:, 1] -= P[0]
            rhs[:, -2] -= P[m - 1]
        if M >= 4096:  # below this LAPACK dpbsv is as fast as the two recursions
            q[3 : m + 1] = _natural_solve_toeplitz(rhs).T
        elif M >= 2:
            q[3 : m + 1] = sla.solveh_banded(natural_uniform_matrix(m), rhs.T, check_finite=False)
        else:
            q[3] = rhs[:, 0] / 64.0  # m = 3: one equation, 66 - 1 - 1
    # Eq. (14), in an order that also works for m = 2 (where the two ends share points)
    q[1] = 2 * q[2] - q[3]
    q[m + 2] = 2 * q[m + 1] - q[m]
    q[0] = 2 * q[2] - q[4]
    q[m + 3] = 2 * q[m + 1] - q[m - 1]

    def condition() -> float:
        if M <= 1:
            return 1.0
        return _banded_condition_sym(natural_uniform_matrix(m))

    return q, condition
