"""Curvature, radius and arc length against closed forms, scipy derivatives and adaptive quadrature."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
import scipy.interpolate
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import fairspline as fs
from fairspline.errors import InvalidInputError
from fairspline.geometry import cap_radius, default_radius_limit

import reference as ref
from strategies import bsplines, uniform_quintics


def near_cusp(seed: int, t0: float, eps: float, n: int = 8) -> fs.BSpline:
    """A wiggly uniform quintic whose speed at t0 is eps (one control point moved, via Eq. 4)."""
    rng = np.random.default_rng(seed)
    cp = np.cumsum(rng.normal(size=(n + 5, 2)), axis=0)
    j = int(np.floor(t0))
    w = ref.paper_basis(t0 - j, 1)  # dR/dt weights of q_j ... q_{j+5}
    r = int(np.argmax(np.abs(w)))
    cp[j + r] -= (w @ cp[j : j + 6] - eps * np.array([1.0, 0.3])) / w[r]
    return fs.BSpline.uniform(cp)


NEAR_CUSPS = [(0, 3.37, 1e-6), (1, 2.5, 1e-8), (2, 5.0, 1e-5), (3, 1.71, 0.0), (4, 4.2, 1e-4)]


def scipy_kappa(curve: fs.BSpline, t: np.ndarray) -> np.ndarray:
    spl = scipy.interpolate.BSpline(curve.knots, curve.control_points, curve.degree)
    d1, d2 = spl(t, 1), spl(t, 2)
    if curve.dimension == 2:
        return (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(d1[:, 0], d1[:, 1]) ** 3
    return np.linalg.norm(np.cross(d1, d2), axis=1) / np.linalg.norm(d1, axis=1) ** 3


def quintic_parabola(n: int = 6) -> fs.BSpline:
    """y = x**2 exactly as the paper's uniform quintic: x = (t - n/2) / 2 on the domain [0, n]."""
    knots = np.arange(-5.0, n + 6.0)
    coeffs = [[-n / 4, n * n / 16], [0.5, -n / 4], [0.0, 0.25]]  # (x, y) as polynomials in t
    cp = ref.polynomial_control_points(knots, 5, coeffs)
    return fs.BSpline.uniform(cp)


# --------------------------------------------------------------------------- closed forms
def test_parabola_degree_two_curvature_and_length():
    # x = 2t - 1, y = x**2 on t in [0, 1]: one quadratic Bezier piece
    c = fs.BSpline([0, 0, 0, 1, 1, 1], [[-1, 1], [0, -1], [1, 1]], degree=2)
    t = np.linspace(0, 1, 101)
    x = 2 * t - 1
    np.testing.assert_allclose(c.evaluate(t), np.c_[x, x**2], atol=1e-15)
    np.testing.assert_allclose(fs.curvature(c, t), 2 / (1 + 4 * x**2) ** 1.5, rtol=1e-13)
    assert fs.ArcLength(c).total == pytest.approx(ref.parabola_arc_length(-1, 1), rel=1e-13)
    assert fs.arc_length(c, 0.25, 0.75) == pytest.approx(ref.parabola_arc_length(-0.5, 0.5), rel=1e-13)


def test_parabola_as_quintic_by_degree_elevation():
    n = 6
    c = quintic_parabola(n)
    t = np.linspace(0, n, 121)
    x = (t - n / 2) / 2
    np.testing.assert_allclose(c.evaluate(t), np.c_[x, x**2], atol=1e-13)
    np.testing.assert_allclose(fs.curvature(c, t), 2 / (1 + 4 * x**2) ** 1.5, rtol=1e-11)
    np.testing.assert_allclose(fs.radius_of_curvature(c, t), (1 + 4 * x**2) ** 1.5 / 2, rtol=1e-11)
    table = fs.ArcLength(c)
    L = ref.parabola_arc_length(-n / 4, n / 4)
    assert table.total == pytest.approx(L, rel=1e-12)
    xs = np.linspace(-n / 4, n / 4, 13)
    want = np.array([ref.parabola_arc_length(-n / 4, v) for v in xs])
    np.testing.assert_allclose(table.s(2 * xs + n / 2), want, rtol=0, atol=1e-12 * L)
    np.testing.assert_allclose(table.t(want), 2 * xs + n / 2, atol=1e-10)
    # curvature vector points to the centre of curvature (+y side at the vertex), length kappa
    kv = fs.curvature_vector(c, n / 2)
    np.testing.assert_allclose(kv, [0.0, 2.0], atol=1e-12)


