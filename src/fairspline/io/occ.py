"""STEP and IGES through OpenCASCADE (``cadquery-ocp``): exact B-spline curves both ways.

Writing builds a ``Geom_BSplineCurve`` from :meth:`BSpline.clamped` (OCCT's convention:
distinct knots + multiplicities), wraps it in an edge and lets OCCT translate it --
``STEPControl_Writer`` to ``B_SPLINE_CURVE_WITH_KNOTS``, ``IGESControl_Writer`` to entity 126.
The translated model is then serialized by OCCT's own file writers
(``StepData_StepWriter`` / ``IGESData_IGESWriter``) with the float format widened to
``%.15E`` (16 significant digits).  OCCT's defaults keep 13 significant digits in STEP
(``%.12E``, or 12 decimals between 0.1 and 1000) and 10 in IGES (``%.9E`` / 9 decimals), see
SPEC.md §10; ``%.15E`` is the widest format that fits the writers' 24-character buffer.

Reading uses ``STEPControl_Reader`` / ``IGESControl_Reader``, walks the edges of the result
and converts each edge's 3D curve (a ``Geom_BSplineCurve``, possibly trimmed or periodic) back;
lengths come in the unit the file declares (``xstep.cascade.unit`` is set to it meanwhile, so
OCCT does not convert them; see :mod:`fairspline.io.units`).  For IGES, ``read.iges.bspline.continuity``
is set to 0 while reading, so a curve with C0 knots stays one curve (OCCT's default splits it).
"""

from __future__ import annotations

import io
import os
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from .._files import atomic_write
from ..bspline import BSpline
from ..errors import FormatError
from ._common import as_3d, choose, curve_from_cad, require
from ._files import reason

__all__ = ["to_occ", "from_occ", "write_step", "read_step", "write_iges", "read_iges", "read_all_step", "read_all_iges",
           "write_all_step", "write_all_iges", "FLOAT_FORMAT"]

#: printf format of every real OCCT writes for us: 16 significant digits, always with a
#: decimal point and exponent.  Longer formats overflow OCCT's 24-byte conversion buffer.
FLOAT_FORMAT = "%.15E"


def _ocp(fmt: str) -> Any:
    return require("OCP", fmt)


@contextmanager
def _quiet() -> Iterator[None]:
    """Detach OCCT's console printers meanwhile (the library never prints; errors are raised)."""
    from OCP.Message import Message

    messenger = Message.DefaultMessenger_s()
    printers = list(messenger.Printers())
    for p in printers:
        messenger.RemovePrinter(p)
    try:
        yield
    finally:
        for p in printers:
            messenger.AddPrinter(p)


@contextmanager
def _static_int(name: str, value: int, *, enabled: bool = True) -> Iterator[None]:
    """Set an OCCT ``Interface_Static`` integer parameter meanwhile, then restore it.

    Used for ``read.iges.bspline.continuity``: its default 1 makes OCCT split IGES B-splines
    at every C0 knot into separate edges, so one curve would come back as several.
    """
    if not enabled:
        yield
        return
    from OCP.Interface import Interface_Static

    old = Interface_Static.IVal_s(name)
    Interface_Static.SetIVal_s(name, value)
    try:
        yield
    finally:
        Interface_Static.SetIVal_s(name, old)


@contextmanager
def _static_str(pairs: dict[str, str]) -> Iterator[None]:
    """Set OCCT ``Interface_Static`` string parameters meanwhile, then restore them."""
    from OCP.Interface import Interface_Static

    old = {name: Interface_Static.CVal_s(name) for name in pairs}
    for name, value in pairs.items():
        Interface_Static.SetCVal_s(name, value)
    try:
        yield
    finally:
        for name, value in old.items():
            if value:
                Interface_Static.SetCVal_s(name, value)


def to_occ(curve: BSpline) -> Any:
    """``curve.clamped()`` as an OCCT ``Geom_BSplineCurve`` (3D; planar curves get z = 0).

    The knot values are kept, so OCCT's parameter is the curve's own parameter ``t``.
    """
    _ocp("step/iges")
    from OCP.Geom import Geom_BSplineCurve
    from OCP.gp import gp_Pnt
    from OCP.OCP.collections import Array1_double, Array1_gp_Pnt, Array1_int

    c = curve.clamped()
    p = as_3d(c.control_points)
    values, counts = np.unique(c.knots, return_counts=True)
    poles = Array1_gp_Pnt(1, len(p))
    for i, (x, y, z) in enumerate(p.tolist(), start=1):
        poles.SetValue(i, gp_Pnt(x, y, z))
    knots = Array1_double(1, len(values))
    mults = Array1_int(1, len(values))
    for i, (v, m) in enumerate(zip(values.tolist(), counts.tolist()), start=1):
        knots.SetValue(i, v)
        mults.SetValue(i, int(m))
    return Geom_BSplineCurve(poles, knots, mults, c.degree, False)


