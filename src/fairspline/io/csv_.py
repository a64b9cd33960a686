"""Point sets as CSV: a header ``x,y`` or ``x,y,dx,dy`` (3D: ``x,y,z[,dx,dy,dz]``), or none.

One point per row.  With gradient columns, a row whose gradient cells are all empty has no
gradient (so four-gradient inputs are one file).  Lines starting with ``#`` are comments; a
comment containing ``closed=true`` marks a closed point sequence, one containing
``parametrization=uniform`` (or ``chord``, ``centripetal``) names the knot spacing the
gradients are dR/dt for (:attr:`PointSet.parametrization`); the writer emits both.

Example file::

    x,y,dx,dy
    0,0,1,0
    1,0.2,,
    2,0.9,,
    3,2,0.5,1

Ordinary CSV files as spreadsheets write them are read too, through the standard library's
:mod:`csv` module with its dialect sniffer (:class:`csv.Sniffer`):

- the delimiter is a comma, a semicolon, a tab or ``|`` (:data:`DELIMITERS`); cells may be
  quoted (``"x","y"`` and ``"0.5"``);
- header names are matched whatever their case and with a units suffix in parentheses or
  brackets (``"X (mm)"``, ``y [in]``); the coordinate columns must share one unit (it is not
  converted); columns other than x, y, z, dx, dy, dz (a label, say) are ignored, and the
  columns may come in any order;
- a file whose first line starts with a number has no header: each line's leading numeric
  cells are x,y / x,y,z / x,y,dx,dy / x,y,z,dx,dy,dz (2, 3, 4 or 6 of them, as in a
  whitespace point file); cells after them are ignored.

Every error names ``FILE:LINE``.  Numbers are decimal (``-1.5e3``); a decimal comma is not
read.  Each point keeps the line it came from (``PointSet.lines``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re

import numpy as np

from .._files import atomic_write
from ..errors import FormatError, InvalidInputError
from ._files import PointSet, named_parametrization, read_text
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
    if body[:1] in ("\n", "\r"):
        return None  # a blank line after the header: see the line numbers below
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
    if arr.shape[0] != body.count("\n") + 1:
        return None  # a blank line: the line parser keeps the line numbers right
    pts = arr[:, :dim].copy()
    lines = np.arange(2, 2 + len(pts), dtype=np.int64)
    if not with_grad:
        return PointSet(points=pts, gradients=None, closed=False, meta={}, lines=lines)
    g = arr[:, dim:]
    missing = np.isnan(g)
    if np.any(missing.any(axis=1) != missing.all(axis=1)):
        return None  # a half-given gradient: let the slow parser name the line
    given = [None if m else row for m, row in zip(missing[:, 0].tolist(), g.copy())]
    gradients = None if all(x is None for x in given) else given
    return PointSet(points=pts, gradients=gradients, closed=False, meta={}, lines=lines)


def parse_points_csv(text: str, *, path: str | os.PathLike | None = None) -> PointSet:
    """Parse CSV text into a :class:`~fairspline.io.PointSet` (see the module notes).

    Examples
    --------
    >>> ps = parse_points_csv("x,y,dx,dy\\n0,0,1,0\\n1,1,,\\n2,0,1,-1\\n")
    >>> ps.points.tolist(), sorted(ps.gradient_dict)
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [0, 2])
    >>> parse_points_csv('"X (mm)";"Y (mm)";"label"\\n"0";"0";"a"\\n"1";"2";"b"\\n').points.tolist()
    [[0.0, 0.0], [1.0, 2.0]]
    >>> parse_points_csv("0,0\\n1,2\\n").lines.tolist()
    [1, 2]
    """
    fast = _fast_parse(text)
    if fast is not None:
        return fast
    # line by line: comments, blank lines, dialects, headers with units and extra columns,
    # header-less files, half-given gradients, and the precise error
    closed = False
    parametrization: str | None = None
    lines: list[tuple[int, str]] = []
    for lineno, raw in enumerate(io.StringIO(text.lstrip("\ufeff")), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            closed = closed or "closed=true" in line.replace(" ", "").lower()
            parametrization = named_parametrization(line, _at(path, lineno)) or parametrization
        else:
            lines.append((lineno, line))
    if not lines:
        raise FormatError("file must contain at least one point; got only comments and blank lines", path=path, field="points")
    dialect = _dialect(lines)
    first_no, first = lines[0]
    cells = _cells(first, dialect)
    columns = _header_columns(cells, first_no, path) if _is_header(cells) else _headerless_columns(cells, first_no, path)
    data = lines[1:] if _is_header(cells) else lines
    if not data:
        raise FormatError("file must contain at least one point; got only the header", path=path, field="points")
    bulk = _bulk(data, dialect, columns, len(cells))
    if bulk is not None:
        return PointSet(points=bulk[0], gradients=bulk[1], closed=closed, meta={},
                        lines=np.array([n for n, _ in data], dtype=np.int64), parametrization=parametrization)
    rows = [_row(_cells(line, dialect), lineno, columns, len(cells), path) for lineno, line in data]
    return _point_set(columns, rows, [n for n, _ in data], closed, parametrization)


# a character no decimal number holds: a column without one is parsed by float(), which within
# these characters takes exactly what decimal_number takes (no NaN, infinity, "_" or space)
_NOT_DECIMAL = re.compile(r"[^0-9+\-.eE\n]")


def _bulk(data: list[tuple[int, str]], dialect: type[csv.Dialect] | csv.Dialect, columns: _Columns,
          width: int) -> tuple[np.ndarray, list | None] | None:
    """The points (and gradients) of the data lines through one C-speed pass of the csv reader
    and one regular-expression check per column; None when anything is out of the ordinary (a
    quoted line break, a row of another width, a cell that is not a decimal number, an empty
    gradient cell), so that the line-by-line parser names the line or handles it."""
    rows = list(csv.reader([line for _, line in data], dialect))
    if len(rows) != len(data) or any(len(r) != width for r in rows):
        return None
    values = []
    for j in columns.coords + columns.grads:
        cells = [r[j].strip() for r in rows]
        if _NOT_DECIMAL.search("\n".join(cells)) is not None:
            return None
        try:
            values.append(np.array(cells, dtype=float))
        except ValueError:  # "", "1e", "+-1": the line parser names the cell
            return None
    arr = np.column_stack(values)
    if not np.all(np.isfinite(arr)):
        return None  # an overflowing exponent (1e999): refused by the line parser
    dim = columns.dim
    return arr[:, :dim].copy(), (list(arr[:, dim:].copy()) if columns.grads else None)


class _Columns:
    """Where a file's coordinates are: the cell index of x, y (z) and of the gradient
    components (empty without gradients), in the order x, y, z, dx, dy, dz."""

    def __init__(self, coords: list[int], grads: list[int], names: list[str]) -> None:
        self.coords, self.grads, self.names = coords, grads, names

    @property
    def dim(self) -> int:
        return len(self.coords)


#: The delimiters a CSV may use (the dialect sniffer chooses among them).
DELIMITERS = ",;\t|"
#: How many data lines the dialect sniffer looks at.
_SNIFF_LINES = 32


def _dialect(lines: list[tuple[int, str]]) -> type[csv.Dialect] | csv.Dialect:
    """The file's CSV dialect (delimiter and quoting) from its first lines, by the standard
    library's :class:`csv.Sniffer`; a comma when the lines are too few or too regular to tell
    (a single column, say), or the one delimiter of :data:`DELIMITERS` the first line holds."""
    sample = "\n".join(line for _, line in lines[:_SNIFF_LINES]) + "\n"
    try:
        sniffed = csv.Sniffer().sniff(sample, delimiters=DELIMITERS)
        delimiter, quotechar = sniffed.delimiter, sniffed.quotechar or '"'
    except csv.Error:
        present = [d for d in DELIMITERS if d in lines[0][1]]
        delimiter, quotechar = (present[0] if len(present) == 1 else ","), '"'

    class Dialect(csv.Dialect):
        pass

    Dialect.delimiter = delimiter
    Dialect.quotechar = quotechar if quotechar in "\"'" else '"'
    Dialect.doublequote = True
    Dialect.skipinitialspace = True
    Dialect.lineterminator = "\n"
    Dialect.quoting = csv.QUOTE_MINIMAL
    Dialect.strict = False
    return Dialect


def _cells(line: str, dialect: type[csv.Dialect] | csv.Dialect) -> list[str]:
    """One line's cells, unquoted and stripped."""
    return [c.strip() for c in next(csv.reader([line], dialect))]


