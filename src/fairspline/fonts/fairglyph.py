"""Fairing one glyph: free nodes, fixed nodes, or harmonize only (see the package docstring).

Per contour: the nodes are classified (a corner turns by more than ``angle`` degrees, or is
flagged not smooth where the glyph flags smooth nodes; the ends of lines are run boundaries
too), the curved segments between boundaries form smooth runs, and each run is

1. sampled densely on its Bézier pieces and interpolated (:func:`fairspline.interpolate`,
   centripetal parameters: glyph samples are uneven, and chord spacing loops at tight turns);
2. faired automatically within ``share_fair * tolerance`` (:func:`fairspline.fair`, ends
   ``"G1"`` between boundaries, so the corner node and its tangent direction stay; a contour
   without boundaries is one periodic run);
3. written back: free nodes -- as few cubics as fit within ``share_fit * tolerance``
   (:func:`fairspline.to_beziers`, the contour's start point kept as a node); fixed nodes --
   every node, node type and point count stays and only the off-curve points move
   (:func:`fit_fixed_nodes`): fitted by least squares to the faired curve with G1 and G2 at
   every smooth node as heavily weighted residuals.  (For a cubic P0 P1 P2 P3 with
   P1 = P0 + a T0, P2 = P3 - b T1, D = P3 - P0, G2 to given end curvatures is the system of
   de Boor, Höllig & Sabin, "High accuracy geometric Hermite interpolation", CAGD 4, 1987:
   3/2 κ0 a² = T0 × D - b (T0 × T1), 3/2 κ1 b² = D × T1 - a (T0 × T1).  Solving it per segment
   with the faired curve's tangents and curvatures pins both lengths, and one cubic between
   the input's nodes then strayed 6 font units from an "O" of DejaVu Sans; leaving the tangent
   and curvature at each node free, shared by its two sides, keeps G2 and fits within 0.6.)

Harmonize only moves each smooth node P along its handle line AB to |AP| / |PB| =
sqrt(c_a h_a / (c_b h_b)), h the distances of the far control points from the line AB and c =
2/3 (cubic) or 1/2 (quadratic): the end curvature of a Bézier of degree n is (n-1)/n h / d².

The result is accepted only when its measured deviation from the original outline
(:func:`fairspline.fonts.measure.outline_deviation`) is within the tolerance; otherwise the
fairing share is halved (twice), then the contour is kept as it was.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .measure import (
    contour_pieces,
    count_curvature_extrema,
    end_curvature,
    extrema_off_nodes,
    node_tangents,
    outline_deviation,
    pieces,
    turn_angle,
)
from .model import Contour, Glyph, Point

__all__ = ["fair_glyph", "GlyphResult", "GlyphReport", "NODE_MODES", "DEFAULT_ANGLE", "harmonize_contour",
           "fit_fixed_nodes", "boundaries", "corner_nodes", "SHARE_FAIR_FIXED", "G2_RTOL", "SAMPLES_PER_PIECE",
           "g2_report", "SHARE_FAIR", "PARAMETRIZATIONS", "new_corners", "USE_AXIS"]

NODE_MODES = ("free", "fixed")
#: Corner angle of nodes, degrees: one-sided tangents differing by more make a corner.  Not
#: smaller: TrueType's integer off-curve points leave kinks of 1-3.4 degrees at smooth nodes
#: of DejaVu Sans ("asciitilde"), and a short run between two such "corners" looped when faired.
DEFAULT_ANGLE = 5.0
#: Share of the tolerance given to the fairing (the rest: the Bézier fit and cu2qu).
SHARE_FAIR = 0.7
#: The same with fixed nodes: they stay on the input outline, so the faired curve must stay closer.
SHARE_FAIR_FIXED = 0.4
#: Relative curvature jump below which a smooth node counts as G2.
G2_RTOL = 1e-3
#: Samples of a cubic piece of a run (a quadratic piece: half as many, at least 3).
SAMPLES_PER_PIECE = 8
#: Fixed nodes: hold the horizontal/vertical tangent of the input's extremum nodes (so they stay
#: at the extrema).  Off: on DejaVu Sans' "S" at 2 units the fit then strayed 2.58 units from
#: the input (1.71 without); fixed-node results may have x/y extrema inside segments
#: (``GlyphReport.extrema_off_nodes_after``).
USE_AXIS = False
#: Parametrizations tried for each run's interpolant (the one nearer to the outline is faired).
#: Centripetal only: choosing the nearer of chord and centripetal per run gave, on the test
#: subset at 2 units, 204 nodes and 168 curvature extrema after against 190 and 165.
PARAMETRIZATIONS: tuple[str, ...] = ("centripetal",)


@dataclass
class GlyphReport:
    """What fairing did to one glyph (font units, degrees, seconds)."""

    glyph: str
    status: str = "unchanged"  # "faired", "harmonized", "unchanged", "empty", "components", "kept"
    contours: int = 0
    nodes_before: int = 0
    nodes_after: int = 0
    extrema_before: int = 0
    extrema_after: int = 0
    deviation: float = 0.0
    smooth_nodes: int = 0
    g2_nodes: int = 0
    max_curvature_jump: float = 0.0
    corners: int = 0
    corner_angle_change: float = 0.0
    kept_contours: int = 0
    harmonize_skipped: int = 0
    input_nodes_kept: int = 0
    #: x/y extrema of the outline not at an on-curve node (the font rule "nodes at extremes")
    extrema_off_nodes_before: int = 0
    extrema_off_nodes_after: int = 0
    time: float = 0.0
    notes: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["notes"] = "; ".join(self.notes)
        return d


@dataclass(frozen=True)
class GlyphResult:
    glyph: Glyph
    changed: bool
    report: GlyphReport
    #: per contour, cubic segments of fixed-node output before quadratic conversion (masters)
    cubics: tuple = ()


# --------------------------------------------------------------------------------- node classes
def _flags_smooth(glyph: Glyph) -> bool:
    return any(p.smooth for c in glyph.contours for p in c.points)


def boundaries(contour: Contour, angle: float, use_flags: bool) -> list[bool]:
    """Per segment start node: True where a smooth run must stop (corner, line end, open end)."""
    segs = contour.segments()
    tans = node_tangents(contour)
    out = []
    for i in range(len(segs)):
        node = contour.points[segs[i - 1].end] if i > 0 or contour.closed else None
        corner = turn_angle(*tans[i]) > angle
        if use_flags and node is not None and not node.smooth:
            corner = True
        line = segs[i].type == "line" or (segs[i - 1].type == "line" and (i > 0 or contour.closed))
        out.append(corner or line or (not contour.closed and i == 0))
    return out


def corner_nodes(contour: Contour, angle: float) -> list[int]:
    """Indices (segment start numbers) of the nodes whose tangent turns by more than ``angle``."""
    tans = node_tangents(contour)
    return [i for i in range(len(contour.segments())) if turn_angle(*tans[i]) > angle]


# ---------------------------------------------------------------------------------- the fairing
def _sample_run(pcs_per_seg: list[list[np.ndarray]], per_piece: int) -> tuple[np.ndarray, list[int]]:
    """Samples of consecutive segments, and the sample index of each segment's start node."""
    from .measure import evaluate

    pts: list[np.ndarray] = []
    starts: list[int] = []
    for seg in pcs_per_seg:
        starts.append(sum(len(p) for p in pts))
        for pc in seg:
            m = per_piece if len(pc) == 4 else max(3, per_piece // 2)
            pts.append(evaluate(pc, np.linspace(0, 1, m, endpoint=False)))
    last = pcs_per_seg[-1][-1][-1]
    pts.append(last[None, :])
    starts.append(sum(len(p) for p in pts) - 1)
    return np.vstack(pts), starts


def _dedupe(p: np.ndarray, size: float) -> tuple[np.ndarray, np.ndarray]:
    keep = np.r_[True, np.hypot(*np.diff(p, axis=0).T) > 1e-9 * size]
    return p[keep], np.cumsum(keep) - 1


def _fair_run(samples: np.ndarray, closed: bool, tol: float, t_in: np.ndarray | None = None,
              t_out: np.ndarray | None = None, outline: np.ndarray | None = None) -> Any:
    """Interpolate a run's samples (end tangents ``t_in``, ``t_out`` of the outline: the corner's
    directions, kept by the G1 ends of the fairing) and fair it within ``tol``.

    With several :data:`PARAMETRIZATIONS` the interpolant nearer to ``outline`` (dense samples
    of the run's Béziers; two-sided nearest distances) is faired.  On the 20 smooth runs of the
    DejaVu Sans test subset the chord interpolant was nearer at its worst (0.93 against 1.27
    font units from the outline, medians 0.59 and 0.60: the quintic cannot follow the
    curvature jumps at the outline's G1 nodes), but the faired results were no better (see
    :data:`PARAMETRIZATIONS`), and centripetal stays safer where short and long pieces meet.
    """
    from scipy.spatial import cKDTree

    import fairspline as fs

    grads = {} if closed else {i: v for i, v in ((0, t_in), (len(samples) - 1, t_out)) if v is not None and v.any()}
    best = None
    for par in PARAMETRIZATIONS:
        fit = fs.interpolate(samples[:-1] if closed else samples, parametrization=par, closed=closed,
                             gradients=grads or None, magnitude="natural" if grads else None)
        if outline is None or len(PARAMETRIZATIONS) == 1:
            best = (0.0, fit)
            break
        lo, hi = fit.curve.domain
        pts = np.asarray(fit.curve.evaluate(np.linspace(lo, hi, 20 * len(samples))), dtype=float)
        dev = max(float(cKDTree(outline).query(pts)[0].max()), float(cKDTree(pts).query(outline)[0].max()))
        if best is None or dev < best[0]:
            best = (dev, fit)
    assert best is not None
    fit = best[1]
    res = fs.fair(fit.curve, tolerance=tol, ends="G1", points=samples)
    return res.curve, np.asarray(fit.params, dtype=float)


def _to_cubics(curve: Any, tol: float, nodes: list[float]) -> np.ndarray:
    """Few cubic Béziers of a faired run (:func:`fairspline.to_beziers`: nodes at its extrema and
    inflections and at ``nodes``, G2 joins)."""
    from ..beziers import to_beziers

    return np.asarray(to_beziers(curve, tol, 3, nodes=nodes or None).segments, dtype=float)


def _split_cubic(c: np.ndarray, u: float) -> tuple[np.ndarray, np.ndarray]:
    a = c.copy()
    left, right = [a[0]], [a[-1]]
    while len(a) > 1:
        a = (1 - u) * a[:-1] + u * a[1:]
        left.append(a[0])
        right.append(a[-1])
    return np.array(left), np.array(right[::-1])


def _rotate_to(cubics: np.ndarray, q: np.ndarray, snap: float = 0.0) -> np.ndarray:
    """A closed chain of cubics started at the point of the chain nearest to ``q`` (a node);
    at an existing node of the chain instead when one is within ``snap`` of ``q`` (so the
    contour's start point does not add a node beside an extremum the fairing moved a little)."""
    from .measure import evaluate

    if snap > 0 and len(cubics):
        dn = np.hypot(*(cubics[:, 0] - q).T)
        k0 = int(np.argmin(dn))
        if dn[k0] <= snap:
            return np.concatenate([cubics[k0:], cubics[:k0]])

    u = np.linspace(0, 1, 65)
    best = (math.inf, 0, 0.0)
    for k, c in enumerate(cubics):
        d = np.hypot(*(evaluate(c, u) - q).T)
        j = int(np.argmin(d))
        if d[j] < best[0]:
            best = (float(d[j]), k, float(u[j]))
    _, k, uu = best
    if uu >= 1.0:
        k, uu = (k + 1) % len(cubics), 0.0
    if uu <= 1e-9:
        return np.concatenate([cubics[k:], cubics[:k]])
    a, b = _split_cubic(cubics[k], uu)
    return np.concatenate([b[None], cubics[k + 1:], cubics[:k], a[None]])


def _project(curve: Any, q: np.ndarray, t0: float, lo: float, hi: float) -> float:
    t = float(t0)
    for _ in range(20):
        r = np.asarray(curve.evaluate(t), dtype=float).reshape(-1) - q
        d1 = np.asarray(curve.evaluate(t, 1), dtype=float).reshape(-1)
        d2 = np.asarray(curve.evaluate(t, 2), dtype=float).reshape(-1)
        g, h = float(r @ d1), float(d1 @ d1 + r @ d2)
        if h <= 0:
            break
        step = g / h
        t = min(hi, max(lo, t - step))
        if abs(step) < 1e-12 * max(1.0, abs(hi - lo)):
            break
    return t


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def fit_fixed_nodes(types: list[str], polys: list[np.ndarray], targets: list[np.ndarray], closed: bool,
                    t_in: np.ndarray | None, t_out: np.ndarray | None, tol: float, size: float,
                    axis: list[np.ndarray | None] | None = None) -> list[np.ndarray]:
    """The off-curve points of a run of segments between fixed nodes, fitted to the faired curve.

    ``polys[j]``: segment j's control points (its nodes first and last, which stay); the
    off-curve points (2 of a cubic, k of a TrueType qcurve: the node count, the types and the
    point count all stay) are the unknowns, started from the input's.  Least squares over:
    the distance of each segment's pieces, at parameters re-estimated as the nearest points,
    from ``targets[j]`` (samples of the faired curve between the nodes, in units of tol / 10);
    G1 at the run's interior nodes (sine of the tangent break, in units of 1e-7) and G2
    (relative curvature jump, in units of 1e-5); and the run's end tangents ``t_in`` / ``t_out``
    (the corners' directions, in units of 1e-7); ``axis[j]``, where given, the horizontal or
    vertical tangent of an interior node at an x or y extremum of the input, which it keeps (so
    the node stays at the extremum, the font rule).  This is the least-squares variant of the
    two-equation curvature condition of de Boor, Höllig & Sabin (module docstring): the
    tangent and curvature at each node are left free, shared by both sides.
    """
    from scipy.optimize import least_squares

    from .measure import _direction, evaluate
    from .model import Segment

    m = len(polys)
    sizes = [len(p) - 2 for p in polys]
    offs = np.cumsum([0] + sizes)

    def build(x: np.ndarray) -> list[np.ndarray]:
        out = []
        for j, p in enumerate(polys):
            q = p.copy()
            q[1:-1] = x[2 * offs[j]: 2 * offs[j + 1]].reshape(-1, 2)
            out.append(q)
        return out

    def pcs(q: np.ndarray, typ: str) -> list[np.ndarray]:
        return pieces(Segment(typ, q, 0))

    us: list[list[np.ndarray]] = []
    tgt: list[list[np.ndarray]] = []

    def assign(polys_now: list[np.ndarray]) -> None:
        us.clear()
        tgt.clear()
        uu = np.linspace(0, 1, 129)
        for j, q in enumerate(polys_now):
            ps = pcs(q, types[j])
            dense = np.vstack([evaluate(pc, uu) for pc in ps])
            d = np.hypot(dense[:, 0][None] - targets[j][:, 0][:, None], dense[:, 1][None] - targets[j][:, 1][:, None])
            k = np.argmin(d, axis=1)
            us.append([uu[k[k // 129 == i] % 129] for i in range(len(ps))])
            tgt.append([targets[j][k // 129 == i] for i in range(len(ps))])

    def res(x: np.ndarray) -> np.ndarray:
        qs = build(x)
        r = []
        allp = []
        for j, q in enumerate(qs):
            ps = pcs(q, types[j])
            allp.append(ps)
            for pc, u, t in zip(ps, us[j], tgt[j]):
                if len(u):
                    r.append(((evaluate(pc, u) - t) / (0.1 * tol)).ravel())
        joins = range(m) if closed else range(1, m)
        for j in joins:
            a, b = allp[j - 1][-1], allp[j][0]
            da, db = _direction(a, True), _direction(b, False)
            ka, kb = end_curvature(a, True), end_curvature(b, False)
            r.append(np.array([_cross(da, db) / 1e-7,
                               (ka - kb) / (0.5 * abs(ka + kb) + 1.0 / size) / 1e-5]))
            aj = axis[j] if axis is not None else None
            if aj is not None:  # a node at an extremum stays one
                r.append(np.array([_cross(aj, db) / 1e-7]))
        if t_in is not None and t_in.any():
            r.append(np.array([_cross(t_in, _direction(allp[0][0], False)) / 1e-7]))
        if t_out is not None and t_out.any():
            r.append(np.array([_cross(t_out, _direction(allp[-1][-1], True)) / 1e-7]))
        return np.concatenate(r)

    x = np.concatenate([p[1:-1].ravel() for p in polys])
    for _ in range(3):  # fit, then re-estimate the targets' parameters as their nearest points
        assign(build(x))
        x = least_squares(res, x, x_scale=size / 100, max_nfev=50 * len(x)).x
    return build(x)


@dataclass
class _Run:
    segs: list[int]  # segment numbers in order
    closed: bool  # one periodic run: the whole contour


def _runs(contour: Contour, bnd: list[bool]) -> list[_Run]:
    segs = contour.segments()
    n = len(segs)
    curved = [s.type != "line" for s in segs]
    if not any(bnd):
        return [_Run(list(range(n)), True)] if contour.closed else [_Run(list(range(n)), False)]
    runs: list[_Run] = []
    starts = [i for i in range(n) if bnd[i]]
    for k, s in enumerate(starts):
        if not contour.closed and k + 1 == len(starts):
            e = n
        else:
            e = starts[(k + 1) % len(starts)]
        idx = list(range(s, e)) if e > s else list(range(s, n)) + list(range(0, e))
        run: list[int] = []
        for i in idx:
            if curved[i]:
                run.append(i)
            elif run:
                runs.append(_Run(run, False))
                run = []
        if run:
            runs.append(_Run(run, False))
    return runs


def _assemble(contour: Contour, seg_points: list[tuple[str, np.ndarray]], smooth_at: list[bool],
              names: list[str | None]) -> Contour:
    """Contour points from segments in order from the start node: (type, control points with
    both nodes).  ``smooth_at[i]``: the start node of segment i is smooth; ``names`` likewise."""
    pts: list[Point] = []
    n = len(seg_points)
    if contour.closed:
        t_last = seg_points[-1][0]
        s0 = seg_points[0][1][0]
        pts.append(Point(float(s0[0]), float(s0[1]), t_last, smooth_at[0], names[0]))
        for i, (typ, cp) in enumerate(seg_points):
            for q in cp[1:-1]:
                pts.append(Point(float(q[0]), float(q[1])))
            if i + 1 < n:
                e = cp[-1]
                pts.append(Point(float(e[0]), float(e[1]), typ, smooth_at[i + 1], names[i + 1]))
    else:
        s0 = seg_points[0][1][0]
        pts.append(Point(float(s0[0]), float(s0[1]), "move", False, names[0]))
        for i, (typ, cp) in enumerate(seg_points):
            for q in cp[1:-1]:
                pts.append(Point(float(q[0]), float(q[1])))
            e = cp[-1]
            pts.append(Point(float(e[0]), float(e[1]), typ, smooth_at[i + 1] if i + 1 < n else False,
                             names[i + 1] if i + 1 < len(names) else None))
    return Contour(tuple(pts))


def _node_names(contour: Contour) -> list[str | None]:
    segs = contour.segments()
    names = [contour.points[segs[i - 1].end].name if (i > 0 or contour.closed) else contour.points[0].name
             for i in range(len(segs))]
    if not contour.closed:
        names.append(contour.points[segs[-1].end].name)
    return names


def _fair_contour(contour: Contour, tol: float, nodes: str, angle: float, use_flags: bool, size: float,
                  share: float, also_fixed: bool = False
                  ) -> tuple[Contour, list[np.ndarray | None], list[bool], Contour | None]:
    """One contour faired (free or fixed nodes); also the per-segment cubic (fixed mode) and,
    per node, whether it was a smooth interior node of a run."""
    segs = contour.segments()
    n = len(segs)
    bnd = boundaries(contour, angle, use_flags)
    runs = _runs(contour, bnd)
    pcs = [pieces(s) for s in segs]
    out: list[list[tuple[str, np.ndarray]]] = [[(s.type, np.asarray(s.points, dtype=float))] for s in segs]
    cubic_of: list[np.ndarray | None] = [None] * n
    interior = [False] * (n + (0 if contour.closed else 1))
    tans = node_tangents(contour)
    orig_smooth = [turn_angle(*tans[i]) <= angle for i in range(n)]
    tol_fair = share * tol
    tol_fit = max(0.5 * (1 - share) * tol, 1e-3 * tol)
    free_chain: dict[int, np.ndarray] = {}
    for run in runs:
        sample, starts = _sample_run([pcs[i] for i in run.segs], SAMPLES_PER_PIECE)
        sample, remap = _dedupe(sample, size)
        starts = [int(remap[s]) for s in starts]
        t_in = None if run.closed else tans[run.segs[0]][1]
        t_out = None if run.closed else tans[(run.segs[-1] + 1) % n][0] if (run.segs[-1] + 1 < n or contour.closed) \
            else tans[-1][0]
        from .measure import evaluate

        outline = np.vstack([evaluate(pc, np.linspace(0, 1, 65)) for i in run.segs for pc in pcs[i]])
        curve, params = _fair_run(sample, run.closed, tol_fair, t_in, t_out, outline)
        for i in run.segs[1:]:
            interior[i] = True
        if run.closed:
            interior[0] = True
        if nodes == "free":
            # the contour's start point inside the run is put back as a node by _assemble_free:
            # at the chain's nearest node within the tolerance, else where the chain passes
            cubics = _to_cubics(curve, tol_fit, [])
            if run.closed:
                cubics = _rotate_to(cubics, np.asarray(segs[0].points[0], dtype=float), tol)
            free_chain[run.segs[0]] = cubics
            if not also_fixed:
                continue
        # fixed nodes: the faired curve's parameters nearest to the nodes, its samples between them
        lo_k, hi_k = float(curve.knots[curve.degree]), float(curve.knots[-curve.degree - 1])
        ts_nodes: list[float] = []
        for j in range(len(run.segs) + (0 if run.closed else 1)):
            t0 = float(params[min(starts[j], len(params) - 1)])
            q = np.asarray(segs[run.segs[j]].points[0] if j < len(run.segs) else segs[run.segs[-1]].points[-1],
                           dtype=float)
            ts_nodes.append(_project(curve, q, t0, lo_k, hi_k) if (run.closed or 0 < j < len(run.segs)) else t0)
        if run.closed:
            ts_nodes.append(ts_nodes[0])
        targets = []
        for j in range(len(run.segs)):
            ta, tb = ts_nodes[j], ts_nodes[j + 1]
            if run.closed and tb <= ta:
                tb += hi_k - lo_k
            ts = np.linspace(ta, tb, 18)[1:-1]
            if run.closed:
                ts = lo_k + np.mod(ts - lo_k, hi_k - lo_k)
            targets.append(np.asarray(curve.evaluate(ts), dtype=float).reshape(-1, 2))
        polys = [np.asarray(segs[i].points, dtype=float) for i in run.segs]
        fixed_in = None if run.closed else tans[run.segs[0]][1]
        fixed_out = None if run.closed else t_out
        axis: list[np.ndarray | None] = []
        for i in run.segs:  # nodes whose input tangent is horizontal or vertical: extrema
            t, t_in_i = tans[i][1], tans[i][0]
            aligned = t.any() and min(abs(t[0]), abs(t[1])) < 1e-9 and t_in_i.any() and abs(_cross(t, t_in_i)) < 1e-9
            axis.append(t.copy() if aligned else None)
        fitted = fit_fixed_nodes([segs[i].type for i in run.segs], polys, targets, run.closed, fixed_in, fixed_out,
                                 tol, size, axis if USE_AXIS else None)
        for j, i in enumerate(run.segs):
            cubic_of[i] = fitted[j]
            out[i] = [(segs[i].type, fitted[j])]
    fixed = None
    if nodes == "fixed" or also_fixed:
        flat = [x for o in out for x in o]
        smooth_at = [contour.points[segs[i - 1].end].smooth if (i > 0 or contour.closed) else False for i in range(n)]
        smooth_at = [sm or interior[i] or orig_smooth[i] for i, sm in enumerate(smooth_at)]
        if not contour.closed:
            smooth_at.append(False)
        fixed = _assemble(contour, flat, smooth_at, _node_names(contour))
    if nodes == "free":
        free = _assemble_free(contour, segs, runs, free_chain, out, interior, orig_smooth, bnd, tol)
        return free, cubic_of, interior, fixed
    assert fixed is not None
    return fixed, cubic_of, interior, None


def _cu2qu(cubic: np.ndarray, err: float) -> np.ndarray:
    from fontTools.cu2qu import curve_to_quadratic

    q = np.asarray(curve_to_quadratic([tuple(p) for p in cubic], err), dtype=float)
    q[0], q[-1] = cubic[0], cubic[-1]
    return q


def _assemble_free(contour: Contour, segs: list, runs: list[_Run], chains: dict[int, np.ndarray],
                   out: list, interior: list[bool], orig_smooth: list[bool], bnd: list[bool],
                   snap: float = 0.0) -> Contour:
    n = len(segs)
    items: list[tuple[str, np.ndarray, bool]] = []  # (type, control points, start node smooth)
    first_of = {r.segs[0]: r for r in runs}
    in_run = {i for r in runs for i in r.segs}
    i = 0
    # walk segments from the start, a run emitted where it begins; a run wrapping over the
    # start (closed contour, first node inside the run) is split at the start node
    wrap = next((r for r in runs if not r.closed and 0 in r.segs[1:]), None)
    wrap_tail: list[np.ndarray] = []
    if wrap is not None:
        chain = chains[wrap.segs[0]]
        q = np.asarray(segs[0].points[0], dtype=float)
        rot = _rotate_to(chain, q, snap)
        # rot starts at the start node; the part before the wrap run's first segment is its head
        start_of_run = np.asarray(segs[wrap.segs[0]].points[0], dtype=float)
        k = int(np.argmin([np.hypot(*(c[0] - start_of_run)) for c in rot]))
        head, wrap_tail = list(rot[:k]), list(rot[k:])
        for c in head:
            items.append(("curve", c, True))
    while i < n:
        if i in first_of and first_of[i] is not wrap:
            r = first_of[i]
            for j, c in enumerate(chains[i]):
                items.append(("curve", c, True if j else (orig_smooth[i] if not r.closed else True)))
            i = r.segs[-1] + 1 if not r.closed else n
            continue
        if wrap is not None and i == wrap.segs[0]:
            for j, c in enumerate(wrap_tail):
                items.append(("curve", c, True if j else orig_smooth[i]))
            break
        if i in in_run:
            i += 1
            continue
        items.append((segs[i].type, np.asarray(segs[i].points, dtype=float), orig_smooth[i]))
        i += 1
    # snap the joins: consecutive pieces share their node exactly
    for k in range(1, len(items)):
        items[k][1][0] = items[k - 1][1][-1]
    if contour.closed and items:
        items[-1][1][-1] = items[0][1][0]
    smooth_at = [bool(s) for _, _, s in items] + ([] if contour.closed else [False])
    names: list[str | None] = [None] * len(smooth_at)
    return _assemble(contour, [(t, c) for t, c, _ in items], smooth_at, names)


# -------------------------------------------------------------------------------- harmonize
def harmonize_contour(contour: Contour, tol: float, angle: float) -> tuple[Contour, int]:
    """Move each smooth node between two curved segments so that its curvature is equal on both
    sides (module docstring); returns the contour and how many nodes were left because the
    move would exceed ``tol``."""
    pts = contour.points
    n = len(pts)
    xy = contour.xy()
    orig = xy.copy()
    if n < 3 or not contour.nodes:
        return contour, 0
    tans = node_tangents(contour)
    segs = contour.segments()
    cand = []
    for i in range(len(segs)):
        if not (i > 0 or contour.closed):
            continue
        node = segs[i - 1].end
        if segs[i - 1].type == "line" or segs[i].type == "line":
            continue
        if turn_angle(*tans[i]) > angle:
            continue
        if pts[(node - 1) % n].type is not None or pts[(node + 1) % n].type is not None:
            continue
        cand.append((node, segs[i - 1].type, segs[i].type))
    skipped: set[int] = set()

    def far(j: int, step: int, typ: str) -> tuple[np.ndarray, float]:
        a = (j + step) % n
        f = (j + 2 * step) % n
        if typ == "curve":
            return xy[f], 2.0 / 3.0
        if pts[f].type is not None:
            return xy[f], 0.5
        return 0.5 * (xy[f] + xy[a]), 0.5

    for _ in range(50):
        moved = 0.0
        for node, tin, tout in cand:
            if node in skipped:
                continue
            A, B = xy[(node - 1) % n], xy[(node + 1) % n]
            fa, ca = far(node, -1, tin)
            fb, cb = far(node, +1, tout)
            AB = B - A
            L = float(np.hypot(*AB))
            if L < 1e-12:
                continue
            ha, hb = abs(_cross(AB, fa - A)) / L, abs(_cross(AB, fb - A)) / L
            if ha < 1e-9 * L or hb < 1e-9 * L:
                continue
            r = math.sqrt(ca * ha / (cb * hb))
            new = A + AB * (r / (1 + r))
            if float(np.hypot(*(new - orig[node]))) > tol:
                skipped.add(node)
                xy[node] = orig[node]
                continue
            moved = max(moved, float(np.hypot(*(new - xy[node]))))
            xy[node] = new
        if moved < 1e-10:
            break
    return contour.with_xy(xy), len(skipped)


# ------------------------------------------------------------------------------------ reports
def g2_report(contour: Contour, angle: float, size: float) -> tuple[int, int, float]:
    """(smooth nodes between curved segments, of which G2, the largest relative curvature jump)."""
    segs = contour.segments()
    tans = node_tangents(contour)
    smooth = g2 = 0
    worst = 0.0
    for i in range(len(segs)):
        if not (i > 0 or contour.closed):
            continue
        if segs[i - 1].type == "line" or segs[i].type == "line" or turn_angle(*tans[i]) > angle:
            continue
        ka = end_curvature(pieces(segs[i - 1])[-1], True)
        kb = end_curvature(pieces(segs[i])[0], False)
        jump = abs(ka - kb) / max(abs(ka), abs(kb), 1.0 / size)
        smooth += 1
        worst = max(worst, jump)
        g2 += int(jump <= G2_RTOL)
    return smooth, g2, worst


def _corner_change(before: Contour, after: Contour, angle: float) -> tuple[int, float]:
    """Corners of ``before`` and the largest change (degrees) of their one-sided tangents in
    ``after`` (the node at the same place)."""
    tb = node_tangents(before)
    ta = node_tangents(after)
    sb, sa = before.segments(), after.segments()
    pos_a = np.array([s.points[0] for s in sa]) if sa else np.zeros((0, 2))
    count, worst = 0, 0.0
    for i, s in enumerate(sb):
        if turn_angle(*tb[i]) <= angle:
            continue
        count += 1
        d = np.hypot(*(pos_a - s.points[0]).T)
        j = int(np.argmin(d))
        if d[j] > 1e-6 * max(1.0, float(np.max(np.abs(pos_a)))):
            worst = max(worst, 180.0)
            continue
        for v, w in ((tb[i][0], ta[j][0]), (tb[i][1], ta[j][1])):
            if v.any() and w.any():
                worst = max(worst, turn_angle(v, w))
    return count, worst


def new_corners(before: Contour, after: Contour, angle: float) -> int:
    """Nodes of ``after`` whose tangent turns by more than ``angle`` degrees where ``before``
    has no corner at the same place (a kink or a loop made by the fairing)."""
    tb, ta = node_tangents(before), node_tangents(after)
    sb, sa = before.segments(), after.segments()
    corners = np.array([s.points[0] for i, s in enumerate(sb) if turn_angle(*tb[i]) > angle]).reshape(-1, 2)
    count = 0
    for i, s in enumerate(sa):
        if turn_angle(*ta[i]) > angle:
            if not len(corners) or float(np.min(np.hypot(*(corners - s.points[0]).T))) > 1e-6:
                count += 1
    return count


def _size(glyph: Glyph) -> float:
    xy = np.vstack([c.xy() for c in glyph.contours]) if glyph.contours else np.zeros((1, 2))
    return float(np.hypot(*np.ptp(xy, axis=0))) or 1.0


def fair_glyph(glyph: Glyph, tolerance: float, *, nodes: str = "free", harmonize_only: bool = False,
               angle: float = DEFAULT_ANGLE, keep_fewer: bool = False) -> GlyphResult:
    """Fair the contours of one glyph within ``tolerance`` font units (package docstring).

    ``keep_fewer`` (free nodes only): where :func:`fairspline.to_beziers` gives a contour more
    on-curve nodes than it had (it splits a segment wherever one cubic cannot be G2 at both
    ends, so a TrueType "O" of 4 nodes a contour becomes 8 or 9), the input's nodes are kept
    instead, with their off-curve points fitted to the same faired runs (the fixed-node fit),
    when that is within the tolerance; ``GlyphReport.input_nodes_kept`` counts those contours.
    Off by default: on the DejaVu Sans test subset at 2 units it gave 128 nodes (input 111,
    without it 190) but 204 curvature extrema (input 189, without it 168), the TrueType
    input's quadratic segments being kept with their curvature jumps.

    Raises
    ------
    InvalidInputError
        ``tolerance`` not a positive finite number, ``nodes`` not "free" or "fixed", ``angle``
        not in (0, 90), or ``glyph`` not a :class:`~fairspline.fonts.Glyph`.
    """
    if not isinstance(glyph, Glyph):
        raise InvalidInputError(f"glyph must be a fairspline.fonts.Glyph; got {type(glyph).__name__}")
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not (
            math.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be a positive finite number of font units; got {tolerance!r}")
    if nodes not in NODE_MODES:
        raise InvalidInputError(f"nodes must be one of {', '.join(NODE_MODES)}; got {nodes!r}")
    if not (0 < angle < 90):
        raise InvalidInputError(f"angle must be in (0, 90) degrees; got {angle!r}")
    t0 = time.perf_counter()
    rep = GlyphReport(glyph.name, contours=len(glyph.contours), nodes_before=glyph.n_nodes, nodes_after=glyph.n_nodes)
    if not glyph.contours:
        rep.status = "components" if glyph.components else "empty"
        rep.time = time.perf_counter() - t0
        return GlyphResult(glyph, False, rep)
    size = _size(glyph)
    use_flags = _flags_smooth(glyph)
    new_contours: list[Contour] = []
    cubics: list[list[np.ndarray | None]] = []
    for c in glyph.contours:
        if len(c.segments()) == 0 or not contour_pieces(c):
            new_contours.append(c)
            cubics.append([])
            continue
        if harmonize_only:
            h, skipped = harmonize_contour(c, tolerance, angle)
            rep.harmonize_skipped += skipped
            new_contours.append(h)
            cubics.append([])
            continue
        if not c.nodes and nodes == "fixed":  # a TrueType contour of implied nodes only: no node to keep
            new_contours.append(c)
            rep.kept_contours += 1
            rep.notes.append("a contour without on-curve points is kept in fixed-node mode")
            cubics.append([])
            continue
        best = None
        share = SHARE_FAIR if nodes == "free" else SHARE_FAIR_FIXED
        for _attempt in range(3):
            try:
                nc, cb, _, alt = _fair_contour(c, tolerance, nodes, angle, use_flags, size, share,
                                               also_fixed=nodes == "free" and keep_fewer)
            except Exception as exc:  # a run the core cannot fair (too short, degenerate): keep the contour
                rep.notes.append(f"contour kept ({type(exc).__name__}: {exc})")
                break
            if new_corners(c, nc, angle):  # a kink or loop the input did not have: not a fair result
                rep.notes.append("a faired run made a new corner; retried with a smaller fairing share")
                share *= 0.5
                continue
            if alt is not None and len(nc.nodes) > len(c.nodes) and outline_deviation([c], [alt]) <= tolerance \
                    and not new_corners(c, alt, angle):
                nc = alt  # the input's nodes, fitted to the same faired runs: fewer nodes, still G2
                rep.input_nodes_kept += 1
            dev = outline_deviation([c], [nc])
            if dev <= tolerance:
                best = (nc, cb)
                break
            share *= 0.5
        if best is None:
            new_contours.append(c)
            rep.kept_contours += 1
            cubics.append([])
        else:
            new_contours.append(best[0])
            cubics.append(best[1])
    out = Glyph(glyph.name, tuple(new_contours), glyph.components, glyph.width, glyph.unicodes)
    _fill_report(rep, glyph, out, angle, size)
    rep.status = "harmonized" if harmonize_only else ("faired" if rep.kept_contours < len(glyph.contours) else "kept")
    rep.time = time.perf_counter() - t0
    changed = out.contours != glyph.contours
    if not changed and rep.status == "faired":
        rep.status = "unchanged"
    return GlyphResult(out if changed else glyph, changed, rep, tuple(tuple(c) for c in cubics))


def _fill_report(rep: GlyphReport, before: Glyph, after: Glyph, angle: float, size: float) -> None:
    rep.nodes_after = after.n_nodes
    rep.extrema_before = sum(count_curvature_extrema(c, angle) for c in before.contours)
    rep.extrema_after = sum(count_curvature_extrema(c, angle) for c in after.contours)
    rep.deviation = outline_deviation(before.contours, after.contours)
    rep.extrema_off_nodes_before = sum(extrema_off_nodes(c) for c in before.contours)
    rep.extrema_off_nodes_after = sum(extrema_off_nodes(c) for c in after.contours)
    for c in after.contours:
        s, g, j = g2_report(c, angle, size)
        rep.smooth_nodes += s
        rep.g2_nodes += g
        rep.max_curvature_jump = max(rep.max_curvature_jump, j)
    for cb, ca in zip(before.contours, after.contours):
        k, w = _corner_change(cb, ca, angle)
        rep.corners += k
        rep.corner_angle_change = max(rep.corner_angle_change, w)
