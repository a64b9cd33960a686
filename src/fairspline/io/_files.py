"""Shared file plumbing of the readers: size limits, bounded reads, short quotes in messages and the
point-set record.  (Atomic writes are package-wide: :mod:`fairspline._files`.)"""

from __future__ import annotations

import codecs
import os
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import FormatError

__all__ = [
    "PointSet",
    "read_text",
    "read_bytes",
    "check_size",
    "MAX_INPUT_BYTES",
    "input_limits",
    "shown",
    "reason",
    "repeated_points",
    "drop_consecutive_duplicates",
    "dedupe_with_index",
    "point_location",
    "named_parametrization",
    "PARAMETRIZATIONS",
]

#: Longest piece of a file quoted in an error message (characters).
SHOWN_CHARS = 60


def reason(exc: BaseException, limit: int = 200) -> str:
    """``"<ExceptionClass>: <message>"`` of a third-party library's error as one short line."""
    text = " ".join(str(exc).split())
    text = text if len(text) <= limit else text[: limit - 3] + "..."
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def shown(text: str, limit: int = SHOWN_CHARS) -> str:
    """``repr(text)``, cut to about ``limit`` characters: error messages quote a file, never copy it.

    >>> shown("a" * 100, 10)
    "'aaaaaaa...'"
    """
    text = str(text)
    return repr(text) if len(text) <= limit else repr(text[: max(limit - 3, 1)] + "...")

#: The largest input file a reader accepts by default: 256 MiB.  A million points of CSV take
#: about 40 MB; anything much larger is a mistake (``/dev/zero``) or an attack.  The command
#: line's ``--max-input-size`` changes it (``input_limits.max_bytes``).
MAX_INPUT_BYTES = 256 * 1024**2


class _InputLimits:
    """The size limit in force for every reader (files and standard input)."""

    def __init__(self) -> None:
        self.max_bytes = MAX_INPUT_BYTES


#: The limits the readers apply; ``input_limits.max_bytes = n`` changes them for the process.
input_limits = _InputLimits()


def _too_large(size: int | str, path: object) -> FormatError:
    limit = input_limits.max_bytes
    return FormatError(
        f"file must be at most {limit} bytes (the input size limit; --max-input-size raises it); got {size}",
        path=path,
    )


def check_size(path: str | os.PathLike) -> None:
    """Refuse a regular file larger than the input size limit, before a reader opens it."""
    try:
        size = os.stat(path).st_size
    except OSError:
        return  # the reader's own open() names the missing file
    if size > input_limits.max_bytes:
        raise _too_large(size, path)


@dataclass(frozen=True, slots=True, eq=False)
class PointSet:
    """Given points P_i, optional gradients d_i (None where a point has none), open or closed.

    ``gradients`` is None when no point has one; otherwise a list of length m whose entries are
    ndarray of shape (d,) or None.  ``lines`` is the line of the file each point was read from
    (1-based; None when the format has no lines, as JSON, or the point set was made in code):
    messages about a point name ``FILE:LINE``.  ``parametrization`` is the knot spacing the
    file's gradients are dR/dt for (``"uniform"``: t = point index, the paper's), when the file
    says so (a CSV comment ``parametrization=uniform``, a JSON ``"parametrization"`` field);
    None when it does not.
    """

    points: np.ndarray
    gradients: list | None = None
    closed: bool = False
    meta: dict = field(default_factory=dict)
    lines: np.ndarray | None = None
    parametrization: str | None = None

    @property
    def gradient_dict(self) -> dict[int, np.ndarray]:
        """{index: gradient} for the points that have one (the form ``interpolate`` takes)."""
        if self.gradients is None:
            return {}
        return {i: np.asarray(g, dtype=float) for i, g in enumerate(self.gradients) if g is not None}

    @property
    def has_all_gradients(self) -> bool:
        return self.gradients is not None and all(g is not None for g in self.gradients)