def _is_number(cell: str) -> bool:
    try:
        decimal_number(cell)
    except ValueError:
        return False
    return True


def _is_header(cells: list[str]) -> bool:
    """A first line is a header when its first cell is not a number."""
    return not _is_number(cells[0])


# a column name with its units: "X (mm)", "y [in]", "z(m)"
_UNITS = re.compile(r"^(?P<name>.*?)\s*(?:\((?P<p>[^()]*)\)|\[(?P<b>[^\[\]]*)\])$")
_NAMES = ("x", "y", "z", "dx", "dy", "dz")


def _column_name(cell: str) -> tuple[str, str | None]:
    """``(name, units)`` of a header cell, the name lower-cased: ``"X (mm)"`` -> ``("x", "mm")``."""
    match = _UNITS.match(cell.strip())
    if match is None:
        return cell.strip().lower(), None
    units = match["p"] if match["p"] is not None else match["b"]
    return match["name"].strip().lower(), units.strip() or None


def _header_columns(cells: list[str], lineno: int, path: object) -> _Columns:
    """The columns a header names: x and y (any case, with or without units such as
    ``X (mm)``), optionally z and the gradient components; any other column is ignored."""
    at = _at(path, lineno)
    found: dict[str, int] = {}
    units: dict[str, str | None] = {}
    for j, cell in enumerate(cells):
        name, unit = _column_name(cell)
        if name not in _NAMES:
            continue
        if name in found:
            raise FormatError(f"header must name each column once; got {name!r} twice ({_shown(','.join(cells))})", path=at, field="header")
        found[name], units[name] = j, unit
    if "x" not in found or "y" not in found:
        raise FormatError(
            "header must name the columns x and y (any case, units allowed: 'X (mm)'; optionally z, dx, dy, dz; "
            f"other columns are ignored); got {_shown(','.join(cells))}",
            path=at,
            field="header",
        )
    axes: list[str] = [n for n in ("x", "y", "z") if n in found]
    grads: list[str] = [n for n in ("dx", "dy", "dz") if n in found]
    if grads and grads != ["d" + n for n in axes]:
        raise FormatError(
            f"header must name one gradient column per coordinate ({', '.join('d' + n for n in axes)}) or none; got {', '.join(grads)}",
            path=at,
            field="header",
        )
    given = {units[n] for n in axes if units[n] is not None}
    if len(given) > 1:
        raise FormatError(
            f"coordinate columns must share one unit; got {', '.join(f'{n} in {units[n]}' for n in axes if units[n])}",
            path=at,
            field="header",
        )
    return _Columns([found[n] for n in axes], [found[n] for n in grads], axes + grads)


