"""Fairness metrics against closed forms (polynomial curves reproduced exactly by quintics)."""

import json

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import make_interp_spline
from scipy.spatial import cKDTree

import fairspline as fs
from fairspline.analysis import analyze, deviation
from fairspline.errors import InvalidInputError


def polynomial_curve(fx, fy, t0, t1, n=9):
    """A quintic B-spline that *is* the polynomial curve (fx(t), fy(t)) of degree <= 5.

    scipy's not-a-knot quintic interpolation reproduces polynomials of degree <= 5 exactly.
    """
    t = np.linspace(t0, t1, n)
    return fs.BSpline.from_scipy(make_interp_spline(t, np.c_[fx(t), fy(t)], k=5))


def cubic():
    return polynomial_curve(lambda t: t, lambda t: t**3, -1.0, 1.5)


def arc_s(speed, t0, t):
    return quad(speed, t0, t, epsabs=1e-13, epsrel=1e-13)[0]


def test_cubic_inflection_extrema_radius_energy_against_closed_forms():
    c = cubic()
    a = analyze(c)
    speed = lambda t: np.sqrt(1 + 9 * t**4)  # noqa: E731
    kappa = lambda t: 6 * t / (1 + 9 * t**4) ** 1.5  # noqa: E731
    assert a.perimeter == pytest.approx(arc_s(speed, -1, 1.5), rel=1e-11)
    # one inflection at t = 0
    assert a.n_inflections == 1
    assert a.inflections_s[0] == pytest.approx(arc_s(speed, -1, 0), rel=1e-9)
    # curvature extrema where 45 t^4 = 1
    te = 45 ** -0.25
    assert a.n_curvature_extrema == 2
    np.testing.assert_allclose(a.curvature_extrema_s, [arc_s(speed, -1, -te), arc_s(speed, -1, te)], rtol=1e-8)
    np.testing.assert_allclose(a.curvature_extrema_kappa, [kappa(-te), kappa(te)], rtol=1e-9)
    assert a.min_radius == pytest.approx(1 / kappa(te), rel=1e-9)
    assert a.max_radius == a.radius_limit  # infinite at the inflection, capped
    assert a.max_curvature == pytest.approx(kappa(te), rel=1e-9)

    # ∫ (dκ/ds)² ds = ∫ κ'(t)² / |R'(t)| dt
    def dk(t):
        h = 1 + 9 * t**4
        return 6 / h**1.5 - 6 * t * 1.5 * 36 * t**3 / h**2.5

    energy = quad(lambda t: dk(t) ** 2 / speed(t), -1, 1.5, epsabs=1e-13, epsrel=1e-13, limit=200)[0]
    assert a.curvature_variation_energy == pytest.approx(energy, rel=1e-9)


def test_parabola_has_one_extremum_and_no_inflection():
    c = polynomial_curve(lambda t: t, lambda t: t**2, -1.0, 2.0)
    a = analyze(c, radius_limit=1e3)
    assert a.n_inflections == 0
    assert a.n_curvature_extrema == 1
    speed = lambda t: np.sqrt(1 + 4 * t**2)  # noqa: E731
    assert a.curvature_extrema_s[0] == pytest.approx(arc_s(speed, -1, 0), rel=1e-9)
    assert a.min_radius == pytest.approx(0.5, rel=1e-10)  # kappa = 2 at the vertex
    assert a.max_radius == pytest.approx(speed(2.0) ** 3 / 2, rel=1e-10)  # at t = 2
    assert a.radius_limit == 1e3


def test_reversal_keeps_counts_and_mirrors_locations():
    c = cubic()
    a, b = analyze(c), analyze(c.reversed())
    assert (a.n_inflections, a.n_curvature_extrema) == (b.n_inflections, b.n_curvature_extrema)
    np.testing.assert_allclose(np.sort(a.perimeter - b.curvature_extrema_s), a.curvature_extrema_s, rtol=1e-9)
    assert a.curvature_variation_energy == pytest.approx(b.curvature_variation_energy, rel=1e-9)


def test_straight_line_has_no_inflections():
    line = fs.BSpline.uniform(np.c_[np.arange(8.0), 0.5 * np.arange(8.0)])
    a = analyze(line)
    assert a.n_inflections == 0 and a.n_curvature_extrema == 0
    assert a.curvature_variation_energy == pytest.approx(0.0, abs=1e-20)
    assert a.max_radius == a.radius_limit


def test_to_dict_is_json_ready():
    d = json.loads(json.dumps(analyze(cubic()).to_dict()))
    assert d["n_inflections"] == 1 and len(d["curvature_extrema_s"]) == 2
    assert {"perimeter", "min_radius", "max_radius", "curvature_variation_energy"} <= set(d)


