"""Export and import for the editor: files in and out through the library's real readers and writers.

The writers and readers work on paths, so both directions go through a private temporary
directory; an upload is stored there as ``upload`` plus its extension (checked: short, letters
and digits), its own name is only shown in messages, and a failure to store it is a 400.
Curve files are read in a child process with time and memory limits
(:func:`fairspline.io.read_curve`), so a file that crashes or hangs the CAD library is a 400
and the server stays up.  Directories left by a server that was killed mid-request are removed
when the next one starts (:func:`clean_stale_uploads`).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..bspline import BSpline
from ..errors import FairsplineError, FormatError, InvalidInputError
from ..io import read_curve, read_points, reader_limits, write_curve
from ..io.json_ import check_depth
from .convert import curve_document, first_line

__all__ = ["EXPORT_FORMATS", "MEDIA_TYPES", "SUFFIXES", "MAX_CAD_READS", "ReadersBusy", "export_bytes", "import_bytes",
           "clean_stale_uploads"]

#: Uploaded STEP, IGES and 3dm files read at once; more get 429.  Each read is a child process
#: of up to ``fairspline.io.reader_limits.memory`` bytes (2 GiB) of address space for up to its
#: time limit (a hostile 3dm file makes openNURBS allocate until then), so the server and its
#: readers together stay within its own RSS plus MAX_CAD_READS x 2 GiB.
MAX_CAD_READS = 2
_cad_reads = threading.BoundedSemaphore(MAX_CAD_READS)
#: Extensions read in a child process (fairspline.io's isolated formats).
_CAD_SUFFIXES = (".step", ".stp", ".iges", ".igs", ".3dm")


class ReadersBusy(FairsplineError):
    """All :data:`MAX_CAD_READS` reader slots are taken (the API answers 429)."""

#: Prefixes of the temporary directories of the two directions.
_PREFIXES = ("fairspline-import-", "fairspline-export-")
#: A temporary directory older than this (seconds) belongs to no running request.
_STALE_AFTER = 3600.0


def clean_stale_uploads(root: str | None = None) -> int:
    """Remove this user's ``fairspline-import-*`` / ``-export-*`` directories older than an hour.

    A request's directory lives for the request only; one that old was left by a server
    killed in the middle of a request.  Returns how many were removed.
    """
    root = tempfile.gettempdir() if root is None else root
    removed = 0
    now = time.time()
    try:
        entries = list(os.scandir(root))
    except OSError:  # pragma: no cover - an unreadable temporary directory
        return 0
    for entry in entries:
        try:
            if (entry.name.startswith(_PREFIXES) and entry.is_dir(follow_symlinks=False)
                    and entry.stat(follow_symlinks=False).st_uid == os.getuid()
                    and now - entry.stat(follow_symlinks=False).st_mtime > _STALE_AFTER):
                shutil.rmtree(entry.path, ignore_errors=True)
                removed += 1
        except OSError:  # pragma: no cover - removed meanwhile
            continue
    return removed

#: Formats the export endpoint offers, in the order of ``fairspline.io.EXPORT_FORMATS``.
EXPORT_FORMATS = ("json", "step", "iges", "dxf", "3dm", "svg")
MEDIA_TYPES = {
    "json": "application/json",
    "step": "model/step",
    "iges": "model/iges",
    "dxf": "image/vnd.dxf",
    "3dm": "application/octet-stream",
    "svg": "image/svg+xml",
}
SUFFIXES = {"json": ".json", "step": ".step", "iges": ".iges", "dxf": ".dxf", "3dm": ".3dm", "svg": ".svg"}


def export_bytes(curve: BSpline, fmt: str, tolerance: float | None, comb: bool = False, *, units: str = "mm") -> bytes:
    """The file ``fairspline.io.write_curve`` writes for ``curve`` in format ``fmt``, as bytes
    (CAD formats declare ``units``)."""
    with tempfile.TemporaryDirectory(prefix="fairspline-export-") as tmp:
        path = Path(tmp) / f"curve{SUFFIXES[fmt]}"
        kwargs: dict[str, Any] = {"format": fmt, "force": True}
        if tolerance is not None:
            kwargs["tolerance"] = tolerance
        if comb:
            kwargs["comb"] = True
        if fmt in ("step", "iges", "dxf", "3dm"):
            kwargs["units"] = units
        write_curve(curve, path, **kwargs)
        return path.read_bytes()


def _json_kind(data: bytes, name: str) -> tuple[str, Any]:
    # A .json upload is points, a curve or a whole editor design: its "format" field says which.
    try:
        head = json.loads(data.decode("utf-8"), parse_constant=lambda c: None)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FormatError(f"file must be JSON; got {type(exc).__name__}", path=name) from exc
    except RecursionError:
        raise FormatError("file must nest arrays and objects at most 64 deep; got far deeper", path=name) from None
    # a design is sent back as it came: it must be shallow enough to be written again
    check_depth(head, path=name)
    fmt = head.get("format") if isinstance(head, dict) else None
    kinds = {"fairspline.points": "points", "fairspline.design": "design", "fairspline.curve": "curve"}
    if fmt not in kinds:
        raise FormatError(
            f"format must be 'fairspline.points', 'fairspline.curve' or 'fairspline.design'; got {fmt!r}", path=name
        )
    return kinds[fmt], head


def _points_answer(path: Path) -> dict:
    ps = read_points(path)
    grads = None if ps.gradients is None else [None if g is None else np.asarray(g).tolist() for g in ps.gradients]
    return {"kind": "points", "points": ps.points, "gradients": grads, "closed": ps.closed,
            "parametrization": ps.parametrization}


#: An extension the upload is stored with (the readers choose by it): short, ASCII letters and digits.
_SUFFIX = re.compile(r"\.[a-z0-9]{1,15}")


def _display_name(filename: str) -> str:
    """The uploaded file's own name as messages show it: its last component, at most 80 characters."""
    name = Path(filename).name or "upload"
    return name if len(name) <= 80 else f"{name[:60]}...{name[-17:]}"