def from_occ(geom: Any, *, path: Any = None, first: float | None = None, last: float | None = None) -> BSpline:
    """Convert an OCCT ``Geom_BSplineCurve`` (or a trimmed one) to a :class:`BSpline`.

    Periodic curves are made non-periodic (exactly, by OCCT); an edge range narrower than
    the curve's domain is cut out exactly with ``Segment``.
    """
    from OCP.Geom import Geom_BSplineCurve, Geom_TrimmedCurve

    if isinstance(geom, Geom_TrimmedCurve):
        first = geom.FirstParameter() if first is None else first
        last = geom.LastParameter() if last is None else last
        geom = geom.BasisCurve()
    if geom is not None and not isinstance(geom, Geom_BSplineCurve) and first is not None and last is not None:
        # Lines and Bézier curves convert exactly (polynomial); conics become rational and are
        # refused below.  OCCT converts only bounded curves, hence the trim to the edge range.
        from OCP.GeomConvert import GeomConvert

        kind = geom.DynamicType().Name()
        try:
            geom = GeomConvert.CurveToBSplineCurve_s(Geom_TrimmedCurve(geom, first, last))
        except Exception as exc:
            raise FormatError(
                f"curve must be a B-spline curve; got an OCCT {kind} that does not convert", path=path
            ) from exc
        if geom.IsRational():
            raise FormatError(
                f"curve is an OCCT {kind}, which is rational as a B-spline (non-unit weights); only "
                "non-rational B-splines can be read",
                path=path,
                field="weights",
            )
    if not isinstance(geom, Geom_BSplineCurve):
        kind = geom.DynamicType().Name() if geom is not None else "nothing"
        raise FormatError(f"curve must be a B-spline curve; got an OCCT {kind}", path=path)
    b = Geom_BSplineCurve.DownCast(geom.Copy()) if hasattr(Geom_BSplineCurve, "DownCast") else geom.Copy()
    if b.IsPeriodic():
        b.SetNotPeriodic()
    if first is not None and last is not None:
        a0, b0 = b.FirstParameter(), b.LastParameter()
        tol = 1e-12 * max(1.0, abs(b0 - a0))
        if first > a0 + tol or last < b0 - tol:
            b.Segment(max(first, a0), min(last, b0))
    n = b.NbPoles()
    poles = np.array([[q.X(), q.Y(), q.Z()] for q in (b.Pole(i) for i in range(1, n + 1))])
    ks = b.KnotSequence()
    knots = np.array([ks.Value(i) for i in range(ks.Lower(), ks.Upper() + 1)])
    weights = np.array([b.Weight(i) for i in range(1, n + 1)]) if b.IsRational() else None
    return curve_from_cad(knots, poles, b.Degree(), weights=weights, path=path, what="B-spline curve")


def _edge(curve: BSpline) -> Any:
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge

    maker = BRepBuilderAPI_MakeEdge(to_occ(curve))
    if not maker.IsDone():  # pragma: no cover - a valid B-spline always makes an edge
        raise FormatError("OpenCASCADE could not build an edge from the curve")
    return maker.Edge()


def _stream_bytes(printer: Any) -> bytes:
    buf = io.BytesIO()
    if not printer.Print(buf):  # pragma: no cover
        raise FormatError("OpenCASCADE could not serialize the model")
    return buf.getvalue()


def write_step(curve: BSpline, path: str | os.PathLike, *, force: bool = False, units: str = "mm") -> Path:
    """Write ``curve`` as a STEP (AP214) ``B_SPLINE_CURVE_WITH_KNOTS`` edge, 16 digits, declaring ``units``."""
    _ocp("step")
    return _write_step_shape(_edge(curve), path, force=force, units=units)


def write_all_step(curves: list[BSpline], path: str | os.PathLike, *, force: bool = False, units: str = "mm") -> Path:
    """Write ``curves`` as the edges of one compound in a STEP (AP214) file, as :func:`write_step`
    writes one; :func:`read_all_step` reads them back in order."""
    _ocp("step")
    from OCP.BRep import BRep_Builder
    from OCP.TopoDS import TopoDS_Compound

    compound = TopoDS_Compound()
    builder = BRep_Builder()
    builder.MakeCompound(compound)
    for c in curves:
        builder.Add(compound, _edge(c))
    return _write_step_shape(compound, path, force=force, units=units)


