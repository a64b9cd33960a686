"""Native JSON files: curves, point sets and targets (SPEC.md §8).

Three documents, each tagged with ``format`` and an integer ``version``::

    {"format": "fairspline.curve", "version": 1, "degree": 5,
     "knots": [-5, -4, ...], "control_points": [[x, y], ...], "closed": false, "meta": {}}
    {"format": "fairspline.points", "version": 1, "points": [[x, y], ...],
     "gradients": [[dx, dy] | null, ...], "closed": false}
    {"format": "fairspline.target", "version": 1, "kind": "polynomial", ...}

Numbers are written with ``repr`` precision (17 significant digits), so a curve read back is
bit-identical.  Readers refuse unknown formats, versions newer than :data:`VERSION` and
malformed content with :class:`~fairspline.errors.FormatError`, which names the file and the
offending field.  Writers go through :func:`~fairspline._files.atomic_write`: a temporary
file renamed into place, never replacing an existing file without ``force``.
"""

from __future__ import annotations

import itertools
import json
import os
from typing import Any

import numpy as np

from .._files import atomic_write
from .._target_rules import TARGET_FORMAT
from ..bspline import MAX_DEGREE as _MAX_DEGREE
from ..bspline import BSpline
from ..errors import FairsplineError, FormatError, InvalidInputError
from ._files import PointSet, named_parametrization, read_text

__all__ = [
    "VERSION",
    "CURVE_FORMAT",
    "POINTS_FORMAT",
    "TARGET_FORMAT",
    "curve_to_dict",
    "curve_from_dict",
    "read_curve_json",
    "write_curve_json",
    "points_to_dict",
    "points_from_dict",
    "read_points_json",
    "write_points_json",
    "target_to_dict",
    "target_from_dict",
    "read_target_json",
    "write_target_json",
    "read_json_document",
    "dumps",
    "loads",
    "MAX_DEPTH",
    "MAX_DEGREE",
    "MAX_MAGNITUDE",
    "MIN_KNOT_SPAN",
    "check_depth",
    "check_curve_numbers",
]

#: The newest version of each document this module reads and the one it writes.
VERSION = 1
CURVE_FORMAT = "fairspline.curve"
POINTS_FORMAT = "fairspline.points"

#: Deepest nesting of arrays and objects a document may have.  The native documents nest
#: three levels (plus what ``meta`` holds); the limit keeps every reader, writer and the
#: editor's answers far from Python's recursion limit.
MAX_DEPTH = 64

#: Highest degree a curve file may give: the one rule of :data:`fairspline.bspline.MAX_DEGREE`
#: (15, the compiled core's limit; OpenCASCADE allows 25), so a file is refused for the same
#: degrees as a constructed curve.
MAX_DEGREE = _MAX_DEGREE
#: Largest magnitude of a knot or a coordinate read from a file.  Curvature takes the cube of
#: first derivatives, so beyond this the analysis would overflow to infinity.
MAX_MAGNITUDE = 1e50
#: Smallest non-zero knot span read from a file: derivatives of order p scale like span**-p, and
#: tinier spans overflow them (and underflow span**p to 0) -- the "tiny knot domain" files.
MIN_KNOT_SPAN = 1e-20

# Relative tolerance (of the curve's size) below which the derivatives 0 ... degree - 1 at the
# two domain ends count as equal, so the curve is flagged "closed" in its file.
_CLOSED_RTOL = 1e-9


# ---------------------------------------------------------------------- helpers
def dumps(document: dict) -> str:
    """Serialize a document as strict JSON (NaN and infinity refused), newline-terminated.

    One top-level field per line and one row of an array of rows per line: readable, and
    written by the C encoder (``indent`` would switch to the pure-Python one, 20 times slower
    on large point sets).

    Examples
    --------
    >>> print(dumps({"format": "x", "points": [[0.0, 1.0], [2.0, 3.5]]}), end="")
    {
     "format": "x",
     "points": [[0.0, 1.0],
      [2.0, 3.5]]
    }
    """
    parts = []
    try:
        for key, value in document.items():
            if isinstance(value, dict):
                text = json.dumps(value, allow_nan=False, ensure_ascii=False, indent=1).replace("\n", "\n ")
            else:
                text = json.dumps(value, allow_nan=False, ensure_ascii=False)
                if isinstance(value, list) and value and any(isinstance(v, list) for v in value[:1] + value[-1:]):
                    text = text.replace("], ", "],\n  ").replace("null, ", "null,\n  ")
            parts.append(f" {json.dumps(str(key))}: {text}")
    except ValueError as exc:
        raise InvalidInputError(f"document must contain only finite numbers; got {exc}") from exc
    except TypeError as exc:
        raise InvalidInputError(f"document must hold only JSON values (dict, list, str, number, bool, None); got {exc}") from exc
    return "{\n" + ",\n".join(parts) + "\n}\n"


