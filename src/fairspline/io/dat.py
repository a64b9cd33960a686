"""Airfoil coordinate files (.dat, Selig and Lednicer layouts) and whitespace point files.

Selig layout (the UIUC database's usual one)::

    NACA 2412                 <- name line
    1.00000  0.00130          <- trailing edge, then the upper surface to the leading edge,
    0.95000  0.01140             then the lower surface back to the trailing edge
    ...

Lednicer layout::

    NACA 2412                 <- name line
    35.  35.                  <- point counts of the upper and the lower surface
                              <- blank line
    0.00000  0.00000          <- upper surface, leading edge to trailing edge
    ...
                              <- blank line
    0.00000  0.00000          <- lower surface, leading edge to trailing edge
    ...

Both are returned as one sequence trailing edge -> upper -> leading edge -> lower -> trailing
edge (the Selig order), so a Lednicer file and its Selig twin give the same points.  The name
line is optional (a file whose first line is a coordinate pair is read as Selig without a
name).  Lines of words after the last coordinate (a source URL, an author: many UIUC files
end so) are kept in ``meta["notes"]``; text between coordinates is an error.

Whitespace point files (``.txt``, ``.xyz``): one point per line, ``x y`` or ``x y dx dy``,
in 3D ``x y z`` or ``x y z dx dy dz`` (every line the same), numbers separated by spaces or tabs; ``#`` starts a comment, and a
comment containing ``closed=true`` marks a closed point sequence (as in the CSV format).

Every reader returns a :class:`~fairspline.io.PointSet` and raises a
:class:`~fairspline.errors.FormatError` naming the file and the line for bad content; the
offending text is quoted cut to :data:`MAX_QUOTE` characters.
"""

from __future__ import annotations

import io
import math
import os
import warnings

import numpy as np

from ..errors import FairsplineWarning, FormatError
from ._files import PointSet, named_parametrization, read_text
from .csv_ import decimal_number

__all__ = ["MAX_QUOTE", "parse_points_dat", "read_points_dat", "parse_points_txt", "read_points_txt"]

#: Longest piece of a file's text quoted in an error message (a 100 KB line is not echoed).
MAX_QUOTE = 60


def _quote(text: str) -> str:
    """``repr`` of ``text`` cut to :data:`MAX_QUOTE` characters (the length is said when cut)."""
    if len(text) <= MAX_QUOTE:
        return repr(text)
    return f"{text[:MAX_QUOTE]!r}... ({len(text)} characters)"


def _numbers(line: str) -> list[float] | None:
    """The line's whitespace-separated numbers, or None when a field is not a number in
    decimal or exponent form (the rule of the CSV reader: :func:`~fairspline.io.csv_.decimal_number`)."""
    try:
        return [decimal_number(f) for f in line.split()]
    except ValueError:
        return None


def _pair(line: str, lineno: int, path, what: str = "line") -> tuple[float, float]:
    values = _numbers(line)
    if values is None or len(values) != 2:
        raise FormatError(
            f"{what} {lineno} must hold two numbers 'x y'; got {_quote(line.strip())}", path=path, field=f"line {lineno}"
        )
    if not (math.isfinite(values[0]) and math.isfinite(values[1])):
        raise FormatError(f"{what} {lineno} must hold finite numbers; got {_quote(line.strip())}", path=path, field=f"line {lineno}")
    return values[0], values[1]


def _counts(line: str, least: int = 2) -> tuple[int, int] | None:
    """The Lednicer counts line ("61.  61."): two whole numbers >= ``least``, else None."""
    values = _numbers(line)
    if values is None or len(values) != 2:
        return None
    if all(math.isfinite(v) and v >= least and v == int(v) for v in values):
        return int(values[0]), int(values[1])
    return None


def _is_counts_line(data: list[tuple[int, str]], body: list[tuple[int, str]], path) -> bool:
    """Whether the first coordinate line is a Lednicer counts line: two whole numbers >= 2 that
    the lines after it add up to or that a blank line follows (the layout), or any line that a
    blank line follows in a file that is not plainly Selig ("0. 0." before a Lednicer file's
    blocks is a counts line that disagrees, not a point).  FormatError when such a line is not
    two whole numbers >= 0 ("0.5 0.5", "-3 4")."""
    lineno, line = data[0]
    counts = _counts(line)
    blank = _blank_follows(body, lineno)
    if counts is not None and (sum(counts) == len(data) - 1 or blank):
        return True
    if not blank:
        return False
    values = [_numbers(s) for _, s in data]
    if any(v is None or len(v) != 2 or not all(math.isfinite(c) for c in v) for v in values):
        return _counts(line, least=0) is not None  # the line readers name the bad line
    if _plainly_selig(np.array(values, dtype=float)):
        return False
    if _counts(line, least=0) is None:
        raise FormatError(
            f"line {lineno} must be Lednicer point counts (two whole numbers >= 0), as a blank line follows it; "
            f"got {_quote(line.strip())}",
            path=path,
            field=f"line {lineno}",
        )
    return True


