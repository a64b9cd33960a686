"""DXF through ezdxf: our SPLINE read back by ezdxf, ezdxf's entities read by us, points."""

import numpy as np
import pytest

ezdxf = pytest.importorskip("ezdxf", reason="ezdxf is part of the 'cad' extra installed by make test")

from fairspline.errors import FormatError
from fairspline.io import read_curve, read_points, write_curve


def ezdxf_eval(spline_entity, t):
    """Evaluate the entity's knots and control points with ezdxf's own B-spline evaluator.

    (``Spline.construction_tool()`` is not used: it rounds the knots to 10 decimals, which
    moves the curve by ~1e-11.)  ezdxf renormalizes knots to [0, 1] unless they start at 0.
    """
    from ezdxf.math import BSpline as EzBSpline

    k = np.asarray(spline_entity.knots, dtype=float)
    weights = list(spline_entity.weights) or None
    tool = EzBSpline(spline_entity.control_points, spline_entity.dxf.degree + 1, k.tolist(), weights)
    u = t if k[0] == 0.0 else (t - k[0]) / (k[-1] - k[0])
    return np.asarray([tuple(p) for p in tool.points(u.tolist())], dtype=float)


def pad3(p):
    p = np.asarray(p)
    return p if p.shape[1] == 3 else np.c_[p, np.zeros(len(p))]


def test_our_spline_read_back_by_ezdxf(any_curve, tmp_path):
    curve = any_curve
    path = write_curve(curve, tmp_path / "c.dxf")
    doc = ezdxf.readfile(path)
    (spline,) = doc.modelspace().query("SPLINE")
    clamped = curve.clamped()
    assert spline.dxf.degree == curve.degree
    assert spline.control_point_count() == clamped.n_control_points
    assert spline.knot_count() == len(clamped.knots)
    np.testing.assert_array_equal(np.asarray(spline.knots), clamped.knots)  # exact: repr floats
    assert bool(spline.dxf.flags & spline.PLANAR) == (curve.dimension == 2)
    t = np.linspace(*curve.domain, 1000)
    assert np.abs(ezdxf_eval(spline, t) - pad3(curve.evaluate(t))).max() <= 1e-9 * curve.size()
    # the file is exact: control points survive bit for bit
    np.testing.assert_array_equal(np.asarray(spline.control_points), pad3(clamped.control_points))


@pytest.mark.parametrize("degree", [3, 5])
def test_ezdxf_written_splines_import_identically(degree, tmp_path):
    rng = np.random.default_rng(degree)
    n = degree + 7
    inner = np.sort(rng.uniform(0.5, 9.5, n - degree - 1))
    knots = np.r_[np.full(degree + 1, 0.0), inner, np.full(degree + 1, 10.0)]
    cps3 = np.cumsum(rng.normal(size=(n, 3)), axis=0)
    cps2 = np.c_[cps3[:, :2], np.zeros(n)]
    unclamped = np.r_[-1.0 * np.arange(degree + 1, 0, -1) / 4, inner, 10 + np.arange(1, degree + 2) / 4]
    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    msp.add_open_spline(cps3.tolist(), degree=degree, knots=knots.tolist(), dxfattribs={"layer": "space"})
    msp.add_open_spline(cps2.tolist(), degree=degree, knots=unclamped.tolist(), dxfattribs={"layer": "plane"})
    path = tmp_path / "ezdxf.dxf"
    doc.saveas(path)
    entities = list(ezdxf.readfile(path).modelspace().query("SPLINE"))
    for i, (layer, dim) in enumerate([("space", 3), ("plane", 2)]):
        by_index, by_name = read_curve(path, index=i), read_curve(path, name=layer)
        assert by_index.allclose(by_name, 0.0)
        assert by_index.degree == degree and by_index.dimension == dim
        t = np.linspace(*by_index.domain, 1000)
        err = np.abs(pad3(by_index.evaluate(t)) - ezdxf_eval(entities[i], t)).max()
        assert err <= 1e-12 * by_index.size()


def test_rational_and_fit_point_splines_are_refused(tmp_path):
    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    msp.add_rational_spline([(0, 0), (1, 1), (2, 0), (3, 1)], weights=[1, 3, 1, 1], degree=3)
    msp.add_spline(fit_points=[(0, 0), (1, 2), (3, 1), (4, 4)], degree=3)
    path = tmp_path / "r.dxf"
    doc.saveas(path)
    with pytest.raises(FormatError, match=r"r\.dxf.*rational.*weights"):
        read_curve(path, index=0)
    with pytest.raises(FormatError, match="fit points only"):
        read_curve(path, index=1)


