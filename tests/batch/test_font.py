"""A real font in full: cmr10.ttf (Computer Modern Roman, shipped by matplotlib), every glyph.

Every contour is split at its corners; each run is faired with G1 ends.  The reassembled
outlines must keep their corners (the turning angle between two runs at a corner, measured on
the curves before and after fairing, kept to 0.1 degree), and the runs must join with G1 (the
same end point, and each run's end tangent kept to 0.1 degree).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fairspline.batch as fb
from fairspline.batch.pipeline import run_parametrization
from fairspline.batch.runs import items_from_entities
from fairspline.batch.sources import expand
from fairspline.generation import interpolate
from fairspline.io import read_curve

matplotlib = pytest.importorskip("matplotlib")
pytest.importorskip("fontTools")
FONT = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "cmr10.ttf"


def _tangent(curve, end: bool) -> np.ndarray:
    a, b = curve.domain
    d = np.asarray(curve.evaluate(b if end else a, 1), dtype=float)
    return d / np.linalg.norm(d)


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.degrees(np.arctan2(abs(u[0] * v[1] - u[1] * v[0]), float(u @ v))))


@pytest.fixture(scope="module")
def font_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmr10")
    opts = fb.Options(target={"kind": "smoothed", "window": 3, "samples": 21}, samples=21, max_iterations=1)
    res = fb.run([str(FONT)], out, options=opts, workers=2, progress="never")
    return res, out, opts


def test_the_whole_font_keeps_its_corners_and_joins_with_g1(font_run):
    res, out, opts = font_run
    entities, errors = expand([str(FONT)])
    assert not errors and not res.source_errors
    glyphs = {e.outline for e in entities}
    assert len(glyphs) >= 120  # every glyph with an outline (cmr10 has 129)
    assert not res.failed, [(r["key"], r["error"]) for r in res.failed][:5]
    items = items_from_entities(entities, angle=opts.angle)
    assert len(res.rows) == len(items) > 1000
    by_contour: dict[str, list] = {}
    for it in items:
        by_contour.setdefault(it.key.rsplit("/r", 1)[0] if it.runs > 1 else it.key, []).append(it)
    corners = worst_corner = worst_tangent = worst_gap = 0.0
    n_corners = 0
    for its in by_contour.values():
        if len(its) < 2:
            continue
        before = [interpolate(it.points, parametrization=run_parametrization(opts, it.to_task())).curve for it in its]
        after = [read_curve(out / "curves" / f"{it.key}.json") for it in its]
        size = float(np.linalg.norm(np.ptp(np.concatenate([it.points for it in its]), axis=0)))
        for k in range(len(its)):  # the join of run k with run k + 1 (a contour is closed)
            j = (k + 1) % len(its)
            gap = np.linalg.norm(after[k].evaluate(after[k].domain[1]) - after[j].evaluate(after[j].domain[0]))
            worst_gap = max(worst_gap, gap / size)
            turn_before = _angle(_tangent(before[k], True), _tangent(before[j], False))
            turn_after = _angle(_tangent(after[k], True), _tangent(after[j], False))
            worst_corner = max(worst_corner, abs(turn_after - turn_before))
            corners += turn_before
            n_corners += 1
            for c0, c1 in ((before[k], after[k]), (before[j], after[j])):
                worst_tangent = max(worst_tangent, _angle(_tangent(c0, True), _tangent(c1, True)),
                                    _angle(_tangent(c0, False), _tangent(c1, False)))  # fmt: skip
    assert n_corners > 1000
    assert worst_gap < 1e-9  # G0 at every join
    assert worst_tangent < 0.1  # G1: each run's end tangents are kept
    assert worst_corner < 0.1  # so every corner keeps its turning angle
    print(f"{n_corners} corners, mean turn {corners / n_corners:.1f} deg; worst corner change {worst_corner:.2e} deg, "
          f"worst tangent change {worst_tangent:.2e} deg, worst gap {worst_gap:.1e} of the outline")  # fmt: skip


def test_the_font_gallery_and_outlines(font_run):
    res, out, _ = font_run
    outlines = list((out / "outlines").rglob("*.svg"))
    assert len(outlines) == len({r["outline"] for r in res.rows})
    html = (out / "index.html").read_text()
    assert html.count("<tr>") == len(res.rows) + 1 and "thumbs/cmr10/A/c0/r1.svg" in html
    thumb = (out / "thumbs" / "cmr10" / "O" / "c0" / "r0.svg").read_text()
    assert thumb.count("<polyline") == 4  # two curves and two comb outlines
    rows = fb.read_report(out)
    assert [r["key"] for r in rows] == [r["key"] for r in res.rows]
    assert {r["status"] for r in rows} <= {"straight", "max_iterations", "converged", "constrained"}
