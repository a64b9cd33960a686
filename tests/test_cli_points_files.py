"""Ordinary CSV point files on the command line and in fairspline.io, and the messages about
them: quoted headers with units and extra columns, quoted values, semicolons, no header,
repeated points (--dedupe), binary files, output suffixes, the summary's exactness and the
overwrite refusal's wording."""

import dataclasses
import json
import re

import numpy as np
import pytest
from cli_helpers import one_line_error, run

from fairspline import BSpline, generation
from fairspline.cli._shared import fit_summary
from fairspline.errors import FormatError, InvalidInputError
from fairspline.io import PointSet, atomic_write, drop_consecutive_duplicates, read_points
from fairspline.io.csv_ import parse_points_csv

POINTS = np.array([[0.0, 0.0], [3, 2], [7, 3.25], [12, 3.5], [16, 2], [19, -1], [21, -5]])


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


def _through(curve_file, points):
    """The written curve passes through ``points`` at their chord-length parameters (the
    command line's default knots: t_i = the cumulative chord length)."""
    doc = json.loads(curve_file.read_text())
    curve = BSpline(np.array(doc["knots"]), np.array(doc["control_points"]), doc["degree"])
    chords = np.linalg.norm(np.diff(np.asarray(points, dtype=float), axis=0), axis=1)
    got = curve.evaluate(np.r_[0.0, np.cumsum(chords)])
    np.testing.assert_allclose(got, points, atol=1e-9)


def _rows(sep, quote=""):
    return "".join(f"{quote}{x:g}{quote}{sep}{quote}{y:g}{quote}\n" for x, y in POINTS)


# ------------------------------------------------------------------ the four CSV variants
def test_quoted_header_with_units_and_a_label_column(tmp_path, capsys):
    text = '"X (mm)","Y (mm)","label"\n' + "".join(f'{x:g},{y:g},"p{i}"\n' for i, (x, y) in enumerate(POINTS))
    p = _write(tmp_path, "labelled.csv", text)
    np.testing.assert_array_equal(read_points(p).points, POINTS)
    out = tmp_path / "c.json"
    code, _, err = run(capsys, "interpolate", p, "-o", out)
    assert code == 0, err
    _through(out, POINTS)


def test_quoted_values(tmp_path, capsys):
    p = _write(tmp_path, "quoted.csv", '"x","y"\n' + _rows(",", '"'))
    np.testing.assert_array_equal(read_points(p).points, POINTS)
    out = tmp_path / "c.json"
    assert run(capsys, "interpolate", p, "-o", out)[0] == 0
    _through(out, POINTS)


@pytest.mark.parametrize("sep", [";", "\t"], ids=["semicolon", "tab"])
def test_semicolon_and_tab_delimiters(tmp_path, capsys, sep):
    p = _write(tmp_path, "semi.csv", f"x{sep}y\n" + _rows(sep))
    np.testing.assert_array_equal(read_points(p).points, POINTS)
    out = tmp_path / "c.json"
    assert run(capsys, "interpolate", p, "-o", out)[0] == 0
    _through(out, POINTS)


def test_headerless_csv(tmp_path, capsys):
    p = _write(tmp_path, "bare.csv", _rows(","))
    ps = read_points(p)
    np.testing.assert_array_equal(ps.points, POINTS)
    assert ps.lines.tolist() == list(range(1, len(POINTS) + 1))
    # three numbers a line: a space curve; numbers then a label: the label is ignored
    space = parse_points_csv("0,0,0\n1,2,3\n")
    assert space.points.tolist() == [[0, 0, 0], [1, 2, 3]]
    assert parse_points_csv("0;1;a\n2;3;b\n").points.tolist() == [[0, 1], [2, 3]]
    out = tmp_path / "c.json"
    assert run(capsys, "interpolate", p, "-o", out)[0] == 0
    _through(out, POINTS)


def test_column_names_in_any_case_and_order():
    ps = parse_points_csv("Dy,Y,id,X,DX\n1,2,a,3,4\n5,6,b,7,8\n")
    assert ps.points.tolist() == [[3, 2], [7, 6]]
    assert [g.tolist() for g in ps.gradients] == [[4, 1], [8, 5]]
    ps = parse_points_csv("X [m],Y [m],Z [m]\n0,1,2\n3,4,5\n")
    assert ps.points.tolist() == [[0, 1, 2], [3, 4, 5]]


def test_line_numbers_skip_comments_and_blank_lines():
    ps = parse_points_csv("# closed=true\nx;y\n\n0;0\n# note\n1;1\n2;0\n")
    assert ps.closed and ps.lines.tolist() == [4, 6, 7]
    with pytest.raises(FormatError, match=r"^pts\.csv:6: y must be a number; got 'a'$"):
        parse_points_csv("# c\nx;y\n\n0;0\n# note\n1;a\n", path="pts.csv")


# ------------------------------------------------------------------ repeated points
def test_repeated_point_names_file_and_line_and_dedupe_counts(tmp_path, capsys):
    rows = [POINTS[0], POINTS[1], POINTS[1], POINTS[2], POINTS[3], POINTS[3], POINTS[3], *POINTS[4:]]
    p = _write(tmp_path, "dup.csv", "x,y\n" + "".join(f"{x:g},{y:g}\n" for x, y in rows))
    out = tmp_path / "c.json"
    line = one_line_error(*run(capsys, "interpolate", p, "-o", out)[::2], f"{p}:4:", "line 3 == line 4", "--dedupe")
    assert "must not repeat consecutively" in line
    assert not out.exists()
    code, _, err = run(capsys, "interpolate", p, "--dedupe", "-o", out)
    assert code == 0, err
    assert "dropped 3 duplicate consecutive points" in err
    _through(out, POINTS)


