"""The one inflection rule (fairspline.analysis.INFLECTION_MIN_TURN): lobes of one sign of kappa
that turn by less than the threshold are absorbed, an inflection is a sign change between two
significant lobes.  The oracles are independent of fairspline's root finding: kappa sampled
densely through scipy (``BSpline.to_scipy``), turning angles integrated from those samples, and a
polynomial curve's closed-form curvature.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline.analysis import INFLECTION_MIN_TURN, INFLECTION_RTOL, inflections
from fairspline.autofair import significant_inflections


def dense_kappa(curve: fs.BSpline, n: int = 200_000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(t, s, kappa) on n parameters through scipy; s by the chord lengths of the samples."""
    sp = curve.to_scipy()
    a, b = curve.domain
    t = np.linspace(a, b, n)
    d1, d2 = sp(t, 1), sp(t, 2)
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(d1[:, 0], d1[:, 1]) ** 3
    s = np.r_[0.0, np.cumsum(np.hypot(*np.diff(sp(t), axis=0).T))]
    return t, s, kappa


def dense_changes(curve: fs.BSpline, n: int = 200_000, *, closed: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s of each sign change of kappa, s, kappa) from dense samples; |kappa| <= RTOL / size has no sign."""
    _, s, kappa = dense_kappa(curve, n)
    sg = np.where(np.abs(kappa) <= INFLECTION_RTOL / curve.size(), 0.0, np.sign(kappa))
    nz = np.flatnonzero(sg)
    seq = sg[nz]
    if closed:
        seq = np.r_[seq, seq[:1]]
    flips = np.flatnonzero(seq[:-1] != seq[1:])
    return s[nz[flips]], s, kappa


def lobe_turns(s: np.ndarray, kappa: np.ndarray, changes: np.ndarray) -> np.ndarray:
    """|∫ kappa ds| between consecutive sign changes (trapezoid on the dense samples)."""
    cum = np.r_[0.0, np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * np.diff(s))]
    at = np.interp(changes, s, cum)
    return np.abs(np.diff(at))


# --- (1) a straight stretch made to wobble through kappa = 0 ---------------------------------


def spine_curve(delta: float) -> fs.BSpline:
    """A glyph-like S: two unit-radius bowls joined by an 8-long spine whose kappa crosses zero
    slowly (y = k (x³ - 48 x), k = -1e-5), knots refined around the crossing and one control point
    there lifted by ``delta``: a wobble of the spine around kappa = 0."""
    h, k = 0.25, -1e-5
    a1 = np.linspace(np.pi / 2, 3 * np.pi / 2, 14)
    xs = np.arange(-4 + h, 4 - h / 2, h)
    a2 = np.linspace(np.pi / 2, -np.pi / 2, 14)
    pts = np.r_[np.c_[-4 + np.cos(a1), 1 + np.sin(a1) + 128 * k], np.c_[xs, k * (xs**3 - 48 * xs)],
                np.c_[4 + np.cos(a2), -1 + np.sin(a2) - 128 * k]]  # fmt: skip
    curve = fs.BSpline.uniform(pts)
    mid = curve.n_segments / 2
    for x in np.arange(mid - 0.45, mid + 0.46, 0.075):
        curve = curve.insert_knot(float(x))
    cp = curve.control_points.copy()
    j = int(np.argmin(np.abs(cp[:, 0]) + np.abs(cp[:, 1])))
    cp[j, 1] += delta
    return curve.with_control_points(cp)


def test_a_wobble_of_a_straight_stretch_is_one_inflection_not_three():
    curve = spine_curve(3e-7)
    changes, s, kappa = dense_changes(curve)
    L = s[-1]
    # the independent sampling: three sign changes, all within 0.4 % of the arc length, where
    # |kappa| stays near 1e-3 of its largest
    assert changes.size == 3
    assert (changes[-1] - changes[0]) / L < 0.0045
    window = (s > changes[0] - 0.01 * L) & (s < changes[-1] + 0.01 * L)
    assert 5e-4 < np.abs(kappa[window]).max() / np.abs(kappa).max() < 3e-3
    turns = lobe_turns(s, kappa, changes)  # the two wobble lobes
    assert turns.max() < 0.05 * INFLECTION_MIN_TURN
    a = fs.analyze(curve)
    assert a.n_kappa_sign_changes == 3  # the raw count (the rule before: three inflections)
    np.testing.assert_allclose(a.kappa_sign_changes_s, changes, atol=L / 2e5 * 2)
    assert a.n_inflections == 1 == significant_inflections(curve)
    # located at one of the wobble's sign changes: the first, where the tangent turns back
    assert changes[0] - L / 1e5 <= a.inflections_s[0] <= changes[-1] + L / 1e5
    np.testing.assert_allclose(inflections(curve), a.inflections_s)
    assert a.to_dict()["n_kappa_sign_changes"] == 3 and a.to_dict()["n_inflections"] == 1


def test_beziers_put_one_node_at_the_wobbling_inflection():
    """to_beziers' inflection node is analyze's (the one rule): one node, at the sign change
    where the tangent turns back, not at the middle one of the three."""
    from fairspline.geometry import ArcLength

    curve = spine_curve(3e-7)
    path = fs.to_beziers(curve, tolerance=3e-2 * curve.size())
    at = path.parameters[[i for i, k in enumerate(path.kinds) if k == "inflection"]]
    a = fs.analyze(curve)
    assert at.size == 1
    assert ArcLength(curve)._s(at)[0] == pytest.approx(a.inflections_s[0], abs=1e-9 * a.perimeter)
    assert abs(a.inflections_s[0] - a.kappa_sign_changes_s[1]) > 1e-3 * a.perimeter


# --- (2) a real inflection with a closed-form curvature --------------------------------------


def test_a_real_inflection_is_counted_and_located_to_rounding():
    """x = t, y = t³ - 0.3 t² on [-1, 1.2]: a quintic reproduces it exactly; y'' = 6 t - 0.6
    vanishes at t = 0.1, the one inflection, at s = ∫_{-1}^{0.1} |R'| dt."""
    t = np.linspace(-1.0, 1.2, 12)
    sp = make_interp_spline(t, np.c_[t, t**3 - 0.3 * t**2], k=5)
    curve = fs.BSpline.from_scipy(sp)
    s_true = quad(lambda u: math.hypot(1.0, 3 * u * u - 0.6 * u), -1.0, 0.1, epsabs=0.0, epsrel=1e-12)[0]
    a = fs.analyze(curve)
    assert a.n_inflections == 1 == a.n_kappa_sign_changes
    assert a.inflections_s[0] == pytest.approx(s_true, rel=1e-9)
    changes, s, kappa = dense_changes(curve)
    assert changes.size == 1 and lobe_turns(s, kappa, np.r_[0.0, changes, s[-1]]).min() > 100 * INFLECTION_MIN_TURN


