"""Curve generation from given points and gradients (paper §3, Eqs. 11–15, Table 1).

Three methods, all built on one constraint engine (:mod:`fairspline._solve`) that classifies the
linear system by numerical rank and says what it solved:

* :func:`interpolate` ``(points)`` -- §3.1 with natural ends: Eq. (11) at every point and
  R'' = R'''' = 0 at both ends (Eqs. 12–14).  Determined for every m >= 2; O(m) banded solve.
* :func:`interpolate` ``(points, gradients={i: d_i, ...})`` -- §3.1 with gradients (Eq. 15) at
  chosen indices; four make the system determined (the paper's placement 0, 1, m-2, m-1,
  Fig. 4), fewer give the exact solution of least fairness energy, more the least-squares fit to
  the gradients through the points.
* :func:`fit` ``(points, gradients)`` -- §3.2, every point with a gradient: 2m equations in
  m + 4 unknowns (Table 1).

Gradients
---------
A gradient is dR/dt for the curve's own parameter t (for the paper's uniform curve, t = i at
point i).  How a gradient entry is read:

1. ``Gradient(i, vector)`` -- used exactly as given.
2. ``Gradient(i, direction=u, magnitude=a)`` -- the vector a u / |u|, exactly.
3. ``Gradient(i, direction=u)`` -- direction u, length by the magnitude rule.
4. a plain vector -- exact when ``magnitude=None`` (the default); with a rule or number passed as
   ``magnitude`` it is read as a direction and rescaled (case 3).
5. ``None`` (or a bare index) -- direction *estimated* by the default rule below, length by the
   magnitude rule.

Magnitude rules (``magnitude=``; Δt is the parameter step, 1 on the paper's uniform knots):

* ``"paper"`` -- the paper's default (§3.1): one third of the distance between the two given
  points adjacent to P_i, |P_{i+1} - P_{i-1}| / 3 (at an end the only adjacent pair,
  |P_1 - P_0| / 3), divided by the mean adjacent Δt;
* ``"bessel"`` -- the length of the Bessel estimate: the derivative at t_i of the parabola
  through P_{i-1}, P_i, P_{i+1} (the first or last three points at an end); on uniform knots
  |P_{i+1} - P_{i-1}| / 2, about the speed a curve through the points has there;
* ``"natural"`` -- |R'(t_i)| of the natural-end interpolant (or periodic one, closed) of the
  same points: the speed the curve would have without the gradient;
* a positive number -- that length for every direction-only gradient.

``DEFAULT_MAGNITUDE = "natural"`` is used for direction-only input.  It was chosen by
measurement (``bench/bench_fit.py --magnitudes``, results in docs/generation.md): on nine point
sets sampled from smooth curves, given their exact unit tangents, it gave the fewest curvature
extrema (sign changes of dκ/ds) of the three rules, both for four gradients at 0, 1, m-2, m-1
and for :func:`fit` with a gradient at every point.  The paper's short gradients (a third to two
thirds of the speed the curve has anyway) slow the curve down at every gradient and put a
curvature peak there.

Default direction estimate (case 5): the direction of the Bessel (three-point parabola)
derivative, computed in the curve's parametrization; for m = 2 the chord.

The gradient rules are implemented in ``fairspline._gradients`` (one reader per form, one rule
per entry), the natural-end solves and the knot layout in ``fairspline._natural``.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _backend, _gradients, _rows, _solve, _validate
from ._gradients import Gradient, bessel, check_magnitude, magnitudes
from ._jsonable import jsonable
from ._natural import DEGREE, knot_layout, natural_solve
from .bspline import BSpline
from .errors import GradientScaleWarning, InvalidInputError, ParametrizationWarning

__all__ = [
    "DEFAULT_MAGNITUDE",
    "GRADIENT_SCALE_LIMIT",
    "SPACING_RATIO_LIMIT",
    "MAGNITUDE_RULES",
    "PARAMETRIZATIONS",
    "PASS_TOL",
    "Gradient",
    "FitResult",
    "interpolate",
    "fit",
    "parameters",
    "estimate_gradients",
]

#: Magnitude rules for direction-only gradients (see the module docstring).
MAGNITUDE_RULES = _gradients.MAGNITUDE_RULES
#: Measured default for direction-only gradients (docs/generation.md).
DEFAULT_MAGNITUDE = _gradients.DEFAULT_MAGNITUDE
#: Parameter of the given points: the paper's t = i, chord length, or its square root.
PARAMETRIZATIONS = ("uniform", "chord", "centripetal")
#: A curve "passes through" its points when every point is this close (relative to the points'
#: bounding-box diagonal) to the curve point at its parameter.
PASS_TOL = 1e-9
#: A gradient longer or shorter than this many times the local point spacing per parameter
#: unit is flagged (FitResult.suspicious_gradients, GradientScaleWarning): a unit direction
#: given as dR/dt on points 30 units apart is 30x short, and the curve kinks there; the
#: fillet of paper Fig. 5a with its gradients scaled 2x grows 43 % longer, 3x loops (perimeter
#: 132 against 57) -- as uniform-knot gradients (|d| = the point spacing) do on chord knots.
GRADIENT_SCALE_LIMIT = 3.0
#: Uniform knots on points whose largest chord is more than this many times the smallest make
#: the interpolant wiggle (font-outline runs: median 31 curvature extrema with uniform knots,
#: 15 with chord-length knots): FitResult.spacing_ratio and a ParametrizationWarning say so.
SPACING_RATIO_LIMIT = 5.0


# ---------------------------------------------------------------------------- FitResult
@dataclass(frozen=True, slots=True, eq=False)
class FitResult:
    """A generated curve and what was solved to get it (SPEC §4, paper Table 1 and §5).

    Attributes
    ----------
    curve : BSpline
        The quintic curve.  Uniform parametrization: the paper's floating uniform knots, point i
        at t = i.  Chord/centripetal: clamped knots at the point parameters (scipy's layout).
        Closed: periodic knots, the control points repeating after the first m.
    system : str
        ``"underdetermined"``, ``"determined"`` or ``"overdetermined"`` (by numerical rank).
    n_equations, n_unknowns, rank : int
        Of the constraint system (equations = rows: positions, gradients, end conditions;
        unknowns = distinct control points).
    exact : bool
        True when every equation holds exactly (under- and determined systems).
    method : str
        The solver used (dense SVD/LU/KKT, banded Cholesky/LU, sparse KKT).
    points, params : ndarray
        The given points and their parameters t_i.
    gradient_indices, gradients : ndarray
        Indices and the resolved dR/dt vectors used in the equations (empty without gradients).

    Properties computed on first access and cached (for many points they can cost more than
    the solve): ``condition`` (2-norm σ_max/σ_min for dense solves; for banded ones the LAPACK
    1-norm estimate (Higham's estimator, ``scipy.sparse.linalg.onenormest``, on the band
    factor's solves), square-rooted for least squares; NaN where no
    estimate is available), ``passes_through``, ``max_position_error``, ``mean_position_error``
    (given points vs the geometric knot positions R(t_i)), ``max_direction_error_deg``,
    ``mean_direction_error_deg`` (given gradients vs R'(t_i); NaN without gradients),
    ``perimeter`` (arc length, exact to 1e-10 relative), ``gradient_scale`` (each gradient's
    length over the local point spacing per parameter unit) and ``suspicious_gradients`` (the
    indices where that ratio is above ``GRADIENT_SCALE_LIMIT`` or below its reciprocal: a
    unit direction given as an exact vector, say; :func:`interpolate` and :func:`fit` also
    issue a :class:`~fairspline.errors.GradientScaleWarning` for them).
    """

    curve: BSpline
    system: str
    n_equations: int
    n_unknowns: int
    rank: int
    exact: bool
    method: str
    points: np.ndarray
    params: np.ndarray
    gradient_indices: np.ndarray
    gradients: np.ndarray
    parametrization: str = "chord"
    closed: bool = False
    _solution: Any = field(default=None, repr=False)
    _cache: dict = field(default_factory=dict, repr=False)

    def _repr_png_(self) -> bytes | None:
        """A small figure for notebooks (Jupyter, VS Code): the curve with its curvature comb
        and curvature graph (:func:`fairspline.plot.repr_png`); None without matplotlib."""
        from ._display import png

        return png(self)

    def __repr__(self) -> str:
        return (
            f"<FitResult {self.system}, {self.n_equations} equations, {self.n_unknowns} unknowns, "
            f"rank {self.rank}, {self.curve.n_control_points} control points>"
        )

    def _cached(self, key: str, fn: Any) -> Any:
        if key not in self._cache:
            self._cache[key] = fn()
        return self._cache[key]

    @property
    def condition(self) -> float:
        """Condition number of the solved system (see the class docstring for how)."""
        return self._solution.condition if self._solution is not None else float("nan")

    def _at(self, params: np.ndarray, nu: int) -> np.ndarray:
        # Through the row stencils: on the paper's uniform knots every given point sits on a
        # knot, so this is Eq. (11) / Eq. (15) applied by slices, much cheaper than de Boor.
        c = self.curve
        return _rows.evaluate_rows(c.knots, c.degree, c.control_points, params, nu)

    def _position_errors(self) -> np.ndarray:
        return self._cached(
            "pos", lambda: np.linalg.norm(self._at(self.params, 0) - self.points, axis=1)
        )

    def _direction_errors(self) -> np.ndarray:
        def compute() -> np.ndarray:
            if self.gradient_indices.size == 0:
                return np.empty(0)
            d1 = self._at(self.params[self.gradient_indices], 1)
            g = self.gradients
            dot = np.einsum("ij,ij->i", d1, g)
            if g.shape[1] == 2:
                cross = np.abs(d1[:, 0] * g[:, 1] - d1[:, 1] * g[:, 0])
            else:
                cross = np.linalg.norm(np.cross(d1, g), axis=1)
            return np.degrees(np.arctan2(cross, dot))

        return self._cached("dir", compute)

    @property
    def max_position_error(self) -> float:
        return float(self._position_errors().max())

    @property
    def mean_position_error(self) -> float:
        return float(self._position_errors().mean())

    @property
    def max_direction_error_deg(self) -> float:
        e = self._direction_errors()
        return float(e.max()) if e.size else float("nan")

    @property
    def mean_direction_error_deg(self) -> float:
        e = self._direction_errors()
        return float(e.mean()) if e.size else float("nan")

    @property
    def passes_through(self) -> bool:
        """Every given point within ``PASS_TOL`` x (points' box diagonal) of R(t_i)."""
        scale = float(np.hypot.reduce(self.points.max(axis=0) - self.points.min(axis=0)))
        return bool(self.max_position_error <= PASS_TOL * max(scale, np.finfo(float).tiny))

    @property
    def perimeter(self) -> float:
        from .geometry import arc_length

        return self._cached("perimeter", lambda: arc_length(self.curve))

    @property
    def gradient_scale(self) -> np.ndarray:
        """|d_i| / (local point spacing per parameter unit) for each given gradient.

        The spacing at point i is (|P_{i+1} - P_i| + |P_i - P_{i-1}|) / (t_{i+1} - t_{i-1}),
        one-sided at the ends: what a gradient of a curve through the points naturally has.
        """
        return self._cached("gscale", lambda: _gradient_scale(self.points, self.params, self.gradient_indices,
                                                              self.gradients, self.closed))

    @property
    def spacing_ratio(self) -> float:
        """Largest over smallest distance between consecutive given points (inf with a repeat)."""
        def compute() -> float:
            pts = np.vstack([self.points, self.points[:1]]) if self.closed else self.points
            chord = np.linalg.norm(np.diff(pts, axis=0), axis=1)
            if chord.size == 0:
                return 1.0
            lo = float(chord.min())
            return float(chord.max()) / lo if lo > 0 else float("inf")

        return self._cached("spacing", compute)

    @property
    def suspicious_gradients(self) -> np.ndarray:
        """Indices of given gradients more than GRADIENT_SCALE_LIMIT times off the spacing."""
        r = self.gradient_scale
        bad = (r > GRADIENT_SCALE_LIMIT) | (r < 1.0 / GRADIENT_SCALE_LIMIT)
        return self.gradient_indices[bad]

    def to_dict(self) -> dict:
        """Plain-JSON report (NaN becomes None); the curve itself is not included."""
        return jsonable({
            "system": self.system,
            "n_equations": self.n_equations,
            "n_unknowns": self.n_unknowns,
            "rank": self.rank,
            "condition": self.condition,
            "exact": self.exact,
            "passes_through": self.passes_through,
            "method": self.method,
            "parametrization": self.parametrization,
            "closed": self.closed,
            "n_points": self.points.shape[0],
            "n_gradients": self.gradient_indices.size,
            "n_control_points": self.curve.n_control_points,
            "max_position_error": self.max_position_error,
            "mean_position_error": self.mean_position_error,
            "max_direction_error_deg": self.max_direction_error_deg,
            "mean_direction_error_deg": self.mean_direction_error_deg,
            "suspicious_gradients": [int(i) for i in self.suspicious_gradients],
            "spacing_ratio": self.spacing_ratio,
            "perimeter": self.perimeter,
        })


# ---------------------------------------------------------------------------- input checks
def _check_points(points: Any, closed: bool) -> np.ndarray:
    return _checked_points(points, closed)[0]


#: The range the points' extent (the largest side of their bounding box) must lie in.  Outside
#: it the derivative rows, which scale like 1/h**4 in the parameter spans h, and the squared
#: chords overflow or underflow (chord parameters failed from about 1e-80 and 1e80 when this was
#: measured); such data is in the wrong unit, and rescaling it is the user's choice, not ours.
EXTENT_RANGE = (1e-50, 1e50)


def _check_extent(P: np.ndarray, extent: float | None = None) -> np.ndarray:
    """P, when its extent (given, or computed here) lies in EXTENT_RANGE."""
    if extent is None:
        extent = float(np.max(P.max(axis=0) - P.min(axis=0)))
    lo, hi = EXTENT_RANGE
    if not lo <= extent <= hi:
        raise InvalidInputError(
            f"points must span between {lo:g} and {hi:g} (the largest side of their bounding box; "
            f"rescale the data to another unit); got {extent:.3g}"
        )
    return P


def _checked_points(
    points: Any, closed: bool, parametrization: str | None = None
) -> tuple[np.ndarray, float | None, np.ndarray | None]:
    """The given points, checked, their spacing ratio and their parameters when these came for
    free (else None).

    On the compiled backend a float64 array is checked in one pass (finite, no consecutive
    repeat) that also gives the smallest and largest chord, and for ``"chord"`` and
    ``"centripetal"`` the parameters from the same chords (:func:`parameters`' sums); anything
    else, or a broken rule, takes the full checks below, for their conversion or their message.
    """
    core = _backend.core
    if (
        core is not None
        and type(points) is np.ndarray
        and points.dtype == np.float64
        and points.ndim == 2
        and points.shape[1] in (2, 3)
        and points.shape[0] >= (3 if closed else 2)
    ):
        P = np.array(points, order="C")  # a fresh copy, as _validate.as_points gives
        t = None
        if parametrization in ("chord", "centripetal"):
            bad, repeat, lo2, hi2, extent, t = core.scan_points_with_parameters(P, closed, parametrization == "centripetal")
        else:
            bad, repeat, lo2, hi2, extent = core.scan_points(P, closed)
        if bad < 0 and repeat < 0 and not (closed and np.all(P[0] == P[-1])):
            # sqrt is monotonic and correctly rounded: the same ratio as FitResult.spacing_ratio
            lo = float(np.sqrt(lo2))
            return _check_extent(P, extent), (float(np.sqrt(hi2)) / lo if lo > 0 else float("inf")), t
    return _check_extent(_check_points_full(points, closed)), None, None


def _check_points_full(points: Any, closed: bool) -> np.ndarray:
    P = _validate.as_points(points, "points", min_count=3 if closed else 2, rule_suffix=" (closed)" if closed else "")
    same = np.all(P[1:] == P[:-1], axis=1)
    if np.any(same):
        i = int(np.argmax(same))
        raise InvalidInputError(
            f"points must not repeat consecutively; got points[{i}] == points[{i + 1}] == {P[i].tolist()}"
        )
    if closed and np.all(P[0] == P[-1]):
        raise InvalidInputError(
            f"points must not repeat the first point at the end when closed=True (the closing "
            f"segment is implied); got points[0] == points[{len(P) - 1}] == {P[0].tolist()}"
        )
    return P


def parameters(points: Any, parametrization: str = "chord", *, closed: bool = False) -> np.ndarray:
    """Parameters t_0 ... t_{m-1} of the given points (t_m too when closed: the closing point).

    ``"uniform"``: t_i = i (the paper).  ``"chord"``: cumulative chord length.
    ``"centripetal"``: cumulative square root of the chord length.

    Examples
    --------
    >>> parameters([[0, 0], [3, 4], [3, 5]], "chord").tolist()
    [0.0, 5.0, 6.0]
    """
    parametrization = _validate.as_choice(parametrization, "parametrization", PARAMETRIZATIONS)
    P = np.asarray(points, dtype=float)
    if parametrization == "uniform":
        return np.arange(P.shape[0] + (1 if closed else 0), dtype=float)
    core = _backend.core
    if core is not None and P.ndim == 2 and P.shape[0] >= 1 and P.shape[1] >= 1:
        # the same sums in the same order, in one compiled pass (rust/src/interp.rs)
        return core.chord_parameters(np.ascontiguousarray(P), closed, parametrization == "centripetal")
    Q = np.vstack([P, P[:1]]) if closed else P
    h = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    if parametrization == "centripetal":
        h = np.sqrt(h)
    return np.concatenate([[0.0], np.cumsum(h)])


# ---------------------------------------------------------------------------- gradients
def estimate_gradients(
    points: Any,
    *,
    magnitude: str | float = DEFAULT_MAGNITUDE,
    parametrization: str = "chord",
    closed: bool = False,
) -> np.ndarray:
    """Estimated gradients dR/dt at every point: Bessel directions, lengths by ``magnitude``.

    Parameters
    ----------
    points : array_like, shape (m, d)
    magnitude : {"paper", "bessel", "natural"} or float
        Magnitude rule (module docstring).
    parametrization : {"uniform", "chord", "centripetal"}
    closed : bool

    Returns
    -------
    ndarray, shape (m, d)

    Examples
    --------
    >>> estimate_gradients([[0, 0], [1, 0], [2, 0]], magnitude="paper").round(12).tolist()
    [[0.333333333333, 0.0], [0.666666666667, 0.0], [0.333333333333, 0.0]]
    """
    P = _check_points(points, closed)
    parametrization = _validate.as_choice(parametrization, "parametrization", PARAMETRIZATIONS)
    t = parameters(P, parametrization, closed=closed)
    d = bessel(P, t, closed)
    norm = np.linalg.norm(d, axis=1)
    if np.any(norm == 0):
        i = int(np.argmax(norm == 0))
        raise InvalidInputError(
            f"points must allow a tangent estimate at every point; got a zero Bessel derivative at point {i}"
        )
    unit = d / norm[:, None]
    return unit * magnitudes(P, t, closed, parametrization, magnitude, np.arange(P.shape[0]), norm)[:, None]


def _gradient_scale(P: np.ndarray, t: np.ndarray, idx: np.ndarray, vec: np.ndarray, closed: bool) -> np.ndarray:
    """|d_i| over the local point spacing per parameter unit (see FitResult.gradient_scale)."""
    if idx.size == 0:
        return np.empty(0)
    m = P.shape[0]
    if closed:
        nxt, prv = (idx + 1) % m, (idx - 1) % m
        period = t[m] - t[0] if t.shape[0] > m else float(m)
        dt = (t[nxt] - t[prv]) % period
        dt = np.where(dt > 0, dt, period)
    else:
        nxt, prv = np.minimum(idx + 1, m - 1), np.maximum(idx - 1, 0)
        dt = t[nxt] - t[prv]
    chord = np.linalg.norm(P[nxt] - P[idx], axis=1) + np.linalg.norm(P[idx] - P[prv], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = chord / dt
        return np.linalg.norm(vec, axis=1) / speed


def _result(curve, sol, P, t, idx, vec, parametrization, closed, spacing: float | None = None) -> FitResult:
    m = P.shape[0]
    res = FitResult(
        curve=curve, system=sol.system, n_equations=sol.n_equations, n_unknowns=sol.n_unknowns, rank=sol.rank,
        exact=sol.exact, method=sol.method, points=P, params=t[:m], gradient_indices=idx, gradients=vec,
        parametrization=parametrization, closed=closed, _solution=sol,
    )
    if spacing is not None:  # from the check of the points (_checked_points): the same value
        res._cache["spacing"] = spacing
    bad = res.suspicious_gradients
    if bad.size:
        ratio = res.gradient_scale[np.isin(idx, bad)]
        warnings.warn(
            f"gradients at points {', '.join(str(int(i)) for i in bad[:8])}{'...' if bad.size > 8 else ''} are "
            f"{', '.join(f'{r:.3g}' for r in ratio[:8])} times the local point spacing per parameter unit "
            f"(more than {GRADIENT_SCALE_LIMIT:g}x off): if they are directions, give them as directions "
            "(Gradient(i, direction=...) or a magnitude rule) rather than as exact dR/dt vectors",
            GradientScaleWarning, stacklevel=3,
        )
    if parametrization == "uniform" and res.spacing_ratio > SPACING_RATIO_LIMIT:
        warnings.warn(
            f"points are very unevenly spaced for uniform knots (largest / smallest chord = {res.spacing_ratio:.3g} "
            f"> {SPACING_RATIO_LIMIT:g}): the curve will wiggle; parametrization='chord' follows the spacing",
            ParametrizationWarning, stacklevel=3,
        )
    return res


def interpolate(
    points: Any,
    *,
    gradients: Any = None,
    magnitude: str | float | None = None,
    parametrization: str = "chord",
    closed: bool = False,
    gradient_weight: float = 1.0,
) -> FitResult:
    """A quintic B-spline through the given points (paper §3.1).

    Parameters
    ----------
    points : array_like, shape (m, 2) or (m, 3)
        The given points P_0 ... P_{m-1}; m >= 2 (>= 3 closed), finite, no consecutive repeats.
    gradients : None, "auto", mapping or sequence, optional
        None (or empty): natural ends, R'' = R'''' = 0 at both ends (Eqs. 12–14).  Otherwise gradients
        dR/dt (Eq. 15) replace the end conditions: ``{i: d_i}`` (vectors, :class:`Gradient`,
        or None to estimate), a sequence of :class:`Gradient`, a sequence of indices (estimated
        there), or ``"auto"`` (estimated at the paper's 0, 1, m-2, m-1, Fig. 4).  Four make the
        system determined; fewer: the exact solution minimizing ∫|R''|² dt; more: least squares
        on the gradients while passing exactly through the points.
    magnitude : None, {"paper", "bessel", "natural"} or float
        None: vectors are exact; direction-only and estimated gradients get
        ``DEFAULT_MAGNITUDE = "natural"``, the rule measured to give the fewest curvature
        extrema (33 against the paper rule's 94 over nine point sets; module docstring and
        docs/generation.md).  A rule or number: every plain vector is read as a direction and
        rescaled.
    parametrization : {"chord", "uniform", "centripetal"}
        Parameters of the points: ``"chord"`` (the default) is the cumulative chord length, as
        in Rhino's InterpCrv, scipy's ``splprep`` and OpenCASCADE; ``"uniform"`` is the paper's
        t = i on floating uniform knots (ask for it by name to reproduce the paper's figures);
        ``"centripetal"`` the cumulative square root of the chord length.  Gradient vectors are
        dR/dt for the parameter chosen here: on chord knots |dR/dt| is about 1 (t is close to
        arc length), on uniform knots about the point spacing.
    closed : bool
        Periodic curve through the closed point sequence (do not repeat the first point), C4
        everywhere.
    gradient_weight : float
        Weight of the gradient rows relative to each other (all equal) when overdetermined.

    Returns
    -------
    FitResult

    Raises
    ------
    InvalidInputError
        Bad points, gradients or options.
    SingularSystemError
        The gradient placement makes the system singular (the message names the rows).

    Notes
    -----
    Natural ends on uniform knots: with Eq. (14) substituted the m-2 remaining equations form a
    symmetric positive-definite pentadiagonal system, solved by banded Cholesky in O(m) time and
    memory.  On chord/centripetal knots the same conditions R'' = R'''' = 0 are rows of a
    square system of bandwidth 2 (the ends' rows placed next to their end point), solved by
    banded LU; the result equals ``scipy.interpolate.make_interp_spline(t, P, k=5,
    bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))``.

    Examples
    --------
    >>> import numpy as np
    >>> r = interpolate(np.array([[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]]))
    >>> r.system, r.n_equations, r.n_unknowns, r.curve.n_control_points
    ('determined', 9, 9, 9)
    >>> bool(np.allclose(r.curve.evaluate(r.params), [[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]]))
    True
    >>> u = interpolate([[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]], parametrization="uniform")
    >>> bool(np.allclose(u.curve.evaluate([0, 2, 4]), [[0, 0], [2, 0], [4, 0]]))
    True
    >>> r4 = interpolate([[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]], gradients="auto")
    >>> r4.system, r4.passes_through
    ('determined', True)
    """
    closed = bool(closed)
    # the parametrization is checked below, after the points (whose errors come first); until
    # then only a valid name has its parameters computed with the check
    P, spacing, t = _checked_points(points, closed, parametrization if isinstance(parametrization, str) else None)
    parametrization = _validate.as_choice(parametrization, "parametrization", PARAMETRIZATIONS)
    magnitude = check_magnitude(magnitude)
    gw = _validate.as_positive_float(gradient_weight, "gradient_weight")
    if t is None:
        t = parameters(P, parametrization, closed=closed)
    m, d = P.shape
    if gradients is None or (not isinstance(gradients, (str, np.ndarray)) and hasattr(gradients, "__len__") and len(gradients) == 0):
        # no gradients (None, {} or []): natural ends (or periodic)
        curve, sol = natural_solve(P, t, parametrization, closed)
        return _result(curve, sol, P, t, np.empty(0, dtype=np.int64), np.empty((0, d)), parametrization, closed, spacing)
    idx, vec = _gradients.resolve(gradients, P, t, closed, parametrization, magnitude, every=False)
    knots, cmap, n_unknowns = knot_layout(t, parametrization, closed)
    R = _rows.Rows.make
    rows = _rows.Rows.concat(
        [
            R(t[:m], 0, P, kind=0, refs=np.arange(m), hard=True),
            R(t[idx], 1, vec, kind=1, refs=idx, weights=gw),
        ]
    )
    sol = _solve.solve_constraints(knots, DEGREE, rows, column_map=cmap, n_unknowns=n_unknowns)
    curve = BSpline._unchecked(knots, sol.control_points, DEGREE)
    return _result(curve, sol, P, t, idx, vec, parametrization, closed, spacing)


def fit(
    points: Any,
    gradients: Any,
    *,
    weights: Any = None,
    gradient_weights: Any = None,
    magnitude: str | float | None = None,
    parametrization: str = "chord",
) -> FitResult:
    """A quintic B-spline through or close to points that all have gradients (paper §3.2).

    Eq. (11) and Eq. (15) at every point: 2m equations in m + 4 control points (Table 1).
    m < 4: underdetermined -- the exact solution minimizing the fairness energy ∫|R''|² dt
    (Lagrange multipliers; rigid-motion invariant); m = 4: determined, exact; m > 4:
    overdetermined -- weighted least squares, the curve passes close.

    Parameters
    ----------
    points : array_like, shape (m, d)
    gradients : array_like (m, d), sequence of m entries, or mapping covering every index
        Entries as for :func:`interpolate` (vectors exact unless ``magnitude`` is given).
    weights : float or array_like (m,), optional
        Least-squares weights of the position equations (default 1).
    gradient_weights : float or array_like (m,), optional
        Least-squares weights of the gradient equations (default 1).
    magnitude, parametrization
        As for :func:`interpolate`.

    Returns
    -------
    FitResult

    Examples
    --------
    >>> r = fit([[0, 0], [1, 0.5], [2, 0]], [[1, 0.5], [1, 0], [1, -0.5]])
    >>> r.system, r.n_equations, r.n_unknowns, r.exact, r.passes_through
    ('underdetermined', 6, 7, True, True)
    """
    P = _check_points(points, False)
    parametrization = _validate.as_choice(parametrization, "parametrization", PARAMETRIZATIONS)
    magnitude = check_magnitude(magnitude)
    m, d = P.shape
    t = parameters(P, parametrization)
    if gradients is None:
        raise InvalidInputError("gradients must be given at every point for fit; got None")
    idx, vec = _gradients.resolve(gradients, P, t, False, parametrization, magnitude, every=True)
    order = np.argsort(idx)
    idx, vec = idx[order], vec[order]
    w = _weights(weights, "weights", m)
    gw = _weights(gradient_weights, "gradient_weights", m)
    knots, _, _ = knot_layout(t, parametrization, False)
    R = _rows.Rows.make
    rows = _rows.Rows.concat(
        [R(t, 0, P, kind=0, refs=np.arange(m), weights=w), R(t, 1, vec, kind=1, refs=np.arange(m), weights=gw)]
    )
    sol = _solve.solve_constraints(knots, DEGREE, rows)
    curve = BSpline._unchecked(knots, sol.control_points, DEGREE)
    return _result(curve, sol, P, t, idx, vec, parametrization, False)


def _weights(value: Any, name: str, m: int) -> np.ndarray:
    if value is None:
        return np.ones(m)
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(m, float(arr))
    if arr.shape != (m,):
        raise InvalidInputError(f"{name} must be a number or have shape ({m},); got {arr.shape}")
    if not np.all(np.isfinite(arr) & (arr > 0)):
        bad = float(arr[~(np.isfinite(arr) & (arr > 0))][0])
        raise InvalidInputError(f"{name} must be finite and > 0; got {bad!r}")
    return arr
