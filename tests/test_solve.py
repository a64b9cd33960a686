"""The constraint engine: row coefficients, the fairness Gram matrix, rank classification, solves.

Oracles: scipy.interpolate.BSpline basis elements and derivatives, scipy.integrate.quad, dense
numpy solves (np.linalg.lstsq / solve / the KKT system written out by hand).
"""

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import BSpline as ScipyBSpline

from fairspline import SingularSystemError
from fairspline._rows import Rows, basis_derivative_rows
from fairspline._solve import (
    fairness_gram,
    natural_uniform,
    natural_uniform_matrix,
    solve_constraints,
)

RNG = np.random.default_rng(20261213)


def _random_knots(n_inner=7, clamped=True):
    inner = np.sort(RNG.uniform(0, 5, n_inner))
    if clamped:
        return np.r_[[0.0] * 6, inner, [5.0] * 6]
    return np.r_[np.arange(-5.0, 0.0), 0.0, inner, 5.0, np.arange(6.0, 11.0)]


def _dense(knots, params, orders):
    N = len(knots) - 6
    first, vals = basis_derivative_rows(knots, 5, params, orders)
    A = np.zeros((len(params), N))
    for r in range(len(params)):
        A[r, first[r] : first[r] + 6] = vals[r]
    return A


@pytest.mark.parametrize("clamped", [True, False], ids=["clamped", "floating"])
@pytest.mark.parametrize("nu", [0, 1, 2, 3, 4])
def test_basis_derivative_rows_match_scipy(clamped, nu):
    knots = _random_knots(clamped=clamped)
    N = len(knots) - 6
    x = np.r_[0.0, RNG.uniform(0, 5, 15), knots[8], 5.0]
    A = _dense(knots, x, np.full(x.shape, nu))
    ref = np.column_stack([ScipyBSpline(knots, np.eye(N)[j], 5)(x, nu) for j in range(N)])
    scale = np.abs(ref).max()
    assert np.abs(A - ref).max() <= 1e-11 * scale


def test_uniform_rows_are_eqs_11_and_15():
    knots = np.arange(-5.0, 11.0)  # 10 control points, domain [0, 5]
    A = _dense(knots, np.array([2.0, 2.0, 2.0, 2.0]), np.array([0, 1, 2, 4]))
    np.testing.assert_allclose(A[0, 2:7], np.array([1, 26, 66, 26, 1]) / 120, atol=1e-15)
    np.testing.assert_allclose(A[1, 2:7], np.array([-1, -10, 0, 10, 1]) / 24, atol=1e-15)
    np.testing.assert_allclose(A[2, 2:7], np.array([1, 2, -6, 2, 1]) / 6, atol=1e-14)
    np.testing.assert_allclose(A[3, 2:7], np.array([1, -4, 6, -4, 1]), atol=1e-12)


@pytest.mark.parametrize("nu", [2, 3])
def test_fairness_gram_is_exact(nu):
    knots = _random_knots(5)
    G = fairness_gram(knots, 5, nu=nu).toarray()
    N = G.shape[0]
    c = RNG.normal(size=N)
    f = ScipyBSpline(knots, c, 5)
    ref = sum(quad(lambda u: f(u, nu) ** 2, a, b, epsabs=0, epsrel=1e-13)[0] for a, b in zip(knots[5:-6], knots[6:-5]) if b > a)
    assert c @ G @ c == pytest.approx(ref, rel=1e-11)
    # the null space holds the polynomials of degree < nu: the Greville abscissae are the
    # control points of the straight line R(t) = t, which has zero energy
    from fairspline.bspline import greville

    g = greville(knots, 5)
    assert abs(g @ G @ g) <= 1e-10 * np.abs(G).max()
    assert np.linalg.eigvalsh(G).min() >= -1e-9 * np.abs(G).max()


