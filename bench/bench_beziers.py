"""Fewest Bézier segments at equal tolerance: fs.to_beziers, io.to_cubic_beziers and kurbo's optimal fit.

A plain script (not a test).  Every curve of the corpus (airfoils and glyph runs, see
``bench/corpus.py``) is interpolated with chord-length parameters (``fs.interpolate(points,
parametrization="chord", closed=...)``) and converted to cubic Béziers, in the same process and
on the same curve, by

* ``fs.to_beziers(curve, tol)`` -- nodes at the ends, breaks, inflections and x/y extrema, G2
  joins where the curve is G2, the fewest segments between the nodes (measured deviation);
* ``fairspline.io.to_cubic_beziers(curve, tol)`` -- one or more Hermite cubics per knot span,
  certified (convex-hull bound);
* ``kurbo_fit.fit_to_bezpath_opt`` -- a transcription of kurbo's ``fit_to_bezpath_opt`` (area and
  moment matching cubics, its own approximate Fréchet error, the optimal subdivision), in
  ``bench/kurbo_fit.py``: a reference, not a dependency.  It is plain Python, so its times say
  nothing about kurbo's speed in Rust.  Its error is its own approximate measure (20 samples,
  normal rays), which can exceed the tolerance by the independent one; ``kurbo-opt*`` is the
  same fit rerun with the accuracy scaled by 0.75 until the independent measure is within the
  tolerance (the segment count at equal measured tolerance; its time includes the reruns).

Tolerances: 1e-3 and 1e-4 of each curve's size (bounding-box diagonal of its points) and, for
glyph runs, 0.5 font units.  For each tolerance it prints, per method, the segment count
(median per curve and total), the measured deviation (the largest over the curves, as a fraction
of the tolerance, and how many curves are above it) and the time; and the ratio of total
segments to ``to_beziers``'.  The deviation is measured independently of all three: 400 samples
per knot span of the curve and per Bézier segment, every sample's distance to the other's dense
polyline (k-d tree nearest vertex, then projection onto the two edges at it), both ways.

``--approximate`` adds ``fs.approximate(curve, 3, tol)``: its control points against the fewest
a uniform-knot least-squares cubic (``scipy.interpolate.make_lsq_spline`` on 20,000 samples)
needs to be within the same tolerance by the same measure (searched by doubling and bisection).

Curves: the full corpus when it is built (``$FAIRSPLINE_CORPUS`` or ~/.cache/fairspline-corpus),
else the sample in tests/data/corpus; ``--fonts`` adds every glyph run of the matplotlib fonts
that scripts/build_corpus.py reads (fontTools; no network).  ``--quick``: one airfoil and one
glyph run, tolerance 1e-3 of the size only.

Run:  .venv/bin/python bench/bench_beziers.py [--quick] [--limit N] [--fonts] [--no-kurbo] [--approximate]
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy.interpolate import make_lsq_spline
from scipy.spatial import cKDTree

import corpus
import fairspline as fs
import kurbo_fit
from fairspline.io import to_cubic_beziers

ROOT = Path(__file__).resolve().parent.parent
PER = 400  # samples per knot span / per Bézier segment of the independent measure


def load() -> str:
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


# ----------------------------------------------------------------------------- independent measure
def polyline_distances(points: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Distance from each point to the polyline: nearest vertex, then the two edges at it."""
    _, j = cKDTree(poly).query(points)
    best = np.linalg.norm(points - poly[j], axis=1)
    for a_idx, b_idx in ((j - 1, j), (j, j + 1)):
        ok = (a_idx >= 0) & (b_idx < len(poly))
        a, b = poly[np.clip(a_idx, 0, len(poly) - 1)], poly[np.clip(b_idx, 0, len(poly) - 1)]
        ab = b - a
        den = np.einsum("ij,ij->i", ab, ab)
        u = np.clip(np.einsum("ij,ij->i", points - a, ab) / np.where(den > 0, den, 1.0), 0.0, 1.0)
        best = np.where(ok, np.minimum(best, np.linalg.norm(points - (a + u[:, None] * ab), axis=1)), best)
    return best


def curve_samples(curve: fs.BSpline) -> np.ndarray:
    br = curve.breakpoints
    u = np.linspace(0.0, 1.0, PER + 1)[:-1]
    return curve(np.append((br[:-1, None] + np.diff(br)[:, None] * u).ravel(), br[-1]))


def bezier_samples(segments: np.ndarray) -> np.ndarray:
    """Dense points of a chain of cubics, each shared node once (a repeated vertex would hide an edge)."""
    u = np.linspace(0.0, 1.0, PER + 1)
    pts = [kurbo_fit._bez(np.asarray(s, dtype=float), u if i == 0 else u[1:]) for i, s in enumerate(segments)]
    return np.concatenate(pts)


