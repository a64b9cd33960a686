"""The linear-constraint engine behind curve generation (paper §3).

Every generation method states *constraint rows* (:class:`fairspline._rows.Rows`) on the control
points of a B-spline with a fixed knot vector -- a position R(t) = P, a derivative dⁿR/dtⁿ(t) = v
of order 1–4, an end condition R''(t) = 0 -- and hands them to :func:`solve_constraints`, which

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
banded or sparse in O(N) and their rank is judged from the factorization (the band solves are
:mod:`fairspline._banded`): LAPACK ``dgbtrf`` / ``dgbtrs`` with Higham's 1-norm condition
estimator (``onenormest``) for square banded systems, a banded Cholesky factor of the normal
equations for least squares (condition estimated as the square root of the normal matrix's
1-norm condition), SuperLU for the KKT and periodic cases.

The natural-end interpolation of Eqs. (11)–(14) on uniform knots has its own path,
:func:`natural_uniform`: with Eq. (14) substituted the system is symmetric positive-definite
pentadiagonal and is solved by banded Cholesky in O(m) time and memory (for large m through the
steady state of its Cholesky factor, :func:`natural_solve_toeplitz`).  On chord and centripetal
knots the same conditions go through :func:`natural_banded`, which on the compiled core solves
them without stating the rows.

Shared with :mod:`fairspline.generation` (the only caller) and the tests.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from . import _backend, _banded
from ._numeric import gauss_legendre
from ._rows import Rows, assemble, basis_derivative_rows, grouped_rows
from .errors import SingularSystemError

__all__ = [
    "DEFAULT_RANK_RTOL",
    "DENSE_MAX_UNKNOWNS",
    "Solution",
    "fairness_gram",
    "natural_banded",
    "natural_solve_toeplitz",
    "natural_uniform",
    "natural_uniform_matrix",
    "solve_constraints",
]

#: Singular values below ``DEFAULT_RANK_RTOL * sigma_max`` count as zero.  A condition number of
#: 1e12 leaves about four significant digits in double precision; the ill-conditioned but
#: legitimate gradient placements of SPEC §10 (about 4e9) stay well inside.
DEFAULT_RANK_RTOL = 1e-12

#: Systems with at most this many unknowns are solved densely through the SVD (exact rank,
#: 2-norm condition, names of dependent rows); larger ones banded or sparse in O(N).
DENSE_MAX_UNKNOWNS = 300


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


def _singular(got: str) -> SingularSystemError:
    return SingularSystemError(f"constraints must be linearly independent; got {got}")


def _independent(fn: Callable[[], Any]) -> Any:
    """Run a banded solve; its breakdown means the constraints are linearly dependent."""
    try:
        return fn()
    except np.linalg.LinAlgError as exc:
        raise _singular(str(exc)) from None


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
        x, info = _least_squares(_stencil_rows(knots, degree, rows, N), rows.values, N, rank_rtol)
        return Solution(control_points=x, n_equations=k, n_unknowns=N, **info)
    # Sort rows by parameter so the matrix is banded (ties keep the caller's order): rows
    # already in order (the natural-end rows, for one) stay as they are, which is what the
    # stable sort would give.
    if not bool(np.all(rows.params[1:] >= rows.params[:-1])):
        order = np.lexsort((np.arange(len(rows)), rows.params))
        rows = rows.take(order)
    if N > dense_max and k == N and column_map is None:
        out = _square_banded_direct(knots, degree, rows, N, rank_rtol)
        if out is not None:
            x, info = out
            return Solution(control_points=x, n_equations=k, n_unknowns=N, **info)
    A, b = _equilibrate(assemble(knots, degree, rows, column_map, N), rows.values, rows.hard | (k <= N))
    if N <= dense_max:
        x, info = _solve_dense(A.toarray(), b, rows, knots, degree, column_map, N, rank_rtol)
    else:
        x, info = _solve_large(A, b, rows, knots, degree, column_map, N, rank_rtol)
    cp = x if column_map is None else x[column_map]
    return Solution(control_points=cp, n_equations=k, n_unknowns=N, **info)


def _stencil_rows(knots: np.ndarray, degree: int, rows: Rows, N: int) -> _banded.StencilRows:
    """The rows as stencils for :func:`_banded.solve_normal`.

    On uniform knots the rows at knots share one stencil per order (Eqs. 11 and 15), so AᵀWA
    is accumulated with one weighted count per stencil.
    """
    first, vals, group, stencils = grouped_rows(knots, degree, rows.params, rows.orders)
    return _banded.StencilRows(first, vals, rows.weights, N, group, stencils)


def _equilibrate(A: sp.csr_matrix, b: np.ndarray, exact_rows: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """Divide the rows that must hold exactly by their largest entry.

    Exact rows are all of them unless the system has more rows than unknowns.  Scaling an exact
    equation changes neither the solution nor the rank, but derivative rows on short knot spans
    (scale 1/h^nu) would otherwise inflate the condition.
    """
    if not np.any(exact_rows):
        return A, b
    rmax = np.asarray(abs(A).max(axis=1).todense()).ravel()
    scale = np.where(exact_rows & (rmax > 0), 1.0 / np.where(rmax > 0, rmax, 1.0), 1.0)
    return (sp.diags(scale) @ A).tocsr(), b * scale[:, None]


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
        raise _singular(f"rank {rank} for {k} equations in {N} unknowns: {_dependent_rows(A, b, rank, rows)}")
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
        sub = rows.take(idx)
        raise _singular(f"rank {rank_h} for {H.shape[0]} exact equations: {_dependent_rows(H, h, rank_h, sub)}")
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
#: Widest band (kl + ku) solved by banded LU or judged by banded Cholesky; wider (periodic rows
#: wrapping around) goes to SuperLU, which keeps the fill O(N).
_MAX_BAND = 64


def _square_banded_direct(knots, degree, rows, N, rtol):
    """Square system straight into LAPACK band storage from the row stencils (no sparse matrix).

    Rows are equilibrated (divided by their largest entry) as in :func:`solve_constraints`.
    Returns None when the rows are not banded (then the sparse path takes over).  On the
    compiled backend the rows are assembled and solved in one call (``rust/src/interp.rs``:
    the same rows, band and pivot test, by LU with partial pivoting).
    """
    if _backend.core is not None:
        return _square_banded_compiled(_backend.core, knots, degree, rows, N, rtol)
    first, vals = basis_derivative_rows(knots, degree, rows.params, rows.orders)
    rmax = np.abs(vals).max(axis=1)
    if np.any(rmax == 0):
        return None
    vals = vals / rmax[:, None]
    b = rows.values / rmax[:, None]
    r, a = np.nonzero(vals)  # one stencil entry A[r, first_r + a] = vals[r, a] per non-zero
    band = _banded.to_band(r, first[r] + a, vals[r, a], N, form="lu", max_width=_MAX_BAND)
    if band is None:
        return None
    x, condition = _independent(lambda: _banded.solve_lu(*band, b, rtol))
    return x, dict(system="determined", rank=N, exact=True, method="banded LU (LAPACK dgbtrf)", _condition=condition)


def _band_args(knots, degree, rows) -> tuple:
    """The arguments of the compiled core's ``square_band_solve`` for ``rows`` (before ``solve``)."""
    return (knots, degree, rows.params, rows.orders, np.ascontiguousarray(rows.values, dtype=float), _MAX_BAND)


