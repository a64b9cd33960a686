"""The fewest Bézier segments within a tolerance: output for fonts, drawing and CAD tools.

:func:`to_beziers` turns a B-spline into a chain of cubic (or quadratic) Bézier segments whose
on-curve nodes sit where type designers and CAD users expect them, with as few segments between
those nodes as the tolerance allows.

**Where the nodes are.**  Always at the ends (a closed curve: at its start), at every break of
the curve (a knot where it is at most C1: corners and G1 joins, :func:`fairspline.runs.curve_breaks`),
at every inflection and, in 2D, at every x and y extremum (the font rule "nodes at extremes");
then at any parameters the caller asks for (``nodes=``: a contour's start point, say).  The
inflections are :func:`fairspline.analyze`'s, by the one rule
(:data:`fairspline.analysis.INFLECTION_MIN_TURN`): a sign change of the curvature between two
lobes that each turn by at least 0.2 degrees, so a straight stretch with curvature of rounding
size, or wobbling around zero, does not fill with nodes.  Wiggles of an extremum that the
tolerance cannot see do not make nodes either: a run of sign changes of x' or y' whose curve
stays within a quarter of the tolerance of one x or y value counts as one node when the changes
are odd in number, as none when even.

**How a segment is made.**  Between two nodes at parameters ``ta < tb`` the cubic keeps the
curve's end points P0, P3 and unit tangents T0, T1: P1 = P0 + a T0, P2 = P3 - b T1.  Its end
curvatures are κ(0) = (2/3) T0 x (P2 - P1) / a² and κ(1) = (2/3) (P2 - P1) x T1 / b²; asking them to
equal the curve's κ0, κ1 gives de Boor, Höllig and Sabin's two equations (1987)

    (3/2) κ0 a² = T0 x D - b (T0 x T1),      (3/2) κ1 b² = D x T1 - a (T0 x T1),     D = P3 - P0,

solved in least squares (Levenberg–Marquardt on the curvature errors) from the cubic Hermite
lengths a = |R'(ta)| (tb - ta) / 3, b likewise: the nearest root, the one that shapes the segment
like the curve (where the curvature barely changes its two roots nearly meet, and rounding can
make them complex: a curvature error far below :data:`G2_RTOL` is then accepted).  Every join between two such
segments is then G2: both sides have the curve's own curvature there.  Where the equations have
no positive solution close to the curve (3D, nearly straight pieces) the Hermite lengths are used
and the join is G1 only; the result says which joins are G2 and measures the largest curvature
jump among them.  A quadratic keeps P0, P2 and the tangents, its control point is where the two
tangent lines meet: joins are G1 (a quadratic chain cannot match curvature in general, as
TrueType outlines do not).

**How few.**  Two chains are built between the nodes of each piece and the one with fewer
segments is kept (on a tie, the second).  The first is greedy: between consecutive nodes one
segment is tried first; where it does not fit, the longest segment that fits is found by
bisection on its end parameter, and the same number of segments spread equally in parameter is
kept if it fits too (a balanced outline); its joins have the curve's own curvature.  The second
lets the curvature at every join be free, shared by the two segments that meet there: starting
from the nodes alone, the handle lengths of the whole chain are fitted in least squares
(distances of curve samples from the segments, plus the curvature jumps at the joins, weighted
ever more strongly in a continuation, then closed exactly by de Boor–Höllig–Sabin lengths for
the joins' mean curvatures), and every segment above the limit is split at its middle and the
chain fitted again, until all are within it.  A designer's "O" comes out as four segments with
nodes at the extremes, G2 all round (the curve's own curvature at the extremes would need eight).
Each trial is measured both ways (curve samples to the segment and segment samples to the
curve, Newton-refined closest points) against (1 - :data:`FIT_MARGIN`) x the tolerance; every
segment kept is then measured again with 8 times the samples, its largest distances narrowed
down between samples (and a segment above the limit there is fitted again).  ``max_deviation``
is the largest of these fine measures.  Each compares a segment with its own piece of the curve, so it bounds the two-sided
(Hausdorff) distance of the whole path from above, up to the sampling: it does not mistake the
other side of a thin feature (an airfoil's trailing edge) for the nearest point.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb
from typing import Any, Sequence

import numpy as np

from . import _validate
from .analysis import _inflection_roots, _periodic_roots, _sign_change_roots, is_closed
from .bspline import BSpline
from .errors import InvalidInputError
from .runs import CURVATURE_RTOL, CURVE_ANGLE, curve_breaks, sub_curve

__all__ = ["BezierPath", "to_beziers", "NODE_KINDS", "FIT_MARGIN", "G2_RTOL"]

#: Why a node of a :class:`BezierPath` is there.
NODE_KINDS = ("end", "corner", "break", "inflection", "extremum-x", "extremum-y", "node", "split")
#: Each trial segment must measure within (1 - FIT_MARGIN) x the tolerance, so the final
#: two-sided measure of the whole path (finer than a trial's) stays within the tolerance.
FIT_MARGIN = 0.05
#: A join is G2 when the curvatures on its two sides differ by at most G2_RTOL x (max |κ| + 1/size):
#: the project's one G2 rule (:data:`fairspline.runs.CURVATURE_RTOL`, that of a curve's joins).
G2_RTOL = CURVATURE_RTOL
#: Samples per trial segment of the quick two-sided measure, and Newton steps of its closest points.
_TRIAL_SAMPLES, _TRIAL_NEWTON = 24, 5
#: Bisection steps on a segment's end parameter (the longest fitting segment to 2^-12 of the gap).
_BISECTIONS = 12
#: Grid points per knot span on which sign changes of x', y' and the curvature are searched.
_ROOT_GRID = 32
#: Refits with a tighter trial tolerance when the final measure is above the tolerance.
_REFITS = 4


@dataclass(frozen=True, eq=False)
class BezierPath:
    """A chain of Bézier segments that approximates a curve (:func:`to_beziers`).

    Attributes
    ----------
    segments : ndarray, shape (k, degree + 1, d)
        Bernstein control points; ``segments[i, -1]`` is ``segments[i + 1, 0]``.
    degree : int
        3 (cubic) or 2 (quadratic).
    parameters : ndarray, shape (k + 1,)
        The curve parameters t of the on-curve nodes; node i starts segment i.
    kinds : tuple of str
        Why each node is there (:data:`NODE_KINDS`); where several reasons meet, the first of
        "end", "corner", "break", "node", "inflection", "extremum-x", "extremum-y".
    g2 : ndarray of bool, shape (k + 1,)
        The curvature is equal on both sides of the node (to :data:`G2_RTOL`); the ends of an
        open path are False, the start of a closed path tells its seam.
    max_deviation : float
        The measured two-sided distance between the curve and the path.
    max_curvature_jump : float
        The largest |κ_left - κ_right| over the nodes flagged ``g2`` (0.0 if none).
    closed : bool
        The path closes on itself (its curve is closed).
    tolerance : float
        The tolerance it was made for.
    """

    segments: np.ndarray
    degree: int
    parameters: np.ndarray
    kinds: tuple[str, ...]
    g2: np.ndarray
    max_deviation: float
    max_curvature_jump: float
    closed: bool
    tolerance: float

    @property
    def n_segments(self) -> int:
        return int(self.segments.shape[0])

    @property
    def dimension(self) -> int:
        return int(self.segments.shape[2])

    @property
    def nodes(self) -> np.ndarray:
        """The on-curve nodes, shape (k + 1, d)."""
        return np.concatenate([self.segments[:, 0], self.segments[-1:, -1]])

    def evaluate(self, u: Any) -> np.ndarray:
        """Points at path parameters ``u`` in [0, k]: segment floor(u) at local u - floor(u)."""
        uu = np.asarray(u, dtype=float)
        flat = np.atleast_1d(uu).ravel()
        k = self.n_segments
        if not np.all((flat >= 0.0) & (flat <= k)):
            raise InvalidInputError(f"u must lie in [0, {k}]; got values in [{flat.min()}, {flat.max()}]")
        i = np.minimum(np.floor(flat).astype(int), k - 1)
        out = _bezier_points(self.segments[i], flat - i)
        return out[0] if uu.ndim == 0 else out.reshape(uu.shape + (self.dimension,))

    def curvatures(self) -> tuple[np.ndarray, np.ndarray]:
        """Curvature at the start and at the end of every segment (signed in 2D), two arrays (k,)."""
        return _end_curvature(self.segments, start=True), _end_curvature(self.segments, start=False)

    def to_bspline(self) -> BSpline:
        """The same path as one B-spline of its degree (knots of multiplicity ``degree`` at the joins): exact."""
        p, k = self.degree, self.n_segments
        knots = np.concatenate([[0.0], np.repeat(np.arange(k + 1.0), p), [float(k)]])
        ctrl = np.concatenate([self.segments[:, :-1].reshape(-1, self.dimension), self.segments[-1:, -1]])
        return BSpline(knots, ctrl, p)

    def to_dict(self) -> dict:
        """Plain data: segments as nested lists, and the report."""
        return {
            "degree": self.degree,
            "segments": self.segments.tolist(),
            "parameters": self.parameters.tolist(),
            "kinds": list(self.kinds),
            "g2": [bool(x) for x in self.g2],
            "max_deviation": self.max_deviation,
            "max_curvature_jump": self.max_curvature_jump,
            "closed": self.closed,
            "tolerance": self.tolerance,
        }

    def __repr__(self) -> str:
        kind = "cubic" if self.degree == 3 else "quadratic"
        return (f"BezierPath({self.n_segments} {kind} segments, {int(self.g2.sum())} G2 nodes, "
                f"max_deviation={self.max_deviation:.3g}, tolerance={self.tolerance:.3g})")


# --- Bézier arithmetic (vectorized over segments) ------------------------------------------


def _bezier_points(ctrl: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Points of segments ``ctrl`` (m, p + 1, d) at their own u (m,), de Casteljau."""
    pts = ctrl.copy()
    w = u[:, None]
    for r in range(ctrl.shape[1] - 1, 0, -1):
        pts = pts[:, :r] * (1.0 - w[:, None]) + pts[:, 1 : r + 1] * w[:, None]
    return pts[:, 0]