def _finite_list(arr: np.ndarray) -> list:
    return np.asarray(arr, dtype=float).tolist()


def _reject_constant(token: str) -> float:
    raise ValueError(f"{token} is not valid JSON")


def read_json_document(path: str | os.PathLike) -> Any:
    """Parse a JSON file strictly (NaN / Infinity are refused); errors name the file and line."""
    return loads(read_text(path), path=path)


def loads(text: str, *, path: Any = None) -> Any:
    """Parse JSON text strictly: NaN and Infinity are refused (the counterpart of :func:`dumps`).

    Parameters
    ----------
    text : str
    path : str or path-like, optional
        Named in error messages (``"<stdin>"`` for standard input).

    Raises
    ------
    FormatError
        Empty text, invalid JSON (with line and column) or a non-finite constant.

    Examples
    --------
    >>> loads('{"a": [1, 2.5]}')
    {'a': [1, 2.5]}
    """
    if not text.strip():
        raise FormatError("file must hold a JSON document; got an empty file", path=path)
    try:
        document = json.loads(text, parse_constant=_reject_constant)
    except RecursionError:
        raise FormatError(f"file must nest arrays and objects at most {MAX_DEPTH} deep; got far deeper", path=path) from None
    except json.JSONDecodeError as exc:
        raise FormatError(f"file must be valid JSON; got {exc.msg} at line {exc.lineno} column {exc.colno}", path=path) from exc
    except ValueError as exc:  # NaN / Infinity
        raise FormatError(f"file must be strict JSON with finite numbers; got {exc}", path=path) from exc
    check_depth(document, path=path)
    return document


