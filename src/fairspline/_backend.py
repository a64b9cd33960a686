"""Backend selection: the compiled core (``fairspline._core``, Rust) or the numpy reference.

The one place that reads ``FAIRSPLINE_BACKEND``, once, at import:

- ``auto`` (default): the compiled core when it is importable, else numpy;
- ``rust``: the compiled core, and an ImportError naming the cause when it is missing;
- ``numpy``: the numpy kernels of :mod:`fairspline._numeric`, the reference implementation.

Shared inside the package (an internal module, so its names carry no underscore):

- :data:`NAME` is ``"rust"`` or ``"numpy"``; :data:`RUST` is ``NAME == "rust"``;
- :func:`taylor_form` builds the curve's Taylor form on the selected backend;
- :func:`evaluate_spline` is the de Boor scheme for curves without a Taylor form;
- :func:`describe` is the text ``fairspline --version`` prints.

Both backends compute the same formulas in the same order (the Rust core mirrors
``_numeric`` operation by operation), so they agree to about 1e-15 relative on evaluation,
curvature and the arc-length tables; ``tests/test_backends.py`` holds them to 1e-12.
Station placement (t at given arc lengths) stops at the same tolerance, |s(t) - s| <= 1e-13
of the perimeter, by a faster iteration, so there the backends differ by up to about that
tolerance over the speed (bounded by 1e-10 of the domain in the tests).

``FAIRSPLINE_BACKEND`` is read once; :func:`use` switches backends inside one process, for
the backend comparison tests and the benchmarks.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from types import ModuleType
from typing import Any

import numpy as np

from . import _numeric
from .errors import InvalidInputError

__all__ = ["NAME", "RUST", "core", "backend", "taylor_form", "evaluate_spline", "use", "CHOICES"]

#: Values FAIRSPLINE_BACKEND accepts.
CHOICES = ("auto", "rust", "numpy")


def _select() -> tuple[str, ModuleType | None]:
    want = os.environ.get("FAIRSPLINE_BACKEND", "auto").strip().lower() or "auto"
    if want not in CHOICES:
        options = ", ".join(repr(c) for c in CHOICES)
        raise InvalidInputError(f"FAIRSPLINE_BACKEND must be one of {options}; got {want!r}")
    if want == "numpy":
        return "numpy", None
    try:
        from . import _core
    except ImportError as exc:
        if want == "rust":
            raise ImportError(
                "FAIRSPLINE_BACKEND=rust needs the compiled core fairspline._core, which is not "
                "built (install with a Rust toolchain: `make install`); got " + str(exc)
            ) from exc
        return "numpy", None
    return "rust", _core


NAME, core = _select()
RUST = NAME == "rust"


def backend() -> str:
    """The numerical backend in use, as ``fairspline --version`` reports it.

    ``"backend rust (fairspline._core 0.1.0)"`` for the compiled core, ``"backend numpy"`` for
    the reference implementation (``FAIRSPLINE_BACKEND=numpy``, or no compiled core).
    """
    if core is None:
        return "backend numpy"
    return f"backend rust (fairspline._core {core.__version__})"


def taylor_form(knots: np.ndarray, control_points: np.ndarray, degree: int) -> Any | None:
    """The curve's Taylor form on the selected backend, or None when a coefficient is not finite.

    Both objects answer ``breaks``, ``coefficients`` (pieces, degree + 1, d),
    ``evaluate(t, nu)`` and ``derivatives(t, nu_max, nu_min)``; the Rust one also evaluates
    curvature, speed and the arc-length tables (see :mod:`fairspline.geometry`).
    """
    if core is not None:
        form = core.TaylorForm(knots, np.ascontiguousarray(control_points), degree)
        return form if form.all_finite() else None
    with np.errstate(all="ignore"):
        pp = _numeric.PiecewisePolynomial(knots, control_points, degree)
    return pp if np.all(np.isfinite(pp.coefficients)) else None


def evaluate_spline(knots: np.ndarray, coefficients: np.ndarray, degree: int, t: np.ndarray) -> np.ndarray:
    """sum_i N_{i,degree}(t) c_i by the triangular de Boor scheme (`_numeric.evaluate_spline`)."""
    if core is not None:
        return core.evaluate_spline(knots, np.ascontiguousarray(coefficients), degree, np.ascontiguousarray(t))
    return _numeric.evaluate_spline(knots, coefficients, degree, t)


@contextlib.contextmanager
def use(name: str) -> Iterator[None]:
    """Run a block on the named backend (``"rust"`` or ``"numpy"``), for tests and benchmarks.

    A curve keeps the Taylor form of the backend it was first evaluated on, so compare
    backends on separate curve objects (built inside each block).
    """
    global NAME, RUST, core
    if name not in ("rust", "numpy"):
        raise InvalidInputError(f"name must be 'rust' or 'numpy'; got {name!r}")
    saved = NAME, RUST, core
    if name == "rust":
        from . import _core

        NAME, RUST, core = "rust", True, _core
    else:
        NAME, RUST, core = "numpy", False, None
    try:
        yield
    finally:
        NAME, RUST, core = saved


def fair_kernel(**arrays: Any) -> Any | None:
    """The compiled fairing kernel (``_core.FairKernel``) for one run, or None on numpy.

    One ``evaluate`` per trial (stations, residuals) and one ``linearize`` per iteration
    (Jacobian, band assembly, damped solves) replace the numpy path of
    :mod:`fairspline._fair_model` / :mod:`fairspline._fair_step`, which stays the reference;
    the keyword arguments are the problem's fixed tables (see ``Problem.kernel_tables``).
    """
    if core is None or not hasattr(core, "FairKernel"):
        return None
    return core.FairKernel(**arrays)
