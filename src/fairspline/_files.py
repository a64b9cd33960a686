"""Atomic file writes for the whole package: the output appears whole or not at all.

:func:`atomic_write_with` lets a writer fill a temporary file beside the target and renames it
into place; :func:`atomic_write` does that for text or bytes.  Every file fairspline writes goes
through them -- curves and points (:mod:`fairspline.io`), figures (:func:`fairspline.plot.save_figure`),
the batch's outputs and the demo's copies -- so this module depends on nothing but
:mod:`fairspline.errors`.  A temporary file left by a killed writer is removed by the next write
into the same folder (:func:`remove_stale_temporaries`).
"""

from __future__ import annotations

import os
import re
import stat
import tempfile
from pathlib import Path
from typing import Callable

from .errors import FormatError, InvalidInputError

__all__ = ["atomic_write", "atomic_write_with", "check_overwrite", "is_special", "remove_stale_temporaries"]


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
            f"output must not exist already (pass force=True to overwrite); got {str(p)!r}"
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


# The name _temp_prefix and mkstemp give a temporary file: ".<target name>.fairspline-<pid>-"
# then mkstemp's random letters, then the target's suffix (".tmp" when it has none).
_TEMPORARY = re.compile(r"\..+\.fairspline-(\d+)-[a-z0-9_]+(?:\.[^.]*)?", re.ASCII)


def remove_stale_temporaries(path: str | os.PathLike) -> list[str]:
    """Remove the temporary files killed writers left in the folder of ``path``; returns their names.

    :func:`atomic_write_with` names its temporary ``.<name>.fairspline-<pid>-<random><suffix>``.
    One whose process no longer runs (kill -9, power loss in the write window) is stale; the
    next write into the same folder removes it -- whatever file that write makes (a killed
    ``export -o a.dxf`` followed by ``export -o b.dxf`` leaves nothing behind) -- so a partial
    file never stays among the user's files for long and never replaces a target.
    Temporary files of running writers are kept.
    """
    p = Path(path)
    pattern = _TEMPORARY
    removed: list[str] = []
    try:
        names = os.listdir(p.parent if str(p.parent) else ".")
    except OSError:
        return removed
    for name in names:
        m = pattern.fullmatch(name)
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

    def _write(tmp: str) -> None:
        if isinstance(data, bytes):
            with open(tmp, "wb") as fh:
                fh.write(data)
        else:
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                fh.write(data)

    return atomic_write_with(path, _write, force=force)
