"""BSpline against independent oracles: the paper's Eqs. (3)–(7), naive Cox–de Boor, scipy."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import numpy as np
import pytest
import scipy.interpolate
from hypothesis import given, settings
from hypothesis import strategies as st

import fairspline as fs
from fairspline import _numeric
from fairspline.errors import InvalidInputError

import reference as ref
from strategies import bsplines, params_in, uniform_quintics

RNG_SEEDS = range(6)


def random_knots(rng, n: int, k: int, *, multiple: int = 0) -> np.ndarray:
    """Random non-uniform floating knots, optionally one interior knot of multiplicity ``multiple``."""
    gaps = rng.uniform(0.05, 1.0, n + k)
    knots = np.concatenate([[rng.uniform(-3, 3)], rng.uniform(-3, 3) + np.cumsum(gaps)])
    knots = np.sort(knots)
    if multiple > 1:
        i = int(rng.integers(k + 1, max(k + 2, n - multiple + 1)))
        knots[i : i + multiple] = knots[i]
    return knots


def scale_of(values: np.ndarray) -> float:
    return max(float(np.abs(values).max()), 1e-300)


# --------------------------------------------------------------------------- the paper, Eqs. (3)–(7)
def test_paper_equations_as_typed_are_the_uniform_quintic_basis():
    # The typed-in oracle itself: Eq. (3) equals Cox–de Boor on knots -5 ... 6, and each of
    # Eqs. (4)–(7) is the derivative of the previous one.
    knots = np.arange(-5.0, 7.0)
    u = np.linspace(0, 1, 11)[:-1]
    for nu in range(5):
        naive = np.array([ref.naive_basis(knots, 5, x, nu) for x in u])
        np.testing.assert_allclose(ref.paper_basis(u, nu), naive, atol=1e-13)
    np.testing.assert_allclose(ref.paper_basis(u, 0).sum(axis=1), 1.0, atol=1e-15)


@pytest.mark.parametrize("seed", RNG_SEEDS)
def test_uniform_curve_equals_paper_closed_forms(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(1, 9))
    cp = rng.normal(size=(n + 5, 2)) * 10
    curve = fs.BSpline.uniform(cp)
    assert curve.domain == (0.0, float(n)) and curve.n_segments == n
    np.testing.assert_array_equal(curve.knots, np.arange(-5.0, n + 6.0))
    t = np.concatenate([rng.uniform(0, n, 200), np.arange(n + 1.0)])
    for nu in range(5):
        want = ref.paper_segment(cp, t, nu)
        got = curve.evaluate(t, nu)
        assert np.abs(got - want).max() <= 1e-12 * scale_of(want)


def test_knot_points_and_knot_derivatives_are_eqs_11_and_15():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(11, 2))
    curve = fs.BSpline.uniform(q)
    i = np.arange(7)
    eq11 = (q[i] + 26 * q[i + 1] + 66 * q[i + 2] + 26 * q[i + 3] + q[i + 4]) / 120
    eq15 = (-q[i] - 10 * q[i + 1] + 10 * q[i + 3] + q[i + 4]) / 24
    second = (q[i] + 2 * q[i + 1] - 6 * q[i + 2] + 2 * q[i + 3] + q[i + 4]) / 6
    fourth = q[i] - 4 * q[i + 1] + 6 * q[i + 2] - 4 * q[i + 3] + q[i + 4]
    np.testing.assert_allclose(curve.knot_points(), eq11, atol=1e-14)
    d = curve.derivatives(np.arange(7.0), 4)
    np.testing.assert_allclose(d[1], eq15, atol=1e-13)
    np.testing.assert_allclose(d[2], second, atol=1e-13)
    np.testing.assert_allclose(d[4], fourth, atol=1e-12)


# --------------------------------------------------------------------------- scipy and Cox–de Boor
@pytest.mark.parametrize("degree", range(2, 8))
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("multiple", [0, 2, "degree"])
def test_equals_scipy_on_random_nonuniform_knots(degree, dim, multiple):
    rng = np.random.default_rng(100 * degree + 10 * dim + (0 if multiple == 0 else 1))
    mult = degree if multiple == "degree" else multiple
    for _ in range(4):
        n = degree + 1 + int(rng.integers(mult + 1, 10))
        knots = random_knots(rng, n, degree, multiple=mult)
        cp = rng.normal(size=(n, dim)) * 5
        curve = fs.BSpline(knots, cp, degree)
        spl = scipy.interpolate.BSpline(knots, cp, degree)
        a, b = curve.domain
        t = np.concatenate([rng.uniform(a, b, 300), knots[degree : n + 1]])
        # evaluate all orders individually and together; orders above the degree vanish
        together = curve.derivatives(t, degree + 1)
        for nu in range(degree + 2):
            want = spl(t, nu) if nu <= degree else np.zeros_like(cp[:1]).repeat(len(t), 0)
            tol = 1e-12 * scale_of(want) if nu <= degree else 0.0
            assert np.abs(curve.evaluate(t, nu) - want).max() <= tol
            assert np.abs(together[nu] - want).max() <= tol


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_equals_naive_cox_de_boor_including_closed_right_end(degree):
    rng = np.random.default_rng(degree)
    n = degree + 4
    knots = random_knots(rng, n, degree, multiple=min(degree, 2))
    # a repeated knot at the right domain end, where scipy returns 0 (its last span is empty)
    knots[n - 1] = knots[n]
    knots = np.sort(knots)
    cp = rng.normal(size=(n, 2))
    curve = fs.BSpline(knots, cp, degree)
    a, b = curve.domain
    t = np.concatenate([rng.uniform(a, b, 15), [a, b], knots[degree:n]])
    for nu in range(degree + 1):
        want = ref.naive_evaluate(knots, cp, degree, t, nu)
        assert np.abs(curve.evaluate(t, nu) - want).max() <= 1e-12 * scale_of(want)


def test_numeric_kernels_equal_naive_basis():
    rng = np.random.default_rng(3)
    for degree in (1, 2, 4, 5, 7):
        n = degree + 6
        knots = random_knots(rng, n, degree, multiple=min(degree, 3))
        a, b = knots[degree], knots[n]
        t = np.concatenate([rng.uniform(a, b, 12), [a, b]])
        span = _numeric.find_spans(knots, degree, n, t)
        basis = _numeric.basis_functions(knots, degree, span, t)
        ders = _numeric.basis_function_derivatives(knots, degree, span, t, degree + 1)
        tri = _numeric.basis_triangle(knots, degree, span, t)
        for q in range(degree + 1):  # every lower degree on the same spans
            for j, x in enumerate(t):
                want = np.array([ref.cox_de_boor(knots, span[j] - q + r, q, x, closed_end=b) for r in range(q + 1)])
                np.testing.assert_allclose(tri[q, : q + 1, j], want, atol=1e-14)
        for j, x in enumerate(t):
            for nu in range(degree + 2):
                full = ref.naive_basis(knots, degree, x, nu) if nu <= degree else np.zeros(n)
                local = full[span[j] - degree : span[j] + 1]
                assert np.abs(ders[nu, j] - local).max() <= 1e-11 * max(1.0, np.abs(local).max())
                if nu == 0:
                    np.testing.assert_allclose(basis[j], local, atol=1e-14)
                    np.testing.assert_allclose(full.sum(), 1.0, atol=1e-14)  # partition of unity


def test_find_spans_skips_an_empty_first_span_when_extrapolating():
    # knots[degree] == knots[degree + 1]: the first span is empty; extrapolating to the left
    # must use the first non-empty span (an empty one divides 0 by 0).
    knots = np.array([-1.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0])
    cp = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0], [3.0, 1.0]])
    span = _numeric.find_spans(knots, 2, 4, np.array([-0.5, 0.0, 0.5]))
    np.testing.assert_array_equal(span, [3, 3, 3])
    with np.errstate(all="raise"):
        got = _numeric.evaluate_spline(knots, cp, 2, np.array([-0.5]))
    curve = fs.BSpline(knots, cp, 2)
    want = scipy.interpolate.BSpline(knots[1:], cp[1:], 2, extrapolate=True)(-0.5)  # same piece
    np.testing.assert_allclose(got[0], want, atol=1e-14)
    np.testing.assert_allclose(curve.evaluate(-0.5, extrapolate=True), want, atol=1e-14)


# --------------------------------------------------------------------------- properties
@settings(max_examples=50)
@given(data=st.data())
def test_scalar_equals_array_evaluation(data):
    curve = data.draw(bsplines())
    t = data.draw(params_in(curve, min_size=1, max_size=8))
    nu = data.draw(st.integers(0, curve.degree + 1))
    arr = curve.evaluate(t, nu)
    assert arr.shape == (len(t), curve.dimension)
    for j, x in enumerate(t):
        one = curve.evaluate(float(x), nu)
        assert one.shape == (curve.dimension,)
        np.testing.assert_array_equal(one, arr[j])
        np.testing.assert_array_equal(curve(x, nu), arr[j])
    np.testing.assert_array_equal(curve.derivatives(float(t[0]), 2), curve.derivatives(t, 2)[:, 0])


@settings(max_examples=50)
@given(data=st.data())
def test_partition_of_unity_and_linear_precision(data):
    curve = data.draw(bsplines())
    t = data.draw(params_in(curve))
    k = curve.degree
    n = curve.n_control_points
    const = curve.with_control_points(np.tile([3.0, -2.0, 1.0][: curve.dimension], (n, 1)))
    np.testing.assert_allclose(const.evaluate(t), np.tile(const.control_points[0], (len(t), 1)), atol=1e-12)
    # Greville abscissae as control points reproduce R(t) = (t, t, ...) (computed here directly)
    g = np.array([curve.knots[i + 1 : i + k + 1].mean() for i in range(n)])
    lin = curve.with_control_points(np.tile(g[:, None], (1, curve.dimension)))
    np.testing.assert_allclose(lin.evaluate(t), np.tile(t[:, None], (1, curve.dimension)), atol=1e-12)


@settings(max_examples=50)
@given(curve=bsplines(degrees=range(1, 8), max_multiplicity=None))
def test_clamped_evaluates_identically(curve):
    c = curve.clamped()
    k = c.degree
    a, b = curve.domain
    assert c.domain == (a, b) and c.degree == curve.degree
    np.testing.assert_array_equal(c.knots[: k + 1], a)
    np.testing.assert_array_equal(c.knots[-(k + 1) :], b)
    t = np.linspace(a, b, 101)
    spl = scipy.interpolate.BSpline(curve.knots, curve.control_points, k)
    want = spl(t)
    want[-1] = ref.naive_evaluate(curve.knots, curve.control_points, k, b)  # closed right end
    assert np.abs(c.evaluate(t) - want).max() <= 1e-12 * scale_of(curve.control_points)
    np.testing.assert_allclose(c.control_points[0], want[0], atol=1e-12 * scale_of(want))
    np.testing.assert_allclose(c.control_points[-1], want[-1], atol=1e-12 * scale_of(want))
    # clamping a clamped curve changes nothing
    assert c.clamped().allclose(c, tol=0.0)


@pytest.mark.parametrize("mult", [1, 2, 4, 5])
def test_clamped_with_end_knots_of_multiplicity_up_to_degree(mult):
    rng = np.random.default_rng(mult)
    k, n = 5, 12
    knots = np.arange(-5.0, n + 1.0)
    knots[k - mult + 1 : k + 1] = 0.0  # a of multiplicity mult
    knots[n : n + mult] = float(n - k)  # b of multiplicity mult
    knots = np.sort(knots)
    cp = rng.normal(size=(n, 3))
    curve = fs.BSpline(knots, cp, k)
    c = curve.clamped()
    t = np.linspace(*curve.domain, 77)
    want = ref.naive_evaluate(knots, cp, k, t)
    assert np.abs(c.evaluate(t) - want).max() <= 1e-12 * scale_of(cp)
    assert np.abs(curve.evaluate(t) - want).max() <= 1e-12 * scale_of(cp)


@settings(max_examples=50)
@given(data=st.data())
def test_reversed_traverses_backwards(data):
    curve = data.draw(bsplines())
    r = curve.reversed()
    a, b = curve.domain
    assert r.domain == (a, b)
    t = np.linspace(a, b, 41)[1:-1]
    t = t[~np.isin(t, curve.knots)]  # derivatives of order >= continuity differ at knots
    for nu in range(3):
        np.testing.assert_allclose(
            r.evaluate(a + b - t, nu), (-1) ** nu * curve.evaluate(t, nu), atol=1e-11 * scale_of(curve.evaluate(t, nu))
        )
    assert r.reversed().allclose(curve, tol=1e-12 * (1 + abs(a) + abs(b)))


@settings(max_examples=40)
@given(data=st.data())
def test_insert_knot_keeps_the_curve(data):
    curve = data.draw(bsplines(max_multiplicity=2))
    a, b = curve.domain
    x = data.draw(st.one_of(st.floats(min_value=a, max_value=b), st.sampled_from([a, b]), st.sampled_from(list(curve.breakpoints))))
    k = curve.degree
    mult = int(np.sum(curve.knots == x))
    cap = k + 1 if x in (a, b) else k
    times = data.draw(st.integers(1, max(1, cap - mult))) if mult < cap else 1
    if mult + times > cap:
        with pytest.raises(InvalidInputError, match="multiplicity"):
            curve.insert_knot(x, times)
        return
    new = curve.insert_knot(x, times)
    assert new.n_control_points == curve.n_control_points + times
    assert int(np.sum(new.knots == x)) == mult + times
    assert new.domain == curve.domain
    t = np.linspace(a, b, 60)
    want = scipy.interpolate.BSpline(curve.knots, curve.control_points, k)(t[:-1])
    assert np.abs(new.evaluate(t[:-1]) - want).max() <= 1e-12 * scale_of(curve.control_points)


def test_insert_knot_matches_scipy_insert():
    rng = np.random.default_rng(11)
    knots = random_knots(rng, 9, 3)
    cp = rng.normal(size=(9, 2))
    curve = fs.BSpline(knots, cp, 3)
    x = 0.5 * (knots[5] + knots[6])
    new = curve.insert_knot(x, 2)
    spl = scipy.interpolate.insert(x, scipy.interpolate.BSpline(knots, cp, 3), m=2)
    np.testing.assert_allclose(new.knots, spl.t, atol=1e-15)
    np.testing.assert_allclose(new.control_points, spl.c[: new.n_control_points], atol=1e-13)


def test_scipy_round_trip():
    rng = np.random.default_rng(5)
    knots = random_knots(rng, 10, 5, multiple=2)
    cp = rng.normal(size=(10, 3))
    curve = fs.BSpline(knots, cp, 5)
    spl = curve.to_scipy()
    assert isinstance(spl, scipy.interpolate.BSpline) and spl.k == 5 and not spl.extrapolate
    np.testing.assert_array_equal(spl.t, knots)
    np.testing.assert_array_equal(spl.c, cp)
    back = fs.BSpline.from_scipy(spl)
    assert back.allclose(curve, tol=0.0)
    # scipy allows trailing unused coefficients; they are dropped
    padded = scipy.interpolate.BSpline(knots, np.vstack([cp, np.ones((3, 3))]), 5)
    assert fs.BSpline.from_scipy(padded).allclose(curve, tol=0.0)
    # to_scipy hands out copies
    spl.c[0, 0] = 99.0
    assert curve.control_points[0, 0] == cp[0, 0]


def test_derivative_curve_is_the_hodograph():
    rng = np.random.default_rng(8)
    knots = random_knots(rng, 11, 5, multiple=3)
    cp = rng.normal(size=(11, 2))
    curve = fs.BSpline(knots, cp, 5)
    t = np.linspace(*curve.domain, 50)
    for nu in range(6):
        h = curve.derivative(nu)
        assert h.degree == 5 - nu
        want = scipy.interpolate.BSpline(knots, cp, 5)(t[:-1], nu)
        assert np.abs(h.evaluate(t[:-1]) - want).max() <= 1e-12 * scale_of(want)


# --------------------------------------------------------------------------- immutability
def test_immutable_and_inputs_copied():
    knots = np.arange(-5.0, 8.0)
    cp = np.random.default_rng(1).normal(size=(7, 2))
    keep_cp, keep_knots = cp.copy(), knots.copy()
    curve = fs.BSpline(knots, cp)
    uni = fs.BSpline.uniform(cp)
    before = curve.evaluate(np.linspace(0, 2, 9))
    cp[:] = 0.0  # mutate the caller's arrays afterwards
    knots[:] = np.arange(13.0) * 2
    np.testing.assert_array_equal(curve.control_points, keep_cp)
    np.testing.assert_array_equal(curve.knots, keep_knots)
    np.testing.assert_array_equal(uni.control_points, keep_cp)
    np.testing.assert_array_equal(curve.evaluate(np.linspace(0, 2, 9)), before)
    for c in (curve, uni, curve.reversed(), curve.clamped(), curve.insert_knot(1.5), curve.derivative(2)):
        assert not c.knots.flags.writeable and not c.control_points.flags.writeable
        with pytest.raises(ValueError):
            c.control_points[0, 0] = 1.0
        with pytest.raises(ValueError):
            c.knots[0] = 1.0
        with pytest.raises(dataclasses.FrozenInstanceError):
            c.degree = 3
        with pytest.raises(dataclasses.FrozenInstanceError):
            c.control_points = np.zeros((7, 2))
        with pytest.raises((AttributeError, TypeError)):
            c.extra = 1  # slots: no new attributes
    # the flags cannot be switched back, and copies and pickles stay frozen
    with pytest.raises(ValueError):
        curve.control_points.setflags(write=True)
    for dup in (copy.deepcopy(curve), copy.copy(curve), pickle.loads(pickle.dumps(curve))):
        assert isinstance(dup, fs.BSpline) and dup.allclose(curve, tol=0.0)
        assert not dup.knots.flags.writeable and not dup.control_points.flags.writeable
    # results handed out are the caller's to change
    out = curve.evaluate(np.array([0.5, 1.0]))
    out[:] = 7.0
    np.testing.assert_array_equal(curve.evaluate(np.array([0.5, 1.0])), before[[2, 4]])
    # equality is identity (eq=False); value comparison is allclose
    assert curve != fs.BSpline(keep_knots, keep_cp) and curve.allclose(fs.BSpline(keep_knots, keep_cp))
    assert not curve.allclose(uni.insert_knot(1.0)) and not curve.allclose("curve")
    hash(curve)


def test_with_control_points_copies_and_checks():
    curve = fs.BSpline.uniform(np.random.default_rng(2).normal(size=(8, 2)))
    new_cp = np.ones((8, 2))
    other = curve.with_control_points(new_cp)
    new_cp[0, 0] = 5.0
    assert other.control_points[0, 0] == 1.0
    with pytest.raises(InvalidInputError, match=r"control_points must keep the count 8; got 7"):
        curve.with_control_points(np.ones((7, 2)))


# --------------------------------------------------------------------------- domain and extrapolation
def test_domain_and_extrapolation():
    rng = np.random.default_rng(4)
    knots = random_knots(rng, 9, 5)
    cp = rng.normal(size=(9, 2))
    curve = fs.BSpline(knots, cp, 5)
    a, b = curve.domain
    h = b - a
    with pytest.raises(InvalidInputError, match=r"t must lie in the domain .*extrapolate=True.*; got"):
        curve.evaluate(b + 0.1 * h)
    with pytest.raises(InvalidInputError, match=r"t must lie in the domain"):
        curve.evaluate(np.array([a, a - 1e-6 * h]))
    with pytest.raises(InvalidInputError, match=r"t must lie in the domain"):
        curve.derivatives(b + 1.0, 2)
    # round-off just outside the domain is accepted and clamped onto it
    np.testing.assert_array_equal(curve.evaluate(b + 1e-14 * h), curve.evaluate(b))
    np.testing.assert_array_equal(curve.evaluate(a - 1e-14 * h), curve.evaluate(a))
    # extrapolate=True continues the end polynomial pieces, like scipy
    spl = scipy.interpolate.BSpline(knots, cp, 5, extrapolate=True)
    t = np.array([a - 0.3 * h, a - 0.01, b + 0.01, b + 0.3 * h])
    for nu in range(4):
        want = spl(t, nu)
        assert np.abs(curve.evaluate(t, nu, extrapolate=True) - want).max() <= 1e-12 * scale_of(want)
        assert np.abs(curve.derivatives(t, 3, extrapolate=True)[nu] - want).max() <= 1e-12 * scale_of(want)


def test_structure_properties():
    knots = np.array([0, 0, 0, 1, 1, 2, 3, 3, 3], dtype=float)
    cp = np.arange(12.0).reshape(6, 2)
    c = fs.BSpline(knots, cp, 2)
    assert c.domain == (0.0, 3.0)
    np.testing.assert_array_equal(c.breakpoints, [0, 1, 2, 3])
    assert c.n_segments == 3 and c.n_control_points == 6 and c.dimension == 2
    assert repr(c) == "<BSpline degree=2, dimension=2, control_points=6, domain=[0, 3]>"
    assert not c.is_uniform and fs.BSpline.uniform(np.ones((7, 3))).is_uniform
    lo, hi = c.bounding_box()
    np.testing.assert_array_equal(lo, [0, 1]) and np.testing.assert_array_equal(hi, [10, 11])
    assert c.size() == pytest.approx(np.hypot(10, 10))


# --------------------------------------------------------------------------- edge cases
def test_degree_one_is_the_control_polygon():
    cp = np.array([[0.0, 0.0], [2.0, 1.0], [3.0, 3.0], [1.0, 4.0]])
    knots = np.array([0.0, 0.0, 1.0, 3.0, 4.0, 4.0])
    c = fs.BSpline(knots, cp, 1)
    t = np.linspace(0, 4, 41)
    want = np.c_[np.interp(t, [0, 1, 3, 4], cp[:, 0]), np.interp(t, [0, 1, 3, 4], cp[:, 1])]
    np.testing.assert_allclose(c.evaluate(t), want, atol=1e-14)
    # the first derivative is piecewise constant and right-continuous at the knots
    np.testing.assert_allclose(c.evaluate(np.array([0.5, 1.0, 2.0, 3.0, 4.0]), 1),
                               [[2, 1], [0.5, 1], [0.5, 1], [-2, 1], [-2, 1]], atol=1e-14)
    np.testing.assert_array_equal(c.evaluate(t, 2), 0.0)
    np.testing.assert_allclose(c.clamped().evaluate(t), want, atol=1e-14)


def test_interior_knot_of_multiplicity_degree_is_a_corner():
    k = 3
    knots = np.array([0, 0, 0, 0, 1, 1, 1, 2, 2, 2, 2], dtype=float)
    cp = np.array([[0, 0], [1, 1], [2, 1], [3, 0], [4, 2], [5, 2], [6, 0]], dtype=float)
    c = fs.BSpline(knots, cp, k)
    np.testing.assert_allclose(c.evaluate(1.0), cp[3], atol=1e-15)  # the curve passes through q_3
    eps = 1e-9
    left = c.evaluate(1.0 - eps, 1)
    right = c.evaluate(1.0, 1)
    np.testing.assert_allclose(left, 3 * (cp[3] - cp[2]), rtol=1e-6)
    np.testing.assert_allclose(right, 3 * (cp[4] - cp[3]), rtol=1e-12)  # right-continuous


def test_interior_knot_of_multiplicity_degree_plus_one_is_refused():
    # it would be a jump: two separate pieces with a gap, which arc length and deviation
    # would treat as one curve; multiplicity degree (a corner) is still a curve
    knots = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2], dtype=float)
    cp = np.array([[0, 0], [1, 1], [2, 0], [5, 5], [6, 6], [7, 5]], dtype=float)
    with pytest.raises(InvalidInputError, match=r"knots must repeat an interior value at most degree = 2 times .*; got 1\.0 3 times$"):
        fs.BSpline(knots, cp, 2)
    corner = fs.BSpline(np.array([0, 0, 0, 1, 1, 2, 2, 2], dtype=float), cp[:5], 2)
    np.testing.assert_allclose(corner.evaluate(1.0), cp[2])


def test_space_curve_helix_like_control_points():
    th = np.linspace(0, 3 * np.pi, 12)
    cp = np.c_[np.cos(th), np.sin(th), 0.2 * th]
    c = fs.BSpline.uniform(cp)
    t = np.linspace(*c.domain, 33)
    for nu in range(4):
        want = ref.paper_segment(cp, t, nu)
        assert np.abs(c.evaluate(t, nu) - want).max() <= 1e-12 * scale_of(want)


@settings(max_examples=30)
@given(curve=uniform_quintics(dims=(2, 3)))
def test_uniform_strategy_equals_paper(curve):
    t = np.linspace(*curve.domain, 17)
    for nu in (0, 1, 2):
        want = ref.paper_segment(curve.control_points, t, nu)
        assert np.abs(curve.evaluate(t, nu) - want).max() <= 1e-12 * scale_of(want)


@pytest.mark.parametrize("width", [1e-7, 1e-12, 1e-200])
def test_tiny_knot_spans_evaluate_exactly_without_warnings(width):
    # a first piece [0, width]: at 1e-200 its Taylor coefficients would be ~ 1e1000, so such
    # curves are evaluated by de Boor; all must agree with scipy and raise no warning
    rng = np.random.default_rng(12)
    k, n = 5, 10
    knots = np.r_[np.arange(-5.0, 1.0), width, np.arange(1.0, 10.0)]
    cp = rng.normal(size=(n, 2))
    with np.errstate(divide="raise", over="raise", invalid="raise"):
        c = fs.BSpline(knots, cp, k)
        t = np.r_[np.linspace(*c.domain, 41), width / 2, width]
        got = c.derivatives(t, 3)
        single = [c.evaluate(t, nu) for nu in range(4)]
    spl = scipy.interpolate.BSpline(knots, cp, k)
    for nu in range(4):
        want = spl(t, nu)
        assert np.abs(got[nu] - want).max() <= 1e-11 * scale_of(want)
        assert np.abs(single[nu] - want).max() <= 1e-11 * scale_of(want)


def test_derivatives_from_a_lowest_order():
    rng = np.random.default_rng(21)
    for knots in (np.arange(-5.0, 11.0), random_knots(rng, 10, 5, multiple=2), np.r_[np.arange(-5.0, 1.0), 1e-300, np.arange(1.0, 10.0)]):
        c = fs.BSpline(knots, rng.normal(size=(10, 3)), 5)
        t = np.linspace(*c.domain, 31)
        full = c._derivatives(t, 7)
        np.testing.assert_array_equal(c._derivatives(t, 7, 1), full[1:])
        np.testing.assert_array_equal(c._derivatives(t, 2, 2), full[2:3])


def test_reversed_keeps_the_domain_exactly():
    # (0.1 + 0.2) - 0.1 rounds to 0.20000000000000004: the ends are set, not recomputed
    knots = np.array([0.1, 0.1, 0.1, 0.15, 0.2, 0.2, 0.2])
    cp = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 2.0], [3.0, 0.0]])
    c = fs.BSpline(knots, cp, 2)
    r = c.reversed()
    assert r.domain == (0.1, 0.2)
    np.testing.assert_array_equal(r.knots[:3], 0.1)
    np.testing.assert_array_equal(r.knots[-3:], 0.2)
    assert np.all(np.diff(r.knots) >= 0)
    np.testing.assert_allclose(r.evaluate(np.array([0.1, 0.2])), cp[[3, 0]], atol=1e-15)
    np.testing.assert_allclose(r.evaluate(0.3 - 0.12), c.evaluate(0.12), atol=1e-13)
    r.evaluate(0.2)  # the end itself is inside the domain


def test_reference_oracles_agree_with_independent_numpy_and_scipy():
    # the oracles other test modules import are themselves checked against other routes
    rng = np.random.default_rng(30)
    a = rng.normal(size=(3, 7))
    b = rng.normal(size=(3, 2))
    np.testing.assert_allclose(ref.dense_min_norm(a, b), np.linalg.pinv(a) @ b, atol=1e-12)
    g = np.diag(rng.uniform(1, 2, 7))
    x = ref.dense_min_norm(a, b, metric=g)
    np.testing.assert_allclose(a @ x, b, atol=1e-12)
    tall = rng.normal(size=(9, 4))
    np.testing.assert_allclose(ref.dense_lstsq(tall, b.repeat(3, 0)), np.linalg.solve(tall.T @ tall, tall.T @ b.repeat(3, 0)), atol=1e-12)
    sq = tall[:4] + 4 * np.eye(4)
    np.testing.assert_allclose(sq @ ref.dense_solve(sq, b.repeat(2, 0)[:4]), b.repeat(2, 0)[:4], atol=1e-12)
    # Marsden's identity: a cubic polynomial on non-uniform knots, evaluated by scipy
    knots = random_knots(rng, 9, 4)
    coeffs = [[1.0, -2.0], [0.5, 0.0], [-1.0, 0.3], [0.25, 0.0], [0.0, 0.1]]  # degree-4 vector polynomial
    cp = ref.polynomial_control_points(knots, 4, coeffs)
    t = np.linspace(knots[4], knots[9], 17)
    want = sum(np.outer(t**j, c) for j, c in enumerate(coeffs))
    np.testing.assert_allclose(scipy.interpolate.BSpline(knots, cp, 4)(t), want, atol=1e-10 * np.abs(want).max())
    # collocation rows are the naive basis
    np.testing.assert_allclose(ref.collocation_matrix(knots, 4, t).sum(axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(ref.rotation(0.3, axis=[0, 0, 1])[:2, :2], ref.rotation(0.3), atol=1e-15)
