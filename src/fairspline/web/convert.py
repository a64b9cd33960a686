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
from ..geometry import cap_radius, profile
from ..io import jsonable
from ..io.json_ import curve_from_dict, curve_to_dict, target_from_dict
from ..targets import TARGET_FORMAT, TARGET_VERSION, Target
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


def target_from_document(doc: dict[str, Any]) -> Target:
    """The target of a ``fairspline.target`` document; ``format`` and ``version`` may be left out."""
    _check_finite_document(doc, "target")
    d = dict(doc)
    d.setdefault("format", TARGET_FORMAT)
    d.setdefault("version", TARGET_VERSION)
    return target_from_dict(d)


def target_error(curve: BSpline, target: Target, samples: int = 201) -> dict:
    """Relative radius error of ``curve`` against ``target`` at equal arc-length stations.

    Both radii are capped at the curve's radius limit; the error at a station is
    |ρ - ρ̂| / |ρ̂| (the figure ``fair`` reports).  Radius errors explode across inflections,
    so the curvature error |κ - κ̂| / max(|κ̂|, 1 / radius_limit) (the fairing cost's
    residual, Eq. (17)) is given too.  Returns the stations, the target's radius and curvature
    there, and the rms and max of both errors.
    """
    p = profile(curve, samples)
    s_bar = p.s_bar
    k_hat = np.asarray(target.curvature(s_bar), dtype=float)
    r_hat = cap_radius(k_hat, p.radius_limit)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel = np.abs(p.radius - r_hat) / np.abs(r_hat)
        rel_k = np.abs(p.kappa - k_hat) / np.maximum(np.abs(k_hat), 1.0 / p.radius_limit)
    rel = rel[np.isfinite(rel)]
    rel_k = rel_k[np.isfinite(rel_k)]

    def rms(x: np.ndarray) -> float | None:
        return float(np.sqrt(np.mean(x**2))) if x.size else None

    return {
        "s_bar": s_bar,
        "radius": r_hat,
        "curvature": k_hat,
        "rms_relative_error": rms(rel),
        "max_relative_error": float(rel.max()) if rel.size else None,
        "rms_curvature_error": rms(rel_k),
        "max_curvature_error": float(rel_k.max()) if rel_k.size else None,
    }
