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
import math
import os

import numpy as np

from ..errors import FormatError, InvalidInputError
from ._files import PointSet, atomic_write

__all__ = ["read_points_csv", "write_points_csv", "parse_points_csv", "format_points_csv"]

_HEADERS = {
    ("x", "y"): (2, False),
    ("x", "y", "dx", "dy"): (2, True),
    ("x", "y", "z"): (3, False),
    ("x", "y", "z", "dx", "dy", "dz"): (3, True),
}


def parse_points_csv(text: str, *, path: str | os.PathLike | None = None) -> PointSet:
    """Parse CSV text into a :class:`~fairspline.io.PointSet` (see the module notes).

    Examples
    --------
    >>> ps = parse_points_csv("x,y,dx,dy\\n0,0,1,0\\n1,1,,\\n2,0,1,-1\\n")
    >>> ps.points.tolist(), sorted(ps.gradient_dict)
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [0, 2])
    """
    closed = False
    header: tuple[str, ...] | None = None
    rows: list[list[float | None]] = []
    dim, with_grad = 2, False
    for lineno, raw in enumerate(io.StringIO(text), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            if "closed=true" in line.replace(" ", "").lower():
                closed = True
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None:
            header = tuple(c.lower() for c in cells)
            if header not in _HEADERS:
                raise FormatError(
                    f"header must be one of 'x,y', 'x,y,dx,dy', 'x,y,z', 'x,y,z,dx,dy,dz'; got {line!r} at line {lineno}",
                    path=path,
                    field="header",
                )
            dim, with_grad = _HEADERS[header]
            continue
        if len(cells) != len(header):
            raise FormatError(
                f"line {lineno} must have {len(header)} cells like the header; got {len(cells)}", path=path, field=f"line {lineno}"
            )
        row: list[float | None] = []
        for j, cell in enumerate(cells):
            name = header[j]
            if cell == "" and j >= dim:
                row.append(None)
                continue
            try:
                v = float(cell)
            except ValueError:
                raise FormatError(f"{name} must be a number; got {cell!r} at line {lineno}", path=path, field=name) from None
            if not math.isfinite(v):
                raise FormatError(f"{name} must be finite; got {cell!r} at line {lineno}", path=path, field=name)
            row.append(v)
        if with_grad:
            g = row[dim:]
            if any(c is None for c in g) and not all(c is None for c in g):
                raise FormatError(
                    f"gradient cells must be all given or all empty; got {cells[dim:]} at line {lineno}", path=path, field="gradient"
                )
        rows.append(row)
    if header is None:
        raise FormatError("file must start with a header 'x,y' or 'x,y,dx,dy'; got no header", path=path, field="header")
    if not rows:
        raise FormatError("file must contain at least one point; got only the header", path=path, field="points")
    pts = np.array([r[:dim] for r in rows], dtype=float)
    gradients: list | None = None
    if with_grad:
        gradients = [None if r[dim] is None else np.array(r[dim:], dtype=float) for r in rows]
        if all(g is None for g in gradients):
            gradients = None
    return PointSet(points=pts, gradients=gradients, closed=closed, meta={})


def read_points_csv(path: str | os.PathLike) -> PointSet:
    """Read a CSV points file (header ``x,y[,dx,dy]``)."""
    try:
        with open(path, encoding="utf-8-sig") as fh:
            text = fh.read()
    except UnicodeDecodeError as exc:
        raise FormatError(f"file must be UTF-8 text; got undecodable byte at offset {exc.start}", path=path) from exc
    return parse_points_csv(text, path=path)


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
    if grads is not None and any(g is not None for g in grads):
        lines.append(",".join(names + ["d" + n for n in names]))
        for p, g in zip(pts, grads):
            tail = [""] * dim if g is None else [repr(float(v)) for v in np.asarray(g, dtype=float)]
            lines.append(",".join([repr(float(v)) for v in p] + tail))
    else:
        lines.append(",".join(names))
        lines.extend(",".join(repr(float(v)) for v in p) for p in pts)
    return "\n".join(lines) + "\n"


def write_points_csv(pointset: PointSet, path: str | os.PathLike, *, force: bool = False) -> None:
    """Write a point set as CSV, atomically (no overwrite without ``force``)."""
    atomic_write(path, format_points_csv(pointset), force=force)
