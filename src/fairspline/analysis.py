"""Fairness metrics of a planar or space curve: the numbers designers judge a curve by (SPEC §9).

:func:`analyze` reports the perimeter, the curvature extrema and inflections (count and arc
length), the radius range and the curvature-variation energy ∫ (dκ/ds)² ds; :func:`deviation`
measures how far apart two curves are (for instance a faired curve and its original);
:func:`log_curvature_graph` gives the logarithmic curvature graph and its slope alpha (a line
for a log-aesthetic curve), :func:`log_aesthetic_line` the graph of a log-aesthetic target, and
:func:`log_torsion_graph` the torsion's graph of a space curve (slope beta).  On a space curve
:func:`analyze` adds the torsion: its sign changes, max |tau|, ∫ tau² ds, the planarity and where
tau is undefined (:mod:`fairspline.space`).

**The one inflection rule** (planar curves).  |kappa| at or below :data:`INFLECTION_RTOL` / size
has no sign; the sign changes of kappa split the curve into *lobes*, maximal runs of one sign
(an open curve's first and last lobes end at its ends; a closed curve's wrap around the seam).
A lobe is *significant* when it turns by at least :data:`INFLECTION_MIN_TURN` = 0.2 degrees
(|∫ kappa ds| over it, the change of the tangent's angle).  Insignificant lobes are absorbed;
an *inflection* is a sign change between two consecutive significant lobes of opposite signs,
located at the sign change between them where the tangent's angle is furthest along the first
lobe's turn (the single sign change when there is one).  So a straight stretch with curvature
of rounding size, or wobbling around kappa = 0 by a thousandth of the largest curvature, is no
inflection, while an S glyph's spine, an airfoil's reflex or a noisy S-curve's turn are.
:func:`inflections`, ``analyze(curve).inflections_s`` / ``n_inflections``, the automatic
fairing's "no inflection added" (:mod:`fairspline.autofair`), the on-curve inflection nodes of
:func:`fairspline.to_beziers` and the radius-space refusal of :mod:`fairspline.targets` all use
it; every sign change of kappa, absorbed or not, is in ``Analysis.kappa_sign_changes_s``.  A
space curve's curvature is unsigned: it has no lobes, and its "inflections" are the zeros of
kappa (below the same INFLECTION_RTOL / size, :data:`fairspline.space.TORSION_KAPPA_RTOL`).
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate
from ._numeric import gauss_legendre, kappa_from_derivatives, kappa_rate_from_derivatives
from .bspline import BSpline
from .errors import InvalidInputError
from .geometry import ArcLength, default_radius_limit, profile

__all__ = ["Analysis", "analyze", "log_curvature_graph", "log_torsion_graph", "log_aesthetic_line", "deviation", "point_distances", "is_closed", "DEFAULT_SAMPLES_PER_SPAN", "DEVIATION_MARGIN", "deviation_limit", "INFLECTION_RTOL", "INFLECTION_MIN_TURN", "inflections", "inflection_count", "extrema_count", "TORSION_DET_RTOL"]

#: A tolerance on :func:`deviation` is kept as (1 - DEVIATION_MARGIN) x the tolerance: the
#: sampled measure (Newton-refined closest points of a few samples per knot span) can miss the
#: true largest distance between samples by a few parts in 1e7 (measured against dense
#: polyline oracles), so fairing within a tolerance aims that little bit inside it.
DEVIATION_MARGIN = 1e-3


def deviation_limit(tolerance: float) -> float:
    """What a :func:`deviation` must measure within to honour ``tolerance``: (1 - DEVIATION_MARGIN) x it.

    The one place the margin is applied: :func:`fairspline.fair` within a tolerance, with a
    target (the scale-back of the modification, Eqs. 17–20) and without (automatic fairing,
    :mod:`fairspline.autofair`), keeps every measured deviation at or below this.
    """
    return tolerance * (1.0 - DEVIATION_MARGIN)

#: The one inflection rule, first part: |kappa| at or below INFLECTION_RTOL / size counts as zero
#: (no sign): straight runs have curvature of rounding size whose sign means nothing.  The sign
#: changes of kappa under it split the curve into lobes; :data:`INFLECTION_MIN_TURN` says which
#: lobes count (:func:`inflections`).
INFLECTION_RTOL = 1e-6

#: The one inflection rule, second part: a lobe of the curve (a maximal run of one sign of kappa,
#: between sign changes under :data:`INFLECTION_RTOL`, or an open end) is significant when it
#: turns by at least INFLECTION_MIN_TURN radians, |∫ kappa ds| >= 0.2 degrees.  Lobes that turn
#: less are absorbed into their neighbours, and an inflection is a sign change between two
#: consecutive significant lobes (:func:`inflections`).
#:
#: Why 0.2 degrees (measured on the fairing corpus, ``bench/corpus.py``: the 148 chord-length
#: interpolants, and every fifth of them, 30, faired automatically with ``tolerance=0.005 * size``
#: and G0 ends):
#:
#: - real inflections turn by far more: the S glyphs' lobes 170-250 degrees each, the faired noisy
#:   S-curve's (its truth's) 51 degrees each, airfoil reflex and aft-camber lobes 1.3-16 degrees in
#:   the interpolants (SD7003's upper trailing edge 1.26, MH45's lower 2.85, NACA 4412's lower 2.0)
#:   and 1.95-6.3 degrees after fairing (SD7062, MH60, AG25);
#: - a straight stretch wobbling through kappa = 0 at 1.6e-3 of the peak curvature with its three
#:   sign changes within 0.41 % of the arc length (``tests/test_inflections.py``, a glyph-like S
#:   whose peak curvature is 13.4 / length) makes lobes of 0.0005 and 0.0012 degrees; on an
#:   airfoil, whose nose curvature reaches 600 / length, the same wobble would turn about 0.05;
#:   the interpolants of flat data ring with lobes of 1e-6 to 0.1 degrees (Clark Y's lower
#:   surface, the NACA 16- and 64-series' trailing runs, AG35's rounding), peak |kappa| 1e-8 to
#:   1e-3 of the largest;
#: - between them, three faired near-flat airfoil surfaces keep end lobes of 0.15, 0.16 and 0.34
#:   degrees with peak |kappa| 2e-4 to 2e-3 of the largest (Eppler 205, Clark Y, B-29 root;
#:   the first two absorbed, the third counted, as its input's 3.2-degree lobe there is): all
#:   straight to within 1e-4 of the length.  0.2 degrees lies a factor of 4 above the largest
#:   wobble and 6 below the smallest real lobe; a lobe that turns less stays within about
#:   ℓ x 0.0035 / 8 of its chord (ℓ its length).
#:
#: With it, 42 of the 148 interpolants change count (793 sign changes of kappa in all, 497
#: inflections), nearly all airfoils whose coordinates' rounding rings on flat stretches; no S
#: glyph, reflex or noisy-truth inflection is lost.
#:
#: A lobe's peak |kappa| relative to the curve's largest is not used: an airfoil's reflex peaks
#: at 3e-3 to 1e-2 of its nose curvature, hardly more than the wobbles' 1e-3, and the largest
#: curvature elsewhere on the curve should not decide what a distant lobe is.
INFLECTION_MIN_TURN = math.radians(0.2)

#: Grid points per knot span on which sign changes of kappa and dkappa/dt are searched before
#: they are refined by bisection.  A quintic span's curvature has few extrema, so 64 finds all
#: but pairs closer than 1/64 of a span (which a designer would not see either).
DEFAULT_SAMPLES_PER_SPAN = 64
_BISECTIONS = 60
#: Relative accuracy of the curvature-variation energy (doubling the subdivision until met).
_ENERGY_TOL = 1e-10


def _check_planar(curve: Any, name: str = "curve") -> BSpline:
    return _validate.check_curve(curve, name, planar="", min_degree=2, degree_reason=" (curvature must exist)")


def _check_curve(curve: Any, name: str = "curve") -> BSpline:
    """A curve of degree >= 2 (a BSpline is planar or a space curve: its own check)."""
    return _validate.check_curve(curve, name, min_degree=2, degree_reason=" (curvature must exist)")


def _kappa_parts(curve: BSpline, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(kappa, dkappa/dt, |R'|) at t (kappa signed in 2D, unsigned in 3D)."""
    d = curve._derivatives(t, 3)
    d1, d2, d3 = d[1], d[2], d[3]
    sp2 = np.einsum("ij,ij->i", d1, d1)
    kappa = kappa_from_derivatives(d1, d2, sp2)
    if curve.dimension == 3:
        # d|a x b|/dt = (a x b).(a x c) / |a x b| (fairspline.space); 0 where a x b = 0
        ab = np.cross(d1, d2)
        n = np.sqrt(np.einsum("ij,ij->i", ab, ab))
        with np.errstate(divide="ignore", invalid="ignore"):
            dn = np.where(n > 0, np.einsum("ij,ij->i", ab, np.cross(d1, d3)) / np.where(n > 0, n, 1.0), 0.0)
            dk = dn / (sp2 * np.sqrt(sp2)) - 3.0 * kappa * np.einsum("ij,ij->i", d1, d2) / sp2
        return kappa, dk, np.sqrt(sp2)
    dk = kappa_rate_from_derivatives(d1, d2, d3, kappa, sp2)
    return kappa, dk, np.sqrt(sp2)


