"""Space curves: torsion, the Frenet and rotation-minimizing frames, and their profile (SPEC §3).

For a space curve R(t) with derivatives a = R', b = R'', c = R''', d = R'''':

- curvature      kappa = |a x b| / |a|**3 (unsigned in 3D, Eq. 9);
- torsion        tau = det(a, b, c) / |a x b|**2;
- the bounded form kappa**2 tau = det(a, b, c) / |a|**6, which is finite wherever the speed is;
- dkappa/ds = [(a x b).(a x c) / (|a x b| |a|**3) - 3 kappa (a.b) / |a|**2] / |a|;
- dtau/ds = [((a x b).d) |a x b|**2 - 2 det(a, b, c) (a x b).(a x c)] / |a x b|**4 / |a|
  (the derivative of det(a, b, c) is det(a, b, d): the other two terms repeat a column).

Where kappa -> 0 (a straight stretch, or an inflection of a space curve, where kappa touches
zero) tau is 0/0: its value depends on how the curve leaves the straight line, and rounding
decides it.  No computation here divides by a vanishing kappa.  The rule, the same zero as the
planar inflection rule's (:data:`fairspline.analysis.INFLECTION_RTOL`; the unsigned kappa has no
lobes, so the planar turning threshold does not apply): kappa below
``INFLECTION_RTOL / size`` counts as zero, and there :func:`torsion` returns NaN (and
:func:`frames` a NaN Frenet normal and binormal); :func:`kappa_squared_torsion` is defined
everywhere and is what the fairing residuals and the torsion sign tests use.

A quintic is the lowest degree whose dtau/ds is continuous at simple knots: tau uses R''', so
dtau/ds uses R'''', which is continuous for degree 5 (C^4 at simple knots) and jumps for a
quartic.  For joins this means G3 (G2 plus continuous torsion) holds across every simple knot
of a quintic by construction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _backend, _validate
from ._torsion import TORSION_KAPPA_RTOL, kappa_k2tau, kappa_zero, parts_from_derivatives, torsion_from_parts
from .bspline import BSpline
from .errors import InvalidInputError
from .geometry import profile

__all__ = [
    "torsion",
    "kappa_squared_torsion",
    "frames",
    "Frames",
    "FRAME_KINDS",
    "SpaceProfile",
    "space_profile",
    "TORSION_KAPPA_RTOL",
    "RMF_STEPS_PER_SPAN",
]

#: Frame kinds :func:`frames` computes.
FRAME_KINDS = ("frenet", "rotation-minimizing")

#: Double-reflection steps per knot span of the rotation-minimizing frame (besides the
#: requested parameters): the method's error is O(h**4), far below rounding's reach at 64.
RMF_STEPS_PER_SPAN = 64


def _check_space(curve: Any, name: str = "curve", min_degree: int = 3) -> BSpline:
    c = _validate.check_curve(curve, name, min_degree=min_degree, degree_reason=" (torsion needs R''')")
    if c.dimension != 3:
        raise InvalidInputError(f"{name} must be a space curve (dimension 3); got dimension {c.dimension}")
    return c


def torsion(curve: BSpline, t: Any) -> np.ndarray | float:
    """Torsion tau = det(R', R'', R''') / |R' x R''|**2 of a space curve at t.

    Positive where the curve twists like a right-handed helix.  Where the curvature counts as
    zero (below :data:`TORSION_KAPPA_RTOL` / size: straight stretches, the inflections of a
    space curve) the torsion is undefined (0/0) and **NaN** is returned there; it is computed
    as (kappa**2 tau) / kappa**2 from the bounded form det(R', R'', R''') / |R'|**6
    (:func:`kappa_squared_torsion`), never by dividing by a vanishing |R' x R''|.

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> u = np.linspace(0, 4 * np.pi, 80)
    >>> helix = fs.interpolate(np.c_[np.cos(u), np.sin(u), 0.5 * u], parametrization="uniform").curve  # tau = 0.5 / 1.25
    >>> round(float(fs.torsion(helix, 40.0)), 4)
    0.4
    """
    curve = _check_space(curve)
    tt, scalar = curve._params(t, extrapolate=False)
    kappa, k2tau = kappa_k2tau(curve, tt)
    out = torsion_from_parts(kappa, k2tau, kappa_zero(curve))
    return float(out[0]) if scalar else out


def kappa_squared_torsion(curve: BSpline, t: Any) -> np.ndarray | float:
    """kappa**2 tau = det(R', R'', R''') / |R'|**6: bounded wherever the speed is non-zero.

    It has the sign of the torsion where the torsion is defined and is 0 where the curve is
    straight, so it is the quantity torsion sign changes and the fairing's torsion residuals
    are computed from.
    """
    curve = _check_space(curve)
    tt, scalar = curve._params(t, extrapolate=False)
    out = kappa_k2tau(curve, tt)[1]
    return float(out[0]) if scalar else out


@dataclass(frozen=True, slots=True, eq=False)
class Frames:
    """Moving frames at parameters ``t`` (see :func:`frames`).

    Attributes
    ----------
    kind : str
        ``"frenet"`` or ``"rotation-minimizing"``.
    t : ndarray, shape (m,)
    points, tangent, normal, binormal : ndarray, shape (m, 3)
        Right-handed orthonormal frames: binormal = tangent x normal.  Frenet frames are NaN
        where the curvature counts as zero (``defined`` is False there).
    defined : ndarray of bool, shape (m,)
    """

    kind: str
    t: np.ndarray
    points: np.ndarray
    tangent: np.ndarray
    normal: np.ndarray
    binormal: np.ndarray
    defined: np.ndarray


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return v / n[:, None]


def _perpendicular(tangent: np.ndarray) -> np.ndarray:
    """A unit vector perpendicular to the unit vector ``tangent``: the axis least along it, made orthogonal."""
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(tangent)))] = 1.0
    v = axis - tangent * float(axis @ tangent)
    return v / np.linalg.norm(v)


def normal_pair(tangent: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to ``tangent`` (any length) and to each other, right-handed
    with it: the end conditions of the fairing and the automatic fairing state G1 and G2 by them."""
    t = np.asarray(tangent, dtype=float) / np.linalg.norm(tangent)
    n1 = _perpendicular(t)
    return n1, np.cross(t, n1)


