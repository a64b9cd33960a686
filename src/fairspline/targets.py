"""Target radius-of-curvature distributions over normalized arc length (paper §4, Eq. 16).

A :class:`Target` says how the radius of curvature rho_hat(s_bar) should run along a curve, as
a function of the normalized arc length s_bar = s / L in [0, 1] (the paper rescales the
perimeter to 1).  Radii are in curve units and *signed* like the curve's radius: positive
where the curve turns counter-clockwise, negative where it turns clockwise (y up).

A target lives either in radius space (``space="radius"``: the formula gives rho_hat) or in
curvature space (``space="curvature"``: the formula gives kappa_hat = 1 / rho_hat, which may
pass through zero, so it can describe inflections).  :func:`fairspline.fair` always computes in
curvature, as the paper does.

Kinds (the ``kind`` field of the target JSON, SPEC §8):

``"polynomial"``
    ``coefficients`` c_0 ... c_k in ascending powers of s_bar (:func:`polynomial`,
    :func:`polynomial_fit`).
``"arc"``
    constant radius (:func:`arc`).
``"clothoid"``
    curvature linear in arc length (:func:`clothoid`).
``"log_aesthetic"``
    linear logarithmic curvature graph: rho**alpha linear in s (:func:`log_aesthetic`).
``"samples"``
    values at given s_bar, linearly interpolated (:func:`from_samples`, :func:`smoothed`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate
from ._target_rules import (
    AUTO_SPACES,
    DEFAULT_SAMPLES,
    FIXED_SPACES,
    KINDS,
    OPTION_KINDS,
    OPTION_PARAMETERS,
    PARAMETER_COUNTS,
    SMOOTHING_WINDOWS,
    SPACES,
    TARGET_FORMAT,
    TARGET_VERSION,
    TORSION_KINDS,
    check_curvature,
    check_parameters,
    check_s_bar,
    check_space,
    check_window,
    option_space,
    parameters_array,
    reciprocal,
    sample_table,
)
from .bspline import BSpline
from .errors import FormatError, InvalidInputError
from .geometry import cap_radius as _cap_radius

__all__ = [
    "Target",
    "TARGET_FORMAT",
    "TARGET_VERSION",
    "KINDS",
    "SPACES",
    "SMOOTHING_WINDOWS",
    "DEFAULT_SAMPLES",
    "polynomial_fit",
    "polynomial",
    "smoothed",
    "smooth_values",
    "arc",
    "clothoid",
    "log_aesthetic",
    "from_samples",
    "from_options",
    "OPTION_KINDS",
    "OPTION_PARAMETERS",
    "FIXED_SPACES",
    "PARAMETER_COUNTS",
    "AUTO_SPACES",
    "TORSION_KINDS",
    "QUANTITIES",
    "SpaceTarget",
    "space",
    "helix",
    "planar",
    "log_aesthetic_space",
]

#: What a target distribution prescribes: the curvature (or radius) or, on space curves, the torsion.
QUANTITIES = ("curvature", "torsion")


@dataclass(frozen=True, slots=True, eq=False)
class Target:
    """A specified radius-of-curvature distribution rho_hat(s_bar), s_bar in [0, 1].

    Build targets with the module functions (:func:`polynomial_fit`, :func:`polynomial`,
    :func:`smoothed`, :func:`arc`, :func:`clothoid`, :func:`log_aesthetic`,
    :func:`from_samples`) rather than directly.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    space : str
        ``"radius"`` or ``"curvature"``: which quantity the formula gives.
    parameters : ndarray
        Kind-specific numbers: polynomial coefficients (ascending powers of s_bar); ``[radius]``
        for an arc; ``[curvature_start, curvature_end]`` for a clothoid; ``[alpha,
        radius_start, radius_end]`` for a log-aesthetic curve; empty for samples.
    s_bar, values : ndarray or None
        For ``kind="samples"``: increasing stations in [0, 1] and the radius (or curvature,
        by ``space``) there, linearly interpolated in between.
    note : str
        Free text saying where the target came from (kept in the JSON ``meta``).

    Examples
    --------
    >>> from fairspline import targets
    >>> t = targets.polynomial([10.0, 20.0])  # rho_hat = 10 + 20 s_bar (curve units)
    >>> t.radius([0.0, 0.5, 1.0]).tolist()
    [10.0, 20.0, 30.0]
    >>> float(t.curvature(0.5))
    0.05
    """

    kind: str
    space: str = "radius"
    parameters: np.ndarray = None  # type: ignore[assignment]
    s_bar: np.ndarray | None = None
    values: np.ndarray | None = None
    note: str = ""

    def __post_init__(self) -> None:
        kind = _validate.as_choice(self.kind, "kind", KINDS)
        space = _validate.as_choice(self.space, "space", SPACES)
        params = parameters_array(self.parameters)
        sb, vals = sample_table(space, self.s_bar, self.values) if kind == "samples" else (None, None)
        check_parameters(kind, params)
        check_space(kind, space)
        for name, value in (("kind", kind), ("space", space), ("parameters", params), ("s_bar", sb), ("values", vals)):
            object.__setattr__(self, name, value)
        object.__setattr__(self, "note", str(self.note))
        check_curvature(self._value, space)

    def __repr__(self) -> str:
        if self.kind == "samples":
            detail = f"{self.values.shape[0]} samples"  # type: ignore[union-attr]
        else:
            detail = "parameters=" + np.array2string(self.parameters, precision=6, separator=", ")
        return f"<Target kind={self.kind!r}, space={self.space!r}, {detail}>"

    # ------------------------------------------------------------------ evaluation
    def _value(self, sb: np.ndarray) -> np.ndarray:
        """The formula's own quantity (radius or curvature, by ``space``) at s_bar (unchecked)."""
        p = self.parameters
        if self.kind == "polynomial":
            return np.polynomial.polynomial.polyval(sb, p)
        if self.kind == "arc":
            return np.full(sb.shape, p[0])
        if self.kind == "clothoid":
            return p[0] + (p[1] - p[0]) * sb
        if self.kind == "log_aesthetic":
            alpha, r0, r1 = p
            sign = math.copysign(1.0, r0)
            a0, a1 = abs(r0), abs(r1)
            if alpha == 0:  # rho = exp(c0 + c1 s): the logarithmic spiral's limit case
                return sign * a0 * (a1 / a0) ** sb
            base = a0**alpha + (a1**alpha - a0**alpha) * sb
            return sign * base ** (1.0 / alpha)
        return np.interp(sb, self.s_bar, self.values)  # type: ignore[arg-type]

    def _curvature(self, sb: np.ndarray) -> np.ndarray:
        if self.space == "torsion":
            raise InvalidInputError("target must be a curvature or radius target for a curvature; got a torsion target "
                                    "(combine both with targets.space(curvature=..., torsion=...))")
        v = self._value(sb)
        return v if self.space == "curvature" else reciprocal(v)

    @property
    def quantity(self) -> str:
        """``"torsion"`` for a torsion target (``space="torsion"``), else ``"curvature"``."""
        return "torsion" if self.space == "torsion" else "curvature"

    def _torsion(self, sb: np.ndarray) -> np.ndarray:
        if self.space != "torsion":
            raise InvalidInputError(f"target must be a torsion target (space 'torsion') for a torsion; got space {self.space!r}")
        v = self._value(sb)
        return reciprocal(v) if self.kind == "log_aesthetic" else v

    def torsion(self, s_bar: Any) -> np.ndarray | float:
        """Target torsion tau_hat at s_bar (1 / curve units, signed: positive twists like a
        right-handed helix) of a torsion target; a log-aesthetic one gives the torsion radius
        mu = 1 / tau_hat with mu**beta linear in s_bar."""
        sb, scalar = check_s_bar(s_bar)
        out = self._torsion(sb)
        return float(out[0]) if scalar else out

    def radius(self, s_bar: Any) -> np.ndarray | float:
        """Target radius of curvature rho_hat at normalized arc length(s) s_bar (curve units).

        Signed like the curve's radius; where a curvature-space target passes through zero
        curvature the radius is +inf.
        """
        sb, scalar = check_s_bar(s_bar)
        if self.space == "torsion":
            self._curvature(sb)  # the error
        v = self._value(sb)
        out = v if self.space == "radius" else reciprocal(v)
        return float(out[0]) if scalar else out

    def curvature(self, s_bar: Any) -> np.ndarray | float:
        """Target curvature kappa_hat = 1 / rho_hat at s_bar (1 / curve units, signed)."""
        sb, scalar = check_s_bar(s_bar)
        out = self._curvature(sb)
        return float(out[0]) if scalar else out

    def relative_error(self, s_bar: Any, kappa: Any, radius_limit: float, *, space: str = "radius") -> np.ndarray:
        """Relative error of a curve's curvature ``kappa`` at stations ``s_bar`` against this target.

        ``space="radius"`` (the figure :func:`fairspline.fair` reports): the relative radius
        error |rho - rho_hat| / |rho_hat|, both radii capped at ``radius_limit`` (the paper's
        limit value, :func:`fairspline.cap_radius`), so straight parts give finite errors.
        ``space="curvature"`` (the residual :func:`fairspline.fair` minimizes, times sqrt(m)):
        |kappa - kappa_hat| / max(|kappa_hat|, 1 / radius_limit), which stays small across
        inflections, where radius errors explode.  Both agree to first order for small errors
        where |rho_hat| is below the limit.

        Parameters
        ----------
        s_bar : array_like, shape (m,)
            Normalized arc length of the stations, in [0, 1].
        kappa : array_like, shape (m,)
            The curve's signed curvature there (1 / curve units); NaN (a cusp) gives NaN.
        radius_limit : float
            The radius cap (curve units), > 0.
        space : {"radius", "curvature"}, default "radius"

        Returns
        -------
        ndarray, shape (m,)

        Examples
        --------
        >>> from fairspline import targets
        >>> t = targets.arc(10.0)
        >>> t.relative_error([0.0, 0.5, 1.0], [0.1, 0.125, 0.0], 1000.0).tolist()
        [0.0, 0.2, 99.0]
        >>> t.relative_error([0.0, 0.5], [0.2, -0.1], 1000.0, space="curvature").tolist()
        [1.0, 2.0]
        """
        sb, _ = check_s_bar(s_bar)
        k = np.atleast_1d(np.asarray(kappa, dtype=float))
        if k.shape != sb.shape:
            raise InvalidInputError(f"kappa must have one value per station ({sb.shape[0]}); got shape {k.shape}")
        limit = _validate.as_positive_float(radius_limit, "radius_limit")
        space = _validate.as_choice(space, "space", ("radius", "curvature"))
        k_hat = self._curvature(sb)
        with np.errstate(divide="ignore", invalid="ignore"):
            if space == "curvature":
                return np.abs(k - k_hat) / np.maximum(np.abs(k_hat), 1.0 / limit)
            rho, rho_hat = _cap_radius(np.concatenate([k, k_hat]), limit).reshape(2, -1)  # one pass for both
            return np.abs(rho - rho_hat) / np.abs(rho_hat)

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict:
        """The target document of SPEC §8 (JSON-ready: lists and floats only)."""
        d: dict[str, Any] = {"format": TARGET_FORMAT, "version": TARGET_VERSION, "kind": self.kind, "space": self.space}
        p = [float(x) for x in self.parameters]
        if self.kind == "polynomial":
            d["coefficients"] = p
        elif self.kind == "arc":
            d["radius"] = p[0]
        elif self.kind == "clothoid":
            d["curvature_start"], d["curvature_end"] = p
        elif self.kind == "log_aesthetic" and self.space == "torsion":
            d["beta"], d["torsion_radius_start"], d["torsion_radius_end"] = p
        elif self.kind == "log_aesthetic":
            d["alpha"], d["radius_start"], d["radius_end"] = p
        else:
            d["s_bar"] = [float(x) for x in self.s_bar]  # type: ignore[union-attr]
            d["values"] = [float(x) for x in self.values]  # type: ignore[union-attr]
        d["meta"] = {"note": self.note} if self.note else {}
        return d

    @classmethod
    def from_dict(cls, d: Any) -> "Target":
        """Rebuild a target from :meth:`to_dict`'s document.

        Raises
        ------
        FormatError
            Unknown ``format`` or ``kind``, a future ``version``, or a missing or malformed
            field; ``.field`` names it.
        """
        if not isinstance(d, dict):
            raise FormatError(f"target must be a JSON object; got {type(d).__name__}")
        if d.get("format") != TARGET_FORMAT:
            raise FormatError(f"format must be {TARGET_FORMAT!r}; got {d.get('format')!r}", field="format")
        version = d.get("version")
        if isinstance(version, bool) or not isinstance(version, int) or not 1 <= version <= TARGET_VERSION:
            raise FormatError(
                f"version must be an integer from 1 to {TARGET_VERSION} (this fairspline reads up to "
                f"{TARGET_VERSION}); got {version!r}",
                field="version",
            )
        kind = d.get("kind")
        if kind == "space":
            return SpaceTarget.from_dict(d)  # type: ignore[return-value]
        if kind not in KINDS:
            raise FormatError(f"kind must be one of {', '.join(map(repr, KINDS))}; got {kind!r}", field="kind")
        default_space = FIXED_SPACES.get(kind, "radius")
        space = d.get("space", default_space)
        if space not in SPACES:
            raise FormatError(f"space must be one of {', '.join(map(repr, SPACES))}; got {space!r}", field="space")

        def number(key: str) -> float:
            if key not in d:
                raise FormatError(f"{key} must be present for a {kind!r} target; got no {key!r} field", field=key)
            v = d[key]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise FormatError(f"{key} must be a finite number; got {v!r}", field=key)
            return float(v)

        def numbers(key: str) -> np.ndarray:
            if key not in d:
                raise FormatError(f"{key} must be present for a {kind!r} target; got no {key!r} field", field=key)
            v = d[key]
            if not isinstance(v, list) or not v or any(
                isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x) for x in v
            ):
                text = repr(v)
                raise FormatError(f"{key} must be a non-empty list of finite numbers; got {text[:60]}", field=key)
            return np.array([float(x) for x in v])

        meta = d.get("meta", {})
        if not isinstance(meta, dict):
            raise FormatError(f"meta must be an object; got {type(meta).__name__}", field="meta")
        note = str(meta.get("note", ""))
        try:
            if kind == "polynomial":
                return cls("polynomial", space, numbers("coefficients"), note=note)
            if space == "torsion" and kind != "samples":
                raise InvalidInputError(f"kind must be one of {', '.join(map(repr, TORSION_KINDS))} for a torsion target; got {kind!r}")
            if kind == "arc":
                return cls("arc", "radius", np.array([number("radius")]), note=note)
            if kind == "clothoid":
                return cls("clothoid", "curvature", np.array([number("curvature_start"), number("curvature_end")]), note=note)
            if kind == "log_aesthetic" and space == "torsion":
                return cls("log_aesthetic", "torsion", np.array([number("beta"), number("torsion_radius_start"),
                                                                 number("torsion_radius_end")]), note=note)
            if kind == "log_aesthetic":
                return cls(
                    "log_aesthetic", "radius", np.array([number("alpha"), number("radius_start"), number("radius_end")]), note=note
                )
            return cls("samples", space, s_bar=numbers("s_bar"), values=numbers("values"), note=note)
        except InvalidInputError as exc:
            raise FormatError(str(exc), field=str(exc).split(" ", 1)[0]) from exc