def _judge_compiled(info: int, pivots: np.ndarray, rtol: float) -> None:
    """Refuse a compiled band LU that met an exactly zero pivot (LAPACK's ``info``) or whose
    pivots' ratio is at most ``rtol`` (the numpy path's test and message)."""
    if info:
        raise np.linalg.LinAlgError(f"an exactly singular system (pivot {info})")
    _banded.check_pivots(pivots, rtol, "an LU")


def _compiled_condition(core: Any, args: tuple, N: int) -> float:
    """The 1-norm condition estimate of the equilibrated band the compiled core assembles for
    ``args``: LAPACK factors it again, as the numpy path does.  The band is assembled again here
    rather than kept with the result (its memory)."""
    _, ab, kl, ku, _, _ = core.square_band_solve(*args, False)
    lu, piv = _banded.lu_factor(np.vstack([np.zeros((kl, N)), ab]), kl, ku, overwrite=True)
    return _banded.lu_condition(lu, piv, kl, ku, _banded.band_norm1(ab))


def _square_banded_compiled(core: Any, knots, degree, rows, N, rtol):
    """:func:`_square_banded_direct` on the compiled core; the condition estimate (on demand)
    factors the same equilibrated band with LAPACK, as the numpy path does."""
    args = _band_args(knots, degree, rows)
    out = core.square_band_solve(*args, True)
    if out is None:
        return None
    x, _, _, _, udiag, info = out
    _independent(lambda: _judge_compiled(info, udiag, rtol))
    method = "banded LU (compiled core, partial pivoting)"
    return x, dict(system="determined", rank=N, exact=True, method=method,
                   _condition=lambda: _compiled_condition(core, args, N))


