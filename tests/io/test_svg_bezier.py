"""Cubic Bézier approximation with a certified error, and the SVG writer built on it."""

import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial import cKDTree

from fairspline import BSpline
from fairspline.errors import InvalidInputError
from fairspline.io import DEFAULT_SVG_TOLERANCE, to_cubic_beziers, write_curve
from fairspline.io._bezier import cubic_beziers_with_bound
from fairspline.io.svg import COMB_SAMPLES

# Independent cubic evaluation in the power basis (not the module's Bernstein code).
_M = np.array([[1, 0, 0, 0], [-3, 3, 0, 0], [3, -6, 3, 0], [-1, 3, -3, 1]], dtype=float)


def _cubic(b, u, nu=0):
    """Points (nu = 0) or derivatives of cubics b (k, 4, d) at per-piece parameters u (k, m)."""
    coef = np.einsum("ij,kjd->kid", _M, b)  # power-basis coefficients a_0..a_3
    powers = np.arange(4)
    fac = np.array([[1, 1, 1, 1], [0, 1, 2, 3], [0, 0, 2, 6]], dtype=float)[nu]
    e = np.clip(powers - nu, 0, None)
    basis = fac * u[..., None] ** e
    return np.einsum("kmi,kid->kmd", basis, coef)


def _refine(f, x0, lo, hi, q, width):
    """min_x |f(x) - q| near x0 by three rounds of local grid search (window / 16 each).

    Every value returned is an actual distance to a point of the path, so the result is an
    upper bound of the true distance: asserting it <= tol proves the true distance is.
    """
    x = x0
    grid = np.linspace(-1.0, 1.0, 33)
    for _ in range(3):
        cand = np.clip(x[:, None] + width * grid[None, :], lo[:, None], hi[:, None])
        d = np.linalg.norm(f(cand) - q[:, None, :], axis=2)
        x = cand[np.arange(len(x)), np.argmin(d, axis=1)]
        width = width / 16
    return np.linalg.norm(f(x[:, None])[:, 0] - q, axis=1)


def distance_curve_to_path(curve, beziers, m=20000):
    """max over dense curve samples (scipy's evaluator) of the distance to the Bézier path."""
    q = curve.to_scipy()(np.linspace(*curve.domain, m))
    us = np.linspace(0, 1, 65)
    dense = _cubic(beziers, np.tile(us, (len(beziers), 1))).reshape(-1, curve.dimension)
    _, idx = cKDTree(dense).query(q)
    piece, u = idx // len(us), us[idx % len(us)]
    zeros, ones = np.zeros(len(u)), np.ones(len(u))
    best = np.full(len(q), np.inf)
    # the nearest point may lie on a neighbouring piece when the sample is a junction
    for shift, start in ((0, u), (-1, ones), (1, zeros)):
        pc = np.clip(piece + shift, 0, len(beziers) - 1)
        f = lambda uu, pc=pc: _cubic(beziers[pc], uu)  # noqa: E731
        best = np.minimum(best, _refine(f, start, zeros, ones, q, 1 / 64))
    return float(best.max())


def distance_path_to_curve(curve, beziers, m=60):
    """max over dense path samples of the distance to the curve (scipy's evaluator)."""
    sp = curve.to_scipy()
    q = _cubic(beziers, np.tile(np.linspace(0, 1, m), (len(beziers), 1))).reshape(-1, curve.dimension)
    a, b = curve.domain
    ts = np.linspace(a, b, 40001)
    _, idx = cKDTree(sp(ts)).query(q)
    f = lambda tt: sp(tt.ravel()).reshape(tt.shape + (curve.dimension,))  # noqa: E731
    lo, hi = np.full(len(q), a), np.full(len(q), b)
    return float(_refine(f, ts[idx], lo, hi, q, (b - a) / 40000).max())


@pytest.mark.parametrize("rel_tol", [1e-2, 1e-4, 1e-6])
def test_certified_bound_holds_on_a_wiggly_curve(wiggly_curve, rel_tol):
    curve = wiggly_curve
    tol = rel_tol * curve.size()
    beziers, bound = cubic_beziers_with_bound(curve, tol)
    assert bound.max() <= tol
    measured = max(distance_curve_to_path(curve, beziers), distance_path_to_curve(curve, beziers))
    assert measured <= bound.max() <= tol
    # the certificate is not vacuous: the measured error is within a small factor of it
    assert measured >= 0.05 * bound.max()


def test_pieces_are_continuous_and_span_the_curve(wiggly_curve):
    b = to_cubic_beziers(wiggly_curve, 1e-4 * wiggly_curve.size())
    assert b.shape[1:] == (4, 2)
    np.testing.assert_array_equal(b[1:, 0], b[:-1, 3])
    a, e = wiggly_curve.domain
    np.testing.assert_allclose(b[0, 0], wiggly_curve.evaluate(a), atol=1e-12)
    np.testing.assert_allclose(b[-1, 3], wiggly_curve.evaluate(e), atol=1e-12)


