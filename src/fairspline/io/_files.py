"""Shared file plumbing of the readers: size limits, bounded reads, short quotes in messages and the
point-set record.  (Atomic writes are package-wide: :mod:`fairspline._files`.)"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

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
    messages about a point name ``FILE:LINE``.
    """

    points: np.ndarray
    gradients: list | None = None
    closed: bool = False
    meta: dict = field(default_factory=dict)
    lines: np.ndarray | None = None

    @property
    def gradient_dict(self) -> dict[int, np.ndarray]:
        """{index: gradient} for the points that have one (the form ``interpolate`` takes)."""
        if self.gradients is None:
            return {}
        return {i: np.asarray(g, dtype=float) for i, g in enumerate(self.gradients) if g is not None}

    @property
    def has_all_gradients(self) -> bool:
        return self.gradients is not None and all(g is not None for g in self.gradients)


def read_bytes(path: str | os.PathLike, limit: int | None = None) -> bytes:
    """A file's bytes, at most the input size limit (a device such as /dev/zero included)."""
    limit = input_limits.max_bytes if limit is None else limit
    with open(path, "rb") as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise _too_large(f"more than {limit}", path)
    return data


def read_text(path: str | os.PathLike, *, encoding: str = "utf-8") -> str:
    """A text file's contents, at most the input size limit; bytes that are not ``encoding``
    raise a FormatError naming the file.  Line ends are normalized as ``open()`` does."""
    data = read_bytes(path)
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise FormatError(f"file must be UTF-8 text; got undecodable byte at offset {exc.start}", path=path) from exc
    return text.replace("\r\n", "\n").replace("\r", "\n")
