"""Hostile input files: crashing and hanging CAD readers, size limits, deep JSON, numeric edges.

Each case was found by attacking the readers (issue 12, tests/fuzz); each must be a
FormatError naming the file -- never a crash, a hang, a RecursionError or a ZeroDivisionError.
"""

import json
import os
import sys
import time

import numpy as np
import pytest

from fairspline import BSpline
from fairspline.errors import FormatError
from fairspline.io import input_limits, read_curve, read_input, write_curve
from fairspline.io._isolate import read_isolated
from fairspline.io.json_ import MAX_DEPTH, curve_to_dict, loads

pytest.importorskip("OCP")
pytest.importorskip("rhino3dm")


@pytest.fixture
def curve():
    x = np.arange(8.0)
    return BSpline.uniform(np.c_[x, np.sin(x)])


def test_an_iges_file_that_crashes_opencascade_is_a_format_error(tmp_path, curve):
    # any IGES file cut between 650 and 1000 bytes made OCCT segfault in this process
    data = write_curve(curve, tmp_path / "c.iges").read_bytes()
    bad = tmp_path / "cut.iges"
    bad.write_bytes(data[:700])
    with pytest.raises(FormatError, match=r"cut\.iges: could not be read: the reader crashed \(SIGSEGV\)"):
        read_curve(bad)


@pytest.mark.parametrize("suffix", [".step", ".iges", ".3dm"])
def test_isolated_reads_give_the_identical_curve(tmp_path, curve, suffix):
    path = write_curve(curve, tmp_path / f"c{suffix}")
    assert read_curve(path).allclose(read_curve(path, isolated=False), tol=0)


def test_a_reader_out_of_time_is_stopped(tmp_path, curve):
    path = write_curve(curve, tmp_path / "c.step")
    start = time.monotonic()
    with pytest.raises(FormatError, match=r"c\.step: could not be read: the reader ran out of time \(limit 0\.01 s\)"):
        read_isolated("step", path, time_limit=0.01)
    assert time.monotonic() - start < 5


def test_a_reader_out_of_memory_is_a_format_error(tmp_path, curve):
    path = write_curve(curve, tmp_path / "c.3dm")
    with pytest.raises(FormatError, match=r"c\.3dm: could not be read: the reader"):
        read_isolated("3dm", path, memory_limit=64 * 2**20)


def test_a_library_that_cannot_be_mapped_is_out_of_memory_not_missing(monkeypatch):
    # Under the child's address-space limit a large compiled module (rhino3dm 8.35's) fails to
    # load with an ImportError; that is the limit, not a missing install.
    import importlib

    from fairspline.errors import MissingDependencyError
    from fairspline.io import require

    def refuse(name, message, cls=ImportError):
        def fake(module):
            raise cls(message)

        monkeypatch.setattr(importlib, "import_module", fake)

    refuse("rhino3dm", "/x/_rhino3dm.so: failed to map segment from shared object")
    with pytest.raises(MemoryError, match="rhino3dm could not be loaded"):
        require("rhino3dm", "3dm")
    refuse("rhino3dm", "No module named 'rhino3dm'", ModuleNotFoundError)
    with pytest.raises(MissingDependencyError, match=r"pip install 'fairspline\[cad\]'"):
        require("rhino3dm", "3dm")


def test_the_child_reports_the_readers_own_error(tmp_path, curve):
    path = write_curve(curve, tmp_path / "c.3dm")
    with pytest.raises(FormatError, match=r"c\.3dm: file has 1 curve\(s\); got index 3"):
        read_curve(path, index=3)


def test_files_over_the_size_limit_are_refused(tmp_path, curve, monkeypatch):
    big = write_curve(curve, tmp_path / "c.json")
    monkeypatch.setattr(input_limits, "max_bytes", 100)
    with pytest.raises(FormatError, match=r"c\.json: file must be at most 100 bytes .*--max-input-size"):
        read_input(str(big), kind="curve")
    with pytest.raises(FormatError, match="at most 100 bytes"):
        read_curve(write_curve(curve, tmp_path / "c.step"))


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="needs /dev/zero")
def test_an_endless_device_is_read_only_up_to_the_limit(monkeypatch):
    monkeypatch.setattr(input_limits, "max_bytes", 1 << 20)
    with pytest.raises(FormatError, match=r"/dev/zero: file must be at most 1048576 bytes"):
        read_input("/dev/zero", kind="points")


