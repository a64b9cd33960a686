"""Rhino 3dm curves through ``rhino3dm`` (openNURBS).

openNURBS stores N + degree - 1 knots: the full knot vector without its first and last
value (which never influence the curve).  The writer therefore gives it
``curve.clamped().knots[1:-1]``, and the reader puts one copy of the end knots back, so the
domain and parameter are the curve's own.  Curves are written in dimension 3 (planar curves
with z = 0; Rhino has no 2D curve objects); on reading, all-zero z gives a planar curve.
Lines, polylines and poly-curves are read through ``ToNurbsCurve`` (exact); arcs and circles
become rational there and are refused.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_write_with
from ..bspline import BSpline
from ..errors import FormatError
from ._common import as_3d, choose, curve_from_cad, require
from ._files import reason

__all__ = ["write", "write_all", "read", "read_all", "to_rhino", "from_rhino", "ARCHIVE_VERSION"]

#: 3dm archive version written (0 means openNURBS's current version).
ARCHIVE_VERSION = 0


def to_rhino(curve: BSpline) -> Any:
    """``curve.clamped()`` as a non-rational ``rhino3dm.NurbsCurve`` of dimension 3."""
    r3 = require("rhino3dm", "3dm")
    c = curve.clamped()
    p = as_3d(c.control_points)
    nc = r3.NurbsCurve(3, False, c.degree + 1, len(p))
    for i, (x, y, z) in enumerate(p.tolist()):
        nc.Points[i] = r3.Point4d(x, y, z, 1.0)
    for i, k in enumerate(c.knots[1:-1].tolist()):
        nc.Knots[i] = k
    return nc


def from_rhino(nc: Any, *, path: Any = None, what: str = "3dm curve") -> BSpline:
    """Convert a ``rhino3dm.NurbsCurve`` to a :class:`BSpline` (refusing non-unit weights)."""
    n = len(nc.Points)
    pts = [nc.Points[i] for i in range(n)]
    # Point4d holds the homogeneous (w x, w y, w z, w) of a rational curve.
    hom = np.array([[q.X, q.Y, q.Z, q.W] for q in pts], dtype=float)
    weights = hom[:, 3] if nc.IsRational else None
    if weights is not None and np.all(np.abs(weights - 1.0) <= 1e-12):
        weights = None
    if weights is not None:
        return curve_from_cad([], [], 1, weights=weights, path=path, what=what)
    inner = np.array([nc.Knots[i] for i in range(len(nc.Knots))], dtype=float)
    knots = np.concatenate([inner[:1], inner, inner[-1:]])
    return curve_from_cad(knots, hom[:, :3], nc.Degree, path=path, what=what)


def write(curve: BSpline, path: str | os.PathLike, *, force: bool = False, name: str | None = None,
          units: str = "mm") -> Path:
    """Write ``curve`` as one curve object (object name ``name``) of a 3dm file in ``units``."""
    return _write_model([(curve, name)], path, force=force, units=units)


def write_all(curves: list[BSpline], path: str | os.PathLike, *, force: bool = False, units: str = "mm") -> Path:
    """Write ``curves`` as curve objects (unnamed) of one 3dm file, in order, each as :func:`write`
    writes one; :func:`read_all` reads them back in order."""
    return _write_model([(c, None) for c in curves], path, force=force, units=units)


def _write_model(named: list[tuple[BSpline, str | None]], path: str | os.PathLike, *, force: bool, units: str) -> Path:
    from .units import check_units, rhino_unit_system

    r3 = require("rhino3dm", "3dm")
    model = r3.File3dm()
    model.Settings.ModelUnitSystem = rhino_unit_system(check_units(units))
    for curve, name in named:
        attributes = r3.ObjectAttributes()
        if name is not None:
            attributes.Name = str(name)
        model.Objects.AddCurve(to_rhino(curve), attributes)

    def _save(tmp: str) -> None:
        if not model.Write(tmp, ARCHIVE_VERSION):
            raise FormatError("rhino3dm could not write the file", path=path)

    return atomic_write_with(path, _save, force=force)


def read(path: str | os.PathLike, *, index: int | None = None, name: str | None = None) -> BSpline:
    """The first (or ``index``-th, or the one named ``name``) curve object of a 3dm file."""
    items = _curve_objects(path)
    return _curve(choose(items, index, name, path=path, what="curve"), path)


def read_all(path: str | os.PathLike) -> list[BSpline]:
    """Every curve object of a 3dm file, in file order, from one read of the file."""
    items = _curve_objects(path)
    if not items:
        raise FormatError("file contains no curve", path=path)
    return [_curve(geom, path) for _, geom in items]


def _curve_objects(path: str | os.PathLike) -> list:
    r3 = require("rhino3dm", "3dm")
    try:
        model = r3.File3dm.Read(str(path))
    except Exception as exc:  # pragma: no cover - rhino3dm returns None rather than raising
        raise FormatError(f"is not a readable 3dm file ({reason(exc)})", path=path) from exc
    if model is None:
        raise FormatError("is not a readable 3dm file (openNURBS could not read it: malformed, truncated or not 3dm)",
                          path=path)
    items = []
    for obj in model.Objects:
        geom = obj.Geometry
        if isinstance(geom, r3.Curve):
            items.append((obj.Attributes.Name or None, geom))
    return items


def _curve(geom: Any, path: Any) -> BSpline:
    r3 = require("rhino3dm", "3dm")
    nc = geom if isinstance(geom, r3.NurbsCurve) else geom.ToNurbsCurve()
    if nc is None:  # pragma: no cover
        raise FormatError(f"{type(geom).__name__} could not be converted to a NURBS curve", path=path)
    return from_rhino(nc, path=path, what=f"3dm {type(geom).__name__}")
