"""Batch sources: every reader, per-item problems, and the command line."""

from __future__ import annotations

import json

import numpy as np
import pytest

import fairspline as fs
import fairspline.batch as fb
from fairspline.batch.sources import expand, read_source
from fairspline.cli import main

from .batch_helpers import cheap_options


def arc(m=13, r=1.0, a=1.2, noise=0.0, seed=0):
    t = np.linspace(0, a, m)
    return np.c_[r * np.cos(t), r * np.sin(t)] + np.random.default_rng(seed).normal(0, noise, (m, 2))


def empty_font(path):
    from fontTools.fontBuilder import FontBuilder
    from fontTools.pens.ttGlyphPen import TTGlyphPen

    b = FontBuilder(1000, isTTF=True)
    b.setupGlyphOrder([".notdef"])
    b.setupCharacterMap({})
    b.setupGlyf({".notdef": TTGlyphPen(None).glyph()})
    b.setupHorizontalMetrics({".notdef": (500, 0)})
    b.setupHorizontalHeader(ascent=800, descent=-200)
    b.setupNameTable({"familyName": "Empty", "styleName": "Regular"})
    b.setupOS2()
    b.setupPost()
    b.save(str(path))
    return path


def test_bad_sources_are_reported_per_item_and_the_rest_completes(tmp_path, capsys):
    d = tmp_path / "in"
    d.mkdir()
    np.savetxt(d / "good.csv", arc(noise=1e-3), delimiter=",", header="x,y", comments="")
    (d / "broken.csv").write_text("x,y\n1,2\nthis is not a number\n")
    empty_font(d / "empty.ttf")
    p3 = np.c_[arc(), np.linspace(0, 0.5, 13) ** 2]  # a space curve: faired in 3D; its SVG is the plan view
    np.savetxt(d / "space.csv", p3, delimiter=",", header="x,y,z", comments="")
    res = fb.run([str(d), str(tmp_path / "nothing-*.csv")], tmp_path / "out", options=cheap_options(), workers=0, progress="never")
    errors = {e["source"].rsplit("/", 1)[-1]: e["error"] for e in res.source_errors}
    assert set(errors) == {"broken.csv", "empty.ttf", "nothing-*.csv"}
    assert "no glyph outline" in errors["empty.ttf"] and "matches no readable file" in errors["nothing-*.csv"]
    rows = {r["key"]: r for r in res.rows}
    assert set(rows) == {"good/r0", "space/r0"}
    assert rows["good/r0"]["status"] != "failed" and (tmp_path / "out" / "curves" / "good" / "r0.json").is_file()
    assert rows["space/r0"]["status"] != "failed"
    assert fs.io.read_curve(tmp_path / "out" / "curves" / "space" / "r0.json").dimension == 3
    html = (tmp_path / "out" / "index.html").read_text()
    assert "empty.ttf" in html and "source-errors" in html
    # the command line says the same and exits 1
    code = main(["batch", str(d), "--out", str(tmp_path / "cli"), "--workers", "0", "--tolerance", "0.02", "--smooth", "3",
                 "--samples", "21", "--max-iterations", "1", "--to", "svg,dxf"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 1  # the sources not read
    assert "2 curves (2 max_iterations)" in err and "source not read" in err and "failed" not in err.split("source not read")[0]
    assert (tmp_path / "cli" / "curves" / "good" / "r0.svg").is_file() and (tmp_path / "cli" / "outlines" / "good.dxf").is_file()
    # the space run: its DXF keeps z, its SVG is the plan view (the projection onto x, y), and its row says so
    space = fs.io.read_curve(tmp_path / "cli" / "curves" / "space" / "r0.json")
    dxf = fs.io.read_curve(tmp_path / "cli" / "curves" / "space" / "r0.dxf")
    t = np.linspace(*space.domain, 50)
    assert dxf.dimension == 3 and np.abs(dxf.evaluate(np.linspace(*dxf.domain, 50)) - space.evaluate(t)).max() < 1e-9
    svg = (tmp_path / "cli" / "curves" / "space" / "r0.svg").read_text()
    start = [float(v) for v in svg.split('d="M ', 1)[1].split(" C", 1)[0].split()]
    assert np.allclose([start[0], -start[1]], space.evaluate(space.domain[0])[:2], atol=1e-6)  # y up: flipped in SVG
    rows = {r["key"]: r for r in fb.read_report(tmp_path / "cli")}
    assert rows["space/r0"]["status"] == "max_iterations" and "plan view (x, y)" in rows["space/r0"]["warnings"]
    assert (tmp_path / "cli" / "outlines" / "space.svg").is_file()


def test_geojson_svg_and_dxf_sources(tmp_path):
    ring = [[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]]
    doc = {"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {"name": "coast"}, "geometry": {"type": "LineString", "coordinates": arc(9).tolist()}},
        {"type": "Feature", "properties": {}, "geometry": {"type": "MultiPolygon", "coordinates": [[ring]]}},
    ]}  # fmt: skip
    (tmp_path / "a.geojson").write_text(json.dumps(doc))
    ents = read_source(tmp_path / "a.geojson")
    assert [(e.name, e.closed, len(e.points)) for e in ents] == [("a/coast/l0", False, 9), ("a/f1/l0", True, 4)]

    (tmp_path / "p.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg"><path id="s" d="M0 0 C 1 1 2 1 3 0 L 3 -1 Z M 5 5 Q 6 7 7 5"/></svg>')
    ents = read_source(tmp_path / "p.svg")
    assert [(e.name, e.closed) for e in ents] == [("p/s/s0", True), ("p/s/s1", False)]
    assert np.allclose(ents[0].points[0], [0, 0]) and len(ents[0].points) > 4  # the cubic is sampled

    ezdxf = pytest.importorskip("ezdxf")
    dx = ezdxf.new()
    msp = dx.modelspace()
    c = fs.interpolate(arc(8)).curve.clamped()
    msp.add_open_spline(np.c_[c.control_points, np.zeros(len(c.control_points))], degree=c.degree, knots=list(c.knots))
    msp.add_lwpolyline([(0, 0), (1, 0), (1, 1)], close=True)
    msp.add_spline(fit_points=[(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0)])
    dx.saveas(tmp_path / "m.dxf")
    ents = read_source(tmp_path / "m.dxf")
    assert [(e.curve is not None, e.closed) for e in ents] == [(True, False), (False, True), (False, False)]
    assert np.allclose(ents[0].curve.evaluate(ents[0].curve.domain[0]), arc(8)[0])


def test_multi_curve_cad_files_and_directories(tmp_path):
    rhino3dm = pytest.importorskip("rhino3dm")
    from fairspline.io import write_curve

    curves = [fs.interpolate(arc(7, r)).curve for r in (1.0, 2.0, 3.0)]
    model = rhino3dm.File3dm()
    from fairspline.io.rhino import to_rhino

    for c in curves:
        model.Objects.AddCurve(to_rhino(c))
    model.Write(str(tmp_path / "three.3dm"), 7)
    ents = read_source(tmp_path / "three.3dm")
    assert [e.name for e in ents] == ["three/curve0", "three/curve1", "three/curve2"]
    assert np.allclose(ents[2].curve.evaluate(ents[2].curve.domain[1]), curves[2].evaluate(curves[2].domain[1]))
    write_curve(curves[0], tmp_path / "one.step")
    sub = tmp_path / "sub"
    sub.mkdir()
    write_curve(curves[1], sub / "c.json")
    np.savetxt(sub / "pts.txt", arc(6))
    ents, errs = expand([str(tmp_path)])
    assert not errs
    assert [e.name for e in ents] == ["one", "sub/c", "sub/pts", "three/curve0", "three/curve1", "three/curve2"]
    ents, errs = expand([str(tmp_path / "sub" / "*.txt"), str(tmp_path / "sub" / "pts.txt")])
    assert [e.name for e in ents] == ["pts", "pts~2"] and not errs


# ------------------------------------------------------------------ every curve of a CAD file
def _three_3dm(path, curves):
    rhino3dm = pytest.importorskip("rhino3dm")
    from fairspline.io.rhino import to_rhino

    model = rhino3dm.File3dm()
    for c in curves:
        model.Objects.AddCurve(to_rhino(c))
    model.Write(str(path), 7)
    return path


def test_read_curves_reads_every_curve_once(tmp_path, monkeypatch):
    pytest.importorskip("OCP")
    from fairspline.errors import FormatError
    from fairspline.io import read_curve, read_curves, reader_limits, write_curve, write_curves

    curves = [fs.interpolate(arc(7, r)).curve for r in (1.0, 2.0, 3.0)]
    for path in (_three_3dm(tmp_path / "three.3dm", curves), tmp_path / "three.step"):
        if path.suffix == ".step":
            write_curves(curves, path)
        every = read_curves(path)
        assert len(every) == 3
        assert all(a.allclose(read_curve(path, index=i)) for i, a in enumerate(every))
        assert all(a.allclose(c.clamped(), 1e-12) for a, c in zip(every, curves))
        assert all(a.allclose(b) for a, b in zip(every, read_curves(path, isolated=False)))
    write_curve(curves[0], tmp_path / "one.igs")
    write_curve(curves[0], tmp_path / "one.json")
    write_curve(curves[0], tmp_path / "one.dxf")
    assert read_curves(tmp_path / "one.igs")[0].allclose(curves[0].clamped(), 1e-12)
    assert read_curves(tmp_path / "one.json")[0].allclose(curves[0])
    assert read_curves(tmp_path / "one.dxf")[0].allclose(curves[0].clamped(), 1e-12)
    # the isolation limits apply to the one read
    monkeypatch.setattr(reader_limits, "time", 0.05)
    with pytest.raises(FormatError, match="three.step: could not be read: the reader ran out of time"):
        read_curves(tmp_path / "three.step")
    monkeypatch.undo()
    rhino3dm = pytest.importorskip("rhino3dm")
    rhino3dm.File3dm().Write(str(tmp_path / "empty.3dm"), 7)
    with pytest.raises(FormatError, match="empty.3dm: file contains no curve"):
        read_curves(tmp_path / "empty.3dm")


def test_cad_curves_are_split_at_their_breaks_and_reassembled(tmp_path):
    """A STEP file of a curve with G1, G2 and corner joins at C0 knots and a plain curve: the first
    becomes 4 runs faired with the ends that keep its joins, reassembled into outlines/NAME.step."""
    pytest.importorskip("OCP")
    from fairspline.io import read_curves, write_curves
    from fairspline.runs import join_runs

    from .batch_helpers import joined_curve, one_sided

    src = tmp_path / "parts.step"
    joined, plain = joined_curve(), fs.interpolate(arc(9, 5.0)).curve
    write_curves([joined, plain], src)
    res = fb.run([str(src)], tmp_path / "out", options=cheap_options(formats=("step",), tolerance=0.05), workers=0)
    rows = {r["key"]: r for r in res.rows}
    assert sorted(rows) == ["parts/curve0/r0", "parts/curve0/r1", "parts/curve0/r2", "parts/curve0/r3", "parts/curve1/r0"]
    assert [rows[f"parts/curve0/r{i}"]["ends"] for i in range(4)] == ["G1", "G2", "G2", "G1"]
    assert rows["parts/curve1/r0"]["ends"] == "G0" and not res.failed
    runs = read_curves(tmp_path / "out" / "outlines" / "parts" / "curve0.step")
    assert len(runs) == 4 and [r.domain for r in runs] == [(0.0, 2.0), (2.0, 4.0), (4.0, 6.0), (6.0, 8.0)]
    result = join_runs(runs)
    assert not result.allclose(joined.clamped(), 1e-6)  # the runs were faired
    angle, kappa = one_sided(result, 2.0)
    assert angle < 1e-5 and abs(kappa[0] - kappa[1]) > 0.01  # G1 kept, curvature still jumps
    angle, kappa = one_sided(result, 4.0)
    assert angle < 1e-5 and kappa[0] == pytest.approx(kappa[1], rel=1e-5)  # G2 kept
    angle, _ = one_sided(result, 6.0)
    assert angle == pytest.approx(35.0, abs=1e-5)  # the corner kept, with its angle
    assert (tmp_path / "out" / "outlines" / "parts" / "curve1.step").is_file()
    # the split curve is reassembled into one curve too (a curve without breaks is its own outline)
    whole = fs.io.read_curve(tmp_path / "out" / "outlines" / "parts" / "curve0.json")
    assert whole.domain == joined.domain and whole.allclose(result, 1e-9)
    assert not (tmp_path / "out" / "outlines" / "parts" / "curve1.json").exists()