def test_stdin_is_bounded(monkeypatch):
    import io

    monkeypatch.setattr(input_limits, "max_bytes", 10)
    monkeypatch.setattr(sys, "stdin", io.StringIO("x,y\n" + "0,0\n" * 10))
    with pytest.raises(FormatError, match="<stdin>: input must be at most 10 characters"):
        read_input("-", kind="points")


def test_deeply_nested_json_is_a_format_error(tmp_path):
    with pytest.raises(FormatError, match="at most 64 deep"):
        loads("[" * 100_000)
    with pytest.raises(FormatError, match="at most 64 deep"):
        loads("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1))
    assert loads("[" * MAX_DEPTH + "]" * MAX_DEPTH) == eval("[" * MAX_DEPTH + "]" * MAX_DEPTH)
    deep = tmp_path / "deep.json"
    deep.write_text('{"format": "fairspline.curve", "meta": ' + "[" * 900 + "]" * 900 + "}")
    with pytest.raises(FormatError, match=r"deep\.json: document must nest"):
        read_input(str(deep), kind="curve")


def _doc(knots, points, degree):
    return {"format": "fairspline.curve", "version": 1, "degree": degree, "knots": knots, "control_points": points}


def test_tiny_knot_domains_are_refused_and_closed_detection_survives_underflow(tmp_path):
    from fairspline.io.json_ import curve_from_dict

    knots = (np.arange(12) * 1e-70).tolist()
    pts = np.c_[np.arange(6.0), np.zeros(6)].tolist()
    with pytest.raises(FormatError, match="knots must have non-zero spans of at least 1e-20; got a span of 1e-70"):
        curve_from_dict(_doc(knots, pts, 5), path="tiny.json")
    # built directly (not from a file), the curve still gets a document: no ZeroDivisionError
    tiny = BSpline(np.arange(12) * 1e-70, np.c_[np.arange(6.0), np.zeros(6)], 5)
    assert curve_to_dict(tiny)["closed"] is False


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"degree": 40}, "degree must be at most 15; got 40"),
        ({"control_points": [[1e200, 0.0]] + [[float(i), 0.0] for i in range(1, 6)]}, "control_points must be at most 1e"),
        ({"knots": [float(i) * 1e60 for i in range(12)]}, "knots must be at most 1e"),
    ],
)
def test_numbers_no_computation_survives_are_refused(change, message):
    from fairspline.io.json_ import curve_from_dict

    d = _doc([float(i) for i in range(12)], [[float(i), 0.0] for i in range(6)], 5)
    d.update(change)
    if change.get("degree") == 40:
        d["knots"] = [float(i) for i in range(6 + 41)]
    with pytest.raises(FormatError, match=message):
        curve_from_dict(d, path="x.json")


def test_the_csv_header_error_is_cut_short(tmp_path):
    p = tmp_path / "long.csv"
    p.write_text("a" * 100_000 + "\n1,2\n")
    with pytest.raises(FormatError) as info:
        read_input(str(p), kind="points")
    assert len(str(info.value)) < 400
    json.dumps(str(info.value))


def test_a_relative_path_is_read_from_the_callers_directory(tmp_path, curve, monkeypatch):
    write_curve(curve, tmp_path / "c.step")
    monkeypatch.chdir(tmp_path)
    assert read_curve("c.step").allclose(read_curve(tmp_path / "c.step"), tol=0)


@pytest.mark.parametrize("units", ["mm", "m", "in"])
@pytest.mark.parametrize("suffix", [".step", ".iges", ".dxf", ".3dm"])
def test_every_cad_format_declares_the_chosen_unit_and_reads_back_at_the_same_size(tmp_path, curve, suffix, units):
    from fairspline.io.units import declared_units

    path = write_curve(curve, tmp_path / f"c{suffix}", units=units)
    assert declared_units(path) == units
    back = read_curve(path)
    t = np.linspace(*curve.domain, 41)
    assert np.abs(back.evaluate(t) - curve.evaluate(t)).max() <= 1e-12 * curve.size()


