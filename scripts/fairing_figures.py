"""Before/after figures of automatic fairing for docs/fairing.md (bundled corpus sample).

    python scripts/fairing_figures.py [OUT_DIR]     # default docs/img

One figure per kind: an airfoil, a glyph run and a noisy clothoid, each interpolated with
chord-length knots and faired with ``fs.fair(curve, tolerance=δ)``, δ = 0.5 % of the points'
bounding-box diagonal.  Top: the curvature combs before and after at one scale (set by the 90th
percentile of |κ|, so the leading-edge spike does not flatten the rest; longer teeth clipped
and drawn pale).  Bottom: curvature against arc length, before and after, on an asinh scale.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import fairspline as fs
from fairspline.io import read_points

ROOT = Path(__file__).resolve().parents[1]
SAMPLE = ROOT / "tests" / "data" / "corpus"
CASES = [
    ("airfoil", SAMPLE / "airfoils" / "e387.dat", False, "Airfoil Eppler 387 (UIUC coordinates, 61 points)"),
    ("glyph", SAMPLE / "glyphs" / "DejaVuSerif-S-c0-r0.txt", False, "Glyph run: DejaVu Serif 'S', outer contour"),
    ("noisy", SAMPLE / "noisy" / "clothoid-s11.txt", False, "Clothoid, 40 points with noise (σ = 0.1 % of size)"),
]


def comb(ax, curve, scale, clip, color, label):
    prof = fs.profile(curve, 40 * curve.n_segments + 1)
    k = prof.kappa
    t = np.gradient(prof.points, axis=0)
    n = np.c_[-t[:, 1], t[:, 0]] / np.linalg.norm(t, axis=1)[:, None]
    length = np.clip(k * scale, -clip, clip)
    tip = prof.points - n * length[:, None]  # outward (away from the centre of curvature)
    clipped = np.abs(k * scale) > clip
    for i in range(0, len(k), 2):
        ax.plot([prof.points[i, 0], tip[i, 0]], [prof.points[i, 1], tip[i, 1]], color=color,
                lw=0.6, alpha=0.35 if clipped[i] else 0.9)
    ax.plot(tip[::2, 0], tip[::2, 1], color=color, lw=0.6, alpha=0.6)
    ax.plot(prof.points[:, 0], prof.points[:, 1], color="black", lw=1.0, label=label)
    ax.set_aspect("equal")
    ax.axis("off")


def figure(kind, path, closed, title, out):
    from matplotlib.figure import Figure

    pts = read_points(path).points
    size = float(np.linalg.norm(np.ptp(pts, axis=0)))
    delta = 0.005 * size
    before = fs.interpolate(pts, parametrization="chord", closed=closed).curve
    res = fs.fair(before, tolerance=delta, points=pts)
    kb = np.abs(fs.profile(before, 2001).kappa)
    scale = 0.12 * size / np.percentile(kb, 90)
    clip = 0.25 * size
    fig = Figure(figsize=(12, 8), layout="constrained")
    axs = fig.subplot_mosaic([["before", "after"], ["graph", "graph"]], height_ratios=[1.3, 1])
    comb(axs["before"], before, scale, clip, "#c44e52", "before")
    axs["before"].plot(pts[:, 0], pts[:, 1], "k.", ms=3)
    axs["before"].set_title(f"before: {res.extrema_before} curvature extrema, {res.inflections_before} inflections")
    comb(axs["after"], res.curve, scale, clip, "#4c72b0", "after")
    axs["after"].plot(pts[:, 0], pts[:, 1], "k.", ms=3)
    axs["after"].set_title(f"after: {res.extrema_after} extrema, {res.inflections_after} inflections, "
                           f"moved ≤ {res.max_deviation:.3g} (δ = {delta:.3g})")
    ax = axs["graph"]
    for c, color, label in ((before, "#c44e52", "before"), (res.curve, "#4c72b0", "after")):
        prof = fs.profile(c, 4001)
        ax.plot(prof.s, np.arcsinh(prof.kappa * size) , color=color, lw=1.0, label=label)
    ax.set_xlabel("arc length s")
    ax.set_ylabel("asinh(κ · size)")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.suptitle(f"{title}: automatic fairing within 0.5 % of the size ({res.status})")
    fig.savefig(out / f"fairing-{kind}.png", dpi=80)
    return res


def main(argv: list[str]) -> int:
    out = Path(argv[0]) if argv else ROOT / "docs" / "img"
    out.mkdir(parents=True, exist_ok=True)
    for kind, path, closed, title in CASES:
        res = figure(kind, path, closed, title, out)
        print(f"{kind}: extrema {res.extrema_before} -> {res.extrema_after}, inflections {res.inflections_before} -> "
              f"{res.inflections_after}, deviation {res.max_deviation:.4g}, {res.reason}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