def test_points_from_point_entities_polylines_and_fit_points(tmp_path):
    pts = [(0.0, 0.0), (1.0, 2.0), (2.5, 2.0), (4.0, 0.5)]
    doc = ezdxf.new("R2010")
    for p in pts:
        doc.modelspace().add_point(p)
    doc.saveas(tmp_path / "points.dxf")
    got = read_points(tmp_path / "points.dxf")
    np.testing.assert_array_equal(got.points, pts)
    assert got.closed is False and got.gradients is None

    doc = ezdxf.new("R2010")
    doc.modelspace().add_lwpolyline(pts, close=True)
    doc.saveas(tmp_path / "lw.dxf")
    got = read_points(tmp_path / "lw.dxf")
    np.testing.assert_array_equal(got.points, pts)
    assert got.closed is True

    pts3 = [(0.0, 0.0, 1.0), (1.0, 2.0, 2.0), (2.5, 2.0, 0.0)]
    doc = ezdxf.new("R2010")
    doc.modelspace().add_polyline3d(pts3)
    doc.saveas(tmp_path / "p3.dxf")
    np.testing.assert_array_equal(read_points(tmp_path / "p3.dxf").points, pts3)

    doc = ezdxf.new("R2010")
    doc.modelspace().add_line((9, 9), (10, 10))  # not a point source: skipped
    doc.modelspace().add_spline(fit_points=pts3, degree=3)
    doc.saveas(tmp_path / "fit.dxf")
    got = read_points(tmp_path / "fit.dxf")
    np.testing.assert_array_equal(got.points, pts3)
    assert got.meta["entity"] == "SPLINE fit points"


@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage", "binary", "no-curve"])
def test_bad_files_give_format_error_naming_the_file(paper_curve, damage, tmp_path, damage_file):
    good = write_curve(paper_curve, tmp_path / "good.dxf").read_bytes()
    bad = tmp_path / "bad.dxf"
    if not damage_file(bad, good, damage):
        doc = ezdxf.new("R2010")
        doc.modelspace().add_line((0, 0), (1, 1))
        doc.saveas(bad)
    for reader in (read_curve, read_points):
        with pytest.raises(FormatError) as info:
            reader(bad)
        assert str(bad) in str(info.value)


def _dead_pid():
    import subprocess
    import sys

    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    return dead.pid


@pytest.mark.parametrize("target", ["t.dxf", "other.dxf"], ids=["same-target", "another-file-in-the-folder"])
def test_a_killed_dxf_exports_temporary_file_is_removed_by_the_next_write(paper_curve, tmp_path, target):
    import os

    # what kill -9 during `fairspline export -o t.dxf` leaves: a hidden partial file of a dead process
    stale = tmp_path / f".t.dxf.fairspline-{_dead_pid()}-lzpn4qag.dxf"
    stale.write_text("  0\nSECTION\n" * 1000)
    live = tmp_path / f".t.dxf.fairspline-{os.getpid()}-abcdefgh.dxf"  # a writer still at work
    live.write_text("being written")
    write_curve(paper_curve, tmp_path / target)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, target])
    assert read_curve(tmp_path / target).n_control_points == paper_curve.clamped().n_control_points


def test_the_dxf_file_is_what_ezdxf_saveas_writes(paper_curve, tmp_path):
    # formatted in memory and written in one go (a short window for kill -9), same bytes otherwise
    path = write_curve(paper_curve, tmp_path / "c.dxf")
    doc = ezdxf.readfile(path)
    doc.saveas(tmp_path / "again.dxf")
    volatile = ("$TDCREATE", "$TDUCREATE", "$TDUPDATE", "$TDUUPDATE", "$FINGERPRINTGUID", "$VERSIONGUID")  # clock times

    def stable(p):
        lines = p.read_text().splitlines()
        skip = {i + k for i, s in enumerate(lines) if s.strip() in volatile for k in (1, 2, 3)}
        return [s for i, s in enumerate(lines) if i not in skip and "@ 20" not in s]

    assert stable(path) == stable(tmp_path / "again.dxf")
