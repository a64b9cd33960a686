"""The coarse-to-fine start of fair on long curves (fairspline._fair_coarse).

Oracles: scipy.interpolate.BSpline evaluation of the coarse and the fine splines (exact knot
insertion means equal curves), a dense constrained least-squares fit (numpy lstsq) for the
coarse curve, scipy's derivatives at the ends, and the direct fair (multilevel=False) for the
optimum the coarse-to-fine start must reach.
"""

import numpy as np
import pytest
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline import targets
from fairspline._fair_coarse import COARSE_MIN_SEGMENTS, coarse_curve, coarse_knots, fine_displacement
from fairspline.fairing import fair

from reference import collocation_matrix, dense_lstsq, scipy_spline


def spiral(n_segments, wobble=0.003):
    a = np.linspace(0.0, 3.0, n_segments + 1)
    r = 10.0 * np.exp(0.2 * a) * (1 + wobble * np.sin(7.3 * a))
    sp = make_interp_spline(np.arange(n_segments + 1), np.c_[r * np.cos(a), r * np.sin(a)], k=5,
                            bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


def chord_spiral(n_points):
    """Non-uniform knots: fs.interpolate with chord-length parameters."""
    a = np.linspace(0.0, 3.0, n_points) ** 1.3
    r = 10.0 * np.exp(0.2 * a)
    return fs.interpolate(np.c_[r * np.cos(a), r * np.sin(a)], parametrization="chord").curve


@pytest.mark.parametrize("factor", [3, 8])
def test_coarse_knots_are_clamped_breakpoints_of_the_curve(factor):
    c = chord_spiral(60)
    k = coarse_knots(c, factor)
    p = c.degree
    a, b = c.domain
    assert np.all(k[: p + 1] == a) and np.all(k[-p - 1 :] == b)
    inner = k[p + 1 : -p - 1]
    assert np.all(np.isin(inner, c.breakpoints))  # a subspace: knot insertion is exact
    assert np.all(np.diff(inner) > 0)
    n_expected = len(c.breakpoints) - 1
    assert n_expected / factor - 1 <= len(inner) + 1 <= n_expected / factor + 1


@pytest.mark.parametrize("make", [lambda: spiral(120, wobble=0.0), lambda: chord_spiral(90),
                                  lambda: fs.BSpline.uniform(spiral(100, wobble=0.0).control_points)])
def test_coarse_curve_keeps_the_end_derivatives_and_is_the_constrained_least_squares_fit(make):
    fine = make()
    knots = coarse_knots(fine, 8)
    c = coarse_curve(fine, knots)
    a, b = fine.domain
    ref_f = scipy_spline(fine.knots, fine.control_points, fine.degree)
    ref_c = scipy_spline(c.knots, c.control_points, c.degree)
    size = float(np.abs(fine.control_points).max())
    for nu in range(3):
        for t in (a, b):
            np.testing.assert_allclose(ref_c(t, nu), ref_f(t, nu), rtol=1e-9, atol=1e-11 * size)
    # the rest: the dense least-squares fit (numpy lstsq) at the fit's samples, 8 Gauss–Legendre
    # nodes per span of the fine curve, with the six end control points as found above
    x = (np.polynomial.legendre.leggauss(8)[0] + 1) / 2
    bp = fine.breakpoints
    t = (bp[:-1, None] + np.diff(bp)[:, None] * x).ravel()
    A = collocation_matrix(c.knots, c.degree, t)
    cp = np.asarray(c.control_points)
    fixed = np.r_[0:3, len(cp) - 3 : len(cp)]
    free = np.setdiff1d(np.arange(len(cp)), fixed)
    dense = dense_lstsq(A[:, free], ref_f(t) - A[:, fixed] @ cp[fixed])
    np.testing.assert_allclose(cp[free], dense, rtol=0, atol=1e-9 * size)


@pytest.mark.parametrize("make", [lambda: spiral(160), lambda: chord_spiral(130),
                                  lambda: fs.BSpline.uniform(spiral(120).control_points)])
def test_fine_displacement_is_exact_knot_insertion(make):
    fine = make()
    knots = coarse_knots(fine, 8)
    rng = np.random.default_rng(7)
    n_c = len(knots) - fine.degree - 1
    disp = fs.BSpline(knots, rng.normal(size=(n_c, 2)), fine.degree)
    dq = fine_displacement(fine, disp._evaluate)
    a, b = fine.domain
    t = rng.uniform(a, b, 5000)
    got = scipy_spline(fine.knots, dq, fine.degree)(t)
    want = scipy_spline(disp.knots, disp.control_points, disp.degree)(t)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-10)