def test_the_default_unit_is_millimetres_everywhere(tmp_path, curve):
    from fairspline.io.units import declared_units

    assert {declared_units(write_curve(curve, tmp_path / f"c{s}")) for s in (".step", ".iges", ".dxf", ".3dm")} == {"mm"}


def test_a_stale_temporary_file_of_a_killed_writer_is_removed_by_the_next_write(tmp_path, curve):
    import subprocess

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".c.json.fairspline-{dead.pid}-abc.json"
    stale.write_text("partial")
    live = tmp_path / f".c.json.fairspline-{os.getpid()}-xyz.json"
    live.write_text("being written")
    write_curve(curve, tmp_path / "c.json")
    assert not stale.exists() and live.exists()


def test_a_write_error_names_the_target_not_the_temporary_file(tmp_path, curve):
    # the parent "directory" is a regular file: the temporary file beside the target cannot be
    # made (this fails for root too, where a read-only directory would not)
    parent = tmp_path / "not-a-dir"
    parent.write_text("a file")
    with pytest.raises(OSError) as info:
        write_curve(curve, parent / "c.json")
    assert info.value.filename == str(parent / "c.json")


def test_a_dxf_error_with_a_newline_in_it_is_one_line(tmp_path, curve):
    # found by tests/fuzz: ezdxf quotes the bad group code, newline included
    path = write_curve(curve, tmp_path / "c.dxf")
    data = bytearray(path.read_bytes())
    data[0] = 0xB5  # "  0" -> "\xb5 0": an invalid group code
    path.write_bytes(bytes(data))
    with pytest.raises(FormatError) as info:
        read_curve(path)
    assert "\n" not in str(info.value) and "is not a readable DXF file (DXFStructureError" in str(info.value)


HANG_3DM = os.path.join(os.path.dirname(__file__), "data", "hang-opennurbs.3dm")


def test_a_3dm_file_that_hangs_opennurbs_is_stopped_at_the_time_limit(tmp_path, curve):
    # found by scripts/attack_hunt.py (6 of 300 mutants): File3dm.Read of this 8 kB file never
    # returns and allocates about 5 MB/s; the isolated reader stops it at its limit
    start = time.monotonic()
    with pytest.raises(FormatError, match=r"hang-opennurbs\.3dm: could not be read: the reader ran out of time \(limit 6 s\)"):
        read_isolated("3dm", HANG_3DM, time_limit=6)
    assert time.monotonic() - start < 15
    # a good 3dm file is read well within the same limit
    back = read_isolated("3dm", write_curve(curve, tmp_path / "c.3dm"), time_limit=6)
    t = np.linspace(*curve.domain, 21)
    assert np.abs(back.evaluate(t) - curve.evaluate(t)).max() <= 1e-12 * curve.size()


def test_the_default_reader_limit_keeps_a_refusing_command_within_30_s(tmp_path):
    # the bound, measured: the whole command on a file that hangs openNURBS, with the
    # default limits (20 s in the reader, start-up and import around it), ends within 30 s
    import subprocess
    import time

    from fairspline.io import reader_limits

    assert reader_limits.memory <= 2 * 2**30
    out = tmp_path / "out.json"
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "fairspline", "import", HANG_3DM, "-o", str(out)],
                       capture_output=True, text=True, timeout=60)
    elapsed = time.monotonic() - t0
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert f"ran out of time (limit {reader_limits.time:g} s)" in r.stderr
    assert not out.exists() and elapsed < 30, elapsed


