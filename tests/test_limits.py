"""Limits that hold on every path: degree, knot multiplicity (connected curves), samples,
control points and max_iterations, each checked at the entry point with one rule and one message."""

from __future__ import annotations

import numpy as np
import pytest

import fairspline as fs
from fairspline import BSpline, _backend
from fairspline.errors import FormatError, InvalidInputError


def _wave(n: int = 12) -> BSpline:
    x = np.arange(float(n))
    return BSpline.uniform(np.c_[x, np.sin(x)])


# ---------------------------------------------------------------------- degree
@pytest.mark.parametrize("backend", ["rust", "numpy"] if _backend.core is not None else ["numpy"])
@pytest.mark.parametrize("degree", [16, 25, 40])
def test_degree_above_the_supported_range_is_refused_at_construction(backend, degree):
    rng = np.random.default_rng(0)
    cp = rng.random((degree + 12, 2))
    with _backend.use(backend):
        with pytest.raises(InvalidInputError, match=rf"degree must be 1 to MAX_DEGREE = 15 .*; got {degree}$"):
            BSpline.uniform(cp, degree=degree)
        knots = np.arange(float(cp.shape[0] + degree + 1))
        with pytest.raises(InvalidInputError, match=rf"degree must be 1 to MAX_DEGREE = 15 .*; got {degree}$"):
            BSpline(knots, cp, degree)


@pytest.mark.parametrize("backend", ["rust", "numpy"] if _backend.core is not None else ["numpy"])
def test_highest_supported_degree_computes_on_both_backends(backend):
    from fairspline.bspline import MAX_DEGREE

    cp = np.random.default_rng(0).random((MAX_DEGREE + 12, 2))
    with _backend.use(backend):
        a = fs.analyze(BSpline.uniform(cp, degree=MAX_DEGREE))
    assert np.isfinite(a.perimeter)


def test_degree_zero_is_refused():
    with pytest.raises(InvalidInputError, match=r"degree must be >= 1; got 0$"):
        BSpline(np.arange(4.0), np.zeros((3, 2)), 0)


def test_json_reader_refuses_the_same_degrees():
    from fairspline.bspline import MAX_DEGREE
    from fairspline.io import json_

    assert json_.MAX_DEGREE == MAX_DEGREE == 15
    with pytest.raises(FormatError, match="degree must be at most 15; got 16"):
        json_.check_curve_numbers(np.arange(40.0), np.zeros((23, 2)), 16)
