"""Shape modification toward a specified radius distribution (paper §4, Eqs. 17–20).

Oracles: the curvature distribution measured independently by fairspline.geometry.profile at
1001 equal-arc-length stations (not the solver's own stations), finite differences of the
residuals, scipy.optimize.least_squares on the same residuals, and closed-form curves
(logarithmic spiral, clothoid via scipy.special.fresnel, ellipse).
"""

import numpy as np
import pytest
import scipy.sparse
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import make_interp_spline
from scipy.special import fresnel

import fairspline as fs
from fairspline import targets
from fairspline._fair_model import Problem
from fairspline.demo._data import data_path
from fairspline.errors import FairsplineError, InvalidInputError
from fairspline.fairing import FairingResult, IterationInfo, fair

from reference import hausdorff


def natural(points):
    """Natural-end quintic through the points via scipy (SPEC §4: equals fs.interpolate)."""
    p = np.asarray(points, float)
    sp = make_interp_spline(np.arange(len(p)), p, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


def interior_error(curve, target, lo=0.02, hi=0.98):
    """RMS and max relative radius error over the interior of the perimeter, measured afresh."""
    p = fs.profile(curve, 1001)
    sel = (p.s_bar >= lo) & (p.s_bar <= hi)
    rho_hat = target.radius(p.s_bar[sel])
    rel = np.abs(p.radius[sel] - rho_hat) / np.abs(rho_hat)
    return float(np.sqrt(np.mean(rel**2))), float(rel.max()), p.radius[sel], p.kappa[sel]


def strictly_monotone(x):
    d = np.diff(x)
    return bool(np.all(d > 0) or np.all(d < 0))


def log_spiral_curve(m=12):
    a = np.linspace(0.0, 2.0, m)
    r = 10.0 * np.exp(0.25 * a)
    return natural(np.c_[r * np.cos(a), r * np.sin(a)])


def ellipse_points(th1=0.0, m=9, a=40.0, b=20.0):
    th = np.linspace(-np.pi / 2, th1, m)
    pts = np.c_[a * np.cos(th), b * np.sin(th)]
    grads = np.c_[-a * np.sin(th), b * np.cos(th)] * (th[1] - th[0])  # dR/dt for t = index
    return pts, grads


def assert_cost_never_rises(result):
    costs = np.array([h.cost for h in result.history])
    assert np.all(np.diff(costs) <= 0), costs
    assert result.cost <= result.initial.cost


# ---------------------------------------------------------------------- the paper's claim (Fig. 2, Fig. 9(d))
def test_log_spiral_points_linear_radius_target():
    curve = log_spiral_curve()
    target = targets.polynomial_fit(curve, 1)  # radius is linear in arc length on a log spiral
    before = interior_error(curve, target)
    res = fair(curve, target)
    rms, mx, radius, _ = interior_error(res.curve, target)
    assert res.converged, res.message
    assert rms <= 0.005 and before[0] > 10 * rms
    assert strictly_monotone(radius)  # monotone target, no inflection: monotone result
    assert fs.analyze(res.curve).n_inflections == 0
    assert_cost_never_rises(res)
    assert res.rms_relative_error < res.initial.rms_relative_error


def test_clothoid_points_linear_curvature_target():
    u = np.linspace(0.3, 1.6, 12)
    s_, c_ = fresnel(u)
    curve = natural(50 * np.c_[c_, s_])
    target = targets.polynomial_fit(curve, 1, space="curvature")
    res = fair(curve, target)
    rms, _, _, kappa = interior_error(res.curve, target)
    assert rms <= 0.005
    assert strictly_monotone(kappa)
    # the faired curve's curvature is linear in arc length: a clothoid again
    k_fit = np.polyfit(np.linspace(0.02, 0.98, kappa.size), kappa, 1)
    assert np.max(np.abs(np.polyval(k_fit, np.linspace(0.02, 0.98, kappa.size)) - kappa)) < 0.01 * np.abs(kappa).max()
    assert_cost_never_rises(res)


def test_fillet_like_natural_interpolation_quadratic_fit_target():
    # a rounded corner: an ellipse quadrant past its vertex, natural ends (kappa = 0 there)
    pts, _ = ellipse_points(th1=np.pi / 6)
    curve = fs.interpolate(pts, parametrization="uniform").curve
    target = targets.polynomial_fit(curve, 2)
    res = fair(curve, target)
    rms, _, _, _ = interior_error(res.curve, target)
    assert rms <= 0.005
    assert interior_error(curve, target)[0] > 0.05
    assert_cost_never_rises(res)


def test_one_quadratic_target_for_three_generation_methods():
    # Paper §5, Figs. 10-14: the quadratic fit of the four-gradient curve (Fig. 11(b)) applied
    # to the natural-end, the four-gradient and the fitted curve.
    pts, grads = ellipse_points()
    natural_curve = fs.interpolate(pts, parametrization="uniform").curve
    four = fs.interpolate(pts, gradients={0: grads[0], 1: grads[1], 7: grads[7], 8: grads[8]}, parametrization="uniform").curve
    fitted = fs.fit(pts, grads, parametrization="uniform").curve
    target = targets.polynomial_fit(four, 2)
    assert np.all(np.diff(target.radius(np.linspace(0, 1, 50))) < 0)  # monotone target
    for curve in (natural_curve, four, fitted):
        res = fair(curve, target)
        rms, _, radius, _ = interior_error(res.curve, target)
        assert rms <= 0.005, rms
        assert strictly_monotone(radius)
        assert_cost_never_rises(res)
    # the same coefficients, re-applied through polynomial(), give the same result
    again = fair(fitted, targets.polynomial(target.parameters))
    assert again.cost == pytest.approx(fair(fitted, target).cost, rel=1e-12)


def test_smoothed_target_is_followed():
    curve = log_spiral_curve()
    target = targets.smoothed(curve, 9, 40)
    res = fair(curve, target)
    assert res.cost < 0.1 * res.initial.cost
    assert interior_error(res.curve, target, 0.1, 0.9)[0] < 0.01


# ---------------------------------------------------------------------- oracle: scipy least_squares
def test_reaches_the_minimum_scipy_least_squares_finds():
    # Same residuals (fixed stations, so that scipy's finite differences stay cheap), same
    # start; the paper's plain radius fit is not met exactly: a genuine least-squares minimum.
    from scipy.optimize import least_squares

    a = np.linspace(0.0, 3.0, 6)
    r = 10.0 * np.exp(0.2 * a) * (1 + 0.01 * np.sin(7.3 * a))
    curve = natural(np.c_[r * np.cos(a), r * np.sin(a)])
    target = targets.polynomial_fit(curve, 2, weighting="uniform")
    m = 41
    res = fair(curve, target, samples=m, resample=False)
    prob = Problem(curve, target, m, fs.default_radius_limit(curve), "fixed-control-points", False)
    ref = least_squares(lambda z: prob.evaluate(z).r, np.zeros(prob.nz))
    ref_cost = float(ref.fun @ ref.fun)
    assert ref_cost > 1e-9
    assert res.cost <= 1.01 * ref_cost
    assert res.converged


# ---------------------------------------------------------------------- Jacobian (Eq. 19) vs finite differences
def dense_resampled_jacobian(prob, s):
    """The exact Jacobian of the re-sampled residuals as a dense m x nz matrix, built from the
    model's parts with the running sums written out (the solver keeps them as banded unknowns)."""
    parts = prob.resampled_parts(s)
    n, m, P = prob.n, prob.m, prob.constraints.P
    az = (prob.station_rows(s.st, prob.local_jacobian(s) - parts["beta"][:, None, None] * parts["g"]) @ P).toarray()
    c = parts["c"]
    cz = (scipy.sparse.csr_matrix((c.ravel(), np.arange(2 * n), np.arange(0, 2 * n + 1, 2)), shape=(n, 2 * n)) @ P).toarray()
    kk = parts["k"]
    ok = kk >= 0
    mu = np.zeros((m, n))
    mu[np.nonzero(ok)[0], kk[ok]] = -parts["beta"][ok]
    mU = (parts["beta"] * prob.s_bar).reshape(-1, 1)
    return az + mu @ np.tril(np.ones((n, n))) @ cz + mU @ np.ones((1, n)) @ cz


@pytest.mark.parametrize("ends", ["fixed-control-points", "G0", "G1", "G2"])
def test_jacobian_matches_finite_differences(ends):
    curve = log_spiral_curve(9)
    target = targets.polynomial([10.0, 14.0])
    rng = np.random.default_rng(3)
    for resample in (False, True):
        prob = Problem(curve, target, 33, fs.default_radius_limit(curve), ends, resample)
        z = 0.05 * rng.normal(size=prob.nz)
        s = prob.evaluate(z)
        jac = dense_resampled_jacobian(prob, s) if resample else prob.jacobian(s).toarray()
        h = 1e-5  # central differences: truncation ~h^2, rounding of the stations ~1e-12 / h
        fd = np.empty_like(jac)
        for k in range(prob.nz):
            e = np.zeros(prob.nz)
            e[k] = h
            fd[:, k] = (prob.evaluate(z + e).r - prob.evaluate(z - e).r) / (2 * h)
        assert np.abs(jac - fd).max() <= 1e-6 * np.abs(fd).max()
    # the fixed-station Jacobian misses the arc-length coupling of the re-sampled residuals
    fixed = prob.jacobian(s).toarray()
    assert np.abs(fixed - fd).max() > 1e-3 * np.abs(fd).max()


@pytest.mark.parametrize("ends", ["fixed-control-points", "G2"])
def test_banded_kkt_step_is_the_damped_least_squares_step(ends):
    # the bordered band KKT system (running sums as unknowns) against the dense normal
    # equations of the exact Jacobian: (J^T J + lambda d I) dz = -J^T r
    from fairspline._fair_step import KKTLayout, ResampledLinearization, StationLayout

    curve = log_spiral_curve(9)
    prob = Problem(curve, targets.polynomial([10.0, 14.0]), 33, fs.default_radius_limit(curve), ends, True)
    s = prob.evaluate(0.05 * np.random.default_rng(5).normal(size=prob.nz))
    kkt = KKTLayout.for_problem(prob)
    lin = ResampledLinearization(prob, s, kkt, StationLayout.for_spans(kkt, prob.p, s.st.span))
    jac = dense_resampled_jacobian(prob, s)
    np.testing.assert_allclose(lin.gradient, jac.T @ s.r, rtol=0, atol=1e-10 * np.abs(jac.T @ s.r).max())
    for lam in (1e-3, 1.0):
        dense = np.linalg.solve(jac.T @ jac + lam * lin.scale * np.eye(prob.nz), -jac.T @ s.r)
        np.testing.assert_allclose(lin.solve(lam), dense, rtol=0, atol=1e-8 * np.abs(dense).max())
        dz = lin.solve(lam)
        np.testing.assert_allclose(lin.model_change(dz), jac @ dz, rtol=0, atol=1e-10 * np.abs(jac @ dz).max())


def test_jacobian_is_banded():
    curve = log_spiral_curve(30)
    prob = Problem(curve, targets.arc(12.0), 200, 1e3, "fixed-control-points", False)
    jac = prob.jacobian(prob.evaluate(np.zeros(prob.nz))).toarray()
    jtj = jac.T @ jac
    i, j = np.nonzero(np.abs(jtj) > 0)
    assert np.abs(i - j).max() <= 2 * (curve.degree + 1) - 1  # each station: degree + 1 points


# ---------------------------------------------------------------------- end conditions and tolerance
def _end_geometry(curve):
    a, b = curve.domain
    d = curve.derivatives(np.array([a, b]), 2)
    tang = d[1] / np.linalg.norm(d[1], axis=1)[:, None]
    kappa = np.asarray(fs.curvature(curve, np.array([a, b])))
    return d[0], tang, kappa


@pytest.mark.parametrize("ends", ["G0", "G1", "G2"])
def test_geometric_end_conditions_hold(ends):
    pts, grads = ellipse_points()
    curve = fs.interpolate(pts, gradients={0: grads[0], 1: grads[1], 7: grads[7], 8: grads[8]}, parametrization="uniform").curve
    target = targets.polynomial_fit(curve, 1)
    res = fair(curve, target, ends=ends)
    assert res.cost < res.initial.cost
    p0, t0, k0 = _end_geometry(curve)
    p1, t1, k1 = _end_geometry(res.curve)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-9)
    if ends in ("G1", "G2"):
        np.testing.assert_allclose(t1, t0, rtol=0, atol=1e-9)
    if ends == "G2":
        np.testing.assert_allclose(k1, k0, rtol=1e-9, atol=1e-12)
    assert res.ends == ends


