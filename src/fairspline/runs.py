"""Splitting outlines into smooth runs at their corners, and curves at their breaks.

Real outlines -- a glyph's contour, a traced scan, an airfoil with a sharp trailing edge -- are
smooth between corners.  A quintic interpolant across a corner overshoots (the curve is C⁴, the
data is not), so such data is fitted run by run: :func:`split_at_corners` finds the corners of
a polyline and returns the pieces between them.

An existing curve (a CAD B-spline) is split at its *breaks* instead: the interior knots whose
multiplicity leaves the curve at most C1 in its parameter (multiplicity >= degree - 1), where
position, tangent direction or curvature may jump.  :func:`fairspline.fair` moves control points
freely inside a curve, so it keeps C2 (hence G2) at a simple knot but not the geometric
continuity of such a break: a G1 join at a C0 knot would become a corner.  :func:`split_curve`
therefore cuts the curve there into exact sub-curves, measures each join on both sides and
names it:

- ``"gap"``: the two sides do not meet (distance above ``gap`` times the curve's size);
- ``"G0"``: a true corner, the tangent directions differ by more than ``angle`` degrees;
- ``"G1"``: tangent continuous, the curvature jumps;
- ``"G2"``: curvature continuous too (the curvature vectors differ by at most ``curvature``
  relative to the larger, or ``curvature / size`` on a straight join).

:meth:`CurveRun.fairing_ends` gives the ends each run is faired with so that its joins stay as
they were (G2 ends at a G2 join, G1 at a G1 join, and at a corner G1 as for polyline runs, which
keeps the corner's angle too), and :func:`join_runs` reassembles the faired runs into one curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Sequence, overload

import numpy as np

from .errors import InvalidInputError

if TYPE_CHECKING:
    from .bspline import BSpline

__all__ = [
    "turning_angles", "corner_indices", "data_corner_indices", "split_at_corners", "split_curve", "curve_breaks", "sub_curve", "join_runs",
    "measure_join", "Join", "CurveRun", "JOIN_KINDS", "CURVE_ANGLE", "GAP_RTOL", "CURVATURE_RTOL",
    "CORNER_RATIO", "CORNER_FLOOR", "CORNER_WINDOW", "CORNER_SPREAD",
]  # fmt: skip

#: What a join between two runs of a curve can be, from weakest to strongest.
JOIN_KINDS = ("gap", "G0", "G1", "G2")
#: Default corner angle of a curve's breaks, in degrees: a join whose one-sided tangents differ by
#: more is a corner (G0).  A curve's tangents are exact, not estimated from samples as a
#: polyline's are (10 degrees there), so the test is much finer; 1 degree is the usual default
#: angle tolerance of CAD systems (Rhino's, for one).
CURVE_ANGLE = 1.0
#: The corners a point file shows (:func:`data_corner_indices`): a vertex turning by at least
#: CORNER_FLOOR degrees and by CORNER_RATIO times the median turn of the CORNER_WINDOW vertices on
#: either side, and by CORNER_SPREAD times each adjacent vertex that is not such a vertex too.
CORNER_RATIO = 4.0
CORNER_FLOOR = 45.0
CORNER_WINDOW = 3
CORNER_SPREAD = 2.5
#: ... and its turn between the chords to the second vertices on either side is at least this
#: share of its own turn.
WIDE_SHARE = 0.75
#: Default gap tolerance, relative to the curve's size: the two sides of a join meet when they are
#: this close (16-digit CAD files keep a shared pole to about 1e-16).
GAP_RTOL = 1e-9
#: Default curvature tolerance of a G2 join: the one-sided curvature vectors differ by at most
#: this fraction of the larger (plus this over the curve's size, for straight joins).
CURVATURE_RTOL = 1e-3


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


def data_corner_indices(points: Any, *, closed: bool = False, ratio: float = CORNER_RATIO, floor: float = CORNER_FLOOR,
                        window: int = CORNER_WINDOW, spread: float = CORNER_SPREAD) -> np.ndarray:
    """Indices (into ``points``) of the corners that the points themselves show.

    A point file samples a curve: a sparse one turns by tens of degrees between any two chords
    (12 points of a log spiral: 26 degrees at every vertex), a noisy one by as much between
    neighbours, and neither has a corner.  A corner is a vertex whose turn stands out of its
    neighbourhood instead:

    - its turning angle is at least ``floor`` degrees and at least ``ratio`` times the median
      turning angle of the ``window`` vertices on either side (the ends of an open polyline,
      which have no turning angle, are not counted);
    - and at least ``spread`` times the turning angle of each adjacent vertex that does not
      pass the first test too.  A smooth turn sampled by few points spreads over the vertices
      next to it (a fillet arc through one sample turns there by twice as much as at the two
      tangent points beside it; so does a noisy point, which bends its neighbours by half its
      own turn), a corner does not (its neighbours are on the straight or gently curved sides;
      two corners next to each other, a short side between long ones, count for each other);
    - and the turn between the chords to the second vertices on either side is at least
      :data:`WIDE_SHARE` (3/4) of its own: a corner keeps its turn over the wider stencil (more,
      with curved sides), a noisy point or zigzag loses about half of it;
    - or a point is repeated in the file (consecutive equal points): an explicit corner mark.
      Interior points only, for an open polyline.

    Consecutive repeats count as one point (the first of them is reported).

    Examples
    --------
    A square with 5 points per side has its 4 corners, 12 points of a circle have none:

    >>> import numpy as np
    >>> s = np.linspace(0, 1, 5)[:-1]
    >>> sq = np.r_[np.c_[s, 0 * s], np.c_[1 + 0 * s, s], np.c_[1 - s, 1 + 0 * s], np.c_[0 * s, 1 - s]]
    >>> data_corner_indices(sq, closed=True).tolist()
    [0, 4, 8, 12]
    >>> t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    >>> data_corner_indices(np.c_[np.cos(t), np.sin(t)], closed=True).tolist()
    []
    """
    floor, ratio, spread = _check_angle(floor), float(ratio), float(spread)
    if isinstance(window, bool) or not isinstance(window, (int, np.integer)) or window < 1:
        raise InvalidInputError(f"window must be an integer >= 1; got {window!r}")
    raw = _as_points(points)
    closed = bool(closed)
    p, idx = _dedupe(raw, closed)
    m = len(p)
    if m < 3:
        return idx[:0]
    theta = turning_angles(p, closed=closed)
    valid = np.ones(m, dtype=bool) if closed else np.r_[False, np.ones(m - 2, dtype=bool), False]
    base = np.zeros(m)
    for i in map(int, np.flatnonzero(valid)):
        js: list[int]
        if closed:
            w = min(window, (m - 1) // 2) or 1
            js = list(dict.fromkeys(j for j in ((i + d) % m for d in range(-w, w + 1) if d != 0) if j != i))
        else:
            js = [j for j in range(i - window, i + window + 1) if j != i and 0 < j < m - 1]
        base[i] = float(np.median(theta[js])) if js else np.inf  # no neighbour: nothing to stand out of
    # ... and of the whole polyline's: a noisy file's turns vary wildly between neighbours, and
    # the median of a few of them is sometimes far below the typical turn
    base = np.maximum(base, float(np.median(theta[valid])))
    candidate = valid & (theta >= floor) & (theta >= ratio * base)
    # the turn over the wider stencil, between the chords to the second vertices on either side:
    # a corner keeps it (more, with curved sides), a noisy point or zigzag halves it
    k = np.arange(m)
    if closed:
        before, after = p[(k - 2) % m], p[(k + 2) % m]
    else:
        before, after = p[np.maximum(k - 2, 0)], p[np.minimum(k + 2, m - 1)]
    u, v = p - before, after - p
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
    wide = np.degrees(np.arccos(np.clip(np.where(np.isfinite(cos), cos, 1.0), -1.0, 1.0)))
    candidate &= wide >= WIDE_SHARE * theta
    corner = candidate.copy()
    for i in map(int, np.flatnonzero(candidate)):
        for j in ((i - 1) % m, (i + 1) % m) if closed else (i - 1, i + 1):
            if valid[j] and not candidate[j] and theta[i] < spread * theta[j]:
                corner[i] = False
    # explicit marks: a point given twice (or more) in a row (a closed polyline's closing copy
    # of its first point is not one)
    _, runs_of = _dedupe(raw, False)
    counts = np.diff(np.r_[runs_of, len(raw)])
    marked = runs_of[counts > 1]
    if len(idx) < len(runs_of):
        marked = marked[marked != runs_of[-1]]
    corner |= np.isin(idx, marked) & valid
    return idx[np.flatnonzero(corner)]


def _check_angle(angle: Any) -> float:
    try:
        a = float(angle)
    except (TypeError, ValueError):
        raise InvalidInputError(f"angle must be a number of degrees in [0, 180); got {angle!r}") from None
    if not 0.0 <= a < 180.0:
        raise InvalidInputError(f"angle must be a number of degrees in [0, 180); got {angle!r}")
    return a


@overload
def split_at_corners(points: "BSpline", angle: float | None = None, closed: bool | None = None, *,
                     min_points: int = 2, corners: Any = None) -> "list[BSpline]": ...
@overload
def split_at_corners(points: Any, angle: float | None = None, closed: bool | None = None, *,
                     min_points: int = 2, corners: Any = None) -> list[np.ndarray]: ...
def split_at_corners(points: Any, angle: float | None = None, closed: bool | None = None, *,
                     min_points: int = 2, corners: Any = None) -> "list[np.ndarray] | list[BSpline]":
    """Split a polyline at its corners into smooth runs (or a curve at its breaks).

    Parameters
    ----------
    points : array_like, shape (m, 2) or (m, 3), or BSpline
        The polyline's vertices in order.  A :class:`~fairspline.BSpline` is split at its
        breaks instead, and its runs are returned as curves: ``[r.curve for r in
        split_curve(curve, angle)]`` (:func:`split_curve`, which also says how they join).
    angle : float, default 10 (points), :data:`CURVE_ANGLE` = 1 (a curve)
        A vertex is a corner when the polyline turns there by more than this many degrees
        (the angle between the incoming and outgoing edges).  A curve's join is a corner when
        its one-sided tangents differ by more.
    closed : bool, default False (points); a curve: closed when its ends meet
        The last point connects back to the first: every vertex may be a corner, and a run
        may wrap over the start.  A last point equal to the first is the same vertex.
    min_points : int, default 2
        Leave out runs with fewer points.  Every run has at least 2 points (two corners next
        to each other give a straight 2-point run, which ``interpolate`` turns into a line);
        callers that fit runs with a curve of their own choose a larger value (the corpus
        keeps runs of 6 points or more).  Leaving runs out leaves gaps between the others.
    corners : array_like of int, optional
        Split at these vertices (indices into ``points``, such as :func:`data_corner_indices`
        gives) instead of the turning-angle test; ``angle`` is then not used.  An index into a
        run of repeated points splits at the first of them; the ends of an open polyline are
        not corners.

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
    from .bspline import BSpline

    if isinstance(points, BSpline):
        return [r.curve for r in split_curve(points, CURVE_ANGLE if angle is None else angle, closed=closed)]
    angle = _check_angle(10.0 if angle is None else angle)
    closed = bool(closed)
    if isinstance(min_points, bool) or not isinstance(min_points, (int, np.integer)) or min_points < 2:
        raise InvalidInputError(f"min_points must be an integer >= 2; got {min_points!r}")
    p, _ = _dedupe(_as_points(points), closed)
    m = len(p)
    if m < 2:
        return []
    if closed and m < 3:
        closed = False  # two distinct points: the loop is a segment there and back
    if corners is None:
        corners = np.flatnonzero(turning_angles(p, closed=closed) > angle)
    else:
        given = np.asarray(corners, dtype=int).reshape(-1)
        if np.any((given < 0) | (given >= len(_as_points(points)))):
            raise InvalidInputError(f"corners must be indices into points (0 ... {len(_as_points(points)) - 1}); got {given.tolist()}")
        _, kept = _dedupe(_as_points(points), closed)
        pos = np.searchsorted(kept, given, side="right") - 1
        corners = np.unique(pos[(pos >= 0) & (pos < m)])
        if not closed:
            corners = corners[(corners > 0) & (corners < m - 1)]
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