def _double_reflection(x: np.ndarray, tan: np.ndarray, r0: np.ndarray) -> np.ndarray:
    """Reference vectors of the rotation-minimizing frame at the points x with unit tangents
    ``tan``, from r0 at the first (Wang, Jüttler, Zheng and Liu 2008, Algorithm 1)."""
    m = x.shape[0]
    r = np.empty((m, 3))
    r[0] = r0
    v1s = np.diff(x, axis=0)
    c1s = np.einsum("ij,ij->i", v1s, v1s)
    ri = r0.copy()
    for i in range(m - 1):
        v1, c1 = v1s[i], c1s[i]
        ti = tan[i]
        if c1 > 0:
            rl = ri - (2.0 / c1) * (v1 @ ri) * v1
            tl = ti - (2.0 / c1) * (v1 @ ti) * v1
        else:  # a repeated station: no reflection
            rl, tl = ri, ti
        v2 = tan[i + 1] - tl
        c2 = v2 @ v2
        ri = rl - (2.0 / c2) * (v2 @ rl) * v2 if c2 > 0 else rl
        # keep it unit and perpendicular to the tangent against the drift of rounding
        ri = ri - tan[i + 1] * (ri @ tan[i + 1])
        ri = ri / np.linalg.norm(ri)
        r[i + 1] = ri
    return r


