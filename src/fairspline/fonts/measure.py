"""Measures of outlines, independent of the fitting: Bézier pieces, samples, the two-sided
distance between two outlines, tangents, curvature at nodes, and curvature extrema.

Every segment is reduced to Bernstein pieces: a line (degree 1), a cubic (degree 3), and a
TrueType qcurve with k off-curve points to its k quadratic pieces (implied on-curve points at
the midpoints between consecutive off-curve points, the TrueType rule).
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from .model import Contour, Glyph, Segment

__all__ = ["pieces", "contour_pieces", "evaluate", "derivative", "end_curvature", "turn_angle",
           "outline_deviation", "measure_deviation", "count_curvature_extrema", "node_tangents", "extrema_off_nodes"]


def pieces(seg: Segment) -> list[np.ndarray]:
    """The Bernstein pieces of a segment (each of shape (degree + 1, 2))."""
    p = np.asarray(seg.points, dtype=float)
    if seg.type in ("line", "move") or len(p) == 2:
        return [p[[0, -1]]]
    if seg.type == "curve":
        if len(p) == 4:
            return [p]
        if len(p) == 3:  # a curve with one off-curve point: quadratic
            return [p]
        raise ValueError(f"a cubic segment must have 2 off-curve points; got {len(p) - 2}")
    # qcurve: off-curve points p[1:-1], implied on-curves between them
    offs = p[1:-1]
    out = []
    start = p[0]
    for i, off in enumerate(offs):
        end = p[-1] if i == len(offs) - 1 else 0.5 * (off + offs[i + 1])
        out.append(np.array([start, off, end]))
        start = end
    return out


def contour_pieces(contour: Contour) -> list[np.ndarray]:
    return [pc for s in contour.segments() for pc in pieces(s)]


def _bern(n: int, u: np.ndarray) -> np.ndarray:
    k = np.arange(n + 1)
    c = np.array([math.comb(n, i) for i in k], dtype=float)
    return c * u[:, None] ** k * (1 - u[:, None]) ** (n - k)


def evaluate(piece: np.ndarray, u: np.ndarray) -> np.ndarray:
    return _bern(len(piece) - 1, np.asarray(u, dtype=float)) @ piece


def derivative(piece: np.ndarray) -> np.ndarray:
    n = len(piece) - 1
    return n * np.diff(piece, axis=0)


def end_curvature(piece: np.ndarray, at_end: bool) -> float:
    """Signed curvature at the start (or end) of a Bézier piece (0 for a line or a degenerate one)."""
    p = piece[::-1] if at_end else piece
    n = len(p) - 1
    if n < 2:
        return 0.0
    d1, d2 = p[1] - p[0], p[2] - p[1]
    L = float(np.hypot(*d1))
    if L < 1e-12:
        return 0.0
    k = (n - 1) / n * float(d1[0] * d2[1] - d1[1] * d2[0]) / L**3
    return -k if at_end else k


def _direction(piece: np.ndarray, at_end: bool) -> np.ndarray:
    p = piece[::-1] if at_end else piece
    for q in p[1:]:
        d = q - p[0]
        if np.hypot(*d) > 1e-9:
            v = d / np.hypot(*d)
            return -v if at_end else v
    return np.zeros(2)


def node_tangents(contour: Contour) -> list[tuple[np.ndarray, np.ndarray]]:
    """(incoming, outgoing) unit tangents at the start node of each segment (open contour: the
    first node's incoming and the last's outgoing are zero)."""
    segs = contour.segments()
    ps = [pieces(s) for s in segs]
    out = []
    for i in range(len(segs)):
        inc = _direction(ps[i - 1][-1], True) if (i > 0 or contour.closed) else np.zeros(2)
        out.append((inc, _direction(ps[i][0], False)))
    if not contour.closed and segs:
        out.append((_direction(ps[-1][-1], True), np.zeros(2)))
    return out


def turn_angle(inc: np.ndarray, out: np.ndarray) -> float:
    """Angle in degrees between two unit tangents (0 when either is missing)."""
    if not inc.any() or not out.any():
        return 0.0
    return math.degrees(math.atan2(abs(inc[0] * out[1] - inc[1] * out[0]), float(inc @ out)))


def _samples(pcs: Sequence[np.ndarray], step: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    pts, which, us = [], [], []
    for k, pc in enumerate(pcs):
        length = float(np.sum(np.hypot(*np.diff(pc, axis=0).T)))
        m = max(8, int(math.ceil(length / step)))
        u = np.linspace(0.0, 1.0, m + 1)
        pts.append(evaluate(pc, u))
        which.append(np.full(m + 1, k))
        us.append(u)
    return np.vstack(pts), np.concatenate(which), np.concatenate(us)


def _refine(pc: np.ndarray, q: np.ndarray, u0: float, h: float) -> float:
    """Distance from q to the piece near u0 (golden-section on [u0 - h, u0 + h])."""
    lo, hi = max(0.0, u0 - h), min(1.0, u0 + h)
    g = (math.sqrt(5) - 1) / 2

    def f(u: float) -> float:
        return float(np.hypot(*(evaluate(pc, np.array([u]))[0] - q)))

    a, b = hi - g * (hi - lo), lo + g * (hi - lo)
    fa, fb = f(a), f(b)
    for _ in range(30):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - g * (hi - lo)
            fa = f(a)
        else:
            lo, a, fa = a, b, fb
            b = lo + g * (hi - lo)
            fb = f(b)
    return min(fa, fb, f(lo), f(hi))


def _one_way(a: list[np.ndarray], b: list[np.ndarray], step: float) -> float:
    from scipy.spatial import cKDTree

    pa, _, _ = _samples(a, step)
    pb, wb, ub = _samples(b, step)
    dist, idx = cKDTree(pb).query(pa)
    worst = np.argsort(dist)[::-1][: max(20, len(dist) // 50)]
    best = 0.0
    for i in worst:
        j = idx[i]
        h = 2.0 / max(8, int(np.sum(wb == wb[j])))
        best = max(best, min(float(dist[i]), _refine(b[wb[j]], pa[i], ub[j], h)))
    return best


def outline_deviation(a: Sequence[Contour], b: Sequence[Contour], step: float = 1.0) -> float:
    """Two-sided (Hausdorff) distance between two outlines, contour by contour (same count).

    Dense samples of each (about every ``step`` units, at least 8 per piece), nearest sample
    of the other through a k-d tree, and for the worst 2 % a golden-section refinement on the
    other outline's piece (so the sample spacing does not inflate the distance).
    """
    if len(a) != len(b):
        return math.inf
    worst = 0.0
    for ca, cb in zip(a, b):
        pa, pb = contour_pieces(ca), contour_pieces(cb)
        if not pa and not pb:
            continue
        if not pa or not pb:
            return math.inf
        worst = max(worst, _one_way(pa, pb, step), _one_way(pb, pa, step))
    return worst


def measure_deviation(a: Glyph, b: Glyph) -> float:
    """Two-sided distance between the outlines of two glyphs (font units)."""
    return outline_deviation(a.contours, b.contours)


def count_curvature_extrema(contour: Contour, angle: float = 5.0, samples: int = 32) -> int:
    """Curvature extrema of a contour's curved chains (between lines and corners), counted on
    its Bézier pieces: strict sign changes of the change of the signed curvature along each
    chain, sampled ``samples`` times per piece, changes below 1e-6 of the chain's largest
    curvature ignored.  The same rule for any outline, so before and after compare."""
    segs = contour.segments()
    if not segs:
        return 0
    tans = node_tangents(contour)
    n = len(segs)
    boundary = [turn_angle(*tans[i]) > angle or segs[i].type == "line" or segs[i - 1].type == "line"
                or (not contour.closed and i == 0) for i in range(n)]
    u = np.linspace(0.0, 1.0, samples + 1)

    def kappa(pc: np.ndarray) -> np.ndarray:
        if len(pc) == 2:
            return np.zeros(len(u))
        d1 = evaluate(derivative(pc), u)
        d2 = evaluate(derivative(derivative(pc)), u) if len(pc) > 2 else np.zeros_like(d1)
        sp = np.maximum(np.hypot(*d1.T), 1e-12)
        return (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / sp**3

    starts = [i for i in range(n) if boundary[i]]
    cyclic = not starts
    if cyclic:
        starts = [0]
    total = 0
    for k, s in enumerate(starts):
        e = starts[(k + 1) % len(starts)] if (contour.closed or k + 1 < len(starts)) else n
        idx = list(range(s, e)) if e > s else list(range(s, n)) + list(range(0, e))
        if cyclic:
            idx = list(range(n))
        idx = [i for i in idx if segs[i].type != "line"]
        if not idx:
            continue
        kap = np.concatenate([kappa(pc) for i in idx for pc in pieces(segs[i])])
        d = np.diff(kap)
        d = d[np.abs(d) > 1e-6 * max(float(np.max(np.abs(kap))), 1e-12)]
        if len(d) < 2:
            continue
        sg = np.sign(d)
        total += int(np.sum(sg[1:] != sg[:-1])) + (int(sg[-1] != sg[0]) if cyclic else 0)
    return total


def extrema_off_nodes(contour: Contour, samples: int = 64, rtol: float = 1e-3) -> int:
    """x and y extrema of a contour that are not at an on-curve node: interior sign changes of
    dx/du or dy/du on a segment's pieces (a TrueType implied on-curve point is not a node: the
    sign change there counts), ignoring the last ``rtol`` of each segment's ends and
    derivatives below 1e-9 of the segment's size (straight horizontal or vertical runs)."""
    count = 0
    for seg in contour.segments():
        ps = pieces(seg)
        if len(ps) == 1 and len(ps[0]) == 2:
            continue
        size = float(np.max(np.ptp(np.asarray(seg.points, dtype=float), axis=0))) or 1.0
        k = len(ps)
        u = np.linspace(0.0, 1.0, samples + 1)
        d = np.vstack([evaluate(derivative(pc), u) for pc in ps])
        s = (np.repeat(np.arange(k), len(u)) + np.tile(u, k)) / k  # the segment's own parameter
        for axis in (0, 1):
            v = d[:, axis]
            keep = np.abs(v) > 1e-9 * size
            v, sv = v[keep], s[keep]
            sign = np.sign(v)
            flips = np.flatnonzero(sign[1:] != sign[:-1])
            count += int(np.sum((sv[flips] > rtol) & (sv[flips + 1] < 1 - rtol)))
    return count
