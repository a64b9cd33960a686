"""Airfoil .dat (Selig and Lednicer layouts) and whitespace point files."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from fairspline.errors import FormatError
from fairspline.io import POINT_FORMATS, PointSet, read_points
from fairspline.io.dat import MAX_QUOTE, parse_points_dat, parse_points_txt

CORPUS = Path(__file__).parent / "data" / "corpus"
ROOT = Path(__file__).resolve().parent.parent


def _build_script():
    spec = importlib.util.spec_from_file_location("build_corpus", ROOT / "scripts" / "build_corpus.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("build_corpus", mod)  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def test_dat_and_whitespace_formats_are_registered():
    assert {"dat", "txt"} <= set(POINT_FORMATS)


def test_real_selig_file():
    ps = read_points(CORPUS / "airfoils" / "naca0012.dat")
    assert isinstance(ps, PointSet) and ps.meta["layout"] == "selig"
    assert ps.meta["name"].lower().startswith("naca 0012")
    p = ps.points
    lines = [ln for ln in (CORPUS / "airfoils" / "naca0012.dat").read_text().splitlines()[1:] if ln.strip()]
    assert len(p) == len(lines)
    # TE -> upper -> LE -> lower -> TE: starts and ends at x = 1, the leading edge in between
    assert p[0, 0] == pytest.approx(1.0) and p[-1, 0] == pytest.approx(1.0)
    le = int(np.argmin(p[:, 0]))
    assert p[le].tolist() == [0.0, 0.0]
    assert np.all(p[:le, 1] >= 0) and np.all(p[le + 1 :, 1] <= 0)
    # symmetric section: the lower surface mirrors the upper one
    assert np.allclose(p[::-1, 1], -p[:, 1])


def test_real_lednicer_file_reassembled_without_duplicate_leading_edge():
    path = CORPUS / "airfoils" / "naca2412.dat"
    text = path.read_text()
    assert text.splitlines()[1].split() == ["35.", "35."]
    ps = read_points(path)
    assert ps.meta["layout"] == "lednicer"
    p = ps.points
    assert len(p) == 35 + 35 - 1
    le = int(np.argmin(p[:, 0]))
    assert le == 34 and p[le].tolist() == [0.0, 0.0]
    assert np.sum(np.all(p == p[le], axis=1)) == 1
    assert p[0, 1] > p[-1, 1] or p[0, 0] == pytest.approx(1.0)  # TE upper first
    assert np.mean(p[:le, 1]) > 0 > np.mean(p[le + 1 :, 1])  # upper first, then lower


@pytest.mark.parametrize("name", ["naca0012", "s1223", "goe398"])
def test_a_selig_file_and_its_lednicer_twin_give_the_same_points(name):
    text = (CORPUS / "airfoils" / f"{name}.dat").read_text()
    selig = parse_points_dat(text)
    twin = parse_points_dat(_build_script().to_lednicer(text))
    assert twin.meta["layout"] == "lednicer" and selig.meta["layout"] == "selig"
    assert np.array_equal(twin.points, selig.points)


def test_lednicer_without_blank_line_between_surfaces():
    ps = parse_points_dat("x\n2 2\n\n0 0\n1 0.1\n0 0\n1 -0.1\n")
    assert ps.points.tolist() == [[1.0, 0.1], [0.0, 0.0], [1.0, -0.1]]


def test_selig_without_name_line_and_trailing_notes():
    ps = parse_points_dat("1 0\n0 0\n1 0.001\n\nTraced by hand 2003\nhttp://example.org/foil\n")
    assert ps.meta["name"] == "" and len(ps.points) == 3
    assert ps.meta["notes"] == ["Traced by hand 2003", "http://example.org/foil"]


def test_latin1_bytes_are_read(tmp_path):
    f = tmp_path / "accent.dat"
    f.write_bytes("Profil \xe9t\xe9\n1 0\n0 0\n1 0\n".encode("latin-1"))
    assert read_points(f).meta["name"] == "Profil \xe9t\xe9"


@pytest.mark.parametrize(
    "text, match",
    [
        ("name\n1 0\n0.5 abc\n1 0\n", r"line 3 must hold two numbers 'x y'; got '0.5 abc'"),
        ("name\n1 0\n0.5 0.1 7\n1 0\n", r"line 3 must hold two numbers"),
        ("name\n1 0\nthe middle\n1 0\n", r"line 3 must hold two numbers 'x y'; got 'the middle'"),
        ("name\n1 0\nnan 0\n1 0\n", r"line 3 must hold finite numbers"),
        ("name\n1 0\n0.5 1_0\n1 0\n", r"line 3 must hold two numbers 'x y'; got '0.5 1_0'"),
        ("name\n", r"must contain coordinates after the name line"),
        ("\n\n  \n", r"must contain airfoil coordinates; got only blank lines"),
        ("name\n1 0\n", r"at least 2 points; got 1$"),
        ("name\n1 0\nbad line\n", r"at least 2 points; got 1 \(the text after them was taken as notes: 'bad line'\)"),
        ("name\nno numbers here\n", r"must contain coordinates after the name line; got only text: 'no numbers here'"),
        ("n\n3. 2.\n\n0 0\n1 0.1\n\n0 0\n1 -0.1\n", r"upper surface must have 3 points as line 2 says; got 2 \(lines 4-5\)"),
        ("n\n2. 2.\n\n0 0\n1 0.1\n\n1 -0.1\n0 0\n", r"lower surface must start at the leading edge \[0.0, 0.0\] like the upper one"),
        ("n\n2. 2.\n\n0 0\n1 0.1\n\n0 0\n\n1 -0.1\n", r"must hold two blocks of coordinates .*; got 3"),
    ],
)
def test_malformed_dat_names_the_file_and_line(tmp_path, text, match):
    f = tmp_path / "bad.dat"
    f.write_text(text)
    with pytest.raises(FormatError, match=match) as info:
        read_points(f)
    assert str(info.value).startswith(f"{f}: ")


def test_a_huge_line_is_not_echoed(tmp_path):
    f = tmp_path / "huge.dat"
    f.write_text("name\n1 0\n" + "0.5 " * 25_000 + "\n1 0\n")
    with pytest.raises(FormatError, match=r"line 3 must hold two numbers .*\(99999 characters\)") as info:
        read_points(f)
    assert len(str(info.value)) < len(str(f)) + 100 + MAX_QUOTE


def test_whitespace_file_points_gradients_and_comments(tmp_path):
    f = tmp_path / "pts.xyz"
    f.write_text("# scan, closed=true\n0\t0\n1 0   # right\n\n1 1\n")
    ps = read_points(f)
    assert ps.points.tolist() == [[0, 0], [1, 0], [1, 1]] and ps.closed and ps.gradients is None
    g = tmp_path / "grad.txt"
    g.write_text("0 0 1 0\n1 1 0 1\n2 0 1 -1\n")
    ps = read_points(g)
    assert ps.has_all_gradients and ps.gradient_dict[2].tolist() == [1.0, -1.0]


def test_three_and_six_columns_are_space_points(tmp_path):
    f = tmp_path / "helix.xyz"
    f.write_text("1 0 0\n0 1 0.5\n-1 0 1\n")
    ps = read_points(f)
    assert ps.points.tolist() == [[1, 0, 0], [0, 1, 0.5], [-1, 0, 1]] and ps.gradients is None
    g = tmp_path / "grad.txt"
    g.write_text("# closed=false\n0 0 0 1 0 0\n1 1 1 0 1 0\n")  # the line parser (a comment)
    ps = read_points(g)
    assert ps.points.shape == (2, 3) and ps.gradient_dict[1].tolist() == [0.0, 1.0, 0.0]
    assert parse_points_txt("0 0 0 1 0 0\n1 1 1 0 1 0\n").gradient_dict[0].tolist() == [1.0, 0.0, 0.0]


def test_whitespace_fast_and_line_parsers_agree():
    rng = np.random.default_rng(0)
    p = rng.normal(size=(50, 2))
    text = "\n".join(f"{x!r} {y!r}" for x, y in p.tolist()) + "\n"
    fast = parse_points_txt(text)
    slow = parse_points_txt("# header\n" + text)
    assert np.array_equal(fast.points, p) and np.array_equal(slow.points, p)


@pytest.mark.parametrize(
    "text, match",
    [
        ("0 0 0 0 0\n1 1 1 1 1\n", r"line 1 must hold 2 numbers \(x y\), 3 \(x y z\), 4 \(x y dx dy\) or 6 \(x y z dx dy dz\); got 5"),
        ("0 0 0\n1 1\n", r"line 2 must hold 3 numbers like the first point; got 2"),
        ("0 0\n1 1 1 1\n", r"line 2 must hold 2 numbers like the first point; got 4"),
        ("0 0\n1 inf\n", r"line 2 must hold finite numbers"),
        ("0 0\n1,1\n", r"line 2 must hold numbers 'x y', 'x y dx dy', 'x y z' or 'x y z dx dy dz'; got '1,1'"),
        ("0 0\n1_000 1\n", r"line 2 must hold numbers 'x y', 'x y dx dy', 'x y z' or 'x y z dx dy dz'; got '1_000 1'"),
        ("0 0\n1 -infinity\n", r"line 2 must hold finite numbers"),
        ("# only a comment\n\n", r"must contain at least one point"),
    ],
)
def test_malformed_whitespace_file(tmp_path, text, match):
    f = tmp_path / "bad.txt"
    f.write_text(text)
    with pytest.raises(FormatError, match=match) as info:
        read_points(f)
    assert str(info.value).startswith(f"{f}: ")


_SELIG_BODY = "1 0\n0.5 0.1\n0 0\n0.5 -0.1\n1 0\n"


@pytest.mark.parametrize("counts", ["  -3.  -3.", "2.5 3.7", "17.  17."])
def test_a_bad_counts_line_of_a_plain_selig_file_is_skipped_with_a_warning(counts):
    from fairspline.errors import FairsplineWarning

    with pytest.warns(FairsplineWarning, match=r"line 2 .* read as a Selig file from line 3, without line 2"):
        ps = parse_points_dat(f"AF\n{counts}\n{_SELIG_BODY}")
    assert ps.meta["layout"] == "selig" and ps.points.tolist() == parse_points_dat("AF\n" + _SELIG_BODY).points.tolist()


@pytest.mark.parametrize(
    "text, match",
    [
        ("AF\n-3. -3.\n1 0.2\n0.5 0.1\n0 0\n0.5 -0.1\n1 0\n", r"line 2 must be Lednicer point counts \(two whole numbers >= 0\) or a point"),
        ("AF\n2.5 3.7\n\n0 0\n0.5 0.1\n1 0\n\n0 0\n1 0\n", r"line 2 must be Lednicer point counts"),
        ("AF\n3. 3.\n1 0.2\n0.5 0.1\n0 0\n0.5 -0.1\n1 0\n", r"line 2 holds point counts 3 and 3 that the lines after it do not match"),
        ("AF\n0. 0.\n\n0 0\n0.5 0.1\n1 0\n\n0 0\n0.5 -0.1\n1 0\n", r"upper surface must have 0 points as line 2 says; got 3"),
        ("AF\n1 1\n\n0 0\n1 0.1\n\n0 0\n1 -0.1\n", r"upper surface must have 1 points as line 2 says; got 2"),
        ("AF\n0.5 0.05\n\n0 0\n1 0.1\n\n0 0\n1 -0.1\n", r"line 2 must be Lednicer point counts \(two whole numbers >= 0\), as a blank line follows it"),
    ],
)
def test_counts_that_are_not_whole_or_disagree_are_an_error(tmp_path, text, match):
    f = tmp_path / "bad.dat"
    f.write_text(text)
    with pytest.raises(FormatError, match=match) as info:
        read_points(f)
    assert str(info.value).startswith(f"{f}: ") and "\n" not in str(info.value)


def test_a_point_file_that_is_no_airfoil_still_reads_as_selig():
    # the first point is among the others (not far outside them): an ordinary point
    ps = parse_points_dat("SEED\n0 0\n0.5 0.4\n1 0.8\n2 0.9\n3 0.1\n")
    assert ps.meta["layout"] == "selig" and len(ps.points) == 5


def test_a_selig_file_whose_first_point_is_whole_numbers_before_a_blank_line_is_still_selig():
    ps = parse_points_dat("AF\n1. 0.\n\n0.5 0.1\n0 0\n0.5 -0.1\n1 0\n")
    assert ps.meta["layout"] == "selig" and ps.points[0].tolist() == [1.0, 0.0]
