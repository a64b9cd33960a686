"""Test fonts and independent outline measures for the font command and batch's font mode.

The test font is the subset of DejaVu Sans in tests/data/fonts/ (its README: the licence and
how it was made), or, without it, one made here with fontTools.subset from matplotlib's copy:
glyphs O S a e six at least.  Outlines are measured with fontTools' own pens only: every segment is
sampled at most SPACING font units apart, and the two-sided distance between two outlines is
the larger of the nearest-sample distances both ways (scipy's k-d tree), which overestimates
the true distance by at most SPACING / 2.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

SPACING = 0.2
GLYPHS = ["O", "S", "a", "e", "six"]


#: The fonts layer's corpus (tests/data/fonts/README.md): used when it is there.
BUNDLED = Path(__file__).parent / "data" / "fonts" / "DejaVuSans-subset.ttf"


def make_subset(path: Path) -> Path:
    """The test font at ``path``: a copy of the bundled subset, or one made with fontTools.subset."""
    if BUNDLED.is_file():
        path.write_bytes(BUNDLED.read_bytes())
        return path
    import matplotlib
    from fontTools import subset
    from fontTools.ttLib import TTFont

    src = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
    opts = subset.Options()
    opts.glyph_names = True
    opts.notdef_outline = True
    opts.drop_tables += ["FFTM"]
    font = TTFont(src)
    sub = subset.Subsetter(opts)
    sub.populate(glyphs=GLYPHS)
    sub.subset(font)
    font.save(path)
    return path


def make_pair(folder: Path) -> tuple[Path, Path]:
    """The DejaVu Sans subset in ``folder`` as a TTF and as a UFO of the same stem."""
    ttf = make_subset(folder / "DejaVuSans-subset.ttf")
    return ttf, make_ufo(ttf, folder / "DejaVuSans-subset.ufo")


def make_ufo(ttf: Path, path: Path) -> Path:
    """The subset as a UFO, converted by fontTools itself (a point pen into ufoLib2 glyphs)."""
    import ufoLib2
    from fontTools.pens.pointPen import SegmentToPointPen
    from fontTools.ttLib import TTFont

    tt = TTFont(ttf)
    ufo = ufoLib2.Font()
    ufo.info.unitsPerEm = tt["head"].unitsPerEm
    ufo.info.familyName, ufo.info.styleName = "FairTest", "Regular"
    ufo.info.ascender, ufo.info.descender = tt["hhea"].ascent, tt["hhea"].descent
    gs = tt.getGlyphSet()
    cmap = {}
    for code, name in tt.getBestCmap().items():
        cmap.setdefault(name, []).append(code)
    for name in tt.getGlyphOrder():
        g = ufo.newGlyph(name)
        g.width = tt["hmtx"][name][0]
        g.unicodes = cmap.get(name, [])
        gs[name].draw(SegmentToPointPen(g.getPointPen()))
    ufo.glyphOrder = tt.getGlyphOrder()
    ufo.save(path)
    return path


class _Sampler:
    """A fontTools segment pen turning every segment into samples at most SPACING apart."""

    def __init__(self) -> None:
        from fontTools.pens.basePen import BasePen

        outer = self

        class Pen(BasePen):
            def _moveTo(self, p):
                outer.cur = np.asarray(p, float)
                outer.start = outer.cur
                outer.contours.append([outer.cur[None]])
                outer.pieces.append([])

            def _lineTo(self, p):
                outer.seg(np.array([outer.cur, p], float))

            def _curveToOne(self, p1, p2, p3):
                outer.seg(np.array([outer.cur, p1, p2, p3], float))

            def _qCurveToOne(self, p1, p2):
                outer.seg(np.array([outer.cur, p1, p2], float))

            def _closePath(self):
                if np.linalg.norm(outer.cur - outer.start) > 0:
                    outer.seg(np.array([outer.cur, outer.start]))

        self.pen = Pen(None)
        self.contours: list[list[np.ndarray]] = []
        self.pieces: list[list[np.ndarray]] = []

    def seg(self, ctrl: np.ndarray) -> None:
        n = len(ctrl) - 1
        length = float(np.sum(np.linalg.norm(np.diff(ctrl, axis=0), axis=1)))  # >= the arc length
        m = max(2, math.ceil(length / SPACING) + 1)
        u = np.linspace(0, 1, m)[:, None]
        pts = sum(math.comb(n, i) * u**i * (1 - u) ** (n - i) * ctrl[i] for i in range(n + 1))
        self.contours[-1].append(pts[1:])
        self.pieces[-1].append(ctrl)
        self.cur = ctrl[-1]


def samples_of(draw) -> list[np.ndarray]:
    """Per contour, dense samples of a glyph drawn by ``draw(pen)`` (a fontTools segment pen)."""
    s = _Sampler()
    draw(s.pen)
    return [np.vstack(c) for c in s.contours]


def distance(a: list[np.ndarray], b: list[np.ndarray]) -> float:
    """Two-sided distance between two sampled outlines (all contours together)."""
    from scipy.spatial import cKDTree

    A, B = np.vstack(a), np.vstack(b)
    return float(max(cKDTree(B).query(A)[0].max(), cKDTree(A).query(B)[0].max()))


def ttf_samples(path: Path, name: str) -> list[np.ndarray]:
    from fontTools.ttLib import TTFont

    gs = TTFont(path).getGlyphSet()
    return samples_of(gs[name].draw)


def ufo_samples(path: Path, name: str) -> list[np.ndarray]:
    import ufoLib2

    ufo = ufoLib2.Font.open(path)
    return samples_of(ufo[name].draw)


def _end_curvature(ctrl: np.ndarray, at_end: bool) -> tuple[float, np.ndarray]:
    """Signed curvature and unit tangent at an end of a Bézier piece, from its end control
    points: κ = (n − 1)/n · cross(d, e) / |d|³ with d the end leg and e the next one."""
    p = ctrl[::-1] if at_end else ctrl
    n = len(p) - 1
    d, e = p[1] - p[0], p[2] - p[1]
    k = (n - 1) / n * float(d[0] * e[1] - d[1] * e[0]) / float(np.linalg.norm(d)) ** 3
    return (-k if at_end else k), (-d if at_end else d) / np.linalg.norm(d)


def g2_joins(path: Path, name: str, angle: float = 2.0, rtol: float = 1e-3) -> tuple[int, int]:
    """(smooth joins between curved pieces, of which G2) of a TTF glyph, drawn by fontTools
    (its qcurves split at the implied on-curve points by BasePen)."""
    from fontTools.ttLib import TTFont

    s = _Sampler()
    TTFont(path).getGlyphSet()[name].draw(s.pen)
    xy = np.vstack([np.vstack(c) for c in s.contours])
    size = float(np.hypot(*np.ptp(xy, axis=0)))
    joins = g2 = 0
    for pcs in s.pieces:
        for a, b in zip(pcs, pcs[1:] + pcs[:1]):
            if len(a) < 3 or len(b) < 3 or not (np.linalg.norm(a[-1] - a[-2]) > 0 and np.linalg.norm(b[1] - b[0]) > 0):
                continue  # a line, or a handle on its node (no tangent there): not a smooth join
            ka, ta = _end_curvature(a, True)
            kb, tb = _end_curvature(b, False)
            if np.degrees(np.arccos(np.clip(ta @ tb, -1, 1))) > angle:
                continue
            joins += 1
            g2 += abs(ka - kb) / max(abs(ka), abs(kb), 1 / size) <= rtol
    return joins, g2