def parse_points_dat(text: str, *, path: str | os.PathLike | None = None) -> PointSet:
    """Parse an airfoil coordinate file (Selig or Lednicer layout, see the module notes).

    Returns
    -------
    PointSet
        Points trailing edge -> upper surface -> leading edge -> lower surface -> trailing
        edge; ``closed`` False (the trailing edge is a corner, and a blunt one is open);
        ``meta`` holds ``name`` (the name line, stripped; "" when absent), ``layout``
        (``"selig"`` or ``"lednicer"``) and ``notes`` (lines of text after the last
        coordinate, such as a source or an author, which many UIUC files carry).  Points are kept as written, repeats included.

    Raises
    ------
    FormatError
        No coordinates; a data line that is not two finite numbers; Lednicer surfaces whose
        point counts differ from the counts line, or that do not start at one leading edge; a
        first line far outside the points after it (a counts line that is not whole numbers, or
        that the lines do not follow) -- unless the rest is plainly a Selig airfoil, which is
        then read without that line, with a FairsplineWarning saying so.

    Examples
    --------
    >>> ps = parse_points_dat("flat\\n1 0\\n0 0.1\\n1 0\\n")
    >>> ps.meta["name"], ps.meta["layout"], ps.points.tolist()
    ('flat', 'selig', [[1.0, 0.0], [0.0, 0.1], [1.0, 0.0]])
    >>> led = parse_points_dat("flat\\n2. 2.\\n\\n0 0\\n1 0.1\\n\\n0 0\\n1 -0.1\\n")
    >>> led.meta["layout"], led.points.tolist()
    ('lednicer', [[1.0, 0.1], [0.0, 0.0], [1.0, -0.1]])
    """
    lines = text.lstrip("\ufeff").splitlines()
    numbered = list(enumerate(lines, start=1))
    first = next(((n, s) for n, s in numbered if s.strip()), None)
    if first is None:
        raise FormatError("file must contain airfoil coordinates; got only blank lines", path=path)
    name = ""
    start = first[0] - 1  # index into `numbered` of the first data line
    values = _numbers(first[1])
    if values is None or len(values) != 2:
        name = first[1].strip()
        start = first[0]
    body = [(n, s) for n, s in numbered[start:]]
    # Notes after the coordinates (a source URL, an author, a date: common in the UIUC
    # files) are kept in meta["notes"]; text between coordinates is an error below.
    notes: list[str] = []
    while body and (not body[-1][1].strip() or _is_note(body[-1][1])):
        if body[-1][1].strip():
            notes.insert(0, body[-1][1].strip())
        body.pop()
    data = [(n, s) for n, s in body if s.strip()]
    if not data:
        got = f"only text: {_quote(notes[0])}" if notes else "none"
        raise FormatError(f"file must contain coordinates after the name line; got {got} after line {first[0]}", path=path)
    if _is_counts_line(data, body, path):
        counts = _counts(data[0][1], least=0)
        assert counts is not None
        points = _lednicer(body, data[0][0], counts, path)
        layout = "lednicer"
    elif _misplaced_counts(data, path):
        # the first line was a (bad) counts line of a file that is plainly Selig: read without it
        points = np.array([_pair(s, n, path) for n, s in data[1:]], dtype=float)
        layout = "selig"
    else:
        points = np.array([_pair(s, n, path) for n, s in data], dtype=float)
        layout = "selig"
    if len(points) < 2:
        after = f" (the text after them was taken as notes: {_quote(notes[0])})" if notes else ""
        raise FormatError(f"file must contain at least 2 points; got {len(points)}{after}", path=path, field="points")
    return PointSet(points=points, gradients=None, closed=False, meta={"name": name, "layout": layout, "notes": notes})