def test_fixed_control_points_is_the_paper_default():
    curve = log_spiral_curve()
    res = fair(curve, targets.polynomial_fit(curve, 1), max_iterations=5)
    q0, q1 = curve.control_points, res.curve.control_points
    np.testing.assert_array_equal(q1[[0, -1]], q0[[0, -1]])
    assert np.abs(q1[1:-1] - q0[1:-1]).max() > 0
    np.testing.assert_array_equal(res.curve.knots, curve.knots)


@pytest.mark.parametrize("tol", [0.05, 0.3])
def test_tolerance_bounds_the_measured_deviation(tol):
    pts, _ = ellipse_points(th1=np.pi / 6, m=7)
    curve = fs.interpolate(pts, parametrization="uniform").curve
    target = targets.polynomial_fit(curve, 2)
    free = fair(curve, target, samples=61, max_iterations=20)
    res = fair(curve, target, tolerance=tol, samples=61, max_iterations=20)
    assert free.max_deviation > 3 * tol  # the bound is active
    # independent check: dense polylines of both curves, point-to-segment distances both ways
    assert hausdorff(res.curve, curve) <= tol * (1 + 1e-6)
    assert res.max_deviation <= tol * (1 + 1e-9)
    assert res.status == "constrained" and "tolerance" in res.reason
    assert free.cost <= res.cost < res.initial.cost
    # the tolerance is on the curve, not on control points: they may move further
    assert res.max_control_point_displacement > tol