def test_a_step_file_that_crashes_opencascade_is_a_format_error_and_exit_2(tmp_path):
    # found by scripts/attack_cli.py (3 of the first 90 STEP mutants): OCCT's STEP reader
    # segfaults on it; the command line says so in one line, exit 2, and writes nothing
    import subprocess

    crash = os.path.join(os.path.dirname(__file__), "data", "crash-occt.step")
    with pytest.raises(FormatError, match=r"crash-occt\.step: could not be read: the reader crashed \(SIGSEGV\)"):
        read_curve(crash)
    out = tmp_path / "out.json"
    r = subprocess.run([sys.executable, "-m", "fairspline", "import", crash, "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and not out.exists() and os.listdir(tmp_path) == []
    assert r.stderr.endswith("crash-occt.step: could not be read: the reader crashed (SIGSEGV)\n")
    assert len(r.stderr.splitlines()) == 1


@pytest.mark.parametrize("suffix", [".dxf", ".step", ".iges", ".3dm"])
def test_export_units_are_declared_and_the_curve_reads_back_at_the_same_size(tmp_path, curve, suffix):
    # the command line (--units, format from the -o suffix) and the editor's /api/export
    # (units=) write the same declared unit; the numbers are not scaled
    from fairspline.cli import main
    from fairspline.io.json_ import curve_to_dict, write_curve_json
    from fairspline.io.units import declared_units

    src = tmp_path / "c.json"
    write_curve_json(curve, src)
    t = np.linspace(*curve.domain, 41)
    out = tmp_path / f"cli{suffix}"
    assert main(["export", str(src), "-o", str(out), "--units", "in", "-q"]) == 0
    assert declared_units(out) == "in"
    assert np.abs(read_curve(out).evaluate(t) - curve.evaluate(t)).max() <= 1e-12 * curve.size()

    pytest.importorskip("fastapi")
    from fastapi.testclient import TestClient

    from fairspline.web.api import create_app

    with TestClient(create_app(), base_url="http://127.0.0.1") as client:
        r = client.post("/api/export", json={"curve": curve_to_dict(curve), "format": suffix[1:], "units": "m"})
    assert r.status_code == 200, r.text
    api = tmp_path / f"api{suffix}"
    api.write_bytes(r.content)  # the file itself, as a download
    assert declared_units(api) == "m"
    assert np.abs(read_curve(api).evaluate(t) - curve.evaluate(t)).max() <= 1e-12 * curve.size()


# OCCT's STEP and IGES readers are lenient: they "repair" broken data into a wrong curve.
# fairspline.io._cadcheck reads the B-spline entities itself and refuses what does not agree.

@pytest.fixture
def cad_curve():
    """The curve of the reproductions in the hardening issue: 16 control points, degree 5."""
    import fairspline as fs

    x = np.linspace(0, 10, 12)
    return fs.interpolate(np.c_[x, np.sin(x)], parametrization="uniform").curve


def _cli_import(path):
    import subprocess

    return subprocess.run([sys.executable, "-m", "fairspline", "import", str(path), "-o", "-"],
                          capture_output=True, text=True, timeout=120)


def test_a_truncated_iges_file_is_refused_naming_what_is_missing(tmp_path, cad_curve):
    # head -n 30 of an exported file: OCCT read it with control points 2-15 as (0, 0)
    lines = write_curve(cad_curve, tmp_path / "c.iges").read_text().splitlines(keepends=True)
    cut = tmp_path / "t.iges"
    cut.write_text("".join(lines[:30]))
    with pytest.raises(FormatError, match=r"t\.iges: is truncated: the terminate \(T\) line is missing"):
        read_curve(cut)
    r = _cli_import(cut)
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.splitlines()) == 1, r.stderr
    assert "t.iges: is truncated: the terminate (T) line is missing" in r.stderr


@pytest.mark.parametrize(("change", "message"), [
    (lambda ls: ls[:-1] + [ls[-1].replace("P     46", "P     47", 1)], r"declares 47 parameter data \(P\) lines; the file has 46"),
    (lambda ls: [ln for i, ln in enumerate(ls) if not (ln[72:73] == "P" and i == len(ls) - 3)],
     r"declares 46 parameter data \(P\) lines; the file has 45"),
    (lambda ls: [ln.replace("126,15,5,", "126,17,5,", 1) for ln in ls], r"must have \d+ parameters for K = 17, M = 5; got"),
    (lambda ls: [ln.replace("126,15,5,1,0,1,0,0.0", "126,15,5,1,0,1,0,9.0", 1) for ln in ls],
     r"knots must be non-decreasing; got 9\.0 before 0\.0"),
])
def test_iges_section_counts_and_parameter_counts_are_checked(tmp_path, cad_curve, change, message):
    lines = write_curve(cad_curve, tmp_path / "c.iges").read_text().splitlines()
    bad = tmp_path / "bad.iges"
    bad.write_text("\n".join(change(lines)) + "\n")
    assert bad.read_text() != (tmp_path / "c.iges").read_text()
    with pytest.raises(FormatError, match=r"bad\.iges: .*" + message):
        read_curve(bad)


def _damaged_step(tmp_path, cad_curve, old, new):
    text = write_curve(cad_curve, tmp_path / "c.step").read_text()
    assert old in text
    bad = tmp_path / "bad.step"
    bad.write_text(text.replace(old, new, 1))
    return bad


@pytest.mark.parametrize(("old", "new", "message"), [
    # a first knot larger than the second: OCCT cut the curve to 11 control points
    ("6),(0.000000000000000E+00,1.0", "6),(1.500000000000000E+00,1.0",
     r"#\d+ knots must be in increasing order; got 1\.5 before 1\.0"),
    # a string where a coordinate belongs: OCCT made it (0, -1e-16) and shifted the rest
    ("CARTESIAN_POINT('',(1.8", "CARTESIAN_POINT('',('abc',1.", r"coordinates must be finite numbers; got 'abc'"),
    # a reference inside a point, to itself
    ("#19 = CARTESIAN_POINT('',(1.8", "#19 = CARTESIAN_POINT('',(#19,1.8", r"CARTESIAN_POINT #19 coordinates must be finite numbers; got #19"),
    # five coordinates: OCCT kept three
    ("CARTESIAN_POINT('',(1.8", "CARTESIAN_POINT('',(1.80,2.0,1.", r"must have 1 to 3 coordinates; got 5"),
    # a placement's point with five coordinates: OCCT cut it to three and moved the curve (fuzz)
    ("#12 = CARTESIAN_POINT('',(", "#12 = CARTESIAN_POINT('',(1.0,2.0,", r"CARTESIAN_POINT #12 must have 1 to 3 coordinates; got 5"),
    ("(6,1,1,", "(6,2,1,", r"multiplicities must sum to control points \+ degree \+ 1 = 22; got 23"),
    ("(6,1,1,", "(6,1,1.5,", r"multiplicities must be positive integers; got 1\.5"),
    ("B_SPLINE_CURVE_WITH_KNOTS('',5,(#", "B_SPLINE_CURVE_WITH_KNOTS('',5,(#999,#",
     r"refers to #999, which the file does not define"),
])
def test_broken_step_data_is_refused_not_repaired(tmp_path, cad_curve, old, new, message):
    bad = _damaged_step(tmp_path, cad_curve, old, new)
    with pytest.raises(FormatError, match=r"bad\.step: .*" + message):
        read_curve(bad)


def test_broken_step_data_is_exit_2_with_one_line(tmp_path, cad_curve):
    bad = _damaged_step(tmp_path, cad_curve, "CARTESIAN_POINT('',(1.8", "CARTESIAN_POINT('',('abc',1.")
    r = _cli_import(bad)
    assert r.returncode == 2 and r.stdout == "" and len(r.stderr.splitlines()) == 1, r.stderr
    assert "bad.step: CARTESIAN_POINT #" in r.stderr


@pytest.mark.parametrize("suffix", [".step", ".iges"])
def test_the_structural_check_declares_what_opencascade_reads(tmp_path, cad_curve, suffix):
    from fairspline.io._cadcheck import check_iges, check_step

    path = write_curve(cad_curve, tmp_path / f"c{suffix}")
    (d,) = (check_step if suffix == ".step" else check_iges)(path.read_bytes(), path)
    back = read_curve(path)
    assert d.degree == back.degree and np.array_equal(d.knots, back.knots)
    assert np.array_equal(d.poles[:, :2], back.control_points) and not d.poles[:, 2].any()