def _write_step_shape(shape: Any, path: str | os.PathLike, *, force: bool, units: str) -> Path:
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.STEPControl import STEPControl_AsIs, STEPControl_Writer
    from OCP.StepData import StepData_StepWriter

    from .units import OCC_UNITS, check_units

    unit = OCC_UNITS[check_units(units)]
    with _quiet():
        writer = STEPControl_Writer()  # (initializes the parameters set next)
        with _static_str({"write.step.unit": unit, "xstep.cascade.unit": unit}):
            status = writer.Transfer(shape, STEPControl_AsIs)
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:  # pragma: no cover
            raise FormatError(f"OpenCASCADE could not translate the curve to STEP ({status})", path=path)
        ws = writer.WS()
        out = StepData_StepWriter(ws.Model())
        out.FloatWriter().SetFormat(FLOAT_FORMAT, True)
        out.SendModel(ws.Protocol())
        data = _stream_bytes(out)
    return atomic_write(path, data, force=force)


def write_iges(curve: BSpline, path: str | os.PathLike, *, force: bool = False, units: str = "mm") -> Path:
    """Write ``curve`` as an IGES entity 126 (rational B-spline curve, weights 1), 16 digits, in ``units``."""
    return write_all_iges([curve], path, force=force, units=units)


def write_all_iges(curves: list[BSpline], path: str | os.PathLike, *, force: bool = False, units: str = "mm") -> Path:
    """Write ``curves`` as IGES entities 126 in one file, as :func:`write_iges` writes one;
    :func:`read_all_iges` reads them back in order."""
    _ocp("iges")
    from OCP.IGESControl import IGESControl_Writer
    from OCP.IGESData import IGESData_IGESWriter
    from OCP.IGESSelect import IGESSelect_WorkLibrary

    from .units import OCC_UNITS, check_units

    unit = OCC_UNITS[check_units(units)]
    with _quiet():
        IGESControl_Writer("MM", 0)  # (initializes the parameters set next)
        with _static_str({"xstep.cascade.unit": unit}):
            writer = IGESControl_Writer(unit, 0)
            for c in curves:
                if not writer.AddShape(_edge(c)):  # pragma: no cover
                    raise FormatError("OpenCASCADE could not translate the curve to IGES", path=path)
            writer.ComputeModel()
        out = IGESData_IGESWriter(writer.Model())
        # OCCT's default is Interface_FloatWriter(9): about 10 significant digits (SPEC §10).
        out.FloatWriter().SetFormat(FLOAT_FORMAT, True)
        out.SendModel(IGESSelect_WorkLibrary.DefineProtocol_s())
        data = _stream_bytes(out)
    return atomic_write(path, data, force=force)


def _entity_names(transfer_reader: Any, shape: Any) -> tuple[str, ...]:
    """Names the file gives the entity an edge came from: STEP ``name``; IGES label / name.

    A STEP trimmed curve is searched down to its basis curve, which often carries the name.
    """
    ent = None
    for mode in (1, -1):  # 1: the shape is a transfer result itself; -1: search sub-results too
        try:
            ent = transfer_reader.EntityFromShapeResult(shape, mode)
        except Exception:  # pragma: no cover - OCCT may refuse for odd shapes
            ent = None
        if ent is not None:
            break
    names: list[str] = []
    for _ in range(4):
        if ent is None:
            break
        for getter in ("Name", "ShortLabel", "NameValue"):
            fn = getattr(ent, getter, None)
            if fn is None:
                continue
            try:
                value = fn()
                text = value.ToCString() if value is not None and hasattr(value, "ToCString") else None
            except Exception:  # noqa: BLE001 - a null handle or an unset field
                continue
            if text and str(text).strip():
                names.append(str(text).strip())
        basis = getattr(ent, "BasisCurve", None)
        ent = basis() if basis is not None else None
    return tuple(dict.fromkeys(names))


