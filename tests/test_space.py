"""Space curves: torsion, frames and the space profile against closed forms (SPEC §3)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.interpolate

import fairspline as fs
from fairspline import _backend, space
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
    c = fs.interpolate(np.c_[x, x**3, 1e-3 * x**2]).curve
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
    c = fs.interpolate(planar @ rot.T).curve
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