#: columns of a header-less file -> its column names (as a whitespace point file: 2 or 4 planar)
_HEADERLESS = {2: ("x", "y"), 3: ("x", "y", "z"), 4: ("x", "y", "dx", "dy"), 6: ("x", "y", "z", "dx", "dy", "dz")}


def _headerless_columns(cells: list[str], lineno: int, path: object) -> _Columns:
    """A file without a header: its leading numeric columns are x y, x y z, x y dx dy or
    x y z dx dy dz (2, 3, 4 or 6 of them); columns after them (labels) are ignored."""
    count = next((j for j, c in enumerate(cells) if not _is_number(c)), len(cells))
    names = _HEADERLESS.get(count)
    if names is None:
        raise FormatError(
            "a file without a header must start each line with 2 numbers (x,y), 3 (x,y,z), 4 (x,y,dx,dy) or 6 "
            f"(x,y,z,dx,dy,dz), or name its columns in a header line; got {count}: {_shown(','.join(cells))}",
            path=_at(path, lineno),
            field=f"line {lineno}",
        )
    dim = 3 if "z" in names else 2
    return _Columns(list(range(dim)), list(range(dim, len(names))), list(names))


def _at(path: object, lineno: int) -> str:
    """``FILE:LINE`` (``line LINE`` for text without a file)."""
    return f"line {lineno}" if path is None else f"{path}:{lineno}"


def _row(cells: list[str], lineno: int, columns: _Columns, width: int, path: object) -> list[float | None]:
    """One data line's numbers, x y [z] then the gradient (None for an empty gradient cell)."""
    if len(cells) != width:
        raise FormatError(f"line must have {width} cells like the first line; got {len(cells)}", path=_at(path, lineno), field=f"line {lineno}")
    dim = columns.dim
    row: list[float | None] = [_number(cells[j], name, lineno, path) for j, name in zip(columns.coords, columns.names)]
    g = [cells[j] for j in columns.grads]
    if g and all(c == "" for c in g):
        return row + [None] * len(g)
    if any(c == "" for c in g):
        raise FormatError(f"gradient cells must be all given or all empty; got {_shown(str(g))}", path=_at(path, lineno), field="gradient")
    return row + [_number(c, name, lineno, path) for c, name in zip(g, columns.names[dim:])]


def _number(cell: str, name: str, lineno: int, path: object) -> float:
    try:
        v = decimal_number(cell)
    except ValueError:
        raise FormatError(f"{name} must be a number; got {_shown(cell)}", path=_at(path, lineno), field=name) from None
    if not math.isfinite(v):
        raise FormatError(f"{name} must be finite; got {_shown(cell)}", path=_at(path, lineno), field=name)
    return v


def _point_set(columns: _Columns, rows: list[list[float | None]], lines: list[int], closed: bool,
               parametrization: str | None = None) -> PointSet:
    """The PointSet of the parsed rows, with the line of each point."""
    dim = columns.dim
    pts = np.array([r[:dim] for r in rows], dtype=float)
    gradients: list | None = None
    if columns.grads:
        gradients = [None if r[dim] is None else np.array(r[dim:], dtype=float) for r in rows]
        if all(g is None for g in gradients):
            gradients = None
    return PointSet(points=pts, gradients=gradients, closed=closed, meta={}, lines=np.array(lines, dtype=np.int64),
                    parametrization=parametrization)


def read_points_csv(path: str | os.PathLike) -> PointSet:
    """Read a CSV points file (see the module notes for the forms it accepts)."""
    return parse_points_csv(read_text(path, encoding="utf-8-sig", what="a CSV of points"), path=path)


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
    if pointset.parametrization is not None:
        lines.append(f"# fairspline.points parametrization={pointset.parametrization}")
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
