"""Independent oracles for fairspline's tests.

Nothing here imports fairspline: every function is an independent way to get an answer that
fairspline computes differently, so a test comparing the two can fail.  Other test modules may
import from here; keep the functions general, slow and obviously correct.

- :func:`cox_de_boor` / :func:`naive_basis` / :func:`naive_evaluate`: the de Boor–Cox
  recursion of paper Eq. (2) with the rule 0/0 = 0, scalar by scalar, plus the textbook
  derivative recursion.  The right end of the domain is closed (the last non-empty span owns
  it), which is the convention of every CAD system and of fairspline.
- :func:`paper_basis` / :func:`paper_segment`: the closed-form segment basis of the paper's
  uniform quintic, Eqs. (3)–(7), typed in from the paper.
- :func:`collocation_matrix`, :func:`dense_solve`, :func:`dense_lstsq`, :func:`dense_min_norm`:
  dense linear algebra for systems other modules solve banded or by rank.
- :func:`polynomial_control_points`: control points that represent a polynomial exactly
  (blossoming / Marsden's identity), e.g. the parabola y = x**2 as a quintic.
- :func:`quad_arc_length`, :func:`parabola_arc_length`: arc length by adaptive quadrature
  (scipy.integrate.quad, split at the knots) and in closed form.
- :func:`hausdorff`: the distance between two curves, both ways.  Its one home is the bench's
  independent deviation measure, ``bench/corpus.py`` (scipy evaluation through
  ``BSpline.to_scipy``, a k-d tree, golden-section search and Newton steps; none of
  fairspline's closest-point code), which the bench needs without the tests; here it is only
  sampled more densely.  :func:`polyline_distances` stays for points against a curve.
"""

from __future__ import annotations

import itertools
import math
from typing import Callable

import numpy as np
import scipy.integrate
import scipy.interpolate

__all__ = [
    "cox_de_boor",
    "naive_basis",
    "naive_basis_derivative",
    "naive_evaluate",
    "paper_basis",
    "paper_segment",
    "PAPER_BASIS_EQUATIONS",
    "collocation_matrix",
    "dense_solve",
    "dense_lstsq",
    "dense_min_norm",
    "polynomial_control_points",
    "scipy_spline",
    "quad_arc_length",
    "parabola_arc_length",
    "rotation",
]


# --------------------------------------------------------------------------- Cox–de Boor (Eq. 2)
def _div(num: float, den: float) -> float:
    """num / den with the paper's rule 0/0 = 0 (den == 0 only happens with num == 0 here)."""
    return 0.0 if den == 0.0 else num / den


def _order_one(knots: np.ndarray, i: int, t: float, closed_end: float | None) -> float:
    """N_{i,1} of Eq. (2): 1 on [t_i, t_{i+1}); the span ending at ``closed_end`` also owns it."""
    lo, hi = knots[i], knots[i + 1]
    if closed_end is not None and t == closed_end:
        # the domain end belongs to the last non-empty span inside the domain only
        return 1.0 if lo < hi == closed_end else 0.0
    return 1.0 if lo <= t < hi else 0.0


def cox_de_boor(knots, i: int, degree: int, t: float, *, closed_end: float | None = None) -> float:
    """B-spline basis N_{i,degree}(t) by the plain recursion of paper Eq. (2) (order M = degree + 1).

    ``closed_end``: the domain's right end b; at t == b the last span of positive length that
    ends at b counts as containing t (otherwise every basis function would vanish there).
    """
    knots = np.asarray(knots, dtype=float)
    if degree == 0:
        return _order_one(knots, i, t, closed_end)
    a = _div(t - knots[i], knots[i + degree] - knots[i])
    b = _div(knots[i + degree + 1] - t, knots[i + degree + 1] - knots[i + 1])
    left = cox_de_boor(knots, i, degree - 1, t, closed_end=closed_end) if a != 0.0 else 0.0
    right = cox_de_boor(knots, i + 1, degree - 1, t, closed_end=closed_end) if b != 0.0 else 0.0
    return a * left + b * right


