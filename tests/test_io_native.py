"""Native JSON and CSV files (SPEC.md §8): round trips, strictness, atomic writes."""

import json

import numpy as np
import pytest

from fairspline import BSpline
from fairspline.errors import FormatError, InvalidInputError
from fairspline.io import PointSet
from fairspline.io import csv_, json_


@pytest.fixture
def curve():
    rng = np.random.default_rng(3)
    return BSpline.uniform(np.cumsum(rng.normal(size=(9, 2)), axis=0))


def test_curve_round_trip_is_bit_exact(curve, tmp_path):
    p = tmp_path / "c.json"
    json_.write_curve_json(curve, p, meta={"name": "walk"})
    back = json_.read_curve_json(p)
    assert np.array_equal(back.knots, curve.knots)
    assert np.array_equal(back.control_points, curve.control_points)
    d = json.loads(p.read_text())
    assert d["format"] == "fairspline.curve" and d["version"] == 1 and d["degree"] == 5
    assert d["meta"] == {"name": "walk"} and d["closed"] is False
    # knot vector of the paper: -5 ... n + 5 for N = n + 5 control points
    assert d["knots"] == list(range(-5, 9 + 1))


def test_curve_non_uniform_and_3d_round_trip(tmp_path):
    knots = [0, 0, 0, 0.3, 1.2, 2, 2, 2]
    cp = [[0, 0, 0], [1, 2, 0.5], [2, 1, 1], [3, 3, 0], [4, 0, 2]]
    c = BSpline(knots, cp, 2)
    p = tmp_path / "c3.json"
    json_.write_curve_json(c, p)
    back = json_.read_curve_json(p)
    assert back.degree == 2 and back.allclose(c, tol=0)


def test_closed_flag_detects_periodic_curve():
    # a periodic uniform quintic: the last 5 control points repeat the first 5
    ang = np.linspace(0, 2 * np.pi, 8, endpoint=False)
    base = np.c_[np.cos(ang), np.sin(ang)]
    closed = BSpline.uniform(np.vstack([base, base[:5]]))
    assert json_.curve_to_dict(closed)["closed"] is True
    assert json_.curve_to_dict(BSpline.uniform(base))["closed"] is False


def test_no_overwrite_without_force(curve, tmp_path):
    p = tmp_path / "c.json"
    json_.write_curve_json(curve, p)
    before = p.read_text()
    with pytest.raises(InvalidInputError, match="must not exist"):
        json_.write_curve_json(curve.reversed(), p)
    assert p.read_text() == before
    json_.write_curve_json(curve.reversed(), p, force=True)
    assert p.read_text() != before
    assert [q.name for q in tmp_path.iterdir()] == ["c.json"]  # no temporary file left


def _write(tmp_path, doc, name="x.json"):
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else json.dumps(doc))
    return p


GOOD = {"format": "fairspline.curve", "version": 1, "degree": 1, "knots": [0, 0, 1, 1], "control_points": [[0, 0], [1, 1]]}


@pytest.mark.parametrize(
    "change, field, fragment",
    [
        ({"format": "fairspline.points"}, "format", "format must be 'fairspline.curve'"),
        ({"version": 2}, "version", "version must be 1 .this fairspline reads version 1.; got 2"),
        ({"version": "1"}, "version", "version must be an integer"),
        ({"degree": 1.5}, "degree", "degree must be an integer"),
        ({"knots": [0, 0, "a", 1]}, "knots", "knots must contain only numbers"),
        ({"knots": [0, 1, 0.5, 1]}, "knots", "non-decreasing"),
        ({"knots": [0, 0, 1]}, "knots", "knots must have"),
        ({"control_points": [[0, 0], [1]]}, "control_points", "rows of one length"),
        ({"control_points": [[0, 0], [1, True]]}, "control_points", "only numbers"),
        ({"closed": "yes"}, "closed", "closed must be true or false"),
        ({"meta": [1]}, "meta", "meta must be an object"),
    ],
    ids=["format", "future-version", "string-version", "degree", "knot-string", "knot-order", "knot-count",
         "ragged", "bool", "closed", "meta"],
)
def test_curve_reader_names_file_and_field(tmp_path, change, field, fragment):
    p = _write(tmp_path, {**GOOD, **change})
    with pytest.raises(FormatError, match=fragment) as info:
        json_.read_curve_json(p)
    assert info.value.field == field
    assert str(p) in str(info.value)


