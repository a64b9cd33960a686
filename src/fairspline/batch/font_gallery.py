"""Before/after pictures of faired glyphs with their curvature combs, and an HTML page of them.

Each glyph is drawn twice side by side (as read, as faired) from its Bézier segments: the
outline, its on-curve nodes (corners as squares) and the curvature comb -- at stations along
every segment, a line along the normal of length proportional to the signed curvature
κ = (x'y'' − y'x'') / |r'|³ of the segment (the Bernstein derivatives of its control points).
Both panels share one comb scale, :func:`fairspline.plot.auto_comb_scale` of the glyph's
curvature before and after (robust to the spikes of tight turns; the few longer lines are cut
at a third of the glyph's size and drawn paler).
"""

from __future__ import annotations

import html
import os
import re
import shutil
import tempfile
from math import comb
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import InvalidInputError

__all__ = ["glyph_pieces", "piece_curvature", "glyph_figure", "write_gallery", "glyph_thumbnail_svg", "COMB_SAMPLES"]

#: Comb stations per Bézier segment of a glyph outline drawn as one (the outline's length shared out).
COMB_SAMPLES = 24
#: Comb stations along a whole glyph (shared out among its segments by length, 3 to 80 each).
COMB_STATIONS = 400
#: Comb lines are cut at this fraction of the glyph's size.
COMB_CLIP = 1 / 3


def glyph_pieces(glyph: Any) -> list[list[np.ndarray]]:
    """Per contour, its Bézier pieces as control-point arrays (lines: 2 points, quadratics 3,
    cubics 4); a TrueType segment of several off-curve points is split at its implied nodes."""
    out: list[list[np.ndarray]] = []
    for c in glyph.contours:
        pcs: list[np.ndarray] = []
        for seg in c.segments():
            pts = np.asarray(seg.points, dtype=float)
            if seg.type == "qcurve" and len(pts) > 3:
                offs = pts[1:-1]
                start = pts[0]
                for k in range(len(offs)):
                    end = pts[-1] if k == len(offs) - 1 else 0.5 * (offs[k] + offs[k + 1])
                    pcs.append(np.vstack([start, offs[k], end]))
                    start = end
            elif seg.type == "curve" and len(pts) > 4:  # a super-Bézier: its ends and two middle handles
                pcs.append(np.vstack([pts[0], pts[1], pts[-2], pts[-1]]))
            else:
                pcs.append(pts)
        out.append(pcs)
    return out


def _bezier(p: np.ndarray, u: np.ndarray) -> np.ndarray:
    n = len(p) - 1
    basis = np.array([comb(n, i) * u**i * (1 - u) ** (n - i) for i in range(n + 1)])
    return basis.T @ p