def natural_banded(
    knots: np.ndarray, points: np.ndarray, params: np.ndarray, rows: Callable[[], Rows], rank_rtol: float = DEFAULT_RANK_RTOL
) -> Solution:
    """The natural-end quintic interpolant on the clamped knots at ``params`` (Eqs. 11-13).

    ``rows`` gives the rows (``_natural.natural_rows``: Eq. (11) at every point, R'' = R'''' = 0
    at both ends next to their end point), solved by :func:`solve_constraints`.  On the compiled
    core, for systems past the dense size, the same rows are solved in one call without being
    stated (``rust/src/interp.rs``: each row evaluated where the banded LU reaches it; the same
    equilibration, pivots and sums as the general compiled path, so the same result); ``rows``
    is then called only if the condition number is asked for, or when that call hands the
    system back (a zero row, say).
    """
    core = _backend.core
    N = len(knots) - 6
    if core is not None and N > DENSE_MAX_UNKNOWNS:
        out = core.natural_band_solve(knots, params, np.ascontiguousarray(points, dtype=float))
        if out is not None:
            x, _, _, pivot_min, pivot_max, info = out
            # the smallest and largest |pivot| stand for U's diagonal: the same test and message
            _independent(lambda: _judge_compiled(info, np.array([pivot_min, pivot_max]), rank_rtol))
            method = "banded LU (compiled core, partial pivoting)"
            return Solution(
                control_points=x, system="determined", rank=N, n_equations=N, n_unknowns=N, exact=True,
                method=method, _condition=lambda: _compiled_condition(core, _band_args(knots, 5, rows()), N),
            )
    return solve_constraints(knots, 5, rows(), rank_rtol=rank_rtol)


def _square_sparse(A: sp.csr_matrix, b: np.ndarray, rtol: float) -> tuple[np.ndarray, Any, str]:
    """Solve a square sparse system: banded LU when it is banded, SuperLU otherwise."""
    band = _banded.from_sparse(A, form="lu", max_width=_MAX_BAND)
    if band is not None:
        x, condition = _independent(lambda: _banded.solve_lu(*band, b, rtol))
        return x, condition, "banded LU (LAPACK dgbtrf)"
    # e.g. periodic rows wrapping around: SuperLU keeps the fill O(N)
    try:
        lu = spla.splu(A.tocsc())
    except RuntimeError as exc:
        raise _singular(f"a singular system ({exc})") from None
    x = lu.solve(np.ascontiguousarray(b))
    _independent(lambda: _banded.check_pivots(lu.U.diagonal(), rtol, "a"))
    return x, (lambda: _splu_condition(A, lu)), "sparse LU (SuperLU)"


def _splu_condition(A: sp.spmatrix, lu: Any) -> float:
    """1-norm condition estimate ||A||_1 * est(||A^-1||_1) (Higham's estimator, scipy onenormest)."""
    n = A.shape[0]
    inv = spla.LinearOperator((n, n), matvec=lu.solve, rmatvec=lambda v: lu.solve(v, trans="T"), dtype=float)
    return float(abs(A).sum(axis=0).max() * spla.onenormest(inv))


def _least_squares(op: _banded.StencilRows | _banded.SparseRows, b: np.ndarray, N: int, rtol: float):
    """Plain weighted least squares through the banded normal equations (:func:`_banded.solve_normal`)."""
    try:
        x, condition = _banded.solve_normal(op, b, rtol)
    except np.linalg.LinAlgError as exc:
        raise SingularSystemError(f"constraints must determine every control point; got {exc}") from None
    return x, dict(
        system="overdetermined", rank=N, exact=False,
        method="banded normal equations (Cholesky) + refinement", _condition=condition,
    )


