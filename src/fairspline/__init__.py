"""fairspline: fair quintic B-spline curves.

Generate curves from points (and gradients), look at their curvature the way designers judge
it, and modify a curve so that its radius of curvature follows a distribution you specify
(Kuragano & Kasono, "B-spline Curve Generation and Modification based on Specified Radius of
Curvature").
"""

from __future__ import annotations

from .bspline import BSpline, greville, uniform_clamped_knots, uniform_knots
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

__all__ = [
    "__version__",
    "BSpline",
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
]