def _read(path: str | os.PathLike, reader_cls: Any, kind: str, index: int | None, name: str | None,
          every: bool = False) -> Any:
    from OCP.BRep import BRep_Tool
    from OCP.IFSelect import IFSelect_ReturnStatus
    from OCP.TopAbs import TopAbs_EDGE
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopoDS import TopoDS

    from ._cadcheck import check_iges, check_step

    with _quiet():
        reader = reader_cls()
        try:
            status = reader.ReadFile(str(path))
        except Exception as exc:  # OCCT raises Standard_Failure subclasses on garbage
            raise FormatError(f"is not a readable {kind} file ({reason(exc)})", path=path) from exc
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise FormatError(f"is not a readable {kind} file (OpenCASCADE: {status.name})", path=path)
        from .units import OCC_UNITS, declared_units

        unit = OCC_UNITS.get(declared_units(path) or "mm", "MM")
        try:
            # (set after ReadFile, which re-initializes the IGES parameters)
            with _static_int("read.iges.bspline.continuity", 0, enabled=kind == "IGES"), \
                    _static_str({"xstep.cascade.unit": unit}):
                reader.TransferRoots()
            shape = reader.OneShape()
        except Exception as exc:
            raise FormatError(
                f"{kind} content could not be translated ({reason(exc)})", path=path
            ) from exc
        tr = reader.WS().TransferReader()
        items: list[tuple[tuple[str, ...], tuple]] = []
        if shape is not None and not shape.IsNull():
            explorer = TopExp_Explorer(shape, TopAbs_EDGE)
            while explorer.More():
                edge = TopoDS.Edge(explorer.Current())
                explorer.Next()
                if BRep_Tool.Degenerated_s(edge):
                    continue
                names = _entity_names(tr, edge) if name is not None else ()
                items.append((names, (edge,)))
    # OCCT is lenient: check the file's B-spline entities ourselves (after OCCT has read
    # it, so a file that crashes OCCT still says so) and compare OCCT's curves with them.
    data = Path(path).read_bytes()
    declared = (check_step if kind == "STEP" else check_iges)(data, path)
    shapes = {(d.degree, len(d.poles)) for d in declared}
    if every:  # every edge's curve, from this one read of the file
        if not items:
            raise FormatError("file contains no curve", path=path)
        return [_edge_curve(edge, kind, path, shapes) for _, (edge,) in items]
    (edge,) = choose(items, index, name, path=path, what="curve")
    return _edge_curve(edge, kind, path, shapes)


def _agrees(geom: Any, kind: str, path: Any, shapes: set[tuple[int, int]]) -> None:
    """Refuse an OCCT B-spline whose degree and pole count no entity of the file declares."""
    from OCP.Geom import Geom_BSplineCurve, Geom_TrimmedCurve

    basis = geom.BasisCurve() if isinstance(geom, Geom_TrimmedCurve) else geom
    if not shapes or not isinstance(basis, Geom_BSplineCurve) or basis.IsPeriodic():
        return
    got = (basis.Degree(), basis.NbPoles())
    if got not in shapes:
        want = " or ".join(f"degree {d} with {n} control points" for d, n in sorted(shapes))
        raise FormatError(
            f"{kind} curve must agree with the file's B-spline entity ({want}); OpenCASCADE gave "
            f"degree {got[0]} with {got[1]} control points",
            path=path,
        )


def _edge_curve(edge: Any, kind: str, path: Any, shapes: set[tuple[int, int]] | None = None) -> BSpline:
    from OCP.BRep import BRep_Tool
    from OCP.BRepAdaptor import BRepAdaptor_Curve

    geom = BRep_Tool.Curve_s(edge, 0.0, 0.0)
    if geom is None:
        raise FormatError(f"{kind} edge has no 3D curve", path=path)
    _agrees(geom, kind, path, shapes or set())
    adaptor = BRepAdaptor_Curve(edge)
    first, last = adaptor.FirstParameter(), adaptor.LastParameter()
    loc = edge.Location()
    if not loc.IsIdentity():
        geom = geom.Transformed(loc.Transformation())
    return from_occ(geom, path=path, first=first, last=last)


def read_step(path: str | os.PathLike, *, index: int | None = None, name: str | None = None) -> BSpline:
    """The first (or chosen) B-spline curve of a STEP file, as OCCT reads it."""
    _ocp("step")
    from OCP.STEPControl import STEPControl_Reader

    return _read(path, STEPControl_Reader, "STEP", index, name)


def read_iges(path: str | os.PathLike, *, index: int | None = None, name: str | None = None) -> BSpline:
    """The first (or chosen) B-spline curve of an IGES file, as OCCT reads it."""
    _ocp("iges")
    from OCP.IGESControl import IGESControl_Reader

    return _read(path, IGESControl_Reader, "IGES", index, name)


def read_all_step(path: str | os.PathLike) -> list[BSpline]:
    """Every B-spline curve of a STEP file, in file order, from one read of the file."""
    _ocp("step")
    from OCP.STEPControl import STEPControl_Reader

    return _read(path, STEPControl_Reader, "STEP", None, None, every=True)


def read_all_iges(path: str | os.PathLike) -> list[BSpline]:
    """Every B-spline curve of an IGES file, in file order, from one read of the file."""
    _ocp("iges")
    from OCP.IGESControl import IGESControl_Reader

    return _read(path, IGESControl_Reader, "IGES", None, None, every=True)