# ---------------------------------------------------------------------- constructors
def polynomial(coefficients: Any, *, space: str = "radius", quantity: str = "curvature") -> Target:
    """A polynomial target in s_bar, e.g. one curve's fit applied to other curves (paper §5).

    Parameters
    ----------
    coefficients : array_like, shape (k + 1,)
        c_0 ... c_k in ascending powers of s_bar: value(s_bar) = sum_j c_j s_bar**j.  Radius in
        curve units (``space="radius"``) or curvature in 1 / curve units (``"curvature"``).
    space : {"radius", "curvature"}
    quantity : {"curvature", "torsion"}, default "curvature"
        ``"torsion"``: the polynomial gives the torsion tau_hat(s_bar) of a space curve
        (1 / curve units; ``space`` is then ignored and the target's space is ``"torsion"``).

    Examples
    --------
    >>> from fairspline import targets
    >>> targets.polynomial([0.1, -0.05], space="curvature").radius(1.0)
    20.0
    >>> targets.polynomial([0.2], quantity="torsion").torsion(0.5)
    0.2
    """
    c = _validate.as_vector(coefficients, "coefficients")
    if c.shape[0] < 1:
        raise InvalidInputError("coefficients must hold at least one number; got none")
    if _validate.as_choice(quantity, "quantity", QUANTITIES) == "torsion":
        return Target("polynomial", "torsion", c)
    return Target("polynomial", _validate.as_choice(space, "space", ("radius", "curvature")), c)


