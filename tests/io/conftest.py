"""Curves shared by the CAD interchange tests: the paper's uniform quintic, non-uniform
cubics and quintics, planar and spatial, and a wiggly curve for the SVG error bound."""

import numpy as np
import pytest

from fairspline import BSpline


def _paper_quintic():
    rng = np.random.default_rng(6)
    pts = np.c_[np.linspace(0, 40, 14), 6 * np.sin(np.linspace(0, 5, 14)) + rng.normal(scale=0.4, size=14)]
    return BSpline.uniform(pts)


def _nonuniform(degree, dim, seed):
    rng = np.random.default_rng(seed)
    n = degree + 8
    inner = np.sort(rng.uniform(0.3, 9.7, n - degree - 1))
    inner[3] = inner[2]  # a double interior knot
    knots = np.r_[np.sort(rng.uniform(-2, 0.3, degree + 1)), inner, np.sort(rng.uniform(9.7, 12, degree + 1))]
    cp = np.cumsum(rng.normal(size=(n, dim)), axis=0) * 7.3 + 100.0
    return BSpline(knots, cp, degree)


def _c0_cubic():
    """A cubic with a knot of multiplicity 3 (a C0 corner): OCCT's IGES reader splits such
    curves unless told to read B-splines as they are."""
    rng = np.random.default_rng(14)
    knots = np.r_[np.zeros(4), 1.0, 2.5, 2.5, 2.5, 3.0, 4.5, np.full(4, 6.0)]
    return BSpline(knots, rng.normal(size=(len(knots) - 4, 2)) * 4.0, 3)


CURVES = {
    "c0-cubic-2d": _c0_cubic,
    "paper-quintic-2d": _paper_quintic,
    "nonuniform-quintic-3d": lambda: _nonuniform(5, 3, 11),
    "nonuniform-cubic-2d": lambda: _nonuniform(3, 2, 12),
    "nonuniform-degree7-3d": lambda: _nonuniform(7, 3, 13),
}


@pytest.fixture(params=sorted(CURVES), ids=sorted(CURVES))
def any_curve(request):
    return CURVES[request.param]()


@pytest.fixture
def paper_curve():
    return _paper_quintic()


@pytest.fixture
def wiggly_curve():
    """40 segments of a quintic through a noisy sine: many curvature extrema and inflections."""
    rng = np.random.default_rng(21)
    x = np.linspace(0, 10, 45)
    y = np.sin(3 * x) + 0.3 * np.sin(11 * x) + rng.normal(scale=0.05, size=x.size)
    return BSpline.uniform(np.c_[x, y])



@pytest.fixture
def damage_file():
    """``damage_file(bad, good_bytes, damage)`` writes a broken copy of ``good_bytes`` to ``bad``
    (empty, truncated, garbage, binary); returns False for "no-curve" — a valid file with no curve
    in it — which each format's test writes with that format's own library."""

    def write(bad, good: bytes, damage: str) -> bool:
        if damage == "empty":
            bad.write_bytes(b"")
        elif damage == "truncated":
            bad.write_bytes(good[: len(good) // 2])
        elif damage == "garbage":
            bad.write_text("this is not a CAD file\n" * 30)
        elif damage == "binary":
            bad.write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 8)
        else:
            return False
        return True

    return write
