"""fair on space curves: curvature and torsion targets, the end conditions, automatic fairing (SPEC §6)."""

from __future__ import annotations

import numpy as np
import pytest

import fairspline as fs
from fairspline import space, targets
from fairspline._fair_space import SpaceProblem
from fairspline.errors import InvalidInputError

R, C = 2.0, 0.5
KAPPA, TAU = R / (R * R + C * C), C / (R * R + C * C)


def noisy_helix(m: int = 60, noise: float = 0.01, seed: int = 0) -> tuple[fs.BSpline, np.ndarray]:
    u = np.linspace(0.0, 4 * np.pi, m)
    pts = np.c_[R * np.cos(u), R * np.sin(u), C * u] + np.random.default_rng(seed).normal(scale=noise, size=(m, 3))
    return fs.interpolate(pts, parametrization="chord").curve, pts


def interior_errors(curve: fs.BSpline) -> tuple[float, float]:
    prof = fs.space_profile(curve, 401)
    keep = (prof.s_bar >= 0.05) & (prof.s_bar <= 0.95)
    return (float(np.sqrt(np.mean((prof.kappa[keep] - KAPPA) ** 2))) / KAPPA,
            float(np.sqrt(np.mean((prof.tau[keep] - TAU) ** 2))) / TAU)


def test_a_perturbed_helix_is_faired_to_constant_curvature_and_torsion() -> None:
    curve, _ = noisy_helix()
    before = interior_errors(curve)
    res = fs.fair(curve, targets.helix(R, 2 * np.pi * C))
    after = interior_errors(res.curve)
    assert res.status == "converged" and res.rms_relative_error < 1e-4
    assert before[0] > 1e-2 and before[1] > 1e-2
    assert after[0] < 1e-5 and after[1] < 1e-5
    np.testing.assert_allclose(res.curve.evaluate(list(curve.domain)), curve.evaluate(list(curve.domain)), atol=1e-12)
    assert [h.cost for h in res.history] == sorted((h.cost for h in res.history), reverse=True)


@pytest.mark.parametrize("ends", ["G1", "G2", "G3"])
def test_end_conditions_hold_to_rounding(ends: str) -> None:
    curve, _ = noisy_helix(40, 0.02, seed=3)
    res = fs.fair(curve, targets.space(torsion=targets.polynomial([TAU], quantity="torsion")), ends=ends, max_iterations=15)
    for t in curve.domain:
        d0 = curve.derivatives(t, 3)
        d1 = res.curve.derivatives(t, 3)
        np.testing.assert_allclose(d1[0], d0[0], atol=1e-12)
        cos = d1[1] @ d0[1] / np.linalg.norm(d1[1]) / np.linalg.norm(d0[1])
        assert cos == pytest.approx(1.0, abs=1e-13)
        if ends in ("G2", "G3"):
            np.testing.assert_allclose(fs.curvature_vector(res.curve, t), fs.curvature_vector(curve, t), atol=1e-11)
        if ends == "G3":
            assert space.kappa_squared_torsion(res.curve, t) == pytest.approx(space.kappa_squared_torsion(curve, t), rel=1e-9)
    assert res.cost < res.initial.cost


def test_a_tilted_planar_curve_stays_in_its_plane() -> None:
    # a noisy logarithmic spiral (no inflection: the unsigned curvature can be followed in the plane)
    a = np.linspace(0.0, 3.0, 25)
    r = np.exp(0.3 * a) * (1 + 0.01 * np.sin(6 * a))
    flat = np.c_[r * np.cos(a), r * np.sin(a), np.zeros_like(a)]
    rot = np.linalg.qr(np.array([[1.0, 2.0, 0.5], [0.3, -1.0, 2.0], [1.0, 0.1, -0.7]]))[0]
    curve = fs.interpolate(flat @ rot.T).curve
    assert fs.analyze(curve).n_inflections == 0
    target = targets.space(targets.smoothed(curve, 9, 20, space="curvature"), targets.planar().torsion_target)
    res = fs.fair(curve, target, max_iterations=20)
    normal = rot[:, 2]
    t = np.linspace(*curve.domain, 2001)
    assert res.cost < 0.1 * res.initial.cost and res.max_deviation > 1e-3
    off = np.max(np.abs((res.curve.evaluate(t) - res.curve.evaluate(0.0)) @ normal))
    assert off < 1e-13 * curve.size()
    assert fs.analyze(res.curve).planarity < 1e-13 * curve.size()
    tau = fs.torsion(res.curve, t)
    assert np.nanmax(np.abs(tau)) < 1e-9 * np.max(fs.curvature(res.curve, t))


