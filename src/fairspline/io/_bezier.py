"""Cubic Bézier approximation of a B-spline with a certified maximum error.

Every polynomial piece of the curve (a non-empty knot span) is put in Bernstein form of its
own degree p.  Each piece -- or half, quarter, ... of one -- is replaced by the cubic Hermite
interpolant of its end points and end derivatives, and the error polynomial
e(u) = R(u) - B(u) (degree max(p, 3)) is written in Bernstein form too.  By the convex-hull
property of the Bernstein basis, ``|e(u)| <= max_i |e_i|`` for every u in [0, 1]: this
bound is the certificate.  Pieces whose bound exceeds the tolerance are halved (de Casteljau,
exact) until every bound is below it.  Because the bound holds for *parametric* distance
|R(u) - B(u)|, it also bounds the distance from every curve point to the Bézier path and
from every path point to the curve (a two-sided Hausdorff bound).  Cubic (and lower degree)
pieces are reproduced exactly.  The bound is computed in floating point, so tolerances
below ~1e-12 of the curve's size cannot be certified and are refused.
"""

from __future__ import annotations

from math import comb
from typing import Any

import numpy as np

from .._validate import as_positive_float
from ..bspline import BSpline
from ..errors import InvalidInputError

__all__ = ["to_cubic_beziers", "cubic_beziers_with_bound", "bernstein_pieces", "evaluate_beziers", "MAX_HALVINGS"]

#: Each halving divides a quartic-or-higher error by about 16; 40 halvings reach 1e-48 of
#: the piece's own error, far below rounding, so hitting this cap means "not certifiable".
MAX_HALVINGS = 40


def _bernstein_matrix(u: np.ndarray, p: int) -> np.ndarray:
    """B[j, i] = C(p, i) u_j^i (1 - u_j)^(p - i)."""
    i = np.arange(p + 1)
    c = np.array([comb(p, k) for k in i], dtype=float)
    return c * u[:, None] ** i * (1.0 - u[:, None]) ** (p - i)


def bernstein_pieces(curve: BSpline) -> np.ndarray:
    """Bernstein control points of every polynomial piece, shape (pieces, degree + 1, d).

    Each piece is sampled at degree + 1 Chebyshev points strictly inside its span (so no
    breakpoint ambiguity) and the Bernstein coefficients are solved for exactly.
    """
    p = curve.degree
    bp = curve.breakpoints
    a, b = bp[:-1], bp[1:]
    # Chebyshev nodes of the first kind on (0, 1): well conditioned for the Bernstein solve.
    u = 0.5 - 0.5 * np.cos((2 * np.arange(p + 1) + 1) * np.pi / (2 * (p + 1)))
    t = a[:, None] + (b - a)[:, None] * u[None, :]
    vals = curve._evaluate(t.ravel()).reshape(len(a), p + 1, curve.dimension)
    inv = np.linalg.inv(_bernstein_matrix(u, p))
    return np.einsum("ij,kjd->kid", inv, vals)


def _elevate(ctrl: np.ndarray, q: int) -> np.ndarray:
    """Degree-elevate Bernstein control points (k, p + 1, d) to degree q >= p (exact).

    One step: c'_0 = c_0, c'_{p+1} = c_p, c'_i = (i c_{i-1} + (p + 1 - i) c_i) / (p + 1).
    """
    p = ctrl.shape[1] - 1
    while p < q:
        i = np.arange(1, p + 1)[None, :, None]
        inner = (i * ctrl[:, :-1] + (p + 1 - i) * ctrl[:, 1:]) / (p + 1)
        ctrl = np.concatenate([ctrl[:, :1], inner, ctrl[:, -1:]], axis=1)
        p += 1
    return ctrl


def _hermite_cubic(ctrl: np.ndarray) -> np.ndarray:
    """Cubic with the same end points and end derivatives as each Bernstein piece."""
    p = ctrl.shape[1] - 1
    s = p / 3.0
    c0, cp = ctrl[:, 0], ctrl[:, -1]
    c1 = c0 + s * (ctrl[:, 1] - c0)
    c2 = cp - s * (cp - ctrl[:, -2])
    return np.stack([c0, c1, c2, cp], axis=1)


