"""STEP and IGES through OpenCASCADE: our files read back by OCCT, OCCT's files read by us."""

import numpy as np
import pytest

pytest.importorskip("OCP", reason="cadquery-ocp is part of the 'cad' extra installed by make test")

from OCP.BRep import BRep_Tool
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
from OCP.BRep import BRep_Builder
from OCP.Geom import Geom_BSplineCurve
from OCP.gp import gp_Pnt
from OCP.IGESControl import IGESControl_Reader, IGESControl_Writer
from OCP.Interface import Interface_Static
from OCP.OCP.collections import Array1_double, Array1_gp_Pnt, Array1_int
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Reader, STEPControl_Writer
from OCP.TopAbs import TopAbs_EDGE
from OCP.TopExp import TopExp_Explorer
from OCP.TopoDS import TopoDS, TopoDS_Compound

from fairspline.errors import FormatError
from fairspline.io import read_curve, write_curve
from fairspline.io.occ import _quiet

READERS = {"step": STEPControl_Reader, "iges": IGESControl_Reader}


def occ_curves(path, kind):
    """Every edge curve of ``path`` as OCCT itself reads it (no fairspline code involved)."""
    with _quiet():
        reader = READERS[kind]()
        assert reader.ReadFile(str(path)).name == "IFSelect_RetDone"
        # read B-splines as they are (OCCT's IGES default splits them at C0 knots)
        Interface_Static.SetIVal_s("read.iges.bspline.continuity", 0)
        reader.TransferRoots()
        Interface_Static.SetIVal_s("read.iges.bspline.continuity", 1)
        shape = reader.OneShape()
    out = []
    ex = TopExp_Explorer(shape, TopAbs_EDGE)
    while ex.More():
        out.append(BRep_Tool.Curve_s(TopoDS.Edge(ex.Current()), 0.0, 0.0))
        ex.Next()
    return out


def occ_values(geom, t):
    return np.array([[p.X(), p.Y(), p.Z()] for p in (geom.Value(float(x)) for x in t)])


def occ_knot_sequence(geom):
    ks = geom.KnotSequence()
    return np.array([ks.Value(i) for i in range(ks.Lower(), ks.Upper() + 1)])


def occ_poles(geom):
    return np.array([[p.X(), p.Y(), p.Z()] for p in (geom.Pole(i) for i in range(1, geom.NbPoles() + 1))])


def pad3(p):
    p = np.asarray(p)
    return p if p.shape[1] == 3 else np.c_[p, np.zeros(len(p))]


@pytest.mark.parametrize("kind,suffix", [("step", ".step"), ("iges", ".igs")])
def test_our_file_read_back_by_opencascade(any_curve, kind, suffix, tmp_path):
    curve = any_curve
    path = write_curve(curve, tmp_path / f"c{suffix}")
    (geom,) = occ_curves(path, kind)
    assert isinstance(geom, Geom_BSplineCurve) and not geom.IsRational()
    clamped = curve.clamped()
    assert geom.Degree() == curve.degree
    assert geom.NbPoles() == clamped.n_control_points
    assert len(occ_knot_sequence(geom)) == len(clamped.knots)
    assert geom.NbKnots() == len(np.unique(clamped.knots))
    np.testing.assert_allclose(occ_knot_sequence(geom), clamped.knots, rtol=0, atol=1e-14 * np.ptp(clamped.knots))
    a, b = curve.domain
    assert geom.FirstParameter() == pytest.approx(a, abs=1e-14) and geom.LastParameter() == pytest.approx(b, abs=1e-14)
    t = np.linspace(a, b, 1000)
    err = np.abs(occ_values(geom, t) - pad3(curve.evaluate(t))).max()
    assert err <= 1e-9 * curve.size()


@pytest.mark.parametrize("kind,suffix", [("step", ".stp"), ("iges", ".iges")])
def test_precision_is_sixteen_digits(paper_curve, kind, suffix, tmp_path):
    """OCCT keeps ~10 (IGES) and 13 (STEP) significant digits by default; we write 16."""
    clamped = paper_curve.clamped()
    (geom,) = occ_curves(write_curve(paper_curve, tmp_path / f"c{suffix}"), kind)
    rel = np.abs(occ_poles(geom) - pad3(clamped.control_points)) / np.maximum(1.0, np.abs(pad3(clamped.control_points)))
    assert rel.max() <= 1e-15


