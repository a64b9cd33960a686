"""Hypothesis strategies for fairspline tests: knot vectors, control points, curves, parameters.

Generated data stays in well-scaled ranges (coordinates of order 1–10, knot spans not far
below 1e-2 of the domain) so that properties can be asserted to tight relative tolerances;
degenerate inputs belong in explicit example tests, not in random draws.
"""

from __future__ import annotations

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

import fairspline as fs

__all__ = ["coordinates", "control_points", "knot_vectors", "bsplines", "uniform_quintics", "params_in"]

coordinates = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False, width=64)


@st.composite
def control_points(draw, n: int, dim: int = 2) -> np.ndarray:
    """An (n, dim) array of control points: a random walk, so neighbours are distinct."""
    steps = draw(st.lists(st.lists(coordinates, min_size=dim, max_size=dim), min_size=n, max_size=n))
    pts = np.cumsum(np.asarray(steps, dtype=float) * 0.3, axis=0)
    return pts


@st.composite
def knot_vectors(draw, n_control_points: int, degree: int, *, max_multiplicity: int | None = None,
                 clamped: bool | None = None) -> np.ndarray:
    """A non-decreasing knot vector of length N + degree + 1 with a non-empty domain.

    Interior knots may repeat up to ``max_multiplicity`` (default and at most: the degree); ends are
    clamped (multiplicity degree + 1) when ``clamped`` is True, floating when False, and
    either when None.
    """
    k = degree
    n = n_control_points
    mult_cap = k if max_multiplicity is None else min(max_multiplicity, k)  # above k: separate pieces, refused
    n_inner = n - k - 1  # interior knots strictly inside the domain
    gaps = draw(st.lists(st.floats(min_value=0.05, max_value=1.0), min_size=n_inner + 1, max_size=n_inner + 1))
    inner = np.cumsum(gaps)[:-1]
    total = float(np.sum(gaps))
    # repeat some interior knots (merging neighbours), never beyond the cap
    if n_inner > 0:
        merges = draw(st.lists(st.integers(0, n_inner - 1), max_size=min(3, n_inner)))
        for m in merges:
            run = draw(st.integers(1, mult_cap))
            stop = min(m + run, n_inner)
            inner[m:stop] = inner[m]
    inner = np.sort(inner)
    do_clamp = draw(st.booleans()) if clamped is None else clamped
    if do_clamp:
        left = np.zeros(k + 1)
        right = np.full(k + 1, total)
    else:
        lg = draw(st.lists(st.floats(min_value=0.05, max_value=1.0), min_size=k, max_size=k))
        rg = draw(st.lists(st.floats(min_value=0.05, max_value=1.0), min_size=k, max_size=k))
        left = np.concatenate([-np.cumsum(lg)[::-1], [0.0]])
        right = np.concatenate([[total], total + np.cumsum(rg)])
    offset = draw(st.floats(min_value=-5.0, max_value=5.0))
    knots = np.concatenate([left, inner, right]) + offset
    # overlapping merges can pile up more than the cap; such draws are discarded
    _, counts = np.unique(inner, return_counts=True)
    assume(counts.size == 0 or counts.max() <= mult_cap)
    return knots


@st.composite
def bsplines(draw, degrees=range(2, 8), dims=(2, 3), min_extra: int = 0, max_extra: int = 6,
             max_multiplicity: int | None = None, clamped: bool | None = None) -> "fs.BSpline":
    """A general B-spline: degree in ``degrees``, dimension in ``dims``, non-uniform knots."""
    degree = draw(st.sampled_from(list(degrees)))
    dim = draw(st.sampled_from(list(dims)))
    n = degree + 1 + draw(st.integers(min_extra, max_extra))
    knots = draw(knot_vectors(n, degree, max_multiplicity=max_multiplicity, clamped=clamped))
    cp = draw(control_points(n, dim))
    return fs.BSpline(knots, cp, degree)


@st.composite
def uniform_quintics(draw, dims=(2,), min_segments: int = 1, max_segments: int = 6) -> "fs.BSpline":
    """The paper's curve: ``BSpline.uniform`` on n + 5 random-walk control points."""
    dim = draw(st.sampled_from(list(dims)))
    n = draw(st.integers(min_segments, max_segments))
    return fs.BSpline.uniform(draw(control_points(n + 5, dim)))


@st.composite
def params_in(draw, curve: "fs.BSpline", min_size: int = 1, max_size: int = 20) -> np.ndarray:
    """Parameters in the curve's domain, ends and knots included with some probability."""
    a, b = curve.domain
    fr = draw(st.lists(st.floats(min_value=0.0, max_value=1.0), min_size=min_size, max_size=max_size))
    t = a + (b - a) * np.asarray(fr, dtype=float)
    return np.clip(t, a, b)