def _unstorable(name: str, exc: OSError) -> InvalidInputError:
    """The 400 for an upload the server could not store to read it (never a 500 with a traceback)."""
    return InvalidInputError(f"filename must name a file the server can store for reading; got {name!r} "
                             f"({exc.strerror or type(exc).__name__})")


#: Extensions read as given points (airfoil .dat in Selig or Lednicer layout, whitespace .txt/.xyz).
POINT_SUFFIXES = (".csv", ".dat", ".txt", ".xyz")


def import_bytes(filename: str, data: bytes) -> dict:
    """Read an uploaded file: ``{"kind": "points" | "curve" | "design", ...}`` for the page.

    ``.csv``, ``.dat``, ``.txt`` and ``.xyz`` are points; ``.json`` is points, a curve or a design by its ``format``; any other
    extension is a curve file for ``fairspline.io.read_curve``.
    """
    name = _display_name(filename)
    suffix = Path(Path(filename).name).suffix.lower()
    if not suffix:
        raise InvalidInputError(f"filename must have an extension naming its format; got {name!r}")
    if not _SUFFIX.fullmatch(suffix):
        raise InvalidInputError(f"filename must end in an extension naming its format (.csv, .json, .step, ...); got {name!r}")
    kind, head = _json_kind(data, name) if suffix == ".json" else ("points" if suffix in POINT_SUFFIXES else "curve", None)
    if kind == "design":
        return {"kind": "design", "design": head}
    isolated = suffix in _CAD_SUFFIXES
    if isolated and not _cad_reads.acquire(blocking=False):
        raise ReadersBusy(f"running CAD file reads must be at most {MAX_CAD_READS} "
                          f"(each may take {reader_limits.memory // 2**20} MB); got another")
    try:
        try:
            upload_dir = tempfile.TemporaryDirectory(prefix="fairspline-import-")
        except OSError as exc:
            raise _unstorable(name, exc) from exc
        with upload_dir as tmp:
            # the upload is stored under a name of ours: only its checked extension is kept
            path = Path(tmp) / f"upload{suffix}"
            try:
                path.write_bytes(data)
            except OSError as exc:
                raise _unstorable(name, exc) from exc
            try:
                if kind == "points":
                    return _points_answer(path)
                curve = read_curve(path)
            except FormatError as exc:
                # the reader names the temporary path; the user knows the file by its own name
                raise FormatError(first_line(exc).replace(str(path), name)) from exc
    finally:
        if isolated:
            _cad_reads.release()
    return {"kind": "curve", "curve": curve_document(curve)}