def _misplaced_counts(data: list[tuple[int, str]], path) -> bool:
    """Whether the first coordinate line is a counts line that is not the Lednicer layout.

    A Selig file's first line is its trailing edge, a point among the others; a line far
    outside the points that follow (farther from their bounding box than half its size) is
    no point of the airfoil but a counts line ("-3. -3.", "2.5 3.7", or whole counts that
    the lines after it do not match).  That is an error -- unless the lines after it are
    plainly a Selig airfoil (:func:`_plainly_selig`); then they are read as such, the first
    line skipped, with a :class:`~fairspline.errors.FairsplineWarning` that says so.
    Returns True for that case, False when the first line is an ordinary point.
    """
    (lineno, line), rest = data[0], data[1:]
    first = _numbers(line)
    following = [_numbers(s) for _, s in rest]
    if first is None or len(first) != 2 or not all(math.isfinite(v) for v in first) or len(rest) < 2:
        return False
    if any(v is None or len(v) != 2 or not all(math.isfinite(c) for c in v) for v in following):
        return False  # the line parser names the bad line
    pts = np.array(following, dtype=float)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    size = float((hi - lo).max())
    gap = float(np.max(np.maximum(lo - first, first - hi)))
    if size == 0.0 or gap <= 0.5 * size:
        return False
    whole = all(v >= 0 and v == int(v) for v in first)
    if _plainly_selig(pts):
        warnings.warn(
            FairsplineWarning(
                f"{path if path is not None else '<text>'}: line {lineno} {_quote(line.strip())} is no point of the airfoil "
                f"(it lies far outside the others) and no Lednicer counts line that the file follows; "
                f"read as a Selig file from line {rest[0][0]}, without line {lineno}"
            ),
            stacklevel=3,
        )
        return True
    if whole:
        raise FormatError(
            f"line {lineno} holds point counts {int(first[0])} and {int(first[1])} that the lines after it do not match "
            f"(a Lednicer file has a blank line, {int(first[0])} upper points, a blank line, {int(first[1])} lower points); "
            f"got {len(rest)} coordinate lines",
            path=path,
            field=f"line {lineno}",
        )
    raise FormatError(
        f"line {lineno} must be Lednicer point counts (two whole numbers >= 0) or a point of the airfoil; "
        f"got {_quote(line.strip())}, far outside the points that follow",
        path=path,
        field=f"line {lineno}",
    )


def _plainly_selig(pts: np.ndarray) -> bool:
    """A normalized Selig airfoil: at least 3 points within the usual range (0 <= x <= 1 and
    |y| <= 0.5, give or take 5 % of the chord), the first and the last near the trailing edge (1, 0)."""
    if len(pts) < 3:
        return False
    x, y = pts[:, 0], pts[:, 1]
    in_range = bool(np.all((x >= -0.05) & (x <= 1.05) & (np.abs(y) <= 0.5)))
    ends = np.r_[pts[:1], pts[-1:]]
    near_te = bool(np.all(np.hypot(ends[:, 0] - 1.0, ends[:, 1]) <= 0.05))
    return in_range and near_te and float(x.min()) <= 0.05


def _is_note(line: str) -> bool:
    """A line of words, not numbers: it holds a letter and does not parse as numbers."""
    return _numbers(line) is None and any(c.isalpha() for c in line)


def _blank_follows(body: list[tuple[int, str]], lineno: int) -> bool:
    after = [s for n, s in body if n > lineno]
    return bool(after) and not after[0].strip()


def _lednicer(body: list[tuple[int, str]], counts_line: int, counts: tuple[int, int], path) -> np.ndarray:
    """Upper and lower blocks (blank-line separated, each leading edge -> trailing edge),
    reassembled trailing edge -> upper -> leading edge -> lower -> trailing edge."""
    blocks: list[list[tuple[int, str]]] = []
    current: list[tuple[int, str]] = []
    for n, s in body:
        if n <= counts_line:
            continue
        if s.strip():
            current.append((n, s))
        elif current:
            blocks.append(current)
            current = []
    if current:
        blocks.append(current)
    if len(blocks) == 1 and len(blocks[0]) == sum(counts):
        # no blank line between the surfaces: split by the counts
        blocks = [blocks[0][: counts[0]], blocks[0][counts[0] :]]
    if len(blocks) != 2:
        raise FormatError(
            f"Lednicer file must hold two blocks of coordinates (upper, lower) separated by a blank line; got {len(blocks)}",
            path=path,
        )
    surfaces = []
    for what, block, count in zip(("upper", "lower"), blocks, counts):
        if len(block) != count:
            raise FormatError(
                f"{what} surface must have {count} points as line {counts_line} says; "
                f"got {len(block)} (lines {block[0][0]}-{block[-1][0]})",
                path=path,
                field=f"line {block[0][0]}",
            )
        surfaces.append(np.array([_pair(s, n, path) for n, s in block], dtype=float))
    upper, lower = surfaces
    scale = max(float(np.ptp(np.r_[upper, lower], axis=0).max()), 1e-300)
    if np.max(np.abs(upper[0] - lower[0])) > 1e-9 * scale:
        # The layout has both surfaces start at one leading edge; a file whose lower block
        # runs the other way (or starts elsewhere) would be reassembled into a crossed loop.
        raise FormatError(
            f"lower surface must start at the leading edge {upper[0].tolist()} like the upper one; "
            f"got {lower[0].tolist()} at line {blocks[1][0][0]}",
            path=path,
            field=f"line {blocks[1][0][0]}",
        )
    # the leading edge is written in both blocks: keep it once
    return np.r_[upper[::-1], lower[1:]]


