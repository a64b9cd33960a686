"""Rhino 3dm through rhino3dm: our file read back by openNURBS, rhino3dm's curves read by us."""

import numpy as np
import pytest

r3 = pytest.importorskip("rhino3dm", reason="rhino3dm is part of the 'cad' extra installed by make test")

from fairspline.errors import FormatError
from fairspline.io import read_curve, write_curve


def rhino_eval(nc, t):
    return np.array([[p.X, p.Y, p.Z] for p in (nc.PointAt(float(x)) for x in t)])


def pad3(p):
    p = np.asarray(p)
    return p if p.shape[1] == 3 else np.c_[p, np.zeros(len(p))]


def test_our_file_read_back_by_rhino3dm(any_curve, tmp_path):
    curve = any_curve
    path = write_curve(curve, tmp_path / "c.3dm")
    model = r3.File3dm.Read(str(path))
    (obj,) = list(model.Objects)
    nc = obj.Geometry
    clamped = curve.clamped()
    assert isinstance(nc, r3.NurbsCurve) and not nc.IsRational and nc.IsValid
    assert nc.Degree == curve.degree and len(nc.Points) == clamped.n_control_points
    # openNURBS drops the two outer knots of the full vector
    knots = np.array([nc.Knots[i] for i in range(len(nc.Knots))])
    assert len(knots) == len(clamped.knots) - 2
    np.testing.assert_array_equal(knots, clamped.knots[1:-1])
    assert (nc.Domain.T0, nc.Domain.T1) == curve.domain
    # 3dm stores binary doubles: the control points survive bit for bit
    poles = np.array([[q.X, q.Y, q.Z] for q in (nc.Points[i] for i in range(len(nc.Points)))])
    np.testing.assert_array_equal(poles, pad3(clamped.control_points))
    t = np.linspace(*curve.domain, 1000)
    assert np.abs(rhino_eval(nc, t) - pad3(curve.evaluate(t))).max() <= 1e-9 * curve.size()


def nonuniform_rhino(degree, seed, planar=False, periodic=False):
    rng = np.random.default_rng(seed)
    n = degree + 6
    pts = np.cumsum(rng.normal(size=(n, 3)), axis=0) * 3.0
    if planar:
        pts[:, 2] = 0.0
    nc = r3.NurbsCurve.Create(periodic, degree, [r3.Point3d(*map(float, p)) for p in pts])
    if not periodic:
        # non-uniform interior knots (clamped ends) on an offset domain
        m = len(nc.Knots)
        inner = np.sort(rng.uniform(2.0, 7.0, m - 2 * degree))
        values = np.r_[np.full(degree, 1.5), inner, np.full(degree, 8.0)]
        for i, v in enumerate(values):
            nc.Knots[i] = float(v)
    assert nc.IsValid
    return nc


@pytest.mark.parametrize("degree", [3, 5])
def test_rhino3dm_written_curves_import_identically(degree, tmp_path):
    curves = {
        "space": nonuniform_rhino(degree, degree),
        "plane": nonuniform_rhino(degree, degree + 10, planar=True),
        "loop": nonuniform_rhino(degree, degree + 20, periodic=True),
    }
    model = r3.File3dm()
    for name, nc in curves.items():
        attributes = r3.ObjectAttributes()
        attributes.Name = name
        model.Objects.AddCurve(nc, attributes)
    path = tmp_path / "rhino.3dm"
    assert model.Write(str(path), 0)
    written = [o.Geometry for o in r3.File3dm.Read(str(path)).Objects]
    for i, (name, nc) in enumerate(curves.items()):
        ours = read_curve(path, name=name)
        assert ours.allclose(read_curve(path, index=i), 0.0)
        assert ours.degree == degree and ours.dimension == (2 if name == "plane" else 3)
        assert ours.domain == (written[i].Domain.T0, written[i].Domain.T1)
        t = np.linspace(*ours.domain, 1000)
        err = np.abs(pad3(ours.evaluate(t)) - rhino_eval(written[i], t)).max()
        assert err <= 1e-12 * ours.size()


def test_rational_curves_are_refused_lines_are_read(tmp_path):
    model = r3.File3dm()
    model.Objects.AddCurve(r3.NurbsCurve.CreateFromCircle(r3.Circle(r3.Point3d(0, 0, 0), 2.0)))
    model.Objects.AddCurve(r3.LineCurve(r3.Point3d(0, 0, 0), r3.Point3d(3, 4, 0)))
    path = tmp_path / "mixed.3dm"
    assert model.Write(str(path), 0)
    with pytest.raises(FormatError, match=r"mixed\.3dm.*rational.*weights"):
        read_curve(path, index=0)
    line = read_curve(path, index=1)
    assert line.degree == 1
    np.testing.assert_allclose(line.evaluate(np.array(line.domain)), [[0, 0], [3, 4]], atol=1e-15)


@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage", "binary", "no-curve"])
def test_bad_files_give_format_error_naming_the_file(paper_curve, damage, tmp_path, damage_file):
    good = write_curve(paper_curve, tmp_path / "good.3dm").read_bytes()
    bad = tmp_path / "bad.3dm"
    if not damage_file(bad, good, damage):
        model = r3.File3dm()
        model.Objects.AddPoint(r3.Point3d(1, 2, 3))
        assert model.Write(str(bad), 0)
    with pytest.raises(FormatError) as info:
        read_curve(bad)
    assert str(bad) in str(info.value)