def occ_bspline(poles, knots, mults, degree, weights=None):
    P = Array1_gp_Pnt(1, len(poles))
    for i, p in enumerate(poles, 1):
        P.SetValue(i, gp_Pnt(*map(float, p)))
    K, M = Array1_double(1, len(knots)), Array1_int(1, len(knots))
    for i, (k, m) in enumerate(zip(knots, mults), 1):
        K.SetValue(i, float(k))
        M.SetValue(i, int(m))
    if weights is None:
        return Geom_BSplineCurve(P, K, M, degree, False)
    W = Array1_double(1, len(weights))
    for i, w in enumerate(weights, 1):
        W.SetValue(i, float(w))
    return Geom_BSplineCurve(P, W, K, M, degree, False, True)


def occ_write_shape(shape, path, kind):
    """Write a shape with OCCT's own STEP or IGES writer and its default settings."""
    with _quiet():
        if kind == "step":
            w = STEPControl_Writer()
            w.Transfer(shape, STEPControl_AsIs)
            assert w.Write(str(path)).name == "IFSelect_RetDone"
        else:
            w = IGESControl_Writer("MM", 0)
            w.AddShape(shape)
            w.ComputeModel()
            assert w.Write(str(path))


def occ_write(geoms, path, kind):
    """Write curves with OCCT's own writers (several curves -> a compound of edges)."""
    builder = BRep_Builder()
    comp = TopoDS_Compound()
    builder.MakeCompound(comp)
    for g in geoms:
        builder.Add(comp, BRepBuilderAPI_MakeEdge(g).Edge())
    occ_write_shape(comp, path, kind)


def nonuniform_occ(degree, seed, dim3=True):
    rng = np.random.default_rng(seed)
    knots = np.r_[-1.5, np.sort(rng.uniform(-1.4, 6.0, 5)), 6.25]
    mults = [degree + 1, 1, 2, 1, 1, 1, degree + 1]
    n = sum(mults) - degree - 1
    poles = np.cumsum(rng.normal(size=(n, 3)), axis=0) * 5.0
    if not dim3:
        poles[:, 2] = 0.0
    return occ_bspline(poles, knots, mults, degree)


@pytest.mark.parametrize("kind,suffix", [("step", ".step"), ("iges", ".igs")])
@pytest.mark.parametrize("degree", [3, 5])
def test_opencascade_written_curves_import_identically(degree, kind, suffix, tmp_path):
    geoms = [nonuniform_occ(degree, 40 + degree), nonuniform_occ(degree, 50 + degree, dim3=False)]
    path = tmp_path / f"occ{suffix}"
    occ_write(geoms, path, kind)
    as_read = occ_curves(path, kind)
    for i, (original, read_by_occ) in enumerate(zip(geoms, as_read)):
        ours = read_curve(path, index=i)
        assert ours.degree == degree and ours.dimension == (3 if i == 0 else 2)
        a, b = ours.domain
        assert (a, b) == pytest.approx((original.FirstParameter(), original.LastParameter()), abs=1e-12)
        t = np.linspace(a, b, 1000)
        mine = pad3(ours.evaluate(t))
        # identical to OCCT's own evaluation of the same file ...
        assert np.abs(mine - occ_values(read_by_occ, t)).max() <= 1e-12 * ours.size()
        # ... and to the curve OCCT wrote, up to OCCT's default file precision
        assert np.abs(mine - occ_values(original, t)).max() <= 1e-8 * ours.size()


def test_rational_curve_is_refused(tmp_path):
    g = occ_bspline([(0, 0, 0), (1, 1, 0), (2, 0, 0), (3, 1, 0)], [0, 1], [4, 4], 3, weights=[1, 2, 1, 1])
    path = tmp_path / "rational.step"
    occ_write([g], path, "step")
    with pytest.raises(FormatError, match=r"rational\.step.*rational.*weights"):
        read_curve(path)


@pytest.mark.parametrize("suffix", [".step", ".igs"])
def test_index_out_of_range_and_no_name(paper_curve, suffix, tmp_path):
    path = write_curve(paper_curve, tmp_path / f"c{suffix}")
    with pytest.raises(FormatError, match="has 1 curve"):
        read_curve(path, index=1)
    with pytest.raises(FormatError, match="no curve named 'wing'"):
        read_curve(path, name="wing")