def test_curve_reader_missing_field_and_not_object(tmp_path):
    doc = dict(GOOD)
    del doc["knots"]
    with pytest.raises(FormatError, match="knots must be present") as info:
        json_.read_curve_json(_write(tmp_path, doc))
    assert info.value.field == "knots"
    with pytest.raises(FormatError, match="must be a JSON object"):
        json_.read_curve_json(_write(tmp_path, "[1, 2]", "y.json"))


def test_reader_refuses_nan_and_bad_json(tmp_path):
    text = json.dumps(GOOD).replace("[1, 1]]", "[NaN, 1]]")
    with pytest.raises(FormatError, match="finite numbers"):
        json_.read_curve_json(_write(tmp_path, text))
    with pytest.raises(FormatError, match="valid JSON.*line 1"):
        json_.read_curve_json(_write(tmp_path, '{"format": ', "z.json"))
    with pytest.raises(FormatError, match="UTF-8"):
        p = tmp_path / "b.json"
        p.write_bytes(b"\xff\xfe\x00")
        json_.read_curve_json(p)


def test_writer_refuses_nonfinite_meta(curve, tmp_path):
    with pytest.raises(InvalidInputError, match="finite"):
        json_.write_curve_json(curve, tmp_path / "c.json", meta={"x": float("nan")})
    assert not (tmp_path / "c.json").exists()


def test_points_round_trip_with_partial_gradients(tmp_path):
    ps = PointSet(np.array([[0, 0], [1, 1], [2, 0.5]]), [np.array([1.0, 0]), None, np.array([0.5, -1])], closed=True, meta={"k": 1})
    for name, write, read in [
        ("p.json", json_.write_points_json, json_.read_points_json),
        ("p.csv", csv_.write_points_csv, csv_.read_points_csv),
    ]:
        write(ps, tmp_path / name)
        back = read(tmp_path / name)
        assert np.array_equal(back.points, ps.points)
        assert back.closed is True
        assert sorted(back.gradient_dict) == [0, 2]
        assert np.array_equal(back.gradient_dict[2], [0.5, -1])
    assert json.loads((tmp_path / "p.json").read_text())["gradients"][1] is None


def test_points_without_gradients(tmp_path):
    ps = PointSet(np.array([[0, 0, 1], [1, 1, 2]]))
    csv_.write_points_csv(ps, tmp_path / "p.csv")
    assert (tmp_path / "p.csv").read_text().splitlines()[0] == "x,y,z"
    back = csv_.read_points_csv(tmp_path / "p.csv")
    assert back.gradients is None and back.points.shape == (2, 3)
    json_.write_points_json(ps, tmp_path / "p.json")
    assert json_.read_points_json(tmp_path / "p.json").gradients is None


@pytest.mark.parametrize(
    "text, line, fragment",
    [
        ("a,b\n1,2\n", 1, "header must name the columns x and y"),
        ("x,y\n1,2,3\n", 2, "line must have 2 cells like the first line; got 3"),
        ("x,y\n1,abc\n", 2, "y must be a number; got 'abc'"),
        ("x,y\n1,nan\n", 2, "y must be finite"),
        ("x,y\n0,0\n1_000,2\n", 3, "x must be a number; got '1_000'"),
        ("x,y\n0,0\n1,-Infinity\n", 3, "y must be finite; got '-Infinity'"),
        ("x,y\n0,0\n\u0661,2\n", 3, "x must be a number; got '\u0661'"),
        ("x,y\n0,0\n0x10,2\n", 3, "x must be a number; got '0x10'"),
        ("x,y,dx,dy\n1,2,3,\n", 2, "all given or all empty"),
        ("x;y\n0;0\n1;2;3\n", 3, "line must have 2 cells like the first line; got 3"),
        ("X (mm),Y (in)\n0,0\n", 1, "coordinate columns must share one unit; got x in mm, y in in"),
        ("x,y,x\n0,0,0\n", 1, "header must name each column once; got 'x' twice"),
        ("x,y,dx\n0,0,0\n", 1, "header must name one gradient column per coordinate (dx, dy) or none; got dx"),
        ("0,0,0,0,0\n", 1, "a file without a header must start each line with 2 numbers"),
    ],
    ids=["header", "cells", "number", "nan", "underscore", "infinity", "unicode-digit", "hex", "half-gradient",
         "semicolon-cells", "mixed-units", "twice", "half-gradient-header", "five-columns"],
)
def test_csv_reader_errors(tmp_path, text, line, fragment):
    """Every refusal names FILE:LINE and the rule."""
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(FormatError) as info:
        csv_.read_points_csv(p)
    assert str(info.value).startswith(f"{p}:{line}: "), str(info.value)
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    "text, fragment",
    [("# only a comment\n", "at least one point; got only comments"), ("x,y\n", "at least one point; got only the header")],
    ids=["empty", "no-rows"],
)
def test_csv_reader_errors_without_a_line(tmp_path, text, fragment):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(FormatError, match=fragment) as info:
        csv_.read_points_csv(p)
    assert str(info.value).startswith(f"{p}: ")