def test_tolerance_with_g1_ends():
    pts, grads = ellipse_points()
    curve = fs.fit(pts, grads, parametrization="uniform").curve
    res = fair(curve, targets.polynomial_fit(curve, 1), ends="G1", tolerance=0.1)
    assert hausdorff(res.curve, curve) <= 0.1 * (1 + 1e-6)
    p0, t0, _ = _end_geometry(curve)
    p1, t1, _ = _end_geometry(res.curve)
    np.testing.assert_allclose(p1, p0, atol=1e-9)
    np.testing.assert_allclose(t1, t0, atol=1e-9)


# ---------------------------------------------------------------------- any B-spline of degree >= 3
def test_non_uniform_clamped_curve_from_cad():
    a = np.linspace(0.0, 2.0, 10)
    r = 10.0 * np.exp(0.25 * a)
    p = np.c_[r * np.cos(a), r * np.sin(a)]
    chord = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    curve = fs.BSpline.from_scipy(make_interp_spline(chord, p, k=5)).clamped()
    assert not curve.is_uniform
    target = targets.polynomial_fit(curve, 1)
    res = fair(curve, target)
    assert interior_error(res.curve, target)[0] <= 0.005
    np.testing.assert_array_equal(res.curve.knots, curve.knots)


def test_cubic_curve():
    a = np.linspace(0.0, 2.0, 10)
    r = 10.0 * np.exp(0.25 * a)
    curve = fs.BSpline.from_scipy(make_interp_spline(np.arange(10.0), np.c_[r * np.cos(a), r * np.sin(a)], k=3))
    target = targets.polynomial_fit(curve, 1)
    res = fair(curve, target)
    assert res.curve.degree == 3
    assert res.cost < 0.1 * res.initial.cost


