"""Resume: a second run does no work; deleting 10 outputs redoes exactly those 10."""

from __future__ import annotations

import json

import fairspline.batch as fb

from .batch_helpers import cheap_options, write_houses


def test_second_run_does_no_work_and_deleted_outputs_are_redone(tmp_path):
    src = write_houses(tmp_path / "h.geojson", 12, seed=3)  # 48 curves
    out = tmp_path / "out"
    first = fb.run([str(src)], out, options=cheap_options(), workers=0, progress="never")
    assert first.done == len(first.rows) == 48 and first.resumed == 0
    assert all(r["time"] > 0 and not r["resumed"] for r in first.rows)

    second = fb.run([str(src)], out, options=cheap_options(), workers=0, progress="never")
    assert second.done == 0 and second.resumed == 48 and second.tasks == 0
    assert all(r["time"] == 0.0 and r["resumed"] for r in fb.read_report(out))  # the report's timings show it
    same = lambda rows: [{k: v for k, v in r.items() if k not in ("time", "resumed")} for r in rows]
    assert same(second.rows) == same(first.rows)

    gone = sorted(r["key"] for r in first.rows)[5:15]
    for key in gone:
        (out / "curves" / f"{key}.json").unlink()
    third = fb.run([str(src)], out, options=cheap_options(), workers=0, progress="never")
    redone = sorted(r["key"] for r in third.rows if not r["resumed"])
    assert third.done == 10 and redone == gone
    assert all(r["time"] > 0 for r in third.rows if not r["resumed"])
    assert same(third.rows) == same(first.rows)


def test_changed_options_or_input_redo_the_curve(tmp_path):
    src = write_houses(tmp_path / "h.geojson", 3, seed=4)
    out = tmp_path / "out"
    fb.run([str(src)], out, options=cheap_options(), workers=0, progress="never")
    again = fb.run([str(src)], out, options=cheap_options(tolerance=0.03), workers=0, progress="never")
    assert again.done == 12  # another tolerance: every curve again
    doc = json.loads(src.read_text())
    doc["features"][0]["geometry"]["coordinates"][0][3][0] += 0.01  # move a corner (w, 0) of the first outline
    src.write_text(json.dumps(doc))
    moved = fb.run([str(src)], out, options=cheap_options(tolerance=0.03), workers=0, progress="never")
    assert sorted({r["outline"] for r in moved.rows if not r["resumed"]}) == ["h/house0000/l0"]
    assert moved.done == 2  # the two runs that meet at the moved corner
