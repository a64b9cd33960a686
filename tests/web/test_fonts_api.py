"""The editor's font endpoints (/api/font/glyphs, /api/font/glyph, /api/font/export) against
fontTools and ufoLib2 as oracles: glyph lists from the font's own tables, outlines measured on
samples of the font's own segments (k-d tree distances, never the server's measure), other
glyphs compared byte for byte."""

from __future__ import annotations

import base64
import io
import math
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fontTools.pens.recordingPen import DecomposingRecordingPen, RecordingPen
from fontTools.ttLib import TTFont
from scipy.spatial import cKDTree

from fairspline import BSpline
from fairspline.web import glyphs as web_glyphs
from fairspline.web.api import MAX_BODY_BYTES

FONT = Path(__file__).resolve().parents[1] / "data" / "fonts" / "DejaVuSans-subset.ttf"


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode()


def _req(name="font.ttf", data=None, **kw):
    return {"filename": name, "content_base64": _b64(FONT.read_bytes() if data is None else data), **kw}


def _assert_4xx(r, status=None, fragment=None):
    assert 400 <= r.status_code < 500, (r.status_code, r.text[:300])
    if status is not None:
        assert r.status_code == status, r.text
    detail = r.json()["detail"]
    assert isinstance(detail, str) and detail and "\n" not in detail
    if fragment is not None:
        assert fragment in detail, detail
    return detail


# ---------------------------------------------------------------------- independent outline samples
def _bezier(ctrl: np.ndarray, n: int) -> np.ndarray:
    u = np.linspace(0.0, 1.0, n)[:, None]
    d = len(ctrl) - 1
    return sum(math.comb(d, k) * u**k * (1 - u) ** (d - k) * ctrl[k] for k in range(d + 1))


def _samples_of_recording(value, step=0.25) -> list[np.ndarray]:
    """Dense samples of each contour of a fontTools recording (lines, cubics, TrueType qcurves)."""
    out, cur, pts = [], None, []

    def seg(ctrl):
        ctrl = np.asarray(ctrl, float)
        length = np.sum(np.hypot(*np.diff(ctrl, axis=0).T))
        pts.append(_bezier(ctrl, max(8, int(length / step) + 2)))

    for op, args in value:
        if op == "moveTo":
            cur, start, pts = np.asarray(args[0], float), np.asarray(args[0], float), []
        elif op == "lineTo":
            seg([cur, args[0]])
            cur = np.asarray(args[0], float)
        elif op == "curveTo":
            seg([cur, *args])
            cur = np.asarray(args[-1], float)
        elif op == "qCurveTo":
            offs, end = [np.asarray(a, float) for a in args[:-1]], np.asarray(args[-1], float)
            for i, off in enumerate(offs):
                e = end if i == len(offs) - 1 else 0.5 * (off + offs[i + 1])
                seg([cur, off, e])
                cur = e
        elif op in ("closePath", "endPath"):
            if op == "closePath" and np.hypot(*(cur - start)) > 0:
                seg([cur, start])
            out.append(np.vstack(pts))
    return out


def _ttf_outline(tt: TTFont, name: str) -> list[np.ndarray]:
    pen = DecomposingRecordingPen(tt.getGlyphSet())
    tt.getGlyphSet()[name].draw(pen)
    return _samples_of_recording(pen.value)


def _ufo_outline(glyph) -> list[np.ndarray]:
    pen = RecordingPen()
    glyph.draw(pen)
    return _samples_of_recording(pen.value)


def _two_sided(a: list[np.ndarray], b: list[np.ndarray]) -> float:
    """Largest distance from any sample of one outline to the other outline (all contours)."""
    pa, pb = np.vstack(a), np.vstack(b)
    return float(max(cKDTree(pb).query(pa)[0].max(), cKDTree(pa).query(pb)[0].max()))


def _curve_samples(doc: dict, n: int = 20000) -> np.ndarray:
    c = BSpline(np.array(doc["knots"]), np.array(doc["control_points"]), doc["degree"])
    return c(np.linspace(*c.domain, n))


def _ufo_zip_of_font() -> bytes:
    """The test font as a zipped .ufo folder, drawn into ufoLib2 through fontTools' point pens."""
    import tempfile

    import ufoLib2

    tt = TTFont(FONT)
    ufo = ufoLib2.Font()
    ufo.info.unitsPerEm = tt["head"].unitsPerEm
    ufo.info.familyName = "Test"
    gs = tt.getGlyphSet()
    cmap = tt.getBestCmap()
    for name in tt.getGlyphOrder():
        g = ufo.newGlyph(name)
        g.width = tt["hmtx"][name][0]
        g.unicodes = sorted(c for c, n in cmap.items() if n == name)
        gs[name].drawPoints(g.getPointPen())
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "Test.ufo"
        ufo.save(path)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            for f in sorted(path.rglob("*")):
                if f.is_file():
                    zf.write(f, f"Test.ufo/{f.relative_to(path).as_posix()}")
    return buf.getvalue()