def naive_basis_derivative(knots, i: int, degree: int, t: float, nu: int, *, closed_end=None) -> float:
    """nu-th derivative of N_{i,degree} at t by the textbook recursion (0/0 = 0).

    N'_{i,p} = p N_{i,p-1} / (t_{i+p} - t_i) - p N_{i+1,p-1} / (t_{i+p+1} - t_{i+1}).
    """
    knots = np.asarray(knots, dtype=float)
    if nu == 0:
        return cox_de_boor(knots, i, degree, t, closed_end=closed_end)
    if degree == 0:
        return 0.0
    p = degree
    d1 = knots[i + p] - knots[i]
    d2 = knots[i + p + 1] - knots[i + 1]
    left = p / d1 * naive_basis_derivative(knots, i, p - 1, t, nu - 1, closed_end=closed_end) if d1 else 0.0
    right = p / d2 * naive_basis_derivative(knots, i + 1, p - 1, t, nu - 1, closed_end=closed_end) if d2 else 0.0
    return left - right


def naive_basis(knots, degree: int, t: float, nu: int = 0) -> np.ndarray:
    """All N_{i,degree}^{(nu)}(t), i = 0 ... len(knots) - degree - 2, right domain end closed."""
    knots = np.asarray(knots, dtype=float)
    n = len(knots) - degree - 1
    b = knots[n]
    return np.array([naive_basis_derivative(knots, i, degree, float(t), nu, closed_end=b) for i in range(n)])


def naive_evaluate(knots, control_points, degree: int, t, nu: int = 0) -> np.ndarray:
    """sum_i N_{i,degree}^{(nu)}(t) q_i (Eq. 1) for a scalar or 1-D t: shape (d,) or (m, d)."""
    cp = np.asarray(control_points, dtype=float)
    ts = np.atleast_1d(np.asarray(t, dtype=float))
    out = np.array([naive_basis(knots, degree, x, nu) @ cp for x in ts])
    return out[0] if np.ndim(t) == 0 else out


# --------------------------------------------------------------------------- Eqs. (3)–(7)
# Coefficients of u**5, u**4, ..., u**0 for the basis of q_0 ... q_5 on one segment of the
# uniform quintic (knots -5 ... 6, u in [0, 1]), each equation with its common factor.
PAPER_BASIS_EQUATIONS: dict[int, tuple[float, list[list[float]]]] = {
    0: (  # Eq. (3): R(u) = 1/120 {...}
        1 / 120,
        [
            [-1, 5, -10, 10, -5, 1],  # (1 - u)^5
            [5, -20, 20, 20, -50, 26],
            [-10, 30, 0, -60, 0, 66],
            [10, -20, -20, 20, 50, 26],
            [-5, 5, 10, 10, 5, 1],
            [1, 0, 0, 0, 0, 0],
        ],
    ),
    1: (  # Eq. (4): dR/du = 1/24 {...}
        1 / 24,
        [
            [0, -1, 4, -6, 4, -1],  # -(1 - u)^4
            [0, 5, -16, 12, 8, -10],
            [0, -10, 24, 0, -24, 0],
            [0, 10, -16, -12, 8, 10],
            [0, -5, 4, 6, 4, 1],
            [0, 1, 0, 0, 0, 0],
        ],
    ),
    2: (  # Eq. (5): d2R/du2 = 1/6 {...}
        1 / 6,
        [
            [0, 0, -1, 3, -3, 1],  # (1 - u)^3
            [0, 0, 5, -12, 6, 2],
            [0, 0, -10, 18, 0, -6],
            [0, 0, 10, -12, -6, 2],
            [0, 0, -5, 3, 3, 1],
            [0, 0, 1, 0, 0, 0],
        ],
    ),
    3: (  # Eq. (6): d3R/du3 = 1/2 {...}
        1 / 2,
        [
            [0, 0, 0, -1, 2, -1],  # -(1 - u)^2
            [0, 0, 0, 5, -8, 2],
            [0, 0, 0, -10, 12, 0],
            [0, 0, 0, 10, -8, -2],
            [0, 0, 0, -5, 2, 1],
            [0, 0, 0, 1, 0, 0],
        ],
    ),
    4: (  # Eq. (7): d4R/du4 = {...}
        1.0,
        [
            [0, 0, 0, 0, -1, 1],  # (1 - u)
            [0, 0, 0, 0, 5, -4],
            [0, 0, 0, 0, -10, 6],
            [0, 0, 0, 0, 10, -4],
            [0, 0, 0, 0, -5, 1],
            [0, 0, 0, 0, 1, 0],
        ],
    ),
}


