"""The rules of :mod:`fairspline.targets`: its kinds, spaces and document constants, and the checks
every target keeps whichever way it is built.

Private to the package, below :mod:`fairspline.targets` (which re-exports the constants): the
target constructors, :meth:`~fairspline.targets.Target.from_dict` and
:func:`~fairspline.targets.from_options` check through here, so the API, the CLI, the editor and
batch refuse the same targets with the same words.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from . import _validate
from .errors import InvalidInputError

__all__ = [
    "TARGET_FORMAT",
    "TARGET_VERSION",
    "KINDS",
    "SPACES",
    "SMOOTHING_WINDOWS",
    "DEFAULT_SAMPLES",
    "PARAMETER_COUNTS",
    "FIXED_SPACES",
    "CHECK_STATIONS",
    "TORSION_KINDS",
    "OPTION_KINDS",
    "OPTION_PARAMETERS",
    "AUTO_SPACES",
    "check_s_bar",
    "reciprocal",
    "parameters_array",
    "sample_table",
    "check_parameters",
    "check_space",
    "check_window",
    "check_curvature",
    "option_space",
]

#: The target document (SPEC §8): its ``format`` and the newest ``version`` this fairspline writes.
TARGET_FORMAT = "fairspline.target"
TARGET_VERSION = 1
KINDS = ("polynomial", "arc", "clothoid", "log_aesthetic", "samples")
SPACES = ("radius", "curvature", "torsion")
#: The kinds a torsion target (``space="torsion"``, a tau_hat(s_bar) distribution) may take: a
#: polynomial or samples give tau_hat itself, a log-aesthetic one the torsion radius 1 / tau_hat.
TORSION_KINDS = ("polynomial", "log_aesthetic", "samples")
#: The windows of Eq. (16): g1 ... g4 average 3, 5, 7 and 9 neighbouring values.
SMOOTHING_WINDOWS = (3, 5, 7, 9)
#: Stations (equally spaced in arc length, ends included) at which distributions are sampled.
DEFAULT_SAMPLES = 201
#: How many parameters each kind of fixed form takes.
PARAMETER_COUNTS = {"arc": 1, "clothoid": 2, "log_aesthetic": 3}
#: The one space of each kind whose formula is written in one space only.
FIXED_SPACES = {"arc": "radius", "clothoid": "curvature", "log_aesthetic": "radius"}
#: Stations (ends included) at which every target must have a finite curvature.
CHECK_STATIONS = 1001

#: The families :func:`fairspline.targets.from_options` builds; the first two are fitted to a curve.
OPTION_KINDS = ("polynomial_fit", "smoothed", "polynomial", "arc", "clothoid", "log_aesthetic", "samples")
#: Each family's options for :func:`fairspline.targets.from_options`: (required, optional).
OPTION_PARAMETERS: dict[str, tuple[frozenset[str], frozenset[str]]] = {
    kind: (frozenset(required), frozenset(optional)) for kind, required, optional in (
        ("polynomial_fit", ("degree",), ("space", "samples", "radius_limit", "quantity")),
        ("smoothed", (), ("window", "iterations", "space", "samples", "radius_limit", "quantity")),
        ("polynomial", ("coefficients",), ("space", "quantity")),
        ("arc", ("radius",), ()),
        ("clothoid", ("curvature_start", "curvature_end"), ()),
        ("log_aesthetic", ("alpha", "radius_start", "radius_end"), ()),
        ("samples", ("s", "values"), ("space", "quantity")),
    )
}
#: What ``space="auto"`` means for the families with no curve to look at: a polynomial's
#: coefficients give the radius (the paper's space); samples give the curvature (sampled values
#: may pass through zero, at an inflection).  The fitted families detect an inflection instead.
AUTO_SPACES = {"polynomial": "radius", "samples": "curvature"}


def check_s_bar(s_bar: Any) -> tuple[np.ndarray, bool]:
    """Stations s_bar in [0, 1] (to 1e-9, then clipped) and whether a scalar was given."""
    sb, scalar = _validate.as_params(s_bar, "s_bar")
    if np.any((sb < -1e-9) | (sb > 1 + 1e-9)):
        bad = sb[(sb < -1e-9) | (sb > 1 + 1e-9)][0]
        raise InvalidInputError(f"s_bar must lie in [0, 1] (normalized arc length); got {bad!r}")
    return np.clip(sb, 0.0, 1.0), scalar


def reciprocal(x: np.ndarray) -> np.ndarray:
    """1 / x with 1 / 0 = +inf (no warning): radius of zero curvature and vice versa."""
    with np.errstate(divide="ignore"):
        return np.where(x == 0, np.inf, 1.0 / np.where(x == 0, 1.0, x))


def parameters_array(parameters: Any) -> np.ndarray:
    """A target's kind-specific numbers as a finite, read-only vector (empty for None)."""
    params = np.zeros(0) if parameters is None else np.array(parameters, dtype=float).ravel()
    if not np.all(np.isfinite(params)):
        raise InvalidInputError(f"parameters must be finite; got {params.tolist()}")
    params.setflags(write=False)
    return params