# ------------------------------------------------------------------------ curves at their breaks
def _check_curve(curve: Any) -> "BSpline":
    from .bspline import BSpline

    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline BSpline; got {type(curve).__name__}")
    return curve


def _check_rtol(value: Any, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"{name} must be a non-negative number; got {value!r}") from None
    if not (v >= 0.0 and math.isfinite(v)):
        raise InvalidInputError(f"{name} must be a non-negative number; got {value!r}")
    return v


def curve_breaks(curve: "BSpline") -> np.ndarray:
    """The interior knot values where ``curve`` may break: multiplicity >= max(1, degree - 1).

    There the curve is at most C1 in its parameter, so its curvature (and, at multiplicity
    >= degree, its tangent, at degree + 1 its position) may jump; everywhere else it is C2.

    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> k = [0] * 6 + [1] * 5 + [2] * 4 + [3] * 6
    >>> curve_breaks(BSpline(k, np.c_[np.arange(15.0), np.zeros(15)])).tolist()
    [1.0, 2.0]
    """
    curve = _check_curve(curve)
    a, b = curve.domain
    values, counts = np.unique(np.asarray(curve.knots), return_counts=True)
    inside = (values > a) & (values < b) & (counts >= max(1, curve.degree - 1))
    return values[inside]


def sub_curve(curve: "BSpline", start: float, end: float) -> "BSpline":
    """The exact piece of ``curve`` on [start, end], which must be knot values of its domain.

    The piece keeps the degree, the knot values in between and the parameter (its domain is
    [start, end]); it is clamped, so its first and last control points are its end points.  At
    a knot of multiplicity degree + 1 (a gap) the one-sided limit is taken.
    """
    curve = _check_curve(curve).clamped()
    t, p, k = np.asarray(curve.knots), np.asarray(curve.control_points), curve.degree
    if not (start < end and np.any(t == start) and np.any(t == end)):
        raise InvalidInputError(f"start and end must be knot values with start < end; got {start!r} and {end!r}")
    # a domain [knots[k], knots[n]] = [start, end]: knots[k] is the last copy of start, knots[n]
    # the first copy of end; clamped() then brings both ends to multiplicity k + 1 exactly
    lo = int(np.searchsorted(t, start, side="right")) - 1 - k
    first_end = int(np.searchsorted(t, end, side="left"))
    n = first_end - lo
    piece = type(curve)(t[lo : lo + n + k + 1], p[lo : lo + n], k)
    return piece.clamped()