def paper_basis(u, nu: int = 0) -> np.ndarray:
    """The six segment basis polynomials of Eqs. (3)–(7) (derivative order nu = 0 ... 4) at u.

    Returns shape (m, 6) for 1-D u (or (6,) for scalar u): column r multiplies q_{j+r} on
    segment j, with u = t - j.
    """
    factor, rows = PAPER_BASIS_EQUATIONS[nu]
    uu = np.atleast_1d(np.asarray(u, dtype=float))
    out = np.stack([factor * np.polyval(np.array(r, dtype=float), uu) for r in rows], axis=-1)
    return out[0] if np.ndim(u) == 0 else out


def paper_segment(control_points, t, nu: int = 0) -> np.ndarray:
    """The paper's uniform quintic R^(nu)(t) on domain [0, n] via Eqs. (3)–(7) (nu <= 4).

    Segment j = floor(t) (the last segment owns t = n) uses q_j ... q_{j+5}.
    """
    cp = np.asarray(control_points, dtype=float)
    n = cp.shape[0] - 5
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    j = np.clip(np.floor(tt).astype(int), 0, n - 1)
    basis = paper_basis(tt - j, nu)
    out = np.einsum("mr,mrd->md", basis, cp[j[:, None] + np.arange(6)])
    return out[0] if np.ndim(t) == 0 else out


# --------------------------------------------------------------------------- dense linear algebra
def collocation_matrix(knots, degree: int, t, nu: int = 0) -> np.ndarray:
    """Dense matrix A[j, i] = N_{i,degree}^{(nu)}(t_j) from the naive recursion."""
    return np.array([naive_basis(knots, degree, x, nu) for x in np.atleast_1d(t)])


def dense_solve(a, b) -> np.ndarray:
    """Solution of a square system by LU (numpy.linalg.solve); raises on a singular matrix."""
    return np.linalg.solve(np.asarray(a, dtype=float), np.asarray(b, dtype=float))


def dense_lstsq(a, b) -> np.ndarray:
    """Least-squares solution of an over-determined system (numpy.linalg.lstsq, SVD)."""
    return np.linalg.lstsq(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rcond=None)[0]


