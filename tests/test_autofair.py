"""Automatic fairing within a tolerance (fairspline.autofair, ``fair(curve, tolerance=δ)``).

Oracles for the deviation bound: between the curves, reference.hausdorff (the bench's
independent measure, bench/corpus.py: scipy evaluation, golden-section search and Newton steps,
sampled densely, both ways); from given points to a curve, the distance of each point to a dense
polyline of the curve (nearest vertex by a k-d tree, then projection onto its two adjacent
segments).  Both are independent of the solver's own measure.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import fresnel

import fairspline as fs
from fairspline.autofair import fair_within, significant_inflections

from reference import hausdorff, polyline_distances


def dense(curve, per_span):
    a, b = curve.domain
    return curve.evaluate(np.linspace(a, b, per_span * curve.n_segments + 1))


def noisy_clothoid(m=40, sigma=0.002, seed=0):
    s = np.linspace(0.2, 1.6, m)
    fs_, fc = fresnel(s)
    truth = np.c_[fc, fs_]
    size = np.linalg.norm(np.ptp(truth, axis=0))
    rng = np.random.default_rng(seed)
    return truth + rng.normal(0.0, sigma * size, truth.shape), truth


def test_polyline_distance_oracle_on_concentric_circles():
    th = np.linspace(0, 2 * np.pi, 4001)
    outer = np.c_[np.cos(th), np.sin(th)] * 2.0
    inner = np.c_[np.cos(th[::7]), np.sin(th[::7])] * 1.5
    assert np.allclose(polyline_distances(inner, outer), 0.5, atol=1e-6)


def test_noisy_clothoid_gets_fairer_within_the_tolerance_and_nearer_the_truth():
    pts, truth = noisy_clothoid()
    curve = fs.interpolate(pts, parametrization="chord").curve
    delta = 0.005 * curve.size()
    out = fair_within(curve, delta, ends="G0", points=pts)
    assert out.status == "converged"
    assert hausdorff(out.curve, curve) <= delta * (1 + 1e-6)
    assert polyline_distances(pts, dense(out.curve, 300)).max() <= delta * (1 + 1e-6)
    before, after = fs.analyze(curve), fs.analyze(out.curve)
    assert len(after.curvature_extrema_s) * 4 <= len(before.curvature_extrema_s)
    assert significant_inflections(out.curve) <= significant_inflections(curve)
    # the clothoid's curvature is pi * s (fresnel's parametrization): compare at equal s_bar
    true_curve = fs.interpolate(truth, parametrization="chord").curve
    ref = fs.profile(true_curve, 401).kappa[10:-10]

    def rms(c):
        return np.sqrt(np.mean((fs.profile(c, 401).kappa[10:-10] - ref) ** 2))

    assert rms(out.curve) * 2 <= rms(curve)


@pytest.mark.parametrize("ends", ["G0", "G1", "G2", "fixed-control-points"])
def test_ends_are_kept_as_asked(ends):
    pts, _ = noisy_clothoid(seed=3)
    curve = fs.interpolate(pts, parametrization="chord").curve
    out = fair_within(curve, 0.005 * curve.size(), ends=ends)
    a, b = curve.domain
    new = out.curve
    if ends == "fixed-control-points":
        assert np.allclose(new.control_points[[0, -1]], curve.control_points[[0, -1]], atol=1e-9)
        return
    for t in (a, b):
        assert np.allclose(new.evaluate(t), curve.evaluate(t), atol=1e-9 * curve.size())
        d0, d1 = curve.evaluate(t, 1), new.evaluate(t, 1)
        if ends in ("G1", "G2"):
            cos = d0 @ d1 / np.linalg.norm(d0) / np.linalg.norm(d1)
            assert cos > 1 - 1e-12
        if ends == "G2":
            assert np.isclose(fs.curvature(new, t), fs.curvature(curve, t), rtol=1e-7)


def test_no_room_returns_the_input_and_says_why():
    pts, _ = noisy_clothoid(seed=5)
    curve = fs.interpolate(pts, parametrization="chord").curve
    out = fair_within(curve, 1e-18 * curve.size())  # below rounding: no trial fits
    assert out.status == "constrained"
    assert "tolerance" in out.reason
    assert out.curve is curve


def test_a_fair_curve_needs_no_change_beyond_the_tolerance():
    # points on a circle arc: already fair; whatever is returned stays within δ and fair
    th = np.linspace(0, 2.0, 15)
    pts = np.c_[np.cos(th), np.sin(th)] * 10
    curve = fs.interpolate(pts, parametrization="chord").curve
    delta = 0.005 * curve.size()
    out = fair_within(curve, delta)
    assert hausdorff(out.curve, curve) <= delta * (1 + 1e-6)
    assert significant_inflections(out.curve) == 0


def test_cancel_keeps_the_best_so_far():
    pts, _ = noisy_clothoid(seed=7)
    curve = fs.interpolate(pts, parametrization="chord").curve
    calls = []
    out = fair_within(curve, 0.005 * curve.size(), callback=lambda k, lg, dev: calls.append(k) or len(calls) < 3)
    assert len(calls) == 3
    assert out.status == "cancelled"


@settings(max_examples=25)
@given(seed=st.integers(0, 10_000), m=st.integers(6, 30), sigma=st.floats(0.0, 0.02),
       rel=st.sampled_from([1e-3, 5e-3, 2e-2]), ends=st.sampled_from(["G0", "G1", "G2"]))
def test_deviation_bound_holds_on_random_inputs(seed, m, sigma, rel, ends):
    rng = np.random.default_rng(seed)
    # a smooth random path plus noise: cumulative turning with random curvature
    heading = np.cumsum(rng.normal(0.0, 0.4, m))
    pts = np.cumsum(np.c_[np.cos(heading), np.sin(heading)], axis=0) * rng.uniform(0.5, 20)
    pts = pts + rng.normal(0.0, sigma * np.linalg.norm(np.ptp(pts, axis=0)), pts.shape)
    curve = fs.interpolate(pts, parametrization="chord").curve
    delta = rel * curve.size()
    out = fair_within(curve, delta, ends=ends, points=pts)
    assert hausdorff(out.curve, curve, per_span=200) <= delta * (1 + 1e-5)
    assert polyline_distances(pts, dense(out.curve, 200)).max() <= delta * (1 + 1e-5)
    assert significant_inflections(out.curve) <= significant_inflections(curve)


# ---------------------------------------------------------------------- the smoothing solve
def _dense_smoothing(curve, ends, u, lam, weights):
    """The anchored smoothing solve of one trial, dense: scipy's design matrix, the energy Gram
    matrix of scipy's basis derivatives on a 10-point Gauss rule per span, one KKT solve."""
    from scipy.interpolate import BSpline as SciBSpline

    from fairspline.autofair import _end_rows, _periodic_size

    p, n, dim = curve.degree, curve.n_control_points, curve.dimension
    n_free = _periodic_size(curve) or n
    fold = np.zeros((n, n_free))
    fold[np.arange(n), np.arange(n) % n_free] = 1.0
    b0 = SciBSpline.design_matrix(u, curve.knots, p).toarray() @ fold
    x, w = np.polynomial.legendre.leggauss(10)
    bp = curve.breakpoints
    lo, hi = bp[:-1, None], bp[1:, None]
    t = (lo + (hi - lo) * (x + 1) / 2).ravel()
    wt = (weights[:, None] * (hi - lo) / 2 * w).ravel()
    d3 = SciBSpline(curve.knots, np.eye(n), p).derivative(3)(t)  # (nodes, n): every basis function
    gram = (d3 * wt[:, None]).T @ d3
    a = b0.T @ b0 / u.size + lam * fold.T @ gram @ fold
    rhs = (b0.T @ curve.evaluate(_anchor_params(curve))) / u.size
    big = np.kron(a, np.eye(dim))
    if n_free < n:
        sol = np.linalg.solve(big, rhs.ravel())
    else:
        c, cv = _end_rows(curve, ends)
        kkt = np.block([[big, c.T], [c, np.zeros((c.shape[0], c.shape[0]))]])
        sol = np.linalg.solve(kkt, np.r_[rhs.ravel(), cv])[: n_free * dim]
    return fold @ sol.reshape(n_free, dim)