def test_natural_uniform_matrix_is_spd_pentadiagonal():
    for m in (4, 5, 9, 40):
        ab = natural_uniform_matrix(m)
        M = m - 2
        dense = np.diag(ab[2]) + np.diag(ab[1, 1:], 1) + np.diag(ab[1, 1:], -1) + np.diag(ab[0, 2:], 2) + np.diag(ab[0, 2:], -2)
        assert np.linalg.eigvalsh(dense).min() > 0
        assert dense.shape == (M, M)


def test_natural_uniform_condition_matches_dense():
    P = RNG.normal(size=(30, 2))
    _, cond = natural_uniform(P)
    ab = natural_uniform_matrix(30)
    dense = np.diag(ab[2]) + np.diag(ab[1, 1:], 1) + np.diag(ab[1, 1:], -1) + np.diag(ab[0, 2:], 2) + np.diag(ab[0, 2:], -2)
    exact = np.linalg.cond(dense, 1)
    assert cond() == pytest.approx(exact, rel=0.5)  # LAPACK dgbcon is an estimate (a lower bound)
    assert cond() <= exact * (1 + 1e-12)


def _rows(params, orders, values, hard=False, weights=1.0):
    return Rows.make(params, orders, values, kind=0, refs=np.arange(len(params)), hard=hard, weights=weights)


KNOTS = np.arange(-5.0, 11.0)  # uniform floating, 10 control points, domain [0, 5]


def test_determined_equals_dense_solve():
    t = np.array([0, 0.7, 1.4, 2.0, 2.5, 3.1, 3.9, 4.4, 4.8, 5.0])
    vals = RNG.normal(size=(10, 2))
    sol = solve_constraints(KNOTS, 5, _rows(t, 0, vals))
    A = _dense(KNOTS, t, np.zeros(10, int))
    assert sol.system == "determined" and sol.rank == 10 and sol.exact
    np.testing.assert_allclose(sol.control_points, np.linalg.solve(A, vals), atol=1e-10)
    assert sol.condition == pytest.approx(np.linalg.cond(A / np.abs(A).max(axis=1, keepdims=True)), rel=1e-8)


def test_overdetermined_weighted_equals_lstsq():
    t = np.linspace(0, 5, 17)
    vals = RNG.normal(size=(17, 2))
    w = RNG.uniform(0.5, 2.0, 17)
    sol = solve_constraints(KNOTS, 5, _rows(t, 0, vals, weights=w))
    A = _dense(KNOTS, t, np.zeros(17, int))
    ref, *_ = np.linalg.lstsq(A * np.sqrt(w)[:, None], vals * np.sqrt(w)[:, None], rcond=None)
    assert sol.system == "overdetermined" and not sol.exact
    np.testing.assert_allclose(sol.control_points, ref, atol=1e-10)


def test_overdetermined_banded_path_equals_lstsq():
    knots = np.arange(-5.0, 406.0)  # 400 control points: above the dense limit
    t = np.sort(np.r_[np.linspace(0, 400, 500), RNG.uniform(0, 400, 200)])
    orders = RNG.integers(0, 3, t.size)
    vals = RNG.normal(size=(t.size, 2))
    w = RNG.uniform(0.5, 2.0, t.size)
    sol = solve_constraints(knots, 5, Rows.make(t, orders, vals, kind=0, refs=0, weights=w), dense_max=100)
    assert sol.system == "overdetermined" and "banded" in sol.method
    A = _dense(knots, t, orders)
    ref, *_ = np.linalg.lstsq(A * np.sqrt(w)[:, None], vals * np.sqrt(w)[:, None], rcond=None)
    np.testing.assert_allclose(sol.control_points, ref, atol=1e-9 * np.abs(ref).max())
    sw = np.linalg.svd(A * np.sqrt(w)[:, None], compute_uv=False)
    assert sol.condition == pytest.approx(sw[0] / sw[-1], rel=2.0)  # square root of a 1-norm estimate


def _kkt_oracle(G, A, b):
    N, k = G.shape[0], A.shape[0]
    K = np.block([[2 * G, A.T], [A, np.zeros((k, k))]])
    return np.linalg.solve(K, np.vstack([np.zeros((N, b.shape[1])), b]))[:N]


