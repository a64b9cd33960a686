"""Curvature, radius of curvature and arc length (paper §2.1–2.2, Eqs. 8–10).

Sign convention, fixed here once for all of fairspline: the planar signed curvature is
``kappa = (x' y'' - y' x'') / |R'|**3``, positive where the tangent turns counter-clockwise in a
y-up frame; reversing the curve flips the sign.  For space curves ``curvature`` is the
magnitude |kappa| of the curvature vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _backend, _validate
from ._numeric import curvature_vector_from_derivatives, gauss_legendre, kappa_from_derivatives
from ._torsion import kappa_k2tau, kappa_zero, torsion_from_parts
from .bspline import BSpline
from .errors import InvalidInputError

__all__ = [
    "DEFAULT_ARC_TOL",
    "DEFAULT_RADIUS_LIMIT_FACTOR",
    "default_radius_limit",
    "curve_extent",
    "curvature_vector",
    "curvature",
    "radius_of_curvature",
    "cap_radius",
    "ArcLength",
    "arc_length",
    "CurvatureProfile",
    "PROFILE_MAX_SAMPLES",
    "profile",
]

#: Relative accuracy of arc-length tables; SPEC promises 1e-10, we build to 1e-13 per piece.
DEFAULT_ARC_TOL = 1e-13

#: Without an explicit limit, |radius| is capped at this many times the curve's size (the
#: diagonal of its control-point box).  The paper: "a limit value should be assigned".
DEFAULT_RADIUS_LIMIT_FACTOR = 10.0

# Gauss–Legendre order used on each accepted arc-length interval, and the lower order it is
# checked against.  The speed |R'| of a quintic is the square root of a degree-8 polynomial:
# smooth where it does not dip towards zero, where the adaptive bisection takes over.
_GL_HIGH = 24
_GL_LOW = 12
_MAX_BISECTIONS = 40
# Upper bound on pending quadrature pieces, so no input can make the table explode.
_MAX_PIECES = 1 << 20


def _compiled(curve: BSpline) -> Any | None:
    """The curve's compiled Taylor form on the Rust backend, else None (numpy path).

    None also on the Rust backend for a curve without a Taylor form (pieces too short): those
    take the numpy formulas below, on the compiled de Boor evaluation.
    """
    return curve._pp() if _backend.RUST else None


#: The smallest positive normal float (np.finfo is slow to ask on every call).
_TINY = float(np.finfo(float).tiny)

# Samples per knot span for the extent behind the default radius limit: enough to see the
# curve's own bounding box to a few per cent (the control points can lie far outside it).
_EXTENT_SAMPLES_PER_SPAN = 8


def curve_extent(curve: BSpline) -> float:
    """Diagonal of the bounding box of the curve itself (sampled), not of its control points.

    Interpolating quintics with gradients can have control points hundreds of units from a curve
    a few dozen units across, so :meth:`BSpline.size` overstates the curve's scale there.
    """
    form = _compiled(curve)
    if form is not None:
        return form.extent(_EXTENT_SAMPLES_PER_SPAN)
    bp = curve.breakpoints
    u = np.linspace(0.0, 1.0, _EXTENT_SAMPLES_PER_SPAN, endpoint=False)
    t = np.append((bp[:-1, None] + np.diff(bp)[:, None] * u).ravel(), bp[-1])
    pts = curve._evaluate(t)
    return float(np.hypot.reduce(pts.max(axis=0) - pts.min(axis=0)))


def default_radius_limit(curve: BSpline) -> float:
    """The radius cap used when none is given: ``DEFAULT_RADIUS_LIMIT_FACTOR * curve_extent(curve)``.

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> line = BSpline.uniform(np.c_[np.arange(6.0) * 3, np.arange(6.0) * 4])  # from (6, 8) to (9, 12)
    >>> round(default_radius_limit(line), 9)
    50.0
    """
    return DEFAULT_RADIUS_LIMIT_FACTOR * max(curve_extent(curve), _TINY)


def _first_second(curve: BSpline, t: Any) -> tuple[np.ndarray, np.ndarray, bool]:
    tt, scalar = curve._params(t, extrapolate=False)
    d = curve._derivatives(tt, 2, 1)  # R' and R'' from one pass (R itself is not stored)
    return d[0], d[1], scalar


def curvature_vector(curve: BSpline, t: Any) -> np.ndarray:
    """Curvature vector ((R' x R'') x R') / |R'|^4 (Eq. 8), shape (d,) or (m, d).

    Points from the curve towards the centre of curvature; its length is |kappa|.  Uses the
    identity (a x b) x a = b (a.a) - a (a.b), valid in 2D and 3D.  Where R' = 0 the result is
    NaN (the curvature of a cusp is undefined).
    """
    d1, d2, scalar = _first_second(_validate.check_curve(curve), t)
    v = curvature_vector_from_derivatives(d1, d2)
    return v[0] if scalar else v


def curvature(curve: BSpline, t: Any) -> np.ndarray | float:
    """Curvature at t (Eq. 9): signed in 2D (counter-clockwise positive), magnitude in 3D.

    Where the speed |R'| is zero the curvature is undefined and NaN is returned (no warning).

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline, curvature
    >>> line = BSpline.uniform(np.c_[np.arange(6.0), 2 * np.arange(6.0)])
    >>> float(curvature(line, 0.5))
    0.0
    """
    curve = _validate.check_curve(curve)
    form = _compiled(curve)
    if form is not None:
        tt, scalar = curve._params(t, extrapolate=False)
        k = form.curvature(tt)  # fused: no derivative arrays, memory of the result only
    else:
        d1, d2, scalar = _first_second(curve, t)
        k = kappa_from_derivatives(d1, d2)
    return float(k[0]) if scalar else k


def cap_radius(kappa: np.ndarray, limit: float) -> np.ndarray:
    """Radius 1/kappa (Eq. 10) with |radius| capped at ``limit``, keeping kappa's sign.

    kappa = 0 (straight, or an inflection) gives +limit.  NaN (the undefined curvature where
    R' = 0) stays NaN: a cusp's radius is not the limit value, so it is not disguised as one.

    Examples
    --------
    >>> cap_radius([0.5, -0.5, 0.0, -1e-9], 100.0).tolist()
    [2.0, -2.0, 100.0, -100.0]
    """
    kappa = np.asarray(kappa, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        big = np.abs(kappa) * limit > 1.0
        r = np.where(big, 1.0 / np.where(big, kappa, 1.0), 0.0)
        capped = np.abs(kappa) * limit <= 1.0
    return np.where(capped, np.where(kappa < 0, -limit, limit), np.where(np.isnan(kappa), np.nan, r))


def radius_of_curvature(curve: BSpline, t: Any, *, limit: float | None = None) -> np.ndarray | float:
    """Signed radius of curvature 1/kappa (Eq. 10), |radius| capped at ``limit``.

    Parameters
    ----------
    curve : BSpline
    t : float or array_like
    limit : float, optional
        The paper's limit value; default :func:`default_radius_limit`.
    """
    curve = _validate.check_curve(curve)
    limit = default_radius_limit(curve) if limit is None else _validate.as_positive_float(limit, "limit")
    form = _compiled(curve)
    if form is not None:
        tt, scalar = curve._params(t, extrapolate=False)
        r = cap_radius(form.curvature(tt), limit)
    else:
        d1, d2, scalar = _first_second(curve, t)
        r = cap_radius(kappa_from_derivatives(d1, d2), limit)
    return float(r[0]) if scalar else r


def _speed(curve: BSpline, t: np.ndarray) -> np.ndarray:
    form = _compiled(curve)
    if form is not None:
        return form.speed(np.ascontiguousarray(t))
    d1 = curve._evaluate(t, 1)
    return np.sqrt(np.einsum("ij,ij->i", d1, d1))


def _gl_integrate(curve: BSpline, a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    """∫_a^b |R'(t)| dt for arrays of intervals with the n-point rule (one vectorized call)."""
    x, w = gauss_legendre(n)
    form = _compiled(curve)
    if form is not None:
        # every interval lies inside one polynomial piece (table intervals and their parts),
        # which the compiled rule locates once per interval
        return form.gl_integrate(np.ascontiguousarray(a), np.ascontiguousarray(b), x, w)
    h = b - a
    nodes = a[:, None] + h[:, None] * x[None, :]
    sp = _speed(curve, nodes.ravel()).reshape(nodes.shape)
    # an explicit row sum, not a matrix product: BLAS may sum in an order that depends on
    # the number of rows, and then a scalar call would differ from an array call in the last bit
    return h * (sp * w).sum(axis=1)


def _check_length(rough: float) -> None:
    if not math.isfinite(rough):
        raise InvalidInputError(
            "curve must have a length representable in floating point (control points of "
            f"magnitude up to about 1e150); got a length of {rough!r}"
        )


class ArcLength:
    """Arc-length table of a curve: perimeter, s(t) and its inverse t(s).

    The domain is split at the knots and bisected adaptively until, on every piece, the
    24-point Gauss–Legendre value agrees with the sum over its halves to ``tol`` times the
    perimeter; cumulative lengths at the piece ends are stored.  ``s(t)`` integrates the piece
    containing t with the same 24-point rule (accurate there, since the piece passed the test),
    and ``t(s)`` inverts it by safeguarded Newton iteration.  Both are exact to about 1e-12
    relative where the SPEC promises 1e-10.

    Parameters
    ----------
    curve : BSpline
    tol : float, default DEFAULT_ARC_TOL
        Relative accuracy of each piece.

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline, ArcLength
    >>> line = BSpline.uniform(np.c_[np.arange(6.0) * 3, np.arange(6.0) * 4])
    >>> round(ArcLength(line).total, 12)  # one segment of a uniformly parametrized line
    5.0
    """

    __slots__ = ("curve", "tol", "_edges", "_cum", "total")

    def __init__(self, curve: BSpline, *, tol: float = DEFAULT_ARC_TOL) -> None:
        self.curve = _validate.check_curve(curve)
        self.tol = _validate.as_positive_float(tol, "tol")
        edges, cum = self._build()
        self._edges = edges
        self._cum = cum
        self.total = float(cum[-1])

    def _build(self) -> tuple[np.ndarray, np.ndarray]:
        curve = self.curve
        form = _compiled(curve)
        if form is not None:
            # the same breadth-first bisection, per interval in compiled code
            xh, wh = gauss_legendre(_GL_HIGH)
            xl, wl = gauss_legendre(_GL_LOW)
            rough, edges, cum = form.arc_table(self.tol, xh, wh, xl, wl, _MAX_BISECTIONS, _MAX_PIECES)
            _check_length(rough)
            return edges, cum
        bp = curve.breakpoints
        a, b = bp[:-1], bp[1:]
        rough = float(_gl_integrate(curve, a, b, _GL_HIGH).sum())
        _check_length(rough)
        scale = max(rough, _TINY)
        # Each piece gets its share of the error budget in proportion to its width, so the
        # accepted error estimates add up to at most tol * perimeter (a budget of tol * L per
        # piece let near-zero-speed pieces, each just under it, sum to more than tol * L).
        width = max(float(bp[-1] - bp[0]), _TINY)
        accepted_a: list[np.ndarray] = []
        accepted_b: list[np.ndarray] = []
        accepted_v: list[np.ndarray] = []
        whole = _gl_integrate(curve, a, b, _GL_HIGH)
        for _depth in range(_MAX_BISECTIONS):
            m = 0.5 * (a + b)
            left = _gl_integrate(curve, a, m, _GL_HIGH)
            right = _gl_integrate(curve, m, b, _GL_HIGH)
            low = _gl_integrate(curve, a, b, _GL_LOW)
            err = np.maximum(np.abs(left + right - whole), np.abs(low - whole))
            ok = err <= self.tol * scale * ((b - a) / width)
            # accept both halves of a converged interval (their sum is the better value)
            accepted_a += [a[ok], m[ok]]
            accepted_b += [m[ok], b[ok]]
            accepted_v += [left[ok], right[ok]]
            if np.all(ok):
                break
            nk = ~ok
            if 2 * int(nk.sum()) > _MAX_PIECES:
                # Only reachable when rounding noise exceeds the budget (absurd tolerances):
                # keep what is there rather than double the work again.
                accepted_a += [a[nk], m[nk]]
                accepted_b += [m[nk], b[nk]]
                accepted_v += [left[nk], right[nk]]
                break
            a = np.concatenate([a[nk], m[nk]])
            b = np.concatenate([m[nk], b[nk]])
            whole = np.concatenate([left[nk], right[nk]])
        else:  # pragma: no cover - a degree-5 speed converges long before 40 bisections
            accepted_a.append(a)
            accepted_b.append(b)
            accepted_v.append(whole)
        aa = np.concatenate(accepted_a)
        bb = np.concatenate(accepted_b)
        vv = np.concatenate(accepted_v)
        order = np.argsort(aa, kind="stable")
        aa, bb, vv = aa[order], bb[order], vv[order]
        edges = np.concatenate([aa, bb[-1:]])
        cum = np.concatenate([[0.0], np.cumsum(vv)])
        return edges, cum

    @property
    def n_pieces(self) -> int:
        """Number of quadrature pieces the adaptive table used."""
        return int(len(self._edges) - 1)

    def s(self, t: Any) -> np.ndarray | float:
        """Arc length from the start of the domain to parameter(s) t."""
        tt, scalar = self.curve._params(t, extrapolate=False)
        out = self._s(tt)
        return float(out[0]) if scalar else out

    def _s(self, tt: np.ndarray) -> np.ndarray:
        form = _compiled(self.curve)
        if form is not None:
            x, w = gauss_legendre(_GL_HIGH)
            return form.arc_s(self._edges, self._cum, np.ascontiguousarray(tt), x, w)
        e = self._edges
        i = np.clip(np.searchsorted(e, tt, side="right") - 1, 0, len(e) - 2)
        return self._cum[i] + _gl_integrate(self.curve, e[i], tt, _GL_HIGH)

    def t(self, s: Any) -> np.ndarray | float:
        """Parameter(s) at arc length s (0 <= s <= total): the inverse of :meth:`s`.

        Safeguarded Newton iteration inside the table piece that holds s; converges to
        |s(t) - s| <= 1e-13 total.  Where the speed vanishes on a stretch, any t of that
        stretch is an answer and one of them is returned.
        """
        ss, scalar = _validate.as_params(s, "s")
        L = self.total
        eps = 1e-12 * max(L, _TINY)
        if np.any((ss < -eps) | (ss > L + eps)):
            bad = ss[(ss < -eps) | (ss > L + eps)][0]
            raise InvalidInputError(f"s must lie in [0, {L!r}] (the perimeter); got {float(bad)!r}")
        out = self._t(np.clip(ss, 0.0, L))
        return float(out[0]) if scalar else out

    def _t(self, ss: np.ndarray) -> np.ndarray:
        form = _compiled(self.curve)
        if form is not None:
            # The same bracketed iteration to the same tolerance, one station at a time
            # (rust/src/arc.rs), on the 12-point rule: every table piece passed the test
            # |12-point - 24-point| <= its share of tol * perimeter, and a part of a piece
            # integrates at least as accurately, so the answer moves by less than the tolerance.
            x, w = gauss_legendre(_GL_LOW)
            return form.arc_t(self._edges, self._cum, self.total, np.ascontiguousarray(ss), x, w)
        e, cum = self._edges, self._cum
        i = np.clip(np.searchsorted(cum, ss, side="right") - 1, 0, len(e) - 2)
        lo = e[i].copy()
        hi = e[i + 1].copy()
        seg = cum[i + 1] - cum[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            frac = np.where(seg > 0, (ss - cum[i]) / seg, 0.0)
        t = lo + frac * (hi - lo)
        target_tol = 1e-13 * max(self.total, _TINY)
        active = np.ones(ss.shape, dtype=bool)
        for _ in range(60):
            idx = np.nonzero(active)[0]
            if idx.size == 0:
                break
            ti = t[idx]
            f = self._cum[i[idx]] + _gl_integrate(self.curve, e[i[idx]], ti, _GL_HIGH) - ss[idx]
            done = np.abs(f) <= target_tol
            # shrink the bracket around the root, then try Newton, falling back to bisection
            lo[idx] = np.where(f < 0, ti, lo[idx])
            hi[idx] = np.where(f > 0, ti, hi[idx])
            sp = _speed(self.curve, ti)
            with np.errstate(divide="ignore", invalid="ignore"):
                tn = ti - f / sp
            bad = ~np.isfinite(tn) | (tn <= lo[idx]) | (tn >= hi[idx])
            tn = np.where(bad, 0.5 * (lo[idx] + hi[idx]), tn)
            t[idx] = np.where(done, ti, tn)
            stuck = (hi[idx] - lo[idx]) <= 4 * np.finfo(float).eps * np.maximum(1.0, np.abs(ti))
            active[idx] = ~(done | stuck)
        return t

    def s_normalized(self, t: Any) -> np.ndarray | float:
        """Normalized arc length s̄ = s / L in [0, 1] at parameter(s) t."""
        return self.s(t) / self.total

    def t_normalized(self, s_bar: Any) -> np.ndarray | float:
        """Parameter(s) at normalized arc length s̄ in [0, 1]."""
        sb, scalar = _validate.as_params(s_bar, "s_bar")
        if np.any((sb < -1e-12) | (sb > 1 + 1e-12)):
            bad = sb[(sb < -1e-12) | (sb > 1 + 1e-12)][0]
            raise InvalidInputError(f"s_bar must lie in [0, 1]; got {float(bad)!r}")
        out = self._t(np.clip(sb, 0.0, 1.0) * self.total)
        return float(out[0]) if scalar else out

    def equal_stations(self, m: int) -> np.ndarray:
        """Parameters of m stations equally spaced in arc length, ends included (m >= 2)."""
        m = _validate.as_int(m, "m", minimum=2)
        a, b = self.curve.domain
        t = self._t(np.linspace(0.0, 1.0, m) * self.total)
        t[0], t[-1] = a, b
        return t


def arc_length(curve: BSpline, t0: float | None = None, t1: float | None = None, *, tol: float = DEFAULT_ARC_TOL) -> float:
    """Arc length ("perimeter") of the curve between t0 and t1 (default: the whole domain)."""
    table = ArcLength(curve, tol=tol)
    a, b = curve.domain
    s0 = 0.0 if t0 is None else table.s(t0)
    s1 = table.total if t1 is None else table.s(t1)
    return float(s1 - s0)


#: Most stations :func:`profile` computes in one call: the one sample limit,
#: :data:`fairspline._validate.MAX_SAMPLES` (1e7).  The result holds 6 + 3 d floats per
#: station (96 bytes for a planar curve), so the limit keeps it under about 1.2 GB; a count
#: beyond it is refused up front with an InvalidInputError rather than left to run out of memory.
PROFILE_MAX_SAMPLES = _validate.MAX_SAMPLES

#: Stations per block on the numpy path: its temporaries (the derivative arrays, the Newton
#: iteration's work arrays) are of the block's size, so a long profile needs little more
#: memory than its result.  The compiled path writes each station straight into the result.
_PROFILE_BLOCK = 1 << 14


@dataclass(frozen=True, slots=True, eq=False)
class CurvatureProfile:
    """Stations equally spaced in arc length with everything a comb or distribution needs.

    Attributes
    ----------
    t, s, s_bar : ndarray, shape (m,)
        Parameter, arc length and normalized arc length s / perimeter of each station.
    points, tangents, normals : ndarray, shape (m, d)
        Curve points, unit tangents, and unit normals (2D: tangent turned counter-clockwise;
        3D: towards the centre of curvature, zero where the curvature counts as zero,
        :data:`fairspline.space.TORSION_KAPPA_RTOL`).
    kappa, radius : ndarray, shape (m,)
        Curvature (signed in 2D) and radius capped at ``radius_limit`` (Eq. 10).
    speed : ndarray, shape (m,)
        |R'(t)|, for the first-derivative display (Figs. 7–8).
    perimeter, radius_limit : float
    knot_t, knot_s, knot_points : the breakpoints, their arc lengths and positions.
    tau, binormals : ndarray or None
        Space curves only (None in 2D): the torsion at each station (NaN where undefined,
        :func:`fairspline.torsion`) and the unit binormal tangent x normal (zero where straight).
        :func:`fairspline.space_profile` adds their rates.
    """

    t: np.ndarray
    s: np.ndarray
    s_bar: np.ndarray
    points: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    kappa: np.ndarray
    radius: np.ndarray
    speed: np.ndarray
    perimeter: float
    radius_limit: float
    knot_t: np.ndarray
    knot_s: np.ndarray
    knot_points: np.ndarray
    tau: np.ndarray | None = None
    binormals: np.ndarray | None = None

    @property
    def capped(self) -> np.ndarray:
        """True where |radius| reached the limit value (straight parts, inflections)."""
        return np.abs(self.kappa) * self.radius_limit <= 1.0


def profile(
    curve: BSpline,
    samples: int = 201,
    *,
    radius_limit: float | None = None,
    arc: ArcLength | None = None,
) -> CurvatureProfile:
    """Curvature and radius at ``samples`` stations equally spaced in arc length.

    Parameters
    ----------
    curve : BSpline
    samples : int, default 201
        Number of stations, ends included (>= 2, at most ``PROFILE_MAX_SAMPLES`` = 1e7; a
        larger count is refused before any work).
    radius_limit : float, optional
        Cap for |radius|; default :func:`default_radius_limit`.
    arc : ArcLength, optional
        A table already built for ``curve``, to avoid building it again.

    Raises
    ------
    InvalidInputError
        A bad curve, ``samples`` below 2 or above ``PROFILE_MAX_SAMPLES``, or a bad limit.

    Notes
    -----
    Memory stays near the size of the result, 6 + 3 d floats per station: the compiled
    backend writes every station straight into it, the numpy one works in blocks of
    16384 stations.
    """
    curve = _validate.check_curve(curve)
    samples = _validate.as_samples(samples)
    limit = None if radius_limit is None else _validate.as_positive_float(radius_limit, "radius_limit")
    form = _compiled(curve)
    core = _backend.core  # not None whenever form is
    if arc is None and form is not None and core is not None:
        # one compiled call for everything: the table (ArcLength._build), the default limit
        # (default_radius_limit), then the stations as below, and s and s_bar
        a, b = curve.domain
        xh, wh = gauss_legendre(_GL_HIGH)
        xl, wl = gauss_legendre(_GL_LOW)
        rough, L, limit, arrays = core.profile_curve(
            form, samples, a, b, DEFAULT_ARC_TOL, xh, wh, xl, wl, _MAX_BISECTIONS, _MAX_PIECES,
            math.nan if limit is None else limit, DEFAULT_RADIUS_LIMIT_FACTOR, _EXTENT_SAMPLES_PER_SPAN,
        )
        if arrays is None:  # a length beyond floating point: ArcLength's error
            _check_length(rough)
            _check_length(L)
        t, s, s_bar, pts, tangents, normals, kappa, radius, speed, knot_points, knot_s = arrays
        knot_t = form.breaks
        s_bar = s_bar if L > 0 else s
    else:
        if limit is None:
            limit = default_radius_limit(curve)
        table = ArcLength(curve) if arc is None else arc
        L = table.total
        if form is not None and core is not None:
            # one compiled call: station placement, the frame at every station and the knots'
            # positions and arc lengths, each written straight into its result (the same
            # formulas as below)
            a, b = curve.domain
            x, w = gauss_legendre(_GL_LOW)
            xs, ws = gauss_legendre(_GL_HIGH)
            t, pts, tangents, normals, kappa, radius, speed, knot_points, knot_s = core.profile_stations(
                form, table._edges, table._cum, L, samples, a, b, x, w, xs, ws, limit
            )
            knot_t = form.breaks
        else:
            t, pts, tangents, normals, kappa, radius, speed = _profile_blocks(curve, table, samples, limit)
            knot_t = curve.breakpoints
            knot_points = curve._evaluate(knot_t)
            knot_s = table._s(knot_t)
            knot_s[0], knot_s[-1] = 0.0, L
        # np.linspace(0.0, L, samples), the same values without its overhead: k * (L / (samples - 1)), last L
        s = np.arange(samples, dtype=float)
        s *= L / (samples - 1)
        s[-1] = L
        s_bar = s / L if L > 0 else s
    tau = binormals = None
    if curve.dimension == 3 and curve.degree >= 3:

        kk, k2tau = kappa_k2tau(curve, t)  # fused on the compiled core
        tau = torsion_from_parts(kk, k2tau, kappa_zero(curve))
        # where kappa counts as zero the normal's direction is rounding: no direction there
        straight = ~(kk > kappa_zero(curve))
        if straight.any():
            normals = normals.copy()
            normals[straight] = 0.0
        binormals = np.cross(tangents, normals)
    return CurvatureProfile(
        t=t,
        s=s,
        s_bar=s_bar,
        points=pts,
        tangents=tangents,
        normals=normals,
        kappa=kappa,
        radius=radius,
        speed=speed,
        perimeter=L,
        radius_limit=limit,
        knot_t=knot_t,
        knot_s=knot_s,
        knot_points=knot_points,
        tau=tau,
        binormals=binormals,
    )


def _profile_blocks(
    curve: BSpline, table: ArcLength, m: int, limit: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`profile`'s stations and frame on the numpy path, ``_PROFILE_BLOCK`` stations at a time.

    Every station is computed on its own (placement and frame are per station), so the
    blocks change no value: they only keep the temporaries at the block's size.
    """
    d = curve.dimension
    t = np.empty(m)
    pts, tangents, normals = np.empty((m, d)), np.empty((m, d)), np.empty((m, d))
    kappa, radius, speed = np.empty(m), np.empty(m), np.empty(m)
    a, b = curve.domain
    for lo in range(0, m, _PROFILE_BLOCK):
        hi = min(lo + _PROFILE_BLOCK, m)
        # ArcLength.equal_stations, block by block: linspace(0, 1, m) * total
        t[lo:hi] = table._t(_linspace_part(m, lo, hi) * table.total)
        tb = t[lo:hi]
        if lo == 0:
            tb[0] = a
        if hi == m:
            tb[-1] = b
        dd = curve._derivatives(tb, 2)
        p0, d1, d2 = dd[0], dd[1], dd[2]
        speed2 = np.einsum("ij,ij->i", d1, d1)
        sp = np.sqrt(speed2)
        with np.errstate(divide="ignore", invalid="ignore"):
            tang = d1 / sp[:, None]
        kb = kappa_from_derivatives(d1, d2, speed2)
        if d == 2:
            nb = np.c_[-tang[:, 1], tang[:, 0]]
        else:
            kv = curvature_vector_from_derivatives(d1, d2, speed2)
            with np.errstate(divide="ignore", invalid="ignore"):
                n = np.linalg.norm(kv, axis=1)
                nb = np.where(n[:, None] > 0, kv / n[:, None], 0.0)
        pts[lo:hi], tangents[lo:hi], normals[lo:hi] = p0, tang, nb
        kappa[lo:hi], radius[lo:hi], speed[lo:hi] = kb, cap_radius(kb, limit), sp
    return t, pts, tangents, normals, kappa, radius, speed


def _linspace_part(m: int, lo: int, hi: int) -> np.ndarray:
    """``np.linspace(0.0, 1.0, m)[lo:hi]`` without the whole array: k * (1 / (m - 1)), last 1.0."""
    part = np.arange(lo, hi, dtype=float) * (1.0 / (m - 1))
    if hi == m:
        part[-1] = 1.0
    return part