# ---------------------------------------------------------------------- status, history, callback
def test_callback_sees_every_iteration_and_can_cancel():
    curve = log_spiral_curve()
    target = targets.polynomial_fit(curve, 1)
    seen = []
    res = fair(curve, target, callback=seen.append)
    assert [i.iteration for i in seen] == list(range(1, res.iterations + 1))
    assert all(isinstance(i, IterationInfo) and i.status == "running" for i in seen)
    assert seen[-1].cost == res.cost
    stopped = fair(curve, target, callback=lambda info: info.iteration < 2)
    assert stopped.status == "cancelled" and stopped.iterations == 2 and not stopped.converged
    assert stopped.cost < stopped.initial.cost


def test_max_iterations_and_history_records():
    curve = log_spiral_curve()
    target = targets.polynomial_fit(curve, 1)
    res = fair(curve, target, max_iterations=2)
    assert res.status == "max_iterations" and res.iterations == 2 and len(res.history) == 3
    zero = fair(curve, target, max_iterations=0)
    assert zero.status == "max_iterations" and zero.iterations == 0
    np.testing.assert_array_equal(zero.curve.control_points, curve.control_points)
    d = res.history[1].to_dict()
    assert set(d) >= {"iteration", "cost", "rms_relative_error", "max_relative_error"}
    assert isinstance(res, FairingResult) and "FairingResult" in repr(res)
    # reported errors are relative radius errors at the stations: check one against profile
    p = fs.profile(res.curve, res.s_bar.size, radius_limit=fs.default_radius_limit(curve))
    rho_hat = target.radius(p.s_bar)
    np.testing.assert_allclose(res.relative_errors, np.abs(p.radius - rho_hat) / np.abs(rho_hat), rtol=1e-6, atol=1e-9)


