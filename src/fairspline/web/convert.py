"""Conversions between the library's objects and the editor API's JSON, shared by its modules.

Curves travel as ``fairspline.curve`` documents (SPEC.md §8) and targets as
``fairspline.target`` documents; every answer is written by :class:`SafeJSONResponse`, which
writes non-finite numbers as ``null`` so the JSON is always valid.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
from fastapi.responses import JSONResponse

from ..bspline import BSpline
from ..errors import InvalidInputError
from ..fairing import space_target_errors
from ..geometry import cap_radius, profile
from ..io import jsonable
from ..io.json_ import curve_from_dict, curve_to_dict, target_from_dict
from ..targets import TARGET_FORMAT, TARGET_VERSION, SpaceTarget, Target
from .models import CurveDoc

__all__ = [
    "SafeJSONResponse", "error_response", "first_line", "curve_from_model", "curve_document",
    "target_from_document", "target_error",
]


class SafeJSONResponse(JSONResponse):
    """JSON that is always valid: non-finite numbers are written as null.

    (A JSONResponse, so the OpenAPI document declares JSON answers as JSON, not as a string.)"""

    media_type = "application/json"

    def render(self, content: Any) -> bytes:
        # jsonable turns NaN and infinities into None; allow_nan=False proves none is left
        return json.dumps(jsonable(content), allow_nan=False, separators=(",", ":")).encode("utf-8")


def error_response(status: int, message: str) -> SafeJSONResponse:
    """The API's error answer: ``{"detail": message}`` with HTTP ``status``."""
    return SafeJSONResponse({"detail": message}, status_code=status)


def first_line(exc: BaseException) -> str:
    """The first line of an exception's message (at most 500 characters): the API's ``detail``."""
    text = str(exc).strip() or type(exc).__name__
    return text.splitlines()[0][:500]


def curve_from_model(doc: CurveDoc) -> BSpline:
    """The curve of a validated request document (its ``meta`` is not needed to solve)."""
    d = doc.model_dump()
    d["meta"] = {}
    return curve_from_dict(d)


def curve_document(curve: BSpline) -> dict:
    """The ``fairspline.curve`` document of ``curve``."""
    return curve_to_dict(curve)


def _check_finite_document(value: Any, name: str) -> None:
    # Target documents arrive as free JSON (dict[str, Any]), which pydantic does not check for NaN.
    if isinstance(value, float) and not math.isfinite(value):
        raise InvalidInputError(f"{name} must contain only finite numbers; got a non-finite value")
    if isinstance(value, dict):
        for k, v in value.items():
            _check_finite_document(v, f"{name}.{k}")
    elif isinstance(value, list):
        for v in value:
            _check_finite_document(v, name)


def target_from_document(doc: dict[str, Any]) -> Target | SpaceTarget:
    """The target of a ``fairspline.target`` document; ``format`` and ``version`` may be left out."""
    _check_finite_document(doc, "target")
    d = dict(doc)
    d.setdefault("format", TARGET_FORMAT)
    d.setdefault("version", TARGET_VERSION)
    return target_from_dict(d)


def _rms(x: np.ndarray) -> float | None:
    return float(np.sqrt(np.mean(x**2))) if x.size else None


def _max(x: np.ndarray) -> float | None:
    return float(x.max()) if x.size else None


def target_error(curve: BSpline, target: Target | SpaceTarget, samples: int = 201, *,
                 reference: BSpline | None = None) -> dict:
    """Relative radius error of ``curve`` against ``target`` at equal arc-length stations.

    Both radii are capped at the curve's radius limit; the error at a station is
    |ρ - ρ̂| / |ρ̂| (the figure ``fair`` reports).  Radius errors explode across inflections,
    so the curvature error |κ - κ̂| / max(|κ̂|, 1 / radius_limit) (the fairing cost's
    residual, Eq. (17)) is given too.  Returns the stations, the target's radius and curvature
    there, and the rms and max of both errors.

    A space curve's target may prescribe the torsion (a torsion ``Target`` or a
    ``SpaceTarget``; either part may be free, and its figures are then null).  The torsion and
    the combined relative errors are fs.fair's own (:func:`fairspline.fairing.space_target_errors`,
    ``reference`` the input of a fairing, default ``curve``): the torsion error
    |τ - τ̂| / max(|τ̂|, k) faded where the curve is nearly straight, and per station the largest
    of the errors (a planar target's distance from its plane included).
    """
    p = profile(curve, samples)
    s_bar, limit = p.s_bar, p.radius_limit
    if isinstance(target, SpaceTarget):
        curvature_part, torsion_part = target.curvature_target, target.torsion_target
    elif target.space == "torsion":
        curvature_part, torsion_part = None, target
    else:
        curvature_part, torsion_part = target, None
    out: dict[str, Any] = {"s_bar": s_bar, "radius": None, "curvature": None, "torsion": None}
    rel = np.zeros(len(s_bar)) if torsion_part is not None else np.full(len(s_bar), np.nan)
    rel_k = np.full(len(s_bar), np.nan)
    if curvature_part is not None:
        k_hat = np.asarray(curvature_part.curvature(s_bar), dtype=float)
        r_hat = cap_radius(k_hat, limit)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(p.radius - r_hat) / np.abs(r_hat)
            rel_k = np.abs(p.kappa - k_hat) / np.maximum(np.abs(k_hat), 1.0 / limit)
        out.update(radius=r_hat, curvature=k_hat)
    rel_t = np.full(len(s_bar), np.nan)
    if torsion_part is not None:
        # fs.fair's own figures for a space curve (the torsion error fades where the curve is
        # nearly straight; a planar target's distance from its plane counts in the relative error)
        found = space_target_errors(curve, target, samples=samples, reference=reference)
        rel_t, rel = found["torsion"], found["relative"]
        out["torsion"] = np.asarray(torsion_part.torsion(s_bar), dtype=float)
    rel, rel_k, rel_t = (x[np.isfinite(x)] for x in (rel, rel_k, rel_t))
    out.update(
        rms_relative_error=_rms(rel), max_relative_error=_max(rel),
        rms_curvature_error=_rms(rel_k), max_curvature_error=_max(rel_k),
        rms_torsion_error=_rms(rel_t), max_torsion_error=_max(rel_t),
    )
    return out
