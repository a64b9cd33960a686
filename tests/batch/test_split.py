"""How batch splits point files into runs, and where it writes them.

The corners of a point file are decided from the data (a turn standing out of its neighbours',
or a repeated point), not from a fixed chord angle: sparse and noisy samples of smooth curves
stay one run, a polygon sampled along its sides still splits at its corners.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fairspline as fs
from fairspline.batch.report import _gallery
from fairspline.batch.runs import items_from_entities
from fairspline.batch.sources import expand
from fairspline.cli import main


def _csv(path, pts, closed=False):
    path.parent.mkdir(parents=True, exist_ok=True)
    head = "# closed=true\nx,y\n" if closed else "x,y\n"
    path.write_text(head + "".join(f"{float(x)!r},{float(y)!r}\n" for x, y in pts))
    return path


def _runs(path, **kw):
    ents, errs = expand([str(path)])
    assert not errs
    return items_from_entities(ents, **kw)


def log_spiral(m=12):
    t = np.linspace(0, 1.6 * np.pi, m)
    r = 10 * np.exp(0.18 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def noisy_ellipse(m=200, sigma=0.22, seed=1):
    t = np.linspace(0, 2 * np.pi, m, endpoint=False)
    return np.c_[50 * np.cos(t), 25 * np.sin(t)] + np.random.default_rng(seed).normal(0, sigma, (m, 2))


def square(per_side=5, side=10.0):
    s = np.linspace(0, side, per_side)[:-1]
    z, o = 0 * s, side + 0 * s
    return np.r_[np.c_[s, z], np.c_[o, s], np.c_[side - s, o], np.c_[z, side - s]]


def test_a_sparse_log_spiral_is_one_run(tmp_path):
    # every vertex turns by 26 degrees: far above the old fixed 10, and none stands out
    items = _runs(_csv(tmp_path / "spiral.csv", log_spiral()))
    assert [(it.key, len(it.points), it.closed) for it in items] == [("spiral/r0", 12, False)]
    # the same points with an explicit --angle: split between every two chords, as asked
    assert len(_runs(tmp_path / "spiral.csv", angle=10.0)) == 11


def test_the_bundled_closed_profile_is_one_closed_run(tmp_path):
    items = _runs(Path(fs.__file__).parent / "data" / "closed_profile.csv")
    assert len(items) == 1 and items[0].closed and len(items[0].points) == 12


def test_a_noisy_ellipse_is_one_closed_run(tmp_path):
    items = _runs(_csv(tmp_path / "ellipse.csv", noisy_ellipse(), closed=True))
    assert len(items) == 1 and items[0].closed and len(items[0].points) == 200


def test_a_polygon_sampled_along_its_sides_splits_at_its_corners(tmp_path):
    pts = square()
    rng = np.random.default_rng(0)
    for noise in (0.0, 0.02):
        p = pts + rng.normal(0, noise, pts.shape)
        items = _runs(_csv(tmp_path / f"sq{noise}.csv", p, closed=True))
        assert len(items) == 4 and not any(it.closed for it in items)
        # each run goes from one corner of the square to the next, along a side of 5 points
        ends = sorted(tuple(np.round(it.points[0] / 10).astype(int)) for it in items)
        assert ends == [(0, 0), (0, 1), (1, 0), (1, 1)]
        assert all(len(it.points) == 5 for it in items)


def test_the_data_rule_against_the_geometry():
    from fairspline.runs import data_corner_indices

    # a slot (long sides sampled, short sides by their end points only): two corners next to each
    # other count for each other
    x = np.linspace(0, 20, 9)
    slot = np.r_[np.c_[x, 0 * x], np.c_[x[::-1], 2 + 0 * x]]
    assert data_corner_indices(slot, closed=True).tolist() == [0, 8, 9, 17]
    # a line-arc-line fillet through one arc sample (the bundled fillet7.csv's geometry): smooth
    r = 12.0
    a = np.radians([0, 45, 90])
    arc = np.c_[r * np.sin(a), r - r * np.cos(a)]
    fillet = np.r_[[[-2 * r, 0], [-r, 0]], arc, [[r, r + r], [r, 3 * r]]]
    assert data_corner_indices(fillet).tolist() == []
    # a point given twice is an explicit corner mark, even on a smooth arc
    t = np.linspace(0, 1.5, 15)
    arc2 = np.c_[np.cos(t), np.sin(t)]
    marked = np.insert(arc2, 7, arc2[7], axis=0)
    assert data_corner_indices(arc2).tolist() == [] and data_corner_indices(marked).tolist() == [7]


def test_a_point_given_twice_splits_a_point_file_there(tmp_path):
    t = np.linspace(0, 1.5, 15)
    arc = np.c_[10 * np.cos(t), 10 * np.sin(t)]
    items = _runs(_csv(tmp_path / "arc.csv", np.insert(arc, 7, arc[7], axis=0)))
    assert [len(it.points) for it in items] == [8, 8] and np.array_equal(items[0].points[-1], arc[7])
    assert len(_runs(_csv(tmp_path / "plain.csv", arc))) == 1


def test_most_runs_straight_is_warned(tmp_path, capsys):
    from fairspline.batch.runs import split_summary

    src = _csv(tmp_path / "spiral.csv", log_spiral())
    items = _runs(src, angle=10.0)
    (summary,) = split_summary(items, 10.0)
    assert summary["runs"] == 11 and summary["segments"] == 11 and "11 of 11 runs are straight" in summary["warning"]
    assert split_summary(_runs(src))[0]["warning"] is None
    code = main(["batch", str(src), "--out", str(tmp_path / "out"), "--workers", "0", "--angle", "10", "--no-thumbnails",
                 "--progress", "never"])  # fmt: skip
    err = capsys.readouterr().err
    assert code == 0
    assert "WARNING: " in err and "11 of 11 runs are straight segments" in err
    assert "spiral.csv: 11 runs, split at 10 turns above 10 degrees (--angle)" in err


def test_output_paths_keep_the_source_folders(tmp_path, capsys):
    d = tmp_path / "in"
    line = [[0.0, 0.0], [1.0, 0.5], [2.0, 1.0]]  # straight: kept as it is, nothing to fair
    _csv(d / "a.csv", line)
    _csv(d / "sub" / "a.csv", line)
    _csv(d / "sub" / "b.csv", line)
    (d / "sub" / "b.txt").write_text("0 0\n1 1\n2 2\n")
    code = main(["batch", str(d), "--out", str(tmp_path / "out"), "--workers", "0", "--to", "svg", "--no-thumbnails",
                 "--progress", "never"])  # fmt: skip
    assert code == 0, capsys.readouterr().err
    out = tmp_path / "out"
    got = sorted(str(p.relative_to(out / "curves")) for p in (out / "curves").rglob("*") if p.is_file())
    assert got == sorted(f"{k}/r0.{x}" for k in ("a", "sub/a", "sub/b.csv", "sub/b.txt") for x in ("json", "svg"))
    assert sorted(str(p.relative_to(out / "outlines")) for p in (out / "outlines").rglob("*.svg")) == [
        "a.svg", "sub/a.svg", "sub/b.csv.svg", "sub/b.txt.svg"]
    # files given one by one are named relative to their common folder
    from fairspline.batch.sources import source_labels

    assert source_labels([d / "a.csv", d / "sub" / "a.csv"], [d, d / "sub"]) == ["a", "sub/a"]


def test_the_gallery_lists_curved_runs_first_and_folds_the_straight_ones():
    def row(key, status):
        return {"key": key, "source": "s", "status": status, "deviation": 0.0, "tolerance": 1.0, "improvement": 0,
                "extrema_before": 1, "extrema_after": 1, "inflections_before": 0, "inflections_after": 0,
                "perimeter_before": 1.0, "perimeter_after": 1.0, "iterations": 0, "time": 0.0}  # fmt: skip

    rows = [row(f"s/r{i}", "straight") for i in range(150)] + [row("s/r150", "converged"), row("s/r151", "failed")]
    page = _gallery(rows, [])
    assert page.index(">s/r151<") < page.index(">s/r150<") < page.index(">s/r0<")
    main_table = page.split('<table id="report">', 1)[1].split("</table>", 1)[0]
    assert main_table.count("<img") == 1  # the converged run's thumbnail; the failed one has none
    assert '<details id="straight"><summary>150 straight runs' in page and page.count("<img") == 1


def test_dxf_writes_a_closed_curve_with_the_closed_flag(tmp_path):
    ezdxf = pytest.importorskip("ezdxf")
    from fairspline.batch.sources import read_source
    from fairspline.io import dxf, read_curve, write_curve

    t = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    closed = fs.interpolate(np.c_[40 * np.cos(t), 25 * np.sin(t)], closed=True).curve
    opened = fs.interpolate(log_spiral()).curve
    write_curve(closed, tmp_path / "c.dxf")
    write_curve(opened, tmp_path / "o.dxf")
    (c,) = ezdxf.readfile(tmp_path / "c.dxf").modelspace()
    (o,) = ezdxf.readfile(tmp_path / "o.dxf").modelspace()
    assert c.closed and not c.get_flag_state(c.PERIODIC) and c.get_flag_state(c.PLANAR)
    assert not o.closed
    assert dxf.read_closed(tmp_path / "c.dxf") == [True] and dxf.read_closed(tmp_path / "o.dxf") == [False]
    back = read_curve(tmp_path / "c.dxf")
    s = np.linspace(*closed.domain, 101)
    assert np.allclose(back.evaluate(s), closed.evaluate(s), rtol=0, atol=1e-12 * closed.size())
    assert [e.closed for e in read_source(tmp_path / "c.dxf")] == [True]