# ---------------------------------------------------------------------- listing and opening
def test_font_glyphs_are_listed_as_the_font_tables_say(client):
    r = client.post("/api/font/glyphs", json=_req())
    assert r.status_code == 200, r.text
    out = r.json()
    tt = TTFont(FONT)
    assert out["kind"] == "ttf" and out["units_per_em"] == tt["head"].unitsPerEm
    assert [g["name"] for g in out["glyphs"]] == tt.getGlyphOrder()
    cmap = tt.getBestCmap()
    gs = tt.getGlyphSet()
    for g in out["glyphs"]:
        pen = RecordingPen()
        gs[g["name"]].draw(pen)
        assert g["contours"] == sum(op == "closePath" for op, _ in pen.value), g
        assert g["unicodes"] == sorted(c for c, n in cmap.items() if n == g["name"])
    assert {g["name"]: g["unicodes"] for g in out["glyphs"]}["six"] == [ord("6")]


@pytest.mark.parametrize("name", ["O", "S", "a"])
def test_font_glyph_opens_as_runs_that_trace_the_outline(client, name):
    r = client.post("/api/font/glyph", json=_req(glyph=name))
    assert r.status_code == 200, r.text
    out = r.json()
    tt = TTFont(FONT)
    ref = _ttf_outline(tt, name)
    assert out["contours"] == len(ref) and out["units_per_em"] == 2048
    # 0.5 units per 1000 per em, plus one for TrueType's integer grid
    assert out["tolerance"] == pytest.approx(0.5 * 2048 / 1000 + 1.0)
    assert 0 < out["fair_tolerance"] < out["tolerance"]
    pieces = []
    for run in out["runs"]:
        if run["kind"] == "line":
            p = np.array(run["points"], float)
            pieces.append(_bezier(p, 5000))
        else:
            pieces.append(_curve_samples(run["curve"]))
    # the runs, together, are the outline: within 0.05 font units both ways (2048 units/em)
    assert _two_sided(pieces, ref) < 0.05 + 0.25  # + the oracle's sample step
    pts = np.vstack(pieces)
    assert cKDTree(pts).query(np.vstack(ref))[0].max() < 0.3
    # every run's curve ends on a node of the glyph: the runs are cut at nodes, nowhere else
    coords, _ends, flags = tt["glyf"][name].getCoordinates(tt["glyf"])
    nodes = np.array([c for c, f in zip(coords, flags) if f & 1], float)
    for run in out["runs"]:
        if run["kind"] == "curve" and not run["closed"]:
            ends = _curve_samples(run["curve"], 2)
            assert cKDTree(nodes).query(ends)[0].max() < 1e-6
    kinds = [r["kind"] for r in out["runs"]]
    if name == "O":  # two closed contours without corners: one periodic run each
        assert kinds == ["curve", "curve"] and all(r["closed"] for r in out["runs"])
    else:
        assert "line" in kinds and "curve" in kinds


# ---------------------------------------------------------------------- export
def _faired_runs(client, runs, tol):
    docs = []
    for run in runs:
        if run["kind"] == "line":
            docs.append(None)
            continue
        r = client.post("/api/fair", json={"curve": run["curve"], "target": "auto", "tolerance": tol, "ends": "G1",
                                           "max_iterations": 40, "stream": False})
        assert r.status_code == 200, r.text
        docs.append(r.json()["curve"])
    return docs