def test_fixed_stations_mode_also_descends():
    curve = log_spiral_curve()
    target = targets.polynomial_fit(curve, 1)
    res = fair(curve, target, resample=False)
    assert res.cost < 1e-3 * res.initial.cost
    assert_cost_never_rises(res)


# ---------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"ends": "G3"}, "ends must be one of"),
        ({"samples": 1}, "samples must be >= 2"),
        ({"tolerance": -1.0}, "tolerance must be a finite number > 0"),
        ({"max_iterations": -1}, "max_iterations must be >= 0"),
        ({"callback": 3}, "callback must be callable"),
    ],
    ids=["ends", "samples", "tolerance", "iterations", "callback"],
)
def test_bad_options(kwargs, match):
    curve = log_spiral_curve(8)
    with pytest.raises(InvalidInputError, match=match):
        fair(curve, targets.arc(10.0), **kwargs)


def test_bad_curves_and_targets():
    curve = log_spiral_curve(8)
    with pytest.raises(InvalidInputError, match="target must be a fairspline.targets.Target"):
        fair(curve, 10.0)
    quad = fs.BSpline.uniform(curve.control_points, degree=2)
    with pytest.raises(InvalidInputError, match="degree >= 3"):
        fair(quad, targets.arc(10.0))
    with pytest.raises(InvalidInputError, match="target must be a curvature or radius target for a planar curve"):
        fair(curve, targets.planar())
    with pytest.raises(InvalidInputError, match="ends must be one of .* for a planar curve"):
        fair(curve, targets.arc(10.0), ends="G3")
    point = fs.BSpline.uniform(np.zeros((8, 2)) + [[1.0, 2.0]])
    with pytest.raises(InvalidInputError, match="not all equal"):
        fair(point, targets.arc(10.0))
    # a cusp: R'(t) = 0 at the middle knot of a symmetric there-and-back control polygon
    cusp = fs.BSpline.uniform(np.c_[[0, 1, 2, 3, 4, 5, 4, 3, 2, 1, 0], [0, 1, 1, 1, 1, 1, 1, 1, 1, 1, 0]])
    with pytest.raises(InvalidInputError, match="cusp"):
        fair(cusp, targets.arc(10.0), samples=11)