def frames(curve: BSpline, t: Any, kind: str = "frenet", *, initial_normal: Any = None) -> Frames:
    """The Frenet or the rotation-minimizing frame of a space curve at parameters t.

    Parameters
    ----------
    curve : BSpline
        A space curve (dimension 3) of degree >= 3.
    t : float or array_like
        Parameters in the domain; non-decreasing for ``"rotation-minimizing"`` (the frame is
        carried along the curve from the first).
    kind : {"frenet", "rotation-minimizing"}
        ``"frenet"``: tangent T = R'/|R'|, binormal B = (R' x R'')/|R' x R''|, normal N = B x T;
        undefined (NaN) where the curvature counts as zero.  ``"rotation-minimizing"``: the
        frame with no rotation about the tangent, defined everywhere, by the double-reflection
        method (Wang, Jüttler, Zheng and Liu, ACM TOG 27(1), 2008) on the given parameters plus
        :data:`RMF_STEPS_PER_SPAN` steps per knot span.  It starts from ``initial_normal``
        (made perpendicular to the tangent), else the Frenet normal at t[0] where defined, else
        the coordinate axis least along the tangent.  On a closed curve it need not close up:
        the mismatch is the curve's total twist.

    Returns
    -------
    Frames
    """
    curve = _check_space(curve)
    kind = _validate.as_choice(kind, "kind", FRAME_KINDS)
    tt, _ = curve._params(t, extrapolate=False)
    zero = kappa_zero(curve)
    if kind == "frenet":
        d = curve._derivatives(tt, 2)
        pts, d1, d2 = d[0], d[1], d[2]
        tangent = _unit(d1)
        cross = np.cross(d1, d2)
        kappa, _ = parts_from_derivatives(d1, d2, np.zeros_like(d1))
        ok = kappa > zero
        binormal = np.full(d1.shape, np.nan)
        binormal[ok] = _unit(cross[ok])
        normal = np.cross(binormal, tangent)
        return Frames("frenet", tt, pts, tangent, normal, binormal, ok)
    if tt.size and np.any(np.diff(tt) < 0):
        raise InvalidInputError("t must be non-decreasing for a rotation-minimizing frame; got a decrease")
    # the requested parameters merged with a fine grid, carried in order
    bp = curve.breakpoints
    u = np.linspace(0.0, 1.0, RMF_STEPS_PER_SPAN + 1)[:-1]
    grid = np.append((bp[:-1, None] + np.diff(bp)[:, None] * u).ravel(), bp[-1])
    lo, hi = (float(tt[0]), float(tt[-1])) if tt.size else (bp[0], bp[0])
    grid = grid[(grid > lo) & (grid < hi)]
    allt, inverse = np.unique(np.concatenate([tt, grid]), return_inverse=True)
    d = curve._derivatives(allt, 2)
    pts, tangent = d[0], _unit(d[1])
    if initial_normal is not None:
        r0 = np.asarray(initial_normal, dtype=float).ravel()
        if r0.shape != (3,) or not np.all(np.isfinite(r0)):
            raise InvalidInputError(f"initial_normal must be a finite 3-vector; got {np.asarray(initial_normal).tolist()!r}")
        r0 = r0 - tangent[0] * float(r0 @ tangent[0])
        if not np.linalg.norm(r0) > 0:
            raise InvalidInputError("initial_normal must not be parallel to the tangent at t[0]; got a parallel vector")
        r0 = r0 / np.linalg.norm(r0)
    else:
        fr = frames(curve, allt[:1], "frenet")
        r0 = fr.normal[0] if bool(fr.defined[0]) else _perpendicular(tangent[0])
    r = _double_reflection(pts, tangent, r0)
    idx = inverse[: tt.shape[0]]
    tan, nrm = tangent[idx], r[idx]
    return Frames("rotation-minimizing", tt, pts[idx], tan, nrm, np.cross(tan, nrm), np.ones(tt.shape[0], dtype=bool))