#: The knot spacings a points file may name for its gradients (PointSet.parametrization).
PARAMETRIZATIONS = ("uniform", "chord", "centripetal")
_NAMED_PARAMETRIZATION = re.compile(r"\bparametrization\s*[=:]\s*\"?([A-Za-z_]+)")


def named_parametrization(text: Any, where: object) -> str | None:
    """The knot spacing a file names for its gradients, or None when it names none.

    ``text`` is a comment line (``# fairspline.points parametrization=uniform``) or the value
    of a JSON ``parametrization`` field; ``where`` names the file (and line) in the error.

    Examples
    --------
    >>> named_parametrization("# fairspline.points parametrization=uniform", "a.csv:1")
    'uniform'
    >>> named_parametrization("# just a note", "a.csv:1") is None
    True
    """
    if text is None:
        return None
    if isinstance(text, str) and text.lstrip().startswith("#"):
        m = _NAMED_PARAMETRIZATION.search(text)
        if m is None:
            return None
        text = m.group(1)
    if not isinstance(text, str) or text.lower() not in PARAMETRIZATIONS:
        raise FormatError(f"parametrization must be one of {', '.join(PARAMETRIZATIONS)}; got {text!r}",
                          path=where, field="parametrization")
    return text.lower()



def read_bytes(path: str | os.PathLike, limit: int | None = None) -> bytes:
    """A file's bytes, at most the input size limit (a device such as /dev/zero included)."""
    limit = input_limits.max_bytes if limit is None else limit
    with open(path, "rb") as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise _too_large(f"more than {limit}", path)
    return data


def not_text(data: bytes, encoding: str = "utf-8", *, final: bool = True) -> str | None:
    """Why ``data`` is not text in ``encoding`` (None when it is): a NUL byte, which no text
    file holds, or a byte sequence the encoding cannot decode.  ``final=False`` for the head of
    a longer file (a character cut at its end is not an error).

    >>> not_text(b"x,y\\n0,0\\n"), not_text(b"PK\\x03\\x04\\x00"), not_text(b"ab\\xff")
    (None, 'binary data (a NUL byte at offset 4)', 'binary data (byte 0xff at offset 2 is not UTF-8)')
    """
    nul = data.find(b"\0")
    try:
        codecs.getincrementaldecoder(encoding)().decode(data if nul < 0 else data[:nul], final=final)
    except UnicodeDecodeError as exc:
        return f"binary data (byte 0x{data[exc.start]:02x} at offset {exc.start} is not {encoding.upper().replace('-SIG', '')})"
    return None if nul < 0 else f"binary data (a NUL byte at offset {nul})"


def read_text(path: str | os.PathLike, *, encoding: str = "utf-8", what: str = "") -> str:
    """A text file's contents, at most the input size limit; bytes that are not ``encoding``
    (or a NUL byte) raise a FormatError naming the file and, with ``what`` (``"a CSV of
    points"``), what it should have been.  Line ends are normalized as ``open()`` does."""
    data = read_bytes(path)
    why = not_text(data, encoding)
    if why is not None:
        raise FormatError(f"file must be UTF-8 text{f' ({what})' if what else ''}; got {why}", path=path)
    text = data.decode(encoding)
    return text.replace("\r\n", "\n").replace("\r", "\n")


def repeated_points(pointset: PointSet, *, closed: bool | None = None) -> np.ndarray:
    """Indices i of the points equal to the point before them (exactly, every coordinate);
    closed (default ``pointset.closed``): also the last index when the last point equals the
    first (the closing segment is implied, so that point repeats the first).

    >>> ps = PointSet(np.array([[0, 0], [1, 1], [1, 1], [2, 0], [0, 0]]))
    >>> repeated_points(ps).tolist(), repeated_points(ps, closed=True).tolist()
    ([2], [2, 4])
    """
    p = np.asarray(pointset.points)
    same = np.all(p[1:] == p[:-1], axis=1)
    index = np.flatnonzero(same) + 1
    if (pointset.closed if closed is None else closed) and len(p) > 1 and np.all(p[-1] == p[0]) and (not index.size or index[-1] != len(p) - 1):
        index = np.r_[index, len(p) - 1]
    return index