def piece_curvature(p: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points, unit left normals and signed curvature of the Bézier piece ``p`` at ``u``."""
    n = len(p) - 1
    xy = _bezier(p, u)
    if n < 2:
        d = p[-1] - p[0]
        t = np.tile(d / (np.linalg.norm(d) or 1.0), (len(u), 1))
        return xy, np.column_stack([-t[:, 1], t[:, 0]]), np.zeros(len(u))
    d1 = _bezier(n * np.diff(p, axis=0), u)
    d2 = _bezier(n * (n - 1) * np.diff(p, 2, axis=0), u)
    speed = np.linalg.norm(d1, axis=1)
    ok = speed > 1e-12
    kappa = np.where(ok, (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.where(ok, speed, 1.0) ** 3, 0.0)
    t = d1 / np.where(ok, speed, 1.0)[:, None]
    return xy, np.column_stack([-t[:, 1], t[:, 0]]), kappa


def _combs(pieces: list[list[np.ndarray]]) -> tuple[list[np.ndarray], np.ndarray, np.ndarray, np.ndarray]:
    """Outline polylines and comb stations, about evenly spaced along the outline (a short
    segment gets few stations, so that the comb's density is not the node density)."""
    lengths = [[float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) for p in c] for c in pieces]
    total = sum(sum(c) for c in lengths) or 1.0
    curves, pts, nrm, kap = [], [], [], []
    for contour, lens in zip(pieces, lengths):
        line = []
        for p, length in zip(contour, lens):
            u = np.linspace(0.0, 1.0, int(np.clip(round(COMB_STATIONS * length / total), 3, 80)))
            xy, n, k = piece_curvature(p, u)
            line.append(xy)
            if len(p) > 2:
                pts.append(xy)
                nrm.append(n)
                kap.append(k)
        if line:
            curves.append(np.vstack(line))
    cat = (lambda a: np.vstack(a) if a else np.zeros((0, 2)))
    return curves, cat(pts), cat(nrm), (np.concatenate(kap) if kap else np.zeros(0))


def glyph_figure(before: Any, after: Any, *, title: str = "", size_px: int = 520) -> Any:
    """A matplotlib figure: ``before`` and ``after`` (fairspline.fonts Glyphs) with their combs."""
    from ..plot import auto_comb_scale, comb_segments, require_matplotlib

    require_matplotlib()
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    drawn = [_combs(glyph_pieces(g)) for g in (before, after)]
    allxy = [c for d in drawn for c in d[0]]
    if not allxy:
        raise InvalidInputError(f"glyph must have contours to be drawn; got {getattr(before, 'name', '?')!r}")
    xy = np.vstack(allxy)
    size = float(np.hypot(*np.ptp(xy, axis=0))) or 1.0
    scale = auto_comb_scale(np.concatenate([d[3] for d in drawn]), size)
    fig = Figure(figsize=(size_px / 80, size_px / 160), dpi=80)
    for k, ((curves, pts, nrm, kap), g, label) in enumerate(zip(drawn, (before, after), ("before", "after"))):
        ax = fig.add_subplot(1, 2, k + 1)
        lengths = -kap * scale  # outward on a counter-clockwise contour
        cut = np.abs(lengths) > COMB_CLIP * size
        lengths = np.clip(lengths, -COMB_CLIP * size, COMB_CLIP * size)
        if len(pts):
            segs = comb_segments(pts, nrm, lengths)
            ax.add_collection(LineCollection(segs[~cut], colors="#d55e00", linewidths=0.5, alpha=0.8))
            ax.add_collection(LineCollection(segs[cut], colors="#f0b890", linewidths=0.5))
            tips = pts + nrm * lengths[:, None]
            ax.plot(tips[:, 0], tips[:, 1], color="#d55e00", linewidth=0.4, alpha=0.6)
        for c in curves:
            ax.plot(c[:, 0], c[:, 1], color="#222222", linewidth=1.0)
        for c in g.contours:
            on = [(p.x, p.y) for p in c.points if p.type is not None]
            if on:
                a = np.asarray(on)
                ax.plot(a[:, 0], a[:, 1], "o", markersize=2.5, color="#0072b2")
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(f"{label}: {g.n_nodes} nodes", fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    return fig


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]", "_", name)[:60] or "glyph"


def write_gallery(directory: str | os.PathLike, pairs: Sequence[tuple[Any, Any, dict]], *, force: bool = False,
                  title: str = "fairspline font") -> Path:
    """Write ``DIR/index.html`` and one PNG per glyph (before, after) of ``pairs`` (before glyph,
    after glyph, report row); the folder is built beside ``DIR`` and renamed into place, so a
    failure leaves nothing."""
    dest = Path(directory)
    if dest.exists() and not force:
        raise InvalidInputError(f"--gallery must not exist already (overwrite with --force); got {str(dest)!r}")
    if not dest.parent.exists():
        raise InvalidInputError(f"--gallery must be in an existing directory; got {str(dest)!r}")
    tmp = Path(tempfile.mkdtemp(prefix=f".{dest.name}.", dir=dest.parent))
    tmp.chmod(0o755)
    try:
        items = []
        for i, (before, after, row) in enumerate(pairs):
            fname = f"{i:04d}-{_safe(before.name)}.png"
            fig = glyph_figure(before, after, title=before.name)
            fig.savefig(tmp / fname, dpi=80)
            items.append((fname, row))
        (tmp / "index.html").write_text(_page(items, title), encoding="utf-8")
        if dest.exists():
            old = dest.with_name(f".{dest.name}.old-{os.getpid()}")
            dest.rename(old)
            tmp.rename(dest)
            shutil.rmtree(old, ignore_errors=True)
        else:
            tmp.rename(dest)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return dest


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    return "" if v is None else str(v)


def _page(items: list[tuple[str, dict]], title: str) -> str:
    cols = ("glyph", "status", "deviation", "tolerance", "nodes_before", "nodes_after", "extrema_before", "extrema_after",
            "g2_nodes", "smooth_nodes")  # fmt: skip
    cards = []
    for fname, row in items:
        facts = " · ".join(f"{c.replace('_', ' ')} {html.escape(_fmt(row.get(c)))}" for c in cols[1:])
        cards.append(f'<figure><img src="{html.escape(fname)}" alt="{html.escape(str(row.get("glyph")))}" loading="lazy">'
                     f"<figcaption><b>{html.escape(str(row.get('glyph')))}</b> {facts}</figcaption></figure>")
    return ("<!doctype html><html><head><meta charset='utf-8'><title>" + html.escape(title) + "</title><style>"
            "body{font-family:sans-serif;margin:1em}figure{display:inline-block;margin:.5em;max-width:540px}"
            "img{width:520px;border:1px solid #ddd}figcaption{font-size:12px}</style></head><body><h1>"
            + html.escape(title) + "</h1><p>Each glyph as read (left) and as faired (right), with its curvature comb "
            "(one scale for both; lines longer than a third of the glyph are cut and drawn paler).</p>"
            + "".join(cards) + "</body></html>\n")  # fmt: skip


def glyph_thumbnail_svg(before: Any, after: Any, width: int = 200, height: int = 90) -> str:
    """A small SVG: ``before`` (left) and ``after`` (right) outlines with their curvature combs
    (one scale for both), the batch gallery's thumbnail of a glyph."""
    from ..plot import auto_comb_scale

    drawn = [_combs(glyph_pieces(g)) for g in (before, after)]
    allxy = [c for d in drawn for c in d[0]]
    xy = np.vstack(allxy) if allxy else np.zeros((1, 2))
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    size = float(np.hypot(*(hi - lo))) or 1.0
    scale = auto_comb_scale(np.concatenate([d[3] for d in drawn]), size, 0.15)
    pad = 0.18 * size
    lo, hi = lo - pad, hi + pad
    w2 = width / 2
    s = min(w2 / (hi[0] - lo[0]), height / (hi[1] - lo[1]))
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">']
    for k, (curves, pts, nrm, kap) in enumerate(drawn):
        def tx(p: np.ndarray, k: int = k) -> np.ndarray:
            return np.column_stack([k * w2 + (p[:, 0] - lo[0]) * s, height - (p[:, 1] - lo[1]) * s])

        if len(pts):
            lengths = np.clip(-kap * scale, -COMB_CLIP * size, COMB_CLIP * size)
            a, b = tx(pts), tx(pts + nrm * lengths[:, None])
            d = "".join(f"M{x0:.1f} {y0:.1f}L{x1:.1f} {y1:.1f}" for (x0, y0), (x1, y1) in zip(a[::2], b[::2]))
            parts.append(f'<path d="{d}" stroke="#d55e00" stroke-width="0.4" fill="none"/>')
        for c in curves:
            q = tx(c)
            d = "M" + "L".join(f"{x:.1f} {y:.1f}" for x, y in q) + "Z"
            parts.append(f'<path d="{d}" stroke="#222" stroke-width="0.8" fill="none"/>')
    parts.append("</svg>")
    return "".join(parts)
