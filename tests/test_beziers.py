"""fs.to_beziers: the fewest Bézier segments within a tolerance, nodes where designers expect them.

Oracles independent of the code under test: scipy's BPoly evaluates the Bernstein segments and
their derivatives; distances are dense point-to-polyline measures; extrema and inflections of
the curve come from scipy's BSpline derivatives and brentq.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import BPoly
from scipy.optimize import brentq

import fairspline as fs
from fairspline.beziers import G2_RTOL
from fairspline.errors import InvalidInputError
from fairspline.io import read_points, to_cubic_beziers

from reference import polyline_distances

DATA = Path(fs.__file__).parent / "data"


def _bpoly(path: fs.BezierPath) -> BPoly:
    # BPoly coefficients: (degree + 1, k, d), breakpoints 0..k
    return BPoly(np.transpose(path.segments, (1, 0, 2)), np.arange(path.n_segments + 1.0))


def _two_sided(curve: fs.BSpline, path: fs.BezierPath, n: int = 40000) -> float:
    a, b = curve.domain
    cpts = curve.evaluate(np.linspace(a, b, n))
    ppts = _bpoly(path)(np.linspace(0, path.n_segments, n))
    return float(max(polyline_distances(cpts, ppts).max(), polyline_distances(ppts, cpts).max()))


def _roots(f, a: float, b: float, n: int = 4000) -> np.ndarray:
    eps = 1e-6 * (b - a)  # interior roots only (natural ends have kappa = 0 at the ends)
    t = np.linspace(a + eps, b - eps, n)
    v = f(t)
    out = [brentq(f, t[i], t[i + 1]) for i in np.flatnonzero(v[:-1] * v[1:] < 0)]
    return np.asarray(out)


def _glyph_s() -> fs.BSpline:
    pts = np.loadtxt(DATA / "glyph_S.txt")
    curve = fs.interpolate(pts, parametrization="chord").curve
    return fs.fair(curve, tolerance=0.005 * curve.size()).curve


@pytest.fixture(scope="module")
def glyph() -> fs.BSpline:
    return _glyph_s()


@pytest.fixture(scope="module")
def airfoil() -> fs.BSpline:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return fs.interpolate(read_points(DATA / "e387.dat").points, parametrization="chord").curve


def _circle(n: int = 24) -> fs.BSpline:
    theta = np.linspace(0, 2 * np.pi, n + 1)[:-1]
    return fs.interpolate(np.c_[np.cos(theta), np.sin(theta)], closed=True).curve


def test_a_cubic_is_reproduced_exactly() -> None:
    # one cubic Bézier in a quadrant: no extremum, no inflection inside, so one segment, itself
    ctrl = np.array([[0.0, 0.0], [1.0, 0.3], [2.0, 0.9], [2.6, 2.0]])
    curve = fs.BSpline([0, 0, 0, 0, 1, 1, 1, 1], ctrl, 3)
    path = fs.to_beziers(curve, 1e-9)
    assert path.n_segments == 1
    np.testing.assert_allclose(path.segments[0], ctrl, rtol=0, atol=1e-12)
    assert path.max_deviation <= 1e-9


@pytest.mark.parametrize("tol", [1e-2, 1e-3, 1e-4])
def test_within_tolerance_by_an_independent_measure(glyph: fs.BSpline, airfoil: fs.BSpline, tol: float) -> None:
    for curve in (glyph, airfoil, _circle()):
        for degree in (3, 2):
            path = fs.to_beziers(curve, tol * curve.size(), degree=degree)
            measured = _two_sided(curve, path)
            assert measured <= tol * curve.size() * (1 + 1e-6), (degree, measured / curve.size())
            assert path.max_deviation <= tol * curve.size()
            # the reported deviation never claims less than there is
            assert path.max_deviation >= measured * (1 - 1e-4)


def test_nodes_at_every_x_and_y_extremum_with_axis_parallel_handles(glyph: fs.BSpline) -> None:
    tol = 1e-3 * glyph.size()
    path = fs.to_beziers(glyph, tol)
    sp = glyph.to_scipy()
    d1 = sp.derivative()
    nodes = path.nodes
    a, b = glyph.domain
    for axis in (0, 1):
        for r in _roots(lambda t, axis=axis: d1(t)[..., axis], a, b):
            p = sp(r)
            i = int(np.argmin(np.linalg.norm(nodes - p, axis=1)))
            assert np.linalg.norm(nodes[i] - p) <= 1e-6 * glyph.size()
            assert path.kinds[i] == ("extremum-x" if axis == 0 else "extremum-y")
            # the handles on both sides are parallel to the other axis (x' = 0 at an x extremum)
            for h in ([path.segments[i, 1] - nodes[i]] if i < path.n_segments else []) + (
                    [nodes[i] - path.segments[i - 1, -2]] if i > 0 else []):
                assert abs(h[axis]) <= 1e-9 * np.linalg.norm(h)


def test_nodes_at_inflections() -> None:
    x = np.linspace(-2, 2, 11)
    curve = fs.interpolate(np.c_[x, np.sin(x)], parametrization="chord").curve
    path = fs.to_beziers(curve, 1e-3)
    sp = curve.to_scipy()
    d1, d2 = sp.derivative(), sp.derivative(2)

    def cross(t):
        return d1(t)[..., 0] * d2(t)[..., 1] - d1(t)[..., 1] * d2(t)[..., 0]

    roots = _roots(cross, *curve.domain)
    assert roots.size == 1  # sin on [-2, 2]: one inflection, at the origin
    i = int(np.argmin(np.linalg.norm(path.nodes - sp(roots[0]), axis=1)))
    assert path.kinds[i] == "inflection"
    assert np.linalg.norm(path.nodes[i] - sp(roots[0])) <= 1e-9


def test_cubic_joins_are_g2_measured_on_the_segments(glyph: fs.BSpline) -> None:
    path = fs.to_beziers(glyph, 1e-3 * glyph.size())
    bp = _bpoly(path)
    d1, d2 = bp.derivative(), bp.derivative(2)
    interior = np.arange(1, path.n_segments)
    assert path.g2[interior].mean() >= 0.9  # a faired glyph run is G2 everywhere; few joins may miss
    eps = 1e-12

    def kappa(u):
        v, w = d1(u), d2(u)
        return (v[0] * w[1] - v[1] * w[0]) / np.hypot(*v) ** 3

    jumps = []
    for i in interior[path.g2[interior]]:
        left, right = kappa(i - eps), kappa(i + eps)
        jumps.append(abs(left - right))
        assert abs(left - right) <= G2_RTOL * (max(abs(left), abs(right)) + 1 / glyph.size()) * 1.001
    assert max(jumps) == pytest.approx(path.max_curvature_jump, rel=1e-6, abs=1e-9 / glyph.size())


def test_closed_circle_four_g2_quarters() -> None:
    circle = _circle()
    path = fs.to_beziers(circle, 3e-3)
    assert path.closed and path.n_segments == 4
    assert bool(path.g2.all())
    assert sorted(path.kinds[1:-1]) == ["extremum-x", "extremum-y", "extremum-y"]
    np.testing.assert_allclose(path.nodes[0], path.nodes[-1], atol=1e-12)


def test_quadratic_joins_are_g1(airfoil: fs.BSpline) -> None:
    path = fs.to_beziers(airfoil, 1e-4 * airfoil.size(), degree=2)
    assert path.degree == 2 and path.segments.shape[1] == 3
    out_h = path.segments[1:, 1] - path.segments[1:, 0]
    in_h = path.segments[:-1, 2] - path.segments[:-1, 1]
    cross = out_h[:, 0] * in_h[:, 1] - out_h[:, 1] * in_h[:, 0]
    cosang = np.einsum("ij,ij->i", out_h, in_h) / (np.linalg.norm(out_h, axis=1) * np.linalg.norm(in_h, axis=1))
    assert np.all(cosang > 0)
    assert np.max(np.abs(cross) / (np.linalg.norm(out_h, axis=1) * np.linalg.norm(in_h, axis=1))) <= 1e-9


def test_fewer_segments_than_the_certified_conversion(glyph: fs.BSpline, airfoil: fs.BSpline) -> None:
    for curve in (glyph, airfoil):
        tol = 1e-3 * curve.size()
        assert fs.to_beziers(curve, tol).n_segments * 2 <= len(to_cubic_beziers(curve, tol))


def test_segment_count_does_not_grow_as_the_tolerance_grows(glyph: fs.BSpline) -> None:
    counts = [fs.to_beziers(glyph, tol * glyph.size()).n_segments for tol in (1e-4, 1e-3, 1e-2)]
    assert counts == sorted(counts, reverse=True)


def test_corners_stay_corners_with_their_tangents() -> None:
    # two arcs meeting at a corner: a knot of full multiplicity (degree) at t = 1
    left = fs.interpolate(np.c_[np.cos(np.linspace(np.pi, np.pi / 2, 6)), np.sin(np.linspace(np.pi, np.pi / 2, 6))],
                          parametrization="chord").curve.clamped()
    right = fs.interpolate(np.c_[np.linspace(0, 1, 6), 1 - np.linspace(0, 1, 6) ** 2], parametrization="chord").curve.clamped()
    curve = fs.runs.join_runs([left, right])
    path = fs.to_beziers(curve, 1e-4)
    i = path.kinds.index("corner")
    assert not path.g2[i]
    np.testing.assert_allclose(path.nodes[i], [0.0, 1.0], atol=1e-12)
    t_in = path.nodes[i] - path.segments[i - 1, -2]
    t_out = path.segments[i, 1] - path.nodes[i]
    lt, rt = left.evaluate(left.domain[1], 1), right.evaluate(right.domain[0], 1)
    angle = lambda u, v: np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))  # noqa: E731
    assert angle(t_in, lt) <= 1e-6 and angle(t_out, rt) <= 1e-6


def test_requested_nodes_are_nodes(glyph: fs.BSpline) -> None:
    a, b = glyph.domain
    want = a + 0.37 * (b - a)
    path = fs.to_beziers(glyph, 1e-3 * glyph.size(), nodes=[want])
    i = int(np.argmin(np.abs(path.parameters - want)))
    assert path.parameters[i] == pytest.approx(want, abs=1e-12 * (b - a)) and path.kinds[i] == "node"


def test_space_curve_within_tolerance_g1() -> None:
    t = np.linspace(0, 4 * np.pi, 41)
    helix = fs.interpolate(np.c_[np.cos(t), np.sin(t), 0.3 * t], parametrization="chord").curve
    path = fs.to_beziers(helix, 1e-3)
    assert path.dimension == 3
    assert _two_sided(helix, path) <= 1e-3 * (1 + 1e-6)
    h_in = path.nodes[1:-1] - path.segments[:-1, -2]
    h_out = path.segments[1:, 1] - path.nodes[1:-1]
    c = np.linalg.norm(np.cross(h_in, h_out), axis=1) / np.linalg.norm(h_in, axis=1) / np.linalg.norm(h_out, axis=1)
    assert np.max(c) <= 1e-9


def test_to_bspline_is_the_same_path(glyph: fs.BSpline) -> None:
    path = fs.to_beziers(glyph, 1e-3 * glyph.size())
    u = np.linspace(0, path.n_segments, 777)
    np.testing.assert_allclose(path.to_bspline().evaluate(u), _bpoly(path)(u), rtol=0, atol=1e-9 * glyph.size())
    np.testing.assert_allclose(path.evaluate(u), _bpoly(path)(u), rtol=0, atol=1e-9 * glyph.size())


@pytest.mark.parametrize("kwargs, match", [
    ({"tolerance": 0.0}, "tolerance must be"),
    ({"tolerance": -1.0}, "tolerance must be"),
    ({"tolerance": 1e-3, "degree": 4}, "degree must be 2"),
    ({"tolerance": 1e-3, "nodes": [99.0]}, "nodes must lie"),
])
def test_bad_input_says_what_is_wrong(kwargs: dict, match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        fs.to_beziers(_circle(), **kwargs)
    with pytest.raises(InvalidInputError, match="curve must be a fairspline.BSpline"):
        fs.to_beziers(np.zeros((4, 2)), 1e-3)