def test_points_reader_errors(tmp_path):
    base = {"format": "fairspline.points", "version": 1, "points": [[0, 0], [1, 1]]}
    with pytest.raises(FormatError, match="one entry per point") as info:
        json_.read_points_json(_write(tmp_path, {**base, "gradients": [None]}))
    assert info.value.field == "gradients"
    with pytest.raises(FormatError, match=r"gradients\[1\] must have 2 components"):
        json_.read_points_json(_write(tmp_path, {**base, "gradients": [None, [1, 2, 3]]}, "g.json"))
    with pytest.raises(FormatError, match="points must have shape"):
        json_.read_points_json(_write(tmp_path, {**base, "points": [[1, 2, 3, 4]]}, "h.json"))
    with pytest.raises(FormatError, match="format must be 'fairspline.points'"):
        json_.read_points_json(_write(tmp_path, GOOD, "i.json"))


def test_target_reader_checks_header_before_kind(tmp_path):
    with pytest.raises(FormatError, match="format must be 'fairspline.target'"):
        json_.read_target_json(_write(tmp_path, {"format": "other", "version": 1, "kind": "arc"}))
    with pytest.raises(FormatError, match="version must be 1 ") as info:
        json_.read_target_json(_write(tmp_path, {"format": "fairspline.target", "version": 9, "kind": "arc"}, "t.json"))
    assert info.value.field == "version"
    with pytest.raises(FormatError, match="kind must be a string") as info:
        json_.read_target_json(_write(tmp_path, {"format": "fairspline.target", "version": 1}, "u.json"))
    assert info.value.field == "kind"


@pytest.mark.parametrize("with_gradients", [False, True], ids=["points", "gradients"])
def test_csv_fast_and_line_by_line_parsers_agree(with_gradients):
    rng = np.random.default_rng(7)
    P = rng.normal(size=(50, 2)) * 10.0 ** rng.integers(-8, 8, size=(50, 1))
    grads = [None if i % 4 else rng.normal(size=2) for i in range(50)] if with_gradients else None
    text = csv_.format_points_csv(PointSet(P, grads))
    fast = csv_.parse_points_csv(text)
    slow = csv_.parse_points_csv("# a comment sends the text down the line-by-line parser\n" + text)
    assert np.array_equal(fast.points, P) and np.array_equal(slow.points, P)
    assert sorted(fast.gradient_dict) == sorted(slow.gradient_dict)
    for i, g in fast.gradient_dict.items():
        assert np.array_equal(g, slow.gradient_dict[i]) and np.array_equal(g, grads[i])


def test_writer_refuses_meta_that_is_not_json(curve, tmp_path):
    with pytest.raises(InvalidInputError, match="only JSON values"):
        json_.write_curve_json(curve, tmp_path / "c.json", meta={"when": object()})
    assert not (tmp_path / "c.json").exists()


def test_an_empty_json_file_says_it_is_empty(tmp_path):
    from fairspline.io import json_

    p = tmp_path / "empty.json"
    p.write_text("   \n")
    with pytest.raises(FormatError, match=r"empty\.json: file must hold a JSON document; got an empty file"):
        json_.read_curve_json(p)


@pytest.mark.parametrize("cell", ["-12", "0.5", ".5", "5.", "+1.5e-3", "1E+05", " 7 "])
def test_csv_numbers_in_decimal_and_exponent_form_are_read(cell):
    ps = csv_.parse_points_csv(f"# comment: the line parser\nx,y\n0,{cell}\n")
    assert ps.points[0, 1] == float(cell)
