"""Batch's font mode on a real Dask cluster (a scheduler and two worker processes on loopback).

A family of two sources of the same design -- the DejaVu Sans subset as TTF and as UFO (same
stem) -- is faired glyph by glyph on the cluster and written back as UFO and TTF.  Oracles:
the files open in fontTools and ufoLib2, the outlines are measured with fontTools' own pens
and scipy (tests/fontkit.py), the glyphs not faired are byte-identical, and the scheduler's
task stream shows one task per glyph.
"""

from __future__ import annotations

import csv

import fontkit
import pytest

import fairspline.batch as fb
from fairspline.cli import main

TOL = 2.0


@pytest.fixture(scope="module")
def family(tmp_path_factory):
    return fontkit.make_pair(tmp_path_factory.mktemp("family"))


def test_batch_fairs_a_family_on_dask_one_task_per_glyph(dask_cluster, family, tmp_path, capsys):
    import ufoLib2
    from dask.distributed import Client, get_task_stream
    from fontTools.ttLib import TTFont

    ttf, ufo = family
    out = tmp_path / "out"
    with Client(dask_cluster.address) as client, get_task_stream(client) as stream:
        res = fb.run([str(ttf), str(ufo)], out, options=fb.Options(tolerance=TOL, formats=("ufo", "ttf")), client=client,
                     chars="O", progress="never")
    tasks = [t for t in stream.data if "fair_glyph_row" in str(t.get("key"))]
    assert len(tasks) == 2  # one per glyph (O in each source)
    assert {t["worker"] for t in tasks} <= set(client_workers(dask_cluster)) and tasks
    assert not res.source_errors and not res.failed
    assert [r["key"] for r in res.rows] == ["DejaVuSans-subset/O", "DejaVuSans-subset_2/O"]
    fonts = out / "fonts"
    assert sorted(p.name for p in fonts.iterdir()) == sorted(
        ["DejaVuSans-subset.ttf", "DejaVuSans-subset.ufo", "DejaVuSans-subset_2.ttf", "DejaVuSans-subset_2.ufo", "report.csv"])
    src_tt = TTFont(ttf)
    for name in ("DejaVuSans-subset.ttf", "DejaVuSans-subset_2.ttf"):
        tt = TTFont(fonts / name)
        assert set(src_tt.getGlyphOrder()) <= set(tt.getGlyphOrder())
        dev = fontkit.distance(fontkit.ttf_samples(ttf, "O"), fontkit.ttf_samples(fonts / name, "O"))
        assert 0 < dev <= TOL + fontkit.SPACING / 2, (name, dev)
    same = TTFont(fonts / "DejaVuSans-subset.ttf")
    for g in ("S", "a", "six"):  # the TTF written from the TTF: other glyphs untouched
        assert same["glyf"][g].compile(same["glyf"]) == src_tt["glyf"][g].compile(src_tt["glyf"])
    for name in ("DejaVuSans-subset.ufo", "DejaVuSans-subset_2.ufo"):
        u = ufoLib2.Font.open(fonts / name)
        assert "O" in u and u["O"].width == src_tt["hmtx"]["O"][0]
        dev = fontkit.distance(fontkit.ttf_samples(ttf, "O"), fontkit.ufo_samples(fonts / name, "O"))
        assert 0 < dev <= TOL + fontkit.SPACING / 2, (name, dev)
    rows = list(csv.DictReader((out / "report.csv").open()))
    assert [r["key"] for r in rows] == [r["key"] for r in res.rows]
    for r in rows:
        assert r["status"] == "faired" and 0 < float(r["deviation"]) <= TOL and r["reason"].startswith("nodes 8 -> ")
    glyph_rows = list(csv.DictReader((fonts / "report.csv").open()))
    assert [(r["font"], r["glyph"]) for r in glyph_rows] == [("DejaVuSans-subset.ttf", "O"), ("DejaVuSans-subset.ufo", "O")]
    assert (out / "thumbs" / "DejaVuSans-subset" / "O.svg").read_text().startswith("<svg")
    assert "DejaVuSans-subset/O" in (out / "index.html").read_text()


    # the command line, on the same cluster (one cluster per file keeps it well under a minute)
    cli_font_mode(dask_cluster, family, tmp_path, capsys)


def client_workers(cluster):
    from dask.distributed import Client

    with Client(cluster.address) as c:
        return list(c.scheduler_info()["workers"])


def cli_font_mode(dask_cluster, family, tmp_path, capsys):
    ttf, ufo = family
    out = tmp_path / "cli"
    code = main(["batch", str(ufo), "--out", str(out), "--to", "ttf,otf", "--tolerance", str(TOL), "--chars", "Se",
                 "--harmonize-only", "--scheduler", dask_cluster.address, "--progress", "never"])
    _, err = capsys.readouterr()
    assert code == 0, err
    assert err.startswith("batch: 2 curves") and "failed" not in err, err
    from fontTools.ttLib import TTFont

    assert "glyf" in TTFont(out / "fonts" / "DejaVuSans-subset.ttf")  # compiled from the UFO
    assert "CFF " in TTFont(out / "fonts" / "DejaVuSans-subset.otf")
    # a TTF cannot become an OTF: the source is reported, the batch goes on
    code = main(["batch", str(ttf), "--out", str(tmp_path / "bad"), "--to", "otf", "--tolerance", "1", "--chars", "S",
                 "--workers", "0", "--progress", "never"])
    _, err = capsys.readouterr()
    assert code == 1 and "source not read" in err and "--to must list kinds a .ttf can be written as (ttf, ufo); got otf" in err