def test_deviation_of_a_shifted_line_and_against_brute_force():
    line = fs.BSpline.uniform(np.c_[np.arange(8.0), np.zeros(8)])
    up = line.with_control_points(line.control_points + [0.0, 0.3])
    assert deviation(line, up) == pytest.approx(0.3, rel=1e-12)
    c = cubic()
    other = c.with_control_points(c.control_points * [1.0, 1.05] + [0.01, 0.0])
    # brute force: dense samples both ways and nearest neighbours (scipy cKDTree)
    t = np.linspace(*c.domain, 200001)
    pa, pb = c(t), other(t)
    brute = max(cKDTree(pb).query(pa)[0].max(), cKDTree(pa).query(pb)[0].max())
    assert deviation(c, other) == pytest.approx(brute, rel=1e-6)
    assert deviation(c, c) == pytest.approx(0.0, abs=1e-12)


def test_bad_input():
    with pytest.raises(InvalidInputError, match="curve must be a fairspline.BSpline"):
        analyze([[0, 0], [1, 1]])
    space = fs.BSpline.uniform(np.c_[np.arange(7.0), np.zeros(7), np.arange(7.0) ** 2])
    assert analyze(space).dimension == 3  # space curves are analysed (tests/test_space.py)
    with pytest.raises(InvalidInputError, match="samples must be >= 2"):
        analyze(cubic(), samples=1)
    with pytest.raises(InvalidInputError, match="dimension"):
        deviation(cubic(), space)


def test_closed_curve_counts_the_extremum_at_the_seam():
    # an ellipse through 12 symmetric points, closed: by symmetry the curvature extrema sit at the
    # four vertices, one of them on the seam (s = 0 = L)
    th = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    curve = fs.interpolate(np.c_[2 * np.cos(th), np.sin(th)], closed=True, parametrization="uniform").curve
    assert fs.analysis.is_closed(curve)
    a = fs.analyze(curve)
    L = a.perimeter
    assert a.n_curvature_extrema == 4
    pos = np.sort(np.mod(a.curvature_extrema_s + 1e-9 * L, L) - 1e-9 * L)
    np.testing.assert_allclose(pos, [0, L / 4, L / 2, 3 * L / 4], atol=1e-7 * L)
    assert a.n_inflections == 0
    assert not fs.analysis.is_closed(fs.interpolate(np.c_[2 * np.cos(th), np.sin(th)], parametrization="uniform").curve)


def test_deviation_finds_the_largest_distance_between_samples():
    # a straight run with one control point lifted: the bump's crest lies between the samples
    # of a coarse grid, where a sampled maximum would miss it
    from reference import hausdorff

    q = np.c_[np.arange(12.0), np.zeros(12)]
    line = fs.BSpline.uniform(q)
    q[6, 1], q[7, 1] = 0.3, 0.17  # crest between knots: a 2-per-span grid misses it by 3 %
    bump = fs.BSpline.uniform(q)
    truth = hausdorff(line, bump, per_span=2000)
    for samples in (2, 3, 8):
        assert deviation(bump, line, samples=samples) == pytest.approx(truth, rel=1e-7)


# ---------------------------------------------------------------- logarithmic curvature graph
def _interpolated(points, tangents):
    """Interpolation of densely sampled points with the exact gradients dR/dt at the ends (Eq. 15)."""
    n = len(points)
    return fs.interpolate(points, gradients={i: tangents[i] for i in (0, 1, n - 2, n - 1)}, parametrization="uniform").curve


def log_spiral(b=0.2, turns=2.0, n=60):
    """r = exp(b theta), sampled at equal arc length: rho = b s, so the graph has slope 1."""
    k = np.sqrt(1 + b * b) / b  # s = k r from the pole
    s = np.linspace(k, k * np.exp(b * 2 * np.pi * turns), n)
    r = s / k
    th = np.log(r) / b
    dr, dth = 1 / k, 1 / (b * r * k)
    tangents = np.c_[dr * np.cos(th) - r * np.sin(th) * dth, dr * np.sin(th) + r * np.cos(th) * dth] * (s[1] - s[0])
    return _interpolated(np.c_[r * np.cos(th), r * np.sin(th)], tangents), b


def clothoid_curve(s0=0.5, s1=2.5, n=60):
    """kappa = s (Fresnel integrals): rho |ds/drho| = 1 / rho, slope -1 and intercept 0."""
    from scipy.special import fresnel

    s = np.linspace(s0, s1, n)
    fy, fx = fresnel(s / np.sqrt(np.pi))
    tangents = np.c_[np.cos(s**2 / 2), np.sin(s**2 / 2)] * (s[1] - s[0])
    return _interpolated(np.sqrt(np.pi) * np.c_[fx, fy], tangents)


