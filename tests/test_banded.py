"""Banded linear algebra (fairspline._banded) against dense numpy solves.

Oracles: the dense matrix written out entry by entry, np.linalg.solve / lstsq / cond.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

from fairspline import _backend, _banded

RNG = np.random.default_rng(20261215)
BANDS = [(0, 0), (1, 2), (3, 1), (2, 2), (5, 5)]


def _random_band(n, kl, ku, spd=False):
    """Dense n x n matrix with lower / upper bandwidth kl / ku (SPD: symmetric, kl = ku)."""
    A = RNG.normal(size=(n, n))
    i, j = np.indices((n, n))
    A[(j - i > ku) | (i - j > kl)] = 0.0
    if spd:
        A = np.triu(A)
        A = A + A.T
        A += np.diag(np.abs(A).sum(axis=1) + 1.0)  # strictly diagonally dominant
    else:
        A += np.diag(np.where(RNG.random(n) < 0.5, -1, 1) * 2.0)
    return A


def _triplets(A):
    r, c = np.nonzero(A)
    return r, c, A[r, c]


@pytest.mark.parametrize("kl, ku", BANDS)
def test_general_and_lu_storage_place_every_entry(kl, ku):
    A = _random_band(12, kl, ku)
    ab, lo, up = _banded.to_band(*_triplets(A), 12)
    lu_ab, l2, u2 = _banded.to_band(*_triplets(A), 12, form="lu")
    assert (lo, up) == (l2, u2) == (kl, ku)
    assert ab.shape == (kl + ku + 1, 12) and lu_ab.shape == (2 * kl + ku + 1, 12)
    for i, j in zip(*np.nonzero(A)):
        assert ab[ku + i - j, j] == A[i, j] and lu_ab[kl + ku + i - j, j] == A[i, j]
    assert np.count_nonzero(ab) == np.count_nonzero(A) == np.count_nonzero(lu_ab)
    assert _banded.band_norm1(lu_ab) == pytest.approx(np.linalg.norm(A, 1), rel=1e-14)


def test_storage_sums_repeated_entries_and_keeps_the_upper_triangle():
    A = _random_band(10, 2, 2, spd=True)
    r, c, v = _triplets(A)
    # the same matrix with every entry split in two halves
    ab, kl, ku = _banded.to_band(np.r_[r, r], np.r_[c, c], np.r_[v / 2, v / 2], 10, form="upper")
    assert (kl, ku) == (0, 2)
    for d in range(3):
        np.testing.assert_allclose(ab[2 - d, d:], np.diag(A, d), rtol=1e-15)
    assert _banded.band_norm1(ab, symmetric=True) == pytest.approx(np.linalg.norm(A, 1), rel=1e-14)
    same = _banded.from_sparse(sp.csr_matrix(A), form="upper")[0]
    np.testing.assert_allclose(same, ab, rtol=1e-15)


def test_storage_refuses_wide_bands_and_handles_an_empty_matrix():
    A = np.eye(8)
    A[0, 7] = A[7, 0] = 1.0  # wraps around: kl + ku = 14
    assert _banded.from_sparse(sp.csr_matrix(A), form="lu", max_width=13) is None
    assert _banded.from_sparse(sp.csr_matrix(A), form="lu", max_width=14)[1:] == (7, 7)
    ab, kl, ku = _banded.from_sparse(sp.csr_matrix((4, 4)), form="upper")
    assert (kl, ku) == (0, 0) and ab.shape == (1, 4) and not ab.any()


@pytest.mark.parametrize("kl, ku", BANDS)
@pytest.mark.parametrize("nrhs", [1, 3])
def test_lu_solve_equals_dense_solve(kl, ku, nrhs):
    n = 40
    A = _random_band(n, kl, ku)
    b = RNG.normal(size=(n, nrhs))
    ab, _, _ = _banded.from_sparse(sp.csr_matrix(A), form="lu")
    ref = np.linalg.solve(A, b)
    x, condition = _banded.solve_lu(ab.copy(), kl, ku, b, 1e-12)
    np.testing.assert_allclose(x, ref, atol=1e-10 * np.abs(ref).max())
    exact = np.linalg.cond(A, 1)
    assert exact / 3 <= condition() <= exact * (1 + 1e-9)  # Higham's estimate: a lower bound, usually tight
    lu, piv = _banded.lu_factor(ab, kl, ku)
    np.testing.assert_allclose(_banded.lu_solve(lu, piv, kl, ku, b[:, 0]), ref[:, 0], atol=1e-10 * np.abs(ref).max())
    xt = _banded.lu_solve(lu, piv, kl, ku, b, trans=1)
    np.testing.assert_allclose(xt, np.linalg.solve(A.T, b), atol=1e-10 * np.abs(xt).max())
    assert _banded.lu_condition(lu, piv, kl, ku, np.linalg.norm(A, 1)) == pytest.approx(condition(), rel=0.5)


def test_lu_reports_singular_and_nearly_singular_matrices():
    A = _random_band(20, 2, 1)
    A[:, 7] = 0.0
    ab = _banded.from_sparse(sp.csr_matrix(A), form="lu")[0]
    with pytest.raises(np.linalg.LinAlgError, match=r"^an exactly singular system \(pivot 8\)$"):
        _banded.lu_factor(ab, 2, 1)
    A[7, 7] = 1e-14 * np.abs(A).max()
    ab = _banded.from_sparse(sp.csr_matrix(A), form="lu")[0]
    with pytest.raises(np.linalg.LinAlgError, match=r"^an LU pivot ratio [0-9.e-]+$"):
        _banded.solve_lu(ab, 2, 1, np.ones((20, 1)), 1e-12)


def test_solve2x2_equals_dense_solve_and_refuses_a_singular_matrix():
    a = RNG.normal(size=(2, 2))
    b = RNG.normal(size=(2, 3))
    np.testing.assert_allclose(_banded.solve2x2(a, b), np.linalg.solve(a, b), rtol=1e-12)
    np.testing.assert_allclose(_banded.solve2x2(a, b[:, 0]), np.linalg.solve(a, b[:, 0]), rtol=1e-12)
    with pytest.raises(np.linalg.LinAlgError, match="singular Schur complement"):
        _banded.solve2x2(np.array([[1.0, 2.0], [2.0, 4.0]]), b)


@pytest.mark.parametrize("u", [0, 1, 2, 5])
@pytest.mark.parametrize("nrhs", [1, 4])
def test_cholesky_and_solveh_equal_dense_solve(u, nrhs):
    n = 50
    A = _random_band(n, u, u, spd=True)
    b = RNG.normal(size=(n, nrhs))
    ab = _banded.from_sparse(sp.csr_matrix(A), form="upper")[0]
    ref = np.linalg.solve(A, b)
    chol = _banded.cholesky(ab)
    R = _dense_upper(chol)
    np.testing.assert_allclose(R.T @ R, A, atol=1e-12 * np.abs(A).max())
    np.testing.assert_allclose(_banded.cho_solve(chol, b), ref, atol=1e-12 * np.abs(ref).max())
    np.testing.assert_allclose(_banded.solveh(ab, b), ref, atol=1e-12 * np.abs(ref).max())
    exact = np.linalg.cond(A, 1)
    assert exact / 3 <= _banded.sym_condition(ab) <= exact * (1 + 1e-9)


def _dense_upper(ab):
    u, n = ab.shape[0] - 1, ab.shape[1]
    R = np.zeros((n, n))
    for d in range(u + 1):
        R[np.arange(n - d), np.arange(d, n)] = ab[u - d, d:]
    return R


def test_cholesky_of_an_indefinite_matrix():
    A = _random_band(12, 1, 1, spd=True)
    A[5, 5] = -1.0
    ab = _banded.from_sparse(sp.csr_matrix(A), form="upper")[0]
    with pytest.raises(np.linalg.LinAlgError):
        _banded.cholesky(ab)
    assert _banded.sym_condition(ab) == np.inf


def _stencil_system(n_rows, n, p, grouped):
    """Rows of p + 1 consecutive entries; with ``grouped`` most of them share two stencils."""
    starts = np.arange(n - p)
    # every start twice (well conditioned), the remaining rows at random starts
    first = np.sort(np.r_[starts, starts, RNG.integers(0, n - p, n_rows - 2 * starts.size)])
    vals = RNG.normal(size=(n_rows, p + 1))
    group = np.full(n_rows, -1)
    stencils = []
    if grouped:
        stencils = [RNG.normal(size=p + 1), RNG.normal(size=p + 1)]
        group[::3] = 0
        group[1::3] = 1
        for g, st in enumerate(stencils):
            vals[group == g] = st
    A = np.zeros((n_rows, n))
    for r in range(n_rows):
        A[r, first[r] : first[r] + p + 1] = vals[r]
    return first, vals, group, stencils, A


@pytest.mark.parametrize("p", [1, 3, 5])
@pytest.mark.parametrize("grouped", [False, True], ids=["plain", "shared-stencils"])
@pytest.mark.parametrize("d", [1, 2, 3])
def test_normal_equations_equal_dense_weighted_least_squares(p, grouped, d):
    n, k = 60, 150
    first, vals, group, stencils, A = _stencil_system(k, n, p, grouped)
    w = RNG.uniform(0.5, 2.0, k)
    b = RNG.normal(size=(k, d))
    sw = np.sqrt(w)[:, None]
    ref, *_ = np.linalg.lstsq(A * sw, b * sw, rcond=None)
    exact = np.sqrt(np.linalg.cond(A.T @ (A * w[:, None]), 1))
    ops = [
        _banded.StencilRows(first, vals, w, n, group, stencils),
        _banded.StencilRows(first, vals, w, n),  # the same rows, no stencil sharing declared
        _banded.SparseRows(sp.csr_matrix(A), w),
    ]
    for op in ops:
        np.testing.assert_allclose(op.apply(ref), A @ ref, atol=1e-12 * np.abs(A @ ref).max())
        np.testing.assert_allclose(op.at_w(b), A.T @ (b * w[:, None]), atol=1e-12 * np.abs(b).max() * k)
        x, condition = _banded.solve_normal(op, b, 1e-12)
        np.testing.assert_allclose(x, ref, atol=1e-10 * np.abs(ref).max())
        assert exact / 3 <= condition() <= exact * (1 + 1e-9)


def test_normal_equations_report_a_rank_deficient_system():
    first, vals, _, _, A = _stencil_system(80, 30, 3, False)
    hit = np.nonzero((first <= 10) & (10 <= first + 3))[0]
    vals[hit, 10 - first[hit]] = 0.0  # no row involves unknown 10 any more
    op = _banded.StencilRows(first, vals, np.ones(80), 30)
    with pytest.raises(np.linalg.LinAlgError, match=r"^a (singular normal matrix|Cholesky pivot ratio)"):
        _banded.solve_normal(op, RNG.normal(size=(80, 2)), 1e-12)


def test_bench_banded_prints_the_side_by_side_table():
    bench = Path(__file__).resolve().parent.parent / "bench"
    out = subprocess.run(
        [sys.executable, "bench_banded.py", "--sizes", "500,5000"], capture_output=True, text=True, timeout=120, cwd=bench
    )
    assert out.returncode == 0, out.stderr
    assert "toeplitz" in out.stdout and " 5000 " in out.stdout


@pytest.mark.parametrize("name", ["numpy", "rust"] if _backend.core is not None else ["numpy"])
def test_solveh_columns_equals_dense_solve(name):
    rng = np.random.default_rng(8)
    n, u = 40, 5
    band = np.triu(np.tril(rng.normal(size=(n, n)), u), -u)
    a = np.diag(np.full(n, 4.0 * u)) + 0.3 * (band + band.T)  # diagonally dominant: SPD
    ab = np.zeros((u + 1, n))
    for k in range(u + 1):
        ab[u - k, k:] = np.diagonal(a, k)
    b = rng.normal(size=(n, 3))
    with _backend.use(name):
        x = _banded.solveh_columns(ab, b)
        with pytest.raises(np.linalg.LinAlgError):
            _banded.solveh_columns(-ab, b)
    np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-12)