@pytest.mark.parametrize("dense_max", [300, 2], ids=["dense", "sparse"])
def test_underdetermined_is_exact_and_minimizes_energy(dense_max):
    t = np.array([0.0, 1.0, 2.5, 5.0])
    orders = np.array([0, 1, 0, 0])
    vals = RNG.normal(size=(4, 2))
    sol = solve_constraints(KNOTS, 5, Rows.make(t, orders, vals, kind=0, refs=0), dense_max=dense_max)
    A = _dense(KNOTS, t, orders)
    G = fairness_gram(KNOTS, 5).toarray()
    assert sol.system == "underdetermined" and sol.rank == 4 and sol.exact
    np.testing.assert_allclose(A @ sol.control_points, vals, atol=1e-11)
    np.testing.assert_allclose(sol.control_points, _kkt_oracle(G, A, vals), atol=1e-9)
    # any other exact solution (add a null-space direction of A) has more energy
    null = np.linalg.svd(A)[2][4:]
    for _ in range(5):
        other = sol.control_points + null.T @ RNG.normal(size=(null.shape[0], 2)) * 0.1
        e = lambda q: np.trace(q.T @ G @ q)
        assert e(other) > e(sol.control_points)


def test_underdetermined_solution_moves_rigidly():
    t = np.array([0.0, 0.0, 2.0, 5.0, 5.0])
    orders = np.array([0, 1, 0, 0, 1])
    vals = RNG.normal(size=(5, 2))
    base = solve_constraints(KNOTS, 5, Rows.make(t, orders, vals, kind=0, refs=0)).control_points
    a = 0.7
    Rm = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    shift = np.array([3.0, -2.0])
    moved = vals @ Rm.T + np.where(orders[:, None] == 0, shift, 0.0)
    q = solve_constraints(KNOTS, 5, Rows.make(t, orders, moved, kind=0, refs=0)).control_points
    np.testing.assert_allclose(q, base @ Rm.T + shift, atol=1e-10)


def test_dependent_rows_raise_with_names():
    t = np.array([0.0, 1.0, 1.0, 2.0])
    vals = np.array([[0, 0], [1, 1], [1, 1], [2, 0]], dtype=float)
    rows = Rows.make(t, 0, vals, kind=0, refs=[0, 1, 2, 3])
    with pytest.raises(SingularSystemError, match=r"must be linearly independent.*position at point (1|2) .*repeats position at point (1|2)"):
        solve_constraints(KNOTS, 5, rows)
    vals[2] = [1, 2]
    rows = Rows.make(t, 0, vals, kind=0, refs=[0, 1, 2, 3])
    with pytest.raises(SingularSystemError, match="conflicts with"):
        solve_constraints(KNOTS, 5, rows)


def test_rank_deficient_overdetermined_raises():
    # 12 rows but only at two parameters: rank 4 < 10 unknowns
    t = np.repeat([1.0, 3.0], 6)
    orders = np.tile([0, 1, 2, 0, 1, 2], 2)
    with pytest.raises(SingularSystemError, match="rank 6 for 12 equations in 10 unknowns"):
        solve_constraints(KNOTS, 5, Rows.make(t, orders, RNG.normal(size=(12, 2)), kind=0, refs=0))


def test_singular_square_banded_raises():
    knots = np.arange(-5.0, 406.0)
    t = np.linspace(0, 400, 405)  # square: 405 rows, 405 control points
    t[200] = t[199]  # two equal rows
    rows = Rows.make(t, 0, RNG.normal(size=(405, 2)), kind=0, refs=np.arange(405))
    with pytest.raises(SingularSystemError, match="must be linearly independent"):
        solve_constraints(knots, 5, rows, dense_max=10)


