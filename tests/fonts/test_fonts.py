"""fairspline.fonts on a real font (a DejaVu Sans subset, tests/data/fonts/README.md).

The oracles are independent of the package's own measures: outlines are flattened through
fontTools' BasePen (its own decomposition of TrueType quadratic splines) and compared with
scipy's k-d tree; tangents and curvatures come from the control points read back from the
written files; compatibility is fontTools.varLib.interpolatable's verdict.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import ufoLib2
from fontTools.pens.basePen import BasePen
from fontTools.pens.recordingPen import RecordingPointPen
from fontTools.ttLib import TTFont
from scipy.spatial import cKDTree

from fairspline import fonts as ff
from fairspline.errors import FormatError, InvalidInputError

DATA = Path(__file__).parent.parent / "data" / "fonts"
SRC = DATA / "DejaVuSans-subset.ttf"
TOL = 2.0  # font units of a 2048-unit em
CORNER = 5.0  # degrees: a node turning by more is a corner (the package default)
CURVED = ["O", "S"]


# ----------------------------------------------------------------------------- oracles
class _Flatten(BasePen):
    """Dense samples of an outline: fontTools decomposes the segments, we sample each."""

    def __init__(self, step: float = 0.1) -> None:
        super().__init__(None)
        self.step, self.pts, self.cur = step, [], None

    def _add(self, ctrl: np.ndarray) -> None:
        length = float(np.sum(np.hypot(*np.diff(ctrl, axis=0).T)))
        u = np.linspace(0, 1, max(2, int(length / self.step) + 2))[:, None]
        n = len(ctrl) - 1
        b = sum(math.comb(n, i) * u**i * (1 - u) ** (n - i) * ctrl[i] for i in range(n + 1))
        self.pts.append(b)

    def _moveTo(self, p):
        self.cur = np.array(p, float)

    def _lineTo(self, p):
        self._add(np.array([self.cur, p], float))
        self.cur = np.array(p, float)

    def _curveToOne(self, a, b, c):
        self._add(np.array([self.cur, a, b, c], float))
        self.cur = np.array(c, float)

    def _qCurveToOne(self, a, b):
        self._add(np.array([self.cur, a, b], float))
        self.cur = np.array(b, float)

    def _closePath(self):
        pass


def flatten(draw) -> np.ndarray:
    pen = _Flatten()
    draw(pen)
    return np.vstack(pen.pts) if pen.pts else np.zeros((0, 2))


def hausdorff(a: np.ndarray, b: np.ndarray) -> float:
    return max(float(cKDTree(b).query(a)[0].max()), float(cKDTree(a).query(b)[0].max()))


def point_contours(draw_points) -> list[list[tuple]]:
    rec = RecordingPointPen()
    draw_points(rec)
    out, cur = [], None
    for op, args, _kw in rec.value:
        if op == "beginPath":
            cur = []
        elif op == "addPoint":
            cur.append((np.array(args[0], float), args[1]))
        elif op == "endPath":
            out.append(cur)
    return out


def node_geometry(contour: list[tuple]) -> list[tuple[np.ndarray, np.ndarray, np.ndarray, float, float]]:
    """Per on-curve node of a closed contour: position, in/out unit tangents, and the
    curvatures of the two Bézier pieces at the node (from the neighbouring control points)."""
    n = len(contour)
    out = []
    for i, (p, t) in enumerate(contour):
        if t is None:
            continue
        prev, nxt = contour[(i - 1) % n], contour[(i + 1) % n]
        a, b = prev[0], nxt[0]
        tin, tout = p - a, b - p
        if np.hypot(*tin) == 0 or np.hypot(*tout) == 0:
            continue
        tin, tout = tin / np.hypot(*tin), tout / np.hypot(*tout)

        def kappa(q0, q1, q2, deg):  # end curvature of a Bézier of degree deg at q0
            d1, d2 = q1 - q0, q2 - q1
            return (deg - 1) / deg * (d1[0] * d2[1] - d1[1] * d2[0]) / np.hypot(*d1) ** 3

        k_in = k_out = float("nan")
        if prev[1] is None and t == "curve":
            k_in = -kappa(p, a, contour[(i - 2) % n][0], 3)
        if nxt[1] is None and contour[(i + 2) % n][1] is None or (nxt[1] is None and contour[(i + 3) % n][1] == "curve"):
            pass
        j = (i + 1) % n
        # the out piece is cubic when the segment ending two off-curves later is a curve
        if nxt[1] is None and contour[(i + 2) % n][1] is None and contour[(i + 3) % n][1] == "curve":
            k_out = kappa(p, b, contour[(i + 2) % n][0], 3)
        _ = j
        out.append((p, tin, tout, k_in, k_out))
    return out


def angle(u, v) -> float:
    return math.degrees(math.atan2(abs(u[0] * v[1] - u[1] * v[0]), float(u @ v)))


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def src_font():
    return TTFont(SRC)


@pytest.fixture(scope="module")
def free_ttf(tmp_path_factory):
    out = tmp_path_factory.mktemp("free") / "free.ttf"
    return ff.fair_font(SRC, out, TOL, glyphs=CURVED + ["H", "space", "eacute"]), out


@pytest.fixture(scope="module")
def cubic_ufo():
    """A cubic UFO of the subset (the quadratic splines turned into cubics by fontTools' qu2cu)."""
    from fontTools.pens.pointPen import SegmentToPointPen
    from fontTools.pens.qu2cuPen import Qu2CuPen

    ufo = ff.ttf_to_ufo(SRC)
    tt = TTFont(SRC)
    gs = tt.getGlyphSet()
    for name in ["O", "S", "n"]:
        g = ufo[name]
        g.clearContours()
        gs[name].draw(Qu2CuPen(SegmentToPointPen(g.getPointPen()), 0.25, all_cubic=True))
    return ufo


@pytest.fixture(scope="module")
def fixed_ufo(cubic_ufo, tmp_path_factory):
    out = tmp_path_factory.mktemp("fixed") / "fixed.ufo"
    rep = ff.fair_font(ff.font_from_ufo(cubic_ufo), out, TOL, glyphs=["O", "S"], nodes="fixed")
    return rep, out


# ----------------------------------------------------------------------------- reading
def test_reading_keeps_points_types_and_start(src_font):
    f = ff.read_font(SRC)
    assert f.kind == "ttf" and f.glyph_order == src_font.getGlyphOrder()
    for name in ("O", "S", "n"):
        ours = [[(p.xy, p.type) for p in c.points] for c in f[name].contours]
        theirs = point_contours(src_font.getGlyphSet()[name].drawPoints)
        assert len(ours) == len(theirs)
        for a, b in zip(ours, theirs):
            assert [t for _, t in a] == [t for _, t in b]
            assert np.allclose([xy for xy, _ in a], [xy for xy, _ in b])
    assert f["eacute"].components and not f["eacute"].contours
    assert f["space"].contours == () and f["space"].width == src_font["hmtx"]["space"][0]


def test_ttf_to_ufo_keeps_widths_unicodes_and_quadratic_outlines(src_font):
    ufo = ff.ttf_to_ufo(SRC)
    cmap = src_font.getBestCmap()
    for name in src_font.getGlyphOrder():
        assert ufo[name].width == src_font["hmtx"][name][0]
        assert sorted(ufo[name].unicodes) == sorted(c for c, g in cmap.items() if g == name)
    gs = src_font.getGlyphSet()
    assert hausdorff(flatten(gs["S"].draw), flatten(ufo["S"].draw)) < 1e-9
    assert {p.segmentType for c in ufo["O"] for p in c} <= {"qcurve", None}
    assert [c.baseGlyph for c in ufo["eacute"].components] == ["e", "acute"]


# ----------------------------------------------------------------------------- free nodes
def test_free_ttf_within_tolerance_and_compiles(free_ttf, src_font):
    rep, out = free_ttf
    tt = TTFont(out)  # reopens
    gs, gs0 = tt.getGlyphSet(), src_font.getGlyphSet()
    for name in CURVED:
        dev = hausdorff(flatten(gs0[name].draw), flatten(gs[name].draw))
        assert dev <= TOL, (name, dev)
    row = {r["glyph"]: r for r in rep.rows}
    assert all(row[n]["changed"] for n in CURVED)
    assert all(row[n]["deviation"] <= TOL for n in CURVED)
    # everything else untouched: other glyphs, widths, composite, tables
    for name in ("H", "space", "eacute", "six", "acute", ".notdef"):
        assert tt["glyf"][name].compile(tt["glyf"]) == src_font["glyf"][name].compile(src_font["glyf"]), name
    assert tt["hmtx"].metrics == src_font["hmtx"].metrics or all(
        tt["hmtx"][n][0] == src_font["hmtx"][n][0] for n in src_font.getGlyphOrder())
    assert sorted(tt.keys()) == sorted(src_font.keys())
    assert tt["cmap"].getBestCmap() == src_font.getBestCmap()
    assert any("hinting" in n for n in rep.notes)


def test_free_keeps_corners_and_start_points(free_ttf):
    rep, _ = free_ttf
    f = rep.font
    smooth = g2 = 0
    for name in CURVED:
        before = f.original(name)
        after = f[name]
        assert len(before.contours) == len(after.contours)
        for cb, ca in zip(before.contours, after.contours):
            nb = node_geometry([(np.array(p.xy), p.type) for p in cb.points])
            na = node_geometry([(np.array(p.xy), p.type) for p in ca.points])
            pos = np.array([g[0] for g in na])
            # the start point stays the first node
            first_b = next(np.array(p.xy) for p in cb.points if p.type)
            first_a = next(np.array(p.xy) for p in ca.points if p.type)
            assert np.hypot(*(first_a - first_b)) <= TOL
            for p, tin, tout, kin, kout in na:  # G2 at the smooth nodes of the cubic result
                if angle(tin, tout) <= CORNER and not (math.isnan(kin) or math.isnan(kout)):
                    smooth += 1
                    g2 += abs(kin - kout) <= 1e-3 * max(abs(kin), abs(kout), 1e-6)
            for p, tin, tout, _, _ in nb:
                if angle(tin, tout) <= CORNER:
                    continue
                j = int(np.argmin(np.hypot(*(pos - p).T)))
                assert np.hypot(*(pos[j] - p)) < 1e-6, (name, p)
                assert angle(tin, na[j][1]) < 0.1 and angle(tout, na[j][2]) < 0.1, name
    assert smooth >= 20 and g2 >= 0.8 * smooth, (g2, smooth)


def test_free_puts_nodes_at_the_extrema(free_ttf):
    """Every x and y extremum of the faired cubics is an on-curve node: the roots of each
    cubic's dx/du and dy/du (numpy's polynomial roots) lie at its ends, not inside."""
    rep, _ = free_ttf
    inside = 0
    for name in CURVED:
        for c in rep.font[name].contours:
            for seg in c.segments():
                if seg.type != "curve":
                    continue
                p0, p1, p2, p3 = seg.points
                for ax in (0, 1):
                    # B'(u)/3 = (p1-p0)(1-u)^2 + 2(p2-p1)u(1-u) + (p3-p2)u^2
                    a, b, cc = p1[ax] - p0[ax], p2[ax] - p1[ax], p3[ax] - p2[ax]
                    roots = np.roots([a - 2 * b + cc, 2 * (b - a), a])
                    for r in roots:
                        if abs(r.imag) < 1e-12 and 1e-3 < r.real < 1 - 1e-3:
                            u = r.real
                            d = lambda t: (a * (1 - t) ** 2 + 2 * b * t * (1 - t) + cc * t * t)  # noqa: E731
                            inside += np.sign(d(u - 1e-3)) != np.sign(d(u + 1e-3))
    assert inside == 0
    rows = [r for r in rep.rows if r["glyph"] in CURVED]
    assert all(r["extrema_off_nodes_after"] == 0 for r in rows)


def test_empty_and_component_glyphs_pass_through(free_ttf):
    rep, _ = free_ttf
    row = {r["glyph"]: r for r in rep.rows}
    assert row["space"]["status"] == "empty" and not row["space"]["changed"]
    assert row["eacute"]["status"] == "components" and not row["eacute"]["changed"]
    assert not row["H"]["changed"]  # lines and corners only: nothing to fair


def test_summary_and_progress():
    calls = []
    rep = ff.fair_font(SRC, None, TOL, glyphs=["H", "space"], progress=lambda d, t, n: calls.append((d, t, n)))
    assert calls == [(1, 2, "H"), (2, 2, "space")]
    s = rep.summary()
    assert s["glyphs"] == 2 and s["with_contours"] == 1 and s["worst_deviation"][0] == "H"


# ----------------------------------------------------------------------------- fixed nodes
def test_fixed_nodes_keep_structure_and_make_g2(fixed_ufo, cubic_ufo):
    rep, out = fixed_ufo
    ufo = ufoLib2.Font.open(out)
    g2_total = smooth_total = 0
    for name in ("O", "S"):
        before = [[(np.array((p.x, p.y)), p.segmentType) for p in c] for c in cubic_ufo[name]]
        after = [[(np.array((p.x, p.y)), p.segmentType) for p in c] for c in ufo[name]]
        assert [[t for _, t in c] for c in before] == [[t for _, t in c] for c in after]
        for cb, ca in zip(before, after):
            for (pb, tb), (pa, ta) in zip(cb, ca):
                if tb is not None:
                    assert np.array_equal(pb, pa)  # every on-curve node exactly in place
            for p, tin, tout, kin, kout in node_geometry(ca):
                if angle(tin, tout) > CORNER or math.isnan(kin) or math.isnan(kout):
                    continue
                smooth_total += 1
                # G1 (to the tangent precision) and G2: equal curvature on both sides
                assert angle(tin, tout) < 1e-3, name
                g2_total += abs(kin - kout) <= 1e-3 * max(abs(kin), abs(kout), 1e-6)
        dev = hausdorff(flatten(cubic_ufo[name].draw), flatten(ufo[name].draw))
        assert dev <= TOL, (name, dev)
    assert smooth_total >= 15 and g2_total == smooth_total
    assert ufo["O"].width == cubic_ufo["O"].width
    assert [c.baseGlyph for c in ufo["eacute"].components] == ["e", "acute"]


def test_fixed_nodes_ufo_compiles_to_ttf(fixed_ufo, tmp_path):
    rep, _ = fixed_ufo
    out = ff.write_ttf(rep.font, tmp_path / "fixed.ttf", max_error=0.25)
    tt = TTFont(out)
    assert set(tt.getGlyphOrder()) >= {"O", "S", "n", "eacute"}
    tt.save(tmp_path / "again.ttf")
    TTFont(tmp_path / "again.ttf").getGlyphSet()["S"].draw(_Flatten())


def test_ufo_round_trip_unchanged_glyphs_and_anchors(cubic_ufo, tmp_path):
    ufo = ff.ttf_to_ufo(SRC)
    ufo["O"].appendAnchor({"name": "top", "x": 800, "y": 1500})
    ufo["O"].appendGuideline({"x": 100, "name": "g"})
    ufo["O"].lib["org.example.key"] = 7
    f = ff.font_from_ufo(ufo)
    res = ff.fair_glyph(f["O"], TOL, harmonize_only=True)
    f.replace(res.glyph)
    out = ff.write_ufo(f, tmp_path / "h.ufo")
    back = ufoLib2.Font.open(out)
    assert [(a.name, a.x, a.y) for a in back["O"].anchors] == [("top", 800, 1500)]
    assert back["O"].guidelines[0].name == "g" and back["O"].lib["org.example.key"] == 7
    assert len(ufo["O"].contours) == len(back["O"].contours)
    assert hausdorff(flatten(ufo["S"].draw), flatten(back["S"].draw)) == 0.0
    with pytest.raises(InvalidInputError, match="must not exist"):
        ff.write_ufo(f, out)
    ff.write_ufo(f, out, force=True)
    assert ufoLib2.Font.open(out)["O"].anchors[0].name == "top"


# ----------------------------------------------------------------------------- harmonize
def test_harmonize_moves_nodes_within_tolerance_to_g2(cubic_ufo):
    f = ff.font_from_ufo(cubic_ufo)
    for name in ("O", "S"):
        g = f[name]
        res = ff.fair_glyph(g, TOL, harmonize_only=True)
        skipped = res.report.harmonize_skipped
        made = 0
        for cb, ca in zip(g.contours, res.glyph.contours):
            assert [p.type for p in cb.points] == [p.type for p in ca.points]
            for pb, pa in zip(cb.points, ca.points):
                assert math.hypot(pb.x - pa.x, pb.y - pa.y) <= TOL
                if pb.type is None:
                    assert (pb.x, pb.y) == (pa.x, pa.y)  # handles never move
            for p, tin, tout, kin, kout in node_geometry([(np.array(p.xy), p.type) for p in ca.points]):
                if angle(tin, tout) < 0.5 and not (math.isnan(kin) or math.isnan(kout)):
                    made += abs(kin - kout) <= 1e-6 * max(abs(kin), abs(kout), 1e-9)
        assert made + skipped >= res.report.smooth_nodes - 1 and made > 0
        dev = hausdorff(flatten(lambda pen: g.draw_points(_P2S(pen))), flatten(lambda pen: res.glyph.draw_points(_P2S(pen))))
        assert dev <= TOL


def _P2S(pen):
    from fontTools.pens.pointPen import PointToSegmentPen

    return PointToSegmentPen(pen)


# ----------------------------------------------------------------------------- masters
def _warp(ufo):
    """Master B: a smooth non-affine warp of every point of master A (README)."""
    import copy

    b = copy.deepcopy(ufo)
    for g in b:
        for c in g.contours:
            for p in c:
                x, y = p.x, p.y
                p.x = x + 0.02 * y + 30 * math.sin(y / 400)
                p.y = y + 20 * math.sin(x / 300)
    return b


def test_masters_stay_compatible(cubic_ufo):
    from fontTools.varLib.interpolatable import test as interpolatable

    a = cubic_ufo
    b = _warp(a)
    names = ["n"]
    structural = {"open_path", "path_count", "node_count", "node_incompatibility", "contour_order",
                  "wrong_start_point"}
    before = interpolatable([a, b], glyphs=names, names=["A", "B"], upem=2048)
    assert not any(p["type"] in structural for ps in before.values() for p in ps)
    reps = ff.fair_masters([ff.font_from_ufo(a), ff.font_from_ufo(b)], TOL, glyphs=names)
    faired = [ff.to_ufo(r.font) for r in reps]
    assert all(r.rows[0]["changed"] for r in reps)
    after = interpolatable(faired, glyphs=names, names=["A", "B"], upem=2048)
    kinds_before = {(g, p["type"]) for g, ps in before.items() for p in ps}
    kinds_after = {(g, p["type"]) for g, ps in after.items() for p in ps}
    assert kinds_after <= kinds_before, kinds_after - kinds_before
    for ufo, src in zip(faired, (a, b)):
        for n in names:
            assert hausdorff(flatten(src[n].draw), flatten(ufo[n].draw)) <= TOL


# ----------------------------------------------------------------------------- bad input
def test_bad_input_gives_clear_errors(tmp_path):
    junk = tmp_path / "junk.ttf"
    junk.write_bytes(b"not a font at all")
    with pytest.raises(FormatError, match="TrueType or OpenType"):
        ff.read_font(junk)
    with pytest.raises(InvalidInputError, match="existing font"):
        ff.read_font(tmp_path / "missing.ttf")
    f = ff.read_font(SRC)
    with pytest.raises(InvalidInputError, match="glyph must be a glyph of the font; got 'nope'"):
        f["nope"]
    with pytest.raises(InvalidInputError, match="glyphs must be glyphs of the font"):
        ff.fair_font(SRC, None, TOL, glyphs=["O", "nope"])
    for bad in (0, -1.0, float("nan"), True):
        with pytest.raises(InvalidInputError, match="tolerance must be a positive"):
            ff.fair_glyph(f["O"], bad)
        with pytest.raises(InvalidInputError, match="tolerance must be a positive"):
            ff.fair_font(SRC, None, bad)
    with pytest.raises(InvalidInputError, match="nodes must be one of"):
        ff.fair_glyph(f["O"], TOL, nodes="loose")
    with pytest.raises(InvalidInputError, match="output must end in"):
        ff.write_font(f, tmp_path / "x.pdf")
    existing = tmp_path / "there.ttf"
    existing.write_bytes(b"")
    with pytest.raises(InvalidInputError, match="must not exist already"):
        ff.fair_font(SRC, existing, TOL, glyphs=["O"])  # refused before any fairing
    with pytest.raises(InvalidInputError, match="output must end in"):
        ff.fair_font(SRC, tmp_path / "x.svg", TOL)
    with pytest.raises(InvalidInputError, match="masters must be at least 2"):
        ff.fair_masters([f], TOL)


# ----------------------------------------------------------------------------- OTF (CFF)
def test_otf_charstrings_replaced_and_reopened(cubic_ufo, tmp_path):
    import ufo2ft
    src = tmp_path / "cubic.otf"
    ufo2ft.compileOTF(cubic_ufo).save(src)
    f = ff.read_font(src)
    assert f.kind == "otf"
    rep = ff.fair_font(f, tmp_path / "out.otf", TOL, glyphs=["O", "n", "space"], harmonize_only=True)
    assert [r["changed"] for r in rep.rows] == [True, True, False]
    a, b = TTFont(src), TTFont(tmp_path / "out.otf")
    ga, gb = a.getGlyphSet(), b.getGlyphSet()
    # both changed, within the tolerance ("n" moves by less than the integer rounding of CFF)
    assert 0 < hausdorff(flatten(ga["O"].draw), flatten(gb["O"].draw)) <= TOL
    assert hausdorff(flatten(ga["n"].draw), flatten(gb["n"].draw)) <= TOL
    for name in ("S", "H", "eacute"):  # (CFF has no components: ufo2ft drew eacute's outline)
        assert hausdorff(flatten(ga[name].draw), flatten(gb[name].draw)) == 0.0
    assert b["hmtx"].metrics == a["hmtx"].metrics
    with pytest.raises(InvalidInputError, match="CFF or UFO"):
        ff.write_otf(ff.read_font(SRC), tmp_path / "x.otf")


def test_keep_fewer_keeps_the_input_nodes_when_to_beziers_adds_some(src_font):
    g = ff.read_font(SRC)["O"]
    res = ff.fair_glyph(g, TOL, keep_fewer=True)
    assert res.report.input_nodes_kept >= 1
    assert res.glyph.n_nodes == g.n_nodes
    draw = [lambda pen, x=x: x.draw_points(_P2S(pen)) for x in (g, res.glyph)]
    assert hausdorff(flatten(draw[0]), flatten(draw[1])) <= TOL