def arc(radius: float) -> Target:
    """Constant radius: the limit of infinitely many smoothings (paper §4: "an arc").

    Parameters
    ----------
    radius : float
        Signed radius in curve units (negative for a clockwise turn), non-zero.
    """
    try:
        r = float(radius)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"radius must be a number; got {radius!r}") from exc
    if not math.isfinite(r) or r == 0:
        raise InvalidInputError(f"radius must be finite and non-zero; got {radius!r}")
    return Target("arc", "radius", np.array([r]))


def clothoid(curvature_start: float, curvature_end: float) -> Target:
    """Curvature linear in arc length (an Euler spiral / clothoid), a curvature-space target.

    Parameters
    ----------
    curvature_start, curvature_end : float
        Signed curvature (1 / curve units) at s_bar = 0 and s_bar = 1.  They may differ in sign
        (an S-shaped clothoid with an inflection).
    """
    k0 = float(curvature_start)
    k1 = float(curvature_end)
    if not (math.isfinite(k0) and math.isfinite(k1)):
        raise InvalidInputError(f"curvature_start and curvature_end must be finite; got {k0!r} and {k1!r}")
    return Target("clothoid", "curvature", np.array([k0, k1]))


def _finite(value: Any, name: str) -> float:
    """``value`` as a finite float, or the error naming ``name``."""
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{name} must be a number; got {value!r}") from exc
    if not math.isfinite(v):
        raise InvalidInputError(f"{name} must be finite; got {value!r}")
    return v