def _end_derivatives(piece: "BSpline", at_start: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(point, unit tangent, curvature vector) at one end of a piece, one-sided by construction.

    Where R' vanishes (coincident control points at the end) the tangent is the direction of
    the first derivative that does not, and the curvature is NaN.
    """
    from .geometry import curvature_vector

    a, b = piece.domain
    x = a if at_start else b
    d = piece.derivatives(x, piece.degree)
    scale = piece.size() or 1.0
    tangent = np.full(piece.dimension, np.nan)
    for order in range(1, piece.degree + 1):
        n = float(np.linalg.norm(d[order]))
        if n > 1e-12 * scale / (b - a) ** order:
            tangent = d[order] / n
            break
    with np.errstate(all="ignore"):
        kappa = np.asarray(curvature_vector(piece, x), dtype=float)
    return d[0], tangent, kappa


@dataclass(frozen=True)
class Join:
    """How two runs meet, measured on both sides of the join.

    Attributes
    ----------
    parameter : float
        The knot value of the join (the curve's end parameter for a closed curve's seam).
    kind : {"gap", "G0", "G1", "G2"}
        See the module docstring.
    gap : float
        Distance between the two sides' end points.
    angle : float
        Angle between the one-sided tangents, degrees.
    curvature : tuple of float
        |kappa| before and after the join (NaN where the tangent vanishes).
    """

    parameter: float
    kind: str
    gap: float
    angle: float
    curvature: tuple[float, float]


def measure_join(before: "BSpline", after: "BSpline", *, angle: float = CURVE_ANGLE, gap: float = GAP_RTOL,
                 curvature: float = CURVATURE_RTOL, size: float | None = None) -> Join:
    """Measure and name the join of the end of ``before`` to the start of ``after``.

    ``size`` (default: the larger of the two curves' sizes) scales ``gap`` and the straight
    floor of ``curvature``; see the module docstring for the rules.
    """
    angle = _check_angle(angle)
    gap, curvature = _check_rtol(gap, "gap"), _check_rtol(curvature, "curvature")
    scale = float(size) if size else max(before.size(), after.size()) or 1.0
    p0, t0, k0 = _end_derivatives(before, False)
    p1, t1, k1 = _end_derivatives(after, True)
    dist = float(np.linalg.norm(p1 - p0))
    cos = float(np.clip(np.dot(t0, t1), -1.0, 1.0)) if np.all(np.isfinite(t0)) and np.all(np.isfinite(t1)) else -1.0
    turn = math.degrees(math.acos(cos))
    m0, m1 = float(np.linalg.norm(k0)), float(np.linalg.norm(k1))
    if dist > gap * scale:
        kind = "gap"
    elif turn > angle:
        kind = "G0"
    elif np.all(np.isfinite(k0)) and np.all(np.isfinite(k1)) and \
            float(np.linalg.norm(k1 - k0)) <= curvature * (max(m0, m1) + 1.0 / scale):
        kind = "G2"
    else:
        kind = "G1"
    return Join(float(before.domain[1]), kind, dist, turn, (m0, m1))


@dataclass(frozen=True)
class CurveRun:
    """A smooth run of a curve and how it joins its neighbours.

    Attributes
    ----------
    curve : BSpline
        The exact piece of the source curve (its own parameter range), or the source curve
        itself when it has no break.
    start, end : Join or None
        The join at each end; None at a free end of an open curve.  A closed curve's seam is
        the start join of its first run and the end join of its last.
    """

    curve: "BSpline"
    start: Join | None
    end: Join | None

    def fairing_ends(self, free: str = "G0", corner: str = "G1") -> str:
        """The ``ends`` of :func:`fairspline.fair` that keep this run's joins as they were.

        :func:`fairspline.fair` takes one end condition for both ends, so the run gets the
        stronger of what its two ends need: ``"G2"`` at a G2 join (point, tangent and curvature
        stay), ``"G1"`` at a G1 join, ``corner`` at a corner (default ``"G1"``: the end tangent
        stays too, so the corner keeps its angle, as polyline runs do; ``"G0"`` keeps only the
        point, the least a corner needs), and ``free`` at a free end or a gap.  A stronger
        condition at one end keeps everything the weaker one would.
        """
        order = {"G0": 0, "G1": 1, "G2": 2}
        need = [free if j is None or j.kind == "gap" else corner if j.kind == "G0" else j.kind for j in (self.start, self.end)]
        ranked = [n for n in need if n in order]
        if not ranked:  # e.g. free="fixed-control-points" at both ends
            return need[0]
        return max(ranked, key=lambda n: order[n])


def split_curve(curve: "BSpline", angle: float = CURVE_ANGLE, *, closed: bool | None = None, gap: float = GAP_RTOL,
                curvature: float = CURVATURE_RTOL) -> list[CurveRun]:
    """Split a curve at its breaks (:func:`curve_breaks`) into runs, with their joins measured.

    Parameters
    ----------
    curve : BSpline
    angle : float, default :data:`CURVE_ANGLE` (1 degree)
        A join whose one-sided tangent directions differ by more is a corner ("G0").
    closed : bool, optional
        The end joins the start (its seam is measured as a join too); default: when the end
        points are within ``gap`` of each other.
    gap : float, default :data:`GAP_RTOL`
        Sides farther apart than ``gap`` times the curve's size do not meet ("gap").
    curvature : float, default :data:`CURVATURE_RTOL`
        Relative tolerance of a G2 join's curvature vectors.

    Returns
    -------
    list of CurveRun
        In parameter order, each an exact piece of ``curve`` between two consecutive breaks.
        Without breaks: one run holding ``curve`` itself.

    Examples
    --------
    A cubic along x, then up at a right-angle corner (knot 1), then on up in the same straight
    line (knot 2, where the pieces meet with equal tangent and zero curvature: G2):

    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> k = [0] * 4 + [1] * 3 + [2] * 3 + [3] * 4
    >>> q = [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [3, 3], [3, 4], [3, 5], [3, 6]]
    >>> [(r.curve.domain, r.end and r.end.kind) for r in split_curve(BSpline(k, q, 3))]
    [((0.0, 1.0), 'G0'), ((1.0, 2.0), 'G2'), ((2.0, 3.0), None)]
    """
    curve = _check_curve(curve)
    angle = _check_angle(angle)
    gap, curvature = _check_rtol(gap, "gap"), _check_rtol(curvature, "curvature")
    size = curve.size() or 1.0
    cuts = curve_breaks(curve)
    a, b = curve.domain
    if closed is None:
        ends = curve.evaluate(np.array([a, b]))
        closed = bool(np.linalg.norm(ends[1] - ends[0]) <= gap * size)
    if len(cuts) == 0:
        pieces = [curve]
    else:
        bounds = np.r_[a, cuts, b]
        pieces = [sub_curve(curve, float(u), float(v)) for u, v in zip(bounds[:-1], bounds[1:])]
    joins = [measure_join(x, y, angle=angle, gap=gap, curvature=curvature, size=size) for x, y in zip(pieces[:-1], pieces[1:])]
    seam = measure_join(pieces[-1], pieces[0], angle=angle, gap=gap, curvature=curvature, size=size) if closed else None
    starts: list[Join | None] = [seam, *joins]
    ends_: list[Join | None] = [*joins, seam]
    return [CurveRun(c, s, e) for c, s, e in zip(pieces, starts, ends_)]


def join_runs(curves: Sequence["BSpline"], *, gap: float = GAP_RTOL) -> "BSpline":
    """Reassemble runs, in order, into one curve: the source outline from its (faired) runs.

    Each run is clamped and shifted in parameter to start where the previous one ends (runs of
    :func:`split_curve` already do, so a split curve gets its own parameter back).  Where two
    runs meet (within ``gap`` of the larger size) they share one control point, their mean,
    at a knot of multiplicity degree (C0).  Runs that do not meet are refused: the result would
    be separate pieces, which a :class:`BSpline` is not (an interior knot repeats at most degree
    times).  All runs must have the same degree and dimension.

    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> k = [0] * 4 + [1] * 3 + [2] * 4
    >>> c = BSpline(k, [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1], [3, 2], [3, 3]], 3)
    >>> join_runs(split_at_corners(c)).allclose(c)
    True
    """
    from .bspline import BSpline

    runs = [_check_curve(c).clamped() for c in curves]
    if not runs:
        raise InvalidInputError("curves must hold at least one curve; got none")
    k, dim = runs[0].degree, runs[0].dimension
    if any(c.degree != k or c.dimension != dim for c in runs):
        got = sorted({(c.degree, c.dimension) for c in runs})
        raise InvalidInputError(f"curves must all have the same degree and dimension; got (degree, dimension) {got}")
    gap = _check_rtol(gap, "gap")
    scale = max(c.size() for c in runs) or 1.0
    knots = list(runs[0].knots[: -1])  # the end knot's last copy is added at the very end
    points = [np.asarray(runs[0].control_points)]
    end = runs[0].domain[1]
    for i, c in enumerate(runs[1:], start=1):
        shift = end - c.domain[0]
        t = np.asarray(c.knots) + shift
        q = np.asarray(c.control_points)
        apart = float(np.linalg.norm(q[0] - points[-1][-1]))
        if apart > gap * scale:
            raise InvalidInputError(f"curves must meet end to end (within gap = {gap:g} of their size); "
                                    f"got {apart:.6g} between the end of curve {i - 1} and the start of curve {i}")
        mean = (points[-1][-1] + q[0]) / 2
        points[-1] = np.r_[points[-1][:-1], mean[None]]
        q = q[1:]  # the join keeps the degree copies of its knot: C0
        t[: k + 1] = end  # (the shift may round: the join is exactly the previous end)
        knots += list(t[k + 1 : -1])
        points.append(q)
        end = float(t[-1])
    knots.append(end)
    return BSpline(np.asarray(knots, dtype=float), np.concatenate(points), k)