def _split(ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """de Casteljau at u = 1/2: left and right halves, each (k, p + 1, d)."""
    p = ctrl.shape[1] - 1
    left = [ctrl[:, 0]]
    right = [ctrl[:, -1]]
    work = ctrl
    for _ in range(p):
        work = 0.5 * (work[:, :-1] + work[:, 1:])
        left.append(work[:, 0])
        right.append(work[:, -1])
    return np.stack(left, axis=1), np.stack(right[::-1], axis=1)


def _bounds(ctrl: np.ndarray, cubics: np.ndarray) -> np.ndarray:
    q = max(ctrl.shape[1] - 1, 3)
    err = _elevate(ctrl, q) - _elevate(cubics, q)
    return np.sqrt(np.einsum("kid,kid->ki", err, err)).max(axis=1)


def cubic_beziers_with_bound(curve: BSpline, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Like :func:`to_cubic_beziers`, also returning each piece's certified error bound."""
    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline BSpline; got {type(curve).__name__}")
    tol = as_positive_float(tolerance, "tolerance")
    floor = 1e-12 * max(curve.size(), np.abs(curve.control_points).max(), np.finfo(float).tiny)
    if tol < floor:
        raise InvalidInputError(f"tolerance must be >= 1e-12 of the curve's size ({floor:.3g}); got {tol!r}")
    ctrl = bernstein_pieces(curve)
    if ctrl.shape[1] < 4:
        ctrl = _elevate(ctrl, 3)
    for _ in range(MAX_HALVINGS + 1):
        cubics = _hermite_cubic(ctrl)
        bound = _bounds(ctrl, cubics)
        bad = bound > tol
        if not bad.any():
            # Neighbouring polynomial pieces were fitted separately, so their shared end points
            # agree only to rounding (~1e-15 of the size); make the path exactly continuous.
            cubics[1:, 0] = cubics[:-1, 3]
            return cubics, bound
        left, right = _split(ctrl[bad])
        counts = 1 + bad.astype(int)
        pos = np.cumsum(counts) - counts
        out = np.empty((len(ctrl) + int(bad.sum()),) + ctrl.shape[1:])
        out[pos[~bad]] = ctrl[~bad]
        out[pos[bad]] = left
        out[pos[bad] + 1] = right
        ctrl = out
    raise InvalidInputError(  # pragma: no cover - guarded by the tolerance floor above
        f"tolerance must be reachable in {MAX_HALVINGS} halvings; got {tol!r}"
    )


def to_cubic_beziers(curve: BSpline, tolerance: float) -> np.ndarray:
    """Cubic Bézier pieces whose distance from ``curve`` is certified to be <= ``tolerance``.

    Parameters
    ----------
    curve : BSpline
        Any degree, dimension 2 or 3.
    tolerance : float
        Maximum distance, in curve units (> 0, and >= 1e-12 of the curve's size).

    Returns
    -------
    ndarray, shape (k, 4, d)
        Control points of consecutive cubic pieces; piece j ends where piece j + 1 starts,
        and together they follow the curve from its start to its end.

    Notes
    -----
    The certificate is the convex-hull bound of the Bernstein form of the error (module
    docstring): ``max_u |R(u) - B(u)| <= max_i |e_i| <= tolerance`` on every piece.

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> c = BSpline.uniform(np.array([[0, 0], [1, 2], [2, 3], [3, 3], [4, 2], [5, 0], [6, 1]]))
    >>> b = to_cubic_beziers(c, 1e-3)
    >>> b.shape[1:], bool(np.allclose(b[0, 0], c.evaluate(0.0)))
    ((4, 2), True)
    """
    return cubic_beziers_with_bound(curve, tolerance)[0]


def evaluate_beziers(beziers: Any, u: Any) -> np.ndarray:
    """Points of every cubic at parameters u in [0, 1]: shape (k, m, d)."""
    b = np.asarray(beziers, dtype=float)
    uu = np.asarray(u, dtype=float)
    return np.einsum("mi,kid->kmd", _bernstein_matrix(uu, 3), b)