def _anchor_params(curve):
    from fairspline.autofair import _Smoother

    return _Smoother(curve, "G0").u0


@pytest.mark.parametrize("backend", ["rust", "numpy"])
@pytest.mark.parametrize("closed, ends", [(False, "G0"), (False, "G2"), (True, "G0")])
def test_the_smoothing_solve_matches_a_dense_kkt_solve(backend, closed, ends):
    from fairspline import _backend
    from fairspline.autofair import _Smoother

    rng = np.random.default_rng(3)
    th = np.linspace(0, 2 * np.pi, 15, endpoint=not closed)[: 14 if closed else 15]
    pts = np.c_[np.cos(th) * (2 + 0.1 * rng.normal(size=th.size)), np.sin(th)]
    curve = fs.interpolate(pts, parametrization="chord", closed=closed).curve
    weights = np.exp(rng.normal(size=curve.n_segments))
    with _backend.use(backend):
        sm = _Smoother(curve, ends)
        sm.set_weights(weights)
        lam = sm.unit * 10.0**1.5
        if backend == "rust":
            q = sm._kernel.solve(lam, 1, 0)[0]  # one solve, no reprojection
        else:
            q = sm._solve_at(sm.u0, lam).control_points
    want = _dense_smoothing(curve, ends, sm.u0, lam, weights)
    assert np.abs(q - want).max() <= 1e-9 * curve.size()
    if closed:  # the seam stays C^(p-1): the repeated control points are equal
        p = curve.degree
        assert np.array_equal(q[-p:], q[:p])