def log_aesthetic(alpha: float, radius_start: float, radius_end: float) -> Target:
    """Log-aesthetic curve target: the logarithmic curvature graph is a line of slope alpha.

    rho_hat(s_bar)**alpha = rho_0**alpha + (rho_1**alpha - rho_0**alpha) * s_bar for
    alpha != 0, and rho_hat = rho_0 (rho_1 / rho_0)**s_bar for alpha = 0.  alpha = 1 is a
    logarithmic spiral (radius linear in s), alpha = -1 a clothoid (curvature linear in s),
    alpha = 2 an involute of a circle.

    Parameters
    ----------
    alpha : float
        Slope of the logarithmic curvature graph.
    radius_start, radius_end : float
        Signed radii (curve units, same sign, non-zero) at s_bar = 0 and 1.

    Examples
    --------
    >>> from fairspline import targets
    >>> targets.log_aesthetic(1.0, 10.0, 30.0).radius(0.5)
    20.0
    """
    a = _finite(alpha, "alpha")
    return Target("log_aesthetic", "radius", np.array([a, float(radius_start), float(radius_end)]))


def from_samples(s: Any, radius: Any = None, *, curvature: Any = None, torsion: Any = None) -> Target:
    """A target through given samples, linearly interpolated in s_bar.

    Parameters
    ----------
    s : array_like, shape (k,)
        Strictly increasing normalized arc lengths s_bar in [0, 1]; outside [s[0], s[-1]] the
        end values hold.
    radius : array_like, shape (k,), optional
        Signed radii (curve units) at ``s``: a radius-space target.
    curvature : array_like, shape (k,), optional
        Signed curvatures (1 / curve units) at ``s``: a curvature-space target.
    torsion : array_like, shape (k,), optional
        Torsions (1 / curve units) at ``s``: a torsion target for a space curve.  Give exactly
        one of ``radius``, ``curvature`` and ``torsion``.
    """
    given = sum(v is not None for v in (radius, curvature, torsion))
    if given != 1:
        raise InvalidInputError("radius, curvature or torsion must be given, exactly one of them; got "
                                + ("more than one" if given else "none"))
    if torsion is not None:
        return Target("samples", "torsion", s_bar=s, values=torsion)
    if radius is not None:
        return Target("samples", "radius", s_bar=s, values=radius)
    return Target("samples", "curvature", s_bar=s, values=curvature)


# ---------------------------------------------------------------------- from a curve
def _check_curve(curve: Any, quantity: str = "curvature") -> BSpline:
    """A curve to fit a target to: planar or a space curve (unsigned curvature; a BSpline is
    one or the other), a space curve for a torsion target."""
    c = _validate.check_curve(curve)
    if quantity == "torsion" and c.dimension != 3:
        raise InvalidInputError(f"curve must be a space curve (dimension 3) for a torsion target; got dimension {c.dimension}")
    return c


