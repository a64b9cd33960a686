"""Input coercion and checking: the one place public entry points turn user data into arrays.

Every function raises :class:`~fairspline.errors.InvalidInputError` with a message of the form
``<name> must <rule>; got <actual>`` and returns fresh float64 arrays (never views of the
caller's data), so no caller can later change what a frozen object holds.
"""

from __future__ import annotations

import math
import numbers
import sys
from typing import Any, TypeVar

import numpy as np

from .errors import InvalidInputError

__all__ = [
    "as_points",
    "as_knots",
    "as_params",
    "as_vector",
    "as_int",
    "as_positive_float",
    "as_choice",
    "as_float",
    "check_curve",
    "MAX_DEGREE",
    "as_degree",
    "MAX_SAMPLES",
    "as_samples",
    "MAX_CONTROL_POINTS",
    "curve_limits",
    "check_control_point_count",
]

#: Highest degree a curve may have: the compiled core's limit (its fixed-size basis tables
#: hold degree 0 to 15), applied on both backends and by the file readers, so a curve that is
#: built is one every computation takes.  The paper's curves are quintic.
MAX_DEGREE = 15

_C = TypeVar("_C")


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def _float_array(value: Any, name: str, what: str) -> np.ndarray:
    """A fresh float64 copy of ``value``; complex, boolean and non-numeric data are refused
    rather than cast (a cast would silently drop imaginary parts or turn True into 1.0)."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be {what}; got {_describe(value)}") from exc
    if raw.dtype.kind not in "iuf" and not (raw.dtype.kind == "O" and raw.size == 0):
        if raw.dtype.kind == "c":
            raise InvalidInputError(f"{name} must be real numbers; got complex values (dtype {raw.dtype})")
        if raw.dtype.kind == "b":
            raise InvalidInputError(f"{name} must be {what}; got booleans (dtype bool)")
        if raw.dtype.kind != "O":
            raise InvalidInputError(f"{name} must be {what}; got {_describe(value)}")
    try:
        return np.array(raw, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be {what}; got {_describe(value)}") from exc


def as_points(
    value: Any,
    name: str = "points",
    *,
    min_count: int = 1,
    dims: tuple[int, ...] = (2, 3),
    rule_suffix: str = "",
) -> np.ndarray:
    """Return ``value`` as a fresh finite float64 array of shape (n, d) with d in ``dims``."""
    arr = _float_array(value, name, "an array of numbers")
    dim_text = " or ".join(f"(n, {d})" for d in dims)
    if arr.ndim != 2 or arr.shape[1] not in dims or arr.shape[0] < min_count:
        rule = f"{name} must have shape {dim_text}"
        if min_count > 1:
            rule += f" with n >= {min_count}{rule_suffix}"
        raise InvalidInputError(f"{rule}; got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0][0])
        raise InvalidInputError(f"{name} must be finite; got {arr[bad].tolist()} at index {bad}")
    return arr


def as_vector(value: Any, name: str, *, dim: int | None = None, nonzero: bool = False) -> np.ndarray:
    """Return ``value`` as a finite float64 1-D vector (of length ``dim`` when given)."""
    arr = _float_array(value, name, "a vector of numbers")
    if arr.ndim != 1 or (dim is not None and arr.shape[0] != dim):
        want = f"length {dim}" if dim is not None else "one dimension"
        raise InvalidInputError(f"{name} must be a vector of {want}; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite; got {arr.tolist()}")
    if nonzero and not np.any(arr):
        raise InvalidInputError(f"{name} must be non-zero; got {arr.tolist()}")
    return arr


def as_knots(value: Any, name: str = "knots") -> np.ndarray:
    """Return a finite, non-decreasing 1-D float64 knot vector."""
    arr = _float_array(value, name, "an array of numbers")
    if arr.ndim != 1:
        raise InvalidInputError(f"{name} must be one-dimensional; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        bad = int(np.argmax(~np.isfinite(arr)))
        raise InvalidInputError(f"{name} must be finite; got {float(arr[bad])!r} at index {bad}")
    d = np.diff(arr)
    if np.any(d < 0):
        i = int(np.argmax(d < 0))
        raise InvalidInputError(
            f"{name} must be non-decreasing; got {name}[{i}] = {float(arr[i])!r} > {name}[{i + 1}] = {float(arr[i + 1])!r}"
        )
    return arr


def as_params(value: Any, name: str = "t") -> tuple[np.ndarray, bool]:
    """Return (1-D float64 array, was_scalar) for a scalar or array of parameters."""
    arr = _float_array(value, name, "a number or an array of numbers")
    scalar = arr.ndim == 0
    if arr.ndim > 1:
        raise InvalidInputError(f"{name} must be a scalar or one-dimensional; got shape {arr.shape}")
    arr = np.atleast_1d(arr)
    if not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{name} must be finite; got {_describe(arr[~np.isfinite(arr)][:3].tolist())}")
    return arr, scalar


def as_int(value: Any, name: str, *, minimum: int | None = None, maximum: int | None = None) -> int:
    """Return ``value`` as an int; booleans and non-integral numbers are refused."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        if isinstance(value, numbers.Real) and not isinstance(value, bool) and float(value).is_integer():
            value = math.trunc(value)  # exact for an integral value, and typed for numbers.Real
        else:
            raise InvalidInputError(f"{name} must be an integer; got {_describe(value)}")
    value = int(value)
    if minimum is not None and value < minimum:
        raise InvalidInputError(f"{name} must be >= {minimum}; got {value}")
    if maximum is not None and value > maximum:
        raise InvalidInputError(f"{name} must be <= {maximum}; got {value}")
    return value