def _grid(curve: BSpline, per_span: int) -> np.ndarray:
    bp = curve.breakpoints
    u = np.linspace(0.0, 1.0, per_span + 1)[:-1]
    t = (bp[:-1, None] + np.diff(bp)[:, None] * u[None, :]).ravel()
    return np.append(t, bp[-1])


def is_closed(curve: BSpline, *, tol: float = 1e-9) -> bool:
    """True when the curve closes on itself with matching derivatives up to order 3 (a periodic
    curve such as ``interpolate(points, closed=True)`` makes), relative to its size."""
    a, b = curve.domain
    orders = min(3, curve.degree - 1)
    d = curve._derivatives(np.array([a, b]), orders)
    scale = max(curve.size(), np.finfo(float).tiny)
    for j in range(orders + 1):
        ref = max(float(np.max(np.abs(d[j]))), scale)
        if np.max(np.abs(d[j][0] - d[j][1])) > tol * ref:
            return False
    return True


def _periodic_roots(curve: BSpline, t: np.ndarray, f: np.ndarray, fn, zero: float) -> np.ndarray:
    """Roots of a periodic f over one period, including one that straddles the seam."""
    a, b = curve.domain
    period = b - a
    # one period exactly once: the last grid interval before b, shifted in front of a
    tt = np.concatenate([[t[-2] - period], t[:-1]])
    ff = np.concatenate([[f[-2]], f[:-1]])
    roots = _sign_change_roots(curve, tt, ff, lambda u: fn(np.where(u < a, u + period, u)), zero)
    return np.sort(np.where(roots < a, roots + period, roots))


def _sign_change_roots(curve: BSpline, t: np.ndarray, f: np.ndarray, fn, zero: float) -> np.ndarray:
    """Interior roots where f changes sign on the grid t, refined by bisection of fn."""
    s = np.where(np.abs(f) <= zero, 0, np.sign(f))
    nz = np.nonzero(s)[0]
    if nz.size < 2:
        return np.zeros(0)
    flips = np.nonzero(s[nz[:-1]] * s[nz[1:]] < 0)[0]
    lo = t[nz[flips]].copy()
    hi = t[nz[flips + 1]].copy()
    slo = s[nz[flips]]
    for _ in range(_BISECTIONS):
        mid = 0.5 * (lo + hi)
        fm = fn(mid)
        left = np.sign(fm) == slo
        lo = np.where(left, mid, lo)
        hi = np.where(left, hi, mid)
    return 0.5 * (lo + hi)


def _kappa_sign_changes(curve: BSpline, t: np.ndarray, kappa: np.ndarray, kappa_at: Any, closed: bool) -> np.ndarray:
    """Parameters of the sign changes of kappa (planar) on the grid ``t``, refined by bisection;
    |kappa| <= INFLECTION_RTOL / size has no sign.  Across the seam when ``closed``."""
    zero = INFLECTION_RTOL / max(curve.size(), np.finfo(float).tiny)
    return (_periodic_roots if closed else _sign_change_roots)(curve, t, kappa, kappa_at, zero)


def _tangent_angle(curve: BSpline, t: np.ndarray) -> Any:
    """theta(u): the tangent's direction angle, continuous along the grid ``t`` (summed turns
    between consecutive grid points, each below pi on any grid fine enough to find the curvature's
    sign changes), at any u in the domain."""
    d1 = curve._derivatives(t, 1)[1]
    cross = d1[:-1, 0] * d1[1:, 1] - d1[:-1, 1] * d1[1:, 0]
    dot = np.einsum("ij,ij->i", d1[:-1], d1[1:])
    theta = np.concatenate([[math.atan2(d1[0, 1], d1[0, 0])], math.atan2(d1[0, 1], d1[0, 0]) + np.cumsum(np.arctan2(cross, dot))])

    def at(u: np.ndarray) -> np.ndarray:
        u = np.asarray(u, dtype=float)
        j = np.clip(np.searchsorted(t, u, side="right") - 1, 0, t.shape[0] - 1)
        du = curve._derivatives(u, 1)[1]
        c = d1[j, 0] * du[:, 1] - d1[j, 1] * du[:, 0]
        return theta[j] + np.arctan2(c, np.einsum("ij,ij->i", d1[j], du))

    return at, float(theta[-1] - theta[0])