def test_a_long_curve_reaches_the_direct_optimum_in_few_iterations():
    curve = spiral(1000)
    target = targets.polynomial_fit(curve, 2)
    seen = []
    ml = fair(curve, target, callback=seen.append)
    direct = fair(curve, target, multilevel=False)
    assert ml.converged and direct.converged
    assert ml.cost <= direct.cost * (1 + 1e-4)
    assert ml.iterations < direct.iterations / 2
    assert ml.coarse_iterations > 0 and direct.coarse_iterations == 0
    assert ml.history[1].status == "coarse" and ml.history[1].iteration == 1
    assert seen[0].status == "coarse"
    assert [h.iteration for h in ml.history] == list(range(ml.iterations + 1))
    assert "125-segment curve" in ml.reason
    assert ml.history[1].cost < ml.history[0].cost
    a, b = curve.domain
    np.testing.assert_allclose(ml.curve.evaluate([a, b]), curve.evaluate([a, b]), atol=1e-12)  # G0


@pytest.mark.parametrize("ends", ["G1", "fixed-control-points"])
def test_the_coarse_start_keeps_the_end_conditions(ends):
    curve = spiral(COARSE_MIN_SEGMENTS)
    target = targets.polynomial_fit(curve, 2)
    r = fair(curve, target, ends=ends, max_iterations=1)
    assert r.history[1].status == "coarse" and r.iterations == 1 and r.status in ("max_iterations", "constrained")
    a, b = curve.domain
    q0, q1 = np.asarray(curve.control_points), np.asarray(r.curve.control_points)
    np.testing.assert_allclose(q1[[0, -1]], q0[[0, -1]], atol=1e-12)
    if ends == "G1":
        for t in (a, b):
            d0, d1 = curve.evaluate(t, 1), r.curve.evaluate(t, 1)
            assert abs(d0[0] * d1[1] - d0[1] * d1[0]) <= 1e-10 * np.linalg.norm(d0) * np.linalg.norm(d1)
            assert d0 @ d1 > 0


def test_short_curves_and_tolerance_runs_are_faired_directly():
    short = spiral(COARSE_MIN_SEGMENTS - 1)
    target = targets.polynomial_fit(short, 2)
    r = fair(short, target, max_iterations=2)
    assert r.coarse_iterations == 0 and r.history[1].status == "running"
    off = fair(spiral(COARSE_MIN_SEGMENTS), target, max_iterations=2, multilevel=False)
    assert off.coarse_iterations == 0 and off.history[1].status == "running"


def test_a_noisy_long_curve_starts_from_the_coarse_level():
    """Interpolated noise: the fine cost is the noise, which the coarse fit does not have (its
    cost is 180x lower) and the target does not want.  The coarse level is used, and the run
    ends lower in 3 iterations than the direct fair in ten times as many."""
    a = np.linspace(0.0, 3.0, COARSE_MIN_SEGMENTS + 51)
    r = 10.0 * np.exp(0.2 * a)
    pts = np.c_[r * np.cos(a), r * np.sin(a)] + np.random.default_rng(3).normal(scale=2e-3, size=(len(a), 2))
    curve = fs.interpolate(pts, parametrization="chord").curve
    assert curve.n_segments >= COARSE_MIN_SEGMENTS
    target = targets.polynomial_fit(curve, 2)
    first = fair(curve, target, max_iterations=1)
    assert first.coarse_iterations > 0 and first.history[1].status == "coarse"
    assert first.cost < first.initial.cost / 100
    ml = fair(curve, target)
    direct = fair(curve, target, max_iterations=10 * ml.iterations, multilevel=False)
    assert ml.iterations <= 5 and ml.cost < direct.cost


def noisy_spiral(n_segments, seed, sigma=0.02):
    """Two turns of a spiral of radius 43 to 83 through points with gaussian noise ``sigma``."""
    a = np.linspace(0.0, 4.0 * np.pi, n_segments + 1)
    r = 60.0 * np.exp(0.05 * (a - 2.0 * np.pi))
    pts = np.c_[r * np.cos(a), r * np.sin(a)] + np.random.default_rng(seed).normal(0.0, sigma, (n_segments + 1, 2))
    sp = make_interp_spline(np.arange(n_segments + 1), pts, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


def test_a_noisy_spiral_meets_its_linear_curvature_fit_in_few_iterations():
    """A large-residual start (the cost is the noise): the coarse start drops the noise and the
    run meets the target, measured independently (fs.profile at twice the stations and more,
    against the target's own curvature), where the direct fair settles far above it."""
    curve = noisy_spiral(COARSE_MIN_SEGMENTS, seed=5)
    target = targets.polynomial_fit(curve, 1, space="curvature")
    ml = fair(curve, target)
    assert ml.converged and ml.iterations <= 10
    assert ml.coarse_iterations > 0 and ml.history[1].status == "coarse"
    prof = fs.profile(ml.curve, 16001)
    want = target.curvature(prof.s_bar)
    assert np.sqrt(np.mean(((prof.kappa - want) / want) ** 2)) <= 1e-2  # measured 9e-4
    direct = fair(curve, target, max_iterations=3 * ml.iterations, multilevel=False)
    assert not direct.converged and direct.cost > 100 * ml.cost
    a, b = curve.domain
    np.testing.assert_allclose(ml.curve.evaluate([a, b]), curve.evaluate([a, b]), atol=1e-12)  # G0