def test_gradient_indices_follow_the_dedupe(tmp_path, capsys):
    """--gradient I names point I of the file: after --dedupe dropped a repeat before it, the
    curve is the one of the clean file with the gradient at the same point."""
    rows = [POINTS[0], POINTS[1], POINTS[1], *POINTS[2:]]
    dup = _write(tmp_path, "dup.csv", "x,y\n" + "".join(f"{x:g},{y:g}\n" for x, y in rows))
    clean = _write(tmp_path, "clean.csv", "x,y\n" + _rows(","))
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert run(capsys, "interpolate", dup, "--dedupe", "--gradient", "4:1,0", "--gradient=-1:1,-1", "-o", a)[0] == 0
    assert run(capsys, "interpolate", clean, "--gradient", "3:1,0", "--gradient=-1:1,-1", "-o", b)[0] == 0
    ca, cb = (np.array(json.loads(f.read_text())["control_points"]) for f in (a, b))
    np.testing.assert_allclose(ca, cb, atol=1e-9)


def test_dedupe_keeps_the_gradient_of_a_run():
    ps = PointSet(np.array([[0.0, 0], [1, 1], [1, 1], [2, 0]]), gradients=[None, None, np.array([1.0, 0]), None],
                  lines=np.array([2, 3, 5, 6]))
    out, n = drop_consecutive_duplicates(ps)
    assert n == 1 and out.points.tolist() == [[0, 0], [1, 1], [2, 0]] and out.lines.tolist() == [2, 3, 6]
    assert out.gradients[1].tolist() == [1, 0]
    closed, n = drop_consecutive_duplicates(PointSet(np.array([[0.0, 0], [1, 0], [1, 1], [0, 0]]), closed=True))
    assert n == 1 and closed.points.tolist() == [[0, 0], [1, 0], [1, 1]]


def test_too_few_points_names_the_file(tmp_path, capsys):
    p = _write(tmp_path, "one.csv", "x,y\n0,0\n")
    one_line_error(*run(capsys, "interpolate", p, "-o", tmp_path / "c.json")[::2], f"{p}: points must number at least 2", "got 1")


# ------------------------------------------------------------------ other messages
def test_binary_file_is_reported_as_binary(tmp_path, capsys):
    p = tmp_path / "binary.csv"
    p.write_bytes(b"PK\x03\x04\x14\x00\x00\x00\x08\x00\xa1\xb2")  # a zip archive's head
    line = one_line_error(*run(capsys, "analyze", p)[::2], str(p), "binary data (a NUL byte at offset 5)")
    assert "got a CSV of points" not in line
    one_line_error(*run(capsys, "interpolate", p, "-o", tmp_path / "c.json")[::2],
                   f"{p}: file must be UTF-8 text (a CSV of points); got binary data")
    p.write_bytes(b"x,y\n\xff\xfe,1\n")
    one_line_error(*run(capsys, "interpolate", p, "-o", tmp_path / "c.json")[::2], "byte 0xff at offset 4 is not UTF-8")


@pytest.mark.parametrize("command", ["interpolate", "target"])
def test_output_suffix_must_match_what_is_written(tmp_path, capsys, command):
    points = _write(tmp_path, "p.csv", "x,y\n" + _rows(","))
    curve = tmp_path / "c.json"
    assert run(capsys, "interpolate", points, "-o", curve)[0] == 0
    out = tmp_path / "x.jpg"
    argv = [points] if command == "interpolate" else [curve, "--polynomial", "1"]
    one_line_error(*run(capsys, command, *argv, "-o", out)[::2], "-o must end in .json", "'" + str(out) + "'")
    assert not out.exists()
    assert run(capsys, command, *argv, "-o", tmp_path / "no_suffix")[0] == 0


def test_summary_exactness_is_relative_to_the_size():
    pts = POINTS * 1e30
    res = generation.interpolate(pts, parametrization="uniform")
    line = fit_summary(res, "interpolate")
    # oracle: the curve evaluated by de Boor's algorithm at t = 0..m-1, over the box diagonal
    err = np.linalg.norm(res.curve.evaluate(np.arange(len(pts), dtype=float)) - pts, axis=1).max()
    diagonal = np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))
    assert err / diagonal < 1e-12  # exact to rounding: the status may say so
    match = re.search(r"max position error (\S+) \((\S+) of the point extent\)", line)
    shown, relative = float(match[1]), float(match[2])
    assert ", exact," in line and relative < 1e-12
    assert relative == pytest.approx(shown / diagonal, rel=0.05)  # the error over the box diagonal
    # an exact system whose curve misses the points by 1% of their size is not called exact
    off = dataclasses.replace(res, points=pts + [0.01 * diagonal, 0], _cache={})
    assert off.exact and not off.passes_through
    line = fit_summary(off, "interpolate")
    assert ", exact," not in line and "not exact: the points are missed" in line and "(0.01 of the point extent)" in line


def test_overwrite_refusal_speaks_the_callers_language(tmp_path, capsys):
    points = _write(tmp_path, "p.csv", "x,y\n" + _rows(","))
    existing = _write(tmp_path, "c.json", "{}")
    line = one_line_error(*run(capsys, "interpolate", points, "-o", existing)[::2], "pass --force to overwrite")
    assert "force=True" not in line
    with pytest.raises(InvalidInputError) as info:
        atomic_write(existing, "x")
    assert "pass force=True to overwrite" in str(info.value) and "--force" not in str(info.value)