def test_lowercase_end_names_from_the_cli():
    curve = log_spiral_curve(8)
    assert fair(curve, targets.polynomial_fit(curve, 1), ends="g1", max_iterations=2).ends == "G1"


# ---------------------------------------------------------------------- robustness (hypothesis)
@settings(max_examples=200, deadline=None)
@given(
    ys=st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=4, max_size=8),
    space=st.sampled_from(["curvature", "radius"]),
    ends=st.sampled_from(["fixed-control-points", "G0", "G1", "G2"]),
)
def test_random_point_sets_never_raise_the_cost(ys, space, ends):
    pts = np.c_[np.arange(len(ys)) * 2.0, np.asarray(ys)]
    try:
        curve = natural(pts)
        target = targets.polynomial_fit(curve, 2, space=space, samples=21)
        res = fair(curve, target, samples=17, max_iterations=2, ends=ends)
    except FairsplineError:
        return  # documented refusals (inflections in radius space, cusps) are fine
    assert_cost_never_rises(res)
    assert np.all(np.isfinite(res.curve.control_points))
    assert res.status in ("converged", "constrained", "max_iterations", "stalled")
    if res.converged:  # honest: converged means the target was met
        assert np.isfinite(res.rms_relative_error) and res.rms_relative_error <= fs.fairing.DEFAULT_TARGET_RTOL


def test_station_placer_matches_exact_arc_length():
    from fairspline._fair_stations import StationPlacer

    for curve in (log_spiral_curve(40), fs.interpolate(ellipse_points(th1=np.pi / 6)[0], parametrization="uniform").curve):
        placer = StationPlacer(np.asarray(curve.knots), curve.degree, curve.n_control_points)
        t = placer.stations(np.asarray(curve.control_points), 161)[0]
        table = fs.ArcLength(curve)  # adaptive, exact to 1e-12
        np.testing.assert_allclose(table.s(t), np.linspace(0, 1, 161) * table.total, rtol=0, atol=1e-11 * table.total)


@pytest.mark.parametrize("ends", ["fixed-control-points", "G0", "G1", "G2"])
@pytest.mark.parametrize("small", [False, True], ids=["quintic", "cubic-4-points"])
def test_parametrization_products_match_its_sparse_matrix(ends, small):
    from fairspline._fair_ends import end_rows, parametrization

    if small:  # four control points: the G2 end blocks overlap and make one block
        pts = np.array([[0.0, 0.0], [1.0, 0.6], [2.0, 0.7], [3.0, 0.2]])
        curve = fs.BSpline.from_scipy(make_interp_spline(np.arange(4.0), pts, k=3))
    else:
        curve = log_spiral_curve(12)
    par = parametrization(curve, ends)
    if small and ends == "G2":
        assert len(par.blocks) == 1
    rng = np.random.default_rng(7)
    z, v = rng.normal(size=par.nz), rng.normal(size=2 * curve.n_control_points)
    np.testing.assert_allclose(par.apply(z), par.P @ z, rtol=0, atol=1e-14)
    np.testing.assert_allclose(par.apply_t(v), par.PT @ v, rtol=0, atol=1e-14)
    dense = par.P.toarray()
    np.testing.assert_allclose(dense.T @ dense, np.eye(par.nz), rtol=0, atol=1e-13)  # orthonormal columns
    # every z keeps the end constraints (the rows vanish on the input's own displacement 0)
    q = par.control_points(z).ravel()
    for at_start in (True, False):
        block, rows = end_rows(curve, ends, at_start)
        coords = np.ravel(np.c_[2 * block, 2 * block + 1])
        q0 = np.asarray(curve.control_points, dtype=float).ravel()
        np.testing.assert_allclose(rows @ (q[coords] - q0[coords]), 0.0, rtol=0, atol=1e-12)


