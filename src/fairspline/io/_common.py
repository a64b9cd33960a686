"""Helpers the format modules share (STEP/IGES through OpenCASCADE, DXF, 3dm, SVG).

The format modules import these from here, never from the :mod:`fairspline.io` package, which
imports the format modules (by :mod:`importlib`, on first use): so the imports flow one way.
:func:`require`, :func:`as_3d` and :func:`curve_from_cad` are public as ``fairspline.io.require``
and so on; :func:`choose` is for the format modules only.
"""

from __future__ import annotations

import importlib
from typing import Any

import numpy as np

from ..errors import FormatError, InvalidInputError, MissingDependencyError

__all__ = ["DEFAULT_SVG_TOLERANCE", "require", "curve_from_cad", "as_3d", "choose"]

#: SVG default: the certified Bézier error is at most this fraction of ``curve.size()``.
DEFAULT_SVG_TOLERANCE = 1e-4


def require(module: str, fmt: str, extra: str = "cad") -> Any:
    """Import an optional third-party module or raise :class:`MissingDependencyError`.

    A module that is installed but whose compiled part cannot be mapped for want of memory (the
    isolated readers run under an address-space limit) raises :class:`MemoryError`, not advice
    to install what is there.
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        if not isinstance(exc, ModuleNotFoundError) and any(
            words in str(exc).lower() for words in ("failed to map segment", "cannot allocate memory")
        ):
            raise MemoryError(f"{module} could not be loaded: {exc}") from exc
        raise MissingDependencyError(
            f"{fmt} files need the optional dependency {module!r}: pip install 'fairspline[{extra}]'"
        ) from exc



def curve_from_cad(
    knots: Any,
    points: Any,
    degree: int,
    *,
    weights: Any = None,
    path: Any = None,
    what: str = "curve",
) -> Any:
    """Turn a CAD system's full knot vector, poles and weights into a :class:`BSpline`.

    Weights different from 1 (relative 1e-12) are refused: fairspline curves are
    non-rational.  Three-dimensional poles whose z are all exactly 0 give a planar curve.
    """
    from ..bspline import BSpline

    try:
        p = np.asarray(points, dtype=float)
        k = np.asarray(knots, dtype=float)
    except (TypeError, ValueError) as exc:
        raise FormatError(f"{what} must have numeric knots and control points", path=path) from exc
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        if w.size and not np.all(np.abs(w - 1.0) <= 1e-12):
            raise FormatError(
                f"{what} is rational (weights from {w.min():.6g} to {w.max():.6g}); only non-rational "
                "B-splines (all weights 1) can be read",
                path=path,
                field="weights",
            )
    if p.ndim == 2 and p.shape[1] == 3 and p.shape[0] and np.all(p[:, 2] == 0.0):
        p = p[:, :2]
    if not (np.all(np.isfinite(k)) and np.all(np.isfinite(p))):
        raise FormatError(f"{what} must have finite knots and control points", path=path)
    from .json_ import check_curve_numbers

    check_curve_numbers(k, p, int(degree), path=path)
    try:
        return BSpline(k, p, int(degree))
    except InvalidInputError as exc:
        raise FormatError(f"{what} is not a valid B-spline: {exc}", path=path) from exc


def as_3d(points: np.ndarray) -> np.ndarray:
    """Control points as (n, 3): planar curves get z = 0."""
    p = np.asarray(points, dtype=float)
    return p if p.shape[1] == 3 else np.c_[p, np.zeros(len(p))]


def choose(items: list, index: int | None, name: str | None, *, path: Any, what: str = "curve") -> Any:
    """Pick from ``[(name or tuple of names, item), ...]`` by index or name.

    FormatError when the file has no item, the index is out of range or no name matches.
    """
    if not items:
        raise FormatError(f"file contains no {what}", path=path)
    if name is not None:
        for n, item in items:
            if n == name or (isinstance(n, tuple) and name in n):
                return item
        names = sorted({x for n, _ in items for x in (n if isinstance(n, tuple) else (n,)) if x})
        raise FormatError(f"file has no {what} named {name!r} (names: {names})", path=path)
    i = 0 if index is None else index
    if i >= len(items):
        raise FormatError(f"file has {len(items)} {what}(s); got index {i}", path=path)
    return items[i][1]