# --- (3) closed curves: lobes wrap around the seam -------------------------------------------


def stadium(delta: float, shift: int = 0) -> fs.BSpline:
    """A periodic quintic around a stadium (two unit half-circles joined by 6-long sides), the
    seam in the middle of the lower side, whose middle control point is moved in by ``delta``
    (a dent of the side, straddling the seam; ``shift`` rotates the control points, so the seam
    moves but not the curve)."""
    h = 0.5
    side = np.arange(-3.0, 3.0 - h / 2, h)
    arc = np.linspace(-np.pi / 2, np.pi / 2, 7)[:-1]
    ring = np.r_[np.c_[side, -np.ones_like(side)], np.c_[3 + np.cos(arc), np.sin(arc)],
                 np.c_[-side, np.ones_like(side)], np.c_[-3 - np.cos(arc), -np.sin(arc)]]  # fmt: skip
    ring = np.roll(ring, -6, axis=0)  # ring[0] at x = 0 on the lower side
    ring[2, 1] += delta  # inward; its basis function's support [-3, 3] is centred on the seam t = 0
    ring = np.roll(ring, shift, axis=0)
    return fs.BSpline.uniform(np.r_[ring, ring[:5]])


@pytest.mark.parametrize("shift", [0, 7])
def test_a_closed_curve_wobble_across_the_seam(shift):
    curve = stadium(1e-4, shift)
    a = fs.analyze(curve)
    changes, s, kappa = dense_changes(curve, closed=True)
    L = s[-1]
    assert changes.size == 2 == a.n_kappa_sign_changes
    if shift == 0:  # the dent's sign changes on both sides of the seam
        assert changes[0] < 0.05 * L and changes[1] > 0.95 * L
        turn = abs(np.trapezoid(kappa[(s < changes[0]) | (s > changes[1])], s[(s < changes[0]) | (s > changes[1])]))
    else:
        turn = lobe_turns(s, kappa, changes)[0]
    assert turn < 0.1 * INFLECTION_MIN_TURN  # the dent turns by far less: absorbed
    assert a.n_inflections == 0
    big = stadium(3e-2, shift)  # a real dent: two inflections, seam or not
    b = fs.analyze(big)
    ch = dense_changes(big, closed=True)[0]
    assert b.n_inflections == 2 == ch.size
    np.testing.assert_allclose(np.sort(b.inflections_s), ch, atol=1e-4 * L)


# --- (4) right at the threshold --------------------------------------------------------------


def test_a_lobe_just_above_or_below_the_threshold():
    """The stadium's dent, scaled so its lobe turns 1 % above or below INFLECTION_MIN_TURN (by
    the dense integration): two inflections or none."""
    def dent_turn(delta: float) -> float:
        ch, s, kappa = dense_changes(stadium(delta, 7), closed=True)
        return float(lobe_turns(s, kappa, ch)[0])

    d0 = 1e-3
    base = d0 * INFLECTION_MIN_TURN / dent_turn(d0)
    for factor, expected in ((1.01, 2), (0.99, 0)):
        delta = base * factor
        turn = dent_turn(delta)
        assert (turn > INFLECTION_MIN_TURN) == (expected == 2)
        assert abs(turn / INFLECTION_MIN_TURN - 1.0) < 0.02
        assert fs.analyze(stadium(delta, 7)).n_inflections == expected


def test_the_radius_space_refusal_follows_the_rule():
    """targets refuse a radius-space fit across an inflection by the same rule: the stadium's
    absorbed dent (two sign changes of kappa) is fit in radius space, a real dent is refused."""
    from fairspline import targets
    from fairspline.errors import InvalidInputError

    small = stadium(1e-4, 7)
    assert fs.analyze(small).n_kappa_sign_changes == 2
    assert targets.polynomial_fit(small, 1).space == "radius"
    assert targets.polynomial_fit(small, 1, space="radius").space == "radius"
    big = stadium(3e-2, 7)
    a = fs.analyze(big)
    assert targets.polynomial_fit(big, 1).space == "curvature"
    with pytest.raises(InvalidInputError, match=f"near s_bar = {a.inflections_s[0] / a.perimeter:.3g}"):
        targets.polynomial_fit(big, 1, space="radius")