def test_station_tables_are_shared_per_knot_vector_and_read_only():
    from fairspline._fair_stations import StationPlacer, tables_for

    curve = log_spiral_curve(10)
    knots = np.asarray(curve.knots)
    placer, table = tables_for(knots, curve.degree, curve.n_control_points)
    again = tables_for(knots.copy(), curve.degree, curve.n_control_points)
    assert again[0] is placer and again[1] is table
    other = tables_for(knots * 2.0, curve.degree, curve.n_control_points)
    assert other[0] is not placer
    np.testing.assert_array_equal(other[0].a, 2.0 * placer.a)
    with pytest.raises(ValueError, match="read-only"):
        placer.h[0] = 1.0
    fresh = StationPlacer(knots, curve.degree, curve.n_control_points)
    cp = np.asarray(curve.control_points)
    for got, expect in zip(placer.stations(cp, 81), fresh.stations(cp, 81)):
        np.testing.assert_array_equal(got, expect)


@pytest.mark.parametrize("clamp", [False, True], ids=["uniform", "clamped"])
def test_tabulated_basis_derivatives_match_scipy(clamp):
    from fairspline._fair_stations import SpanPolynomials, Stations

    curve = log_spiral_curve(10)
    curve = curve.clamped() if clamp else curve
    knots, cp = np.asarray(curve.knots), np.asarray(curve.control_points)
    table = SpanPolynomials(knots, curve.degree, curve.n_control_points)
    t = np.linspace(*curve.domain, 301)
    st = Stations(knots, curve.degree, curve.n_control_points, t, table=table)
    ref = curve.to_scipy()
    for nu, b in ((1, st.b1), (2, st.b2), (3, st.b3)):
        mine = np.einsum("ij,ijk->ik", b, cp[st.idx])
        expect = ref.derivative(nu)(t)
        np.testing.assert_allclose(mine, expect, rtol=0, atol=1e-10 * np.abs(expect).max())


# ---------------------------------------------------------------------- honest results (defaults, statuses)
def _bundled_points(name):
    from importlib import resources

    from fairspline.io import read_points

    with resources.as_file(resources.files("fairspline") / "data" / name) as path:
        return read_points(path)


def test_default_ends_keep_the_arch_in_place_where_the_papers_ends_let_it_drift():
    ps = _bundled_points("arch3.csv")
    curve = fs.fit(ps.points, ps.gradients, parametrization="uniform").curve
    target = targets.polynomial_fit(curve, 2)
    kept = fair(curve, target)
    drift = fair(curve, target, ends="fixed-control-points")
    assert kept.ends == "G0" and kept.converged
    a, b = curve.domain
    for t in (a, b):
        assert np.allclose(kept.curve.evaluate(t), curve.evaluate(t), atol=1e-9 * curve.size())
    # measured independently: the G0 result stays within a unit; the paper's ends move it far
    assert hausdorff(kept.curve, curve) < 1.0
    assert hausdorff(drift.curve, curve) > 100.0
    assert kept.max_deviation == pytest.approx(hausdorff(kept.curve, curve), rel=1e-4)
    assert kept.perimeter_before == pytest.approx(fs.arc_length(curve), rel=1e-10)
    assert kept.perimeter_after == pytest.approx(fs.arc_length(kept.curve), rel=1e-10)
    a0, a1 = fs.analyze(curve), fs.analyze(kept.curve)
    assert (kept.extrema_before, kept.extrema_after) == (a0.n_curvature_extrema, a1.n_curvature_extrema)
    assert (kept.inflections_before, kept.inflections_after) == (a0.n_inflections, a1.n_inflections)
    d = kept.to_dict()
    assert d["status"] == "converged" and d["ends"] == "G0" and d["max_deviation"] == pytest.approx(kept.max_deviation)


