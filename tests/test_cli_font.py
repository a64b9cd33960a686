"""``fairspline font``: the real command line (``main([...])``) on a subset of DejaVu Sans.

Oracles: fontTools and ufoLib2 open what was written; the outlines are measured with
fontTools' own pens and scipy's k-d tree (tests/fontkit.py), never with the code under test;
glyphs not asked for must be byte-identical in the output's ``glyf`` table.
"""

from __future__ import annotations

import csv
import json
import re

import fontkit
import pytest
from cli_helpers import one_line_error, run

from fairspline.cli import main

TOL = 2.0


@pytest.fixture(scope="module")
def fonts(tmp_path_factory):
    return fontkit.make_pair(tmp_path_factory.mktemp("fonts"))


@pytest.fixture(scope="module")
def faired_ttf(fonts, tmp_path_factory):
    """One real run: glyph O by name and e by character, with report, gallery and progress."""
    ttf, _ = fonts
    d = tmp_path_factory.mktemp("out")
    out, report, gallery = d / "faired.ttf", d / "report.csv", d / "gallery"
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["font", str(ttf), "-o", str(out), "--tolerance", str(TOL), "--glyphs", "O", "--chars", "e",
                     "--report", str(report), "--gallery", str(gallery), "--progress", "always"])
    return code, err.getvalue(), out, report, gallery


def test_font_fairs_the_chosen_glyphs_within_the_tolerance(fonts, faired_ttf):
    ttf, _ = fonts
    code, err, out, _, _ = faired_ttf
    assert code == 0, err
    from fontTools.ttLib import TTFont

    a, b = TTFont(ttf), TTFont(out)
    assert b.getGlyphOrder() == a.getGlyphOrder()
    for name in ("O", "e"):
        before, after = fontkit.ttf_samples(ttf, name), fontkit.ttf_samples(out, name)
        assert len(before) == len(after)  # same contours
        dev = fontkit.distance(before, after)
        assert 0 < dev <= TOL + fontkit.SPACING / 2, (name, dev)
    for name in ("S", "a", "six", ".notdef"):  # not asked for: untouched
        assert b["glyf"][name].compile(b["glyf"]) == a["glyf"][name].compile(a["glyf"]), name
    for name in a.getGlyphOrder():
        assert b["hmtx"][name][0] == a["hmtx"][name][0]  # advance widths kept
    assert a.getBestCmap() == b.getBestCmap()


def test_font_reports_progress_and_a_summary_that_matches_the_report(faired_ttf):
    code, err, _, report, _ = faired_ttf
    lines = err.strip().splitlines()
    assert [ln for ln in lines if "glyph " in ln and "/2" in ln] == ["font: glyph 1/2 O", "font: glyph 2/2 e"]
    summary = lines[-1]
    assert summary.startswith("font: 2 glyphs: 2 faired, 0 unchanged, 0 failed"), summary
    rows = list(csv.DictReader(report.open()))
    assert [r["glyph"] for r in rows] == ["O", "e"]
    devs = [float(r["deviation"]) for r in rows]
    assert all(0 < d <= TOL for d in devs) and {r["status"] for r in rows} == {"faired"}
    worst = float(re.search(r"worst ([0-9.]+)", summary)[1])
    assert worst == pytest.approx(max(devs), rel=1e-2)
    nodes = re.search(r"nodes (\d+) -> (\d+)", summary)
    assert int(nodes[1]) == sum(int(r["nodes_before"]) for r in rows)
    assert int(nodes[2]) == sum(int(r["nodes_after"]) for r in rows)
    assert "(tolerance 2, 2/2 within)" in summary
    # the rows' node counts are the files' on-curve points
    assert int(rows[0]["nodes_before"]) == 8  # DejaVu's O: two contours of 4 extreme points
    # the G2 count is that of the written quadratics (cu2qu's joins are G1), measured here apart
    out = report.with_name("faired.ttf")
    for r in rows:
        joins, g2 = fontkit.g2_joins(out, r["glyph"])
        assert (int(r["smooth_nodes"]), int(r["g2_nodes"])) == (joins, g2), r["glyph"]
    g2 = re.search(r"G2 at (\d+)/(\d+) smooth joins", summary)
    assert (int(g2[1]), int(g2[2])) == (sum(int(r["g2_nodes"]) for r in rows), sum(int(r["smooth_nodes"]) for r in rows))