def test_line_has_zero_curvature_and_chord_length():
    # collinear control points unevenly spaced: a straight line at varying speed
    s = np.array([0.0, 0.3, 1.1, 1.5, 2.6, 3.0, 4.4, 5.0])
    d = np.array([3.0, 4.0]) / 5
    c = fs.BSpline.uniform(np.array([1.0, 2.0]) + s[:, None] * d)
    t = np.linspace(*c.domain, 51)
    np.testing.assert_allclose(fs.curvature(c, t), 0.0, atol=1e-13)
    np.testing.assert_allclose(fs.curvature_vector(c, t), 0.0, atol=1e-13)
    limit = 123.0
    np.testing.assert_allclose(np.abs(fs.radius_of_curvature(c, t, limit=limit)), limit)
    ends = c.evaluate(np.array(c.domain))
    assert fs.ArcLength(c).total == pytest.approx(np.linalg.norm(ends[1] - ends[0]), rel=1e-13)
    # 3D line too
    c3 = fs.BSpline.uniform(s[:, None] * np.array([1.0, 2.0, 2.0]) / 3)
    np.testing.assert_allclose(fs.curvature(c3, t), 0.0, atol=1e-13)


def test_degree_one_polyline_length_and_zero_curvature():
    cp = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 10.0], [-5.0, 10.0]])
    c = fs.BSpline([0, 0, 1, 2, 5, 5], cp, 1)
    assert fs.ArcLength(c).total == pytest.approx(5 + 6 + 8, rel=1e-14)
    np.testing.assert_array_equal(fs.curvature(c, np.linspace(0, 5, 11)), 0.0)


# --------------------------------------------------------------------------- curvature vs scipy
@pytest.mark.parametrize("dim", [2, 3])
def test_curvature_equals_scipy_formula(dim):
    rng = np.random.default_rng(dim)
    for degree in (2, 3, 5, 7):
        n = degree + 8
        knots = np.sort(rng.uniform(-1, 4, n + degree + 1))
        cp = rng.normal(size=(n, dim)) * 3
        c = fs.BSpline(knots, cp, degree)
        t = np.linspace(*c.domain, 200)[:-1]
        want = scipy_kappa(c, t)
        np.testing.assert_allclose(fs.curvature(c, t), want, rtol=1e-10, atol=1e-12 * np.abs(want).max())
        kv = fs.curvature_vector(c, t)
        np.testing.assert_allclose(np.linalg.norm(kv, axis=1), np.abs(want), rtol=1e-10)
        d1 = scipy.interpolate.BSpline(knots, cp, degree)(t, 1)
        np.testing.assert_allclose(np.einsum("ij,ij->i", kv, d1), 0.0, atol=1e-9 * np.abs(kv).max() * np.abs(d1).max())


def test_zero_speed_gives_nan_without_warnings():
    # q_0 = ... = q_4 make R' = R'' = 0 at t = 0 exactly (Eq. 15): a stationary point
    q = np.array([[1.0, 1.0]] * 5 + [[3.0, 1.0], [4.0, 0.0]])
    c = fs.BSpline.uniform(q)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        np.testing.assert_array_equal(c.evaluate(0.0, 1), 0.0)
        assert math.isnan(fs.curvature(c, 0.0))
        assert np.isnan(fs.curvature_vector(c, 0.0)).all()
        assert math.isnan(fs.radius_of_curvature(c, 0.0))
        assert np.isfinite(fs.curvature(c, 0.5))
        prof = fs.profile(c, 11)
    assert np.isfinite(prof.perimeter)


def test_cap_radius_and_default_limit():
    np.testing.assert_array_equal(cap_radius(np.array([0.5, -0.25, 0.0, 1e-9, -1e-9]), 10.0), [2, -4, 10, 10, -10])
    c = fs.BSpline.uniform(np.c_[np.arange(6.0) * 3, np.arange(6.0) * 4])
    # the curve runs from (6, 8) to (9, 12): its own extent is 5, its control box 25
    assert default_radius_limit(c) == pytest.approx(10 * 5.0)
    with pytest.raises(InvalidInputError, match=r"limit must be a finite number > 0; got -1"):
        fs.radius_of_curvature(c, 0.5, limit=-1)


# --------------------------------------------------------------------------- properties (hypothesis)
def _well_conditioned(curve, t) -> bool:
    sp = np.linalg.norm(curve.evaluate(t, 1), axis=1)
    return bool(sp.min() > 1e-2 * max(curve.size(), 1e-300))