def test_font_export_of_edited_runs_is_a_ttf_within_tolerance_with_other_glyphs_unchanged(client):
    opened = client.post("/api/font/glyph", json=_req(glyph="S")).json()
    tol = opened["tolerance"]
    curves = _faired_runs(client, opened["runs"], opened["fair_tolerance"])
    before = FONT.read_bytes()
    r = client.post("/api/font/export", json=_req(name="dejavu.ttf", glyph="S", tolerance=tol, curves=curves))
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "font/ttf"
    assert 'filename="dejavu-faired.ttf"' in r.headers["content-disposition"]
    assert FONT.read_bytes() == before
    src, out = TTFont(FONT), TTFont(io.BytesIO(r.content))
    assert out.getGlyphOrder() == src.getGlyphOrder()
    dev = _two_sided(_ttf_outline(out, "S"), _ttf_outline(src, "S"))
    print(f"S: tolerance {tol:.3f}, faired within {opened['fair_tolerance']:.3f}, measured {dev:.3f}")
    assert dev <= tol, dev
    assert dev > 1e-3  # it did change
    report = __import__("json").loads(r.headers["x-fairspline-report"])
    assert report["mode"] == "curves"
    assert report["max_deviation"] == pytest.approx(dev, abs=0.3)  # the server's measure agrees with ours
    for name in src.getGlyphOrder():
        if name != "S":
            assert out["glyf"][name].compile(out["glyf"]) == src["glyf"][name].compile(src["glyf"]), name
            assert out["hmtx"][name] == src["hmtx"][name]
    assert out["hmtx"]["S"][0] == src["hmtx"]["S"][0]  # the advance width stays
    assert out["cmap"].getBestCmap() == src["cmap"].getBestCmap()


def test_font_export_fair_mode_from_a_zipped_ufo_is_a_ufoz_within_tolerance(client):
    import tempfile

    import ufoLib2

    tol = 1.0
    data = _ufo_zip_of_font()
    listed = client.post("/api/font/glyphs", json=_req(name="Test.zip", data=data)).json()
    assert listed["kind"] == "ufo" and {g["name"] for g in listed["glyphs"]} >= {"O", "S", "a", "e", "six"}
    r = client.post("/api/font/export", json=_req(name="Test.zip", data=data, glyph="a", tolerance=tol, mode="fair"))
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "application/zip"
    with tempfile.TemporaryDirectory() as tmp:
        with zipfile.ZipFile(io.BytesIO(r.content)) as zf:
            tops = {n.split("/")[0] for n in zf.namelist()}
            assert tops == {"Test-faired.ufo"}
            zf.extractall(tmp)
        new = ufoLib2.Font.open(Path(tmp) / "Test-faired.ufo")
        with zipfile.ZipFile(io.BytesIO(data)) as zf:
            zf.extractall(Path(tmp) / "in")
        old = ufoLib2.Font.open(Path(tmp) / "in" / "Test.ufo")
        dev = _two_sided(_ufo_outline(new["a"]), _ufo_outline(old["a"]))
        assert 1e-3 < dev <= tol, dev
        for name in old.keys():
            if name != "a":
                a = [[(p.x, p.y, p.segmentType) for p in c] for c in old[name].contours]
                b = [[(p.x, p.y, p.segmentType) for p in c] for c in new[name].contours]
                assert a == b, name


def test_font_export_glyph_alone_is_a_glif(client):
    from fontTools.ufoLib.glifLib import readGlyphFromString

    runs = client.post("/api/font/glyph", json=_req(glyph="O")).json()["runs"]
    r = client.post("/api/font/export", json=_req(glyph="O", tolerance=1.0, format="glif",
                                                  curves=[x.get("curve") for x in runs]))
    assert r.status_code == 200, r.text
    assert 'filename="O.glif"' in r.headers["content-disposition"]

    class G:
        pass

    g, pen = G(), RecordingPen()
    from fontTools.pens.pointPen import PointToSegmentPen

    readGlyphFromString(r.content, g, PointToSegmentPen(pen))
    assert g.unicodes == [ord("O")] and g.width == TTFont(FONT)["hmtx"]["O"][0]
    dev = _two_sided(_samples_of_recording(pen.value), _ttf_outline(TTFont(FONT), "O"))
    assert dev <= web_glyphs.FIT_SHARE * 1.0 + 0.05, dev  # unfaired runs: only the Bézier fit moves them


# ---------------------------------------------------------------------- bad input
def test_font_bad_uploads_are_4xx_with_a_message(client):
    _assert_4xx(client.post("/api/font/glyphs", json=_req(data=b"not a font at all")), 400, "TrueType or OpenType")
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="f.woff")), 400, "filename must end in")
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="f.zip", data=b"PK no zip")), 400, "zip archive")
    _assert_4xx(client.post("/api/font/glyphs", json={"filename": "f.ttf", "content_base64": "***"}), 400, "base64")
    _assert_4xx(client.post("/api/font/glyph", json=_req(glyph="nosuchglyph")), 400, "'nosuchglyph'")
    runs = client.post("/api/font/glyph", json=_req(glyph="S")).json()["runs"]
    _assert_4xx(client.post("/api/font/export", json=_req(glyph="S", tolerance=1.0, curves=[None])), 400,
                "one entry per run")
    _assert_4xx(client.post("/api/font/export", json=_req(glyph="S", tolerance=1.0, curves=[None] * len(runs))), 400,
                "must be a curve")
    _assert_4xx(client.post("/api/font/export", json=_req(glyph="S", tolerance=1.0)), 400, "curves must be given")
    _assert_4xx(client.post("/api/font/export", json=_req(glyph="S", tolerance=-1.0, mode="fair")), 422)
    # oversized: refused on its length, before it is parsed
    big = {"filename": "f.ttf", "content_base64": "A" * (MAX_BODY_BYTES + 8)}
    _assert_4xx(client.post("/api/font/glyphs", json=big), 413, "at most")