def test_font_gallery_has_a_picture_per_glyph(faired_ttf):
    _, _, _, _, gallery = faired_ttf
    page = (gallery / "index.html").read_text()
    pngs = sorted(gallery.glob("*.png"))
    assert len(pngs) == 2
    for p in pngs:
        data = p.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
        assert p.name in page
    from matplotlib.image import imread

    img = imread(pngs[0])
    assert img.shape[0] > 200 and img.shape[1] > 400
    assert img[..., :3].std() > 0.05  # not a blank picture


def test_font_ufo_fixed_nodes_keeps_every_on_curve_node(fonts, tmp_path, capsys):
    _, ufo = fonts
    out = tmp_path / "fixed.ufo"
    code, _, err = run(capsys, "font", ufo, "-o", out, "--tolerance", TOL, "--glyphs", "O", "--nodes", "fixed", "--json")
    assert code == 0, err
    import ufoLib2

    a, b = ufoLib2.Font.open(ufo), ufoLib2.Font.open(out)
    assert sorted(a.keys()) == sorted(b.keys())
    on = lambda g: [(p.x, p.y, p.segmentType) for c in g for p in c if p.segmentType]  # noqa: E731
    assert on(b["O"]) == on(a["O"])
    dev = fontkit.distance(fontkit.ufo_samples(ufo, "O"), fontkit.ufo_samples(out, "O"))
    assert 0 < dev <= TOL + fontkit.SPACING / 2
    assert b["O"].width == a["O"].width
    assert on(b["S"]) == on(a["S"]) and len(b["S"]) == len(a["S"])


def test_font_json_and_harmonize_only_to_a_compiled_ttf(fonts, tmp_path, capsys):
    _, ufo = fonts
    out = tmp_path / "h.ttf"
    code, stdout, err = run(capsys, "font", ufo, "-o", out, "--tolerance", TOL, "--glyphs", "S", "--harmonize-only", "--json", "-q")
    assert code == 0, err
    assert err == ""  # -q
    doc = json.loads(stdout)
    assert [g["glyph"] for g in doc["glyphs"]] == ["S"]
    assert doc["summary"]["glyphs"] == 1 and doc["outputs"] == [str(out)]
    from fontTools.ttLib import TTFont

    tt = TTFont(out)  # compiled from the UFO (ufo2ft)
    assert "glyf" in tt and set(fontkit.GLYPHS) <= set(tt.getGlyphOrder())
    dev = fontkit.distance(fontkit.ufo_samples(ufo, "S"), fontkit.ttf_samples(out, "S"))
    assert dev <= TOL + 1.0  # harmonize moves by at most the tolerance; cu2qu adds at most 1 unit


def test_font_masters_stay_compatible(fonts, tmp_path, capsys):
    import ufoLib2

    _, ufo = fonts
    bold = tmp_path / "Bold.ufo"
    f = ufoLib2.Font.open(ufo)
    for g in f:
        for c in g:
            for p in c:
                p.x, p.y = p.x * 1.1 + 3, p.y * 0.98
    f.save(bold)
    out = tmp_path / "masters"
    code, _, err = run(capsys, "font", "--masters", ufo, bold, "-o", out, "--tolerance", TOL, "--glyphs", "O,e", "--harmonize-only")
    assert code == 0, err
    a, b = ufoLib2.Font.open(out / ufo.name), ufoLib2.Font.open(out / "Bold.ufo")
    types = lambda g: [[p.segmentType for p in c] for c in g]  # noqa: E731
    for name in a.keys():
        assert types(a[name]) == types(b[name]), name
    assert err.strip().splitlines()[-1].startswith("font: 4 glyphs: ")
    from fontTools.varLib import interpolatable

    structural = ("glyph_missing", "path_count", "node_count", "node_incompatibility", "contour_order")

    def problems(fonts):
        found = interpolatable.test(fonts, glyphs=["O", "e"], names=["light", "bold"])
        return [p["type"] for ps in found.values() for p in ps if p["type"] in structural]

    assert problems([a, b]) == []
    del b["e"][0].points[1]  # the check itself sees a broken pair
    assert "node_count" in problems([a, b])


