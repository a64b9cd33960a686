"""Fair a whole font and check every glyph of the result from the written files alone.

    python bench/bench_fonts.py [FONT] [--tolerance U] [--chars latin1|ascii|TEXT] [--out DIR] [--nodes free|fixed]
                                [--limit N] [--json OUT]

FONT defaults to matplotlib's DejaVu Sans (Bitstream Vera / DejaVu licence, mpl-data/fonts/ttf).
``fairspline.fonts.fair_font`` writes the faired font as UFO and as TTF; then this script reopens
both with ufoLib2 and fontTools and measures, with its own geometry (nothing of fairspline):

- deviation: dense samples of every contour before and after, the two-sided distance to the
  other polyline (k-d tree, refined on the edges), per glyph the largest, against the tolerance;
- nodes at extremes: interior x or y extrema of any output segment (B'(u) = 0 solved exactly,
  an extremum that sticks out of its end points by more than 0.01 units) are missing nodes;
- corners: the input's on-curve nodes whose tangents turn by more than 2 degrees must be output
  nodes at the same place with the same angle (the change is reported);
- G2: at the output's smooth nodes between two curve segments, the curvature jump relative to
  max |κ| + 1/UPM (the share within 1e-3 is reported);
- nodes: on-curve points before and after; curvature extrema per glyph before and after (sign
  changes of dκ/du along each contour, on 64 samples per segment);
- both outputs open again; the TTF is saved and reopened, the UFO compiled with ufo2ft.

Printed: medians and worst cases over the glyphs, and the time per glyph.
"""

from __future__ import annotations

import argparse
import io
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree


def default_font() -> Path:
    import matplotlib

    return Path(matplotlib.__file__).parent / "mpl-data" / "fonts" / "ttf" / "DejaVuSans.ttf"


# --- outlines from pens, in plain numpy ----------------------------------------------------------


def contours_of(glyph_draw) -> list[list[np.ndarray]]:
    """Each contour as a list of segments (control points arrays: 2 = line, 3 = quad, 4 = cubic)."""
    from fontTools.pens.basePen import decomposeQuadraticSegment, decomposeSuperBezierSegment
    from fontTools.pens.recordingPen import RecordingPen

    pen = RecordingPen()
    glyph_draw(pen)
    out: list[list[np.ndarray]] = []
    cur: list[np.ndarray] = []
    start = last = None
    for op, args in pen.value:
        if op == "moveTo":
            cur, start = [], np.array(args[0], float)
            last = start
        elif op == "lineTo":
            p = np.array(args[0], float)
            cur.append(np.array([last, p]))
            last = p
        elif op == "curveTo":
            for b1, b2, b3 in decomposeSuperBezierSegment(list(args)) if len(args) > 3 else [args]:
                seg = np.array([last, b1, b2, b3], float)
                cur.append(seg)
                last = seg[-1]
        elif op == "qCurveTo":
            pts = list(args)
            if pts[-1] is None:  # a contour of off-curve points only (TrueType): start at an implied node
                pts = pts[:-1]
                first = 0.5 * (np.array(pts[-1], float) + np.array(pts[0], float))
                start = last = first
                pts = pts + [tuple(first)]
            for q1, q2 in decomposeQuadraticSegment(pts):
                seg = np.array([last, q1, q2], float)
                cur.append(seg)
                last = seg[-1]
        elif op in ("closePath", "endPath"):
            if op == "closePath" and last is not None and start is not None and np.linalg.norm(last - start) > 0:
                cur.append(np.array([last, start]))
            if cur:
                out.append(cur)
            cur, start, last = [], None, None
    return out


def bezier(seg: np.ndarray, u: np.ndarray) -> np.ndarray:
    n = len(seg) - 1
    from math import comb

    b = np.stack([comb(n, i) * u**i * (1 - u) ** (n - i) for i in range(n + 1)], axis=1)
    return b @ seg


def deriv(seg: np.ndarray) -> np.ndarray:
    return (len(seg) - 1) * np.diff(seg, axis=0)


def polyline(contour: list[np.ndarray], step: float) -> np.ndarray:
    pts = []
    for seg in contour:
        length = float(np.sum(np.linalg.norm(np.diff(seg, axis=0), axis=1)))
        n = max(8, int(np.ceil(length / step)))
        pts.append(bezier(seg, np.linspace(0, 1, n + 1)[:-1]))
    pts.append(contour[-1][-1:])
    return np.concatenate(pts)


