"""io.write_curves: several curves in one file, read back in order; the batch's outlines go through it.

The oracles below are the writers the batch report had of its own before it used write_curves
(condensed, verbatim in what they write): the new files must be the same, byte for byte where
the writer is deterministic (SVG; STEP but for its time stamp and OCCT's per-process counters) and entity for
entity where it is not (ezdxf gives every DXF new handles and GUIDs).
"""

from __future__ import annotations

import io as _io
import re

import numpy as np
import pytest

import fairspline as fs
from fairspline.errors import InvalidInputError
from fairspline.io import (
    CURVES_FORMATS,
    DEFAULT_SVG_TOLERANCE,
    as_3d,
    read_curve,
    read_curves,
    to_cubic_beziers,
    write_curve,
    write_curves,
)


def _curves() -> list:
    x = np.linspace(0.0, 1.0, 9)
    return [fs.interpolate(np.c_[x + i, 0.2 * np.sin(3 * x + i)]).curve for i in range(3)]


def _old_outline_svg(curves: list) -> str:
    pieces = [to_cubic_beziers(c, DEFAULT_SVG_TOLERANCE * max(c.size(), 1e-300))[:, :, :2] for c in curves]
    allp = np.concatenate([p.reshape(-1, 2) for p in pieces])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(np.linalg.norm(hi - lo) or 1.0)
    w, h = hi - lo + 2 * pad
    paths = []
    for p in pieces:
        d = [f"M {p[0, 0, 0]:.6g} {p[0, 0, 1]:.6g}"] + ["C " + " ".join(f"{x:.6g} {y:.6g}" for x, y in b[1:]) for b in p]
        paths.append(f'<path d="{" ".join(d)}" fill="none" stroke="black" stroke-width="1.5" vector-effect="non-scaling-stroke"/>')
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{lo[0] - pad:.6g} {-(hi[1] + pad):.6g} {w:.6g} {h:.6g}" '
            f'width="400" height="{400 * h / w:.0f}">\n<g transform="scale(1,-1)">\n' + "\n".join(paths) + "\n</g>\n</svg>\n")  # fmt: skip


def _old_step_bytes(curves: list) -> bytes:
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
    from OCP.Message import Message
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer
    from OCP.StepData import StepData_StepWriter
    from OCP.TopoDS import TopoDS_Compound

    from fairspline.io.occ import FLOAT_FORMAT, to_occ

    compound = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(compound)
    for c in curves:
        builder.Add(compound, BRepBuilderAPI_MakeEdge(to_occ(c)).Edge())
    messenger = Message.DefaultMessenger_s()
    printers = list(messenger.Printers())
    for pr in printers:
        messenger.RemovePrinter(pr)
    try:
        writer = STEPControl_Writer()
        writer.Transfer(compound, STEPControl_AsIs)
        ws = writer.WS()
        out = StepData_StepWriter(ws.Model())
        out.FloatWriter().SetFormat(FLOAT_FORMAT, True)
        out.SendModel(ws.Protocol())
        buf = _io.BytesIO()
        out.Print(buf)
    finally:
        for pr in printers:
            messenger.AddPrinter(pr)
    return buf.getvalue()


def _old_dxf(curves: list, path) -> None:
    import ezdxf

    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    for c in curves:
        k = c.clamped()
        msp.add_open_spline(as_3d(k.control_points), degree=k.degree, knots=list(k.knots))
    doc.saveas(path)


def _without_time_stamp(step: bytes) -> bytes:
    """The STEP text without what OCCT numbers per process or stamps per write: the header's
    time stamp, the translator's count of the models it made (product names) and the
    assembly usages' ids."""
    step = re.sub(rb"FILE_NAME\(.*?\);", b"FILE_NAME();", step, flags=re.S)
    step = re.sub(rb"(STEP translator [0-9.]+ )[0-9]+", rb"\1N", step)
    return re.sub(rb"(NEXT_ASSEMBLY_USAGE_OCCURRENCE\(')[0-9]+'", rb"\1N'", step)


def test_the_svg_drawing_is_the_batch_outline_byte_for_byte(tmp_path):
    curves = _curves()
    path = write_curves(curves, tmp_path / "o.svg")
    assert path.read_text(encoding="utf-8") == _old_outline_svg(curves)


def test_step_is_the_batch_outline_but_for_its_time_stamp_and_counters(tmp_path):
    pytest.importorskip("OCP")
    curves = _curves()
    new = write_curves(curves, tmp_path / "o.step").read_bytes()
    old = _old_step_bytes(curves)
    assert b"FILE_NAME(" in new and _without_time_stamp(new) == _without_time_stamp(old)


def test_dxf_has_the_batch_outline_splines(tmp_path):
    pytest.importorskip("ezdxf")
    curves = _curves()
    _old_dxf(curves, tmp_path / "old.dxf")
    write_curves(curves, tmp_path / "new.dxf")
    old, new = read_curves(tmp_path / "old.dxf"), read_curves(tmp_path / "new.dxf")
    assert len(old) == len(new) == len(curves)
    assert all(a.allclose(b, 1e-12) for a, b in zip(old, new))


@pytest.mark.parametrize("suffix", [".step", ".igs", ".dxf", ".3dm"])
def test_every_curve_comes_back_in_order_as_write_curve_writes_it(tmp_path, suffix):
    pytest.importorskip("OCP" if suffix in (".step", ".igs") else "ezdxf" if suffix == ".dxf" else "rhino3dm")
    curves = _curves()
    back = read_curves(write_curves(curves, tmp_path / f"many{suffix}", units="in"))
    assert len(back) == len(curves)
    assert all(a.allclose(c.clamped(), 1e-12) for a, c in zip(back, curves))
    one = read_curve(write_curve(curves[0], tmp_path / f"one{suffix}", units="in"))
    assert one.allclose(back[0], 0.0)


def test_write_curves_refuses_what_it_cannot_write(tmp_path):
    curves = _curves()
    assert "json" not in CURVES_FORMATS
    with pytest.raises(InvalidInputError, match="path must end in one of"):
        write_curves(curves, tmp_path / "many.json")
    with pytest.raises(InvalidInputError, match="curves must be a sequence of BSpline; got BSpline"):
        write_curves(curves[0], tmp_path / "one.svg")
    with pytest.raises(InvalidInputError, match="curves must hold at least one curve; got none"):
        write_curves([], tmp_path / "none.svg")
    with pytest.raises(InvalidInputError, match="curve must be a fairspline BSpline; got str"):
        write_curves([curves[0], "x"], tmp_path / "bad.svg")
    write_curves(curves, tmp_path / "o.svg")
    with pytest.raises(InvalidInputError, match="must not exist already"):
        write_curves(curves, tmp_path / "o.svg")
    assert write_curves(curves[:1], tmp_path / "o.svg", force=True).is_file()