# ------------------------------------------------------------------------------- errors
@pytest.mark.parametrize("args, fragment", [
    (["--glyphs", "Q"], "--glyphs must name glyphs of the font; got 'Q'"),
    (["--chars", "Z"], "--chars must be characters of the font"),
    (["--tolerance", "0"], "--tolerance must be a finite number > 0"),
    (["--tolerance", "-1"], "--tolerance must be a finite number > 0"),
])
def test_font_errors_are_one_line_and_leave_nothing(fonts, tmp_path, capsys, args, fragment):
    ttf, _ = fonts
    out = tmp_path / "x.ttf"
    argv = ["font", ttf, "-o", out, "--tolerance", TOL] + args
    one_line_error(*run(capsys, *argv)[::2], fragment)
    assert list(tmp_path.iterdir()) == []


def test_font_refuses_what_it_cannot_write(fonts, tmp_path, capsys):
    ttf, ufo = fonts
    one_line_error(*run(capsys, "font", ttf, "-o", tmp_path / "x.otf", "--tolerance", 1)[::2],
                   "--output must end in .ttf or .ufo for a .ttf input; got 'x.otf'")
    one_line_error(*run(capsys, "font", ufo, "-o", tmp_path / "x.svg", "--tolerance", 1)[::2], "--output must end in")
    bad = tmp_path / "bad.ttf"
    bad.write_bytes(b"not a font at all" * 10)
    one_line_error(*run(capsys, "font", bad, "-o", tmp_path / "y.ttf", "--tolerance", 1)[::2], "font must be a TrueType or OpenType")
    one_line_error(*run(capsys, "font", tmp_path / "none.ttf", "-o", tmp_path / "z.ttf", "--tolerance", 1)[::2], "IN must be an existing font")
    one_line_error(*run(capsys, "font", tmp_path / "notes.txt", "-o", tmp_path / "z.ttf", "--tolerance", 1)[::2], "font must be a .ufo, .ttf or .otf")
    one_line_error(*run(capsys, "font", ttf, "-o", tmp_path / "w.ttf", "--tolerance", 1, "--report", tmp_path / "no" / "r.csv")[::2],
                   "--report must be in an existing directory")
    one_line_error(*run(capsys, "font", ttf, "-o", tmp_path / "w.ttf", "--tolerance", 1, "--report", tmp_path / "r.txt")[::2],
                   "--report must end in .csv or .json")
    existing = tmp_path / "exists.ttf"
    existing.write_bytes(b"keep")
    one_line_error(*run(capsys, "font", ttf, "-o", existing, "--tolerance", 1)[::2], "must not exist already")
    assert existing.read_bytes() == b"keep"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.ttf", "exists.ttf"]


def test_font_failure_after_writing_leaves_no_output(fonts, tmp_path, capsys, monkeypatch):
    ttf, _ = fonts
    import fairspline.batch.font_gallery as fg

    def broken(*a, **k):
        raise OSError(28, "No space left on device", str(tmp_path / "gallery"))

    monkeypatch.setattr(fg, "write_gallery", broken)
    out, report = tmp_path / "f.ttf", tmp_path / "r.json"
    argv = ["font", ttf, "-o", out, "--tolerance", TOL, "--glyphs", "O", "--harmonize-only", "--report", report,
            "--gallery", tmp_path / "gallery"]
    one_line_error(*run(capsys, *argv)[::2], "No space left on device")
    assert list(tmp_path.iterdir()) == []  # the font and the report written before were removed


def test_font_help_has_examples(capsys):
    code, out, _ = run(capsys, "font", "--help")
    assert code == 0 and "examples" in out and "\n  fairspline font " in out and "--nodes" in out


def test_the_help_states_the_library_corner_angle(capsys):
    from fairspline.fonts.fairglyph import DEFAULT_ANGLE

    assert main(["font", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert f"(default {DEFAULT_ANGLE:g}, fairspline.fonts' own)" in out