def sample_table(space: str, s_bar: Any, values: Any) -> tuple[np.ndarray, np.ndarray]:
    """A ``samples`` target's stations and values, checked and read-only."""
    if s_bar is None or values is None:
        raise InvalidInputError("s_bar and values must both be given for a 'samples' target; got None")
    sb = _validate.as_vector(s_bar, "s_bar")
    vals = _validate.as_vector(values, "values")
    if sb.shape != vals.shape or sb.shape[0] < 2:
        raise InvalidInputError(f"s_bar and values must have the same length >= 2; got {sb.shape[0]} and {vals.shape[0]}")
    if np.any(np.diff(sb) <= 0) or sb[0] < 0 or sb[-1] > 1:
        raise InvalidInputError(f"s_bar must increase strictly within [0, 1]; got {sb[:5].tolist()}...")
    if space in ("radius",) and np.any(vals == 0):
        raise InvalidInputError("values must be non-zero radii; got a zero radius")
    sb.setflags(write=False)
    vals.setflags(write=False)
    return sb, vals


def check_parameters(kind: str, params: np.ndarray) -> None:
    """The count of each kind's parameters and the kind's own rule on them."""
    expected = PARAMETER_COUNTS.get(kind)
    if expected is not None and params.shape[0] != expected:
        raise InvalidInputError(f"parameters must have {expected} entries for a {kind!r} target; got {params.shape[0]}")
    if kind == "polynomial" and params.shape[0] < 1:
        raise InvalidInputError("parameters must hold at least one polynomial coefficient; got none")
    if kind == "arc" and params[0] == 0:
        raise InvalidInputError("radius must be non-zero (an arc of radius 0 is a point); got 0.0")
    if kind == "log_aesthetic":
        r0, r1 = float(params[1]), float(params[2])
        if r0 == 0 or r1 == 0 or np.sign(r0) != np.sign(r1):
            raise InvalidInputError(f"radius_start and radius_end must be non-zero with the same sign; got {r0!r} and {r1!r}")


def check_space(kind: str, space: str) -> None:
    """A kind written in one space only (:data:`FIXED_SPACES`) is in that space; a torsion
    target is of one of :data:`TORSION_KINDS`."""
    if space == "torsion":
        if kind not in TORSION_KINDS:
            raise InvalidInputError(f"kind must be one of {', '.join(map(repr, TORSION_KINDS))} for a torsion target; got {kind!r}")
        return
    fixed = FIXED_SPACES.get(kind)
    if fixed is not None and space != fixed:
        raise InvalidInputError(f"space must be {fixed!r} for a {kind!r} target; got {space!r}")


def check_window(window: Any) -> int:
    """An Eq. (16) window: 3, 5, 7 or 9."""
    if window not in SMOOTHING_WINDOWS:
        raise InvalidInputError(f"window must be one of 3, 5, 7, 9 (Eq. (16) g1 ... g4); got {window!r}")
    return window


def check_curvature(value: Callable[[np.ndarray], np.ndarray], space: str) -> None:
    """A finite curvature (a non-zero radius) on 0 <= s_bar <= 1, at :data:`CHECK_STATIONS` stations.

    ``value`` is the target's formula (radius or curvature, by ``space``).  A radius-space
    target whose radius changes sign between two stations passes through zero radius there
    (infinite curvature, which no curve can follow) and is refused as well; a curvature-space
    target may change sign (an inflection).
    """
    sb = np.linspace(0.0, 1.0, CHECK_STATIONS)
    with np.errstate(all="ignore"):
        v = value(sb)
        kappa = v if space == "curvature" else reciprocal(v)
    if space == "torsion":  # the torsion (or, log-aesthetic, its radius) must be finite
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            raise InvalidInputError(f"target must have a finite torsion on 0 <= s_bar <= 1; got {v[bad[0]]!r} at s_bar = {sb[bad[0]]:.3g}")
        return
    bad = np.flatnonzero(~np.isfinite(kappa))
    at = float(sb[bad[0]]) if bad.size else None
    if space == "radius":
        cross = np.flatnonzero(np.sign(v[1:]) * np.sign(v[:-1]) < 0)
        if cross.size and (at is None or sb[cross[0]] < at):
            j = int(cross[0])
            at = float(sb[j] - v[j] * (sb[j + 1] - sb[j]) / (v[j + 1] - v[j]))
    if at is not None:
        raise InvalidInputError(
            f"target must have a non-zero radius (finite curvature) on 0 <= s_bar <= 1; got radius 0 at s_bar = {at:.3g}"
        )


def option_space(kind: str, space: str | None) -> str | None:
    """The space :func:`fairspline.targets.from_options` passes on: ``"auto"`` read by :data:`AUTO_SPACES`
    for a polynomial or samples; None (the family's default) and the fitted families' spaces unchanged."""
    return AUTO_SPACES.get(kind, space) if space == "auto" else space
