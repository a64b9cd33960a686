"""Reading and writing curves, points and targets.

The native JSON formats (SPEC.md §8) are lossless; CAD formats (STEP, IGES, DXF, 3dm) carry
the exact clamped equivalent of a curve in its own degree; SVG is a certified cubic
approximation.  Optional dependencies are imported only by the format that needs them.

Public entry points
-------------------
:func:`write_curve` (format from the suffix), :func:`write_curves` (several curves in one
file), :func:`read_curve`, :func:`read_curves` (every curve of a file), :func:`read_points`,
:func:`read_input` (a file or ``-`` for standard input, as the command line reads) and
:func:`to_cubic_beziers`.  The format modules (``step``, ``iges``, ``dxf``, ``rhino``,
``svg``) are imported on first use, so ``import fairspline.io`` needs only numpy.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from .._files import atomic_write, atomic_write_with, check_overwrite, is_special
from .._jsonable import jsonable
from ..errors import FormatError, InvalidInputError
from ._common import DEFAULT_SVG_TOLERANCE, as_3d, curve_from_cad, require
from ._files import (
    MAX_INPUT_BYTES,
    PointSet,
    check_size,
    dedupe_with_index,
    drop_consecutive_duplicates,
    input_limits,
    point_location,
    read_text,
    repeated_points,
)
from ._formats import format_module, require_spec
from ._isolate import ISOLATED_FORMATS, read_isolated
from ._isolate import limits as reader_limits

__all__ = [
    "PointSet",
    "dedupe_with_index",
    "drop_consecutive_duplicates",
    "point_location",
    "repeated_points",
    "atomic_write",
    "atomic_write_with",
    "check_overwrite",
    "is_special",
    "jsonable",
    "EXPORT_FORMATS",
    "IMPORT_FORMATS",
    "POINT_FORMATS",
    "format_from_path",
    "write_curve",
    "write_curves",
    "CURVES_FORMATS",
    "read_curve",
    "read_curves",
    "read_points",
    "read_input",
    "INPUT_KINDS",
    "STDIN",
    "to_cubic_beziers",
    "DEFAULT_SVG_TOLERANCE",
    "MAX_INPUT_BYTES",
    "input_limits",
    "reader_limits",
    "require",
    "as_3d",
    "curve_from_cad",
]

#: Formats :func:`write_curve` writes.
EXPORT_FORMATS = ("json", "step", "iges", "dxf", "3dm", "svg")
#: Formats :func:`write_curves` writes (several curves in one file).
CURVES_FORMATS = ("step", "iges", "dxf", "3dm", "svg")
#: Formats :func:`read_curve` reads.
IMPORT_FORMATS = ("json", "step", "iges", "dxf", "3dm")
#: Formats :func:`read_points` reads.
POINT_FORMATS = ("json", "csv", "dxf", "dat", "txt")

_SUFFIXES = {
    ".json": "json",
    ".step": "step",
    ".stp": "step",
    ".iges": "iges",
    ".igs": "iges",
    ".dxf": "dxf",
    ".3dm": "3dm",
    ".svg": "svg",
    ".csv": "csv",
    ".dat": "dat",
    ".txt": "txt",
    ".xyz": "txt",
}

def format_from_path(path: str | os.PathLike, allowed: tuple[str, ...] = EXPORT_FORMATS) -> str:
    """The format named by a file's suffix (``.stp`` -> ``"step"``, ``.igs`` -> ``"iges"``, ...).

    >>> format_from_path("wing.stp"), format_from_path("A.IGS")
    ('step', 'iges')
    """
    suffix = Path(path).suffix.lower()
    fmt = _SUFFIXES.get(suffix)
    if fmt is None or fmt not in allowed:
        known = ", ".join(sorted(s for s, f in _SUFFIXES.items() if f in allowed))
        raise InvalidInputError(
            f"path must end in one of {known} (or pass format=...); got {str(path)!r}"
        )
    return fmt


def _check_format(fmt: Any, allowed: tuple[str, ...]) -> str:
    if isinstance(fmt, str) and fmt.lower() in ("stp",):
        fmt = "step"
    if isinstance(fmt, str) and fmt.lower() in ("igs",):
        fmt = "iges"
    if isinstance(fmt, str) and fmt.lower() == "rhino":
        fmt = "3dm"
    if not isinstance(fmt, str) or fmt.lower() not in allowed:
        options = ", ".join(repr(f) for f in allowed)
        raise InvalidInputError(f"format must be one of {options}; got {fmt!r}")
    return fmt.lower()


def _check_curve(curve: Any) -> Any:
    from ..bspline import BSpline

    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline BSpline; got {type(curve).__name__}")
    return curve


def write_curve(
    curve: Any,
    path: str | os.PathLike,
    *,
    format: str | None = None,
    force: bool = False,
    tolerance: float | None = None,
    comb: bool = False,
    units: str = "mm",
    fewest: bool = False,
) -> Path:
    """Write ``curve`` to ``path`` in one of :data:`EXPORT_FORMATS`.

    Parameters
    ----------
    curve : BSpline
    path : str or path-like
        Output file; it must not exist unless ``force``.  Written atomically (a temporary file
        beside it, renamed into place; nothing is left behind on failure).
    format : {"json", "step", "iges", "dxf", "3dm", "svg"}, optional
        Default: from the suffix (.json, .step/.stp, .iges/.igs, .dxf, .3dm, .svg).
    force : bool, default False
        Replace an existing file.
    tolerance : float, optional
        SVG only: the certified maximum distance between the curve and its cubic Bézier path,
        in curve units; default ``DEFAULT_SVG_TOLERANCE * curve.size()``.
    comb : bool, default False
        SVG only: draw the curvature comb too.
    fewest : bool, default False
        SVG only: the fewest Bézier segments within the tolerance (:func:`fairspline.to_beziers`:
        nodes at extremes and inflections, G2 joins, a measured error) instead of the certified
        conversion.
    units : {"mm", "cm", "m", "in", "ft"}, default "mm"
        STEP, IGES, DXF and 3dm: the length unit the file declares (the same in all four;
        the numbers are written as they are, never scaled).  See :mod:`fairspline.io.units`.

    Returns
    -------
    Path
        The written file.

    Notes
    -----
    STEP, IGES, DXF and 3dm carry :meth:`BSpline.clamped` -- the identical curve on clamped
    knots, in the curve's own degree and with its knot values (so the parameter domain is
    unchanged) -- in each format's own knot convention.  Planar curves are written with z = 0.
    """
    curve = _check_curve(curve)
    fmt = format_from_path(path) if format is None else _check_format(format, EXPORT_FORMATS)
    if fmt != "svg" and (tolerance is not None or comb or fewest):
        raise InvalidInputError(f"tolerance, comb and fewest must be used with format 'svg' only; got format {fmt!r}")
    if fmt == "json":
        from .json_ import write_curve_json

        write_curve_json(curve, path, force=force)
        return Path(path)
    from .units import check_units

    units = check_units(units)
    module = format_module(fmt)
    if fmt == "svg":
        return module.write_svg(curve, path, tolerance=tolerance, comb=comb, fewest=fewest, force=force)
    return module.write(curve, path, force=force, units=units)


def write_curves(
    curves: Any,
    path: str | os.PathLike,
    *,
    format: str | None = None,
    force: bool = False,
    units: str = "mm",
) -> Path:
    """Write several curves to one file in one of :data:`CURVES_FORMATS`, in order.

    Parameters
    ----------
    curves : sequence of BSpline
        At least one curve.
    path : str or path-like
        Output file; it must not exist unless ``force``.  Written atomically, as by :func:`write_curve`.
    format : {"step", "iges", "dxf", "3dm", "svg"}, optional
        Default: from the suffix.  (A native .json curve file holds one curve: :func:`write_curve`.)
    force : bool, default False
        Replace an existing file.
    units : {"mm", "cm", "m", "in", "ft"}, default "mm"
        STEP, IGES, DXF and 3dm: the length unit the file declares, as for :func:`write_curve`.

    Returns
    -------
    Path
        The written file.

    Notes
    -----
    Each curve is written as :func:`write_curve` writes it alone: STEP, the edges of one
    compound; IGES, one entity 126 each; DXF, one SPLINE each on layer ``fairspline``; 3dm, one
    curve object each.  :func:`read_curves` reads them back in the same order.  SVG is a drawing
    of the curves (:func:`fairspline.io.svg.curves_document`: one path each, 6 significant
    digits, 3D curves by their x and y); ``units`` does not apply to it.
    """
    from ..bspline import BSpline

    if isinstance(curves, BSpline) or not hasattr(curves, "__iter__"):
        raise InvalidInputError(f"curves must be a sequence of BSpline; got {type(curves).__name__}")
    items = [_check_curve(c) for c in curves]
    if not items:
        raise InvalidInputError("curves must hold at least one curve; got none")
    fmt = format_from_path(path, CURVES_FORMATS) if format is None else _check_format(format, CURVES_FORMATS)
    module = format_module(fmt)
    if fmt == "svg":
        return module.write_all(items, path, force=force)
    from .units import check_units

    return module.write_all(items, path, force=force, units=check_units(units))


def read_curve(
    path: str | os.PathLike, *, index: int | None = None, name: str | None = None, isolated: bool = True
) -> Any:
    """Read a non-rational B-spline curve from .json, .3dm, .step/.stp, .iges/.igs or .dxf.

    Parameters
    ----------
    path : str or path-like
    index : int, optional
        Which curve (0-based, in file order) when the file holds several; default the first.
    name : str, optional
        Choose the curve by name instead: 3dm object name, DXF layer, STEP/IGES entity name
        (IGES: the entity label or its name property).
    isolated : bool, default True
        STEP, IGES and 3dm: read in a child process with a time and memory limit
        (:data:`reader_limits`, see :mod:`fairspline.io._isolate`), so a file that crashes or
        hangs OpenCASCADE or openNURBS gives a FormatError instead of taking the caller down.
        False reads in this process (trusted files; saves the child's start-up, about 0.3 s).

    Returns
    -------
    BSpline
        Degree, knot values and control points as stored (planar when every z is 0).

    Raises
    ------
    FormatError
        Missing, empty, truncated, malformed or wrong-type file; no (matching) curve; a
        rational curve with non-unit weights; a file over the input size limit
        (:data:`MAX_INPUT_BYTES`, ``input_limits.max_bytes``); a reader that crashed, ran out
        of time or of memory.  The message names the file.
    MissingDependencyError
        The optional dependency for the format is not installed.
    """
    fmt = _read_format(path, IMPORT_FORMATS)
    if index is not None and name is not None:
        raise InvalidInputError(f"index and name must not both be given; got index={index!r}, name={name!r}")
    if index is not None:
        from .._validate import as_int

        index = as_int(index, "index", minimum=0)
    if name is not None and not isinstance(name, str):
        raise InvalidInputError(f"name must be a string; got {name!r}")
    if fmt == "json":
        if index not in (None, 0) or name is not None:
            raise InvalidInputError("index and name must be omitted for a .json curve file (it holds one curve)")
        from .json_ import read_curve_json

        return read_curve_json(path)
    if isolated and fmt in ISOLATED_FORMATS:
        require_spec(fmt)  # a missing dependency is named here, not in the child
        return read_isolated(fmt, path, index=index, name=name)
    return format_module(fmt).read(path, index=index, name=name)


def read_curves(path: str | os.PathLike, *, isolated: bool = True) -> list[Any]:
    """Every curve of a .json, .3dm, .step/.stp, .iges/.igs or .dxf file, in file order.

    The file is read once (STEP, IGES and 3dm: in one child process with the limits of
    :func:`read_curve`, which apply to the whole read), so a file of many curves costs one
    reader start instead of one per curve.  For STEP, IGES and 3dm the curves are those
    ``read_curve(path, index=i)`` gives for i = 0, 1, ...: every edge of a STEP/IGES model,
    every curve object of a 3dm file.  For DXF they are the SPLINEs that have control points
    (fit-point-only SPLINEs are point data, see :func:`read_points`), so when a file holds both
    kinds the positions differ from ``read_curve``'s index, which counts every SPLINE.  A .json
    curve file holds one.

    Raises
    ------
    FormatError
        As :func:`read_curve`; also when the file holds no curve.
    MissingDependencyError
        The optional dependency for the format is not installed.
    """
    fmt = _read_format(path, IMPORT_FORMATS)
    if fmt == "json":
        from .json_ import read_curve_json

        return [read_curve_json(path)]
    if isolated and fmt in ISOLATED_FORMATS:
        require_spec(fmt)
        return list(read_isolated(fmt, path, every=True))
    return list(format_module(fmt).read_all(path))


def read_points(path: str | os.PathLike) -> PointSet:
    """Read given points (and gradients) from .json, .csv, .dxf, airfoil .dat (Selig or
    Lednicer layout) or whitespace .txt/.xyz (see :mod:`fairspline.io.dat`).

    DXF: POINT entities (all of them, in file order) when the first point-carrying entity is
    a POINT; otherwise the vertices of the first LWPOLYLINE / POLYLINE, or the fit points of
    the first SPLINE that has them.  Planar when every z is 0.
    """
    fmt = _read_format(path, POINT_FORMATS)
    if fmt == "json":
        from .json_ import read_points_json

        return read_points_json(path)
    if fmt == "csv":
        from .csv_ import read_points_csv

        return read_points_csv(path)
    if fmt in ("dat", "txt"):
        from . import dat

        return dat.read_points_dat(path) if fmt == "dat" else dat.read_points_txt(path)
    return format_module("dxf").read_points(path)


#: What :func:`read_input` reads.
INPUT_KINDS = ("curve", "points", "target")
#: The source name that means standard input.
STDIN = "-"
#: How standard input is named in error messages.
_STDIN_NAME = "<stdin>"


def read_input(source: str | os.PathLike, *, kind: str, name: str | None = None) -> Any:
    """Read a curve, a point set or a target from a file, or from standard input for ``"-"``.

    The dispatch the command line uses for every input argument:

    - ``"-"``: the whole of ``sys.stdin``.  Curves and targets are native JSON; points are
      JSON when the text starts with ``{``, CSV otherwise.
    - a curve file: ``.json`` or no suffix is native JSON; ``.step/.stp``, ``.iges/.igs``,
      ``.dxf``, ``.3dm`` go to :func:`read_curve`; ``.csv`` is refused (it holds points).
    - a points file: ``.json`` or ``.csv``; no suffix is sniffed like standard input;
      ``.dxf`` goes to :func:`read_points`.
    - a target file: native JSON, whatever the suffix.

    Parameters
    ----------
    source : str or path-like
        A file path, or ``"-"`` (:data:`STDIN`).
    kind : {"curve", "points", "target"}
    name : str, optional
        How messages name the input (e.g. ``"CURVE"`` on the command line); default ``kind``.

    Returns
    -------
    BSpline, PointSet or Target

    Raises
    ------
    FormatError
        A malformed or wrong-format document; the message names the file (``<stdin>``).
    InvalidInputError
        An unknown ``kind``, or a CSV file of points where a curve is expected.
    OSError
        A file that cannot be opened.

    Examples
    --------
    >>> import io, sys
    >>> sys.stdin, saved = io.StringIO("x,y\\n0,0\\n1,1\\n"), sys.stdin
    >>> read_input("-", kind="points").points.tolist()
    [[0.0, 0.0], [1.0, 1.0]]
    >>> sys.stdin = saved
    """
    if kind not in INPUT_KINDS:
        raise InvalidInputError(f"kind must be one of {', '.join(INPUT_KINDS)}; got {kind!r}")
    if isinstance(source, str) and source == STDIN:
        return _read_stdin(kind)
    if kind == "target":
        from .json_ import read_target_json

        return read_target_json(source)
    if kind == "curve":
        return _read_curve_file(source, kind if name is None else name)
    return _read_points_file(source)


def _read_stdin(kind: str) -> Any:
    from . import json_

    limit = input_limits.max_bytes
    text = sys.stdin.read(limit + 1)
    if len(text) > limit:
        raise FormatError(
            f"input must be at most {limit} characters (the input size limit; --max-input-size raises it); got more",
            path=_STDIN_NAME,
        )
    if kind == "points":
        return _points_from_text(text, _STDIN_NAME)
    document = json_.loads(text, path=_STDIN_NAME)
    if kind == "curve":
        return json_.curve_from_dict(document, path=_STDIN_NAME)
    return json_.target_from_dict(document, path=_STDIN_NAME)


def _read_curve_file(path: str | os.PathLike, label: str) -> Any:
    """.json or no suffix: native JSON; .csv: refused (points); CAD suffixes: :func:`read_curve`."""
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        why = _binary_head(path)
        got = "a CSV of points" if why is None else f"{why}, not a CSV or any text"
        raise InvalidInputError(f"{path}: {label} must be a curve file (.json, .step, .iges, .dxf, .3dm); got {got}")
    if suffix in (".json", ""):
        from .json_ import read_curve_json

        return read_curve_json(path)
    return read_curve(path)


def _binary_head(path: str | os.PathLike) -> str | None:
    """Why the start of a file is not text (see :func:`fairspline.io._files.not_text`), or None
    (also when it cannot be read: the caller's message stands)."""
    from ._files import not_text

    try:
        with open(path, "rb") as fh:
            head = fh.read(8192)
    except OSError:
        return None
    return not_text(head, final=len(head) < 8192)


def _read_points_file(path: str | os.PathLike) -> PointSet:
    """.json, .csv; no suffix: sniffed (JSON when it starts with '{'); .dxf: :func:`read_points`.

    JSON and CSV go to their readers directly, so a missing file is the OSError that names it.
    """
    suffix = Path(path).suffix.lower()
    if suffix == "":
        return _points_from_text(read_text(path, encoding="utf-8-sig"), path)
    if suffix == ".csv":
        from .csv_ import read_points_csv

        return read_points_csv(path)
    if suffix == ".json":
        from .json_ import read_points_json

        return read_points_json(path)
    return read_points(path)


def _points_from_text(text: str, path: Any) -> PointSet:
    """Points from JSON text (starting with ``{``) or CSV text."""
    from . import json_
    from .csv_ import parse_points_csv

    if text.lstrip().startswith("{"):
        return json_.points_from_dict(json_.loads(text, path=path), path=path)
    return parse_points_csv(text, path=path)


def _read_format(path: Any, allowed: tuple[str, ...]) -> str:
    try:
        fmt = format_from_path(path, allowed)
    except InvalidInputError as exc:
        suffix = Path(path).suffix or "no suffix"
        raise FormatError(f"file type must be one of {', '.join(allowed)} (by suffix); got {suffix!r}", path=path) from exc
    p = Path(path)
    if not p.is_file():
        raise FormatError("file must exist and be a regular file", path=path)
    if p.stat().st_size == 0:
        raise FormatError(f"file is empty (expected a {fmt} file)", path=path)
    check_size(p)
    return fmt


def to_cubic_beziers(curve: Any, tolerance: float) -> np.ndarray:
    """Cubic Bézier pieces within a certified distance ``tolerance`` of ``curve``.

    See :func:`fairspline.io._bezier.to_cubic_beziers` (the certificate is the convex-hull
    bound of the Bernstein form of the error polynomial).
    """
    from ._bezier import to_cubic_beziers as _impl

    return _impl(curve, tolerance)
