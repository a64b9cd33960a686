"""fs.approximate: lower-degree B-splines with the fewest knots found within a tolerance.

Oracles: distances by dense sampling and a k-d tree both ways (``reference.polyline_distances``),
scipy's ``make_lsq_spline`` (a degree-elevated cubic; the uniform-knot least-squares fit the
knot placement must beat), closed forms (circle, helix, the corner angle).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import make_lsq_spline

import fairspline as fs
from fairspline.bspline import curve_limits
from fairspline.errors import ConvergenceError, InvalidInputError
from fairspline.io import read_points
from fairspline.runs import join_runs

from reference import polyline_distances

DATA = __import__("pathlib").Path(fs.__file__).resolve().parent / "data"


def dense_deviation(c1: fs.BSpline, c2: fs.BSpline, n: int = 40001) -> float:
    """Two-sided distance: every dense sample of each curve to the other's dense polyline."""
    p1 = c1(np.linspace(*c1.domain, n))
    p2 = c2(np.linspace(*c2.domain, n))
    return float(max(polyline_distances(p1, p2).max(), polyline_distances(p2, p1).max()))


def interior_knots(c: fs.BSpline) -> np.ndarray:
    a, b = c.domain
    return c.knots[(c.knots > a) & (c.knots < b)]


@pytest.fixture(scope="module")
def airfoil() -> fs.BSpline:
    return fs.interpolate(read_points(DATA / "e387.dat").points, parametrization="chord").curve


@pytest.fixture(scope="module")
def circle() -> fs.BSpline:
    th = np.linspace(0, 2 * np.pi, 13)[:-1]
    return fs.interpolate(np.c_[np.cos(th), np.sin(th)], closed=True).curve


def test_facade_is_the_function_even_after_importing_the_module():
    import fairspline.approximation as mod

    assert fs.approximate is mod.approximate and callable(fs.approximate)
    assert "approximate" in fs.__all__


def test_a_degree_elevated_cubic_comes_back_exactly_with_its_own_knots():
    # a clamped cubic with 4 interior knots, written exactly as a quintic (interior multiplicity
    # 3 keeps it C2) by scipy's least squares on the quintic knot vector
    rng = np.random.default_rng(3)
    inner = np.array([0.7, 1.5, 2.0, 3.1])
    k3 = np.r_[[0.0] * 4, inner, [4.0] * 4]
    cubic = fs.BSpline(k3, np.cumsum(rng.normal(size=(8, 2)), axis=0), 3)
    k5 = np.r_[[0.0] * 6, np.repeat(inner, 3), [4.0] * 6]
    x = np.linspace(0, 4, 400)
    quintic = fs.BSpline.from_scipy(make_lsq_spline(x, cubic(x), k5, k=5))
    assert np.abs(quintic(x) - cubic(x)).max() < 1e-12 * cubic.size()
    got = fs.approximate(quintic, 3, tolerance=1e-9 * cubic.size())
    np.testing.assert_allclose(interior_knots(got), inner, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.control_points, cubic.control_points, rtol=0, atol=1e-9 * cubic.size())


@pytest.mark.parametrize("rel", [1e-3, 1e-4])
def test_circle_and_airfoil_within_tolerance_by_dense_sampling(circle, airfoil, rel):
    for c in (circle, airfoil):
        tol = rel * c.size()
        got = fs.approximate(c, tolerance=tol)
        assert got.degree == 3
        assert dense_deviation(c, got) <= tol
        # ends interpolated exactly (the airfoil is open and clamped)
        np.testing.assert_allclose(got(np.array(got.domain)), c(np.array(c.domain)), rtol=0, atol=1e-12 * c.size())


def test_circle_is_close_to_the_unit_circle(circle):
    got = fs.approximate(circle, tolerance=1e-4)
    r = np.linalg.norm(got(np.linspace(*got.domain, 5001)), axis=1)
    dense = np.linalg.norm(circle(np.linspace(*circle.domain, 5001)), axis=1)
    assert np.abs(r - 1).max() <= np.abs(dense - 1).max() + 1e-4


def test_knot_count_does_not_grow_as_the_tolerance_grows(airfoil):
    counts = [fs.approximate(airfoil, tolerance=r * airfoil.size()).n_control_points for r in (1e-5, 3e-5, 1e-4, 3e-4,
                                                                                              1e-3, 3e-3)]
    assert counts == sorted(counts, reverse=True), counts
    assert counts[0] > counts[-1]