@pytest.mark.parametrize("suffix", [".step", ".igs"])
@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage", "binary", "no-curve"])
def test_bad_files_give_format_error_naming_the_file(paper_curve, suffix, damage, tmp_path, damage_file):
    good = write_curve(paper_curve, tmp_path / f"good{suffix}").read_bytes()
    bad = tmp_path / f"bad{suffix}"
    if not damage_file(bad, good, damage):  # "no-curve": a valid file holding only a point
        from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeVertex

        vertex = BRepBuilderAPI_MakeVertex(gp_Pnt(1, 2, 3)).Vertex()
        occ_write_shape(vertex, bad, "step" if suffix == ".step" else "iges")
    with pytest.raises(FormatError) as info:
        read_curve(bad)
    assert str(bad) in str(info.value)


def _name_curves(path, kind, names):
    """Give the curves of an OCCT-written file names, as other CAD systems do.

    STEP: the name attribute of each B_SPLINE_CURVE_WITH_KNOTS; IGES: the entity label
    (directory entry columns 57-64) of each entity 126.
    """
    text = path.read_text()
    if kind == "step":
        for n in names:
            text = text.replace("B_SPLINE_CURVE_WITH_KNOTS(''", f"B_SPLINE_CURVE_WITH_KNOTS('{n}'", 1)
    else:
        lines = text.split("\n")
        todo = list(names)
        for i, line in enumerate(lines):
            if len(line) >= 80 and line[72] == "D" and line[:8].strip() == "126" and int(line[73:80]) % 2 == 0:
                lines[i] = line[:56] + todo.pop(0).ljust(8) + line[64:]
                if not todo:
                    break
        text = "\n".join(lines)
    path.write_text(text)


@pytest.mark.parametrize("kind,suffix", [("step", ".step"), ("iges", ".igs")])
def test_curves_chosen_by_name(kind, suffix, tmp_path):
    geoms = [nonuniform_occ(5, 61), nonuniform_occ(3, 62)]
    path = tmp_path / f"named{suffix}"
    occ_write(geoms, path, kind)
    _name_curves(path, kind, ["FIRST", "SECOND"])
    for name, geom in zip(["FIRST", "SECOND"], geoms):
        ours = read_curve(path, name=name)
        assert ours.degree == geom.Degree()
        t = np.linspace(*ours.domain, 1000)
        assert np.abs(pad3(ours.evaluate(t)) - occ_values(geom, t)).max() <= 1e-8 * ours.size()
    with pytest.raises(FormatError, match=r"no curve named 'THIRD'.*FIRST.*SECOND"):
        read_curve(path, name="THIRD")


@pytest.mark.parametrize("suffix", [".step", ".igs"])
def test_c0_curve_comes_back_as_one_curve(suffix, tmp_path):
    rng = np.random.default_rng(15)
    knots = np.r_[np.zeros(6), 1.0, 2.0, 2.0, 2.0, 2.0, 2.0, 3.5, np.full(6, 5.0)]  # C0 at t = 2
    from fairspline import BSpline

    curve = BSpline(knots, rng.normal(size=(len(knots) - 6, 3)), 5)
    back = read_curve(write_curve(curve, tmp_path / f"c0{suffix}"))
    assert back.domain == curve.domain and len(back.knots) == len(curve.knots)
    with pytest.raises(FormatError, match="has 1 curve"):
        read_curve(tmp_path / f"c0{suffix}", index=1)
    t = np.linspace(*curve.domain, 1000)
    assert np.abs(back.evaluate(t) - curve.evaluate(t)).max() <= 1e-14 * curve.size()


@pytest.mark.parametrize("kind,suffix", [("step", ".step"), ("iges", ".igs")])
def test_lines_convert_exactly_and_circles_are_refused_as_rational(kind, suffix, tmp_path):
    from OCP.gp import gp_Ax2, gp_Circ, gp_Dir

    line = BRepBuilderAPI_MakeEdge(gp_Pnt(1, 2, 0), gp_Pnt(4, 6, 0)).Edge()
    circle = BRepBuilderAPI_MakeEdge(gp_Circ(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 2.0)).Edge()
    builder = BRep_Builder()
    comp = TopoDS_Compound()
    builder.MakeCompound(comp)
    builder.Add(comp, line)
    builder.Add(comp, circle)
    path = tmp_path / f"mixed{suffix}"
    occ_write_shape(comp, path, kind)
    seg = read_curve(path, index=0)
    assert seg.degree == 1
    np.testing.assert_allclose(seg.evaluate(np.array(seg.domain)), [[1, 2], [4, 6]], atol=1e-12)
    with pytest.raises(FormatError, match="rational"):
        read_curve(path, index=1)