def to_polyline_distance(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance to the polyline: the 4 nearest vertices and the two edges at each (one vertex is not
    enough where the outline is thinner than the sample spacing)."""
    _, ii = cKDTree(poly).query(points, k=min(4, len(poly)))
    ii = ii.reshape(len(points), -1)
    best = np.linalg.norm(points - poly[ii[:, 0]], axis=1)
    for i in ii.T:
        for j0 in (i - 1, i):
            j0 = np.clip(j0, 0, len(poly) - 2)
            a, b = poly[j0], poly[j0 + 1]
            ab = b - a
            w = np.clip(np.einsum("ij,ij->i", points - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300), 0, 1)
            best = np.minimum(best, np.linalg.norm(points - (a + w[:, None] * ab), axis=1))
    return best


def glyph_deviation(before: list, after: list, step: float) -> float:
    if len(before) != len(after):
        return float("inf")
    worst = 0.0
    for cb, ca in zip(before, after):
        pb, pa = polyline(cb, step), polyline(ca, step)
        worst = max(worst, float(to_polyline_distance(pb, pa).max()), float(to_polyline_distance(pa, pb).max()))
    return worst


def missing_extrema(contours: list, eps: float = 0.01) -> int:
    """Interior x/y extrema of segments that stick out of the segment's end points by more than eps."""
    count = 0
    for contour in contours:
        for seg in contour:
            if len(seg) < 3:
                continue
            d = deriv(seg)  # (n, 2): Bernstein coefficients of B', degree n - 1
            for axis in (0, 1):
                c = d[:, axis]
                if len(c) == 2:  # quadratic: B' linear
                    roots = [c[0] / (c[0] - c[1])] if c[0] != c[1] else []
                else:  # cubic: B' = c0 (1-u)^2 + 2 c1 u (1-u) + c2 u^2
                    a2, a1, a0 = c[0] - 2 * c[1] + c[2], 2 * (c[1] - c[0]), c[0]
                    roots = np.roots([a2, a1, a0]) if abs(a2) > 1e-15 else ([-a0 / a1] if a1 != 0 else [])
                for r in np.atleast_1d(roots):
                    if np.iscomplexobj(r) and abs(np.imag(r)) > 1e-12:
                        continue
                    r = float(np.real(r))
                    if 1e-6 < r < 1 - 1e-6:
                        v = bezier(seg, np.array([r]))[0, axis]
                        ends = seg[[0, -1], axis]
                        if v > ends.max() + eps or v < ends.min() - eps:
                            count += 1
    return count


def _unit(v: np.ndarray) -> np.ndarray | None:
    n = float(np.linalg.norm(v))
    return v / n if n > 1e-12 else None


def _end_tangent(seg: np.ndarray, at_start: bool) -> np.ndarray | None:
    pts = seg if at_start else seg[::-1]
    for p in pts[1:]:
        t = _unit(p - pts[0])
        if t is not None:
            return t if at_start else -t
    return None


def _kappa_end(seg: np.ndarray, at_start: bool) -> float:
    if len(seg) < 3:
        return 0.0
    s = seg if at_start else seg[::-1]
    n = len(s) - 1
    d1, d2 = n * (s[1] - s[0]), n * (n - 1) * (s[2] - 2 * s[1] + s[0])
    sp = np.linalg.norm(d1)
    k = (d1[0] * d2[1] - d1[1] * d2[0]) / sp**3 if sp > 0 else np.nan
    return float(k if at_start else -k)  # reversed traversal flips the sign: undo it


def nodes_with_angles(contours: list) -> list[tuple[np.ndarray, float, tuple]]:
    """(position, turning angle in degrees, (in-segment, out-segment)) of every on-curve node of closed contours."""
    out = []
    for contour in contours:
        k = len(contour)
        for i in range(k):
            seg_in, seg_out = contour[i - 1], contour[i]
            tin, tout = _end_tangent(seg_in, False), _end_tangent(seg_out, True)
            if tin is None or tout is None:
                continue
            ang = float(np.degrees(np.arctan2(tin[0] * tout[1] - tin[1] * tout[0], tin @ tout)))
            out.append((seg_out[0], ang, (seg_in, seg_out)))
    return out


def curvature_extrema(contours: list) -> int:
    total = 0
    for contour in contours:
        ks = []
        for seg in contour:
            if len(seg) < 3:
                ks.append(np.zeros(4))
                continue
            u = np.linspace(0, 1, 65)
            d1 = bezier(deriv(seg), u)
            d2 = bezier(deriv(deriv(seg)), u) if len(seg) > 2 else np.zeros_like(d1)
            sp = np.linalg.norm(d1, axis=1)
            with np.errstate(all="ignore"):
                ks.append(np.nan_to_num((d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / sp**3))
        k = np.concatenate(ks)
        dk = np.diff(k)
        scale = max(float(np.max(np.abs(k))), 1e-300)
        s = np.sign(np.where(np.abs(dk) <= 1e-7 * scale, 0, dk))
        s = s[s != 0]
        total += int(np.count_nonzero(s[1:] != s[:-1]))
    return total


def on_curve_count(contours: list) -> int:
    """On-curve nodes of the outline as drawn: one per segment (TrueType's implied on-curve points count)."""
    return sum(len(c) for c in contours)


def file_on_curve(glyph) -> int:
    """On-curve points stored in the file (TrueType's implied ones do not count), through a point pen."""
    from fontTools.pens.recordingPen import RecordingPointPen

    pen = RecordingPointPen()
    glyph.drawPoints(pen)
    return sum(1 for op, args, kw in pen.value if op == "addPoint" and (kw.get("segmentType") or (len(args) > 1 and args[1])))


# --- the run -----------------------------------------------------------------------------------------


def chars_of(spec: str) -> str:
    if spec == "latin1":
        return "".join(chr(c) for c in range(0x21, 0x7F)) + "".join(chr(c) for c in range(0xA1, 0x100))
    if spec == "ascii":
        return "".join(chr(c) for c in range(0x21, 0x7F))
    return spec


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("font", nargs="?", default=str(default_font()))
    ap.add_argument("--tolerance", type=float, default=None, help="font units (default UPM / 2000, 1 unit at 2048)")
    ap.add_argument("--chars", default="latin1")
    ap.add_argument("--nodes", default="free", choices=["free", "fixed"])
    ap.add_argument("--limit", type=int, default=None, help="only the first N glyphs")
    ap.add_argument("--out", default=None, help="keep the outputs here (default a temporary folder)")
    ap.add_argument("--json", default=None)
    ap.add_argument("--measure-only", action="store_true", help="measure the faired.ufo and faired.ttf already in --out")
    ap.add_argument("--corner-angle", type=float, default=5.0,
                    help="input nodes turning by more are corners (default 5, fairspline.fonts' corner angle)")
    args = ap.parse_args(argv)

    import ufoLib2
    from fontTools.ttLib import TTFont

    import fairspline.fonts as fonts

    src = TTFont(args.font)
    upm = src["head"].unitsPerEm
    tol = args.tolerance if args.tolerance is not None else upm / 2000.0
    cmap = src.getBestCmap()
    names = []
    for ch in chars_of(args.chars):
        g = cmap.get(ord(ch))
        if g is not None and g not in names:
            names.append(g)
    if args.limit:
        names = names[: args.limit]
    gs = src.getGlyphSet()
    before = {n: contours_of(gs[n].draw) for n in names}
    names = [n for n in names if before[n]]  # glyphs with outlines

    out_dir = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="bench-fonts-"))
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    if not args.measure_only:
        report = fonts.fair_font(args.font, out_dir / "faired.ufo", tolerance=tol, glyphs=names, nodes=args.nodes)
        elapsed = time.perf_counter() - t0
        fonts.write_ttf(report.font, out_dir / "faired.ttf", force=True)
        (out_dir / "elapsed.txt").write_text(f"{elapsed}")
    else:
        elapsed = float((out_dir / "elapsed.txt").read_text())

    ufo = ufoLib2.Font.open(out_dir / "faired.ufo")
    ttf = TTFont(out_dir / "faired.ttf")
    buf = io.BytesIO()
    ttf.save(buf)
    TTFont(io.BytesIO(buf.getvalue())).getGlyphSet()
    compiled = "not tried"
    try:
        import ufo2ft

        ufo2ft.compileTTF(ufo)
        compiled = "ufo2ft.compileTTF ok"
    except Exception as exc:  # reported, not hidden
        compiled = f"ufo2ft.compileTTF failed: {type(exc).__name__}: {exc}"
    tgs = ttf.getGlyphSet()

    step = upm / 4000.0
    rows = []
    for n in names:
        after_ufo = contours_of(lambda pen, n=n: ufo[n].draw(pen))
        after_ttf = contours_of(tgs[n].draw)
        b_nodes = nodes_with_angles(before[n])
        a_nodes = nodes_with_angles(after_ufo)
        corners = [(p, ang) for p, ang, _ in b_nodes if abs(ang) > args.corner_angle]
        corner_change, corners_missing = 0.0, 0
        for p, ang in corners:
            best = min(a_nodes, key=lambda q: float(np.linalg.norm(q[0] - p)), default=None)
            if best is None or np.linalg.norm(best[0] - p) > 1e-6 * upm:
                corners_missing += 1
            else:
                corner_change = max(corner_change, abs(best[1] - ang))
        smooth = [(si, so) for _, ang, (si, so) in a_nodes if abs(ang) < 0.5 and len(si) == 4 and len(so) == 4]
        jumps = []
        for si, so in smooth:
            kl, kr = _kappa_end(si, False), _kappa_end(so, True)
            jumps.append(abs(kl - kr) / (max(abs(kl), abs(kr)) + 1.0 / upm))
        rows.append({
            "glyph": n,
            "deviation_ufo": glyph_deviation(before[n], after_ufo, step),
            "deviation_ttf": glyph_deviation(before[n], after_ttf, step),
            "missing_extrema": missing_extrema(after_ufo),
            "missing_extrema_before": missing_extrema(before[n]),
            "corners": len(corners),
            "corners_missing": corners_missing,
            "corner_angle_change_deg": corner_change,
            "smooth_nodes": len(smooth),
            "g2_share": float(np.mean(np.array(jumps) <= 1e-3)) if jumps else 1.0,
            "nodes_before": on_curve_count(before[n]),
            "file_nodes_before": file_on_curve(gs[n]),
            "file_nodes_ttf_after": file_on_curve(tgs[n]),
            "nodes_after": on_curve_count(after_ufo),
            "extrema_before": curvature_extrema(before[n]),
            "extrema_after": curvature_extrema(after_ufo),
            "extrema_ttf_after": curvature_extrema(after_ttf),
        })

    def col(key: str) -> np.ndarray:
        return np.array([r[key] for r in rows], dtype=float)

    print(f"{args.font}: {len(rows)} glyphs with outlines, UPM {upm}, tolerance {tol:g} units, nodes={args.nodes}")
    print(f"time: {elapsed:.1f} s, {elapsed / max(len(rows), 1):.2f} s per glyph; outputs in {out_dir}; {compiled}")
    within = np.mean(col("deviation_ufo") <= tol * (1 + 1e-6))
    print(f"deviation (UFO): median {np.median(col('deviation_ufo')):.3g}, worst {col('deviation_ufo').max():.3g}"
          f" units; within tolerance {within:.1%}")
    print(f"deviation (TTF, after cu2qu): median {np.median(col('deviation_ttf')):.3g}, worst {col('deviation_ttf').max():.3g}")
    print(f"missing extremum nodes: {int(col('missing_extrema').sum())} in {int(np.sum(col('missing_extrema') > 0))}"
          f" glyphs (input: {int(col('missing_extrema_before').sum())})")
    print(f"corners: {int(col('corners').sum())}, missing {int(col('corners_missing').sum())},"
          f" largest angle change {col('corner_angle_change_deg').max():.3g} deg")
    print(f"G2 at smooth nodes: median share {np.median(col('g2_share')):.1%}, worst {col('g2_share').min():.1%}")
    print(f"on-curve nodes as drawn (TrueType's implied points counted): total {col('nodes_before').sum():.0f} ->"
          f" {col('nodes_after').sum():.0f} (UFO), median per glyph {np.median(col('nodes_before')):.0f} ->"
          f" {np.median(col('nodes_after')):.0f}; glyphs with more: {int(np.sum(col('nodes_after') > col('nodes_before')))}")
    print(f"on-curve points stored in the TrueType file: total {col('file_nodes_before').sum():.0f} ->"
          f" {col('file_nodes_ttf_after').sum():.0f} (faired TTF, after cu2qu); glyphs with more:"
          f" {int(np.sum(col('file_nodes_ttf_after') > col('file_nodes_before')))}")
    print(f"curvature extrema (UFO): total {col('extrema_before').sum():.0f} -> {col('extrema_after').sum():.0f}, median per"
          f" glyph {np.median(col('extrema_before')):.0f} -> {np.median(col('extrema_after')):.0f}; glyphs with more:"
          f" {int(np.sum(col('extrema_after') > col('extrema_before')))}, fewer:"
          f" {int(np.sum(col('extrema_after') < col('extrema_before')))}")
    print(f"curvature extrema (TTF, quadratics: G1 joins): total {col('extrema_before').sum():.0f} ->"
          f" {col('extrema_ttf_after').sum():.0f}; glyphs with more: {int(np.sum(col('extrema_ttf_after') > col('extrema_before')))}")
    worst = sorted(rows, key=lambda r: -r["deviation_ufo"])[:5]
    print("largest deviations:", ", ".join(f"{r['glyph']} {r['deviation_ufo']:.3g}" for r in worst))
    if args.json:
        Path(args.json).write_text(json.dumps({"tolerance": tol, "elapsed": elapsed, "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
