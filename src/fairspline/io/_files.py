"""Shared file plumbing for every reader and writer: atomic writes and the point-set record."""

from __future__ import annotations

import os
import re
import stat
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import FormatError, InvalidInputError

__all__ = [
    "PointSet",
    "atomic_write",
    "atomic_write_with",
    "check_overwrite",
    "is_special",
    "read_text",
    "read_bytes",
    "check_size",
    "MAX_INPUT_BYTES",
    "input_limits",
    "shown",
    "remove_stale_temporaries",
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
    ndarray of shape (d,) or None.
    """

    points: np.ndarray
    gradients: list | None = None
    closed: bool = False
    meta: dict = field(default_factory=dict)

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


def is_special(path: str | os.PathLike) -> bool:
    """True for an existing path that is neither a regular file nor a directory: /dev/null,
    /dev/stdout, a named pipe.  Those are written in place: renaming a temporary file over one
    would replace the device node itself (as root, /dev/null would become a plain file)."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def check_overwrite(path: str | os.PathLike, force: bool) -> Path:
    """Refuse to replace an existing file unless ``force`` (devices and pipes are always allowed)."""
    p = Path(path)
    if is_special(p):
        return p
    if p.exists() and not force:
        raise InvalidInputError(
            f"output must not exist already (overwrite with force=True, or --force on the command line); got {str(p)!r}"
        )
    if p.exists() and p.is_dir():
        raise InvalidInputError(f"output must be a file path; got the directory {str(p)!r}")
    if not p.parent.exists():
        raise InvalidInputError(f"output must be in an existing directory; got {str(p)!r}")
    return p


def atomic_write_with(path: str | os.PathLike, writer: Callable[[str], None], *, force: bool = False) -> Path:
    """Let ``writer(tmp_path)`` write a temporary file beside ``path``, then rename it into place.

    Nothing is left behind when ``writer`` raises, and an existing ``path`` is replaced only
    with ``force``.  Libraries that insist on writing by file name (OpenCASCADE, ezdxf,
    rhino3dm) go through this too.
    """
    p = check_overwrite(path, force)
    if is_special(p):
        # write a temporary file as usual, then copy its bytes into the device or pipe
        with tempfile.TemporaryDirectory(prefix="fairspline-") as tmpdir:
            tmp = os.path.join(tmpdir, "output" + p.suffix)
            writer(tmp)
            with open(tmp, "rb") as src, open(p, "wb") as dst:
                dst.write(src.read())
        return p
    remove_stale_temporaries(p)
    try:
        fd, tmp = tempfile.mkstemp(prefix=_temp_prefix(p), suffix=p.suffix or ".tmp", dir=p.parent)
    except OSError as exc:
        raise _naming_target(exc, p) from exc
    os.close(fd)
    try:
        writer(tmp)
        if not os.path.exists(tmp) or os.path.getsize(tmp) == 0:
            raise FormatError("writer produced no output", path=p)
        # mkstemp creates the file private (0600); give the output the mode an ordinary
        # open() would have given it under the user's umask.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, p)
    except OSError as exc:
        _discard(tmp)
        renamed = _naming_target(exc, p)
        if renamed is exc:
            raise
        raise renamed from exc
    except BaseException:
        _discard(tmp)
        raise
    return p


def _temp_prefix(p: Path) -> str:
    # The writer's process id is in the name, so a later write can tell a temporary file left
    # by a killed writer (its process is gone) from one another process is writing right now.
    return f".{p.name}.fairspline-{os.getpid()}-"


def _discard(tmp: str) -> None:
    try:
        os.unlink(tmp)
    except FileNotFoundError:
        pass


def _naming_target(exc: OSError, target: Path) -> OSError:
    """The same OS error, naming the file the user asked for (not the temporary file beside it).

    An error without an errno (a library's own OSError("...")) is kept as it is.
    """
    if exc.errno is None:
        return exc
    return type(exc)(exc.errno, exc.strerror or os.strerror(exc.errno), str(target))


def remove_stale_temporaries(path: str | os.PathLike) -> list[str]:
    """Remove the temporary files a killed writer left beside ``path``; returns their names.

    :func:`atomic_write_with` names its temporary ``.<name>.fairspline-<pid>-<random><suffix>``.
    One whose process no longer runs (kill -9, power loss in the write window) is stale; the
    next write to the same target removes it, so a partial file never stays behind for long
    and never replaces the target.
    """
    p = Path(path)
    pattern = re.compile(re.escape(f".{p.name}.fairspline-") + r"(\d+)-")
    removed: list[str] = []
    try:
        names = os.listdir(p.parent if str(p.parent) else ".")
    except OSError:
        return removed
    for name in names:
        m = pattern.match(name)
        if m is None or _alive(int(m.group(1))):
            continue
        try:
            os.unlink(p.parent / name)
            removed.append(name)
        except OSError:  # pragma: no cover - removed meanwhile, or not ours
            continue
    return removed


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # pragma: no cover - another user's live process
        return True
    return True


def atomic_write(path: str | os.PathLike, data: str | bytes, *, force: bool = False) -> Path:
    """Write text or bytes to ``path`` atomically (temporary file + rename)."""
    mode = "wb" if isinstance(data, bytes) else "w"

    def _write(tmp: str) -> None:
        kwargs = {} if mode == "wb" else {"encoding": "utf-8", "newline": "\n"}
        with open(tmp, mode, **kwargs) as fh:
            fh.write(data)

    return atomic_write_with(path, _write, force=force)