@dataclass(frozen=True, slots=True, eq=False)
class SpaceProfile:
    """Stations equally spaced in arc length on a space curve, with curvature and torsion.

    Attributes
    ----------
    t, s, s_bar : ndarray, shape (m,)
    points, tangents, normals, binormals : ndarray, shape (m, 3)
        The Frenet frame; ``normals`` and ``binormals`` are zero where the curvature counts as
        zero (a comb has no direction there).
    kappa, radius : ndarray, shape (m,)
        Curvature (unsigned) and radius capped at ``radius_limit``.
    tau : ndarray, shape (m,)
        Torsion, NaN where undefined (``tau_defined`` False).
    kappa2_tau : ndarray, shape (m,)
        The bounded kappa**2 tau, finite everywhere.
    dkappa_ds, dtau_ds : ndarray, shape (m,)
        Rates along the arc (NaN where kappa counts as zero: unsigned kappa has a kink there,
        and tau is undefined).
    tau_defined : ndarray of bool
    perimeter, radius_limit : float
    knot_t, knot_s, knot_points : the breakpoints, their arc lengths and positions.
    """

    t: np.ndarray
    s: np.ndarray
    s_bar: np.ndarray
    points: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    binormals: np.ndarray
    kappa: np.ndarray
    radius: np.ndarray
    tau: np.ndarray
    kappa2_tau: np.ndarray
    dkappa_ds: np.ndarray
    dtau_ds: np.ndarray
    tau_defined: np.ndarray
    perimeter: float
    radius_limit: float
    knot_t: np.ndarray
    knot_s: np.ndarray
    knot_points: np.ndarray


def rates_from_derivatives(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray, d4: np.ndarray,
                           zero_cross: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dkappa/ds, dtau/ds) of a space curve from its first four derivatives (module formulas).

    NaN where ``zero_cross`` (|R' x R''| counts as zero: kappa's kink, tau undefined).
    """
    ab = np.cross(d1, d2)
    ac = np.cross(d1, d3)
    sp2 = np.einsum("ij,ij->i", d1, d1)
    sp = np.sqrt(sp2)
    c2 = np.einsum("ij,ij->i", ab, ab)
    c = np.sqrt(c2)
    abac = np.einsum("ij,ij->i", ab, ac)
    det = np.einsum("ij,ij->i", ab, d3)
    ddet = np.einsum("ij,ij->i", ab, d4)
    dk = np.full(sp.shape, np.nan)
    dt = np.full(sp.shape, np.nan)
    ok = ~zero_cross
    kappa = c[ok] / (sp2[ok] * sp[ok])
    dk[ok] = (abac[ok] / (c[ok] * sp2[ok] * sp[ok]) - 3.0 * kappa * np.einsum("ij,ij->i", d1[ok], d2[ok]) / sp2[ok]) / sp[ok]
    dt[ok] = (ddet[ok] * c2[ok] - 2.0 * det[ok] * abac[ok]) / (c2[ok] * c2[ok]) / sp[ok]
    return dk, dt


def space_profile(curve: BSpline, samples: int = 201, *, radius_limit: float | None = None) -> SpaceProfile:
    """Curvature, torsion, their rates and the Frenet frame at ``samples`` stations equally
    spaced in arc length on a space curve (the 3D counterpart of :func:`fairspline.profile`)."""
    curve = _check_space(curve)
    prof = profile(curve, samples, radius_limit=radius_limit)
    assert prof.tau is not None and prof.binormals is not None  # a space curve's profile has them
    t = prof.t
    zero = kappa_zero(curve)
    form = curve._pp() if _backend.RUST else None
    if form is not None and hasattr(form, "space_rates"):
        # the compiled core: the same formulas in one pass, no derivative arrays
        kappa, k2tau, dk, dt = form.space_rates(t, zero)
        defined = kappa > zero
    else:
        d = curve._derivatives(t, 4, 1)
        d1, d2, d3 = d[0], d[1], d[2]
        d4 = d[3] if curve.degree >= 4 else np.zeros_like(d1)
        kappa, k2tau = parts_from_derivatives(d1, d2, d3)
        defined = kappa > zero
        dk, dt = rates_from_derivatives(d1, d2, d3, d4, ~defined)
    return SpaceProfile(
        t=t, s=prof.s, s_bar=prof.s_bar, points=prof.points, tangents=prof.tangents, normals=prof.normals,
        binormals=prof.binormals, kappa=prof.kappa, radius=prof.radius, tau=prof.tau, kappa2_tau=k2tau,
        dkappa_ds=dk, dtau_ds=dt, tau_defined=defined, perimeter=prof.perimeter,
        radius_limit=prof.radius_limit, knot_t=prof.knot_t, knot_s=prof.knot_s, knot_points=prof.knot_points,
    )
