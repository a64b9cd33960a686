"""Exception hierarchy of fairspline.

Every error a user can provoke with bad input is a :class:`FairsplineError`; each one also
subclasses the builtin exception that callers would naturally catch (``ValueError`` for bad
values, ``numpy.linalg.LinAlgError`` for singular systems).  Messages read
``<name> must <rule>; got <actual>``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "FairsplineError",
    "InvalidInputError",
    "SingularSystemError",
    "ConvergenceError",
    "FormatError",
    "MissingDependencyError",
    "FairsplineWarning",
    "GradientScaleWarning",
    "ParametrizationWarning",
]


class FairsplineError(Exception):
    """Root of every exception raised by fairspline."""


class InvalidInputError(FairsplineError, ValueError):
    """Shapes, values, knots or options that break a documented rule."""


class SingularSystemError(FairsplineError, np.linalg.LinAlgError):
    """A linear system is rank deficient or too ill-conditioned to give a meaningful answer."""


class ConvergenceError(FairsplineError, RuntimeError):
    """An iteration failed; ``.result`` holds the best iterate found."""

    def __init__(self, message: str, result: object = None) -> None:
        super().__init__(message)
        self.result = result


class FormatError(FairsplineError, ValueError):
    """A file is malformed, of an unknown format or a future version.

    ``path`` and ``field`` name where the problem is (either may be ``None``).
    """

    def __init__(self, message: str, *, path: object = None, field: str | None = None) -> None:
        prefix = f"{path}: " if path is not None else ""
        super().__init__(prefix + message)
        self.path = path
        self.field = field


class MissingDependencyError(FairsplineError, ImportError):
    """An optional dependency is not installed; the message names the extra to install."""


class FairsplineWarning(UserWarning):
    """Root of the warnings fairspline issues: the input is accepted but probably not meant."""


class GradientScaleWarning(FairsplineWarning):
    """A given gradient dR/dt is far longer or shorter than the point spacing per parameter unit.

    A unit direction vector passed as an exact gradient is the usual cause: the curve then
    kinks or loops near that point.  Pass it as a direction (a magnitude rule) instead.
    """


class ParametrizationWarning(FairsplineWarning):
    """Uniform knots on very unevenly spaced points: the interpolant wiggles; chord knots help."""