def measured(curve_pts: np.ndarray, other: np.ndarray) -> float:
    return float(max(polyline_distances(curve_pts, other).max(), polyline_distances(other, curve_pts).max()))


# ----------------------------------------------------------------------------- curves
def _build_corpus_module():
    spec = importlib.util.spec_from_file_location("build_corpus", ROOT / "scripts" / "build_corpus.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["build_corpus"] = module
    spec.loader.exec_module(module)
    return module


def font_runs() -> list[tuple[str, str, np.ndarray, bool]]:
    """Every glyph run of the fonts scripts/build_corpus.py reads, made the same way."""
    import matplotlib

    bc = _build_corpus_module()
    ttf = Path(matplotlib.get_data_path()) / "fonts" / "ttf"
    out = []
    for font, chars in bc.FONTS.items():
        for cid, run in bc.glyph_runs(ttf / font, chars):
            pts = corpus.dedupe(np.asarray(run, dtype=float))
            closed = len(pts) > 3 and np.linalg.norm(pts[-1] - pts[0]) <= 1e-12 * corpus.size_of(pts)
            out.append((f"glyph-{cid}", "glyph", pts[:-1] if closed else pts, bool(closed)))
    return out


def cases(args) -> list[tuple[str, str, np.ndarray, bool]]:
    full = (corpus.corpus_dir() / "manifest.json").exists()
    rows = [(c.id, c.kind, c.points, c.closed) for c in corpus.load(("airfoil", "glyph"), sample=not full)]
    if args.fonts:
        seen = {r[0] for r in rows}
        rows += [r for r in font_runs() if r[0] not in seen]
    if args.quick:
        rows = [next(r for r in rows if r[1] == "airfoil"), next(r for r in rows if r[1] == "glyph")]
    elif args.limit is not None:
        kept: dict[str, int] = {}
        out = []
        for r in rows:
            if kept.get(r[1], 0) < args.limit:
                out.append(r)
                kept[r[1]] = kept.get(r[1], 0) + 1
        rows = out
    print(f"{len(rows)} curves ({'full corpus' if full else 'sample corpus'}{' + font runs' if args.fonts else ''}): "
          f"{sum(r[1] == 'airfoil' for r in rows)} airfoils, {sum(r[1] == 'glyph' for r in rows)} glyph runs")
    return rows


# ----------------------------------------------------------------------------- methods
def run_to_beziers(curve, tol):
    return fs.to_beziers(curve, tol).segments


def run_certified(curve, tol):
    return to_cubic_beziers(curve, tol)


def run_kurbo(curve, tol):
    return kurbo_fit.fit_to_bezpath_opt(kurbo_fit.Source(curve), tol)


METHODS = {"to_beziers": run_to_beziers, "certified": run_certified, "kurbo-opt": run_kurbo, "kurbo-opt*": run_kurbo}

#: kurbo-opt* runs kurbo's fit again with its accuracy scaled by this until the independent
#: measure is within the tolerance (at most KURBO_TIGHTEN times): equal measured tolerance.
KURBO_SCALE, KURBO_TIGHTEN = 0.75, 8


def prepared(pts, closed, faired: bool):
    """The interpolant, or (``--faired``) the curve automatic fairing makes of it within 0.5 % of
    the size: what the font path converts."""
    curve = fs.interpolate(pts, parametrization="chord", closed=closed).curve
    if faired:
        curve = fs.fair(curve, tolerance=0.005 * corpus.size_of(pts), points=pts).curve
    return curve


def bench_beziers(rows, tolerances, methods, faired: bool = False) -> None:
    curves = {r[0]: prepared(r[2], r[3], faired) for r in rows}
    for label, rel, units in tolerances:
        picked = [r for r in rows if units is None or r[1] == "glyph"]
        if not picked:
            continue
        stats = {m: {"segs": [], "dev": [], "time": 0.0, "over": 0} for m in methods}
        for cid, kind, pts, closed in picked:
            curve = curves[cid]
            tol = units if units is not None else rel * corpus.size_of(pts)
            cs = curve_samples(curve)
            for m in methods:
                t0 = time.perf_counter()
                segs = METHODS[m](curve, tol)
                d = measured(cs, bezier_samples(segs)) / tol
                acc = tol
                for _ in range(KURBO_TIGHTEN if m == "kurbo-opt*" else 0):
                    if d <= 1.0:
                        break
                    acc *= KURBO_SCALE
                    segs = METHODS[m](curve, acc)
                    d = measured(cs, bezier_samples(segs)) / tol
                stats[m]["time"] += time.perf_counter() - t0
                stats[m]["segs"].append(len(segs))
                stats[m]["dev"].append(d)
                stats[m]["over"] += int(d > 1.0)
        ref = sum(stats["to_beziers"]["segs"]) if "to_beziers" in stats else None
        print(f"\ntolerance {label}: {len(picked)} curves   load {load()}")
        print(f"{'method':>12} {'median':>7} {'total':>7} {'/to_bez':>8} {'max dev/tol':>12} {'over tol':>9} {'time s':>8}")
        for m, s in stats.items():
            segs = np.asarray(s["segs"])
            ratio = f"{segs.sum() / ref:8.2f}" if ref else f"{'':>8}"
            print(f"{m:>12} {np.median(segs):7.1f} {segs.sum():7d} {ratio} {max(s['dev']):12.3f} "
                  f"{s['over']:>5d}/{len(segs):<3d} {s['time']:8.2f}")


# ----------------------------------------------------------------------------- approximate
def _uniform_lsq(curve: fs.BSpline, n: int, x: np.ndarray, y: np.ndarray) -> fs.BSpline:
    a, b = curve.domain
    knots = np.r_[[a] * 4, np.linspace(a, b, n + 1)[1:-1], [b] * 4]
    return fs.BSpline.from_scipy(make_lsq_spline(x, y, knots, k=3))


def _fewest_uniform(curve: fs.BSpline, tol: float, cs: np.ndarray) -> int | None:
    """Fewest spans n of a uniform clamped cubic least-squares fit within tol (doubling, bisection)."""
    a, b = curve.domain
    x = np.linspace(a, b, 20001)
    y = curve(x)

    def ok(n: int) -> bool:
        return measured(cs, curve_samples(_uniform_lsq(curve, n, x, y))) <= tol

    lo, hi = 0, 1
    while not ok(hi):
        lo, hi = hi, 2 * hi
        if hi > 4096:
            return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi + 3  # control points of n spans


def bench_approximate(rows, tolerances) -> None:
    print("\nfs.approximate(curve, 3, tol) against the fewest-knot uniform least-squares cubic (control points)")
    print(f"{'tolerance':>10} {'curves':>6} {'approx med':>10} {'approx tot':>10} {'uniform tot':>11} {'uni/approx':>10} "
          f"{'max dev/tol':>11} {'time s':>7}")
    for label, rel, units in tolerances:
        if units is not None:
            continue
        ours, theirs, devs, secs, open_rows = [], [], [], 0.0, 0
        for _, _, pts, closed in rows:
            if closed:  # the uniform oracle here is clamped (open) only
                continue
            open_rows += 1
            curve = fs.interpolate(pts, parametrization="chord").curve
            tol = rel * corpus.size_of(pts)
            cs = curve_samples(curve)
            t0 = time.perf_counter()
            got = fs.approximate(curve, 3, tolerance=tol)
            secs += time.perf_counter() - t0
            devs.append(measured(cs, curve_samples(got)) / tol)
            ours.append(got.n_control_points)
            u = _fewest_uniform(curve, tol, cs)
            theirs.append(u if u is not None else np.nan)
        o, t = np.asarray(ours), np.asarray(theirs, dtype=float)
        print(f"{label:>10} {open_rows:6d} {np.median(o):10.1f} {o.sum():10d} {np.nansum(t):11.0f} "
              f"{np.nansum(t) / o.sum():10.2f} {max(devs):11.3f} {secs:7.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one airfoil, one glyph run, tolerance 1e-3 of the size")
    ap.add_argument("--limit", type=int, help="at most N curves per kind")
    ap.add_argument("--fonts", action="store_true", help="add every glyph run of the matplotlib fonts (slow with kurbo)")
    ap.add_argument("--no-kurbo", action="store_true", help="skip the (slow, pure Python) kurbo reference")
    ap.add_argument("--approximate", action="store_true", help="also fs.approximate against uniform least squares")
    ap.add_argument("--faired", action="store_true",
                    help="convert each curve after automatic fairing within 0.5 %% of its size (the font path)")
    args = ap.parse_args()
    tolerances = [("1e-3 size", 1e-3, None)] if args.quick else [
        ("1e-3 size", 1e-3, None), ("1e-4 size", 1e-4, None), ("0.5 units", None, 0.5)]
    methods = [m for m in METHODS if not (args.no_kurbo and m.startswith("kurbo"))]
    rows = cases(args)
    print(f"fairspline {fs.backend()}; deviation measured independently ({PER} samples per span/segment, polyline "
          "distances both ways), as a fraction of the tolerance")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # uneven glyph spacing warns about the parametrization
        bench_beziers(rows, tolerances, methods, faired=args.faired)
        if args.approximate:
            bench_approximate(rows, tolerances)


if __name__ == "__main__":
    main()