def drop_consecutive_duplicates(pointset: PointSet, *, closed: bool | None = None) -> tuple[PointSet, int]:
    """The point set without the points that repeat the point before them, and how many were
    dropped (closed, default ``pointset.closed``: also a last point that repeats the first).

    Of each run of equal points the first is kept, with the run's gradient when only a later
    point of the run has one; a run whose points carry different gradients is refused, since
    either could be meant.

    >>> ps, n = drop_consecutive_duplicates(PointSet(np.array([[0., 0], [0, 0], [1, 1], [1, 1], [2, 0]])))
    >>> ps.points.tolist(), n
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], 2)
    """
    out, index = dedupe_with_index(pointset, closed=closed)
    return out, len(pointset.points) - len(out.points)


def dedupe_with_index(pointset: PointSet, *, closed: bool | None = None) -> tuple[PointSet, np.ndarray]:
    """:func:`drop_consecutive_duplicates`, with where each given point went: ``index[i]`` is
    the position in the result of point i (of the point it repeats, when it was dropped), so
    that indices into the given points (a gradient at point i) can follow.

    >>> ps, index = dedupe_with_index(PointSet(np.array([[0., 0], [1, 1], [1, 1], [2, 0], [0, 0]]), closed=True))
    >>> ps.points.tolist(), index.tolist()
    ([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]], [0, 1, 1, 2, 0])
    """
    from ..errors import InvalidInputError

    m = len(pointset.points)
    drop = repeated_points(pointset, closed=closed)
    if drop.size == 0:
        return pointset, np.arange(m)
    keep = np.ones(m, dtype=bool)
    keep[drop] = False
    # the kept point each dropped one repeats: the nearest kept index before it (0 for a closed end)
    owner = np.maximum.accumulate(np.where(keep, np.arange(m), 0))
    p = np.asarray(pointset.points)
    if m - 1 in drop and np.all(p[-1] == p[0]) and not np.all(p[-1] == p[-2]):
        owner[m - 1] = 0
    gradients = None if pointset.gradients is None else list(pointset.gradients)
    if gradients is not None:
        for i in drop.tolist():
            g, k = gradients[i], int(owner[i])
            if g is None:
                continue
            if gradients[k] is None:
                gradients[k] = g
            elif not np.array_equal(np.asarray(gradients[k]), np.asarray(g)):
                raise InvalidInputError(
                    f"repeated points must carry one gradient; got {np.asarray(gradients[k]).tolist()} and "
                    f"{np.asarray(g).tolist()} at points[{k}] and points[{i}] == {p[i].tolist()}"
                )
        gradients = [g for g, kept in zip(gradients, keep.tolist()) if kept]
        if all(g is None for g in gradients):
            gradients = None
    lines = None if pointset.lines is None else np.asarray(pointset.lines)[keep]
    out = PointSet(points=p[keep].copy(), gradients=gradients, closed=pointset.closed, meta=dict(pointset.meta), lines=lines,
                   parametrization=pointset.parametrization)
    index = (np.cumsum(keep) - 1)[owner]
    if len(out.points) <= 1 or repeated_points(out, closed=closed).size == 0:
        return out, index
    again, second = dedupe_with_index(out, closed=closed)  # [A, B, A, A] closed: A twice at the end
    return again, second[index]


def point_location(pointset: PointSet, index: int, source: object) -> str:
    """Where point ``index`` came from: ``FILE:LINE`` when the format has lines, else ``FILE``."""
    lines = pointset.lines
    if lines is not None and 0 <= index < len(lines):
        return f"{source}:{int(lines[index])}"
    return str(source)
