"""Point sets as CSV: a header ``x,y`` or ``x,y,dx,dy`` (3D: ``x,y,z[,dx,dy,dz]``).

One point per row.  With gradient columns, a row whose gradient cells are all empty has no
gradient (so four-gradient inputs are one file).  Lines starting with ``#`` are comments; a
comment containing ``closed=true`` marks a closed point sequence (the writer emits it).

Example file::

    x,y,dx,dy
    0,0,1,0
    1,0.2,,
    2,0.9,,
    3,2,0.5,1
"""

from __future__ import annotations

import io
import json
import math
import os
import re

import numpy as np

from .._files import atomic_write
from ..errors import FormatError, InvalidInputError
from ._files import PointSet, read_text
from ._files import shown as _shown

# A number as a CSV holds it: decimal digits (ASCII only) with an optional sign, point and
# exponent.  Python's float() also takes "1_000", "٣" (any Unicode digit), "1e5 " and so on,
# which spreadsheets and other CSV readers refuse; so do we.
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?", re.ASCII)
# NaN and infinity spelled out: parsed so that the caller refuses them as not finite
_NONFINITE = re.compile(r"[+-]?(?:nan|inf|infinity)", re.ASCII | re.IGNORECASE)


def decimal_number(text: str) -> float:
    """The value of a number in decimal or exponent form (``-12``, ``0.5``, ``.5``, ``1.5e-3``);
    ``nan``/``inf`` spellings give their (non-finite) value for the caller to refuse.

    Raises ValueError for anything else (``1_000``, ``0x10``, non-ASCII digits, ``1d5``).

    >>> decimal_number("-1.5E+2"), decimal_number(" 7 ")
    (-150.0, 7.0)
    """
    text = text.strip()
    if _DECIMAL.fullmatch(text) is None and _NONFINITE.fullmatch(text) is None:
        raise ValueError(f"not a decimal number: {text!r}")
    return float(text)


# an empty cell: a comma followed by another comma or the end of the line
_EMPTY_CELL = re.compile(r",(?=,|$)", re.MULTILINE)

__all__ = ["read_points_csv", "write_points_csv", "parse_points_csv", "format_points_csv"]

_HEADERS = {
    ("x", "y"): (2, False),
    ("x", "y", "dx", "dy"): (2, True),
    ("x", "y", "z"): (3, False),
    ("x", "y", "z", "dx", "dy", "dz"): (3, True),
}


def _fast_parse(text: str) -> PointSet | None:
    """The common case at C speed: a header line, then numeric rows whose gradient cells are
    all given or all empty (no comments or blank lines).  None when anything else is found, so
    that the line-by-line parser gives the precise error or handles the rest."""
    head, sep, body = text.lstrip("\ufeff").partition("\n")
    header = tuple(c.strip().lower() for c in head.split(","))
    if not sep or header not in _HEADERS or "#" in body:
        return None
    dim, with_grad = _HEADERS[header]
    body = body.replace("\r", "").strip()
    low = body.lower()
    if not body or "\n\n" in body or "nan" in low or "inf" in low:
        return None
    if with_grad:
        body = _EMPTY_CELL.sub(",nan", body)  # empty gradient cells -> NaN, checked below
    try:
        arr = np.loadtxt(io.StringIO(body), delimiter=",", dtype=float, ndmin=2)
    except ValueError:
        return None
    if arr.shape[1] != len(header) or not np.all(np.isfinite(arr[:, :dim])):
        return None
    pts = arr[:, :dim].copy()
    if not with_grad:
        return PointSet(points=pts, gradients=None, closed=False, meta={})
    g = arr[:, dim:]
    missing = np.isnan(g)
    if np.any(missing.any(axis=1) != missing.all(axis=1)):
        return None  # a half-given gradient: let the slow parser name the line
    given = [None if m else row for m, row in zip(missing[:, 0].tolist(), g.copy())]
    gradients = None if all(x is None for x in given) else given
    return PointSet(points=pts, gradients=gradients, closed=False, meta={})