def _zip(members: dict[str, bytes]) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return buf.getvalue()


def test_font_hostile_zips_are_refused_and_nothing_escapes(client, tmp_path, monkeypatch):
    victim = Path("/tmp") / "fairspline-fontweb-escape-test"
    victim.unlink(missing_ok=True)
    evil = _zip({"Test.ufo/metainfo.plist": b"<plist/>", "Test.ufo/../../../../tmp/fairspline-fontweb-escape-test": b"x"})
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="x.zip", data=evil)), 400, "relative paths")
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="x.zip", data=_zip({"/etc/x.ufo/a": b"x"}))), 400,
                "relative paths")
    assert not victim.exists()
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="x.zip", data=_zip({"a.txt": b"x", "b.ufo/c": b"y"}))),
                400, "exactly one .ufo folder")
    # a link member
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        info = zipfile.ZipInfo("Test.ufo/metainfo.plist")
        info.external_attr = (0o120777 << 16)
        zf.writestr(info, "/etc/passwd")
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="x.zip", data=buf.getvalue())), 400, "links")
    # a zip bomb: 1 MB of zeros deflates to a kilobyte; the inflated bytes are counted as they come
    monkeypatch.setattr(web_glyphs, "MAX_UNZIPPED_BYTES", 100_000)
    bomb = _zip({"Test.ufo/metainfo.plist": b"\0" * 1_000_000})
    assert len(bomb) < 5000
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="x.ufoz", data=bomb)), 400, "inflate to at most")
    # a zipped folder that is no UFO
    _assert_4xx(client.post("/api/font/glyphs", json=_req(name="x.zip", data=_zip({"T.ufo/a.txt": b"x"}))), 400,
                "metainfo.plist")


def test_font_composite_glyph_opens_without_runs_and_passes_through(client):
    out = client.post("/api/font/glyph", json=_req(glyph="eacute")).json()
    assert out["contours"] == 0 and out["components"] == 2 and out["runs"] == []
    r = client.post("/api/font/export", json=_req(glyph="eacute", tolerance=2.0, curves=[]))
    assert r.status_code == 200, r.text
    src, new = TTFont(FONT), TTFont(io.BytesIO(r.content))
    assert [c.glyphName for c in new["glyf"]["eacute"].components] == [c.glyphName for c in src["glyf"]["eacute"].components]


def test_font_export_of_an_otf_is_an_otf_with_the_cff_glyph_replaced(client, tmp_path):
    import ufo2ft
    import ufoLib2

    with zipfile.ZipFile(io.BytesIO(_ufo_zip_of_font())) as zf:
        zf.extractall(tmp_path)
    otf = ufo2ft.compileOTF(ufoLib2.Font.open(tmp_path / "Test.ufo"))
    buf = io.BytesIO()
    otf.save(buf)
    data = buf.getvalue()
    opened = client.post("/api/font/glyph", json=_req(name="t.otf", data=data, glyph="O")).json()
    assert [r["kind"] for r in opened["runs"]] == ["curve", "curve"]
    curves = _faired_runs(client, opened["runs"], opened["fair_tolerance"])
    r = client.post("/api/font/export", json=_req(name="t.otf", data=data, glyph="O", tolerance=opened["tolerance"],
                                                  curves=curves))
    assert r.status_code == 200, r.text
    assert r.headers["content-type"] == "font/otf" and 'filename="t-faired.otf"' in r.headers["content-disposition"]
    src, new = TTFont(io.BytesIO(data)), TTFont(io.BytesIO(r.content))
    assert "CFF " in new and "glyf" not in new
    dev = _two_sided(_ttf_outline(new, "O"), _ttf_outline(src, "O"))
    assert 1e-3 < dev <= opened["tolerance"], dev
    cs_src, cs_new = src["CFF "].cff.topDictIndex[0].CharStrings, new["CFF "].cff.topDictIndex[0].CharStrings
    for name in src.getGlyphOrder():
        if name != "O":
            cs_src[name].decompile()
            cs_new[name].decompile()
            assert cs_new[name].program == cs_src[name].program, name