def as_degree(value: Any, name: str = "degree") -> int:
    """Return ``value`` as a supported degree: an integer, >= 1 and <= :data:`MAX_DEGREE`."""
    degree = as_int(value, name, minimum=1)
    if degree > MAX_DEGREE:
        raise InvalidInputError(f"{name} must be 1 to MAX_DEGREE = {MAX_DEGREE} (the supported degrees); got {degree}")
    return degree


#: Most samples one call computes: stations of a profile, a fairing or a plot, or samples per
#: knot span times the spans for analyze and deviation.  A profile holds 6 + 3 d floats per
#: station (96 bytes planar), so this keeps a result near 1 GB and a call within seconds to
#: minutes; beyond it a count is refused before any work, the same way on every path.
MAX_SAMPLES = 10_000_000


def as_samples(value: Any, name: str = "samples", *, minimum: int = 2, spans: int | None = None) -> int:
    """Return ``value`` as a sample count within :data:`MAX_SAMPLES`, checked before any work.

    ``spans`` (for counts per knot span) makes the limit ``value * spans <= MAX_SAMPLES``.
    """
    samples = as_int(value, name, minimum=minimum)
    if spans is None:
        if samples > MAX_SAMPLES:
            raise InvalidInputError(f"{name} must be <= MAX_SAMPLES = {MAX_SAMPLES} (the sample limit); got {samples}")
    elif samples * max(int(spans), 1) > MAX_SAMPLES:
        spans = max(int(spans), 1)
        raise InvalidInputError(
            f"{name} must be <= {max(MAX_SAMPLES // spans, 1)} per span (MAX_SAMPLES = {MAX_SAMPLES} "
            f"in all, the sample limit, over {spans} spans); got {samples}"
        )
    return samples


#: The control-point limit by default: 100,000, a curve ``analyze`` takes a few seconds over
#: (2 million took more than 40 s).  The web server's per-request limit is smaller
#: (``fairspline.web.models.MAX_CONTROL_POINTS`` = 4,000): it answers while a user drags.
MAX_CONTROL_POINTS = 100_000


class _CurveLimits:
    """The control-point limit in force for every constructed curve (files included)."""

    def __init__(self) -> None:
        self.max_control_points = MAX_CONTROL_POINTS


#: ``fairspline.bspline.curve_limits.max_control_points = n`` raises (or lowers) the limit for
#: the process; the command line's ``--max-control-points N`` sets it.
curve_limits = _CurveLimits()


def check_control_point_count(count: int, name: str = "control_points") -> None:
    """Refuse more control points than ``curve_limits.max_control_points``, saying how to raise it."""
    limit = curve_limits.max_control_points
    if count > limit:
        raise InvalidInputError(
            f"{name} must number at most {limit} (the control-point limit; "
            f"fairspline.bspline.curve_limits.max_control_points or --max-control-points raises it); got {count}"
        )


def as_positive_float(value: Any, name: str, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite float > 0 (>= 0 with ``allow_zero``)."""
    if isinstance(value, bool):
        raise InvalidInputError(f"{name} must be a number; got {value!r}")
    try:
        x = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number; got {_describe(value)}") from exc
    if not np.isfinite(x) or x < 0 or (x == 0 and not allow_zero):
        rule = ">= 0" if allow_zero else "> 0"
        raise InvalidInputError(f"{name} must be a finite number {rule}; got {value!r}")
    return x


def as_choice(value: Any, name: str, choices: tuple[str, ...]) -> str:
    """Return ``value`` if it is one of ``choices``."""
    if not isinstance(value, str) or value not in choices:
        options = ", ".join(repr(c) for c in choices)
        raise InvalidInputError(f"{name} must be one of {options}; got {_describe(value)}")
    return value


def as_float(value: Any, name: str) -> float:
    """Return ``value`` as a finite float (booleans and non-numbers are refused)."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise InvalidInputError(f"{name} must be a finite number; got {_describe(value)}")
    x = float(value)
    if not np.isfinite(x):
        raise InvalidInputError(f"{name} must be a finite number; got {x!r}")
    return x


def _is_bspline(value: Any) -> bool:
    # bspline.py builds on this module, so it cannot be imported here (the layers run
    # bspline -> _validate); no BSpline can exist before its module is loaded, so the loaded
    # module's class is the one to test against.
    module = sys.modules.get("fairspline.bspline")
    return module is not None and isinstance(value, module.BSpline)


def check_curve(
    curve: _C,
    name: str = "curve",
    *,
    planar: str | None = None,
    min_degree: int = 1,
    degree_reason: str = "",
) -> _C:
    """The one check of a curve argument used by every public entry point: a fairspline.BSpline.

    ``planar`` (a reason, may be "") requires dimension 2; ``min_degree`` with its reason
    requires that degree.
    """
    if not _is_bspline(curve):
        raise InvalidInputError(f"{name} must be a fairspline.BSpline; got {type(curve).__name__}")
    c: Any = curve
    if planar is not None and c.dimension != 2:
        raise InvalidInputError(f"{name} must be planar (dimension 2){planar}; got dimension {c.dimension}")
    if c.degree < min_degree:
        raise InvalidInputError(f"{name} must have degree >= {min_degree}{degree_reason}; got degree {c.degree}")
    return curve