def test_the_jacobian_is_the_derivative_of_the_residuals_at_fixed_stations() -> None:
    curve, _ = noisy_helix(12, 0.05, seed=5)
    target = targets.space(targets.arc(1 / KAPPA), targets.polynomial([TAU, 0.1], quantity="torsion"), torsion_weight=2.0)
    prob = SpaceProblem(curve, target, 41, 100.0, "G0", resample=False)
    s = prob.evaluate(curve.control_points)
    jl = prob.local_jacobian(s)
    rng = np.random.default_rng(2)
    dq = rng.normal(size=curve.control_points.shape)
    h = 1e-6
    fd = (prob.evaluate(curve.control_points + h * dq).r - prob.evaluate(curve.control_points - h * dq).r) / (2 * h)
    first = np.tile(s.span - curve.degree, 2)[:, None] + np.arange(curve.degree + 1)
    lin = np.einsum("ijd,ijd->i", jl, dq[first])
    # |R' x R''| has a kink where it is zero: the natural ends (R'' = 0) have no derivative there
    smooth = np.tile(s.kappa > 1e-3, 2)
    assert smooth.sum() == 2 * 41 - 4
    np.testing.assert_allclose(lin[smooth], fd[smooth], rtol=1e-6, atol=1e-8 * np.max(np.abs(fd)))


def test_automatic_fairing_of_a_noisy_helix_stays_within_the_tolerance() -> None:
    curve, pts = noisy_helix(60, 0.02, seed=7)
    size = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0)))
    tol = 0.005 * size
    res = fs.fair(curve, tolerance=tol, points=pts)
    before, after = fs.analyze(curve), fs.analyze(res.curve)
    assert res.status == "converged" and res.automatic
    assert res.max_deviation <= tol
    assert fs.analysis.deviation(res.curve, curve, samples=64, points=pts) <= tol * (1 + 1e-6)
    assert after.n_curvature_extrema < before.n_curvature_extrema
    assert after.n_torsion_sign_changes <= before.n_torsion_sign_changes
    assert after.n_inflections <= before.n_inflections
    e0, e1 = interior_errors(curve), interior_errors(res.curve)
    assert e1[0] < 0.5 * e0[0] and e1[1] < 0.5 * e0[1]


def test_space_targets_are_refused_where_they_do_not_apply() -> None:
    curve, _ = noisy_helix(20)
    with pytest.raises(InvalidInputError, match="curvature >= 0 on a space curve"):
        fs.fair(curve, targets.polynomial([-1.0], space="curvature"))
    with pytest.raises(InvalidInputError, match="torsion must be a torsion Target"):
        targets.space(targets.arc(1.0), targets.arc(2.0))


def test_a_planar_target_makes_a_helix_planar_through_its_end_points() -> None:
    # tau = 0 wherever defined is not enough (planar pieces could meet at zeros of kappa in
    # different planes): the planar target also draws the curve to the plane through its ends
    curve, _ = noisy_helix(25, 0.01, seed=7)
    res = fs.fair(curve, targets.planar())
    assert res.status == "converged"
    assert fs.analyze(curve).planarity > 1.0
    t = np.linspace(*curve.domain, 2001)
    pts = res.curve.evaluate(t)
    ends = res.curve.evaluate(list(curve.domain))
    np.testing.assert_allclose(ends, curve.evaluate(list(curve.domain)), atol=1e-12)
    centred = pts - pts.mean(axis=0)
    assert np.linalg.svd(centred, compute_uv=False)[-1] / np.sqrt(len(t)) < 1e-6 * curve.size()


def test_space_target_errors_are_the_figures_fair_reports() -> None:
    curve, _ = noisy_helix(30, 0.02, seed=9)
    target = targets.space(targets.arc(1 / KAPPA), targets.polynomial([TAU], quantity="torsion"))
    res = fs.fair(curve, target, max_iterations=5)
    m = res.s_bar.size
    found = fs.fairing.space_target_errors(res.curve, target, samples=m, reference=curve)
    np.testing.assert_allclose(found["relative"], res.relative_errors, rtol=1e-9, atol=1e-15)
    assert found["rms"] == pytest.approx(res.rms_relative_error, rel=1e-9)
    assert found["plane"] is None and np.all(found["relative"] >= np.maximum(found["radius"], found["torsion"]) - 1e-15)
    with pytest.raises(InvalidInputError, match="curve must be a space curve"):
        fs.fairing.space_target_errors(fs.interpolate(np.c_[np.arange(6.0), np.arange(6.0) ** 2], parametrization="chord").curve,
                                       targets.arc(2.0))


def test_a_closed_space_curve_stays_closed() -> None:
    u = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
    pts = np.c_[3 * np.cos(u), 2 * np.sin(u), 0.8 * np.sin(2 * u)] + np.random.default_rng(2).normal(scale=0.03, size=(24, 3))
    curve = fs.interpolate(pts, closed=True).curve
    assert fs.analysis.is_closed(curve)
    target = targets.space(targets.smoothed(curve, 9, 10), targets.smoothed(curve, 9, 10, quantity="torsion"))
    res = fs.fair(curve, target, max_iterations=10)
    q, p = res.curve.control_points, curve.degree
    assert res.cost < 0.1 * res.initial.cost
    assert np.max(np.abs(q[-p:] - q[:p])) < 1e-13 * curve.size() and fs.analysis.is_closed(res.curve)