def _solve_large(A, b, rows, knots, degree, column_map, N, rtol):
    k = A.shape[0]
    if k == N:
        x, cond, method = _square_sparse(A, b, rtol)
        return x, dict(system="determined", rank=N, exact=True, method=method, _condition=cond)
    if k > N and not np.any(rows.hard):
        return _least_squares(_banded.SparseRows(A, rows.weights), b, N, rtol)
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
        raise _singular(f"a singular KKT system ({exc})") from None
    _independent(lambda: _banded.check_pivots(lu.U.diagonal(), rtol, "a KKT"))
    x = lu.solve(rhs)[:N]
    rank = H.shape[0] if system == "underdetermined" else N
    # Same quantity as the dense path reports, κ₂ of the constraint matrix, estimated on demand
    # as sqrt(κ₁(A Aᵀ)) (underdetermined: A has full row rank) or sqrt(κ₁(Aᵀ A)).
    gram = (A @ A.T) if system == "underdetermined" else (A.T @ A)
    return x, dict(system=system, rank=rank, exact=exact, method=method, _condition=lambda: float(np.sqrt(_gram_condition(gram))))


def _gram_condition(M: sp.spmatrix) -> float:
    """1-norm condition estimate of a symmetric positive-definite sparse matrix."""
    band = _banded.from_sparse(M, form="upper", max_width=_MAX_BAND)
    if band is not None:
        return _banded.sym_condition(band[0])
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
    c = _banded.cholesky(ab)
    out = (c[2, : _HEAD + 2].copy(), c[1, : _HEAD + 2].copy(), c[0, : _HEAD + 2].copy())
    for a in out:
        a.setflags(write=False)
    return out


def _zi(a: np.ndarray, prev: np.ndarray) -> np.ndarray:
    """lfilter state continuing a0 y_n + a1 y_{n-1} + a2 y_{n-2} = x_n from prev = (d, 2) rows [y_{n-1}, y_{n-2}]."""
    from scipy.signal import lfiltic

    return np.stack([lfiltic([1.0], a, prev[j]) for j in range(prev.shape[0])], axis=0)


def natural_solve_toeplitz(rhs: np.ndarray) -> np.ndarray:
    """Solve natural_uniform_matrix(m) x = rhs for rhs of shape (d, M), M >= 2 _HEAD + 4, in O(M).

    Banded Cholesky A = L Lᵀ using the factor's steady state (:func:`_natural_factor_head`):
    the first ``_HEAD`` rows of the forward and back substitutions run with the exact leading
    factor, the rest as constant-coefficient recursions (``scipy.signal.lfilter``, compiled),
    and the last row with its own diagonal.  Agrees with LAPACK ``dpbsv`` to rounding and is
    several times faster for large M (LAPACK's unblocked kd = 2 code makes BLAS calls per
    column; measured by ``bench/bench_banded.py``).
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
    M = m - 2 >= 4096 with the factor's steady state, :func:`natural_solve_toeplitz`; below that
    ``scipy.linalg.solveh_banded``).  Returns the control points and a function giving the
    1-norm condition estimate of the factored matrix (Higham's estimator on band solves, computed
    only when called; the matrix is fixed, its condition stays below 120 / 16 = 7.5).
    """
    P = points
    m, d = P.shape
    if _backend.core is not None:  # the same system by banded Cholesky, one compiled pass (rust/src/interp.rs)
        return _backend.core.natural_uniform(np.ascontiguousarray(P, dtype=float)), _natural_condition(m)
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
            q[3 : m + 1] = natural_solve_toeplitz(rhs).T
        elif M >= 2:
            q[3 : m + 1] = _banded.solveh(natural_uniform_matrix(m), rhs.T)
        else:
            q[3] = rhs[:, 0] / 64.0  # m = 3: one equation, 66 - 1 - 1
    # Eq. (14), in an order that also works for m = 2 (where the two ends share points)
    q[1] = 2 * q[2] - q[3]
    q[m + 2] = 2 * q[m + 1] - q[m]
    q[0] = 2 * q[2] - q[4]
    q[m + 3] = 2 * q[m + 1] - q[m - 1]

    return q, _natural_condition(m)


def _natural_condition(m: int) -> Callable[[], float]:
    """The on-demand condition estimate of :func:`natural_uniform_matrix` (m points)."""

    def condition() -> float:
        if m - 2 <= 1:
            return 1.0
        return _banded.sym_condition(natural_uniform_matrix(m))

    return condition