@settings(max_examples=50)
@given(curve=bsplines(degrees=range(2, 8), dims=(2, 3)), theta=st.floats(0, 2 * math.pi),
       shift=st.lists(st.floats(-100, 100), min_size=3, max_size=3), lam=st.floats(0.01, 100))
def test_curvature_invariance(curve, theta, shift, lam):
    a, b = curve.domain
    t = np.linspace(a, b, 23)
    assume(_well_conditioned(curve, t))
    k0 = fs.curvature(curve, t)
    d = curve.dimension
    rot = ref.rotation(theta) if d == 2 else ref.rotation(theta, axis=[1.0, -2.0, 0.5])
    moved = curve.with_control_points(curve.control_points @ rot.T + np.asarray(shift[:d]))
    der = curve.derivatives(t, 2)
    # rounding of |R' x R''| / |R'|^3 where R'' is parallel to R' (a straight piece): |R''| / |R'|^2 eps
    noise = 1e-12 * float(np.max(np.linalg.norm(der[2], axis=1) / np.linalg.norm(der[1], axis=1) ** 2))
    tol = 1e-8 * np.abs(k0).max() + noise
    np.testing.assert_allclose(fs.curvature(moved, t), k0, rtol=1e-8, atol=tol)
    scaled = curve.with_control_points(lam * curve.control_points)
    np.testing.assert_allclose(fs.curvature(scaled, t), k0 / lam, rtol=1e-8, atol=tol / lam)
    rev = fs.curvature(curve.reversed(), a + b - t)
    np.testing.assert_allclose(rev, -k0 if d == 2 else k0, rtol=1e-8, atol=tol)


@settings(max_examples=50)
@given(curve=uniform_quintics(dims=(2,)), frac=st.lists(st.floats(0, 1), min_size=1, max_size=6))
def test_scalar_equals_array_for_geometry(curve, frac):
    a, b = curve.domain
    t = a + (b - a) * np.asarray(frac)
    arr_k = fs.curvature(curve, t)
    arr_r = fs.radius_of_curvature(curve, t)
    table = fs.ArcLength(curve)
    arr_s = table.s(t)
    for j, x in enumerate(t):
        assert isinstance(fs.curvature(curve, float(x)), float)
        np.testing.assert_array_equal(fs.curvature(curve, float(x)), arr_k[j])
        np.testing.assert_array_equal(fs.radius_of_curvature(curve, float(x)), arr_r[j])
        np.testing.assert_array_equal(fs.curvature_vector(curve, float(x)), fs.curvature_vector(curve, t)[j])
        np.testing.assert_array_equal(table.s(float(x)), arr_s[j])


# --------------------------------------------------------------------------- arc length
@pytest.mark.parametrize("seed,t0,eps", NEAR_CUSPS)
def test_arc_length_matches_quad_where_speed_nearly_vanishes(seed, t0, eps):
    c = near_cusp(seed, t0, eps)
    speed = np.linalg.norm(c.evaluate(t0, 1))
    assert speed <= max(eps, 1e-15) * 1.5  # the construction worked: the speed dips to eps
    table = fs.ArcLength(c)
    L = ref.quad_arc_length(c.knots, c.control_points, 5, extra_breaks=[t0])
    assert abs(table.total - L) <= 1e-10 * L
    for x in (0.37, t0 - 1e-3, t0, t0 + 1e-4, 6.9):
        want = ref.quad_arc_length(c.knots, c.control_points, 5, t1=x, extra_breaks=[t0])
        assert abs(table.s(x) - want) <= 1e-10 * L
    s = np.linspace(0.0, table.total, 2001)
    assert np.abs(table.s(table.t(s)) - s).max() <= 1e-10 * table.total
    assert np.all(np.diff(table.t(s)) >= 0)


@pytest.mark.parametrize("seed,t0,eps", NEAR_CUSPS[:3])
def test_arc_length_tolerance_sweep(seed, t0, eps):
    c = near_cusp(seed, t0, eps)
    L = ref.quad_arc_length(c.knots, c.control_points, 5, extra_breaks=[t0])
    pieces = []
    for tol in (1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12):
        table = fs.ArcLength(c, tol=tol)
        assert abs(table.total - L) <= max(tol, 2e-13) * L, tol
        pieces.append(table.n_pieces)
    assert pieces == sorted(pieces)  # tighter tolerance never uses fewer pieces