def test_converged_only_when_the_target_is_met():
    curve = log_spiral_curve()
    # a radius no curve can have: the error is infinite, never "converged"
    tiny = fair(curve, targets.arc(1e-300), max_iterations=5)
    assert tiny.status != "converged" and not np.isfinite(tiny.rms_relative_error)
    # an arc of the wrong turning sense with G2 ends (end curvature kept): out of reach
    far = fair(curve, targets.arc(-30.0), ends="G2", max_iterations=30)
    assert far.status in ("constrained", "max_iterations", "stalled") and far.rms_relative_error > 0.01
    if far.status == "constrained":
        assert "out of reach" in far.reason and "G2" in far.reason
    # a reachable target: converged, and its error is within target_rtol
    met = fair(curve, targets.polynomial_fit(curve, 1))
    assert met.status == "converged" and met.rms_relative_error <= fs.fairing.DEFAULT_TARGET_RTOL
    strict = fair(curve, targets.polynomial_fit(curve, 1), target_rtol=1e-12, max_iterations=3)
    assert strict.status != "converged"


def test_automatic_fairing_through_fair():
    pts = np.c_[np.linspace(0, 10, 25), np.sin(np.linspace(0, 10, 25) / 3)]
    pts = pts + np.random.default_rng(3).normal(0, 0.01, pts.shape)
    curve = fs.interpolate(pts, parametrization="chord").curve
    res = fair(curve, tolerance=0.05, points=pts)
    assert res.automatic and res.status == "converged" and "within the tolerance" in res.reason
    assert hausdorff(res.curve, curve) <= 0.05 * (1 + 1e-6)
    assert res.extrema_after < res.extrema_before and res.inflections_after <= res.inflections_before
    assert res.target.space == "curvature" and res.rms_relative_error < 1e-6  # it follows its own distribution
    assert fair(curve, "auto", tolerance=0.05, points=pts).curve.allclose(res.curve)
    with pytest.raises(InvalidInputError, match="tolerance must be given for automatic fairing"):
        fair(curve)
    with pytest.raises(InvalidInputError, match="target must be a fairspline.targets.Target, 'auto' or None"):
        fair(curve, "smooth", tolerance=0.05)


def test_a_target_beyond_the_tolerance_still_moves_the_curve_within_it():
    # An airfoil (E387) faired, then asked for 20 % more curvature around s̄ = 0.3 within 0.005
    # (0.5 % of its chord): the unconstrained run moves it 0.0053.  With the whole budget spent
    # on that run the curve came back unchanged; now the run within the slack gets the other half.
    ps = fs.io.read_input(data_path("e387.dat"), kind="points")
    curve = fs.fair(fs.interpolate(ps.points).curve, tolerance=0.005, points=ps.points).curve
    prof = fs.profile(curve, 1001)
    bump = np.where(np.abs(prof.s_bar - 0.3) < 0.08, 0.5 * (1 + np.cos(np.pi * (prof.s_bar - 0.3) / 0.08)), 0.0)
    target = targets.from_samples(prof.s_bar, curvature=prof.kappa * (1 + 0.2 * bump))
    r = fs.fair(curve, target, tolerance=0.005, max_iterations=40, points=ps.points)
    assert fs.analysis.deviation(r.curve, curve, points=ps.points) <= 0.005 * (1 + 1e-3)  # measured independently
    assert r.rms_relative_error < 0.25 * r.history[0].rms_relative_error  # it moved toward the target
    assert r.iterations <= 40 and "max_iterations = 40" in r.reason
