"""fairspline: fair quintic B-spline curves.

Generate curves from points (and gradients), look at their curvature the way designers judge
it, and modify a curve so that its radius of curvature follows a distribution you specify
(Kuragano & Kasono, "B-spline Curve Generation and Modification based on Specified Radius of
Curvature").
"""

from __future__ import annotations

import importlib
from typing import Any

from . import _display
from .bspline import BSpline, backend, greville, uniform_clamped_knots, uniform_knots
from .errors import (
    ConvergenceError,
    FairsplineError,
    FormatError,
    InvalidInputError,
    MissingDependencyError,
    SingularSystemError,
)
from .geometry import (
    ArcLength,
    CurvatureProfile,
    arc_length,
    curvature,
    curvature_vector,
    default_radius_limit,
    profile,
    radius_of_curvature,
)

__version__ = "0.1.0"

# Names served from modules that are imported on first use, so `import fairspline` (and
# `fairspline --version`) stays light.  name -> module inside the package.
_LAZY: dict[str, str] = {
    # generation (paper §3)
    "interpolate": "generation",
    "fit": "generation",
    "FitResult": "generation",
    "Gradient": "generation",
    "estimate_gradients": "generation",
    # targets (paper §4) — also reachable as fairspline.targets
    "Target": "targets",
    # shape modification (paper §4, Eqs. 17–20)
    "fair": "fairing",
    "FairingResult": "fairing",
    # fairness metrics
    "analyze": "analysis",
    "Analysis": "analysis",
    # curvature display (paper §2.2); matplotlib is imported only when a figure is drawn
    "plot_curve": "plot",
    "plot_distribution": "plot",
    # smooth runs between corners (a polyline's) or breaks (a curve's)
    "split_at_corners": "runs",
    # output for other tools (SPEC §7a): the fewest Bézier segments, nodes where designers expect them
    "to_beziers": "beziers",
    "BezierPath": "beziers",
    # space curves: torsion and frames (SPEC §3)
    "torsion": "space",
    "frames": "space",
    "space_profile": "space",
    "Frames": "space",
    "SpaceProfile": "space",
    # degree reduction for CAD: fewest knots within a tolerance (SPEC §7a)
    "approximate": "approximation",
}

_SUBMODULES = {"targets", "io", "plot", "generation", "fairing", "analysis", "geometry", "bspline", "errors", "runs", "beziers",
               "approximation", "space"}


def _repr_png(obj: Any) -> bytes | None:
    """The notebook figure of a curve or result (:func:`fairspline.plot.repr_png`), matplotlib
    imported only when a notebook asks for it."""
    return importlib.import_module(".plot", __name__).repr_png(obj)


_display.set_png_renderer(_repr_png)


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(f".{_LAZY[name]}", __name__)
        value = getattr(module, name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'fairspline' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY) | _SUBMODULES)


__all__ = [
    "__version__",
    "BSpline",
    "backend",
    "greville",
    "uniform_knots",
    "uniform_clamped_knots",
    "FairsplineError",
    "InvalidInputError",
    "SingularSystemError",
    "ConvergenceError",
    "FormatError",
    "MissingDependencyError",
    "ArcLength",
    "CurvatureProfile",
    "arc_length",
    "curvature",
    "curvature_vector",
    "default_radius_limit",
    "profile",
    "radius_of_curvature",
    *_LAZY,
]
