"""Splitting outlines into smooth runs at their corners.

Real outlines -- a glyph's contour, a traced scan, an airfoil with a sharp trailing edge -- are
smooth between corners.  A quintic interpolant across a corner overshoots (the curve is C⁴, the
data is not), so such data is fitted run by run: :func:`split_at_corners` finds the corners of
a polyline and returns the pieces between them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import InvalidInputError

__all__ = ["turning_angles", "corner_indices", "split_at_corners"]


def _as_points(points: Any) -> np.ndarray:
    try:
        p = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"points must be an array of numbers of shape (m, 2) or (m, 3); got {type(points).__name__}") from None
    if p.ndim != 2 or p.shape[1] not in (2, 3):
        raise InvalidInputError(f"points must have shape (m, 2) or (m, 3); got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise InvalidInputError("points must be finite; got NaN or infinity")
    return p


def _dedupe(p: np.ndarray, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """Drop consecutive repeats (and, closed, a last point equal to the first).

    Returns the kept points and their indices in ``p``.  Repeats are points closer than
    1e-12 of the bounding-box diagonal: a zero-length edge has no direction, so it has no
    turning angle either.
    """
    if len(p) == 0:
        return p, np.arange(0)
    size = float(np.linalg.norm(np.ptp(p, axis=0)))
    tol = 1e-12 * size
    keep = np.r_[True, np.linalg.norm(np.diff(p, axis=0), axis=1) > tol]
    idx = np.flatnonzero(keep)
    if closed and len(idx) > 1 and np.linalg.norm(p[idx[-1]] - p[idx[0]]) <= tol:
        idx = idx[:-1]
    return p[idx], idx


def turning_angles(points: Any, *, closed: bool = False) -> np.ndarray:
    """Turning angle at each point, in degrees in [0, 180]: the angle between the incoming
    and the outgoing edge (0 on a straight line, 90 at a square's corner).

    Open polylines have no angle at their two ends (0 is returned there).  Consecutive
    repeated points must be removed first (see :func:`split_at_corners`).

    >>> turning_angles([[0, 0], [1, 0], [1, 1], [0, 1]], closed=True).round(6).tolist()
    [90.0, 90.0, 90.0, 90.0]
    """
    p = _as_points(points)
    m = len(p)
    out = np.zeros(m)
    if m < 3:
        return out
    if closed:
        incoming = p - np.roll(p, 1, axis=0)
        outgoing = np.roll(p, -1, axis=0) - p
        sl = slice(None)
    else:
        incoming = p[1:-1] - p[:-2]
        outgoing = p[2:] - p[1:-1]
        sl = slice(1, -1)
    a = np.linalg.norm(incoming, axis=1)
    b = np.linalg.norm(outgoing, axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.einsum("ij,ij->i", incoming, outgoing) / (a * b)
    cos = np.where(np.isfinite(cos), cos, 1.0)
    out[sl] = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return out


def corner_indices(points: Any, angle: float = 10.0, *, closed: bool = False) -> np.ndarray:
    """Indices (into ``points``) of the corners: points whose turning angle exceeds ``angle``
    degrees.  Consecutive repeats count as one point (the first of them is reported)."""
    angle = _check_angle(angle)
    p, idx = _dedupe(_as_points(points), closed)
    return idx[turning_angles(p, closed=closed) > angle]


def _check_angle(angle: Any) -> float:
    try:
        a = float(angle)
    except (TypeError, ValueError):
        raise InvalidInputError(f"angle must be a number of degrees in [0, 180); got {angle!r}") from None
    if not 0.0 <= a < 180.0:
        raise InvalidInputError(f"angle must be a number of degrees in [0, 180); got {angle!r}")
    return a


def split_at_corners(points: Any, angle: float = 10.0, closed: bool = False, *, min_points: int = 2) -> list[np.ndarray]:
    """Split a polyline at its corners into smooth runs.

    Parameters
    ----------
    points : array_like, shape (m, 2) or (m, 3)
        The polyline's vertices in order.
    angle : float, default 10
        A vertex is a corner when the polyline turns there by more than this many degrees
        (the angle between the incoming and outgoing edges).
    closed : bool, default False
        The last point connects back to the first: every vertex may be a corner, and a run
        may wrap over the start.  A last point equal to the first is the same vertex.
    min_points : int, default 2
        Leave out runs with fewer points.  Every run has at least 2 points (two corners next
        to each other give a straight 2-point run, which ``interpolate`` turns into a line);
        callers that fit runs with a curve of their own choose a larger value (the corpus
        keeps runs of 6 points or more).  Leaving runs out leaves gaps between the others.

    Returns
    -------
    list of ndarray, each of shape (k, d)
        The runs in order along the polyline.  Consecutive runs share their corner point
        (the last point of one is the first of the next; closed, the last run ends at the
        first run's start).  Consecutive repeated points (closer than 1e-12 of the size)
        are dropped first, so no run has a zero-length edge.  Without corners an open
        polyline is one run; a closed one is one run that starts and ends at ``points[0]``
        (the first point repeated at the end), so that it can be told from an open run --
        fit it with ``interpolate(run[:-1], closed=True)``.  Fewer than 2 distinct points
        give no run.

    Examples
    --------
    >>> square = [[0, 0], [1, 0], [1, 1], [0, 1]]
    >>> [r.tolist() for r in split_at_corners(square, closed=True)][:2]
    [[[0.0, 0.0], [1.0, 0.0]], [[1.0, 0.0], [1.0, 1.0]]]
    >>> len(split_at_corners([[0, 0], [1, 0], [2, 0.01], [3, 1]]))
    2
    """
    angle = _check_angle(angle)
    if isinstance(min_points, bool) or not isinstance(min_points, (int, np.integer)) or min_points < 2:
        raise InvalidInputError(f"min_points must be an integer >= 2; got {min_points!r}")
    p, _ = _dedupe(_as_points(points), closed)
    m = len(p)
    if m < 2:
        return []
    if closed and m < 3:
        closed = False  # two distinct points: the loop is a segment there and back
    corners = np.flatnonzero(turning_angles(p, closed=closed) > angle)
    runs: list[np.ndarray]
    if not closed:
        cuts = np.r_[0, corners, m - 1]
        runs = [p[a : b + 1].copy() for a, b in zip(cuts[:-1], cuts[1:])]
    elif len(corners) == 0:
        runs = [np.r_[p, p[:1]]]
    else:
        runs = []
        for k, a in enumerate(corners):
            b = corners[(k + 1) % len(corners)]
            if b > a:
                runs.append(p[a : b + 1].copy())
            else:  # wraps over the start (or, with a single corner, goes all the way round)
                runs.append(np.r_[p[a:], p[: b + 1]])
    return [r for r in runs if len(r) >= min_points]