def _torsion_distribution(curve: BSpline, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """(s_bar, tau) at ``samples`` stations, tau NaN where undefined (kappa counts as zero)."""
    from .space import space_profile

    prof = space_profile(curve, _validate.as_samples(samples))
    if not np.all(np.isfinite(prof.kappa)):
        raise InvalidInputError("curve must have non-zero speed |R'(t)| at every station (a cusp has no curvature); got a cusp")
    return prof.s_bar, prof.tau


def _distribution(curve: BSpline, samples: int, radius_limit: float | None):
    from .geometry import profile

    samples = _validate.as_samples(samples)
    prof = profile(curve, samples, radius_limit=radius_limit)
    if not np.all(np.isfinite(prof.kappa)):
        raise InvalidInputError("curve must have non-zero speed |R'(t)| at every station (a cusp has no curvature); got a cusp")
    return prof


def _inflection_near(curve: BSpline) -> float | None:
    """s_bar of the first inflection of a planar curve by the one rule
    (:func:`fairspline.analysis.inflections`), or None (also for a space curve: its curvature
    is unsigned).

    A natural end's zero curvature is not an inflection, nor is a lobe that turns by less than
    :data:`fairspline.analysis.INFLECTION_MIN_TURN` (a straight stretch wobbling around kappa = 0).
    """
    if curve.dimension != 2:
        return None
    from .analysis import inflections

    s = inflections(curve)
    if not s.size:
        return None
    from .geometry import ArcLength

    return float(s[0] / ArcLength(curve).total)


def _resolve_space(curve: BSpline, space: str, what: str) -> str:
    """``"auto"``: radius space without an inflection (the paper), curvature space with one.

    An explicit ``"radius"`` across an inflection is refused: a radius-space target is
    meaningless there (rho changes sign through infinity).
    """
    space = _validate.as_choice(space, "space", ("radius", "curvature", "auto"))
    where = _inflection_near(curve)
    if space == "auto":
        return "radius" if where is None else "curvature"
    if space == "radius" and where is not None:
        raise InvalidInputError(
            f"curve must have no inflection for a radius-space {what} (the radius changes sign "
            f"through infinity there); got an inflection near s_bar = {where:.3g}. "
            "Use space='curvature' instead"
        )
    return space


def polynomial_fit(
    curve: BSpline,
    degree: int,
    *,
    space: str = "auto",
    samples: int = DEFAULT_SAMPLES,
    radius_limit: float | None = None,
    weighting: str | None = None,
    quantity: str = "curvature",
) -> Target:
    """Least-squares polynomial fit to the curve's current distribution (paper §4).

    The curve's radius (or curvature) is sampled at ``samples`` stations equally spaced in arc
    length and a polynomial of the given degree in s_bar is fitted by least squares.

    In radius space the limit value is honoured twice (SPEC §10): every station whose |radius|
    reached ``radius_limit`` (straight parts, natural ends where kappa = 0) is **left out** of
    the fit, since it would pull the fit towards the arbitrary cap, and with the default
    ``weighting="relative"`` the remaining large radii are **weighted down**.  In curvature
    space every station takes part (curvature is finite everywhere).

    Parameters
    ----------
    curve : BSpline
        A planar curve.
    degree : int
        1 (linear), 2 (quadratic) or 3 (cubic).
    space : {"auto", "radius", "curvature"}, default "auto"
        Fit the radius (the paper) or the curvature.  ``"auto"`` fits the radius where the
        curve has no inflection and the curvature where it has one (most real curves:
        cambered airfoils, S-shaped glyph runs); the target's ``space`` says which was used.
    samples : int, default DEFAULT_SAMPLES
        Number of stations, ends included.
    radius_limit : float, optional
        The paper's limit value (curve units); default
        :func:`fairspline.default_radius_limit`.
    weighting : {"relative", "uniform"}, optional
        Default ``"relative"`` in radius space, ``"uniform"`` in curvature space.
        ``"relative"``: minimize the relative residual (value - fit) / value, i.e. weight each
        station by 1 / |value|.  This *weights down* the large radii near nearly straight parts
        and natural ends (where kappa -> 0), which otherwise dominate a radius fit and give a
        target no curve can reach (measured: on a natural-end parabola the plain fit asked for
        a 4.8 radius where the curve has 20; the relative fit was matched to 2e-6).
        ``"uniform"``: plain least squares, the paper's wording, and the right choice in
        curvature space (where a relative weight, 1 / max(|kappa|, 1 / radius_limit), would
        instead let the nearly straight stations dominate).
    quantity : {"curvature", "torsion"}, default "curvature"
        ``"torsion"`` (space curves): fit the torsion tau(s_bar) instead, plain least squares
        over the stations where it is defined (kappa not counted as zero); the target's space
        is ``"torsion"`` and ``space``, ``radius_limit`` and ``weighting`` do not apply.

    Returns
    -------
    Target
        ``kind="polynomial"`` with ascending coefficients.

    Raises
    ------
    InvalidInputError
        Explicit radius space across an inflection (use curvature space), fewer than
        ``degree + 1`` uncapped stations, or bad options.

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline, targets
    >>> a = np.linspace(0, 1.5, 9)
    >>> c = BSpline.uniform(np.c_[5 * np.cos(a), 5 * np.sin(a)])  # close to an arc
    >>> t = targets.polynomial_fit(c, 1, space="curvature")
    >>> t.kind, len(t.parameters)
    ('polynomial', 2)
    """
    quantity = _validate.as_choice(quantity, "quantity", QUANTITIES)
    curve = _check_curve(curve, quantity)
    degree = _validate.as_int(degree, "degree", minimum=1, maximum=3)
    if quantity == "torsion":
        sb, tau = _torsion_distribution(curve, samples)
        ok = np.isfinite(tau)
        if int(ok.sum()) < degree + 1:
            raise InvalidInputError(f"curve must have a defined torsion at degree + 1 = {degree + 1} stations at least; got {int(ok.sum())}")
        coef = np.polynomial.polynomial.polyfit(sb[ok], tau[ok], degree)
        return Target("polynomial", "torsion", coef, note=f"polynomial_fit degree={degree} quantity=torsion samples={sb.shape[0]}")
    if weighting is not None:
        weighting = _validate.as_choice(weighting, "weighting", ("uniform", "relative"))
    prof = _distribution(curve, samples, radius_limit)
    space = _resolve_space(curve, space, "polynomial fit")
    if weighting is None:
        weighting = "relative" if space == "radius" else "uniform"
    if space == "radius":
        keep = ~prof.capped
        x, y = prof.s_bar[keep], prof.radius[keep]
    else:
        x, y = prof.s_bar, prof.kappa
    if x.shape[0] < degree + 1:
        raise InvalidInputError(
            f"curve must have at least degree + 1 = {degree + 1} stations below the radius limit "
            f"{prof.radius_limit:g}; got {x.shape[0]} (raise radius_limit or fit in space='curvature')"
        )
    w = None
    if weighting == "relative":
        scale = np.abs(y)
        floor = 1.0 / prof.radius_limit if space == "curvature" else np.finfo(float).tiny
        w = 1.0 / np.maximum(scale, floor)
    coef = np.polynomial.polynomial.polyfit(x, y, degree, w=w)
    note = f"polynomial_fit degree={degree} space={space} samples={prof.s.shape[0]} weighting={weighting}"
    return Target("polynomial", space, coef, note=note)


def smooth_values(values: Any, window: int, iterations: int = 1) -> np.ndarray:
    """Iterate one moving average of Eq. (16) on a sequence of values.

    g(i) = (1 / w) * sum_{j = -h}^{h} f(i + j) with w = 2h + 1 in {3, 5, 7, 9} (g1 ... g4).
    Beyond the ends the sequence is *reflected* including the end value
    (f(-1) = f(0), f(-2) = f(1), ..., numpy's ``mode="symmetric"``): the averaging matrix is
    then symmetric and doubly stochastic, so every pass keeps the mean and infinitely many
    passes tend to the constant mean — the paper's "straight line with no gradient", an arc.

    Parameters
    ----------
    values : array_like, shape (k,)
    window : int
        3, 5, 7 or 9.
    iterations : int, default 1
        Number of passes, >= 0.

    Examples
    --------
    >>> from fairspline.targets import smooth_values
    >>> smooth_values([0.0, 3.0, 0.0, 3.0], 3).tolist()
    [1.0, 1.0, 2.0, 2.0]
    """
    f = _validate.as_vector(values, "values")
    check_window(window)
    iterations = _validate.as_int(iterations, "iterations", minimum=0)
    h = window // 2
    for _ in range(iterations):
        c = np.cumsum(np.concatenate([[0.0], np.pad(f, h, mode="symmetric")]))
        f = (c[window:] - c[:-window]) / window
    return f


def smoothed(
    curve: BSpline,
    window: int = 3,
    iterations: int = 1,
    *,
    space: str = "auto",
    samples: int = DEFAULT_SAMPLES,
    radius_limit: float | None = None,
    quantity: str = "curvature",
) -> Target:
    """The curve's own distribution smoothed by Eq. (16), iterated (paper §4, Fig. 9(c)).

    The radius (capped at ``radius_limit``, Eq. (10)) or curvature is sampled at ``samples``
    stations equally spaced in arc length — the paper's "perimeter position i" — and
    :func:`smooth_values` is applied ``iterations`` times.  The result is a ``"samples"``
    target at those stations.

    In radius space the capped stations at the two ends (a natural end has kappa = 0, so its
    radius sits at the limit value, an artefact of the end condition rather than a shape)
    take the radius of the nearest uncapped station before smoothing: otherwise the cap leaks
    into the target's ends (g1 once on a natural-end spiral asked for radii of 334 and 464
    where the curve has 15 and 30) and no fairing can follow it.  Capped stations inside the
    curve (a nearly straight part) keep the limit value.

    Parameters
    ----------
    curve : BSpline
        A planar curve.
    window : {3, 5, 7, 9}, default 3
        g1, g2, g3 or g4 of Eq. (16).
    iterations : int, default 1
        Number of passes (>= 0); many passes tend to an arc.
    space : {"auto", "radius", "curvature"}, default "auto"
        Smooth the radius (the paper; an explicit ``"radius"`` is refused across an
        inflection) or the curvature; ``"auto"`` picks radius space without an inflection and
        curvature space with one, and the target records which.
    samples : int, default DEFAULT_SAMPLES
    radius_limit : float, optional
        Cap for |radius| (curve units); default :func:`fairspline.default_radius_limit`.
    quantity : {"curvature", "torsion"}, default "curvature"
        ``"torsion"`` (space curves): smooth the torsion tau(s_bar) by Eq. (16) instead; where
        the torsion is undefined (kappa counts as zero) it is interpolated linearly from the
        neighbouring stations first (0 when it is nowhere defined).
    """
    quantity = _validate.as_choice(quantity, "quantity", QUANTITIES)
    curve = _check_curve(curve, quantity)
    check_window(window)
    iterations = _validate.as_int(iterations, "iterations", minimum=0)
    if quantity == "torsion":
        sb, tau = _torsion_distribution(curve, samples)
        ok = np.isfinite(tau)
        f = np.interp(sb, sb[ok], tau[ok]) if ok.any() else np.zeros_like(sb)
        g = smooth_values(f, window, iterations)
        note = f"smoothed window={window} iterations={iterations} quantity=torsion samples={sb.shape[0]}"
        return Target("samples", "torsion", s_bar=sb, values=g, note=note)
    prof = _distribution(curve, samples, radius_limit)
    space = _resolve_space(curve, space, "smoothing")
    if space == "radius":
        # Capped stations take the limit with the curve's turning sign (kappa = 0 exactly at a
        # natural end would otherwise give +limit on a clockwise curve).
        sign = 1.0 if np.sum(prof.kappa) >= 0 else -1.0
        f = np.where(prof.capped, sign * prof.radius_limit, prof.radius)
        live = np.flatnonzero(~prof.capped)
        if live.size:
            f[: live[0]] = f[live[0]]
            f[live[-1] + 1 :] = f[live[-1]]
    else:
        f = prof.kappa
    g = smooth_values(f, window, iterations)
    note = f"smoothed window={window} iterations={iterations} space={space} samples={f.shape[0]}"
    return Target("samples", space, s_bar=prof.s_bar, values=g, note=note)


# ---------------------------------------------------------------------- one entry for front ends
def from_options(
    kind: str,
    curve: BSpline | None = None,
    *,
    degree: int | None = None,
    coefficients: Any = None,
    window: int | None = None,
    iterations: int | None = None,
    space: str | None = None,
    samples: int | None = None,
    radius_limit: float | None = None,
    radius: float | None = None,
    curvature_start: float | None = None,
    curvature_end: float | None = None,
    alpha: float | None = None,
    radius_start: float | None = None,
    radius_end: float | None = None,
    s: Any = None,
    values: Any = None,
    quantity: str | None = None,
) -> Target:
    """Build a target from flat options: the one path the CLI and the editor's API share.

    Parameters
    ----------
    kind : {"polynomial_fit", "smoothed", "polynomial", "arc", "clothoid", "log_aesthetic", "samples"}
        The family; ``"polynomial_fit"`` and ``"smoothed"`` need ``curve``.
    curve : BSpline, optional
        The curve whose distribution is fitted or smoothed.
    degree : int
        ``polynomial_fit``: 1 linear, 2 quadratic, 3 cubic.
    coefficients : array_like
        ``polynomial``: c_0 ... c_k in ascending powers of s_bar.
    window, iterations : int
        ``smoothed``: Eq. (16) window (3, 5, 7, 9; default 3) and passes (default 1).
    space : {"auto", "radius", "curvature"}, optional
        Fitted, smoothed, polynomial and sampled targets; the family's default when None.
        ``"auto"``: the fitted families detect an inflection; a polynomial is in radius and
        samples are in curvature (:data:`AUTO_SPACES`).
    samples, radius_limit
        Stations and radius cap for the fitted families.
    radius
        ``arc``: the signed radius.
    curvature_start, curvature_end
        ``clothoid``: signed curvature at s_bar = 0 and 1.
    alpha, radius_start, radius_end
        ``log_aesthetic``.
    s, values
        ``samples``: stations in s_bar and the radii (or curvatures, ``space="curvature"``).
    quantity : {"curvature", "torsion"}, optional
        ``polynomial_fit``, ``smoothed``, ``polynomial``, ``samples``: ``"torsion"`` builds a
        torsion target for a space curve (``values`` are then torsions).

    Raises
    ------
    InvalidInputError
        An unknown kind, a missing option, an option the family does not take, or a target
        that breaks a rule of its family (e.g. a zero radius somewhere on 0 <= s_bar <= 1).

    Examples
    --------
    >>> from fairspline import targets
    >>> targets.from_options("arc", radius=25.0).radius(0.3)
    25.0
    """
    given = {name: value for name, value in (
        ("degree", degree), ("coefficients", coefficients), ("window", window), ("iterations", iterations),
        ("space", space), ("samples", samples), ("radius_limit", radius_limit), ("radius", radius),
        ("curvature_start", curvature_start), ("curvature_end", curvature_end), ("alpha", alpha),
        ("radius_start", radius_start), ("radius_end", radius_end), ("s", s), ("values", values),
        ("quantity", quantity),
    ) if value is not None}
    _check_options(kind, curve, given)
    space = option_space(kind, space)
    fitted = {k: given[k] for k in ("space", "samples", "radius_limit", "quantity") if k in given}
    if given.get("quantity") == "torsion":
        fitted.pop("space", None)
        fitted.pop("radius_limit", None)
    if kind == "polynomial_fit":
        return polynomial_fit(curve, given["degree"], **fitted)  # type: ignore[arg-type]
    if kind == "smoothed":
        return smoothed(curve, given.get("window", 3), given.get("iterations", 1), **fitted)  # type: ignore[arg-type]
    if kind == "polynomial":
        return polynomial(coefficients, **({"space": space} if space is not None else {}), quantity=quantity or "curvature")
    if kind == "arc":
        return arc(radius)  # type: ignore[arg-type]
    if kind == "clothoid":
        return clothoid(curvature_start, curvature_end)  # type: ignore[arg-type]
    if kind == "log_aesthetic":
        return log_aesthetic(alpha, radius_start, radius_end)  # type: ignore[arg-type]
    if quantity == "torsion":
        return from_samples(s, torsion=values)
    if space == "curvature":
        return from_samples(s, curvature=values)
    return from_samples(s, values)


def _check_options(kind: str, curve: Any, given: dict[str, Any]) -> None:
    """The family is known, its required options are given and no other (OPTION_PARAMETERS)."""
    if kind not in OPTION_PARAMETERS:
        raise InvalidInputError(f"kind must be one of {', '.join(OPTION_KINDS)}; got {kind!r}")
    required, optional = OPTION_PARAMETERS[kind]
    missing = sorted(required - set(given))
    if missing:
        raise InvalidInputError(f"{', '.join(missing)} must be given for a {kind} target; got none")
    extra = sorted(set(given) - required - optional)
    if extra:
        raise InvalidInputError(f"{', '.join(extra)} must not be given for a {kind} target (it does not take them); "
                                f"got {', '.join(extra)}")
    if kind in ("polynomial_fit", "smoothed") and curve is None:
        raise InvalidInputError(f"curve must be given for a {kind} target (it is fitted to the curve); got none")


# ---------------------------------------------------------------------- space curves
@dataclass(frozen=True, slots=True, eq=False)
class SpaceTarget:
    """A target for a space curve: a curvature (or radius) distribution, a torsion distribution,
    or both, with the torsion's weight in the fairing (SPEC §5).

    Build it with :func:`space`, :func:`helix`, :func:`planar` or :func:`log_aesthetic_space`.
    Either part may be None: the fairing then leaves that quantity free.

    Attributes
    ----------
    curvature_target : Target or None
        A radius- or curvature-space target (the curvature of a space curve is unsigned, so its
        values should be positive).
    torsion_target : Target or None
        A torsion target (``space="torsion"``).
    torsion_weight : float
        Weight of the torsion residuals against the curvature residuals (> 0).
    note : str

    Examples
    --------
    >>> from fairspline import targets
    >>> t = targets.helix(2.0, 6.283185307179586)      # r = 2, pitch 2 pi (c = 1)
    >>> round(t.curvature(0.5), 12), round(t.torsion(0.5), 12)
    (0.4, 0.2)
    """

    curvature_target: Target | None = None
    torsion_target: Target | None = None
    torsion_weight: float = 1.0
    note: str = ""

    def __post_init__(self) -> None:
        ct, tt = self.curvature_target, self.torsion_target
        if ct is None and tt is None:
            raise InvalidInputError("curvature or torsion must be given for a space target; got neither")
        if ct is not None and (not isinstance(ct, Target) or ct.space == "torsion"):
            raise InvalidInputError(f"curvature must be a curvature or radius Target; got {ct!r}")
        if tt is not None and (not isinstance(tt, Target) or tt.space != "torsion"):
            raise InvalidInputError(f"torsion must be a torsion Target (space 'torsion'); got {tt!r}")
        w = _validate.as_positive_float(self.torsion_weight, "torsion_weight")
        object.__setattr__(self, "torsion_weight", w)
        object.__setattr__(self, "note", str(self.note))

    #: The document's ``kind``, and what ``FairingResult.to_dict`` reports as the target's space.
    kind = "space"
    space = "space"

    def __repr__(self) -> str:
        return f"<SpaceTarget curvature={self.curvature_target!r}, torsion={self.torsion_target!r}, torsion_weight={self.torsion_weight:g}>"

    def _part(self, which: str) -> Target:
        part = self.curvature_target if which == "curvature" else self.torsion_target
        if part is None:
            raise InvalidInputError(f"target must prescribe the {which} for a {which}; got a space target with the {which} free")
        return part

    def curvature(self, s_bar: Any) -> np.ndarray | float:
        """Target curvature kappa_hat at s_bar (raises when the curvature is left free)."""
        return self._part("curvature").curvature(s_bar)

    def radius(self, s_bar: Any) -> np.ndarray | float:
        """Target radius 1 / kappa_hat at s_bar (raises when the curvature is left free)."""
        return self._part("curvature").radius(s_bar)

    def torsion(self, s_bar: Any) -> np.ndarray | float:
        """Target torsion tau_hat at s_bar (raises when the torsion is left free)."""
        return self._part("torsion").torsion(s_bar)

    def to_dict(self) -> dict:
        """The target document of kind ``"space"``: the two parts' documents (or null)."""
        return {
            "format": TARGET_FORMAT, "version": TARGET_VERSION, "kind": "space",
            "curvature": None if self.curvature_target is None else self.curvature_target.to_dict(),
            "torsion": None if self.torsion_target is None else self.torsion_target.to_dict(),
            "torsion_weight": self.torsion_weight,
            "meta": {"note": self.note} if self.note else {},
        }

    @classmethod
    def from_dict(cls, d: Any) -> "SpaceTarget":
        """Rebuild a space target from :meth:`to_dict`'s document (FormatError on a bad one)."""
        if not isinstance(d, dict) or d.get("kind") != "space":
            raise FormatError("target must be a JSON object of kind 'space'", field="kind")
        if d.get("format") != TARGET_FORMAT:
            raise FormatError(f"format must be {TARGET_FORMAT!r}; got {d.get('format')!r}", field="format")
        parts: list[Target | None] = []
        for key in ("curvature", "torsion"):
            doc = d.get(key)
            if doc is None:
                parts.append(None)
                continue
            part = Target.from_dict(doc)
            if not isinstance(part, Target) or (part.space == "torsion") != (key == "torsion"):
                raise FormatError(f"{key} must be a {'torsion' if key == 'torsion' else 'curvature or radius'} target document",
                                  field=key)
            parts.append(part)
        w = d.get("torsion_weight", 1.0)
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w <= 0:
            raise FormatError(f"torsion_weight must be a positive number; got {w!r}", field="torsion_weight")
        meta = d.get("meta", {})
        note = str(meta.get("note", "")) if isinstance(meta, dict) else ""
        try:
            return cls(parts[0], parts[1], float(w), note)
        except InvalidInputError as exc:
            raise FormatError(str(exc), field="curvature") from exc


def space(curvature: Target | None = None, torsion: Target | None = None, torsion_weight: float = 1.0) -> SpaceTarget:
    """Combine a curvature (or radius) target and a torsion target for a space curve.

    Either may be None (that quantity is left free).  A bare number for ``torsion`` is a
    constant torsion.

    Examples
    --------
    >>> from fairspline import targets
    >>> t = targets.space(targets.arc(5.0), 0.1)
    >>> t.radius(0.0), t.torsion(1.0)
    (5.0, 0.1)
    """
    if isinstance(torsion, (int, float)) and not isinstance(torsion, bool):
        torsion = polynomial([float(torsion)], quantity="torsion")
    return SpaceTarget(curvature, torsion, torsion_weight)


def helix(radius: float, pitch: float) -> SpaceTarget:
    """A circular helix of ``radius`` r and ``pitch`` 2 pi c (rise per turn): constant
    kappa = r / (r**2 + c**2) and tau = c / (r**2 + c**2); a negative pitch is left-handed."""
    r = _validate.as_positive_float(radius, "radius")
    h = _finite(pitch, "pitch")
    c = h / (2.0 * math.pi)
    q = r * r + c * c
    return SpaceTarget(arc(q / r), polynomial([c / q], quantity="torsion"), note=f"helix radius={r:g} pitch={h:g}")


def planar() -> SpaceTarget:
    """Torsion zero everywhere, curvature free: keep (or make) a space curve planar."""
    return SpaceTarget(None, polynomial([0.0], quantity="torsion"), note="planar")


def log_aesthetic_space(alpha: float, beta: float, radius_start: float, radius_end: float,
                        torsion_radius_start: float, torsion_radius_end: float) -> SpaceTarget:
    """A log-aesthetic space curve (Yoshida, Fukuda and Saito): both the logarithmic curvature
    graph (slope ``alpha``) and the logarithmic torsion graph (slope ``beta``) are lines.

    rho**alpha and mu**beta are linear in s_bar, rho = 1 / kappa the radius of curvature and
    mu = 1 / tau the radius of torsion, from their start to their end values (see
    :func:`log_aesthetic`; radii positive, the torsion radii non-zero with one sign).
    """
    b = _finite(beta, "beta")
    curv = log_aesthetic(alpha, radius_start, radius_end)
    tors = Target("log_aesthetic", "torsion", np.array([b, float(torsion_radius_start), float(torsion_radius_end)]))
    return SpaceTarget(curv, tors, note=f"log_aesthetic_space alpha={curv.parameters[0]:g} beta={b:g}")