def test_cubic_and_lower_degree_curves_are_reproduced_exactly():
    rng = np.random.default_rng(5)
    for degree in (1, 2, 3):
        knots = np.r_[np.zeros(degree + 1), np.sort(rng.uniform(0, 1, 5)), np.ones(degree + 1)]
        curve = BSpline(knots, rng.normal(size=(len(knots) - degree - 1, 3)), degree)
        b, bound = cubic_beziers_with_bound(curve, 1e-9 * curve.size())
        assert len(b) == curve.n_segments and bound.max() <= 1e-12 * curve.size()
        # one cubic per knot span, equal to the span's polynomial at the same parameter
        bp = curve.breakpoints
        u = np.linspace(0, 1, 50)
        t = bp[:-1, None] + np.diff(bp)[:, None] * u
        ref = curve.to_scipy()(t.ravel()).reshape(len(b), len(u), 3)
        assert np.abs(_cubic(b, np.tile(u, (len(b), 1))) - ref).max() <= 1e-12 * curve.size()


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, "x", 1e-20])
def test_bad_tolerances_are_refused(paper_curve, bad):
    with pytest.raises(InvalidInputError, match="tolerance must"):
        to_cubic_beziers(paper_curve, bad)


def _svg_path(svg_text, cls):
    root = ET.fromstring(svg_text)
    ns = {"s": "http://www.w3.org/2000/svg"}
    return root, root.find(f"s:path[@class='{cls}']", ns)


def test_svg_file_path_holds_the_default_bound(wiggly_curve, tmp_path):
    curve = wiggly_curve
    path = write_curve(curve, tmp_path / "c.svg")
    root, el = _svg_path(path.read_text(), "curve")
    tol = float(el.get("data-tolerance"))
    assert tol == pytest.approx(DEFAULT_SVG_TOLERANCE * curve.size(), rel=1e-5)
    assert float(el.get("data-error-bound")) <= tol
    d = el.get("d")
    assert d.startswith("M ") and set(re.findall(r"[A-Za-z]", d)) == {"M", "C"}  # open: no Z
    nums = np.array(re.findall(r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?", d), dtype=float)
    start, rest = nums[:2], nums[2:].reshape(-1, 3, 2)
    ends = np.vstack([start, rest[:-1, 2]])
    beziers = np.concatenate([ends[:, None], rest], axis=1) * [1.0, -1.0]  # undo the y flip
    assert distance_curve_to_path(curve, beziers) <= tol
    vx, vy, vw, vh = map(float, root.get("viewBox").split())
    pts = beziers.reshape(-1, 2) * [1.0, -1.0]
    assert np.all(pts[:, 0] >= vx) and np.all(pts[:, 0] <= vx + vw)
    assert np.all(pts[:, 1] >= vy) and np.all(pts[:, 1] <= vy + vh)


def test_svg_comb_teeth_point_away_from_the_centre(tmp_path):
    # control points on a circle, counter-clockwise: a convex curve turning left (kappa > 0)
    a = np.linspace(0, 1.5 * np.pi, 12)
    curve = BSpline.uniform(5 * np.c_[np.cos(a), np.sin(a)])
    path = write_curve(curve, tmp_path / "comb.svg", comb=True, tolerance=1e-3)
    _, el = _svg_path(path.read_text(), "comb")
    segs = np.array(re.findall(r"M (\S+) (\S+) L (\S+) (\S+)", el.get("d")), dtype=float)
    assert len(segs) == COMB_SAMPLES
    base, tip = segs[:, :2] * [1, -1], segs[:, 2:] * [1, -1]
    assert np.all(np.linalg.norm(tip, axis=1) > np.linalg.norm(base, axis=1))
    assert _svg_path(path.read_text(), "comb-envelope")[1] is not None


def test_svg_refuses_space_curves_and_leaves_nothing(tmp_path):
    curve = BSpline.uniform(np.random.default_rng(1).normal(size=(8, 3)))
    with pytest.raises(InvalidInputError, match="planar"):
        write_curve(curve, tmp_path / "c.svg")
    assert list(tmp_path.iterdir()) == []


def test_svg_closes_a_closed_curve(tmp_path):
    a = np.linspace(0, 2 * np.pi, 9)[:-1]
    ring = np.c_[np.cos(a), 0.6 * np.sin(a)]
    curve = BSpline.uniform(np.vstack([ring, ring[:5]]))  # wrapped control points: a closed C4 loop
    _, el = _svg_path(write_curve(curve, tmp_path / "loop.svg").read_text(), "curve")
    assert el.get("d").endswith(" Z")


def test_svg_fewest_segments_within_the_tolerance_and_fewer(wiggly_curve, tmp_path):
    curve = wiggly_curve
    tol = 1e-3 * curve.size()
    certified = write_curve(curve, tmp_path / "certified.svg", tolerance=tol)
    fewest = write_curve(curve, tmp_path / "fewest.svg", tolerance=tol, fewest=True)
    _, el = _svg_path(fewest.read_text(), "curve")
    assert float(el.get("data-max-deviation")) <= tol and el.get("data-error-bound") is None
    nums = np.array(re.findall(r"-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?", el.get("d")), dtype=float)
    start, rest = nums[:2], nums[2:].reshape(-1, 3, 2)
    ends = np.vstack([start, rest[:-1, 2]])
    beziers = np.concatenate([ends[:, None], rest], axis=1) * [1.0, -1.0]
    assert distance_curve_to_path(curve, beziers) <= tol
    n_certified = len(_svg_path(certified.read_text(), "curve")[1].get("d").split("C")) - 1
    assert len(beziers) < n_certified
    with pytest.raises(InvalidInputError, match="fewest must be used with format 'svg'"):
        write_curve(curve, tmp_path / "c.dxf", fewest=True)
    assert not (tmp_path / "c.dxf").exists()