@pytest.mark.parametrize("M", [4094, 4096, 4097, 20001])
def test_toeplitz_steady_state_solve_equals_lapack(M):
    import scipy.linalg as sla

    from fairspline._solve import natural_solve_toeplitz

    ab = natural_uniform_matrix(M + 2)
    rhs = RNG.normal(size=(M, 3)) * 50 + 7
    ref = sla.solveh_banded(ab, rhs)
    x = natural_solve_toeplitz(np.ascontiguousarray(rhs.T)).T
    assert np.abs(x - ref).max() <= 1e-14 * np.abs(ref).max()


def test_constrained_least_squares_sparse_equals_dense_oracle():
    # exact positions at every knot plus more derivative rows than the 4 spare unknowns
    t = np.arange(6.0)
    pos = Rows.make(t, 0, RNG.normal(size=(6, 2)), kind=0, refs=np.arange(6), hard=True)
    grad = Rows.make(t, 1, RNG.normal(size=(6, 2)), kind=1, refs=np.arange(6), weights=RNG.uniform(0.5, 2, 6))
    rows = Rows.concat([pos, grad])
    sparse = solve_constraints(KNOTS, 5, rows, dense_max=2)
    dense = solve_constraints(KNOTS, 5, rows)
    A, G = _dense(KNOTS, t, np.zeros(6, int)), _dense(KNOTS, t, np.ones(6, int))
    W = np.diag(grad.weights)
    K = np.block([[2 * G.T @ W @ G, A.T], [A, np.zeros((6, 6))]])
    ref = np.linalg.solve(K, np.vstack([2 * G.T @ W @ grad.values, pos.values]))[:10]
    for sol in (sparse, dense):
        assert sol.system == "overdetermined" and not sol.exact
        np.testing.assert_allclose(sol.control_points, ref, atol=1e-10)
        np.testing.assert_allclose(A @ sol.control_points, pos.values, atol=1e-12)
    assert sparse.condition == pytest.approx(dense.condition, rel=0.5)


def test_square_banded_path_equals_dense_and_estimates_condition():
    knots = np.r_[[0.0] * 6, np.sort(RNG.uniform(0, 400, 398)), [400.0] * 6]  # clamped, N = 404
    N = len(knots) - 6
    inner = knots[6:-6]
    t = np.r_[0.0, 0.0, 0.0, inner, 400.0, 400.0, 400.0]  # 404 rows: positions, R'' and R'''' at the ends
    orders = np.r_[0, 2, 4, np.zeros(inner.size, int), 4, 2, 0]
    vals = RNG.normal(size=(N, 2))
    vals[[1, 2, -3, -2]] = 0.0
    sol = solve_constraints(knots, 5, Rows.make(t, orders, vals, kind=0, refs=0), dense_max=10)
    assert sol.system == "determined" and "banded LU" in sol.method
    A = _dense(knots, t, orders)
    np.testing.assert_allclose(sol.control_points, np.linalg.solve(A, vals), atol=1e-9 * np.abs(vals).max())
    Ae = A / np.abs(A).max(axis=1, keepdims=True)
    exact = np.linalg.cond(Ae, 1)
    assert exact / 3 <= sol.condition <= exact * (1 + 1e-9)  # Higham's estimate is a lower bound, usually tight


@pytest.mark.parametrize("clamped", [True, False], ids=["clamped", "floating"])
@pytest.mark.parametrize("nu", [0, 1, 3])
def test_evaluate_rows_matches_scipy(clamped, nu):
    from fairspline._rows import evaluate_rows

    knots = _random_knots(9, clamped=clamped) if clamped else np.arange(-5.0, 206.0)
    N = len(knots) - 6
    cp = RNG.normal(size=(N, 2))
    a, b = knots[5], knots[N]
    t = np.r_[a, knots[6:N][:100], RNG.uniform(a, b, 50), b]  # on knots (stencil path) and between
    ref = ScipyBSpline(knots, cp, 5)(t, nu)
    np.testing.assert_allclose(evaluate_rows(knots, 5, cp, t, nu), ref, atol=1e-10 * np.abs(ref).max())