def dense_min_norm(a, b, metric=None) -> np.ndarray:
    """Minimizer of x^T G x subject to A x = b (G = metric, identity by default).

    The Lagrange (KKT) system [[2G, A^T], [A, 0]] [x, lambda] = [0, b], solved densely: the
    under-determined case of paper §3.2 with an auxiliary function x^T G x.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n = a.shape[1]
    g = np.eye(n) if metric is None else np.asarray(metric, dtype=float)
    kkt = np.block([[2 * g, a.T], [a, np.zeros((a.shape[0], a.shape[0]))]])
    rhs = np.concatenate([np.zeros((n,) + b.shape[1:]), b])
    return np.linalg.solve(kkt, rhs)[:n]


# --------------------------------------------------------------------------- exact polynomials
def _elementary_symmetric(values, j: int) -> float:
    return float(sum(math.prod(c) for c in itertools.combinations(values, j))) if j else 1.0


def polynomial_control_points(knots, degree: int, coefficients) -> np.ndarray:
    """Control points c_i with sum_i N_{i,degree}(t) c_i = sum_j a_j t**j exactly (Marsden).

    The blossom of t**j evaluated at the knots t_{i+1} ... t_{i+degree} is the elementary
    symmetric polynomial e_j of those knots divided by binomial(degree, j).

    Parameters
    ----------
    coefficients : sequence of float or of arrays
        a_0, a_1, ... (increasing powers, at most degree + 1 of them); arrays give vector
        polynomials, e.g. ``[[0, 0], [1, 0], [0, 1]]`` for the parabola (t, t**2).
    """
    knots = np.asarray(knots, dtype=float)
    a = np.asarray(coefficients, dtype=float)
    if a.shape[0] > degree + 1:
        raise ValueError("a polynomial of degree > degree is not a spline of that degree")
    n = len(knots) - degree - 1
    rows = []
    for i in range(n):
        inner = knots[i + 1 : i + degree + 1]
        w = [_elementary_symmetric(inner, j) / math.comb(degree, j) for j in range(a.shape[0])]
        rows.append(np.tensordot(np.array(w), a, axes=1))
    return np.array(rows)


# --------------------------------------------------------------------------- arc length
def scipy_spline(knots, control_points, degree: int) -> scipy.interpolate.BSpline:
    """The curve as a scipy.interpolate.BSpline built directly from the raw arrays."""
    return scipy.interpolate.BSpline(
        np.asarray(knots, dtype=float), np.asarray(control_points, dtype=float), int(degree), extrapolate=False
    )


def quad_arc_length(knots, control_points, degree: int, t0: float | None = None, t1: float | None = None,
                    *, epsrel: float = 1e-13, extra_breaks=()) -> float:
    """∫ |R'(t)| dt by scipy.integrate.quad on every knot span (and ``extra_breaks``) separately.

    The speed is evaluated by scipy's own B-spline derivative, so nothing of fairspline is used.
    """
    knots = np.asarray(knots, dtype=float)
    n = len(knots) - degree - 1
    a, b = knots[degree], knots[n]
    t0 = a if t0 is None else float(t0)
    t1 = b if t1 is None else float(t1)
    d1 = scipy_spline(knots, control_points, degree).derivative(1)
    d1.extrapolate = True  # only to evaluate exactly at the domain ends

    def speed(x: float) -> float:
        v = d1(x)
        return float(np.sqrt(v @ v))

    cuts = np.unique(np.concatenate([[t0, t1], knots[(knots > t0) & (knots < t1)], np.asarray(extra_breaks, float)]))
    cuts = cuts[(cuts >= t0) & (cuts <= t1)]
    total = 0.0
    for lo, hi in zip(cuts[:-1], cuts[1:]):
        val, _err = scipy.integrate.quad(speed, lo, hi, epsabs=0.0, epsrel=epsrel, limit=400)
        total += val
    return total


def parabola_arc_length(x0: float, x1: float) -> float:
    """Arc length of y = x**2 from x0 to x1: [x sqrt(1 + 4x^2) / 2 + asinh(2x) / 4]."""
    f: Callable[[float], float] = lambda x: x * math.sqrt(1 + 4 * x * x) / 2 + math.asinh(2 * x) / 4
    return f(x1) - f(x0)


def rotation(theta: float, axis=None) -> np.ndarray:
    """A 2×2 rotation by theta, or a 3×3 rotation by theta about ``axis`` (Rodrigues)."""
    c, s = math.cos(theta), math.sin(theta)
    if axis is None:
        return np.array([[c, -s], [s, c]])
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def polyline_distances(points, poly) -> np.ndarray:
    """Distance from each point to the polyline ``poly``: nearest vertex (k-d tree), then the
    projection onto the two segments at that vertex.  For a polyline densely sampled from a
    curve this is the point-to-curve distance to O(h² κ).
    """
    from scipy.spatial import cKDTree

    points, poly = np.asarray(points, float), np.asarray(poly, float)
    _, j = cKDTree(poly).query(points)
    best = np.linalg.norm(points - poly[j], axis=1)
    for a_idx, b_idx in ((j - 1, j), (j, j + 1)):
        ok = (a_idx >= 0) & (b_idx < len(poly))
        a, b = poly[np.clip(a_idx, 0, len(poly) - 1)], poly[np.clip(b_idx, 0, len(poly) - 1)]
        ab = b - a
        den = np.einsum("ij,ij->i", ab, ab)
        u = np.clip(np.einsum("ij,ij->i", points - a, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
        d = np.linalg.norm(points - (a + u[:, None] * ab), axis=1)
        best = np.where(ok, np.minimum(best, d), best)
    return best


def _bench_corpus():
    """``bench/corpus.py`` as the module ``corpus`` (as tests/test_corpus.py loads it)."""
    import importlib.util
    import sys
    from pathlib import Path

    if "corpus" not in sys.modules:
        spec = importlib.util.spec_from_file_location("corpus", Path(__file__).resolve().parent.parent / "bench" / "corpus.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules["corpus"] = module  # its dataclasses look their module up there
        spec.loader.exec_module(module)
    return sys.modules["corpus"]


def hausdorff(c1, c2, per_span: int = 300) -> float:
    """Hausdorff distance between two curves: ``per_span`` samples per knot span of each, and
    every sample's distance to the other curve (``bench/corpus.py: hausdorff``)."""
    return _bench_corpus().hausdorff(c1, c2, per_segment=per_span)