def read_points_dat(path: str | os.PathLike) -> PointSet:
    """Read an airfoil ``.dat`` file (Selig or Lednicer layout); see :func:`parse_points_dat`.

    UIUC files are ASCII; bytes that are not UTF-8 are read as Latin-1 (some files carry
    accented names) rather than refused.
    """
    try:
        text = read_text(path)
    except FormatError:
        text = read_text(path, encoding="latin-1")  # (a file over the size limit is refused again)
    return parse_points_dat(text, path=path)


def parse_points_txt(text: str, *, path: str | os.PathLike | None = None) -> PointSet:
    """Parse a whitespace-delimited point file: ``x y``, ``x y dx dy``, ``x y z`` or
    ``x y z dx dy dz`` per line (the column count gives the dimension: 2 or 4 columns planar,
    3 or 6 a space curve).

    Examples
    --------
    >>> ps = parse_points_txt("# closed=true\\n0 0\\n1 0  # a comment\\n1 1\\n")
    >>> ps.points.tolist(), ps.closed, ps.gradients
    ([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]], True, None)
    >>> parse_points_txt("0 0 1 0\\n1 1 0 1\\n").gradient_dict[1].tolist()
    [0.0, 1.0]
    >>> parse_points_txt("0 0 0\\n1 1 2\\n").points.shape
    (2, 3)
    """
    text = text.lstrip("\ufeff")
    if "#" not in text and text.strip():
        fast = _fast_txt(text)
        if fast is not None:
            return fast
    closed = False
    parametrization: str | None = None
    rows: list[list[float]] = []
    linenos: list[int] = []
    width: int | None = None
    for lineno, raw in enumerate(io.StringIO(text), start=1):
        line, _, comment = raw.partition("#")
        if "closed=true" in comment.replace(" ", "").lower():
            closed = True
        if comment:
            where = f"{path}:{lineno}" if path is not None else f"line {lineno}"
            parametrization = named_parametrization("#" + comment, where) or parametrization
        line = line.strip()
        if not line:
            continue
        values = _numbers(line)
        if values is None:
            raise FormatError(
                f"line {lineno} must hold numbers 'x y', 'x y dx dy', 'x y z' or 'x y z dx dy dz'; got {_quote(line)}",
                path=path,
                field=f"line {lineno}",
            )
        if len(values) not in _DIMENSIONS:
            raise FormatError(
                f"line {lineno} must hold 2 numbers (x y), 3 (x y z), 4 (x y dx dy) or 6 (x y z dx dy dz); "
                f"got {len(values)}: {_quote(line)}",
                path=path,
                field=f"line {lineno}",
            )
        if width is None:
            width = len(values)
        elif len(values) != width:
            raise FormatError(
                f"line {lineno} must hold {width} numbers like the first point; got {len(values)}: {_quote(line)}",
                path=path,
                field=f"line {lineno}",
            )
        if not all(math.isfinite(v) for v in values):
            raise FormatError(f"line {lineno} must hold finite numbers; got {_quote(line)}", path=path, field=f"line {lineno}")
        rows.append(values)
        linenos.append(lineno)
    if not rows:
        raise FormatError("file must contain at least one point; got only comments and blank lines", path=path, field="points")
    arr = np.array(rows, dtype=float)
    return _pointset(arr, closed, np.array(linenos, dtype=np.int64), parametrization)


#: columns of a whitespace point file -> the dimension of its points
_DIMENSIONS = {2: 2, 3: 3, 4: 2, 6: 3}


def _pointset(arr: np.ndarray, closed: bool, lines: np.ndarray | None, parametrization: str | None = None) -> PointSet:
    dim = _DIMENSIONS[arr.shape[1]]
    pts = arr[:, :dim].copy()
    gradients = None if arr.shape[1] == dim else list(arr[:, dim:].copy())
    return PointSet(points=pts, gradients=gradients, closed=closed, meta={}, lines=lines, parametrization=parametrization)


def _fast_txt(text: str) -> PointSet | None:
    """The common case at C speed (no comments); None lets the line parser name the problem."""
    try:
        arr = np.loadtxt(io.StringIO(text), dtype=float, ndmin=2)
    except ValueError:
        return None
    if arr.size == 0 or arr.shape[1] not in _DIMENSIONS or not np.all(np.isfinite(arr)):
        return None
    if arr.shape[0] != text.rstrip("\n").count("\n") + 1:
        return None  # blank lines: the line parser keeps the line numbers right
    return _pointset(arr, False, np.arange(1, 1 + arr.shape[0], dtype=np.int64))


def read_points_txt(path: str | os.PathLike) -> PointSet:
    """Read a whitespace-delimited point file (``.txt``, ``.xyz``); see :func:`parse_points_txt`."""
    return parse_points_txt(read_text(path, encoding="utf-8-sig"), path=path)