def _ellipse_offset(curve, a, b, n=3000):
    """Mean signed distance (outward +) of ``curve`` from the ellipse x²/a² + y²/b² = 1, by
    Newton on the ellipse's angle from each sample: an oracle independent of the library."""
    p = curve.evaluate(np.linspace(*curve.domain, n, endpoint=False))
    th = np.arctan2(p[:, 1] / b, p[:, 0] / a)
    for _ in range(30):
        e = np.c_[a * np.cos(th), b * np.sin(th)]
        d1 = np.c_[-a * np.sin(th), b * np.cos(th)]
        th -= ((e - p) * d1).sum(1) / ((d1 * d1).sum(1) - ((e - p) * e).sum(1))
    e = np.c_[a * np.cos(th), b * np.sin(th)]
    sign = np.sign((p[:, 0] / a) ** 2 + (p[:, 1] / b) ** 2 - 1)
    return float(np.mean(sign * np.linalg.norm(p - e, axis=1)))


def test_a_noisy_closed_scan_is_not_shrunk():
    a, b, sigma = 50.0, 25.0, 0.22
    th = np.linspace(0, 2 * np.pi, 120, endpoint=False)
    pts = np.c_[a * np.cos(th), b * np.sin(th)] + np.random.default_rng(0).normal(0, sigma, (120, 2))
    curve = fs.interpolate(pts, parametrization="chord", closed=True).curve
    r = fs.fair(curve, tolerance=1.0, points=pts)
    assert r.status == "converged" and r.extrema_after <= 8 < r.extrema_before
    perimeter = np.pi * (3 * (a + b) - np.sqrt((3 * a + b) * (a + 3 * b)))  # Ramanujan: 1e-6 relative here
    # smoothing alone lay 0.15 sigma inside the truth and 0.5 % short; twicing takes that out
    assert abs(_ellipse_offset(r.curve, a, b)) <= 0.06 * sigma
    assert abs(r.perimeter_after / perimeter - 1) <= 2e-3
    assert hausdorff(r.curve, curve) <= 1.0


def test_the_compiled_correction_solve_matches_the_numpy_one():
    from fairspline.autofair import _Smoother

    rng = np.random.default_rng(5)
    th = np.linspace(0, 3, 12)
    curve = fs.interpolate(np.c_[th, np.sin(th)], parametrization="chord").curve
    sm = _Smoother(curve, "G1")
    lam = sm.unit * 10.0**2
    residual = rng.normal(0, 1e-2, sm.anchors.shape)
    got = sm._kernel.solve_for(sm.u0, lam, residual, True)
    want = sm._solve_at(sm.u0, lam, residual, np.zeros_like(sm.c_rhs)).control_points
    assert np.abs(got - want).max() <= 1e-12
    # homogeneous end conditions: the correction keeps the end points and tangent directions
    fixed = curve.with_control_points(curve.control_points + got)
    for t in curve.domain:
        assert np.allclose(fixed.evaluate(t), curve.evaluate(t), atol=1e-12)
        d0, d1 = curve.derivatives(t, 1)[1], fixed.derivatives(t, 1)[1]
        assert abs(d0[0] * d1[1] - d0[1] * d1[0]) <= 1e-10 * np.dot(d0, d1)