def _bernstein(u: np.ndarray, p: int) -> np.ndarray:
    """Bernstein basis of degree p at u (n,), shape (n, p + 1)."""
    v = 1.0 - u
    if p == 1:
        return np.stack([v, u], axis=1)
    if p == 2:
        return np.stack([v * v, 2.0 * u * v, u * u], axis=1)
    if p == 3:
        return np.stack([v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u], axis=1)
    i = np.arange(p + 1)
    return np.array([comb(p, k) for k in i], dtype=float) * u[:, None] ** i * v[:, None] ** (p - i)


def _bezier_derivs(ctrl: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """B(u), B'(u), B''(u) of one segment ``ctrl`` (p + 1, d) at many u (n,)."""
    p = ctrl.shape[0] - 1
    d1 = p * np.diff(ctrl, axis=0)
    b0 = _bernstein(u, p) @ ctrl
    b1 = _bernstein(u, p - 1) @ d1 if p >= 2 else np.broadcast_to(d1, (u.size, ctrl.shape[1]))
    if p >= 2:
        d2 = (p - 1) * np.diff(d1, axis=0)
        b2 = _bernstein(u, p - 2) @ d2 if p >= 3 else np.broadcast_to(d2, (u.size, ctrl.shape[1]))
    else:
        b2 = np.zeros((u.size, ctrl.shape[1]))
    return b0, b1, b2


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _kappa(d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """Curvature from first and second derivatives: signed in 2D, the magnitude in 3D."""
    speed = np.linalg.norm(d1, axis=-1)
    if d1.shape[-1] == 2:
        num = _cross(d1, d2)
    else:
        num = np.linalg.norm(np.cross(d1, d2), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return num / speed**3


def _end_curvature(segments: np.ndarray, *, start: bool) -> np.ndarray:
    p = segments.shape[1] - 1
    if start:
        d1, d2 = p * (segments[:, 1] - segments[:, 0]), p * (p - 1) * (segments[:, 2] - 2 * segments[:, 1] + segments[:, 0])
    else:
        d1 = p * (segments[:, -1] - segments[:, -2])
        d2 = p * (p - 1) * (segments[:, -1] - 2 * segments[:, -2] + segments[:, -3])
    return _kappa(d1, d2)


# --- one segment ------------------------------------------------------------------------------


@dataclass
class _End:
    """The curve at one node: point, first and second derivative, unit tangent, curvature."""

    t: float
    point: np.ndarray
    d1: np.ndarray
    tangent: np.ndarray
    kappa: float


def _ends(piece: BSpline, t: np.ndarray) -> list[_End]:
    d = piece._derivatives(np.asarray(t, dtype=float), 2)
    speed = np.linalg.norm(d[1], axis=1)
    kap = _kappa(d[1], d[2])
    return [_End(float(t[i]), d[0][i], d[1][i], d[1][i] / speed[i], float(kap[i])) for i in range(len(t))]


def _g2_lengths(e0: _End, e1: _End, a: float, b: float, bound: float) -> tuple[float, float] | None:
    """Handle lengths (a, b) that give the cubic the curve's curvature at both ends (planar).

    The two equations of de Boor, Höllig and Sabin are solved in the least-squares sense
    (Levenberg–Marquardt on the end-curvature errors, from the Hermite lengths): where the
    curvature barely changes along the segment their two roots nearly coincide, and a
    perturbation of rounding size can make them complex, though lengths with curvature errors
    far below ``bound`` exist.  None unless both end curvatures are within ``bound``.
    """
    t0, t1 = e0.tangent, e1.tangent
    dvec = e1.point - e0.point
    c, d0, d1 = float(_cross(t0, t1)), float(_cross(t0, dvec)), float(_cross(dvec, t1))
    k0, k1 = e0.kappa, e1.kappa
    chord = float(np.linalg.norm(dvec))
    if chord == 0.0 or a <= 0.0 or b <= 0.0:
        return None

    def resid(x: float, y: float) -> tuple[float, float]:
        # the segment's end curvatures minus the curve's
        return (2.0 / 3.0) * (d0 - y * c) / (x * x) - k0, (2.0 / 3.0) * (d1 - x * c) / (y * y) - k1

    r0, r1 = resid(a, b)
    cost = r0 * r0 + r1 * r1
    damping = 0.0
    for _ in range(40):
        if max(abs(r0), abs(r1)) <= 1e-3 * bound:
            break
        j00, j01 = -(4.0 / 3.0) * (d0 - b * c) / a**3, -(2.0 / 3.0) * c / a**2
        j10, j11 = -(2.0 / 3.0) * c / b**2, -(4.0 / 3.0) * (d1 - a * c) / b**3
        h00, h01, h11 = j00 * j00 + j10 * j10, j00 * j01 + j10 * j11, j01 * j01 + j11 * j11
        g0, g1 = j00 * r0 + j10 * r1, j01 * r0 + j11 * r1
        while True:
            m00, m11 = h00 * (1.0 + damping), h11 * (1.0 + damping)
            det = m00 * m11 - h01 * h01
            if det > 0.0:
                na, nb = a - (m11 * g0 - h01 * g1) / det, b - (m00 * g1 - h01 * g0) / det
                if na > 0.0 and nb > 0.0:
                    n0, n1 = resid(na, nb)
                    if n0 * n0 + n1 * n1 < cost:
                        break
            damping = max(10.0 * damping, 1e-6)
            if damping > 1e8:
                break
        if damping > 1e8:
            break
        gain = cost - (n0 * n0 + n1 * n1)
        a, b, r0, r1, cost = na, nb, n0, n1, n0 * n0 + n1 * n1
        damping *= 0.1
        if gain <= 1e-12 * cost:
            break
    r = np.array([r0, r1])
    if not (np.max(np.abs(r)) <= bound and 0.0 < a < 1.5 * chord and 0.0 < b < 1.5 * chord):
        return None
    return a, b


@dataclass
class _Fit:
    """What every trial of one piece needs: the piece, the degree, the trial limit and the G2 bound."""

    piece: BSpline
    degree: int
    limit: float
    size: float
    samples: int = _TRIAL_SAMPLES

    def ends(self, t: Any) -> list[_End]:
        return _ends(self.piece, np.atleast_1d(np.asarray(t, dtype=float)))

    def g2_bound(self, k0: float, k1: float) -> float:
        """Each end's curvature error allowed: half the G2 bound, so the join's jump is within it."""
        return 0.5 * G2_RTOL * (max(abs(k0), abs(k1)) + 1.0 / self.size)


def _segment(fit: _Fit, e0: _End, e1: _End) -> tuple[np.ndarray, int]:
    """The segment between two nodes and its order of contact with the curve there (see :func:`_span`)."""
    dt = e1.t - e0.t
    if fit.degree == 2:
        # the control point is where the tangent lines meet: P0 + a T0 = P2 - b T1
        m = np.stack([e0.tangent, e1.tangent], axis=1)
        sol, *_ = np.linalg.lstsq(m, e1.point - e0.point, rcond=None)
        a, b = float(sol[0]), float(sol[1])
        mid = e0.point + a * e0.tangent
        if not (a > 0.0 and b > 0.0) or np.linalg.norm(e1.point - b * e1.tangent - mid) > 1e-9 * (abs(a) + abs(b)):
            return np.array([e0.point, 0.5 * (e0.point + e1.point), e1.point]), 0
        return np.array([e0.point, mid, e1.point]), 1
    a = float(np.linalg.norm(e0.d1)) * dt / 3.0
    b = float(np.linalg.norm(e1.d1)) * dt / 3.0
    order = 1
    if fit.piece.dimension == 2:
        ab = _g2_lengths(e0, e1, a, b, fit.g2_bound(e0.kappa, e1.kappa))
        if ab is not None:
            (a, b), order = ab, 2
    return np.array([e0.point, e0.point + a * e0.tangent, e1.point - b * e1.tangent, e1.point]), order


def _distances(piece: BSpline, ctrl: np.ndarray, t0: float, t1: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distances at u in [0, 1]: of the curve's points R(t0 + (t1 - t0) u) from the segment, and
    of the segment's points B(u) from the curve on [t0, t1] (closest points by Newton's method
    from the proportional parameter)."""
    t = t0 + (t1 - t0) * u
    pts = piece._evaluate(t)
    uu = u.copy()
    for _ in range(_TRIAL_NEWTON):
        b0, b1, b2 = _bezier_derivs(ctrl, uu)
        diff = b0 - pts
        f = _dot(diff, b1)
        fp = _dot(b1, b1) + _dot(diff, b2)
        with np.errstate(divide="ignore", invalid="ignore"):
            uu = np.clip(uu - np.nan_to_num(np.where(fp > 0, f / fp, 0.0)), 0.0, 1.0)
    one = np.linalg.norm(_bezier_derivs(ctrl, uu)[0] - pts, axis=1)
    bpts = _bezier_derivs(ctrl, u)[0]
    tt = t.copy()
    for _ in range(_TRIAL_NEWTON):
        d = piece._derivatives(tt, 2)
        diff = d[0] - bpts
        f = _dot(diff, d[1])
        fp = _dot(d[1], d[1]) + _dot(diff, d[2])
        with np.errstate(divide="ignore", invalid="ignore"):
            tt = np.clip(tt - np.nan_to_num(np.where(fp > 0, f / fp, 0.0)), t0, t1)
    other = np.linalg.norm(piece._evaluate(tt) - bpts, axis=1)
    return one, other


def _segment_error(piece: BSpline, ctrl: np.ndarray, t0: float, t1: float, samples: int,
                   refine: bool = False) -> float:
    """Two-sided distance between the curve on [t0, t1] and one segment, from ``samples`` each;
    ``refine``: the largest of each side is then narrowed down between its neighbouring samples
    (three rounds of 17 sub-samples), as the true largest distance usually lies between samples."""
    u = np.linspace(0.0, 1.0, samples)
    one, other = _distances(piece, ctrl, t0, t1, u)
    best = float(max(one.max(), other.max()))
    if not refine:
        return best
    for side in (0, 1):
        i = int(np.argmax(one if side == 0 else other))
        lo, hi = u[max(i - 1, 0)], u[min(i + 1, samples - 1)]
        for _ in range(3):
            sub = np.linspace(lo, hi, 17)
            d = _distances(piece, ctrl, t0, t1, sub)[side]
            j = int(np.argmax(d))
            best = max(best, float(d[j]))
            w = (hi - lo) / 16.0
            lo, hi = max(sub[j] - w, lo), min(sub[j] + w, hi)
    return best


# --- where the nodes are ---------------------------------------------------------------------


def _clusters(roots: np.ndarray, close: Any) -> np.ndarray:
    """Roots with invisible wiggles merged: a run of roots whose neighbours are ``close`` is one
    root (its middle one) when odd in number, none when even."""
    if roots.size == 0:
        return roots
    keep: list[float] = []
    run = [roots[0]]
    for r in roots[1:]:
        if close(run[-1], r):
            run.append(r)
            continue
        if len(run) % 2:
            keep.append(run[len(run) // 2])
        run = [r]
    if len(run) % 2:
        keep.append(run[len(run) // 2])
    return np.asarray(keep, dtype=float)


def _feature_nodes(piece: BSpline, tolerance: float, extrema: bool, periodic: bool) -> list[tuple[float, str]]:
    """Inflections and x/y extrema of a planar piece, invisible wiggles left out."""
    if piece.dimension != 2:
        return []
    a, b = piece.domain
    bp = piece.breakpoints
    u = np.linspace(0.0, 1.0, _ROOT_GRID + 1)[:-1]
    t = np.concatenate([(bp[:-1, None] + np.diff(bp)[:, None] * u[None, :]).ravel(), [b]])
    d = piece._derivatives(t, 2)
    find = _periodic_roots if periodic else _sign_change_roots
    out: list[tuple[float, str]] = []
    quarter = 0.25 * tolerance

    kappa = _kappa(d[1], d[2])
    speed = np.linalg.norm(d[1], axis=1)

    def kappa_at(x: np.ndarray) -> np.ndarray:
        dd = piece._derivatives(x, 2)
        return _kappa(dd[1], dd[2])

    infl, _ = _inflection_roots(piece, t, kappa, kappa_at, closed=periodic)  # the one rule (fairspline.analysis)
    out += [(float(r), "inflection") for r in infl]
    if extrema:
        vzero = 1e-12 * float(np.max(speed))
        for axis, kind in ((0, "extremum-x"), (1, "extremum-y")):
            def deriv_at(x: np.ndarray, axis: int = axis) -> np.ndarray:
                return piece._derivatives(x, 1)[1][:, axis]

            def level(r0: float, r1: float, axis: int = axis) -> bool:
                v = piece._evaluate(np.linspace(r0, r1, 9))[:, axis]
                return bool(v.max() - v.min() <= quarter)

            roots = _clusters(find(piece, t, d[1][:, axis], deriv_at, vzero), level)
            out += [(float(r), kind) for r in roots]
    return out


def _merge_nodes(nodes: list[tuple[float, str]], piece: BSpline, near: float) -> list[tuple[float, str]]:
    """Sorted, nodes whose points are within ``near`` of each other merged into the one with the
    stronger reason (an extremum a hair from a contour's start point is that start point; the
    curve there is within ``near`` of the extremum's value)."""
    rank = {"end": 0, "corner": 1, "break": 2, "node": 3, "inflection": 4, "extremum-x": 5, "extremum-y": 6}
    ordered = sorted(nodes, key=lambda x: (x[0], rank[x[1]]))
    pts = piece._evaluate(np.array([t for t, _ in ordered]))
    out: list[tuple[float, str]] = []
    last = None
    for (t, kind), p in zip(ordered, pts):
        if out and last is not None and np.linalg.norm(p - last) <= near:
            if rank[kind] < rank[out[-1][1]]:
                out[-1], last = (t, kind), p
            continue
        out.append((t, kind))
        last = p
    return out


# --- the chain ---------------------------------------------------------------------------------


def _fits(fit: _Fit, e0: _End, e1: _End, need: int) -> tuple[np.ndarray, int] | None:
    ctrl, order = _segment(fit, e0, e1)
    if order >= need and _segment_error(fit.piece, ctrl, e0.t, e1.t, fit.samples) <= fit.limit:
        return ctrl, order
    return None


def _longest(fit: _Fit, start: _End, tb: float, need: int) -> tuple[_End, tuple[np.ndarray, int]] | None:
    """The longest segment from ``start`` towards ``tb`` that fits (bisection on its end)."""
    end = fit.ends(tb)[0]
    got = _fits(fit, start, end, need)
    if got is not None:
        return end, got
    lo, hi, best = start.t, tb, None
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        em = fit.ends(mid)[0]
        trial = _fits(fit, start, em, need)
        if trial is None:
            hi = mid
        else:
            lo, best = mid, (em, trial)
    return best


def _span(fit: _Fit, ta: float, tb: float) -> list[tuple[float, np.ndarray, int]]:
    """As few segments as fit between two nodes: [(end parameter, control points, order)].

    The order of contact a segment keeps with the curve at its ends: 2, the curve's curvature
    (G2 lengths, planar cubics), 1, its tangents (G1), 0, only its points.  The highest order is
    sought first; where no segment of that order fits from a node on, the next one is allowed
    for that segment.
    """
    best_order = 2 if fit.degree == 3 and fit.piece.dimension == 2 else 1
    out: list[tuple[float, np.ndarray, int]] = []
    start = fit.ends(ta)[0]
    while start.t < tb:
        found = None
        for need in range(best_order, -1, -1):
            found = _longest(fit, start, tb, need)
            if found is not None:
                break
        if found is None:  # not even 2^-12 of the gap fits: the shortest piece tried, as it is
            end = fit.ends(start.t + (tb - start.t) * 2.0**-_BISECTIONS)[0]
            found = end, _segment(fit, start, end)
        end, (ctrl, order) = found
        out.append((end.t, ctrl, order))
        start = end
    k = len(out)
    if k == 1:
        return out
    # the same count spread evenly, if it fits with orders as high: a balanced outline
    grid = np.linspace(ta, tb, k + 1)
    ends = fit.ends(grid)
    even = [_fits(fit, ends[i], ends[i + 1], min(o for _, _, o in out)) for i in range(k)]
    if all(e is not None for e in even) and sum(e[1] for e in even if e is not None) >= sum(o for _, _, o in out):
        return [(float(grid[i + 1]), e[0], e[1]) for i, e in enumerate(even) if e is not None]
    return out


def _verified(fit: _Fit, ta: float, tb: float) -> list[tuple[float, np.ndarray, float]]:
    """:func:`_span`, then every segment measured at 8x the trial samples; one that is above the
    limit there is fitted again with those samples (a feature between the trial samples).
    [(end parameter, control points, fine measure)]."""
    fine = _Fit(fit.piece, fit.degree, fit.limit, fit.size, fit.samples * 8)
    out: list[tuple[float, np.ndarray, float]] = []
    t0 = ta
    for t1, ctrl, _order in _span(fit, ta, tb):
        err = _segment_error(fit.piece, ctrl, t0, t1, fine.samples, refine=True)
        if err <= fit.limit:
            out.append((t1, ctrl, err))
        else:
            u0 = t0
            for u1, c, _o in _span(fine, t0, t1):
                out.append((u1, c, _segment_error(fit.piece, c, u0, u1, fine.samples, refine=True)))
                u0 = u1
        t0 = t1
    return out


# --- cubic chains by least squares (G2 at a free curvature) ------------------------------------


#: Weights of the curvature jumps in the least-squares chain, in turn (a continuation, each fit
#: starting from the last): a relative jump of this much costs as much as a distance of the trial
#: limit.  A stiff weight from the start leaves Levenberg–Marquardt far from the best G2 chain
#: (0.7 against 0.21 font units on a DejaVu "O", measured); the last all but closes the jumps,
#: and the exact projection (:func:`_project_g2`) closes them.
_JUMP_SCALES = (1e-1, 1e-2, 1e-3, 1e-5)
#: Newton steps of the closest points per residual evaluation of a chain (warm-started from the last).
_CHAIN_NEWTON = 2
#: Levenberg–Marquardt iterations of one chain fit, and rounds of node insertion.
_LM_ITERATIONS, _INSERT_ROUNDS = 30, 40


def _chain_controls(pts: np.ndarray, tan: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cubic controls (k, 4, d) from node points (k + 1, d), unit tangents and handle lengths."""
    return np.stack([pts[:-1], pts[:-1] + a[:, None] * tan[:-1], pts[1:] - b[:, None] * tan[1:], pts[1:]], axis=1)


def _combine(w: tuple[np.ndarray, ...], ctrl: np.ndarray) -> np.ndarray:
    """sum_i w[i][k, m] * ctrl[k, i, :] -> (k, m, d): a Bernstein sum without einsum's overhead."""
    out = w[0][..., None] * ctrl[:, None, 0, :]
    for i in range(1, len(w)):
        out = out + w[i][..., None] * ctrl[:, None, i, :]
    return out


def _dot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    out = x[..., 0] * y[..., 0]
    for i in range(1, x.shape[-1]):
        out = out + x[..., i] * y[..., i]
    return out


def _closest_u(ctrl: np.ndarray, q: np.ndarray, u: np.ndarray, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Closest parameters on each segment (k, 4, d) of its samples q (k, m, d), Newton from u
    (k, m); and the closest points."""
    d1c = 3.0 * np.diff(ctrl, axis=1)
    d2c = 2.0 * np.diff(d1c, axis=1)
    for _ in range(steps):
        v = 1.0 - u
        b0 = _combine((v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u), ctrl)
        b1 = _combine((v * v, 2.0 * u * v, u * u), d1c)
        b2 = _combine((v, u), d2c)
        diff = b0 - q
        f = _dot(diff, b1)
        fp = _dot(b1, b1) + _dot(diff, b2)
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.clip(u - np.nan_to_num(np.where(fp > 0, f / fp, 0.0)), 0.0, 1.0)
    v = 1.0 - u
    return u, _combine((v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u), ctrl)


def _end_kappas(pts: np.ndarray, tan: np.ndarray, a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, ...]:
    """Planar cubic end curvatures κ(0) = (2/3)(d0 - b c)/a², κ(1) = (2/3)(d1 - a c)/b² and their
    derivatives in log a, log b: (k0, dk0/dlog a, dk0/dlog b, k1, dk1/dlog a, dk1/dlog b)."""
    t0, t1 = tan[:-1], tan[1:]
    dvec = pts[1:] - pts[:-1]
    c, d0, d1 = _cross(t0, t1), _cross(t0, dvec), _cross(dvec, t1)
    k0 = (2.0 / 3.0) * (d0 - b * c) / a**2
    k1 = (2.0 / 3.0) * (d1 - a * c) / b**2
    return k0, -2.0 * k0, -(2.0 / 3.0) * c * b / a**2, k1, -(2.0 / 3.0) * c * a / b**2, -2.0 * k1


def _fit_chain(piece: BSpline, nodes: np.ndarray, a: np.ndarray, b: np.ndarray, limit: float, size: float,
               periodic: bool, g2: bool, jump_scale: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Handle lengths of a cubic chain through the nodes (curve parameters) that fit the curve in
    least squares, with the curvature jumps at the joins penalised (G2 at a free curvature).

    Levenberg–Marquardt on log a, log b (the lengths stay positive); residuals: the distances of
    24 curve samples per segment from the segment (closest points by Newton's method, the
    Jacobian n . dB/dx at them), and the curvature jumps at interior joins (and the seam of a
    periodic piece) weighted by limit / (jump_scale (|κ| + 1/size)).  The
    normal matrix is block-tridiagonal (cyclic for a periodic piece, folded into a band): each
    iteration is one banded solve, O(k).
    """
    import scipy.linalg

    k = nodes.size - 1
    d = piece._derivatives(nodes, 2)
    pts = d[0]
    tan = d[1] / np.linalg.norm(d[1], axis=1)[:, None]
    kap_curve = np.abs(_kappa(d[1], d[2]))
    v = (np.arange(_TRIAL_SAMPLES) + 0.5) / _TRIAL_SAMPLES
    q = piece._evaluate((nodes[:-1, None] + np.diff(nodes)[:, None] * v[None, :]).ravel()).reshape(k, v.size, -1)
    u = np.broadcast_to(v, (k, v.size)).copy()
    planar = piece.dimension == 2
    joins = np.arange(1, k) if not periodic else np.arange(k)  # join j: end of segment j - 1, start of j
    if not (g2 and planar):
        joins = np.zeros(0, int)
    wj = limit / (jump_scale * (kap_curve[joins] + 1.0 / size))

    def residuals(la: np.ndarray, lb: np.ndarray, uu: np.ndarray, steps: int = _CHAIN_NEWTON):
        ea, eb = np.exp(la), np.exp(lb)
        ctrl = _chain_controls(pts, tan, ea, eb)
        uu, bez = _closest_u(ctrl, q, uu, steps)
        diff = bez - q
        dist = np.linalg.norm(diff, axis=2)
        with np.errstate(divide="ignore", invalid="ignore"):
            n = np.nan_to_num(diff / dist[..., None])
        w = 1.0 - uu
        # dB/dlog a = a 3u(1-u)² T0, dB/dlog b = -b 3u²(1-u) T1
        ja = _dot(n, tan[:-1, None, :]) * (3.0 * uu * w * w) * ea[:, None]
        jb = -_dot(n, tan[1:, None, :]) * (3.0 * uu * uu * w) * eb[:, None]
        # the jump rows: four columns each (the two lengths on either side of the join)
        if not joins.size:
            return dist, ja, jb, np.zeros(0), None, uu
        k0, k0a, k0b, k1, k1a, k1b = _end_kappas(pts, tan, ea, eb)
        left = (joins - 1) % k
        jump = wj * (k1[left] - k0[joins])
        cols = np.stack([col_a[left], col_b[left], col_a[joins], col_b[joins]], axis=1)
        vals = wj[:, None] * np.stack([k1a[left], k1b[left], -k0a[joins], -k0b[joins]], axis=1)
        return dist, ja, jb, jump, (cols, vals), uu

    # unknowns in an order that makes the normal matrix banded: segment i's (log a, log b) at
    # positions 2 p(i), 2 p(i) + 1; a periodic chain is folded (0, k-1, 1, k-2, ...) so that
    # its cyclic neighbours are at most two positions apart
    if periodic:
        pos = np.where(np.arange(k) < (k + 1) // 2, 2 * np.arange(k), 2 * (k - 1 - np.arange(k)) + 1)
        band = 5
    else:
        pos = np.arange(k)
        band = 3
    col_a, col_b = 2 * pos, 2 * pos + 1
    band = min(band, 2 * k - 1)

    def normal_equations(dist, ja, jb, jump, sparse):
        """The normal matrix in LAPACK's banded storage (2 band + 1 rows) and the gradient."""
        ab = np.zeros((2 * band + 1, 2 * k))
        g = np.zeros(2 * k)

        def add(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray) -> None:
            np.add.at(ab, (band + rows - cols, cols), vals)

        add(col_a, col_a, (ja * ja).sum(axis=1))
        add(col_a, col_b, (ja * jb).sum(axis=1))
        add(col_b, col_a, (ja * jb).sum(axis=1))
        add(col_b, col_b, (jb * jb).sum(axis=1))
        g[col_a] += (ja * dist).sum(axis=1)
        g[col_b] += (jb * dist).sum(axis=1)
        if sparse is not None:
            cols, vals = sparse  # (rows, 4) each: J^T J of short rows, all pairs at once
            add(np.repeat(cols, 4, axis=1).ravel(), np.tile(cols, (1, 4)).ravel(),
                (vals[:, :, None] * vals[:, None, :]).ravel())
            np.add.at(g, cols.ravel(), (vals * jump[:, None]).ravel())
        return ab, g

    def solve(ab, diag, damping, g):
        m = ab.copy()
        m[band] += damping * diag
        try:
            return scipy.linalg.solve_banded((band, band), m, -g, check_finite=False)
        except (np.linalg.LinAlgError, ValueError):
            return np.full(g.shape, np.nan)

    la, lb = np.log(a), np.log(b)
    dist, ja, jb, jump, sparse, u = residuals(la, lb, u, _TRIAL_NEWTON)
    cost = float(np.sum(dist**2) + jump @ jump)
    damping = 1e-3
    for _ in range(_LM_ITERATIONS):
        h, g = normal_equations(dist, ja, jb, jump, sparse)
        diag = h[band] + 1e-300
        improved, gain = False, 0.0
        while damping < 1e10:
            step = solve(h, diag, damping, g)
            if not np.all(np.isfinite(step)):
                damping *= 10.0
                continue
            step = np.clip(step, -1.0, 1.0)  # a length at most e times longer or shorter per step
            nla, nlb = la + step[col_a], lb + step[col_b]
            nd, nja, njb, njump, nsparse, nu = residuals(nla, nlb, u)
            ncost = float(np.sum(nd**2) + njump @ njump)
            if ncost < cost:
                gain = cost - ncost
                la, lb, u, cost = nla, nlb, nu, ncost
                dist, ja, jb, jump, sparse = nd, nja, njb, njump, nsparse
                damping = max(damping * 0.3, 1e-9)
                improved = True
                break
            damping *= 10.0
        if not improved or gain <= 1e-10 * cost:
            break
    return np.exp(la), np.exp(lb), tan


def _project_g2(piece: BSpline, nodes: np.ndarray, a: np.ndarray, b: np.ndarray, tan: np.ndarray,
                periodic: bool, fit: _Fit) -> tuple[np.ndarray, np.ndarray]:
    """Close the remaining curvature jumps exactly: each join takes the mean of its two sides'
    curvatures and each segment's lengths solve de Boor–Höllig–Sabin's equations for its two
    end curvatures (from the fitted lengths); a segment whose equations do not solve keeps them."""
    k = nodes.size - 1
    pts = piece._evaluate(nodes)
    k0, _, _, k1, _, _ = _end_kappas(pts, tan, a, b)
    kj = np.empty(k + 1)
    kj[0], kj[-1] = k0[0], k1[-1]
    kj[1:-1] = 0.5 * (k1[:-1] + k0[1:])
    if periodic:
        kj[0] = kj[-1] = 0.5 * (k1[-1] + k0[0])
    a, b = a.copy(), b.copy()
    for i in range(k):
        e0 = _End(float(nodes[i]), pts[i], tan[i], tan[i], float(kj[i]))
        e1 = _End(float(nodes[i + 1]), pts[i + 1], tan[i + 1], tan[i + 1], float(kj[i + 1]))
        ab = _g2_lengths(e0, e1, float(a[i]), float(b[i]), 1e-3 * fit.g2_bound(kj[i], kj[i + 1]))
        if ab is not None:
            a[i], b[i] = ab
    return a, b


def _lsq_piece(fit: _Fit, nodes: list[tuple[float, str]], periodic: bool) -> list[tuple[float, np.ndarray, float, str]]:
    """The fewest cubic segments between a piece's mandatory nodes, as a least-squares chain:
    fit, measure every segment (fine samples), split the ones above the limit at their middle,
    fit again, until all are within it.  [(end parameter, control points, fine measure, kind)]."""
    piece = fit.piece
    t = np.array([x for x, _ in nodes])
    kinds = [kind for _, kind in nodes]
    speed = np.linalg.norm(piece._derivatives(t, 1)[1], axis=1)
    a = speed[:-1] * np.diff(t) / 3.0
    b = speed[1:] * np.diff(t) / 3.0
    g2 = piece.dimension == 2
    for round_ in range(_INSERT_ROUNDS):
        first = round_ == 0
        for scale in (_JUMP_SCALES if first else _JUMP_SCALES[-2:]) if g2 else _JUMP_SCALES[-1:]:
            a, b, tan = _fit_chain(piece, t, a, b, fit.limit, fit.size, periodic, g2, scale)
        if g2:
            a, b = _project_g2(piece, t, a, b, tan, periodic, fit)
        ctrl = _chain_controls(piece._evaluate(t), tan, a, b)
        errs = np.array([_segment_error(piece, ctrl[i], t[i], t[i + 1], fit.samples * 8, refine=True)
                         for i in range(len(a))])
        bad = np.flatnonzero(errs > fit.limit)
        if bad.size == 0:
            break
        # split every segment above the limit at its middle; the halves start from Hermite lengths
        mids = 0.5 * (t[bad] + t[bad + 1])
        ms = np.linalg.norm(piece._derivatives(mids, 1)[1], axis=1)
        na, nb, nt, nk = [], [], [t[0]], [kinds[0]]
        for i in range(len(a)):
            if i in set(bad.tolist()):
                j = int(np.searchsorted(bad, i))
                h0, h1 = mids[j] - t[i], t[i + 1] - mids[j]
                na += [speed_at(piece, t[i]) * h0 / 3.0, ms[j] * h1 / 3.0]
                nb += [ms[j] * h0 / 3.0, speed_at(piece, t[i + 1]) * h1 / 3.0]
                nt += [mids[j], t[i + 1]]
                nk += ["split", kinds[i + 1]]
            else:
                na.append(a[i])
                nb.append(b[i])
                nt.append(t[i + 1])
                nk.append(kinds[i + 1])
        a, b, t, kinds = np.array(na), np.array(nb), np.array(nt), nk
    return [(float(t[i + 1]), ctrl[i], float(errs[i]), kinds[i + 1]) for i in range(len(a))]


def speed_at(piece: BSpline, t: float) -> float:
    return float(np.linalg.norm(piece._derivatives(np.array([t]), 1)[1][0]))


def _chain(curve: BSpline, tolerance: float, limit: float, degree: int, extra: np.ndarray,
           extrema: bool) -> tuple[list[np.ndarray], list[float], list[str], float]:
    a, b = curve.domain
    breaks = curve_breaks(curve)
    cuts = np.concatenate([[a], breaks, [b]])
    closed = is_closed(curve)
    size = max(curve.size(), np.finfo(float).tiny)
    segs: list[np.ndarray] = []
    params: list[float] = [a]
    kinds: list[str] = ["end"]
    worst = 0.0
    for i in range(len(cuts) - 1):
        piece = sub_curve(curve, cuts[i], cuts[i + 1]) if breaks.size else curve
        pa, pb = piece.domain
        feats = _feature_nodes(piece, tolerance, extrema, periodic=closed and not breaks.size)
        fit = _Fit(piece, degree, limit, size)
        inside = [(float(x), "node") for x in extra if pa < x < pb]
        nodes = _merge_nodes([(pa, "end"), (pb, "end")] + feats + inside, piece, 0.25 * tolerance)
        greedy = [(tend, ctrl, err, kind if tend == t1 else "split")
                  for (t0, _), (t1, kind) in zip(nodes[:-1], nodes[1:]) for tend, ctrl, err in _verified(fit, t0, t1)]
        chosen = greedy
        if degree == 3 and len(greedy) > len(nodes) - 1:
            # the greedy chain split some gap between nodes: a least-squares chain (G2 at free
            # curvatures) may need fewer; the fewer wins, the chain on a tie (every join exact G2)
            chain = _lsq_piece(fit, nodes, periodic=closed and not breaks.size)
            if len(chain) <= len(greedy):
                chosen = chain
        for tend, ctrl, err, kind in chosen:
            segs.append(ctrl)
            worst = max(worst, err)
            params.append(tend)
            kinds.append(kind)
        if i < len(cuts) - 2:
            kinds[-1] = "break"
    kinds[-1] = "end"
    return segs, params, kinds, worst


def _classify_breaks(segments: np.ndarray, kinds: list[str]) -> None:
    """A break whose one-sided tangents (the segments keep the curve's) differ by more than
    :data:`fairspline.runs.CURVE_ANGLE` degrees is a corner."""
    for i, k in enumerate(kinds):
        if k != "break":
            continue
        left, right = segments[i - 1, -1] - segments[i - 1, -2], segments[i, 1] - segments[i, 0]
        cosang = float(np.dot(left, right) / (np.linalg.norm(left) * np.linalg.norm(right)))
        if np.degrees(np.arccos(np.clip(cosang, -1.0, 1.0))) > CURVE_ANGLE:
            kinds[i] = "corner"


def to_beziers(curve: BSpline, tolerance: float, degree: int = 3, *, nodes: Sequence[float] | None = None,
               extrema: bool = True) -> BezierPath:
    """The fewest Bézier segments within ``tolerance`` of ``curve``, nodes where designers expect them.

    Parameters
    ----------
    curve : BSpline
        Any fairspline curve of degree >= 2, planar or 3D, open or closed.
    tolerance : float
        Largest distance between the curve and the path, both ways, in curve units.
    degree : {3, 2}
        Cubic segments (UFO, CFF/OTF, SVG, most CAD) or quadratic ones (TrueType).
    nodes : sequence of float, optional
        Curve parameters that must be on-curve nodes too (a contour's start point, a node a
        designer placed).
    extrema : bool, default True
        In 2D, put nodes at every x and y extremum (the font rule).

    Returns
    -------
    BezierPath
        Its ``max_deviation`` is measured after the fit (each segment against its piece of the
        curve, densely, both ways); ``g2`` tells the joins where the curvature is
        equal on both sides and ``max_curvature_jump`` the largest difference among them.

    Raises
    ------
    InvalidInputError
        A curve that is not a fairspline curve of degree >= 2, a tolerance that is not positive,
        a degree other than 2 or 3, nodes outside the domain.

    Notes
    -----
    See the module docstring for the node rules, the de Boor–Höllig–Sabin G2 segments and the
    search for the fewest segments.  The deviation is measured, not certified
    (:func:`fairspline.io.to_cubic_beziers` certifies, with more segments).

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> theta = np.linspace(0, 2 * np.pi, 25)[:-1]
    >>> circle = fs.interpolate(np.c_[np.cos(theta), np.sin(theta)], closed=True).curve
    >>> path = fs.to_beziers(circle, 3e-3)  # a G2 quarter of a circle is within 2e-3 of it
    >>> path.n_segments, bool(path.g2.all())
    (4, True)
    """
    curve = _validate.check_curve(curve, min_degree=2, degree_reason=" (curvature must exist)")
    tol = _validate.as_positive_float(tolerance, "tolerance")
    if degree not in (2, 3) or isinstance(degree, bool):
        raise InvalidInputError(f"degree must be 2 (quadratic) or 3 (cubic); got {degree!r}")
    a, b = curve.domain
    extra = np.asarray([] if nodes is None else nodes, dtype=float).ravel()
    if extra.size and not np.all((extra >= a) & (extra <= b)):
        raise InvalidInputError(f"nodes must lie in the curve's domain [{a}, {b}]; got {extra.tolist()}")
    if not isinstance(extrema, bool):
        raise InvalidInputError(f"extrema must be True or False; got {extrema!r}")
    closed = is_closed(curve)
    size = max(curve.size(), np.finfo(float).tiny)
    limit = tol * (1.0 - FIT_MARGIN)
    for _ in range(_REFITS):
        segs, params, kinds, measured = _chain(curve, tol, limit, degree, extra, extrema)
        segments = np.asarray(segs)
        if measured <= tol:
            break
        limit *= 0.5 * tol / measured
    parameters = np.asarray(params)
    _classify_breaks(segments, kinds)
    # G2 at a node: both sides have (nearly) the same curvature, and the curve itself is G2 there
    k_start, k_end = _end_curvature(segments, start=True), _end_curvature(segments, start=False)
    n = len(params)
    left = np.r_[k_end[-1] if closed else np.nan, k_end]
    right = np.r_[k_start, k_start[0] if closed else np.nan]
    jump = np.abs(left - right)
    scale = np.maximum(np.abs(left), np.abs(right)) + 1.0 / size
    g2 = np.zeros(n, bool)
    if degree == 3:
        g2 = np.nan_to_num(jump, nan=np.inf) <= G2_RTOL * scale
        g2 &= np.array([k != "corner" for k in kinds])
        if not closed:
            g2[[0, -1]] = False
        else:
            g2[-1] = g2[0]
    max_jump = float(np.max(jump[g2])) if g2.any() else 0.0
    return BezierPath(segments, degree, parameters, tuple(kinds), g2, float(measured), max_jump, closed, tol)