def test_arc_length_on_nonuniform_3d_curve_and_normalized_views():
    rng = np.random.default_rng(9)
    knots = np.sort(rng.uniform(0, 3, 18))
    cp = np.cumsum(rng.normal(size=(12, 3)), axis=0)
    c = fs.BSpline(knots, cp, 5)
    table = fs.ArcLength(c)
    L = ref.quad_arc_length(knots, cp, 5)
    assert abs(table.total - L) <= 1e-10 * L
    assert fs.arc_length(c) == pytest.approx(table.total, rel=1e-15)
    a, b = c.domain
    assert table.s_normalized(a) == 0.0 and table.s_normalized(b) == pytest.approx(1.0, abs=1e-14)
    sb = np.linspace(0, 1, 11)
    np.testing.assert_allclose(table.s_normalized(table.t_normalized(sb)), sb, atol=1e-12)
    st_ = table.equal_stations(9)
    assert st_[0] == a and st_[-1] == b
    np.testing.assert_allclose(np.diff(table.s(st_)), L / 8, rtol=1e-9)
    with pytest.raises(InvalidInputError, match=r"s must lie in \[0, .*\] \(the perimeter\); got"):
        table.t(2 * L)
    with pytest.raises(InvalidInputError, match=r"s_bar must lie in \[0, 1\]; got 1.5"):
        table.t_normalized(1.5)
    with pytest.raises(InvalidInputError, match=r"tol must be a finite number > 0; got 0"):
        fs.ArcLength(c, tol=0)
    with pytest.raises(InvalidInputError, match=r"curve must be a fairspline.BSpline; got list"):
        fs.ArcLength([1, 2])