def test_fewer_knots_than_a_uniform_least_squares_fit(airfoil):
    tol = 1e-4 * airfoil.size()
    got = fs.approximate(airfoil, tolerance=tol)
    spans = got.n_segments
    a, b = airfoil.domain
    x = np.linspace(a, b, 20001)
    y = airfoil(x)

    def uniform(n):
        k = np.r_[[a] * 4, np.linspace(a, b, n + 1)[1:-1], [b] * 4]
        return fs.BSpline.from_scipy(make_lsq_spline(x, y, k, k=3))

    # the uniform fit with as many spans misses the tolerance, and needs clearly more to meet it
    assert dense_deviation(airfoil, uniform(spans)) > tol
    assert dense_deviation(airfoil, uniform(int(1.3 * spans))) > tol


def test_closed_curve_gives_a_periodic_result_c2_at_the_seam(circle):
    got = fs.approximate(circle, tolerance=1e-5)
    a, b = got.domain
    d = got.derivatives(np.array([a, b]), 3)
    for j in range(3):  # positions, first and second derivatives equal at the seam
        np.testing.assert_allclose(d[j][0], d[j][1], rtol=0, atol=1e-9 * max(1.0, np.abs(d[j]).max()))
    assert not np.allclose(d[3][0], d[3][1], atol=1e-6)  # a cubic: C2, not more (its jerk jumps)
    np.testing.assert_allclose(got(a), circle(a), rtol=0, atol=1e-12)  # through the seam point
    assert dense_deviation(circle, got) <= 1e-5


def _turn(c: fs.BSpline, t: float) -> float:
    """Angle (degrees) between the one-sided tangents at t: exact sub-curves on both sides."""
    from fairspline.runs import sub_curve

    a, b = c.domain
    left, right = sub_curve(c, a, t), sub_curve(c, t, b)
    u = left.evaluate(t, 1)
    v = right.evaluate(t, 1)
    return math.degrees(math.acos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))


def test_corners_stay_corners():
    th = np.linspace(0, np.pi / 2, 7)
    arc1 = fs.interpolate(np.c_[np.cos(th), np.sin(th)]).curve  # (1, 0) to (0, 1), tangent (-1, 0) at the end
    arc2 = fs.interpolate(np.c_[np.zeros(6), 1 + np.linspace(0, 2, 6) ** 1.5]).curve  # straight up from (0, 1)
    c = join_runs([arc1, arc2])
    corner = arc1.domain[1]
    turn = _turn(c, corner)
    assert 80.0 < turn < 100.0  # a corner of about 90 degrees (natural ends bend the arc's end a little)
    got = fs.approximate(c, tolerance=1e-5)
    assert np.count_nonzero(got.knots == corner) == 3  # a knot of full multiplicity
    np.testing.assert_allclose(got(corner), c(corner), rtol=0, atol=1e-12)
    assert _turn(got, corner) == pytest.approx(turn, abs=0.1)
    assert dense_deviation(c, got) <= 1e-5


def test_space_curve_within_tolerance():
    th = np.linspace(0, 4 * np.pi, 25)
    helix = fs.interpolate(np.c_[np.cos(th), np.sin(th), 0.3 * th], parametrization="chord").curve
    tol = 1e-4 * helix.size()
    got = fs.approximate(helix, tolerance=tol)
    assert got.dimension == 3 and got.degree == 3
    assert dense_deviation(helix, got) <= tol


def test_lower_degrees(airfoil):
    tol = 1e-3 * airfoil.size()
    counts = {}
    for p in (1, 2, 4):
        got = fs.approximate(airfoil, p, tolerance=tol)
        assert got.degree == p and dense_deviation(airfoil, got) <= tol
        counts[p] = got.n_control_points
    tight = 1e-4 * airfoil.size()
    assert fs.approximate(airfoil, 1, tolerance=tight).n_control_points > fs.approximate(airfoil, 3, tolerance=tight).n_control_points


@pytest.mark.parametrize("degree", [0, 5, 6, 2.5, "3", True])
def test_degree_must_be_below_the_curves(circle, degree):
    with pytest.raises(InvalidInputError, match="degree must"):
        fs.approximate(circle, degree, tolerance=1e-3)


@pytest.mark.parametrize("tol", [None, 0.0, -1e-3, float("nan"), float("inf"), "x"])
def test_tolerance_must_be_positive(circle, tol):
    with pytest.raises(InvalidInputError, match="tolerance must"):
        fs.approximate(circle, tolerance=tol)


def test_curve_must_be_a_bspline():
    with pytest.raises(InvalidInputError, match="curve must"):
        fs.approximate(np.zeros((4, 2)), tolerance=1.0)


def test_unreachable_tolerance_says_the_best_deviation(airfoil, monkeypatch):
    monkeypatch.setattr(curve_limits, "max_control_points", 30)
    with pytest.raises(ConvergenceError, match=r"best deviation of [0-9.e-]+ \(at \d+ control points\)"):
        fs.approximate(airfoil, tolerance=1e-6 * airfoil.size())
