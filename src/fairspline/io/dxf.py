"""DXF curves and points through ``ezdxf``.

A curve is written as a SPLINE entity of :meth:`BSpline.clamped` in its own degree, with the
full knot vector (DXF's convention: N + degree + 1 knot values, the curve's own knot values,
so the parameter domain is unchanged) and the PLANAR flag for planar curves (z = 0, normal
+z).  A closed curve -- one whose ends meet with equal derivatives up to degree - 1, such as
``interpolate(..., closed=True)`` gives -- also gets the CLOSED flag (code 70, bit 1), so CAD
systems treat it as a closed loop; its knots stay the clamped ones, exact, so the PERIODIC bit
(a periodic knot vector) is not set.  ezdxf writes each float with Python's shortest
round-trip repr, so the file is exact.

Reading takes SPLINE entities defined by control points (fit-point-only splines are refused:
their curve is whatever the reading CAD system interpolates); :func:`read_closed` tells which of
them carry the CLOSED flag.  Points come from POINT entities, LWPOLYLINE / POLYLINE vertices or
SPLINE fit points (:func:`read_points`).
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_write
from ..bspline import BSpline
from ..errors import FormatError
from ._common import as_3d, choose, curve_from_cad, require
from ._files import PointSet, reason

__all__ = ["write", "read", "read_all", "read_closed", "read_points", "write_all", "DXF_VERSION"]

#: DXF release written (SPLINE needs R2000 or later).
DXF_VERSION = "R2010"


def write(curve: BSpline, path: str | os.PathLike, *, force: bool = False, layer: str = "fairspline",
          units: str = "mm") -> Path:
    """Write ``curve`` as one SPLINE entity (exact clamped form) on ``layer``, declaring ``units``
    (``$INSUNITS``; ezdxf's own default would declare metres)."""
    return write_all([curve], path, force=force, layer=layer, units=units)


def write_all(curves: list[BSpline], path: str | os.PathLike, *, force: bool = False, layer: str = "fairspline",
              units: str = "mm") -> Path:
    """Write ``curves`` as SPLINE entities on ``layer``, in order, each as :func:`write` writes one;
    :func:`read_all` reads them back in order."""
    from .units import DXF_CODES, check_units

    ezdxf = require("ezdxf", "DXF")
    doc = ezdxf.new(DXF_VERSION)
    doc.units = DXF_CODES[check_units(units)]
    if layer not in doc.layers:
        doc.layers.add(layer)
    msp = doc.modelspace()
    for curve in curves:
        c = curve.clamped()
        spline = msp.add_open_spline(as_3d(c.control_points).tolist(), degree=c.degree, knots=c.knots.tolist(),
                                     dxfattribs={"layer": layer})
        if c.dimension == 2:
            spline.set_flag_state(spline.PLANAR, True)
            spline.dxf.extrusion = (0.0, 0.0, 1.0)
        if _is_closed(c):
            spline.closed = True

    # The document is formatted in memory, then written in one go: ezdxf's own saveas()
    # formats into the open file for seconds on a large curve, the window in which a killed
    # process leaves its temporary file behind.  (The bytes are those saveas() writes.)
    stream = io.StringIO()
    doc.write(stream)
    return atomic_write(path, doc.encode(stream.getvalue()), force=force)


def _load(path: str | os.PathLike) -> Any:
    ezdxf = require("ezdxf", "DXF")
    try:
        return ezdxf.readfile(str(path))
    except FormatError:
        raise
    except Exception as exc:  # ezdxf raises IOError, DXFStructureError, UnicodeError, ...
        raise FormatError(f"is not a readable DXF file ({reason(exc)})", path=path) from exc


def _spline_curve(spline: Any, path: Any) -> BSpline:
    what = f"SPLINE {spline.dxf.handle}"
    if spline.control_point_count() == 0:
        raise FormatError(
            f"{what} is defined by fit points only; read them with read_points and interpolate", path=path
        )
    weights = np.asarray(spline.weights, dtype=float) if len(spline.weights) else None
    return curve_from_cad(
        np.asarray(spline.knots, dtype=float),
        np.asarray(spline.control_points, dtype=float),
        int(spline.dxf.degree),
        weights=weights,
        path=path,
        what=what,
    )


def read(path: str | os.PathLike, *, index: int | None = None, name: str | None = None) -> BSpline:
    """The first (or ``index``-th, or first on layer ``name``) SPLINE of the modelspace."""
    doc = _load(path)
    try:
        splines = [(e.dxf.layer, e) for e in doc.modelspace() if e.dxftype() == "SPLINE"]
    except Exception as exc:  # pragma: no cover - a loaded document iterates
        raise FormatError(f"DXF modelspace could not be read ({exc})", path=path) from exc
    return _spline_curve(choose(splines, index, name, path=path, what="SPLINE curve"), path)


def read_all(path: str | os.PathLike) -> list[BSpline]:
    """Every SPLINE of the modelspace that has control points, in file order (fit-point-only
    SPLINEs are points: :func:`read_points`)."""
    doc = _load(path)
    splines = [e for e in doc.modelspace() if e.dxftype() == "SPLINE" and e.control_point_count() > 0]
    if not splines:
        raise FormatError("file contains no SPLINE curve", path=path)
    return [_spline_curve(e, path) for e in splines]


def read_closed(path: str | os.PathLike) -> list[bool]:
    """For every SPLINE that :func:`read_all` reads, in the same order: whether it carries the
    CLOSED flag."""
    doc = _load(path)
    return [bool(e.closed) for e in doc.modelspace() if e.dxftype() == "SPLINE" and e.control_point_count() > 0]


def _is_closed(curve: BSpline) -> bool:
    from .json_ import _is_closed as closed

    return closed(curve)


def _planar(p: np.ndarray) -> np.ndarray:
    return p[:, :2] if p.shape[1] == 3 and np.all(p[:, 2] == 0.0) else p


def read_points(path: str | os.PathLike) -> PointSet:
    """Points from POINT entities, polyline vertices or SPLINE fit points (see module doc)."""
    doc = _load(path)
    for e in doc.modelspace():
        kind = e.dxftype()
        if kind == "POINT":
            pts = [p.dxf.location for p in doc.modelspace() if p.dxftype() == "POINT"]
            arr, closed, source = np.asarray(pts, dtype=float), False, "POINT"
            break
        if kind == "LWPOLYLINE" and len(e) > 0:
            # LWPOLYLINE vertices are in the entity's OCS at its elevation; convert to WCS.
            ocs = e.ocs()
            elev = float(e.dxf.elevation)
            arr = np.asarray(list(ocs.points_to_wcs((x, y, elev) for x, y in e.get_points("xy"))), dtype=float)
            closed, source = bool(e.closed), "LWPOLYLINE"
            break
        if kind == "POLYLINE" and len(e) > 0 and (e.is_2d_polyline or e.is_3d_polyline):
            arr = np.asarray(list(e.points_in_wcs()), dtype=float)
            closed, source = bool(e.is_closed), "POLYLINE"
            break
        if kind == "SPLINE" and e.fit_point_count() > 0:
            arr, closed, source = np.asarray(e.fit_points, dtype=float), bool(e.closed), "SPLINE fit points"
            break
    else:
        raise FormatError("file contains no points (POINT entities, polylines or SPLINE fit points)", path=path)
    if arr.ndim != 2 or arr.shape[0] == 0 or not np.all(np.isfinite(arr)):
        raise FormatError(f"{source} coordinates must be finite numbers", path=path)
    return PointSet(_planar(arr), None, closed, {"source": "dxf", "entity": source})
