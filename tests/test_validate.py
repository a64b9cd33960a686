"""Bad input raises InvalidInputError (a ValueError) naming the rule and the actual value."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.interpolate

import fairspline as fs
from fairspline import _validate
from fairspline.errors import FairsplineError, InvalidInputError

CP = np.random.default_rng(0).normal(size=(7, 2))
KNOTS = np.arange(-5.0, 8.0)


def curve() -> fs.BSpline:
    return fs.BSpline(KNOTS, CP)


def with_row(row) -> np.ndarray:
    return np.r_[CP[:3], [row], CP[4:]]


BAD = [
    # control points
    ("nan control point", lambda: fs.BSpline.uniform(with_row([np.nan, 1.0])),
     r"control_points must be finite; got \[nan, 1\.0\] at index 3"),
    ("inf control point", lambda: fs.BSpline(KNOTS, with_row([1.0, np.inf])),
     r"control_points must be finite; got \[1\.0, inf\] at index 3"),
    ("-inf in 3D", lambda: fs.BSpline.uniform(np.c_[CP, np.r_[np.zeros(6), -np.inf]]),
     r"control_points must be finite; got \[.*-inf\] at index 6"),
    ("1-D control points", lambda: fs.BSpline.uniform(np.ones(7)),
     r"control_points must have shape \(n, 2\) or \(n, 3\) with n >= 6 for degree 5; got \(7,\)"),
    ("3-D array", lambda: fs.BSpline.uniform(np.ones((7, 2, 1))), r"must have shape .*; got \(7, 2, 1\)"),
    ("dimension 4", lambda: fs.BSpline.uniform(np.ones((7, 4))), r"shape \(n, 2\) or \(n, 3\).*; got \(7, 4\)"),
    ("dimension 1", lambda: fs.BSpline.uniform(np.ones((7, 1))), r"shape \(n, 2\) or \(n, 3\).*; got \(7, 1\)"),
    ("too few for quintic", lambda: fs.BSpline.uniform(np.ones((4, 2))),
     r"control_points must have shape \(n, 2\) or \(n, 3\) with n >= 6 for degree 5; got \(4, 2\)"),
    ("too few for cubic", lambda: fs.BSpline.uniform(np.ones((3, 2)), degree=3), r"with n >= 4 for degree 3; got \(3, 2\)"),
    ("ragged", lambda: fs.BSpline.uniform([[1, 2], [3]]), r"control_points must be an array of numbers; got \[\[1, 2\], \[3\]\]"),
    ("text", lambda: fs.BSpline.uniform("abc"), r"control_points must be an array of numbers; got 'abc'"),
    ("complex", lambda: fs.BSpline.uniform(CP + 1j), r"control_points must be real numbers; got complex values \(dtype complex128\)"),
    ("booleans", lambda: fs.BSpline.uniform(np.ones((7, 2), bool)), r"control_points must be an array of numbers; got booleans"),
    # knots
    ("decreasing knots", lambda: fs.BSpline(KNOTS[::-1], CP),
     r"knots must be non-decreasing; got knots\[0\] = 7\.0 > knots\[1\] = 6\.0"),
    ("one decreasing knot", lambda: fs.BSpline(np.r_[KNOTS[:6], 2.5, KNOTS[7:]], CP),
     r"knots must be non-decreasing; got knots\[6\] = 2\.5 > knots\[7\] = 2\.0"),
    ("wrong knot count", lambda: fs.BSpline(KNOTS[:-1], CP),
     r"knots must have len\(control_points\) \+ degree \+ 1 = 13 entries; got 12"),
    ("nan knot", lambda: fs.BSpline(np.r_[KNOTS[:-1], np.nan], CP), r"knots must be finite; got nan at index 12"),
    ("2-D knots", lambda: fs.BSpline(KNOTS[:, None], CP), r"knots must be one-dimensional; got shape \(13, 1\)"),
    ("empty domain", lambda: fs.BSpline(np.r_[np.zeros(8), np.ones(5)], CP),
     r"knots must give a non-empty domain, knots\[5\] < knots\[7\]; got 0\.0 and 0\.0"),
    ("multiplicity above degree + 1", lambda: fs.BSpline([0, 0, 0, 0, 1, 2, 3, 4, 4, 4], np.ones((7, 2)), 2),
     r"knots must repeat no value more than degree \+ 1 = 3 times; got 0\.0 4 times"),
    # degree and derivative order
    ("degree 0", lambda: fs.BSpline(KNOTS, CP, 0), r"degree must be >= 1; got 0"),
    ("degree 16", lambda: fs.BSpline(np.arange(35.0), np.zeros((18, 2)), 16),
     r"degree must be 1 to MAX_DEGREE = 15 \(the supported degrees\); got 16"),
    ("fractional degree", lambda: fs.BSpline(KNOTS, CP, 2.5), r"degree must be an integer; got 2\.5"),
    ("boolean degree", lambda: fs.BSpline(KNOTS, CP, True), r"degree must be an integer; got True"),
    ("text degree", lambda: fs.BSpline(KNOTS, CP, "5"), r"degree must be an integer; got '5'"),
    ("negative nu", lambda: curve().evaluate(0.5, -1), r"nu must be >= 0; got -1"),
    ("fractional nu", lambda: curve().evaluate(0.5, 1.5), r"nu must be an integer; got 1\.5"),
    ("text nu", lambda: curve().evaluate(0.5, "1"), r"nu must be an integer; got '1'"),
    ("negative nu_max", lambda: curve().derivatives(0.5, -2), r"nu_max must be >= 0; got -2"),
    ("hodograph above degree", lambda: curve().derivative(6), r"nu must be <= 5; got 6"),
    # parameters
    ("t beyond the end", lambda: curve().evaluate(3.0),
     r"t must lie in the domain \[0, 2\] \(pass extrapolate=True to extend the end pieces\); got 3\.0"),
    ("t before the start", lambda: curve().evaluate(np.array([0.0, 1.0, -0.5])), r"t must lie in the domain \[0, 2\].*; got -0\.5"),
    ("nan t", lambda: curve().evaluate(np.nan), r"t must be finite; got \[nan\]"),
    ("2-D t", lambda: curve().evaluate(np.ones((2, 2))), r"t must be a scalar or one-dimensional; got shape \(2, 2\)"),
    ("text t", lambda: curve().evaluate("a"), r"t must be a number or an array of numbers; got 'a'"),
    ("curvature outside", lambda: fs.curvature(curve(), 2.5), r"t must lie in the domain \[0, 2\].*; got 2\.5"),
    # knot insertion and copies
    ("insert outside", lambda: curve().insert_knot(5.0), r"x must lie in the domain \[0, 2\]; got 5\.0"),
    ("insert nan", lambda: curve().insert_knot(np.nan), r"x must be a finite number; got nan"),
    ("insert text", lambda: curve().insert_knot("a"), r"x must be a finite number; got 'a'"),
    ("insert too often", lambda: curve().insert_knot(1.0, 6), r"times must keep the multiplicity of 1\.0 <= 5; got 1 \+ 6"),
    ("insert negative times", lambda: curve().insert_knot(1.0, -1), r"times must be >= 0; got -1"),
    ("new control point count", lambda: curve().with_control_points(np.ones((8, 2))),
     r"control_points must keep the count 7; got 8"),
    ("new dimension", lambda: curve().with_control_points(np.ones((7, 3))), r"control_points must keep the dimension 2; got 3"),
    ("scipy spline of scalars", lambda: fs.BSpline.from_scipy(scipy.interpolate.BSpline(KNOTS, np.ones(7), 5)),
     r"control_points must have shape .*; got \(7,\)"),
    # geometry
    ("not a curve", lambda: fs.curvature("x", 0.5), r"curve must be a fairspline\.BSpline; got str"),
    ("radius limit zero", lambda: fs.radius_of_curvature(curve(), 0.5, limit=0), r"limit must be a finite number > 0; got 0"),
    ("profile samples", lambda: fs.profile(curve(), 1), r"samples must be >= 2; got 1"),
    ("arc tol nan", lambda: fs.ArcLength(curve(), tol=float("nan")), r"tol must be a finite number > 0; got nan"),
    ("stations", lambda: fs.ArcLength(curve()).equal_stations(1), r"m must be >= 2; got 1"),
]


@pytest.mark.parametrize("call,pattern", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_bad_input_raises_invalid_input_error(call, pattern):
    with pytest.raises(InvalidInputError, match=pattern) as info:
        call()
    assert isinstance(info.value, ValueError) and isinstance(info.value, FairsplineError)
    # every message states a rule and the actual value
    assert " must " in str(info.value) and "; got " in str(info.value)


def test_validators_return_fresh_float_copies():
    src = np.arange(6.0).reshape(3, 2)
    for out in (_validate.as_points(src, "p"), _validate.as_knots(src[:, 0], "k"), _validate.as_vector(src[0], "v")):
        assert out.dtype == np.float64 and not np.shares_memory(out, src)
    t, scalar = _validate.as_params(2, "t")
    assert scalar and t.tolist() == [2.0]
    t, scalar = _validate.as_params([1, 2], "t")
    assert not scalar and t.dtype == np.float64
    ints = _validate.as_points([[1, 2], [3, 4]], "p")
    assert ints.dtype == np.float64 and ints.tolist() == [[1.0, 2.0], [3.0, 4.0]]


def test_scalar_validators():
    assert _validate.as_int(np.int64(3), "k") == 3 and _validate.as_int(4.0, "k") == 4
    assert _validate.as_float(np.float32(0.5), "x") == 0.5 and _validate.as_float(2, "x") == 2.0
    assert _validate.as_positive_float(0, "w", allow_zero=True) == 0.0
    assert _validate.as_choice("chord", "parametrization", ("uniform", "chord")) == "chord"
    with pytest.raises(InvalidInputError, match=r"parametrization must be one of 'uniform', 'chord'; got 'cord'"):
        _validate.as_choice("cord", "parametrization", ("uniform", "chord"))
    with pytest.raises(InvalidInputError, match=r"w must be a finite number >= 0; got -1"):
        _validate.as_positive_float(-1, "w", allow_zero=True)
    with pytest.raises(InvalidInputError, match=r"w must be a number; got True"):
        _validate.as_positive_float(True, "w")
    with pytest.raises(InvalidInputError, match=r"x must be a finite number; got True"):
        _validate.as_float(True, "x")
    with pytest.raises(InvalidInputError, match=r"k must be <= 3; got 4"):
        _validate.as_int(4, "k", maximum=3)
    with pytest.raises(InvalidInputError, match=r"d must be a vector of length 2; got shape \(3,\)"):
        _validate.as_vector([1, 2, 3], "d", dim=2)
    with pytest.raises(InvalidInputError, match=r"d must be non-zero; got \[0\.0, 0\.0\]"):
        _validate.as_vector([0, 0], "d", nonzero=True)
    with pytest.raises(InvalidInputError, match=r"d must be finite; got \[1\.0, nan\]"):
        _validate.as_vector([1, np.nan], "d")
    long = [[1, 2]] * 50 + [[3]]
    with pytest.raises(InvalidInputError, match=r"must be an array of numbers; got \[\[1, 2\], .*\.\.\.$"):
        _validate.as_points(long, "p")  # long values are shortened in messages


def test_values_just_inside_the_domain_are_not_errors():
    c = curve()
    np.testing.assert_array_equal(c.evaluate(2.0 + 1e-13), c.evaluate(2.0))
    assert c.evaluate(-1.0, extrapolate=True).shape == (2,)


def test_check_curve_is_the_one_curve_check_of_the_package():
    c = curve()
    assert _validate.check_curve(c) is c
    with pytest.raises(InvalidInputError, match=r"^curve must be a fairspline\.BSpline; got BSpline$"):
        _validate.check_curve(c.to_scipy())  # scipy's BSpline: the same class name, not ours
    with pytest.raises(InvalidInputError, match=r"^original must be a fairspline\.BSpline; got list$"):
        _validate.check_curve([[0.0, 0.0]], "original")
    space = fs.BSpline(KNOTS, np.c_[CP, CP[:, 0]])
    with pytest.raises(InvalidInputError, match=r"^curve must be planar \(dimension 2\) for a test; got dimension 3$"):
        _validate.check_curve(space, planar=" for a test")
    with pytest.raises(InvalidInputError, match=r"^curve must have degree >= 6 \(why\); got degree 5$"):
        _validate.check_curve(c, min_degree=6, degree_reason=" (why)")
    # the public entry points refuse through it with the same words
    for call in (lambda x: fs.curvature(x, 0.0), fs.analyze, lambda x: fs.fair(x, tolerance=1.0)):
        with pytest.raises(InvalidInputError, match=r"^curve must be a fairspline\.BSpline; got str$"):
            call("curve.json")
