"""Space curves: torsion, frames and the space profile against closed forms (SPEC §3)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.interpolate

import fairspline as fs
from fairspline import _backend, analysis, space
from fairspline.errors import InvalidInputError


def twisted_cubic() -> fs.BSpline:
    """R(t) = (t, t^2, t^3) on [-1, 1] as a quintic B-spline (scipy's interpolant reproduces cubics)."""
    t = np.linspace(-1.0, 1.0, 12)
    sp = scipy.interpolate.make_interp_spline(t, np.c_[t, t**2, t**3], k=5)
    return fs.BSpline(sp.t, sp.c, 5)


@pytest.mark.parametrize("name", ["numpy", "rust"] if _backend.core is not None else ["numpy"])
def test_twisted_cubic_curvature_and_torsion_are_exact(name: str) -> None:
    with _backend.use(name):
        c = twisted_cubic()
        u = np.linspace(-0.99, 0.99, 201)
        q = 1 + 9 * u**2 + 9 * u**4
        kappa = 2 * np.sqrt(q) / (1 + 4 * u**2 + 9 * u**4) ** 1.5
        tau = 3 / q
        np.testing.assert_allclose(fs.curvature(c, u), kappa, rtol=1e-12)
        np.testing.assert_allclose(fs.torsion(c, u), tau, rtol=1e-12)
        np.testing.assert_allclose(space.kappa_squared_torsion(c, u), kappa**2 * tau, rtol=1e-12)


def test_rates_match_finite_differences_along_the_arc() -> None:
    c = twisted_cubic()
    prof = fs.space_profile(c, 41)
    arc = fs.ArcLength(c)
    h = 1e-5
    for i in (5, 20, 33):
        t0 = prof.t[i]
        ds = arc.s(t0 + h) - arc.s(t0 - h)
        assert (fs.torsion(c, t0 + h) - fs.torsion(c, t0 - h)) / ds == pytest.approx(prof.dtau_ds[i], rel=1e-6)
        assert (fs.curvature(c, t0 + h) - fs.curvature(c, t0 - h)) / ds == pytest.approx(prof.dkappa_ds[i], rel=1e-6)


def helix(r: float, c: float, m: int, turns: float = 2.0) -> fs.BSpline:
    u = np.linspace(0.0, 2 * np.pi * turns, m)
    return fs.interpolate(np.c_[r * np.cos(u), r * np.sin(u), c * u], parametrization="chord").curve


def test_helix_frames_rotation_minimizing_turns_against_frenet_by_the_torsion() -> None:
    r, c = 2.0, 0.5
    tau = c / (r * r + c * c)
    h = helix(r, c, 200)
    a, b = h.domain
    t = np.linspace(a + 0.1 * (b - a), b - 0.1 * (b - a), 50)
    fr = fs.frames(h, t, "frenet")
    rm = fs.frames(h, t, "rotation-minimizing")
    for f in (fr, rm):  # right-handed orthonormal
        np.testing.assert_allclose(np.einsum("ij,ij->i", f.tangent, f.normal), 0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(f.normal, axis=1), 1, atol=1e-12)
        np.testing.assert_allclose(np.cross(f.tangent, f.normal), f.binormal, atol=1e-12)
    # d(angle of the RMF normal in the Frenet (N, B) plane)/ds = -tau (a Frenet frame spins by tau)
    ang = np.unwrap(np.arctan2(np.einsum("ij,ij->i", rm.normal, fr.binormal), np.einsum("ij,ij->i", rm.normal, fr.normal)))
    s = fs.ArcLength(h).s(t)
    slope = np.polyfit(s - s[0], ang - ang[0], 1)[0]
    assert slope == pytest.approx(-tau, rel=1e-5)


def test_torsion_is_nan_where_the_curvature_vanishes_at_an_inflection() -> None:
    # a nearly planar S: z is tiny, kappa passes through zero at x = 0
    x = np.linspace(-1.0, 1.0, 41)
    c = fs.interpolate(np.c_[x, x**3, 1e-3 * x**2], parametrization="uniform").curve
    a, b = c.domain
    t = np.linspace(a, b, 4001)
    k = fs.curvature(c, t)
    tau = fs.torsion(c, t)
    k2tau = space.kappa_squared_torsion(c, t)
    assert np.all(np.isfinite(k2tau)) and np.all(np.isfinite(k))
    zero = space.kappa_zero(c)
    assert np.array_equal(np.isnan(tau), k <= zero)
    mid = t[np.argmin(k)]
    assert np.isnan(fs.torsion(c, float(mid))) or fs.curvature(c, float(mid)) > zero


def test_a_planar_curve_has_zero_torsion_in_a_tilted_plane() -> None:
    u = np.linspace(0, 3, 30)
    planar = np.c_[u, np.sin(u), np.zeros_like(u)]
    rot = np.linalg.qr(np.array([[1.0, 2.0, 0.5], [0.3, -1.0, 2.0], [1.0, 0.1, -0.7]]))[0]
    c = fs.interpolate(planar @ rot.T, parametrization="uniform").curve
    t = np.linspace(*c.domain, 300)
    k = fs.curvature(c, t)
    tau = fs.torsion(c, t)
    ok = np.isfinite(tau)
    assert np.all(np.abs(tau[ok]) * np.max(k) ** -1 < 1e-8)


def test_space_functions_refuse_planar_curves() -> None:
    c = fs.interpolate(np.c_[np.arange(6.0), np.arange(6.0) ** 2], parametrization="chord").curve
    with pytest.raises(InvalidInputError, match="curve must be a space curve"):
        fs.torsion(c, 1.0)
    with pytest.raises(InvalidInputError, match="kind must be one of"):
        fs.frames(helix(1, 1, 10), 1.0, "bishop")


def test_interpolated_helix_curvature_and_torsion_converge_at_fourth_order() -> None:
    # away from the natural ends (their boundary layer decays with the points), kappa and tau of
    # the chord-length quintic interpolant converge like h^4
    r, c = 2.0, 0.5
    kappa, tau = r / (r * r + c * c), c / (r * r + c * c)
    errors = []
    for m in (50, 100, 200):
        prof = fs.space_profile(helix(r, c, m), 1001)
        mid = (prof.s_bar >= 0.3) & (prof.s_bar <= 0.7)
        errors.append((np.max(np.abs(prof.kappa[mid] - kappa)) / kappa, np.max(np.abs(prof.tau[mid] - tau)) / tau))
    e = np.array(errors)
    order = np.log2(e[:-1] / e[1:])
    assert np.all((order > 3.7) & (order < 4.6)), order
    assert e[-1, 0] < 1e-7 and e[-1, 1] < 1e-6


def test_analyze_a_space_curve_reports_torsion_planarity_and_its_undefined_places() -> None:
    r, c = 2.0, 0.5
    h = helix(r, c, 120)
    a = fs.analyze(h)
    assert a.dimension == 3 and a.n_inflections == 0
    # natural ends: kappa = 0 there, so tau is undefined at both ends (intervals of length 0)
    np.testing.assert_allclose(a.torsion_undefined_s[[0, -1]].ravel(), [0, 0, a.perimeter, a.perimeter], atol=1e-9 * a.perimeter)
    # the only sign changes are in the natural ends' boundary layer (tau -> its own limit there)
    assert np.all(np.minimum(a.torsion_sign_changes_s, a.perimeter - a.torsion_sign_changes_s) < 1e-3 * a.perimeter)
    tau = c / (r * r + c * c)
    length = 4 * np.pi * np.hypot(r, c)
    assert a.perimeter == pytest.approx(length, rel=1e-5)  # natural ends: 2.5e-6 short
    assert a.torsion_energy == pytest.approx(tau**2 * length, rel=2e-2)  # the ends' boundary layer
    # a helix is far from planar: its best-fit plane is its axis plane, the distance about r
    assert 0.9 * r < a.planarity < 1.5 * r
    d = a.to_dict()
    assert d["dimension"] == 3 and d["max_abs_torsion"] == a.max_abs_torsion and len(d["torsion_undefined_s"]) == len(a.torsion_undefined_s)


def test_a_planar_curve_in_a_tilted_plane_analyses_as_in_the_plane() -> None:
    x = np.linspace(-1, 1, 31)
    flat = np.c_[x, np.sin(3 * x)]
    rot = np.linalg.qr(np.random.default_rng(1).normal(size=(3, 3)))[0]
    c2 = fs.interpolate(flat, parametrization="uniform").curve
    c3 = fs.interpolate(np.c_[flat, np.zeros_like(x)] @ rot.T, parametrization="uniform").curve
    a2, a3 = fs.analyze(c2), fs.analyze(c3)
    assert (a3.n_curvature_extrema, a3.n_inflections) == (a2.n_curvature_extrema, a2.n_inflections) == (2, 1)
    np.testing.assert_allclose(a3.inflections_s, a2.inflections_s, rtol=1e-9)
    assert a3.curvature_variation_energy == pytest.approx(a2.curvature_variation_energy, rel=1e-9)
    assert a3.planarity < 1e-14 * c3.size() and a3.n_torsion_sign_changes == 0
    assert a3.max_curvature == pytest.approx(max(abs(a2.min_curvature), a2.max_curvature), rel=1e-9)


def test_log_torsion_graph_of_a_log_aesthetic_space_curve_has_its_slope() -> None:
    # kappa and tau of a log-aesthetic space curve: rho^alpha and mu^beta linear in s (integrated exactly)
    from scipy.integrate import solve_ivp

    alpha, beta, length = 1.0, 2.0, 6.0
    rho = lambda s: (1.0 + 0.5 * s) ** (1 / alpha)  # noqa: E731
    mu = lambda s: (4.0 + 3.0 * s) ** (1 / beta)  # noqa: E731

    def frenet(s: float, y: np.ndarray) -> np.ndarray:
        t, n, b = y[3:6], y[6:9], y[9:12]
        k, w = 1 / rho(s), 1 / mu(s)
        return np.r_[t, k * n, -k * t + w * b, -w * n]

    s = np.linspace(0.0, length, 161)
    sol = solve_ivp(frenet, (0, length), np.r_[0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1], t_eval=s, rtol=1e-12, atol=1e-12)
    pts = sol.y[:3].T
    ends = {0: sol.y[3:6, 0] * (s[1] - s[0]), -1: sol.y[3:6, -1] * (s[1] - s[0])}
    curve = fs.interpolate(pts, gradients=ends, parametrization="uniform").curve
    log_mu, _, b, _ = analysis.log_torsion_graph(curve, samples=301)
    assert log_mu.size > 200
    assert b == pytest.approx(beta, rel=2e-3)
    assert analysis.log_curvature_graph is not None
