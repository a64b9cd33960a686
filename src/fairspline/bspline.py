"""The immutable non-rational B-spline curve (paper §2.1, Eqs. 1–7).

A :class:`BSpline` holds a knot vector, control points (dimension 2 or 3) and a degree.  The
paper's curve is :meth:`BSpline.uniform`: uniform *floating* knots -5, -4, ..., n + 5 with the
domain [0, n], so that segment j (t in [j, j + 1]) uses q_j ... q_{j+5} and its basis, with
u = t - j, is exactly Eq. (3).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _backend, _validate
from ._backend import backend
from ._numeric import PiecewisePolynomial, _hodograph_step
from ._validate import MAX_CONTROL_POINTS, MAX_DEGREE, curve_limits
from .errors import InvalidInputError

__all__ = ["BSpline", "MAX_DEGREE", "MAX_CONTROL_POINTS", "curve_limits", "DEFAULT_DOMAIN_TOL", "uniform_knots",
           "uniform_clamped_knots", "greville", "backend"]

#: Parameters this close to the domain (relative to its length) count as inside it and are
#: clamped onto it, so round-off in a computed parameter never raises.
DEFAULT_DOMAIN_TOL = 1e-12

# Piecewise-polynomial (Taylor) form of each curve, built on first evaluation and dropped with
# the curve.  A curve is immutable, so the table can never go stale; keeping it outside the
# dataclass leaves the public fields exactly (knots, control_points, degree).
# On the Rust backend the cached object is the compiled core's TaylorForm (same interface).
#: A curve's Taylor form, kept with the name of the backend that built it: a form built by one
#: backend is never handed to the other's code (``_backend.use`` switches backends at run time).
_PP_CACHE: "weakref.WeakKeyDictionary[BSpline, tuple[str, PiecewisePolynomial | Any | None]]" = weakref.WeakKeyDictionary()

#: Shortest piece, relative to the domain, evaluated through Taylor coefficients; shorter
#: pieces (1e-8 of the domain: far below any design use) fall back to the de Boor scheme.
_PP_MIN_PIECE = 1e-8


def _frozen(arr: np.ndarray) -> np.ndarray:
    """A read-only view of a read-only array: ``setflags(write=True)`` on it is refused."""
    arr.setflags(write=False)
    return arr.view()


def _rebuild(knots: np.ndarray, control_points: np.ndarray, degree: int) -> "BSpline":
    """Unpickling hook: a curve from already-validated arrays."""
    return BSpline._unchecked(knots, control_points, degree)


def uniform_knots(n_control_points: int, degree: int = 5) -> np.ndarray:
    """The paper's floating uniform knots -degree, ..., n_control_points (domain [0, N - degree])."""
    return np.arange(-degree, n_control_points + 1, dtype=float)


def uniform_clamped_knots(n_segments: int, degree: int = 5) -> np.ndarray:
    """Clamped knots on [0, n_segments]: end knots repeated degree + 1 times, unit spacing inside."""
    inner = np.arange(1, n_segments, dtype=float)
    return np.concatenate([np.zeros(degree + 1), inner, np.full(degree + 1, float(n_segments))])


def greville(knots: np.ndarray, degree: int) -> np.ndarray:
    """Greville abscissae: the averages of ``degree`` consecutive knots, one per control point."""
    knots = np.asarray(knots, dtype=float)
    n = len(knots) - degree - 1
    c = np.cumsum(np.concatenate([[0.0], knots]))
    return (c[degree + 1 : degree + 1 + n] - c[1 : 1 + n]) / degree


def _check_connected(knots: np.ndarray, degree: int, n: int) -> None:
    """Refuse an interior knot of multiplicity above ``degree``: the curve would break there.

    At multiplicity ``degree`` a curve is still continuous (C0, a possible corner); at
    ``degree + 1`` inside the domain its two sides are separate curves with a gap between
    them, which arc length, deviation and fairing would silently treat as one.
    """
    # every copy of a value strictly inside the domain (knots[degree], knots[n]) lies in
    # knots[degree + 1 : n], the knots being non-decreasing: a run of degree + 1 equal ones there
    inner = knots[degree + 1 : n]
    if inner.shape[0] <= degree:
        return
    bad = inner[degree:] == inner[:-degree]
    if bad.any():
        v = float(inner[int(np.argmax(bad))])
        count = int(np.count_nonzero(knots == v))
        raise InvalidInputError(
            f"knots must repeat an interior value at most degree = {degree} times (more would break "
            f"the curve into separate pieces; split it into one curve per piece); got {v!r} {count} times"
        )