def parse_points_csv(text: str, *, path: str | os.PathLike | None = None) -> PointSet:
    """Parse CSV text into a :class:`~fairspline.io.PointSet` (see the module notes).

    Examples
    --------
    >>> ps = parse_points_csv("x,y,dx,dy\\n0,0,1,0\\n1,1,,\\n2,0,1,-1\\n")
    >>> ps.points.tolist(), sorted(ps.gradient_dict)
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [0, 2])
    """
    fast = _fast_parse(text)
    if fast is not None:
        return fast
    # line by line: comments, blank lines, half-given gradients, and the precise error
    closed = False
    header: tuple[str, ...] | None = None
    rows: list[list[float | None]] = []
    for lineno, raw in enumerate(io.StringIO(text), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            closed = closed or "closed=true" in line.replace(" ", "").lower()
        elif header is None:
            header = _header(line, lineno, path)
        else:
            rows.append(_row(line, lineno, header, path))
    return _point_set(header, rows, closed, path)


def _header(line: str, lineno: int, path: object) -> tuple[str, ...]:
    """The column names of the header line; FormatError unless they are one of :data:`_HEADERS`."""
    header = tuple(c.strip().lower() for c in line.split(","))
    if header not in _HEADERS:
        raise FormatError(
            f"header must be one of 'x,y', 'x,y,dx,dy', 'x,y,z', 'x,y,z,dx,dy,dz'; got {_shown(line)} at line {lineno}",
            path=path,
            field="header",
        )
    return header


def _row(line: str, lineno: int, header: tuple[str, ...], path: object) -> list[float | None]:
    """One data line's numbers (None for an empty gradient cell), checked against ``header``."""
    dim, with_grad = _HEADERS[header]
    cells = [c.strip() for c in line.split(",")]
    if len(cells) != len(header):
        raise FormatError(
            f"line {lineno} must have {len(header)} cells like the header; got {len(cells)}", path=path, field=f"line {lineno}"
        )
    row = [None if cell == "" and j >= dim else _number(cell, header[j], lineno, path) for j, cell in enumerate(cells)]
    if with_grad:
        g = row[dim:]
        if any(c is None for c in g) and not all(c is None for c in g):
            raise FormatError(
                f"gradient cells must be all given or all empty; got {_shown(str(cells[dim:]))} at line {lineno}", path=path, field="gradient"
            )
    return row


def _number(cell: str, name: str, lineno: int, path: object) -> float:
    try:
        v = decimal_number(cell)
    except ValueError:
        raise FormatError(f"{name} must be a number; got {_shown(cell)} at line {lineno}", path=path, field=name) from None
    if not math.isfinite(v):
        raise FormatError(f"{name} must be finite; got {_shown(cell)} at line {lineno}", path=path, field=name)
    return v


def _point_set(header: tuple[str, ...] | None, rows: list[list[float | None]], closed: bool, path: object) -> PointSet:
    """The PointSet of the parsed rows; FormatError for a file without header or without points."""
    if header is None:
        raise FormatError("file must start with a header 'x,y' or 'x,y,dx,dy'; got no header", path=path, field="header")
    if not rows:
        raise FormatError("file must contain at least one point; got only the header", path=path, field="points")
    dim, with_grad = _HEADERS[header]
    pts = np.array([r[:dim] for r in rows], dtype=float)
    gradients: list | None = None
    if with_grad:
        gradients = [None if r[dim] is None else np.array(r[dim:], dtype=float) for r in rows]
        if all(g is None for g in gradients):
            gradients = None
    return PointSet(points=pts, gradients=gradients, closed=closed, meta={})


def read_points_csv(path: str | os.PathLike) -> PointSet:
    """Read a CSV points file (header ``x,y[,dx,dy]``)."""
    return parse_points_csv(read_text(path, encoding="utf-8-sig"), path=path)


def format_points_csv(pointset: PointSet) -> str:
    """CSV text of a point set: gradient columns only when some point has a gradient."""
    if not isinstance(pointset, PointSet):
        raise InvalidInputError(f"pointset must be a fairspline.io.PointSet; got {type(pointset).__name__}")
    pts = np.asarray(pointset.points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3) or not np.all(np.isfinite(pts)):
        raise InvalidInputError(f"points must be a finite array of shape (m, 2) or (m, 3); got shape {pts.shape}")
    dim = pts.shape[1]
    names = ["x", "y", "z"][:dim]
    grads = pointset.gradients
    lines = []
    if pointset.closed:
        lines.append("# fairspline.points closed=true")
    # rows through the C JSON encoder (float repr, exact round trip), reshaped into CSV;
    # a missing gradient is NaN there and becomes empty cells
    if grads is not None and any(g is not None for g in grads):
        if len(grads) != len(pts):
            raise InvalidInputError(f"gradients must have one entry per point ({len(pts)}); got {len(grads)}")
        g = np.array([np.full(dim, np.nan) if v is None else np.asarray(v, dtype=float) for v in grads], dtype=float)
        if g.shape != pts.shape or not np.all(np.isfinite(g) | np.isnan(g).all(axis=1, keepdims=True)):
            raise InvalidInputError(f"gradients must be finite vectors of dimension {dim} or None; got shape {g.shape}")
        lines.append(",".join(names + ["d" + n for n in names]))
        rows = np.c_[pts, g]
    else:
        lines.append(",".join(names))
        rows = pts
    body = json.dumps(rows.tolist(), allow_nan=True)[2:-2].replace("], [", "\n").replace(", ", ",").replace("NaN", "")
    lines.append(body)
    return "\n".join(lines) + "\n"


def write_points_csv(pointset: PointSet, path: str | os.PathLike, *, force: bool = False) -> None:
    """Write a point set as CSV, atomically (no overwrite without ``force``)."""
    atomic_write(path, format_points_csv(pointset), force=force)
