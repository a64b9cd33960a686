"""Curve generation (paper §3): natural ends, gradients, points with gradients, Table 1.

Oracles: scipy.interpolate.make_interp_spline (natural and periodic), a known quintic spline
whose derivatives are fed back, dense np.linalg.lstsq / solve of the equations written out by
hand from the integer stencils of Eqs. (11) and (15).
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline import BSpline, InvalidInputError
from fairspline.generation import Gradient, estimate_gradients, parameters

# Random walks through uniform knots are compared with scipy on purpose: the library's warning
# about their uneven spacing is expected there (tests of the warning use pytest.warns).
pytestmark = pytest.mark.filterwarnings("ignore:points are very unevenly spaced:fairspline.errors.ParametrizationWarning")

NATURAL = ([(2, 0.0), (4, 0.0)], [(2, 0.0), (4, 0.0)])
EQ11 = np.array([1, 26, 66, 26, 1]) / 120.0
EQ15 = np.array([-1, -10, 0, 10, 1]) / 24.0


def _walk(m, seed=0, dim=2):
    rng = np.random.default_rng(seed)
    return np.cumsum(rng.normal(size=(m, dim)) + np.array([1.0] + [0.0] * (dim - 1)), axis=0)


def _max_dev(curve, ref, a, b, n=3001):
    t = np.linspace(a, b, n)
    return float(np.abs(curve(t) - ref(t)).max())


# ---------------------------------------------------------------------------- natural ends
@pytest.mark.parametrize("m", [2, 3, 4, 5, 6, 11, 57, 600, 5000])
@pytest.mark.parametrize("dim", [2, 3])
def test_natural_uniform_equals_scipy(m, dim):
    P = _walk(m, m, dim)
    r = fs.interpolate(P, parametrization="uniform")
    zero = np.zeros(dim)
    ref = make_interp_spline(np.arange(m), P, k=5, bc_type=([(2, zero), (4, zero)], [(2, zero), (4, zero)]))
    assert _max_dev(r.curve, ref, 0, m - 1) <= 1e-12 * r.curve.size()
    assert r.curve.is_uniform and r.curve.n_control_points == m + 4
    assert (r.system, r.n_equations, r.n_unknowns, r.rank, r.exact) == ("determined", m + 4, m + 4, m + 4, True)
    # the ends have R'' = R'''' = 0 (Eqs. 12-13)
    d = r.curve.derivatives(np.array([0.0, m - 1.0]), 4)
    assert np.abs(d[2]).max() <= 1e-10 * r.curve.size() and np.abs(d[4]).max() <= 1e-9 * r.curve.size()
    assert r.passes_through and r.max_position_error <= 1e-12 * r.curve.size()


@pytest.mark.parametrize("parametrization", ["chord", "centripetal"])
@pytest.mark.parametrize("m", [2, 3, 5, 8, 40, 500])
def test_natural_nonuniform_equals_scipy(parametrization, m):
    P = _walk(m, 100 + m)
    r = fs.interpolate(P, parametrization=parametrization)
    x = parameters(P, parametrization)
    ref = make_interp_spline(x, P, k=5, bc_type=NATURAL)
    assert _max_dev(r.curve, ref, x[0], x[-1]) <= 1e-12 * r.curve.size()
    # same knot vector as scipy, so the control points agree too
    np.testing.assert_allclose(r.curve.knots, ref.t, rtol=0, atol=0)
    np.testing.assert_allclose(r.curve.control_points, ref.c, atol=1e-11 * r.curve.size())
    assert r.system == "determined" and r.passes_through


def test_parameters_closed_forms():
    P = np.array([[0, 0], [3, 4], [3, 8], [0, 8]], dtype=float)
    np.testing.assert_allclose(parameters(P, "chord"), [0, 5, 9, 12])
    np.testing.assert_allclose(parameters(P, "centripetal"), [0, np.sqrt(5), np.sqrt(5) + 2, np.sqrt(5) + 2 + np.sqrt(3)])
    np.testing.assert_allclose(parameters(P, "chord", closed=True), [0, 5, 9, 12, 20])


@pytest.mark.parametrize("parametrization", ["uniform", "chord", "centripetal"])
@pytest.mark.parametrize("m", [3, 4, 7, 30, 400])
def test_closed_equals_scipy_periodic(parametrization, m):
    a = np.linspace(0, 2 * np.pi, m, endpoint=False) + 0.3 * np.sin(np.arange(m))
    P = np.c_[2 * np.cos(a), np.sin(a)]
    r = fs.interpolate(P, closed=True, parametrization=parametrization)
    x = parameters(P, parametrization, closed=True)
    ref = make_interp_spline(x, np.vstack([P, P[:1]]), k=5, bc_type="periodic")
    assert _max_dev(r.curve, ref, x[0], x[-1]) <= 1e-12 * r.curve.size()
    assert r.closed and r.system == "determined" and r.passes_through
    # C4 across the closing point: derivatives 0..4 agree at both domain ends
    a0, b0 = r.curve.domain
    d = r.curve.derivatives(np.array([a0, b0]), 4)
    for nu in range(5):
        assert np.abs(d[nu, 0] - d[nu, 1]).max() <= 1e-8 * max(1.0, np.abs(d[nu]).max())


# ---------------------------------------------------------------------------- four gradients
def _known_spline(m, seed):
    rng = np.random.default_rng(seed)
    q = np.cumsum(rng.normal(size=(m + 4, 2)) + [1.0, 0.0], axis=0)
    return BSpline.uniform(q)


PLACEMENTS = [
    (9, (0, 1, 7, 8), 1e3),  # Fig. 4, the paper's usual choice
    (40, (0, 1, 38, 39), 1e3),
    (400, (0, 1, 398, 399), 1e3),  # banded LU path
    (7, (0, 2, 4, 6), 1e4),  # Fig. 5 (a), (b)
    (9, (0, 2, 4, 6), 1e6),
    (5, (0, 1, 3, 4), 1e3),  # Fig. 5 (c)
    (6, (0, 1, 3, 4), 1e5),
    (8, (0, 1, 3, 4), 1e8),
]


@pytest.mark.parametrize("m, placement, max_condition", PLACEMENTS, ids=[f"m{m}-{p}" for m, p, _ in PLACEMENTS])
def test_four_gradients_reproduce_known_spline(m, placement, max_condition):
    known = _known_spline(m, m)
    idx = np.array(placement, dtype=float)
    P = known(np.arange(m, dtype=float))
    D = known(idx, 1)
    r = fs.interpolate(P, gradients=dict(zip(placement, D)), parametrization="uniform")
    assert (r.system, r.exact, r.n_equations, r.n_unknowns) == ("determined", True, m + 4, m + 4)
    # geometry, not control points (SPEC §10): interior placements are ill-conditioned
    assert _max_dev(r.curve, known, 0, m - 1) <= 1e-10 * known.size()
    assert 1.0 <= r.condition <= max_condition
    assert r.passes_through and r.max_direction_error_deg <= 1e-8


def test_four_gradients_ill_conditioned_placement_reports_condition():
    # 0, 1, 3, 4 at m = 10 (SPEC §10: about 4e9 unscaled): the condition is reported, and the
    # deviation stays within condition x rounding of the data.
    m, placement = 10, (0, 1, 3, 4)
    known = _known_spline(m, 3)
    r = fs.interpolate(known(np.arange(m, dtype=float)), gradients=dict(zip(placement, known(np.array(placement, float), 1))), parametrization="uniform")
    assert 1e8 <= r.condition <= 1e11
    assert _max_dev(r.curve, known, 0, m - 1) <= r.condition * 1e-16 * 100 * known.size()


def test_gradient_forms_and_negative_indices():
    P = _walk(8, 5)
    D = estimate_gradients(P, parametrization="uniform")
    a = fs.interpolate(P, gradients={0: D[0], 1: D[1], 6: D[6], 7: D[7]}, parametrization="uniform")
    b = fs.interpolate(P, gradients={0: D[0], 1: D[1], -2: D[6], -1: D[7]}, parametrization="uniform")
    c = fs.interpolate(P, gradients=[Gradient(0, D[0]), Gradient(1, D[1]), Gradient(6, D[6]), Gradient(7, D[7])], parametrization="uniform")
    d = fs.interpolate(P, gradients="auto", parametrization="uniform")
    e = fs.interpolate(P, gradients=[0, 1, 6, 7], parametrization="uniform")
    f = fs.interpolate(P, gradients={0: None, 1: None, 6: None, 7: None}, parametrization="uniform")
    for other in (b, c, d, e, f):
        assert other.curve.allclose(a.curve, 1e-12)
    # a vector is used exactly as given (no rescaling) ...
    np.testing.assert_allclose(a.curve.evaluate(0.0, 1), D[0], atol=1e-12)
    # ... unless a magnitude rule is asked for, which reads it as a direction
    g = fs.interpolate(P, gradients={0: 5 * D[0], 1: D[1], 6: D[6], 7: D[7]}, magnitude="natural", parametrization="uniform")
    assert g.curve.allclose(a.curve, 1e-10)
    h = fs.interpolate(P, gradients=[Gradient(0, direction=D[0], magnitude=2.0), 1, 6, 7], parametrization="uniform")
    assert np.linalg.norm(h.curve.evaluate(0.0, 1)) == pytest.approx(2.0, rel=1e-12)


def test_magnitude_rules_closed_forms():
    P = np.array([[0, 0], [1, 0], [3, 0], [6, 0]], dtype=float)  # collinear: directions are +x
    paper = estimate_gradients(P, magnitude="paper", parametrization="uniform")
    np.testing.assert_allclose(paper[:, 0], [1 / 3, 3 / 3, 5 / 3, 3 / 3])
    bessel = estimate_gradients(P, magnitude="bessel", parametrization="uniform")
    np.testing.assert_allclose(bessel[:, 0], [0.5, 1.5, 2.5, 3.5])  # parabola through neighbours
    fixed = estimate_gradients(P, magnitude=0.25, parametrization="uniform")
    np.testing.assert_allclose(fixed[:, 0], 0.25)
    natural = estimate_gradients(P, magnitude="natural", parametrization="uniform")
    ref = make_interp_spline(np.arange(4), P, k=5, bc_type=NATURAL)
    np.testing.assert_allclose(natural[:, 0], np.abs(ref(np.arange(4.0), 1)[:, 0]), rtol=1e-12)
    assert np.all(paper[:, 1] == 0) and np.all(natural[:, 1] == 0)


def test_fewer_gradients_exact_min_energy():
    P = _walk(7, 9)
    D = estimate_gradients(P, parametrization="uniform")
    r = fs.interpolate(P, gradients={0: D[0], 6: D[6]}, parametrization="uniform")
    assert (r.system, r.exact, r.n_equations, r.n_unknowns, r.rank) == ("underdetermined", True, 9, 11, 9)
    assert r.passes_through and r.max_direction_error_deg <= 1e-9
    np.testing.assert_allclose(r.curve.evaluate(np.array([0.0, 6.0]), 1), D[[0, 6]], atol=1e-10)
    # least energy among the exact solutions: the 4-gradient curve through the same data with
    # the missing gradients taken from r itself has the same energy or more
    from fairspline._solve import fairness_gram

    G = fairness_gram(r.curve.knots, 5).toarray()
    energy = lambda c: np.trace(c.control_points.T @ G @ c.control_points)
    for extra in ({1: D[1] * 1.2, 5: D[5]}, {1: D[1], 5: D[5] * 0.8}):
        other = fs.interpolate(P, gradients={0: D[0], 6: D[6], **extra}, parametrization="uniform")
        assert energy(other.curve) >= energy(r.curve)


def test_more_gradients_least_squares_through_points():
    m = 8
    P = _walk(m, 11)
    D = estimate_gradients(P, parametrization="uniform") * 1.3
    r = fs.interpolate(P, gradients=dict(enumerate(D)), parametrization="uniform")
    assert (r.system, r.exact, r.passes_through) == ("overdetermined", False, True)
    assert r.max_position_error <= 1e-12 * r.curve.size()
    # oracle: minimize ||G q - D||^2 subject to A q = P, KKT written out densely
    A = np.zeros((m, m + 4))
    G = np.zeros((m, m + 4))
    for i in range(m):
        A[i, i : i + 5] = EQ11
        G[i, i : i + 5] = EQ15
    K = np.block([[2 * G.T @ G, A.T], [A, np.zeros((m, m))]])
    q = np.linalg.solve(K, np.vstack([2 * G.T @ D, P]))[: m + 4]
    np.testing.assert_allclose(r.curve.control_points, q, atol=1e-9 * r.curve.size())


def test_closed_with_gradients():
    a = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    P = np.c_[np.cos(a), np.sin(a)]
    D = np.c_[-np.sin(a), np.cos(a)] * (2 * np.pi / 12)
    r = fs.interpolate(P, closed=True, gradients={0: D[0], 6: D[6]}, parametrization="uniform")
    assert r.system == "overdetermined" and r.passes_through
    assert r.max_direction_error_deg < 1.0


# ---------------------------------------------------------------------------- fit, Table 1
TABLE_1 = {
    2: (6, "underdetermined", True, True),
    3: (7, "underdetermined", True, True),
    4: (8, "determined", True, True),
    5: (9, "overdetermined", False, False),
    6: (10, "overdetermined", False, False),
    7: (11, "overdetermined", False, False),
    8: (12, "overdetermined", False, False),
}


def _arc_data(m, noise=0.0, seed=0):
    t = np.linspace(0, 0.75 * np.pi, m) + noise * np.random.default_rng(seed).normal(size=m)
    P = 10 * np.c_[np.cos(t), np.sin(t)]
    D = 10 * np.c_[-np.sin(t), np.cos(t)] * (0.75 * np.pi / (m - 1)) * 1.1
    return P, D


@pytest.mark.parametrize("m", sorted(TABLE_1))
def test_fit_table_1(m):
    P, D = _arc_data(m, noise=0.05, seed=m)
    r = fs.fit(P, D, parametrization="uniform")
    n_cp, system, exact, through = TABLE_1[m]
    assert r.curve.n_control_points == n_cp == r.n_unknowns
    assert (r.system, r.exact, r.passes_through, r.n_equations) == (system, exact, through, 2 * m)
    if exact:  # "thru": points and gradients exactly
        assert r.max_position_error <= 1e-12 * r.curve.size()
        assert r.max_direction_error_deg <= 1e-9
        np.testing.assert_allclose(r.curve.evaluate(np.arange(m, dtype=float), 1), D, atol=1e-11 * r.curve.size())
    else:  # "close"
        assert 0 < r.max_position_error < 0.05 * r.curve.size()
        assert r.mean_position_error <= r.max_position_error
        assert r.mean_direction_error_deg <= r.max_direction_error_deg


def _fit_oracle(P, D, w=None, gw=None):
    m = len(P)
    A = np.zeros((2 * m, m + 4))
    for i in range(m):
        A[2 * i, i : i + 5] = EQ11
        A[2 * i + 1, i : i + 5] = EQ15
    b = np.empty((2 * m, P.shape[1]))
    b[0::2], b[1::2] = P, D
    s = np.ones(2 * m)
    if w is not None:
        s[0::2] = np.sqrt(w)
    if gw is not None:
        s[1::2] = np.sqrt(gw)
    q, *_ = np.linalg.lstsq(A * s[:, None], b * s[:, None], rcond=None)
    return q, A * s[:, None]


@pytest.mark.parametrize("m", [5, 12, 250, 500])
def test_fit_overdetermined_equals_dense_lstsq(m):
    P, D = _arc_data(m, noise=0.2 / m, seed=1)
    rng = np.random.default_rng(m)
    w, gw = rng.uniform(0.5, 2, m), rng.uniform(0.5, 2, m)
    r = fs.fit(P, D, weights=w, gradient_weights=gw, parametrization="uniform")
    q, Aw = _fit_oracle(P, D, w, gw)
    assert r.system == "overdetermined" and r.rank == m + 4
    np.testing.assert_allclose(r.curve.control_points, q, atol=1e-10 * r.curve.size())
    if m <= 250:
        s = np.linalg.svd(Aw, compute_uv=False)
        assert r.condition == pytest.approx(s[0] / s[-1], rel=1e-8 if m <= 300 else 2.0)


def test_fit_underdetermined_minimizes_energy_and_is_rigid():
    P, D = _arc_data(3, noise=0.1, seed=2)
    r = fs.fit(P, D, parametrization="uniform")
    a = 1.1
    Rm = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    r2 = fs.fit(P @ Rm.T + [5.0, -1.0], D @ Rm.T, parametrization="uniform")
    np.testing.assert_allclose(r2.curve.control_points, r.curve.control_points @ Rm.T + [5.0, -1.0], atol=1e-10)


def test_fit_report_fields():
    P, D = _arc_data(6)
    r = fs.fit(P, D, parametrization="uniform")
    d = r.to_dict()
    assert d["system"] == "overdetermined" and d["n_equations"] == 12 and d["n_unknowns"] == 10
    assert d["perimeter"] == pytest.approx(r.perimeter) and r.perimeter == pytest.approx(10 * 0.75 * np.pi, rel=2e-2)
    assert d["max_position_error"] == pytest.approx(r.max_position_error)
    natural = fs.interpolate(P, parametrization="uniform").to_dict()
    assert natural["max_direction_error_deg"] is None and natural["n_gradients"] == 0


def test_fit_direction_only_uses_magnitude_rule():
    P, D = _arc_data(6)
    unit = D / np.linalg.norm(D, axis=1, keepdims=True)
    r = fs.fit(P, unit, magnitude="paper", parametrization="uniform")
    paper = estimate_gradients(P, magnitude="paper", parametrization="uniform")
    np.testing.assert_allclose(np.linalg.norm(r.gradients, axis=1), np.linalg.norm(paper, axis=1))
    np.testing.assert_allclose(r.gradients / np.linalg.norm(r.gradients, axis=1, keepdims=True), unit, atol=1e-15)


# ---------------------------------------------------------------------------- bad input
BAD = [
    (dict(points=[[0, 0]]), "points must have shape .* n >= 2; got \\(1, 2\\)"),
    (dict(points=[[0, 0], [1, np.nan], [2, 0]]), "points must be finite; got \\[1.0, nan\\] at index 1"),
    (dict(points=[[0, 0], [1, np.inf], [2, 0]]), "points must be finite"),
    (dict(points=[[0, 0], [1, 1], [1, 1], [2, 0]]), "points must not repeat consecutively; got points\\[1\\] == points\\[2\\]"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], closed=True, gradients=None), None),
    (dict(points=[[0, 0], [1, 1], [0, 0]], closed=True), "must not repeat the first point at the end"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients={3: [1, 0]}), "gradient index must be in 0 ... 2 .*; got 3"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients={0: [1, 0], -3: [1, 0]}), "gradient index must not repeat; got 0 twice"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients={1: [0, 0]}), "gradient 1 must have non-zero length; got \\[0.0, 0.0\\]"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients={1: [1, 0, 0]}), "gradient 1 must have dimension 2 like the points; got 3"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients={1: [[1, 0]]}), "gradient 1 must be a vector of one dimension"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], parametrization="arc"), "parametrization must be one of 'uniform', 'chord', 'centripetal'; got 'arc'"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients="auto", magnitude="third"), "magnitude must be one of 'paper', 'bessel', 'natural'; got 'third'"),
    (dict(points=[[0, 0], [1, 1], [2, 0]], gradients="auto", magnitude=-1.0), "magnitude must be a finite number > 0; got -1.0"),
]


@pytest.mark.parametrize("kwargs, match", BAD, ids=[str(i) for i in range(len(BAD))])
def test_interpolate_bad_input(kwargs, match):
    if match is None:  # a valid call among the invalid ones: closed with 3 points is fine
        assert fs.interpolate(**kwargs).passes_through
        return
    with pytest.raises(InvalidInputError, match=match):
        fs.interpolate(**kwargs)


def test_fit_bad_input():
    P = [[0, 0], [1, 1], [2, 0]]
    with pytest.raises(InvalidInputError, match="gradients must be given at every point for fit; got none at \\[2\\]"):
        fs.fit(P, {0: [1, 0], 1: [1, 0]}, parametrization="uniform")
    with pytest.raises(InvalidInputError, match="gradients must have one entry per point \\(3\\)"):
        fs.fit(P, [[1, 0], [1, 0]], parametrization="uniform")
    with pytest.raises(InvalidInputError, match="weights must be finite and > 0; got -1.0"):
        fs.fit(P, [[1, 0]] * 3, weights=[1, -1, 1], parametrization="uniform")
    with pytest.raises(InvalidInputError, match="gradient_weights must be a number or have shape \\(3,\\); got \\(2,\\)"):
        fs.fit(P, [[1, 0]] * 3, gradient_weights=[1, 1], parametrization="uniform")
    with pytest.raises(InvalidInputError, match="points must have shape"):
        fs.fit([[0, 0]], [[1, 0]], parametrization="uniform")


def test_default_magnitude_is_fairer_than_paper():
    # the measurement behind DEFAULT_MAGNITUDE (docs/generation.md), on two of its point sets
    def extrema(curve):
        k = fs.profile(curve, 2001).kappa
        dk = np.diff(k)
        dk = dk[np.abs(dk) > 1e-9 * np.abs(k).max()]
        return int(np.sum(np.sign(dk[1:]) != np.sign(dk[:-1])))

    s = np.linspace(0.2, 2.8, 9)
    P = np.c_[3 * np.cos(s), np.sin(s)]
    T = np.c_[-3 * np.sin(s), np.cos(s)]
    T /= np.linalg.norm(T, axis=1, keepdims=True)
    dirs = [Gradient(i, direction=T[i]) for i in (0, 1, 7, 8)]
    default = fs.interpolate(P, gradients=dirs, parametrization="uniform")
    paper = fs.interpolate(P, gradients=dirs, magnitude="paper", parametrization="uniform")
    assert extrema(default.curve) == 1  # the ellipse's own curvature maximum
    assert extrema(paper.curve) > 5
    assert extrema(fs.fit(P, T, magnitude="natural", parametrization="uniform").curve) < extrema(fs.fit(P, T, magnitude="paper", parametrization="uniform").curve)


# ---------------------------------------------------------------------------- properties


@st.composite
def _point_walks(draw, min_m=2, max_m=14):
    m = draw(st.integers(min_m, max_m))
    dim = draw(st.sampled_from([2, 3]))
    angles = draw(st.lists(st.floats(-1.2, 1.2), min_size=m, max_size=m))
    lengths = draw(st.lists(st.floats(0.3, 3.0), min_size=m, max_size=m))
    a = np.cumsum(angles)
    steps = np.c_[np.cos(a), np.sin(a)] * np.asarray(lengths)[:, None]
    if dim == 3:
        steps = np.c_[steps, 0.3 * np.sin(a)]
    return np.cumsum(steps, axis=0)


@settings(max_examples=40)
@given(P=_point_walks(), parametrization=st.sampled_from(["uniform", "chord", "centripetal"]))
def test_property_interpolation_hits_points_and_gradients(P, parametrization):
    scale = float(np.hypot.reduce(P.max(axis=0) - P.min(axis=0)))
    r = fs.interpolate(P, parametrization=parametrization)
    assert r.system == "determined" and r.max_position_error <= 1e-10 * scale
    g = fs.interpolate(P, gradients="auto", parametrization=parametrization)
    assert g.passes_through and g.max_position_error <= 1e-10 * scale
    d1 = g.curve.evaluate(g.params[g.gradient_indices], 1)
    assert np.abs(d1 - g.gradients).max() <= 1e-9 * np.abs(g.gradients).max()


@settings(max_examples=30)
@given(P=_point_walks(2, 4), data=st.data())
def test_property_fit_exact_up_to_four_points(P, data):
    m = len(P)
    D = estimate_gradients(P, parametrization="uniform") * data.draw(st.floats(0.5, 2.0))
    r = fs.fit(P, D, parametrization="uniform")
    assert r.system == ("determined" if m == 4 else "underdetermined") and r.exact
    scale = float(np.hypot.reduce(P.max(axis=0) - P.min(axis=0)))
    assert r.max_position_error <= 1e-10 * scale
    assert np.abs(r.curve.evaluate(r.params, 1) - D).max() <= 1e-9 * np.abs(D).max()


def test_unit_directions_given_as_exact_vectors_are_flagged():
    import warnings

    from fairspline.errors import GradientScaleWarning

    pts = np.c_[np.arange(8.0) * 30, 10 * np.sin(np.arange(8.0))]
    with pytest.warns(GradientScaleWarning, match="points 0, 1, 6, 7"):
        res = fs.interpolate(pts, gradients={0: [1, 0], 1: [1, 0], 6: [1, 0], 7: [1, 0]}, parametrization="uniform")
    # spacing per parameter unit is about 30: the unit vectors are ~1/30 of it
    assert np.all(res.gradient_scale < 0.1)
    assert res.suspicious_gradients.tolist() == [0, 1, 6, 7]
    assert res.to_dict()["suspicious_gradients"] == [0, 1, 6, 7]
    # the same directions resolved by the magnitude rule are in scale: no warning, no flag
    with warnings.catch_warnings():
        warnings.simplefilter("error", GradientScaleWarning)
        ok = fs.interpolate(pts, gradients={0: [1, 0], 1: [1, 0], 6: [1, 0], 7: [1, 0]}, magnitude="paper", parametrization="uniform")
    assert ok.suspicious_gradients.size == 0
    assert np.all((ok.gradient_scale > 0.1) & (ok.gradient_scale < 10))


def test_uneven_spacing_with_uniform_knots_warns_and_chord_does_not():
    import warnings

    from fairspline.errors import ParametrizationWarning

    x = np.r_[0.0, 0.1, 0.2, 5.0, 10.0, 10.1, 15.0]
    pts = np.c_[x, np.sin(x / 3)]
    with pytest.warns(ParametrizationWarning, match="parametrization='chord'"):
        res = fs.interpolate(pts, parametrization="uniform")
    chords = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assert res.spacing_ratio == pytest.approx(chords.max() / chords.min())
    with warnings.catch_warnings():
        warnings.simplefilter("error", ParametrizationWarning)
        fs.interpolate(pts, parametrization="chord")
        fs.interpolate(np.c_[np.arange(6.0), np.zeros(6)], parametrization="uniform")  # even spacing: silent


@pytest.mark.parametrize("scale", [1e-100, 1e-60, 1e60, 1e200])
@pytest.mark.parametrize("parametrization", ["uniform", "chord", "centripetal"])
def test_points_in_a_unit_the_arithmetic_cannot_hold_are_refused(scale, parametrization):
    # 1/h**4 in the derivative rows and the squared chords overflow or underflow there: a clear
    # error instead of NaN control points, a LAPACK failure or a perimeter of 0
    P = _walk(12, 12, 2) * scale
    with pytest.raises(InvalidInputError, match=r"points must span between 1e-50 and 1e\+50 .*; got "):
        fs.interpolate(P, parametrization=parametrization)
    with pytest.raises(InvalidInputError, match="points must span"):
        fs.fit(P, np.ones_like(P) * scale, parametrization="uniform")
    # well inside the range the same points interpolate, exactly through them
    r = fs.interpolate(P / scale * 1e-40, parametrization=parametrization)
    assert np.all(np.isfinite(r.curve.control_points)) and r.max_position_error <= 1e-12 * 1e-40 * 20
