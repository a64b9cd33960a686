"""The public io API: format dispatch, atomic writes, overwrite rules, errors, extras."""

import sys

import numpy as np
import pytest

from fairspline import BSpline
from fairspline.errors import FormatError, InvalidInputError, MissingDependencyError
from fairspline.io import EXPORT_FORMATS, format_from_path, read_curve, read_points, write_curve

SUFFIX = {"json": ".json", "step": ".step", "iges": ".igs", "dxf": ".dxf", "3dm": ".3dm", "svg": ".svg"}


def test_export_formats_are_the_contract():
    assert EXPORT_FORMATS == ("json", "step", "iges", "dxf", "3dm", "svg")
    assert [format_from_path(f"a{s}") for s in (".stp", ".STEP", ".iges", ".IGS")] == ["step", "step", "iges", "iges"]


@pytest.mark.parametrize("fmt", EXPORT_FORMATS)
def test_no_overwrite_without_force_and_no_leftovers(paper_curve, fmt, tmp_path):
    path = tmp_path / f"curve{SUFFIX[fmt]}"
    assert write_curve(paper_curve, path) == path
    first = path.read_bytes()
    assert first
    with pytest.raises(InvalidInputError, match="must not exist already"):
        write_curve(paper_curve, path)
    assert path.read_bytes() == first
    other = BSpline.uniform(paper_curve.control_points * 2.0)
    write_curve(other, path, force=True)
    assert path.read_bytes() != first
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary file left


@pytest.mark.parametrize("fmt", ["json", "step", "iges", "dxf", "3dm"])
def test_explicit_format_overrides_the_suffix(paper_curve, fmt, tmp_path):
    odd = tmp_path / "curve.out"
    write_curve(paper_curve, odd, format=fmt)
    proper = tmp_path / f"curve{SUFFIX[fmt]}"
    odd.rename(proper)
    back = read_curve(proper)
    t = np.linspace(*paper_curve.domain, 1000)
    assert np.abs(back.evaluate(t) - paper_curve.evaluate(t)).max() <= 1e-12 * paper_curve.size()


def test_failure_inside_a_cad_writer_leaves_nothing(paper_curve, tmp_path, monkeypatch):
    """Fault injection: ezdxf dies half way through writing; neither the target nor a temp file remains.

    The DXF writer formats the document in memory (``Drawing.write`` into a stream), then writes
    the bytes atomically: the failure is injected in the formatting, after part was written."""
    import ezdxf.document

    def broken_write(self, stream, *args, **kwargs):
        stream.write("  0\nSECTION\n")
        raise OSError("disk full")

    monkeypatch.setattr(ezdxf.document.Drawing, "write", broken_write)
    with pytest.raises(OSError, match="disk full"):
        write_curve(paper_curve, tmp_path / "c.dxf")
    assert list(tmp_path.iterdir()) == []


def test_bad_arguments(paper_curve, tmp_path):
    with pytest.raises(InvalidInputError, match="path must end in one of"):
        write_curve(paper_curve, tmp_path / "c.txt")
    with pytest.raises(InvalidInputError, match="format must be one of"):
        write_curve(paper_curve, tmp_path / "c.step", format="obj")
    with pytest.raises(InvalidInputError, match="svg"):
        write_curve(paper_curve, tmp_path / "c.step", comb=True)
    with pytest.raises(InvalidInputError, match="curve must be a fairspline BSpline"):
        write_curve(np.zeros((6, 2)), tmp_path / "c.step")
    with pytest.raises(InvalidInputError, match="existing directory"):
        write_curve(paper_curve, tmp_path / "missing" / "c.step")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("suffix", [".json", ".step", ".igs", ".dxf", ".3dm"])
def test_missing_and_empty_files(suffix, tmp_path):
    with pytest.raises(FormatError, match="must exist"):
        read_curve(tmp_path / f"nothing{suffix}")
    empty = tmp_path / f"empty{suffix}"
    empty.write_bytes(b"")
    with pytest.raises(FormatError, match=r"empty.*is empty"):
        read_curve(empty)


def test_wrong_type_by_suffix_or_content(paper_curve, tmp_path):
    with pytest.raises(FormatError, match=r"c\.svg.*file type"):
        read_curve(write_curve(paper_curve, tmp_path / "c.svg"))
    with pytest.raises(FormatError, match=r"c\.step.*file type"):
        read_points(write_curve(paper_curve, tmp_path / "c.step"))
    # a DXF file renamed .step, a STEP file renamed .3dm, a 3dm file renamed .dxf
    dxf = write_curve(paper_curve, tmp_path / "d.dxf")
    step = write_curve(paper_curve, tmp_path / "s.step")
    rhino = write_curve(paper_curve, tmp_path / "r.3dm")
    for src, suffix in ((dxf, ".step"), (step, ".3dm"), (rhino, ".dxf"), (dxf, ".igs")):
        wrong = tmp_path / f"wrong-{src.stem}{suffix}"
        wrong.write_bytes(src.read_bytes())
        with pytest.raises(FormatError) as info:
            read_curve(wrong)
        assert str(wrong) in str(info.value)


def test_json_and_csv_go_to_the_native_formats(paper_curve, tmp_path):
    path = write_curve(paper_curve, tmp_path / "c.json")
    back = read_curve(path)
    assert np.array_equal(back.knots, paper_curve.knots)
    assert np.array_equal(back.control_points, paper_curve.control_points)
    (tmp_path / "p.csv").write_text("x,y\n0,0\n1,2\n3,1\n")
    np.testing.assert_array_equal(read_points(tmp_path / "p.csv").points, [[0, 0], [1, 2], [3, 1]])


@pytest.mark.parametrize("fmt,module", [("dxf", "ezdxf"), ("3dm", "rhino3dm"), ("step", "OCP"), ("iges", "OCP")])
def test_missing_extra_names_it(paper_curve, fmt, module, tmp_path, monkeypatch):
    # Make the optional package unimportable for this test (None in sys.modules blocks import).
    for name in [m for m in sys.modules if m == module or m.startswith(module + ".")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(MissingDependencyError, match=r"pip install 'fairspline\[cad\]'"):
        write_curve(paper_curve, tmp_path / f"c{SUFFIX[fmt]}")
    assert list(tmp_path.iterdir()) == []