def check_depth(value: Any, *, path: Any = None, limit: int = MAX_DEPTH) -> None:
    """Refuse a JSON value nested deeper than ``limit`` (FormatError naming ``path``).

    Iterative, so any depth is measured without recursion; lists of numbers (rows of points)
    are passed over at C speed.

    >>> check_depth([[1, 2], {"a": [3]}])
    >>> check_depth([[[0]]], limit=2)
    Traceback (most recent call last):
    ...
    fairspline.errors.FormatError: document must nest arrays and objects at most 2 deep; got deeper
    """
    stack: list[tuple[Any, int]] = [(value, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: Any = item.values()
        elif isinstance(item, list):
            if set(map(type, item)) <= {int, float}:
                if depth > limit:
                    break
                continue
            children = item
        else:
            continue
        if depth > limit:
            break
        stack.extend((c, depth + 1) for c in children if isinstance(c, (list, dict)))
    else:
        return
    raise FormatError(f"document must nest arrays and objects at most {limit} deep; got deeper", path=path)


def _check_header(d: Any, expected: str, path: Any) -> None:
    if not isinstance(d, dict):
        raise FormatError(f"document must be a JSON object; got {type(d).__name__}", path=path)
    fmt = d.get("format")
    if fmt != expected:
        raise FormatError(f"format must be {expected!r}; got {fmt!r}", path=path, field="format")
    version = d.get("version")
    if isinstance(version, bool) or not isinstance(version, int):
        raise FormatError(f"version must be an integer; got {version!r}", path=path, field="version")
    if version < 1 or version > VERSION:
        raise FormatError(
            (f"version must be {VERSION} (this fairspline reads version {VERSION}); got {version}" if VERSION == 1
             else f"version must be between 1 and {VERSION} (this fairspline reads up to {VERSION}); got {version}"),
            path=path,
            field="version",
        )


def _array(value: Any, field: str, path: Any, *, ndim: int) -> np.ndarray:
    """A finite float array of the given rank from JSON lists (bools and strings refused).

    The checks run at C speed (``set(map(type, ...))``), so reading a million points costs
    little more than parsing them.
    """

    def bad(rule: str, got: Any) -> FormatError:
        text = repr(got)
        text = text if len(text) <= 60 else text[:57] + "..."
        return FormatError(f"{field} must {rule}; got {text}", path=path, field=field)

    if not isinstance(value, list):
        raise bad("be a list", value)
    if ndim == 2:
        if not set(map(type, value)) <= {list}:
            raise bad("be a list of [x, y] or [x, y, z] lists", next(v for v in value if type(v) is not list))
        lengths = set(map(len, value))
        if len(lengths) > 1:
            raise bad("have rows of one length", sorted(lengths))
        flat: Any = list(itertools.chain.from_iterable(value))
    else:
        flat = value
    types = set(map(type, flat))
    if not types <= {int, float}:
        raise bad("contain only numbers", next(x for x in flat if type(x) not in (int, float)))
    arr = np.array(value, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise bad("contain only finite numbers", arr[~np.isfinite(arr)][0])
    if ndim == 2 and arr.size == 0:
        arr = arr.reshape(0, 2)
    return arr


def _meta(d: dict, path: Any) -> dict:
    meta = d.get("meta", {})
    if meta is None:
        return {}
    if not isinstance(meta, dict):
        raise FormatError(f"meta must be an object; got {type(meta).__name__}", path=path, field="meta")
    return dict(meta)


def _closed_flag(d: dict, path: Any) -> bool:
    closed = d.get("closed", False)
    if not isinstance(closed, bool):
        raise FormatError(f"closed must be true or false; got {closed!r}", path=path, field="closed")
    return closed


def _is_closed(curve: BSpline) -> bool:
    """True when R and its first degree - 1 derivatives agree at both domain ends."""
    a, b = curve.domain
    with np.errstate(all="ignore"):
        d = curve.derivatives(np.array([a, b]), max(curve.degree - 1, 0))
        scale = max(curve.size(), np.finfo(float).tiny)
        h = np.float64((b - a) / max(curve.n_segments, 1))
        # derivative nu scales like size / h**nu; compare each at its own scale.  On a tiny
        # domain h**nu underflows to 0 (the tolerance is then infinite) and the derivatives may
        # overflow: a non-finite difference is never "equal".
        for nu in range(d.shape[0]):
            gap = float(np.linalg.norm(d[nu, 0] - d[nu, 1]))
            if not np.isfinite(gap) or gap > _CLOSED_RTOL * scale / h**nu:
                return False
    return True


# ---------------------------------------------------------------------- curves
def curve_to_dict(curve: BSpline, meta: dict | None = None) -> dict:
    """The ``fairspline.curve`` document of a curve (SPEC.md §8).

    ``closed`` is true when the curve's end points and derivatives up to degree - 1 agree
    (a periodic curve); ``meta`` is copied as given and must be JSON-serializable.

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> d = curve_to_dict(BSpline.uniform(np.c_[np.arange(7.0), np.zeros(7)]))
    >>> d["format"], d["version"], d["degree"], d["knots"][:3], d["closed"]
    ('fairspline.curve', 1, 5, [-5.0, -4.0, -3.0], False)
    """
    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline.BSpline; got {type(curve).__name__}")
    if meta is not None and not isinstance(meta, dict):
        raise InvalidInputError(f"meta must be a dict; got {type(meta).__name__}")
    return {
        "format": CURVE_FORMAT,
        "version": VERSION,
        "degree": int(curve.degree),
        "knots": _finite_list(curve.knots),
        "control_points": _finite_list(curve.control_points),
        "closed": _is_closed(curve),
        "meta": dict(meta or {}),
    }


def curve_from_dict(d: Any, *, path: str | os.PathLike | None = None) -> BSpline:
    """Rebuild a :class:`~fairspline.BSpline` from a ``fairspline.curve`` document.

    Raises
    ------
    FormatError
        Wrong ``format``, a future ``version``, or a missing / malformed field (named in the
        message and in ``.field``), including knots and control points that do not make a
        valid B-spline.
    """
    _check_header(d, CURVE_FORMAT, path)
    for key in ("degree", "knots", "control_points"):
        if key not in d:
            raise FormatError(f"{key} must be present; got no {key!r} field", path=path, field=key)
    degree = d["degree"]
    if isinstance(degree, bool) or not isinstance(degree, int) or degree < 1:
        raise FormatError(f"degree must be an integer >= 1; got {degree!r}", path=path, field="degree")
    knots = _array(d["knots"], "knots", path, ndim=1)
    cp = _array(d["control_points"], "control_points", path, ndim=2)
    _closed_flag(d, path)
    _meta(d, path)
    check_curve_numbers(knots, cp, degree, path=path)
    try:
        return BSpline(knots, cp, degree)
    except InvalidInputError as exc:
        text = str(exc)
        field = "knots" if text.startswith("knots") else "control_points" if text.startswith("control_points") else "degree"
        raise FormatError(text, path=path, field=field) from exc


def check_curve_numbers(knots: Any, points: Any, degree: int, *, path: Any = None) -> None:
    """Refuse knots, control points and degrees a file may hold but no computation survives.

    FormatError (naming ``path`` and the field) for a degree above :data:`MAX_DEGREE`, a knot
    or coordinate beyond :data:`MAX_MAGNITUDE` in magnitude, or a non-zero knot span below
    :data:`MIN_KNOT_SPAN`.  Shared by the JSON and CAD readers.

    >>> check_curve_numbers([0, 0, 1e-30, 1e-30], [[0, 0], [1, 1]], 1)
    Traceback (most recent call last):
    ...
    fairspline.errors.FormatError: knots must have non-zero spans of at least 1e-20; got a span of 1e-30
    """
    if int(degree) > MAX_DEGREE:
        raise FormatError(f"degree must be at most {MAX_DEGREE}; got {int(degree)}", path=path, field="degree")
    k = np.asarray(knots, dtype=float).ravel()
    p = np.asarray(points, dtype=float)
    for name, arr in (("knots", k), ("control_points", p)):
        if arr.size and float(np.max(np.abs(arr))) > MAX_MAGNITUDE:
            big = float(np.max(np.abs(arr)))
            raise FormatError(f"{name} must be at most {MAX_MAGNITUDE:g} in magnitude; got {big:.3g}", path=path, field=name)
    spans = np.diff(k)
    spans = spans[spans > 0]
    if spans.size and float(spans.min()) < MIN_KNOT_SPAN:
        raise FormatError(
            f"knots must have non-zero spans of at least {MIN_KNOT_SPAN:g}; got a span of {float(spans.min()):.3g}",
            path=path,
            field="knots",
        )


def read_curve_json(path: str | os.PathLike) -> BSpline:
    """Read a ``fairspline.curve`` JSON file."""
    return curve_from_dict(read_json_document(path), path=path)


def write_curve_json(curve: BSpline, path: str | os.PathLike, *, force: bool = False, meta: dict | None = None) -> None:
    """Write ``curve`` as a ``fairspline.curve`` JSON file, atomically (see module notes).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> from fairspline import BSpline
    >>> c = BSpline.uniform(np.array([[0, 0], [1, 2], [3, 3], [5, 3], [7, 2], [8, 0], [9, -1.0]]))
    >>> p = os.path.join(tempfile.mkdtemp(), "c.json")
    >>> write_curve_json(c, p)
    >>> read_curve_json(p).allclose(c, tol=0)
    True
    """
    atomic_write(path, dumps(curve_to_dict(curve, meta)), force=force)


# ---------------------------------------------------------------------- points
def points_to_dict(pointset: PointSet) -> dict:
    """The ``fairspline.points`` document of a :class:`~fairspline.io.PointSet`.

    ``gradients`` is always written: one ``[dx, dy]`` or ``null`` per point.
    """
    if not isinstance(pointset, PointSet):
        raise InvalidInputError(f"pointset must be a fairspline.io.PointSet; got {type(pointset).__name__}")
    pts = np.asarray(pointset.points, dtype=float)
    m = pts.shape[0]
    grads = pointset.gradients if pointset.gradients is not None else [None] * m
    if len(grads) != m:
        raise InvalidInputError(f"gradients must have one entry per point ({m}); got {len(grads)}")
    return {
        "format": POINTS_FORMAT,
        "version": VERSION,
        "points": _finite_list(pts),
        "gradients": [None if g is None else _finite_list(g) for g in grads],
        "closed": bool(pointset.closed),
        **({"parametrization": pointset.parametrization} if pointset.parametrization is not None else {}),
        "meta": dict(pointset.meta or {}),
    }


def points_from_dict(d: Any, *, path: str | os.PathLike | None = None) -> PointSet:
    """Rebuild a :class:`~fairspline.io.PointSet` from a ``fairspline.points`` document.

    A ``gradients`` list of only ``null`` (or a missing one) gives ``gradients=None``.
    """
    _check_header(d, POINTS_FORMAT, path)
    if "points" not in d:
        raise FormatError("points must be present; got no 'points' field", path=path, field="points")
    pts = _array(d["points"], "points", path, ndim=2)
    if pts.shape[0] < 1 or pts.shape[1] not in (2, 3):
        raise FormatError(f"points must have shape (m, 2) or (m, 3) with m >= 1; got {pts.shape}", path=path, field="points")
    m, dim = pts.shape
    raw = d.get("gradients")
    gradients: list | None = None
    if raw is not None:
        if not isinstance(raw, list) or len(raw) != m:
            n = len(raw) if isinstance(raw, list) else type(raw).__name__
            raise FormatError(f"gradients must be a list with one entry per point ({m}); got {n}", path=path, field="gradients")
        gradients = []
        for i, g in enumerate(raw):
            if g is None:
                gradients.append(None)
                continue
            field = f"gradients[{i}]"
            arr = _array(g, field, path, ndim=1)
            if arr.shape != (dim,):
                raise FormatError(f"{field} must have {dim} components; got {len(g)}", path=path, field=field)
            gradients.append(arr)
        if all(g is None for g in gradients):
            gradients = None
    return PointSet(points=pts, gradients=gradients, closed=_closed_flag(d, path), meta=_meta(d, path),
                    parametrization=named_parametrization(d.get("parametrization"), path))


def read_points_json(path: str | os.PathLike) -> PointSet:
    """Read a ``fairspline.points`` JSON file."""
    return points_from_dict(read_json_document(path), path=path)


def write_points_json(pointset: PointSet, path: str | os.PathLike, *, force: bool = False) -> None:
    """Write a point set as a ``fairspline.points`` JSON file, atomically."""
    atomic_write(path, dumps(points_to_dict(pointset)), force=force)


# ---------------------------------------------------------------------- targets
def target_to_dict(target: Any) -> dict:
    """The ``fairspline.target`` document of a :class:`fairspline.targets.Target`.

    Uses ``target.to_dict()`` and adds the ``format`` / ``version`` header when absent.
    """
    to_dict = getattr(target, "to_dict", None)
    if not callable(to_dict):
        raise InvalidInputError(f"target must be a fairspline.targets.Target; got {type(target).__name__}")
    d = dict(to_dict())
    d.setdefault("format", TARGET_FORMAT)
    d.setdefault("version", VERSION)
    if "kind" not in d:
        raise InvalidInputError(f"target.to_dict() must give a 'kind'; got keys {sorted(d)}")
    return d


def target_from_dict(d: Any, *, path: str | os.PathLike | None = None) -> Any:
    """Rebuild a target from a ``fairspline.target`` document via ``Target.from_dict``."""
    _check_header(d, TARGET_FORMAT, path)
    if not isinstance(d.get("kind"), str):
        raise FormatError(f"kind must be a string naming the target; got {d.get('kind')!r}", path=path, field="kind")
    from ..targets import Target

    try:
        return Target.from_dict(d)
    except FormatError as exc:
        if exc.path is None:
            raise FormatError(str(exc), path=path, field=exc.field) from exc
        raise
    except (FairsplineError, KeyError, TypeError, ValueError) as exc:
        raise FormatError(f"target must be a valid {d['kind']!r} target; got {exc}", path=path, field="kind") from exc


def read_target_json(path: str | os.PathLike) -> Any:
    """Read a ``fairspline.target`` JSON file."""
    return target_from_dict(read_json_document(path), path=path)


def write_target_json(target: Any, path: str | os.PathLike, *, force: bool = False) -> None:
    """Write a target as a ``fairspline.target`` JSON file, atomically."""
    atomic_write(path, dumps(target_to_dict(target)), force=force)
