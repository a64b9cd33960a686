"""The progress line (curves per second) and the gallery's outlines and combs."""

from __future__ import annotations

import io

import numpy as np

import fairspline as fs
import fairspline.batch as fb
from fairspline.batch.pipeline import ProgressLine
from fairspline.batch.report import thumbnail_svg

from .batch_helpers import cheap_options, write_houses


class _Clock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def test_progress_line_shows_curves_per_second_and_time_left():
    clock, out = _Clock(), io.StringIO()
    bar = ProgressLine(50, "always", out, clock=clock)
    clock.now += 8.0
    bar(10)
    clock.now += 1.0
    bar(12)  # within 2 s of the last line (not a terminal): not printed
    clock.now += 40.0
    bar(50)
    bar(50, final=True)  # that exact line was just printed: not again
    assert out.getvalue().splitlines() == ["batch: 10/50 curves, 1.25 curves/s, 32 s left", "batch: 50/50 curves, 1.02 curves/s"]
    slow = io.StringIO()
    bar = ProgressLine(3, "always", slow, clock=clock)
    clock.now += 9.6
    bar(1, final=True)
    assert slow.getvalue() == "batch: 1/3 curves, 0.104 curves/s, 19 s left\n"  # three digits, not 0.1
    quiet = io.StringIO()
    ProgressLine(0, "always", quiet)(0, final=True)  # everything resumed
    ProgressLine(5, "never", quiet)(5, final=True)
    assert quiet.getvalue() == ""


def test_progress_line_of_a_batch_on_stderr(tmp_path, capsys):
    src = write_houses(tmp_path / "h.geojson", 2)
    fb.run([str(src)], tmp_path / "out", options=cheap_options(), workers=0, progress="always")
    lines = capsys.readouterr().err.splitlines()
    assert lines[-1].startswith("batch: 8/8 curves, ") and lines[-1].endswith(" curves/s")


def test_gallery_shows_the_reassembled_outlines(tmp_path):
    src = write_houses(tmp_path / "h.geojson", 3)
    fb.run([str(src)], tmp_path / "out", options=cheap_options(), workers=0, progress="never")
    page = (tmp_path / "out" / "index.html").read_text()
    assert page.count('<a href="outlines/h/house') == 3 and "Reassembled outlines (3)" in page
    assert '<details id="outlines" open>' in page
    # one scale for the outlines of a source: the tallest 64 px, the others by their height
    from fairspline.batch.report import outline_heights, read_report

    heights = dict(outline_heights(tmp_path / "out", read_report(tmp_path / "out")))
    boxes = {}
    for name in heights:
        svg = (tmp_path / "out" / "outlines" / f"{name}.svg").read_text()
        boxes[name] = float(svg.split('viewBox="')[1].split('"')[0].split()[3])
    tallest = max(boxes.values())
    assert heights == {n: round(64 * h / tallest) for n, h in boxes.items()} and max(heights.values()) == 64
    assert len(set(heights.values())) > 1 and all(f'height="{h}"' in page for h in heights.values())


def _tip_lengths(svg: str) -> list[float]:
    """Length of every comb tooth of a thumbnail (the M x y L x y pairs of its comb paths)."""
    out = []
    for d in svg.split('<path d="')[1:]:
        for seg in d.split('"')[0].split("M")[1:]:
            a, b = seg.split("L")
            out.append(float(np.hypot(*(np.array(b.split(), float) - np.array(a.split(), float)))))
    return out


def test_a_spike_does_not_flatten_the_comb():
    """An arc ending in a tight hook (a serif's end): the comb is scaled by the 90th percentile of
    its teeth, so the arc's comb stays visible, and the hook's spike is cut."""
    a = np.linspace(0, 1.0, 40)
    arc = np.c_[10 * np.sin(a), 10 * (1 - np.cos(a))]  # radius 10
    end, tangent = arc[-1], np.array([np.cos(1.0), np.sin(1.0)])
    normal = np.array([-tangent[1], tangent[0]])
    hook = [end + 0.2 * tangent + 0.15 * normal, end + 0.05 * tangent + 0.3 * normal]  # radius about 0.15
    curve = fs.interpolate(np.r_[arc, hook]).curve
    teeth = np.array(_tip_lengths(thumbnail_svg(curve, curve)))
    assert np.median(teeth) > 0.2 * teeth.max()  # the arc's comb is not flattened by the spike
    # the spike is cut at 1.5 times the reference length
    assert teeth.max() < 1.55 * np.percentile(teeth, 90)