@dataclass(frozen=True, slots=True, eq=False, weakref_slot=True)
class BSpline:
    """A non-rational B-spline curve R(t) = sum_i N_{i,degree}(t) q_i (Eq. 1).

    Parameters
    ----------
    knots : array_like, shape (N + degree + 1,)
        Non-decreasing knot vector; the domain is [knots[degree], knots[N]].
    control_points : array_like, shape (N, 2) or (N, 3)
        The control points q_0 ... q_{N-1}; N >= degree + 1.
    degree : int, default 5
        Polynomial degree, 1 to :data:`MAX_DEGREE` = 15 (the paper uses 5).

    At most ``curve_limits.max_control_points`` control points (:data:`MAX_CONTROL_POINTS` =
    100,000 unless raised: ``fairspline.bspline.curve_limits.max_control_points = n``, or
    ``--max-control-points`` on the command line); curves the library computes internally
    (interpolation, knot insertion) are not re-checked.

    The object is immutable: its arrays are read-only copies, there are no setters, and every
    operation returns a new curve.  Compare with :meth:`allclose` (``==`` is identity).

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> c = BSpline.uniform(np.array([[0, 0], [1, 2], [2, 3], [3, 3], [4, 2], [5, 0], [6, 1]]))
    >>> c.domain, c.n_segments
    ((0.0, 2.0), 2)
    >>> c.evaluate(0.0).round(6).tolist()  # Eq. (11): (q0 + 26 q1 + 66 q2 + 26 q3 + q4) / 120
    [2.0, 2.75]
    """

    knots: np.ndarray
    control_points: np.ndarray
    degree: int = 5

    def __post_init__(self) -> None:
        if _backend.RUST and self._fast_init():
            return
        degree = _validate.as_degree(self.degree)
        cp = _validate.as_points(
            self.control_points,
            "control_points",
            min_count=degree + 1,
            rule_suffix=f" for degree {degree}",
        )
        _validate.check_control_point_count(cp.shape[0])
        knots = _validate.as_knots(self.knots, "knots")
        n = cp.shape[0]
        if knots.shape[0] != n + degree + 1:
            raise InvalidInputError(
                f"knots must have len(control_points) + degree + 1 = {n + degree + 1} entries; "
                f"got {knots.shape[0]}"
            )
        if not knots[degree] < knots[n]:
            raise InvalidInputError(
                f"knots must give a non-empty domain, knots[{degree}] < knots[{n}]; "
                f"got {float(knots[degree])!r} and {float(knots[n])!r}"
            )
        # multiplicities are run lengths of the (sorted) knot vector
        starts = np.flatnonzero(np.concatenate(([True], knots[1:] != knots[:-1])))
        counts = np.diff(np.append(starts, knots.shape[0]))
        if counts.max() > degree + 1:
            v = knots[starts[np.argmax(counts)]]
            raise InvalidInputError(
                f"knots must repeat no value more than degree + 1 = {degree + 1} times; "
                f"got {float(v)!r} {int(counts.max())} times"
            )
        _check_connected(knots, degree, n)
        object.__setattr__(self, "knots", _frozen(knots))
        object.__setattr__(self, "control_points", _frozen(cp))
        object.__setattr__(self, "degree", degree)

    def _fast_init(self) -> bool:
        """Construction of float64 arrays checked in one compiled pass (the Rust backend).

        The same rules as the full checks; False sends anything else (other types, or a
        rule broken) through them, for their conversion or their message.
        """
        knots, cp, degree = self.knots, self.control_points, self.degree
        core = _backend.core  # not None whenever _backend.RUST (the caller's condition)
        if not (
            core is not None
            and type(degree) is int
            and 1 <= degree <= MAX_DEGREE  # curve_ok takes any degree; the core computes to 15
            and type(knots) is np.ndarray
            and type(cp) is np.ndarray
            and knots.dtype == np.float64
            and cp.dtype == np.float64
            and knots.ndim == 1
            and cp.ndim == 2
            and cp.shape[0] <= curve_limits.max_control_points
            and core.curve_ok(knots, cp, degree)
        ):
            return False
        _check_connected(knots, degree, cp.shape[0])
        object.__setattr__(self, "knots", _frozen(np.array(knots)))
        object.__setattr__(self, "control_points", _frozen(np.array(cp)))
        return True

    # ------------------------------------------------------------------ construction
    @classmethod
    def _unchecked(cls, knots: np.ndarray, control_points: np.ndarray, degree: int, *, copy: bool = True) -> "BSpline":
        """Internal constructor for already-valid float64 arrays (scipy's ``construct_fast``).

        ``copy=False`` takes over fresh arrays that nothing else will write (a solver's
        result): they are made read-only in place instead of copied.
        """
        take = (lambda a: np.array(a, dtype=float)) if copy else (lambda a: np.asarray(a, dtype=float))
        obj = object.__new__(cls)
        object.__setattr__(obj, "knots", _frozen(take(knots)))
        object.__setattr__(obj, "control_points", _frozen(take(control_points)))
        object.__setattr__(obj, "degree", int(degree))
        return obj

    def __reduce__(self) -> tuple:
        # pickle and copy.deepcopy would otherwise restore writeable arrays
        return (_rebuild, (np.array(self.knots), np.array(self.control_points), self.degree))

    @classmethod
    def uniform(cls, control_points: Any, degree: int = 5) -> "BSpline":
        """The paper's curve: uniform floating knots -degree ... N, domain [0, N - degree].

        With N = n + 5 control points a quintic has n segments and N + 6 knots -5 ... n + 5.
        """
        degree = _validate.as_degree(degree)
        cp = _validate.as_points(
            control_points, "control_points", min_count=degree + 1, rule_suffix=f" for degree {degree}"
        )
        return cls(uniform_knots(cp.shape[0], degree), cp, degree)

    @classmethod
    def from_scipy(cls, spline: Any) -> "BSpline":
        """Build from a :class:`scipy.interpolate.BSpline` with coefficients of shape (n, d)."""
        t = np.asarray(spline.t, dtype=float)
        k = int(spline.k)
        c = np.asarray(spline.c, dtype=float)
        n = len(t) - k - 1
        return cls(t, c[:n], k)

    def to_scipy(self, extrapolate: bool = False) -> Any:
        """The same curve as a :class:`scipy.interpolate.BSpline` (copies of the arrays)."""
        from scipy.interpolate import BSpline as _ScipyBSpline

        return _ScipyBSpline(np.array(self.knots), np.array(self.control_points), self.degree, extrapolate=extrapolate)

    # ------------------------------------------------------------------ properties
    @property
    def dimension(self) -> int:
        """2 for a planar curve, 3 for a space curve."""
        return int(self.control_points.shape[1])

    @property
    def n_control_points(self) -> int:
        return int(self.control_points.shape[0])

    @property
    def domain(self) -> tuple[float, float]:
        """Parameter interval [knots[degree], knots[N]]."""
        return float(self.knots[self.degree]), float(self.knots[self.n_control_points])

    @property
    def breakpoints(self) -> np.ndarray:
        """Distinct knot values inside the domain, ends included (segment boundaries)."""
        a, b = self.domain
        k = self.knots
        return np.unique(k[(k >= a) & (k <= b)])

    @property
    def n_segments(self) -> int:
        """Number of polynomial pieces (non-empty knot spans) in the domain."""
        return int(len(self.breakpoints) - 1)

    @property
    def is_uniform(self) -> bool:
        """True for the paper's floating uniform knot vector (unit spacing throughout)."""
        return bool(np.allclose(np.diff(self.knots), 1.0, rtol=0, atol=1e-12))

    def __repr__(self) -> str:
        a, b = self.domain
        return (
            f"<BSpline degree={self.degree}, dimension={self.dimension}, "
            f"control_points={self.n_control_points}, domain=[{a:g}, {b:g}]>"
        )

    def _repr_png_(self) -> bytes | None:
        """A small figure for notebooks (Jupyter, VS Code): the curve with its curvature comb
        and curvature graph (:func:`fairspline.plot.repr_png`); None without matplotlib."""
        from ._display import png

        return png(self)

    # ------------------------------------------------------------------ evaluation
    def _params(self, t: Any, extrapolate: bool) -> tuple[np.ndarray, bool]:
        core = _backend.core  # set exactly when _backend.RUST
        if core is not None:
            # Fast path of the compiled core: a float64 vector (or a float) already finite and
            # inside the domain needs neither a copy nor clipping (evaluation keeps no
            # reference to it).  Anything else takes the full check below, for its message.
            a, b = (-np.inf, np.inf) if extrapolate else self.domain
            if type(t) is np.ndarray and t.dtype == np.float64 and t.ndim == 1 and t.flags.c_contiguous:
                if core.params_ok(t, a, b):
                    return t, False
            elif type(t) is float and a <= t <= b and t - t == 0.0:
                return np.array([t]), True
        tt, scalar = _validate.as_params(t, "t")
        if not extrapolate:
            a, b = self.domain
            eps = DEFAULT_DOMAIN_TOL * (b - a)
            outside = (tt < a - eps) | (tt > b + eps)
            if np.any(outside):
                bad = tt[outside][0]
                raise InvalidInputError(
                    f"t must lie in the domain [{a:g}, {b:g}] (pass extrapolate=True to extend the end pieces); got {float(bad)!r}"
                )
            np.clip(tt, a, b, out=tt)  # tt is a fresh copy: clip in place (memory)
        return tt, scalar

    def evaluate(self, t: Any, nu: int = 0, *, extrapolate: bool = False) -> np.ndarray:
        """Point (nu = 0) or nu-th derivative dⁿR/dtⁿ at parameter(s) t (Eqs. 3–7).

        Parameters
        ----------
        t : float or array_like, shape (m,)
            Parameters in the domain.
        nu : int, default 0
            Derivative order, >= 0.  Orders above the degree give zero vectors.
        extrapolate : bool, default False
            Outside the domain, evaluate the end polynomial pieces instead of raising.

        Returns
        -------
        ndarray, shape (d,) for scalar t, (m, d) for array t.

        Raises
        ------
        InvalidInputError
            For a negative or non-integer ``nu``, non-finite t, or t outside the domain
            (beyond round-off) without ``extrapolate``.

        Notes
        -----
        Runs on the curve's piecewise Taylor form (built once, exactly, from the B-spline
        basis and its derivatives); for the paper's knots it equals Eqs. (3)–(7) segment by
        segment.  Interior knots are right-continuous; the domain end belongs to the last piece.

        Examples
        --------
        >>> import numpy as np
        >>> from fairspline import BSpline
        >>> c = BSpline.uniform(np.c_[np.arange(7.0), np.arange(7.0) ** 2])
        >>> c.evaluate(np.array([0.0, 2.0]), 1).round(12).tolist()  # Eq. (15) at both ends
        [[1.0, 4.0], [1.0, 8.0]]
        >>> c(1.0).shape, c(np.array([1.0])).shape
        ((2,), (1, 2))
        """
        nu = _validate.as_int(nu, "nu", minimum=0)
        tt, scalar = self._params(t, extrapolate)
        out = self._evaluate(tt, nu)
        return out[0] if scalar else out

    __call__ = evaluate

    def _pp(self) -> PiecewisePolynomial | None:
        """The cached Taylor form that evaluation runs on (exact conversion, Eqs. 3–7).

        None when the knot vector has a piece so short against the domain that Taylor
        coefficients (which scale like h**-r) would lose digits or overflow; such curves are
        evaluated by the triangular de Boor scheme instead, which has no such limit.
        """
        cached = _PP_CACHE.get(self)
        if cached is not None and cached[0] == _backend.NAME:
            return cached[1]
        pp = None
        if _backend.RUST:
            candidate = _backend.taylor_form(self.knots, self.control_points, self.degree)
            core = _backend.core  # not None whenever _backend.RUST
            if candidate is not None and core is not None:
                # shortest piece and domain length from the form's breaks, in one call
                shortest, width = core.taylor_piece_range(candidate)
                pp = candidate if shortest >= _PP_MIN_PIECE * width else None
        else:
            br = self.breakpoints
            if np.diff(br).min() >= _PP_MIN_PIECE * (br[-1] - br[0]):
                pp = _backend.taylor_form(self.knots, self.control_points, self.degree)
        _PP_CACHE[self] = (_backend.NAME, pp)
        return pp

    def _evaluate(self, t: np.ndarray, nu: int = 0) -> np.ndarray:
        """Evaluate without checks (t already an in-domain 1-D float array)."""
        pp = self._pp()
        if pp is not None:
            return pp.evaluate(t, nu)
        if nu > self.degree:
            return np.zeros((t.shape[0], self.dimension))
        curve = self._derivative_unchecked(nu) if nu else self
        return _backend.evaluate_spline(curve.knots, curve.control_points, curve.degree, t)

    def derivatives(self, t: Any, nu_max: int, *, extrapolate: bool = False) -> np.ndarray:
        """Derivatives of orders 0 ... nu_max at t, shape (nu_max + 1, m, d) (or (nu_max + 1, d)).

        All orders come from one pass over the parameters (Horner's rule for a polynomial and
        its derivatives), which is what curvature needs (orders 0–2 together).

        Examples
        --------
        >>> import numpy as np
        >>> from fairspline import BSpline
        >>> c = BSpline.uniform(np.c_[np.arange(6.0), np.arange(6.0) ** 2])
        >>> (c.derivatives(0.0, 2).round(12) + 0.0).tolist()  # R, R' (Eq. 15), R'' at t = 0
        [[2.0, 4.5], [1.0, 4.0], [0.0, 2.0]]
        """
        nu_max = _validate.as_int(nu_max, "nu_max", minimum=0)
        tt, scalar = self._params(t, extrapolate)
        out = self._derivatives(tt, nu_max)
        return out[:, 0] if scalar else out

    def _derivatives(self, t: np.ndarray, nu_max: int, nu_min: int = 0) -> np.ndarray:
        """Orders nu_min ... nu_max without checks, shape (nu_max - nu_min + 1, m, d)."""
        pp = self._pp()
        if pp is not None:
            return pp.derivatives(t, nu_max, nu_min)
        out = np.zeros((nu_max - nu_min + 1, t.shape[0], self.dimension))
        for nu in range(nu_min, min(nu_max, self.degree) + 1):
            out[nu - nu_min] = self._evaluate(t, nu)
        return out

    def knot_points(self) -> np.ndarray:
        """Geometric knot positions R(t_i) at the breakpoints, shape (n_segments + 1, d)."""
        return self._evaluate(self.breakpoints)

    # ------------------------------------------------------------------ derived curves
    def derivative(self, nu: int = 1) -> "BSpline":
        """The hodograph dⁿR/dtⁿ as a B-spline of degree ``degree - nu`` (nu <= degree)."""
        nu = _validate.as_int(nu, "nu", minimum=0, maximum=self.degree)
        return self._derivative_unchecked(nu)

    def _derivative_unchecked(self, nu: int) -> "BSpline":
        # nu == degree gives a piecewise-constant spline of degree 0: not a public curve type,
        # but evaluated correctly by the kernels (one basis function per span).
        curve = self
        for _ in range(nu):
            k = curve.degree
            q = _hodograph_step(curve.knots, curve.control_points, k)  # 0/0 = 0 at repeated knots
            curve = BSpline._unchecked(curve.knots[1:-1], q, k - 1)
        return curve

    def with_control_points(self, control_points: Any) -> "BSpline":
        """Same knots and degree, new control points (same count and dimension)."""
        cp = _validate.as_points(control_points, "control_points", min_count=1)
        if cp.shape[0] != self.n_control_points:
            raise InvalidInputError(
                f"control_points must keep the count {self.n_control_points}; got {cp.shape[0]}"
            )
        if cp.shape[1] != self.dimension:
            raise InvalidInputError(
                f"control_points must keep the dimension {self.dimension}; got {cp.shape[1]}"
            )
        return BSpline(self.knots, cp, self.degree)

    def reversed(self) -> "BSpline":
        """The same point set traversed backwards on the same domain: R'(t) = R(a + b - t)."""
        a, b = self.domain
        old = self.knots[::-1]
        knots = (a + b) - old
        # Keep the domain exactly [a, b] (a + b - a need not round to b) and the knots ordered.
        knots[old == b] = a
        knots[old == a] = b
        inside = (old > a) & (old < b)
        knots[inside] = np.clip(knots[inside], a, b)
        knots[old < a] = np.maximum(knots[old < a], b)
        knots[old > b] = np.minimum(knots[old > b], a)
        knots = np.maximum.accumulate(knots)
        return BSpline._unchecked(knots, self.control_points[::-1], self.degree)

    def insert_knot(self, x: float, times: int = 1) -> "BSpline":
        """Boehm knot insertion: the same curve with the knot ``x`` inserted ``times`` times.

        The multiplicity of ``x`` may not exceed the degree (degree + 1 at a domain end).
        """
        x = _validate.as_float(x, "x")
        times = _validate.as_int(times, "times", minimum=0)
        a, b = self.domain
        if not a <= x <= b:
            raise InvalidInputError(f"x must lie in the domain [{a:g}, {b:g}]; got {x!r}")
        mult = int(np.sum(self.knots == x))
        cap = self.degree + 1 if x in (a, b) else self.degree
        if mult + times > cap:
            raise InvalidInputError(f"times must keep the multiplicity of {x!r} <= {cap}; got {mult} + {times}")
        t = np.array(self.knots)
        p = np.array(self.control_points)
        k = self.degree
        for _ in range(times):
            # span s with t[s] <= x < t[s+1]; at the right domain end use the last span ending at b.
            s = int(np.searchsorted(t, x, side="right") - 1)
            if s >= len(p):
                s = int(np.searchsorted(t, x, side="left") - 1)
            new = np.empty((len(p) + 1, p.shape[1]))
            new[: s - k + 1] = p[: s - k + 1]
            i = np.arange(s - k + 1, s + 1)
            alpha = (x - t[i]) / (t[i + k] - t[i])
            new[i] = (1 - alpha)[:, None] * p[i - 1] + alpha[:, None] * p[i]
            new[s + 1 :] = p[s:]
            t = np.insert(t, s + 1, x)
            p = new
        return BSpline._unchecked(t, p, k)

    def clamped(self) -> "BSpline":
        """The same geometry on a clamped knot vector (end knots of multiplicity degree + 1).

        Exact knot insertion (Boehm) raises the multiplicity of both domain ends to the degree;
        the control points outside the domain then drop out.  CAD exports use this form, in which
        the first and last control points are the curve's end points.

        Examples
        --------
        >>> import numpy as np
        >>> from fairspline import BSpline
        >>> c = BSpline.uniform(np.random.default_rng(0).normal(size=(8, 2)))
        >>> k = c.clamped()
        >>> k.knots.tolist()
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0]
        >>> t = np.linspace(0, 3, 7)
        >>> bool(np.allclose(k(t), c(t), rtol=0, atol=1e-13)), bool(np.allclose(k.control_points[0], c(0.0)))
        (True, True)
        """
        k = self.degree
        a, b = self.domain
        curve = self
        ma = int(np.sum(curve.knots == a))
        if ma < k:
            curve = curve.insert_knot(a, k - ma)
        mb = int(np.sum(curve.knots == b))
        if mb < k:
            curve = curve.insert_knot(b, k - mb)
        t = curve.knots
        p = curve.control_points
        first = int(np.searchsorted(t, a, side="left"))  # index of the first knot equal to a
        last = int(np.searchsorted(t, b, side="right"))  # one past the last knot equal to b
        # Keep knots with one extra a (and b) so each end has multiplicity degree + 1.
        lo = first - (k + 1 - int(np.sum(t == a)))
        hi = last + (k + 1 - int(np.sum(t == b)))
        lo = max(lo, 0)
        new_t = np.array(t[lo:hi])
        new_t[: k + 1] = a
        new_t[-(k + 1) :] = b
        n_new = len(new_t) - k - 1
        new_p = p[lo : lo + n_new]
        return BSpline._unchecked(new_t, new_p, k)

    def allclose(self, other: "BSpline", tol: float = 1e-12) -> bool:
        """Same degree, and knots and control points equal within ``tol`` (absolute)."""
        return (
            isinstance(other, BSpline)
            and self.degree == other.degree
            and self.knots.shape == other.knots.shape
            and self.control_points.shape == other.control_points.shape
            and bool(np.allclose(self.knots, other.knots, rtol=0, atol=tol))
            and bool(np.allclose(self.control_points, other.control_points, rtol=0, atol=tol))
        )

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned box of the control points (it contains the curve)."""
        return self.control_points.min(axis=0), self.control_points.max(axis=0)

    def size(self) -> float:
        """Diagonal of :meth:`bounding_box`: the curve's length scale for relative tolerances."""
        lo, hi = self.bounding_box()
        return float(np.hypot.reduce(hi - lo)) if self.dimension else 0.0