def _inflection_roots(curve: BSpline, t: np.ndarray, kappa: np.ndarray, kappa_at: Any, *, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """(inflections, sign changes of kappa): parameters on a planar curve, by the one rule.

    ``t`` is a grid fine enough to find the sign changes (a few dozen points per knot span),
    ``kappa`` the signed curvature on it and ``kappa_at(u)`` at any u.  The sign changes of kappa
    (|kappa| <= :data:`INFLECTION_RTOL` / size has no sign) split the curve into lobes; a lobe is
    significant when it turns by at least :data:`INFLECTION_MIN_TURN` (|theta(end) - theta(start)|,
    theta the tangent's angle: ∫ |kappa| ds over a run of one sign).  The others are absorbed; an
    inflection is a sign change between consecutive significant lobes of opposite signs, located
    at the sign change among them where theta is furthest along the first lobe's turn (the
    tangent's turning point: the single sign change when there is one).  An open curve's end
    lobes count when significant; a closed curve's lobes wrap around the seam.
    """
    raw = _kappa_sign_changes(curve, t, kappa, kappa_at, closed)
    n = raw.shape[0]
    if n == 0:
        return raw, raw
    a, b = curve.domain
    theta_at, total = _tangent_angle(curve, t)
    th_raw = theta_at(raw)
    if closed:
        # lobe i runs from raw[i] to raw[i + 1] (the last across the seam: theta gains the total turn)
        th_ext = np.concatenate([th_raw, th_raw + total])
        turn = th_ext[1 : n + 1] - th_ext[:n]
        # the sign changes between lobe i and lobe i + k (cyclic): raw[i + 1 .. i + k], mod n
    else:
        ends = theta_at(np.array([a, b]))
        th_ext = np.concatenate([[ends[0]], th_raw, [ends[1]]])
        turn = np.diff(th_ext)  # lobe i runs from th_ext[i] to th_ext[i + 1]; sign change i ends lobe i
    sig = np.flatnonzero(np.abs(turn) >= INFLECTION_MIN_TURN)
    if sig.size < 2:
        return np.zeros(0), raw
    pairs = list(zip(sig[:-1], sig[1:])) + ([(sig[-1], sig[0] + turn.shape[0])] if closed else [])
    keep: list[float] = []
    for p, q in pairs:
        sp = np.sign(turn[p])
        if sp == np.sign(turn[q % turn.shape[0]]):
            continue
        if closed:
            k = np.arange(p + 1, q + 1)  # sign changes raw[k mod n], theta unwrapped past the seam
            th = th_raw[k % n] + total * (k // n)
            keep.append(float(raw[k[int(np.argmax(sp * th))] % n]))
        else:
            k = np.arange(p, q)
            keep.append(float(raw[k[int(np.argmax(sp * th_raw[k]))]]))
    return np.sort(np.asarray(keep, dtype=float)), raw


def inflections(curve: BSpline, *, samples: int = DEFAULT_SAMPLES_PER_SPAN) -> np.ndarray:
    """Arc length s of each inflection of a planar curve, by the one rule (:data:`INFLECTION_MIN_TURN`).

    The same as ``analyze(curve).inflections_s``, without the rest of the report.

    Parameters
    ----------
    curve : BSpline
        A planar curve of degree >= 2.
    samples : int, default DEFAULT_SAMPLES_PER_SPAN
        Grid points per knot span on which the sign changes of kappa are searched.

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> from fairspline.analysis import inflections
    >>> x = np.linspace(-2, 2, 11)
    >>> inflections(fs.BSpline.uniform(np.c_[x, np.sin(x)])).round(6).tolist()
    [1.508565]
    """
    curve = _check_planar(curve)
    samples = _validate.as_samples(samples, spans=curve.n_segments)
    table, _, t, kappa, _, _ = _grid_parts(curve, samples)
    infl, _ = _inflection_roots(curve, t, kappa, lambda u: _kappa_parts(curve, u)[0], closed=is_closed(curve))
    return table._s(infl) if infl.size else np.zeros(0)


def _energy(curve: BSpline, integrand: Any = None) -> float:
    """∫ (dκ/ds)² ds = ∫ κ'(t)² / |R'(t)| dt: composite Gauss–Legendre, each span halved until stable.

    Each knot span is split into 1, 2, 4, ... 64 equal pieces, and a span stops being refined
    as soon as its own integral changes by at most half of ``_ENERGY_TOL`` relative to the
    larger of its value and an equal share of the total: the sum of the last changes is then
    at most ``_ENERGY_TOL`` of the total.  Only the spans that need it are refined (a
    random walk of 10,000 points has a few near-cusps; refining every span for them took
    1.8 GB and 10 s), so the cost is near-linear in the number of spans.
    """
    bp = curve.breakpoints
    x, w = gauss_legendre(24)
    lo, hi = bp[:-1], bp[1:]

    def per_span(a: np.ndarray, b: np.ndarray, k: int) -> np.ndarray:
        u = np.linspace(0.0, 1.0, k + 1)
        edges = a[:, None] + (b - a)[:, None] * u[None, :]
        ea, eb = edges[:, :-1].ravel(), edges[:, 1:].ravel()
        nodes = (ea[:, None] + (eb - ea)[:, None] * x[None, :]).ravel()
        if integrand is not None:
            f = integrand(nodes)
        else:
            _, dk, speed = _kappa_parts(curve, nodes)
            with np.errstate(divide="ignore", invalid="ignore"):
                f = dk**2 / speed
        vals = (f.reshape(ea.shape[0], x.shape[0]) @ w) * (eb - ea)
        return vals.reshape(a.shape[0], k).sum(axis=1)

    spans = per_span(lo, hi, 1)
    active = np.arange(spans.shape[0])
    share = 1.0 / max(spans.shape[0], 1)
    for k in (2, 4, 8, 16, 32, 64):
        cur = per_span(lo[active], hi[active], k)
        change = np.abs(cur - spans[active])
        spans[active] = cur
        scale = np.maximum(np.abs(cur), abs(float(np.sum(spans))) * share)
        with np.errstate(invalid="ignore"):
            done = change <= 0.5 * _ENERGY_TOL * np.maximum(scale, np.finfo(float).tiny)
        active = active[~done]
        if active.size == 0:
            break
    return float(np.sum(spans))


@dataclass(frozen=True, slots=True, eq=False)
class Analysis:
    """Fairness report of a planar curve (see :func:`analyze`).

    Attributes
    ----------
    perimeter : float
        Arc length L (curve units).
    curvature_extrema_s, curvature_extrema_kappa : ndarray
        Arc length s and signed curvature at each interior extremum of kappa(s).
    inflections_s : ndarray
        Arc length s of each interior inflection, by the one rule (:func:`inflections`): a sign
        change of kappa between two lobes that each turn by at least
        :data:`INFLECTION_MIN_TURN` (0.2 degrees), smaller lobes absorbed.
    min_radius, max_radius : float
        Smallest and largest |radius of curvature| on the curve; ``max_radius`` is capped at
        ``radius_limit`` (it is infinite at an inflection or on a straight part).
    min_curvature, max_curvature : float
        Extremes of the signed curvature.
    curvature_variation_energy : float
        ∫ (dκ/ds)² ds over the curve (1 / curve units³), the classic fairness measure.
    radius_limit : float
    dimension : int
        2 or 3.  The fields below are None for a planar curve.
    torsion_sign_changes_s : ndarray
        Space curves: arc length s of each sign change of the torsion (of the bounded
        kappa**2 tau, so a change through a point where tau is undefined counts too).
    max_abs_torsion : float
        Space curves: the largest |tau| where it is defined.
    torsion_energy : float
        Space curves: ∫ tau² ds over where tau is defined (1 / curve units).
    planarity : float
        Space curves: the largest distance of the curve from its best-fit plane (curve units).
    torsion_undefined_s : ndarray, shape (k, 2)
        Space curves: the arc-length intervals [s0, s1] where kappa counts as zero
        (:data:`fairspline.space.TORSION_KAPPA_RTOL`) and tau is undefined; s0 = s1 for an
        isolated zero of kappa (an inflection of a space curve).
    kappa_sign_changes_s : ndarray or None
        Planar curves: arc length s of every sign change of kappa (|kappa| at or below
        :data:`INFLECTION_RTOL` / size has no sign), the significant and the absorbed ones:
        the raw count the inflections are taken from.  None for a space curve.

    In 3D the curvature is unsigned; ``inflections_s`` are the zeros of kappa (the midpoints
    of ``torsion_undefined_s``), and ``curvature_extrema_s`` leave those minima out.
    """

    perimeter: float
    curvature_extrema_s: np.ndarray
    curvature_extrema_kappa: np.ndarray
    inflections_s: np.ndarray
    min_radius: float
    max_radius: float
    min_curvature: float
    max_curvature: float
    curvature_variation_energy: float
    radius_limit: float
    dimension: int = 2
    torsion_sign_changes_s: np.ndarray | None = None
    max_abs_torsion: float | None = None
    torsion_energy: float | None = None
    planarity: float | None = None
    torsion_undefined_s: np.ndarray | None = None
    kappa_sign_changes_s: np.ndarray | None = None

    @property
    def n_torsion_sign_changes(self) -> int | None:
        """Space curves: the number of torsion sign changes (None for a planar curve)."""
        return None if self.torsion_sign_changes_s is None else int(self.torsion_sign_changes_s.shape[0])

    @property
    def n_curvature_extrema(self) -> int:
        return int(self.curvature_extrema_s.shape[0])

    @property
    def n_inflections(self) -> int:
        return int(self.inflections_s.shape[0])

    @property
    def n_kappa_sign_changes(self) -> int | None:
        """Planar curves: the number of sign changes of kappa (None for a space curve)."""
        return None if self.kappa_sign_changes_s is None else int(self.kappa_sign_changes_s.shape[0])

    def to_dict(self) -> dict:
        """JSON-ready dictionary (lists and floats)."""
        return {
            "perimeter": self.perimeter,
            "n_curvature_extrema": self.n_curvature_extrema,
            "curvature_extrema_s": self.curvature_extrema_s.tolist(),
            "curvature_extrema_kappa": self.curvature_extrema_kappa.tolist(),
            "n_inflections": self.n_inflections,
            "inflections_s": self.inflections_s.tolist(),
            "min_radius": self.min_radius,
            "max_radius": self.max_radius,
            "min_curvature": self.min_curvature,
            "max_curvature": self.max_curvature,
            "curvature_variation_energy": self.curvature_variation_energy,
            "radius_limit": self.radius_limit,
        } | ({} if self.kappa_sign_changes_s is None else {
            "n_kappa_sign_changes": self.n_kappa_sign_changes,
            "kappa_sign_changes_s": self.kappa_sign_changes_s.tolist(),
        }) | ({} if self.dimension == 2 else {
            "dimension": self.dimension,
            "n_torsion_sign_changes": self.n_torsion_sign_changes,
            "torsion_sign_changes_s": self.torsion_sign_changes_s.tolist(),  # type: ignore[union-attr]
            "max_abs_torsion": self.max_abs_torsion,
            "torsion_energy": self.torsion_energy,
            "planarity": self.planarity,
            "torsion_undefined_s": self.torsion_undefined_s.tolist(),  # type: ignore[union-attr]
        })


def analyze(curve: BSpline, *, radius_limit: float | None = None, samples: int = DEFAULT_SAMPLES_PER_SPAN) -> Analysis:
    """Perimeter, curvature extrema, inflections, radius range and ∫ (dκ/ds)² ds.

    Parameters
    ----------
    curve : BSpline
        A planar or space curve of degree >= 2 (>= 3 for a continuous dκ/ds).
    radius_limit : float, optional
        Cap for the reported ``max_radius`` (curve units); default
        :func:`fairspline.default_radius_limit`.
    samples : int, default DEFAULT_SAMPLES_PER_SPAN
        Grid points per knot span on which sign changes of kappa (inflections) and of
        dkappa/dt (extrema) are searched; each is then refined by bisection to rounding.

    Returns
    -------
    Analysis

    Notes
    -----
    dκ/dt = (x'y''' - y'x''') / |R'|³ - 3 κ (R'·R'') / |R'|², and dκ/ds = (dκ/dt) / |R'|.
    Inflections follow the one rule (:func:`inflections`): curvature within
    :data:`INFLECTION_RTOL` / size of zero has no sign, the sign changes of kappa split the curve
    into lobes, and only lobes that turn by at least :data:`INFLECTION_MIN_TURN` (0.2 degrees)
    count, so neither a straight stretch nor a wobble of it around kappa = 0 is reported as a run
    of inflections (every sign change is in ``kappa_sign_changes_s``); dkappa/dt within
    1e-12 |R'|max / size² of zero counts as zero for the extrema.

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> x = np.linspace(-2, 2, 11)
    >>> s_curve = fs.BSpline.uniform(np.c_[x, np.sin(x)])
    >>> a = fs.analyze(s_curve)
    >>> a.n_inflections
    1
    """
    curve = _check_curve(curve)
    limit = default_radius_limit(curve) if radius_limit is None else _validate.as_positive_float(radius_limit, "radius_limit")
    samples = _validate.as_samples(samples, spans=curve.n_segments)
    if curve.dimension == 3:
        return _analyze_space(curve, limit, samples)
    table, size, t, kappa, dk, speed = _grid_parts(curve, samples)
    closed = is_closed(curve)
    roots = _periodic_roots if closed else _sign_change_roots
    infl, changes = _inflection_roots(curve, t, kappa, lambda u: _kappa_parts(curve, u)[0], closed=closed)
    dkzero = 1e-12 / size**2 * float(np.max(speed))
    ext = roots(curve, t, dk, lambda u: _kappa_parts(curve, u)[1], dkzero)
    ext_kappa = _kappa_parts(curve, ext)[0] if ext.size else np.zeros(0)
    cand = np.concatenate([kappa[[0, -1]], ext_kappa, kappa])  # grid included: a safe bracket
    kmax_abs = float(np.max(np.abs(cand)))
    kmin_abs = 0.0 if changes.size else float(np.min(np.abs(cand)))
    with np.errstate(divide="ignore"):
        min_radius = float(1.0 / kmax_abs) if kmax_abs > 0 else np.inf
        max_radius = float(min(1.0 / kmin_abs, limit)) if kmin_abs > 0 else limit
    return Analysis(
        perimeter=table.total,
        curvature_extrema_s=table._s(ext) if ext.size else np.zeros(0),
        curvature_extrema_kappa=ext_kappa,
        inflections_s=table._s(infl) if infl.size else np.zeros(0),
        min_radius=min(min_radius, limit),
        max_radius=max_radius,
        min_curvature=float(np.min(cand)),
        max_curvature=float(np.max(cand)),
        curvature_variation_energy=_energy(curve),
        radius_limit=limit,
        kappa_sign_changes_s=table._s(changes) if changes.size else np.zeros(0),
    )


def _flip_count(f: np.ndarray, zero: float, periodic: bool) -> int:
    """Sign changes of f along the grid (|f| <= zero has no sign): the count of roots
    :func:`_sign_change_roots` (or :func:`_periodic_roots`, seam included) refines."""
    if periodic:
        f = np.concatenate([[f[-2]], f[:-1]])
    s = np.sign(f[np.abs(f) > zero])
    return int(np.count_nonzero(s[:-1] * s[1:] < 0))


def inflection_count(curve: BSpline, samples: int = DEFAULT_SAMPLES_PER_SPAN) -> int:
    """``analyze(curve).n_inflections`` of a planar curve (the one rule), without the rest of the report."""
    t = _grid(curve, samples)
    kappa = _kappa_parts(curve, t)[0]
    infl, _ = _inflection_roots(curve, t, kappa, lambda u: _kappa_parts(curve, u)[0], closed=is_closed(curve))
    return int(infl.size)


def extrema_count(curve: BSpline, samples: int = DEFAULT_SAMPLES_PER_SPAN) -> int:
    """Curvature extrema of a planar curve as :func:`analyze` counts them (sign changes of
    dκ/dt on its grid), without locating them: what automatic fairing ranks candidates by."""
    t = _grid(curve, samples)
    _, dk, speed = _kappa_parts(curve, t)
    size = max(curve.size(), np.finfo(float).tiny)
    dkzero = 1e-12 / size**2 * float(np.max(speed))
    return _flip_count(dk, dkzero, is_closed(curve))


def _grid_parts(curve: BSpline, samples: int) -> tuple[ArcLength, float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(arc-length table, size, grid, kappa, dkappa/dt, speed) of :func:`analyze`; a cusp is refused."""
    table = ArcLength(curve)
    size = max(curve.size(), np.finfo(float).tiny)
    t = _grid(curve, samples)
    kappa, dk, speed = _kappa_parts(curve, t)
    if not np.all(np.isfinite(kappa)):
        raise InvalidInputError("curve must have non-zero speed |R'(t)| everywhere (curvature is undefined at a cusp); got a cusp")
    return table, size, t, kappa, dk, speed


def _zero_runs(t: np.ndarray, small: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) grid indices of each run of True in ``small``."""
    if not small.any():
        return []
    edges = np.diff(np.r_[0, small.astype(np.int8), 0])
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1))


def _plane_distances(curve: BSpline, per_span: int) -> tuple[np.ndarray, np.ndarray, Any]:
    """The best-fit plane (centroid, unit normal) of the curve's arc-length-weighted samples,
    and the distance function to it (least squares: the smallest principal axis)."""
    t = _grid(curve, per_span)
    pts = curve._evaluate(t)
    w = np.gradient(ArcLength(curve)._s(t))
    centre = (w[:, None] * pts).sum(axis=0) / w.sum()
    _, _, vh = np.linalg.svd((pts - centre) * np.sqrt(w)[:, None], full_matrices=False)
    normal = vh[-1]
    return centre, normal, lambda u: np.abs((curve._evaluate(u) - centre) @ normal)


def _analyze_space(curve: BSpline, limit: float, samples: int) -> "Analysis":
    """:func:`analyze` on a space curve (unsigned curvature, torsion, planarity)."""
    from ._torsion import kappa_zero, parts_from_derivatives, torsion_from_parts

    table, size, t, kappa, dk, speed = _grid_parts(curve, samples)
    kzero = kappa_zero(curve)
    closed = is_closed(curve)
    roots = _periodic_roots if closed else _sign_change_roots
    dkzero = 1e-12 / size**2 * float(np.max(speed))
    ext = roots(curve, t, dk, lambda u: _kappa_parts(curve, u)[1], dkzero)
    ext_kappa = _kappa_parts(curve, ext)[0] if ext.size else np.zeros(0)
    # zeros of kappa: runs of grid points at or below the zero, and minima that reach it between them
    undefined = [(float(t[i]), float(t[j])) for i, j in _zero_runs(t, kappa <= kzero)]
    for te, ke in zip(ext, ext_kappa):
        if ke <= kzero and not any(a <= te <= b for a, b in undefined):
            undefined.append((float(te), float(te)))
    undefined.sort()
    a, b = curve.domain
    gap = 1e-9 * (b - a)
    merged: list[list[float]] = []
    for lo, hi in undefined:  # a kink of |kappa| is found from both sides: one zero
        if merged and lo <= merged[-1][1] + gap:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    live = ext_kappa > kzero
    ext, ext_kappa = ext[live], ext_kappa[live]

    def k2tau(u: np.ndarray) -> np.ndarray:
        d = curve._derivatives(u, 3, 1)
        return parts_from_derivatives(d[0], d[1], d[2])[1]

    def tau_of(u: np.ndarray) -> np.ndarray:
        d = curve._derivatives(u, 3, 1)
        k, kt = parts_from_derivatives(d[0], d[1], d[2])
        return torsion_from_parts(k, kt, kzero)

    # torsion sign changes: of kappa^2 tau = det(R', R'', R'3) / |R'|^6, which counts as zero where
    # the determinant is within its rounding, TORSION_DET_RTOL |R'| max |R''| max |R'3| (a planar
    # curve in a tilted plane: R'' and R'3 out of the plane by the control points' rounding)
    d = curve._derivatives(t, 3, 1)
    f = parts_from_derivatives(d[0], d[1], d[2])[1]
    norms = np.linalg.norm(d, axis=2)
    noise = TORSION_DET_RTOL * norms[1].max() * norms[2].max() / norms[0] ** 5
    f = np.where(np.abs(f) <= noise, 0.0, f)
    sign_changes = roots(curve, t, f, k2tau, 0.0)
    tau = tau_of(t)
    defined = np.isfinite(tau)
    max_abs_tau = _refined_max(lambda u: np.nan_to_num(np.abs(tau_of(u)), nan=0.0), t) if defined.any() else 0.0

    def tau2_speed(u: np.ndarray) -> np.ndarray:
        d = curve._derivatives(u, 3, 1)
        k, kt = parts_from_derivatives(d[0], d[1], d[2])
        tt = torsion_from_parts(k, kt, kzero)
        return np.nan_to_num(tt * tt, nan=0.0) * np.sqrt(np.einsum("ij,ij->i", d[0], d[0]))

    _, _, plane = _plane_distances(curve, samples)
    cand = np.concatenate([kappa[[0, -1]], ext_kappa, kappa])
    kmax, kmin = float(np.max(cand)), (0.0 if merged else float(np.min(cand)))
    min_radius = float(1.0 / kmax) if kmax > 0 else np.inf
    max_radius = float(min(1.0 / kmin, limit)) if kmin > 0 else limit
    und = np.array(merged, dtype=float).reshape(-1, 2)
    und_s = table._s(und.ravel()).reshape(-1, 2) if und.size else np.zeros((0, 2))
    # an inflection is an interior zero of kappa: not a natural end's (R'' = 0 there)
    interior = (und[:, 1] > a + gap) & (und[:, 0] < b - gap) if not closed else np.ones(und.shape[0], dtype=bool)

    def energy_dk(u: np.ndarray) -> np.ndarray:
        _, dku, sp = _kappa_parts(curve, u)
        with np.errstate(divide="ignore", invalid="ignore"):
            return dku**2 / sp

    return Analysis(
        perimeter=table.total,
        curvature_extrema_s=table._s(ext) if ext.size else np.zeros(0),
        curvature_extrema_kappa=ext_kappa,
        inflections_s=und_s[interior].mean(axis=1) if und_s.size else np.zeros(0),
        min_radius=min(min_radius, limit),
        max_radius=max_radius,
        min_curvature=kmin,
        max_curvature=kmax,
        curvature_variation_energy=_energy(curve, energy_dk),
        radius_limit=limit,
        dimension=3,
        torsion_sign_changes_s=table._s(sign_changes) if sign_changes.size else np.zeros(0),
        max_abs_torsion=float(max_abs_tau),
        torsion_energy=_energy(curve, tau2_speed),
        planarity=_refined_max(plane, t),
        torsion_undefined_s=und_s,
    )


#: The torsion of a space curve counts as zero (no sign) where |det(R', R'', R'3)| is at most
#: this times |R'| max |R''| max |R'3| (the maxima over the curve): the rounding of R'' and R'3
#: out of the osculating plane, which a planar curve in a tilted plane shows.
TORSION_DET_RTOL = 1e-12

#: Stations of the logarithmic curvature graph where |drho/ds| (dimensionless) is below this
#: are left out: at a curvature extremum ds/d(log rho) is infinite.
LCG_RATE_TOL = 1e-9


def log_curvature_graph(
    curve: BSpline, *, samples: int = 201, radius_limit: float | None = None
) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The logarithmic curvature graph: log rho against log(ds / d(log rho)), with its fitted line.

    For a log-aesthetic curve, rho**alpha is linear in s, so log(rho |ds/drho|) = alpha log rho
    + c: the graph is a straight line of slope alpha (alpha = 1 a logarithmic spiral, alpha = -1
    a clothoid, alpha = 2 an involute of a circle; :func:`fairspline.targets.log_aesthetic`).
    Since rho |ds/drho| = |kappa| / |dkappa/ds|, the graph needs only kappa and dkappa/ds.

    Parameters
    ----------
    curve : BSpline
        A planar curve of degree >= 3 (dkappa/ds must be continuous).
    samples : int, default 201
        Stations equally spaced in arc length, ends included (>= 3).
    radius_limit : float, optional
        Stations with |rho| at or above this (capped; straight parts, inflections) are left
        out; default :func:`fairspline.default_radius_limit`.

    Returns
    -------
    log_rho, log_ds_dlogrho : ndarray, shape (k,)
        Natural logarithms of |rho| and of rho |ds/drho| at the stations kept: those where
        rho is below the cap, |drho/ds| > :data:`LCG_RATE_TOL` (not a curvature extremum),
        and the curvature has the sign of both neighbouring stations (no inflection next to it).
    alpha, intercept : float
        The least-squares line log_ds_dlogrho = alpha log_rho + intercept; NaN when fewer
        than two stations are kept or log rho does not vary (an arc).

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> from fairspline.analysis import log_curvature_graph
    >>> from scipy.special import fresnel
    >>> s = np.linspace(0.5, 2.5, 60)            # a clothoid: kappa = s
    >>> fy, fx = fresnel(s / np.sqrt(np.pi))
    >>> tangent = np.c_[np.cos(s**2 / 2), np.sin(s**2 / 2)] * (s[1] - s[0])  # dR/dt, uniform t
    >>> ends = {i: tangent[i] for i in (0, 1, -2, -1)}  # exact end gradients, Eq. (15)
    >>> c = fs.interpolate(np.sqrt(np.pi) * np.c_[fx, fy], gradients=ends, parametrization="uniform").curve
    >>> round(log_curvature_graph(c)[2], 4)
    -1.0
    """
    curve = _check_planar(curve)
    if curve.degree < 3:
        raise InvalidInputError(f"curve must have degree >= 3 (dkappa/ds must be continuous); got degree {curve.degree}")
    samples = _validate.as_samples(samples, minimum=3)
    limit = default_radius_limit(curve) if radius_limit is None else _validate.as_positive_float(radius_limit, "radius_limit")
    t = np.asarray(profile(curve, samples, radius_limit=limit).t, dtype=float)
    kappa, dk, speed = _kappa_parts(curve, t)
    with np.errstate(divide="ignore", invalid="ignore"):
        dkds = dk / speed
        rho = 1.0 / np.abs(kappa)
        rate = np.abs(dkds) * rho**2  # |drho/ds| = |dkappa/ds| / kappa^2
        sign = np.sign(kappa)
        same = np.ones(t.shape[0], dtype=bool)
        same[1:] &= sign[1:] == sign[:-1]
        same[:-1] &= sign[:-1] == sign[1:]
        keep = np.isfinite(rate) & (rho < limit) & (rate > LCG_RATE_TOL) & same & (sign != 0)
        log_rho = np.log(rho[keep])
        log_v = np.log(rho[keep] / rate[keep])  # rho |ds/drho|
    alpha = intercept = float("nan")
    if log_rho.shape[0] >= 2 and np.ptp(log_rho) > 1e-12 * max(1.0, float(np.max(np.abs(log_rho)))):
        alpha, intercept = (float(v) for v in np.polyfit(log_rho, log_v, 1))
    return log_rho, log_v, alpha, intercept


def log_torsion_graph(curve: BSpline, *, samples: int = 201) -> tuple[np.ndarray, np.ndarray, float, float]:
    """The logarithmic torsion graph of a space curve: log mu against log(ds / d(log mu)), mu = 1 / |tau|.

    The space counterpart of :func:`log_curvature_graph` (Yoshida, Fukuda and Saito's
    log-aesthetic space curves): where mu**beta is linear in s, the graph is a line of slope
    beta (:func:`fairspline.targets.log_aesthetic_space`).  mu |ds/dmu| = |tau| / |dtau/ds|.

    Returns
    -------
    log_mu, log_ds_dlogmu : ndarray, shape (k,)
        At the stations where tau is defined, |dmu/ds| > :data:`LCG_RATE_TOL` and tau has
        the sign of both neighbouring stations.
    beta, intercept : float
        The least-squares line; NaN when fewer than two stations are kept or log mu does not
        vary (a helix).
    """
    from .space import space_profile

    samples = _validate.as_samples(samples, minimum=3)
    prof = space_profile(curve, samples)
    tau, dtau = prof.tau, prof.dtau_ds
    with np.errstate(divide="ignore", invalid="ignore"):
        mu = 1.0 / np.abs(tau)
        rate = np.abs(dtau) * mu**2  # |dmu/ds|
        sign = np.sign(tau)
        same = np.ones(tau.shape[0], dtype=bool)
        same[1:] &= sign[1:] == sign[:-1]
        same[:-1] &= sign[:-1] == sign[1:]
        keep = np.isfinite(rate) & np.isfinite(mu) & (rate > LCG_RATE_TOL) & same & (sign != 0)
        log_mu = np.log(mu[keep])
        log_v = np.log(mu[keep] / rate[keep])
    beta = intercept = float("nan")
    if log_mu.shape[0] >= 2 and np.ptp(log_mu) > 1e-12 * max(1.0, float(np.max(np.abs(log_mu)))):
        beta, intercept = (float(v) for v in np.polyfit(log_mu, log_v, 1))
    return log_mu, log_v, beta, intercept


def log_aesthetic_line(target: Any, perimeter: float) -> tuple[float, float, float, float]:
    """The logarithmic curvature graph of a log-aesthetic target on a curve of length ``perimeter``.

    rho**alpha = rho_0**alpha + (rho_1**alpha - rho_0**alpha) s / L gives
    log(rho |ds/drho|) = alpha log rho + log |alpha L / (rho_1**alpha - rho_0**alpha)|, and
    rho = rho_0 (rho_1 / rho_0)**(s / L) (alpha = 0) gives the constant log |L / log(rho_1 / rho_0)|.

    Parameters
    ----------
    target : fairspline.targets.Target
        Of kind ``"log_aesthetic"`` (:func:`fairspline.targets.log_aesthetic`).
    perimeter : float
        Arc length L of the curve the target is laid along (curve units), > 0.

    Returns
    -------
    alpha, intercept : float
        The line; NaN intercept when rho_0 = rho_1 (an arc: the graph is not defined).
    log_rho_start, log_rho_end : float
        log |rho_0| and log |rho_1|, the ends of the line.

    Examples
    --------
    >>> from fairspline import targets
    >>> from fairspline.analysis import log_aesthetic_line
    >>> [round(v, 6) for v in log_aesthetic_line(targets.log_aesthetic(1.0, 10.0, 30.0), 40.0)]
    [1.0, 0.693147, 2.302585, 3.401197]
    """
    if getattr(target, "kind", None) != "log_aesthetic":
        raise InvalidInputError(f"target must be a 'log_aesthetic' target; got {getattr(target, 'kind', type(target).__name__)!r}")
    length = _validate.as_positive_float(perimeter, "perimeter")
    alpha, r0, r1 = (float(v) for v in target.parameters)
    a0, a1 = abs(r0), abs(r1)
    if a0 == a1:
        intercept = float("nan")
    elif alpha == 0:
        intercept = math.log(length / abs(math.log(a1 / a0)))
    else:
        intercept = math.log(abs(alpha * length / (a1**alpha - a0**alpha)))
    return alpha, intercept, math.log(a0), math.log(a1)


#: Newton iterations of :func:`_closest_distances` (it stops earlier once a step is below
#: 1e-15 of the domain).
_CLOSEST_NEWTON = 12


def _closest_parameters(curve: BSpline, points: np.ndarray, t: np.ndarray, *, iterations: int,
                       stop: float = 0.0) -> np.ndarray:
    """Closest-point parameters by Newton's method on (R(t) - p) . R'(t) = 0, from ``t``.

    The one closest-point rule (:func:`deviation` here, the anchor reprojection of
    :mod:`fairspline.autofair`): at most ``iterations`` steps f / f' with f' = |R'|² +
    (R - p) . R'', none where f' <= 0 (no minimum nearby), t kept in the domain; stops once
    every step is at most ``stop`` times the domain length.
    """
    a, b = curve.domain
    for _ in range(iterations):
        d = curve._derivatives(t, 2)
        diff = d[0] - points
        f = np.einsum("ij,ij->i", diff, d[1])
        fp = np.einsum("ij,ij->i", d[1], d[1]) + np.einsum("ij,ij->i", diff, d[2])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.nan_to_num(np.where(fp > 0, f / fp, 0.0))
        t = np.clip(t - step, a, b)
        if np.max(np.abs(step)) <= stop * (b - a):
            break
    return t


#: The dense samples and k-d tree of a curve, per sampling density (curves are immutable).
_SAMPLE_TREES: "weakref.WeakKeyDictionary[BSpline, dict[int, tuple[np.ndarray, Any]]]" = weakref.WeakKeyDictionary()


def _sample_tree(curve: BSpline, per_span: int) -> tuple[np.ndarray, Any]:
    """(parameters, k-d tree of the points) of ``curve`` sampled ``per_span`` times per knot span."""
    from scipy.spatial import cKDTree

    per_curve = _SAMPLE_TREES.setdefault(curve, {})
    found = per_curve.get(per_span)
    if found is None:
        t_grid = _grid(curve, per_span)
        found = per_curve[per_span] = (t_grid, cKDTree(curve._evaluate(t_grid)))
    return found


def _closest_distances(points: np.ndarray, curve: BSpline, per_span: int) -> np.ndarray:
    """Distance from each point to ``curve``: nearest dense sample, then Newton on t.

    The samples (4 ``per_span`` per knot span) and their k-d tree are built once per curve; on
    the compiled core the Newton steps run there (``_CLOSEST_NEWTON`` of them, to rounding).
    """
    from . import _backend

    t_grid, tree = _sample_tree(curve, 4 * per_span)
    dist_grid, i = tree.query(points)
    core = _backend.core
    if core is not None:
        pts = np.ascontiguousarray(points, dtype=float)
        _, dist_newton = core.closest_parameters(curve.knots, curve.degree, np.ascontiguousarray(curve.control_points),
                                                 pts, t_grid[i], _CLOSEST_NEWTON)
    else:
        t = _closest_parameters(curve, points, t_grid[i], iterations=_CLOSEST_NEWTON, stop=1e-15)
        dist_newton = np.linalg.norm(curve._evaluate(t) - points, axis=1)
    return np.minimum(dist_newton, dist_grid)


def point_distances(points: Any, curve: BSpline, *, samples: int = 32) -> np.ndarray:
    """Distance from each of ``points`` to ``curve`` (closest point: dense sample, then Newton).

    Parameters
    ----------
    points : array_like, shape (k, d)
    curve : BSpline
        Of dimension d.
    samples : int, default 32
        Samples per knot span of the start grid is 4 x this (>= 2).
    """
    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline.BSpline; got {type(curve).__name__}")
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] != curve.dimension:
        raise InvalidInputError(f"points must have shape (k, {curve.dimension}); got {pts.shape}")
    if pts.shape[0] == 0:
        return np.empty(0)
    return _closest_distances(pts, curve, _validate.as_samples(samples, spans=curve.n_segments))


#: Local maxima of the sampled distance refined per direction of :func:`deviation`, the
#: sub-samples per bracket and the rounds of narrowing (each shrinks the bracket 8-fold).
_REFINE_PEAKS, _REFINE_SUB, _REFINE_ROUNDS = 4, 17, 4


def _farthest(curve: BSpline, other: BSpline, samples: int) -> float:
    """sup over ``curve`` of the distance to ``other``: the sampled maximum, refined.

    The distance is sampled at ``samples`` points per knot span; around the largest local
    maxima the bracket between the neighbouring samples is sub-sampled and narrowed, since the
    largest distance usually lies between samples (by 6e-3 of it at 8 samples per span near an
    airfoil's leading edge).
    """
    t = _grid(curve, samples)
    return _refined_max(lambda x: _closest_distances(curve._evaluate(x), other, samples), t)


def _refined_max(fn: Any, t: np.ndarray, *, peaks: int = _REFINE_PEAKS, sub: int = _REFINE_SUB,
                 rounds: int = _REFINE_ROUNDS, bounds: tuple[float, float] | None = None) -> float:
    """The largest of ``fn`` (distances at parameters, vectorized) over the grid ``t``, refined.

    Around the ``peaks`` largest local maxima (and the largest sample) the bracket between the
    neighbouring samples is sub-sampled at ``sub`` points and narrowed ``rounds`` times; the
    sub-samples are clipped to ``bounds`` when given.  The one refinement of a sampled maximum
    distance (:func:`deviation`, and :func:`fairspline.approximate`'s measure).
    """
    d = fn(t)
    best = float(d.max())
    inner = np.flatnonzero((d[1:-1] >= d[:-2]) & (d[1:-1] >= d[2:])) + 1
    top = np.unique(np.r_[inner[np.argsort(d[inner])[::-1][:peaks]], np.argmax(d)])
    lo, hi = t[np.maximum(top - 1, 0)], t[np.minimum(top + 1, t.size - 1)]
    u = np.linspace(0.0, 1.0, sub)
    for _ in range(rounds):
        ts = lo[:, None] + (hi - lo)[:, None] * u[None, :]
        if bounds is not None:
            ts = np.clip(ts, *bounds)
        ds = fn(ts.ravel()).reshape(ts.shape)
        best = max(best, float(ds.max()))
        k = np.argmax(ds, axis=1)
        width = (hi - lo) / (sub - 1)
        centre = ts[np.arange(ts.shape[0]), k]
        lo, hi = np.maximum(centre - width, lo), np.minimum(centre + width, hi)
    return best


def deviation(curve: BSpline, other: BSpline, *, samples: int = 32, points: Any = None) -> float:
    """Largest distance between two curves (the Hausdorff distance), in curve units.

    Each curve is sampled at ``samples`` points per knot span; for every sample the closest
    point on the other curve is found (nearest of a 4x denser sampling, refined by Newton's
    method on (R(t) - p) . R'(t) = 0) and the largest of these distances, both ways, is
    returned.  With ``points``, the largest distance from them to ``curve`` counts too (the
    given points a curve was made from: how far the result strayed from the data).

    Parameters
    ----------
    curve, other : BSpline
        Curves of the same dimension.
    samples : int, default 32
        Samples per knot span (>= 2).
    points : array_like, shape (k, d), optional
        Given points whose distance to ``curve`` also counts.

    Examples
    --------
    >>> import numpy as np
    >>> import fairspline as fs
    >>> from fairspline.analysis import deviation
    >>> c = fs.BSpline.uniform(np.c_[np.arange(8.0), np.zeros(8)])
    >>> shifted = c.with_control_points(c.control_points + [0.0, 0.25])
    >>> round(deviation(c, shifted), 12)
    0.25
    """
    for name, c in (("curve", curve), ("other", other)):
        if not isinstance(c, BSpline):
            raise InvalidInputError(f"{name} must be a fairspline.BSpline; got {type(c).__name__}")
    if curve.dimension != other.dimension:
        raise InvalidInputError(f"other must have the dimension of curve ({curve.dimension}); got {other.dimension}")
    samples = _validate.as_samples(samples, spans=max(curve.n_segments, other.n_segments))
    both = max(_farthest(curve, other, samples), _farthest(other, curve, samples))
    if points is not None:
        d = point_distances(points, curve, samples=samples)
        if d.size:
            both = max(both, d.max())
    return float(both)
