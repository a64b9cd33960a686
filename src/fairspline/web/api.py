"""Compatibility module: the editor's API now lives in :mod:`fairspline.web.app` (routes),
:mod:`fairspline.web.models` (request and response models, limits), :mod:`fairspline.web.jobs`
(modification jobs and their event streams) and :mod:`fairspline.web.convert` (JSON).
The names imported from here before keep working."""

from __future__ import annotations

from .app import STATIC_DIR, create_app
from .convert import SafeJSONResponse, target_error
from .files import EXPORT_FORMATS
from .jobs import MAX_FAIR_JOBS
from .models import MAX_BODY_BYTES, MAX_CONTROL_POINTS, MAX_COORDINATE, MAX_ITERATIONS, MAX_POINTS, MAX_SAMPLES

__all__ = ["create_app", "MAX_FAIR_JOBS", "MAX_COORDINATE", "MAX_BODY_BYTES", "MAX_POINTS", "MAX_CONTROL_POINTS",
           "MAX_SAMPLES", "MAX_ITERATIONS", "SafeJSONResponse", "target_error", "EXPORT_FORMATS", "STATIC_DIR"]