def test_arc_length_of_a_point_curve_is_zero():
    c = fs.BSpline.uniform(np.ones((7, 2)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        table = fs.ArcLength(c)
        assert table.total == 0.0
        t = table.t(0.0)
        assert c.domain[0] <= t <= c.domain[1]


def test_profile_stations_and_fields():
    c = near_cusp(4, 4.2, 0.3)
    prof = fs.profile(c, 41, radius_limit=50.0)
    L = ref.quad_arc_length(c.knots, c.control_points, 5)
    assert prof.perimeter == pytest.approx(L, rel=1e-10)
    np.testing.assert_allclose(prof.s, np.linspace(0, L, 41), rtol=1e-10)
    for j in (5, 20, 33):  # stations really are equally spaced in arc length
        assert ref.quad_arc_length(c.knots, c.control_points, 5, t1=prof.t[j]) == pytest.approx(prof.s[j], rel=1e-9)
    spl = scipy.interpolate.BSpline(c.knots, c.control_points, 5)
    np.testing.assert_allclose(prof.points, spl(prof.t), atol=1e-12)
    np.testing.assert_allclose(prof.kappa, scipy_kappa(c, prof.t), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(prof.speed, np.linalg.norm(spl(prof.t, 1), axis=1), rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(prof.tangents, axis=1), 1.0, rtol=1e-13)
    np.testing.assert_allclose(np.einsum("ij,ij->i", prof.tangents, prof.normals), 0.0, atol=1e-13)
    assert np.all(np.abs(prof.radius) <= 50.0)
    np.testing.assert_array_equal(prof.capped, np.abs(prof.kappa) * 50.0 <= 1.0)
    np.testing.assert_allclose(prof.s_bar, prof.s / L, rtol=1e-12)
    np.testing.assert_array_equal(prof.knot_t, np.arange(9.0))
    want_knot_s = [ref.quad_arc_length(c.knots, c.control_points, 5, t1=x) if x > 0 else 0.0 for x in prof.knot_t]
    np.testing.assert_allclose(prof.knot_s, want_knot_s, rtol=1e-10, atol=1e-12)


def test_profile_of_a_space_curve():
    th = np.linspace(0, 2 * np.pi, 11)
    cp = np.c_[2 * np.cos(th), 2 * np.sin(th), 0.5 * th]
    c = fs.BSpline.uniform(cp)
    prof = fs.profile(c, 25)
    spl = scipy.interpolate.BSpline(c.knots, cp, 5)
    d1, d2 = spl(prof.t, 1), spl(prof.t, 2)
    np.testing.assert_allclose(prof.kappa, np.linalg.norm(np.cross(d1, d2), axis=1) / np.linalg.norm(d1, axis=1) ** 3, rtol=1e-11)
    assert np.all(prof.kappa > 0)  # magnitude in 3D
    np.testing.assert_allclose(np.linalg.norm(prof.normals, axis=1), 1.0, rtol=1e-12)
    np.testing.assert_allclose(np.einsum("ij,ij->i", prof.normals, prof.tangents), 0.0, atol=1e-12)
    # the normal points towards the centre of curvature: along the curvature vector (Eq. 8)
    kv = fs.curvature_vector(c, prof.t)
    np.testing.assert_allclose(prof.normals * prof.kappa[:, None], kv, atol=1e-12)
    # a straight space curve has zero normals, not NaN
    line = fs.BSpline.uniform(np.outer(np.arange(7.0), [1.0, 2.0, 3.0]))
    pl = fs.profile(line, 5)
    np.testing.assert_array_equal(pl.normals, 0.0)
    np.testing.assert_allclose(pl.kappa, 0.0, atol=1e-15)


def test_arc_length_of_overflowing_curve_is_refused_not_hung():
    c = fs.BSpline.uniform(np.c_[np.arange(6.0), np.arange(6.0) ** 2] * 1e300)
    with pytest.raises(InvalidInputError, match="curve must have a length representable"):
        fs.ArcLength(c)


# ---------------------------------------------------------------------------- long profiles
def _profile_arrays(p):
    return {f: getattr(p, f) for f in ("t", "s", "s_bar", "points", "tangents", "normals", "kappa", "radius", "speed")}


def test_profile_refuses_an_absurd_count_up_front(monkeypatch):
    from fairspline import geometry

    c = fs.BSpline.uniform(np.c_[np.arange(8.0), np.sin(np.arange(8.0))])
    # refused before any table or station is computed
    monkeypatch.setattr(geometry.ArcLength, "__init__", lambda *a, **k: pytest.fail("computed before the check"))
    want = f"samples must be <= MAX_SAMPLES = {geometry.PROFILE_MAX_SAMPLES} (the sample limit); got {geometry.PROFILE_MAX_SAMPLES + 1}"
    with pytest.raises(fs.InvalidInputError) as exc:
        fs.profile(c, geometry.PROFILE_MAX_SAMPLES + 1)
    assert str(exc.value) == want
    c3 = fs.BSpline.uniform(np.c_[np.arange(8.0), np.sin(np.arange(8.0)), np.cos(np.arange(8.0))])
    with pytest.raises(fs.InvalidInputError, match="MAX_SAMPLES = 10000000 .*; got 1000000000000$"):
        fs.profile(c3, 10**12)


@pytest.mark.parametrize("dim", [2, 3])
def test_profile_blocks_change_no_value(monkeypatch, dim):
    from fairspline import _backend, geometry

    cp = np.cumsum(np.random.default_rng(dim).normal(size=(14, dim)), axis=0)
    with _backend.use("numpy"):
        whole = fs.profile(fs.BSpline.uniform(cp), 1001)
        monkeypatch.setattr(geometry, "_PROFILE_BLOCK", 64)  # 16 blocks, the last one short
        parts = fs.profile(fs.BSpline.uniform(cp), 1001)
    for name, arr in _profile_arrays(whole).items():
        np.testing.assert_array_equal(getattr(parts, name), arr, err_msg=name)
    a, b = whole.t[0], whole.t[-1]
    assert (a, b) == fs.BSpline.uniform(cp).domain


@pytest.mark.parametrize("backend", ["rust", "numpy"])
def test_profile_memory_stays_near_the_result(monkeypatch, backend):
    import tracemalloc

    from fairspline import _backend, geometry

    if backend == "rust" and not _has_core():
        pytest.skip("the compiled core is not built")
    monkeypatch.setattr(geometry, "_PROFILE_BLOCK", 2048)
    cp = np.cumsum(np.random.default_rng(5).normal(size=(20, 2)), axis=0)
    with _backend.use(backend):
        c = fs.BSpline.uniform(cp)
        fs.profile(c, 10)  # the Taylor form and caches exist before the measurement
        tracemalloc.start()
        try:
            tracemalloc.reset_peak()
            p = fs.profile(c, 100_000)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    out = sum(a.nbytes for a in _profile_arrays(p).values())
    assert out == 100_000 * 96
    assert peak <= 1.15 * out, f"peak {peak / out:.2f} x the result"


def _has_core():
    try:
        from fairspline import _core  # noqa: F401
    except ImportError:
        return False
    return True