def test_log_curvature_graph_of_a_log_spiral_has_slope_one():
    from fairspline.analysis import log_curvature_graph

    curve, b = log_spiral()
    log_rho, log_v, alpha, intercept = log_curvature_graph(curve, samples=301)
    assert abs(alpha - 1.0) < 0.02
    assert abs(intercept - (-np.log(b))) < 0.05  # rho ds/drho = rho / b
    assert log_rho.shape == log_v.shape and log_rho.shape[0] > 250
    assert np.allclose(log_v, log_rho - np.log(b), atol=0.05)  # every station, not only the fit


def test_log_curvature_graph_of_a_clothoid_has_slope_minus_one():
    from fairspline.analysis import log_curvature_graph

    log_rho, log_v, alpha, intercept = log_curvature_graph(clothoid_curve())
    assert abs(alpha + 1.0) < 0.02
    assert abs(intercept) < 0.02
    assert np.ptp(log_rho) > np.log(4.0)  # radius 2 ... 0.4


def test_log_curvature_graph_leaves_out_inflections_and_capped_stations():
    from fairspline.analysis import log_curvature_graph

    # y = x^3 - x: an inflection at x = 0 and two curvature extrema; no station keeps kappa ~ 0
    curve = polynomial_curve(lambda t: t, lambda t: t**3 - t, -1.5, 1.5)
    log_rho, log_v, _, _ = log_curvature_graph(curve, samples=400)
    a = analyze(curve)
    assert a.n_inflections == 1
    assert log_rho.shape[0] < 400 and np.all(np.isfinite(log_rho)) and np.all(np.isfinite(log_v))
    assert np.all(log_rho < np.log(a.radius_limit))
    with pytest.raises(InvalidInputError, match="samples must"):
        log_curvature_graph(curve, samples=2)


def test_log_aesthetic_line_matches_the_target_closed_form():
    from fairspline import targets
    from fairspline.analysis import log_aesthetic_line

    for alpha in (1.0, -1.0, 2.0, 0.0, 0.5):
        t = targets.log_aesthetic(alpha, 10.0, 30.0)
        a, c, x0, x1 = log_aesthetic_line(t, 40.0)
        # numerically: rho(s) from the target, log(rho |ds/drho|) by finite differences
        sb = np.linspace(0.05, 0.95, 50)
        rho = np.asarray(t.radius(sb))
        h = 1e-6
        drho_ds = (np.asarray(t.radius(sb + h)) - np.asarray(t.radius(sb - h))) / (2 * h * 40.0)
        assert a == alpha
        assert np.allclose(np.log(rho / np.abs(drho_ds)), a * np.log(rho) + c, atol=1e-6)
        assert (x0, x1) == pytest.approx((np.log(10.0), np.log(30.0)))
    with pytest.raises(InvalidInputError, match="target must"):
        log_aesthetic_line(targets.arc(5.0), 40.0)


def test_the_energy_refines_only_the_spans_that_need_it(monkeypatch):
    # issue 12: a random walk's few near-cusps made every span be split 64 ways (10 s and
    # 1.8 GB for 10,000 points); the result must stay that of refining everything
    import fairspline.analysis as an

    rng = np.random.default_rng(1)
    c = fs.BSpline.uniform(np.cumsum(rng.normal(size=(400, 2)), axis=0))
    spans = c.breakpoints.shape[0] - 1
    counted = []
    real = an._kappa_parts
    monkeypatch.setattr(an, "_kappa_parts", lambda curve, t: counted.append(t.shape[0]) or real(curve, t))
    energy = an._energy(c)
    assert sum(counted) <= 12 * 24 * spans  # every span to 64 pieces would be 127 x 24 x spans
    x, w = an.gauss_legendre(24)
    edges = np.concatenate([np.linspace(a, b, 65)[:-1] for a, b in zip(c.breakpoints[:-1], c.breakpoints[1:])] + [c.breakpoints[-1:]])
    nodes = (edges[:-1, None] + np.diff(edges)[:, None] * x[None, :]).ravel()
    _, dk, speed = real(c, nodes)
    reference = float(np.sum(((dk**2 / speed).reshape(-1, 24) @ w) * np.diff(edges)))
    assert energy == pytest.approx(reference, rel=1e-9)


def test_one_inflection_rule_ignores_curvature_of_rounding_size():
    """A straight run with curvature far below INFLECTION_RTOL / size has no inflection; the
    automatic fairing's count is analyze's (one rule)."""
    from fairspline.analysis import INFLECTION_RTOL
    from fairspline.autofair import significant_inflections

    x = np.linspace(0.0, 10.0, 12)
    wiggle = 1e-3 * INFLECTION_RTOL * np.sin(3.0 * x)  # sign changes, but of rounding size
    curve = fs.BSpline.uniform(np.c_[x, wiggle])
    assert fs.analyze(curve).n_inflections == 0
    assert significant_inflections(curve) == 0
    s_curve = fs.BSpline.uniform(np.c_[x - 5.0, np.sin((x - 5.0) / 2.0)])
    assert significant_inflections(s_curve) == fs.analyze(s_curve).n_inflections == 1
