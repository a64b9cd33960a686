"""Curvature display (paper §2.2): combs, radius plots, derivative vectors, distributions.

matplotlib is imported inside the functions (install ``fairspline[plot]``), so importing this
module costs nothing.  Functions that create a figure themselves build a
:class:`matplotlib.figure.Figure` without pyplot when asked to save, which works on any
backend, head-less included.

Conventions (SPEC.md §7), for a planar curve with unit normal n (the unit tangent turned
counter-clockwise) and signed curvature kappa:

- curvature comb: a line from R outward, away from the centre of curvature, length
  ``scale * |kappa|``; its tip is ``R - scale * kappa * n``;
- radius plot: a line from R inward, towards the centre, length ``radius_scale * |rho|`` with
  |rho| capped at the limit value; its tip is ``R + radius_scale * rho * n``; with
  ``radius_scale = 1`` the tips lie on the evolute;
- first-derivative display (Figs. 7-8): R' turned by 90 degrees to the outside (away from the
  centre of curvature, like the comb; to the right where kappa = 0), length ``scale * |R'|``.

For a space curve with the Frenet frame T, N (towards the centre of curvature), B = T x N,
unsigned curvature kappa and signed torsion tau (:func:`fairspline.space.space_profile`):

- curvature comb: from R outward along -N, length ``scale * kappa``;
- radius plot: from R inward along N, length ``radius_scale * rho`` (capped);
- torsion comb: from R along B, tip ``R + torsion_scale * tau * B`` (negative torsion points
  along -B); none where tau is undefined (kappa counts as zero), a cross marks the station;
- drawn in a 3D view and in the top (x, y), front (x, z) and side (y, z) projections.

All stations are equally spaced in arc length (:func:`fairspline.geometry.profile`).  Every
comb's automatic scale is set by the bulk of its values (:func:`auto_comb_scale`), and
tooth clipping (``clip``) is one rule for all of them.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate
from ._combscale import BULK_FACTOR, COMB_FRACTION, DEFAULT_CLIP, OUTLIER_FACTOR, auto_comb_scale  # noqa: F401 (public here too)
from .bspline import BSpline
from .errors import InvalidInputError, MissingDependencyError
from .geometry import ArcLength, cap_radius, curvature, default_radius_limit, profile, radius_of_curvature

__all__ = [
    "COMB_FRACTION",
    "DEFAULT_CLIP",
    "KNOT_DOTS_MAX",
    "SPACE_CLIP",
    "SYMLOG_FACTOR",
    "plot_curve",
    "plot_distribution",
    "figure_summary",
    "save_figure",
    "comb_segments",
    "display_radius_limit",
    "auto_comb_scale",
    "default_stations",
    "require_matplotlib",
    "repr_png",
]


# Colours: curve, curvature comb, radius plot, derivative, target, original (colour-blind safe).
_C_CURVE = "#222222"
_C_COMB = "#d55e00"
_C_RADIUS = "#0072b2"
_C_RADIUS_CAPPED = "#9cc3de"  # the radius plot's lines that reach the limit value, paler
_C_DERIV = "#009e73"
_C_TARGET = "#000000"
_C_ORIGINAL = "#999999"
_C_POINTS = "#cc79a7"

_COMBS = ("curvature", "radius", "both")

#: Radius plots cap |ρ| at this many times the median radius by default (see
#: :func:`display_radius_limit`).
DISPLAY_RADIUS_FACTOR = 3.0



#: Above this many knots a curve and its graphs mark only every k-th knot (the fewest k that
#: leaves at most this many dots, said in the legend): 200 dots on an outline of 200 points
#: cover the curve they mark.  ``knots="all"`` marks every one.
KNOT_DOTS_MAX = 100

#: Graph stations are refined (by bisection in the parameter) where neighbouring curvatures
#: differ by more than this in ``asinh(kappa / median|kappa|)`` (a tenth of the median
#: where kappa is small, ten per cent where it is large), at most :data:`_GRAPH_LEVELS` times
#: and up to :data:`_GRAPH_MAX_STATIONS` stations.
_GRAPH_STEP = 0.1
_GRAPH_LEVELS = 14
_GRAPH_MAX_STATIONS = 40_000
#: Stations per knot span added to the equal arc-length ones: a short end span (a hook) gets
#: its share however little of the arc length it holds.
_GRAPH_PER_SPAN = 8



def _mpl() -> Any:
    try:
        import matplotlib  # noqa: F401
    except ImportError as exc:  # pragma: no cover - matplotlib is in the test environment
        raise MissingDependencyError(
            "plotting must have matplotlib installed (pip install 'fairspline[plot]'); got ImportError"
        ) from exc
    import matplotlib.collections as mcoll

    return mcoll


def require_matplotlib() -> None:
    """Raise :class:`~fairspline.errors.MissingDependencyError` unless matplotlib (the
    ``fairspline[plot]`` extra) can be imported: a check before long work that ends in figures."""
    _mpl()


def _new_axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    _mpl()
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(7, 5), layout="constrained")
    return ax




def _scale(value: Any, name: str) -> float | None:
    return None if value is None else _validate.as_positive_float(value, name)


def _knots_option(knots: Any) -> bool | str:
    """``knots``: True (every knot, thinned above :data:`KNOT_DOTS_MAX`), "all" or False."""
    if isinstance(knots, str):
        return _validate.as_choice(knots, "knots", ("all",))
    return bool(knots)


def _knot_marks(n: int, knots: bool | str) -> tuple[np.ndarray, str]:
    """(indices of the knots to mark, the legend's words for them) among ``n`` knots: all of
    them up to :data:`KNOT_DOTS_MAX` (or with ``knots="all"``), else every k-th, the ends kept."""
    if knots == "all" or n <= KNOT_DOTS_MAX:
        return np.arange(n), ""
    step = -(-n // KNOT_DOTS_MAX)
    idx = np.arange(0, n, step)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx, f" (1 in {step} of {n})"


def comb_segments(points: np.ndarray, directions: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Line segments from each point along its direction, shape (m, 2, 2).

    Parameters
    ----------
    points, directions : ndarray, shape (m, 2)
    lengths : ndarray, shape (m,)
        Signed lengths; the tip of segment i is ``points[i] + lengths[i] * directions[i]``.

    Examples
    --------
    >>> comb_segments(np.array([[0.0, 0.0]]), np.array([[0.0, 1.0]]), np.array([2.0])).tolist()
    [[[0.0, 0.0], [0.0, 2.0]]]
    """
    tips = points + lengths[:, None] * directions
    return np.stack([points, tips], axis=1)


def default_stations(curve: BSpline) -> int:
    """Comb stations for a curve: 121, or 4 per segment plus one on longer curves, so that a
    real curve (an airfoil of 140 points) is not drawn with fewer stations than it has spans.

    Examples
    --------
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> default_stations(BSpline.uniform(np.random.default_rng(0).normal(size=(80, 2))))
    301
    """
    return max(121, 4 * _validate.check_curve(curve).n_segments + 1)


def display_radius_limit(curve: BSpline, *, factor: float = DISPLAY_RADIUS_FACTOR) -> float:
    """Default limit value for radius plots: ``min(default_radius_limit(curve), factor * median|ρ|)``.

    Near-straight stretches and inflections have huge radii; capping them at a few times the
    typical radius keeps the rest of the radius plot readable (the cap is shown in the legend).
    """
    prof = profile(_validate.check_curve(curve), 201)
    lim = prof.radius_limit
    free = np.abs(prof.radius[~prof.capped])
    if free.size:
        lim = min(lim, factor * float(np.median(free)))
    return max(lim, np.finfo(float).tiny)


def plot_curve(
    curve: BSpline,
    ax: Any = None,
    comb: str | None = "curvature",
    *,
    samples: int = 121,
    scale: float | None = None,
    radius_scale: float | None = None,
    radius_limit: float | None = None,
    clip: float | None = None,
    derivative: bool = False,
    derivative_scale: float | None = None,
    points: Any = None,
    gradients: Any = None,
    knots: bool | str = True,
    control_polygon: bool = False,
    original: BSpline | None = None,
    label: str | None = "curve",
    color: str = _C_CURVE,
    units: str = "units",
    legend: bool | str = True,
    title: str | None = None,
    torsion: bool = True,
    torsion_scale: float | None = None,
) -> Any:
    """Draw a planar or space curve with its curvature comb and/or radius plot (paper §2.2).

    A space curve (dimension 3, SPEC §7) is drawn in a 3D view and in its three orthographic
    projections (top x-y, front x-z, side y-z), each with the same combs: the curvature comb
    outward along the principal normal (−N, away from the centre of curvature), the radius plot
    inward (+N), and the torsion comb along the binormal B, ``torsion_scale * tau`` long with
    its sign (negative torsion points along −B).  Stations where the torsion is undefined
    (kappa counts as zero, :func:`fairspline.space.torsion`) have no torsion line and are
    marked with a cross.  Teeth longer than :data:`SPACE_CLIP` times the automatic length
    are clipped by default (pale, counted in the legend).

    Parameters
    ----------
    curve : BSpline
        A planar or space curve.
    ax : matplotlib.axes.Axes, optional
        Axes to draw in; a new figure when omitted.  For a space curve: a Figure or SubFigure
        (the 3D view and the three projections are laid out in it, with one legend below), or a
        3D Axes (``projection="3d"``: the 3D view only).
    comb : {"curvature", "radius", "both", None}, default "curvature"
        Curvature comb (lines outward, length proportional to |kappa|), radius plot (lines
        inward, length proportional to |rho| capped at ``radius_limit``), both, or none.
    samples : int, default 121
        Number of stations, equally spaced in arc length, ends included.
    scale, radius_scale, derivative_scale : float, optional
        Drawn length per unit of |kappa|, |rho| and |R'|.  Default: the longest line is
        :data:`COMB_FRACTION` of the curve's size (the scale used is shown in the legend).
    radius_limit : float, optional
        The limit value of the radius plot; default :func:`display_radius_limit` (at most
        :func:`~fairspline.geometry.default_radius_limit`).
    clip : float, optional
        Tooth clipping: comb and radius lines longer than ``clip`` times the automatic length
        (:data:`COMB_FRACTION` of the curve's size) are drawn at that length, paler, and the
        legend says how many.  Default: none clipped for a planar curve (a spike's lines may
        leave the view), :data:`SPACE_CLIP` for a space curve.
    derivative : bool, default False
        Draw the first-derivative vectors turned by 90 degrees outward, length proportional to |R'|
        (Figs. 7-8): where a given gradient is matched exactly the line is perpendicular to it.
    points : array_like, shape (m, 2), optional
        Given points, drawn as open circles.
    gradients : dict {index: (dx, dy)} or sequence with None entries, optional
        Given gradients at ``points``, drawn as arrows from the points with length
        ``derivative_scale * |d|`` (the same scale as the derivative display).
    knots : bool or "all", default True
        Mark the geometric knot positions R(t_i) with dots; above :data:`KNOT_DOTS_MAX` knots
        only every k-th (the legend says which), unless ``knots="all"``.
    control_polygon : bool, default False
        Draw the control polygon.
    original : BSpline, optional
        The curve before modification, drawn dashed in grey (and kept in view).
    label, color : the curve's legend label and colour.
    units : str, default "units"
        Length unit for the axis labels.
    legend : bool or "below", default True
        Show a legend inside the axes (True), below them ("below"), or none.
    title : str, optional
    torsion : bool, default True
        Space curves: draw the torsion comb.
    torsion_scale : float, optional
        Space curves: drawn length per unit of tau (default automatic, like ``scale``).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn in; for a space curve the 3D view (the projections are the other axes of
        its figure).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from matplotlib.figure import Figure
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> c = BSpline.uniform(np.array([[0, 0], [1, 2], [3, 3], [5, 3], [7, 2], [8, 0], [9, -1.0]]))
    >>> ax = plot_curve(c, Figure().subplots(), comb="both", derivative=True)
    >>> ax.get_aspect()
    1.0
    """
    curve = _validate.check_curve(curve)  # planar or space (a BSpline has dimension 2 or 3)
    knots = _knots_option(knots)
    if comb is not None:
        comb = _validate.as_choice(comb, "comb", _COMBS)
    samples = _validate.as_samples(samples)
    scale = _scale(scale, "scale")
    radius_scale = _scale(radius_scale, "radius_scale")
    clip = _scale(clip, "clip")
    derivative_scale = _scale(derivative_scale, "derivative_scale")
    if curve.dimension == 3:
        if derivative:
            raise InvalidInputError("derivative must be False for a space curve (R' turned by 90 degrees is planar); "
                                    "got True")
        if gradients is not None:
            raise InvalidInputError("gradients must be None for a space curve (drawn for planar curves only); "
                                    f"got {type(gradients).__name__}")
        return _plot_space_curve(curve, ax, comb, samples=samples, scale=scale, radius_scale=radius_scale,
                                 radius_limit=radius_limit, clip=clip, torsion=bool(torsion),
                                 torsion_scale=_scale(torsion_scale, "torsion_scale"), points=points, knots=knots,
                                 original=original, control_polygon=control_polygon, label=label, color=color, units=units,
                                 legend=legend, title=title)
    pts_given = None if points is None else _validate.as_points(points, "points", dims=(2,))
    grads = _gradient_items(gradients, pts_given)
    mcoll = _mpl()
    ax = _new_axes(ax)
    # what the axes already show stays in view (several curves drawn on one axes)
    previous = np.array(ax.dataLim.get_points()) if ax.has_data() else None

    if radius_limit is None and comb in ("radius", "both"):
        radius_limit = display_radius_limit(curve)
    prof = profile(curve, samples, radius_limit=radius_limit)
    dense = curve.evaluate(np.linspace(*curve.domain, _drawing_points(curve, samples)))
    size = max(float(np.hypot.reduce(dense.max(axis=0) - dense.min(axis=0))), np.finfo(float).tiny)
    view = [dense]  # what the axes limits must hold
    # the layers, drawn in this order (it is the legend's order)
    if original is not None:
        view.append(_draw_original(ax, original, samples))
    if control_polygon:
        _draw_control_polygon(ax, curve)
    if comb in ("curvature", "both"):
        view.append(_draw_comb(ax, mcoll, prof, size, scale, clip))
    if comb in ("radius", "both"):
        view.append(_draw_radius_plot(ax, mcoll, prof, size, radius_scale, clip))
    dsc = _derivative_scale(prof, grads, size, derivative_scale)
    if derivative:
        view.append(_draw_derivative(ax, mcoll, prof, dsc))
    ax.plot(dense[:, 0], dense[:, 1], color=color, lw=1.8, label=label, zorder=3)
    if knots:
        idx, note = _knot_marks(len(prof.knot_points), knots)
        kp = prof.knot_points[idx]
        ax.plot(kp[:, 0], kp[:, 1], "o", color=color, ms=3.5, zorder=4, label=f"knots R(tᵢ){note}")
    if pts_given is not None:
        ax.plot(pts_given[:, 0], pts_given[:, 1], "o", mfc="none", mec=_C_POINTS, mew=1.5, ms=8, zorder=5, label="given points")
        view.append(pts_given)
    if grads and pts_given is not None:  # gradients always come with points (_gradient_items)
        view.append(_draw_gradients(ax, pts_given, grads, dsc))
    if previous is not None and np.all(np.isfinite(previous)):
        view.append(previous)
    _fit_view(ax, view)
    _label_axes(ax, units, title, legend)
    return ax


def _draw_original(ax: Any, original: BSpline, samples: int) -> np.ndarray:
    """The curve before modification, dashed grey; returns its drawn points (kept in view)."""
    op = _validate.check_curve(original, "original").evaluate(np.linspace(*original.domain, _drawing_points(original, samples)))
    ax.plot(op[:, 0], op[:, 1], color=_C_ORIGINAL, lw=1.2, ls="--", label="original curve", zorder=2)
    return op


def _draw_control_polygon(ax: Any, curve: BSpline) -> None:
    cp = curve.control_points
    ax.plot(cp[:, 0], cp[:, 1], "--", color="#bbbbbb", lw=0.8, marker="s", ms=3, label="control polygon", zorder=1)


def _in_view(seg: np.ndarray, length: np.ndarray, size: float, clip: float | None) -> np.ndarray:
    """The tips of the comb or radius lines that set the view: not those of a spike beyond the
    automatic length (or beyond the clipped length, which is drawn in full)."""
    return seg[np.abs(length) <= 1.05 * COMB_FRACTION * size * max(1.0, clip or 1.0), 1]


def _draw_comb(ax: Any, mcoll: Any, prof: Any, size: float, scale: float | None, clip: float | None) -> np.ndarray:
    """The curvature comb: lines outward, ``scale * |kappa|`` long; clipped lines paler.  Returns
    the tips that set the view."""
    sc, length, cut = _tooth_lengths(-prof.kappa, size, scale, clip)
    seg = comb_segments(prof.points, prof.normals, length)
    ax.add_collection(mcoll.LineCollection(seg[~cut], colors=_C_COMB, linewidths=0.7, alpha=0.8, zorder=2))
    tips = seg[:, 1].copy()
    tips[cut] = np.nan  # the outline follows the true curvature only
    ax.plot(tips[:, 0], tips[:, 1], color=_C_COMB, lw=1.0, zorder=2, label=f"curvature comb (outward, {sc:.3g} × κ)")
    if cut.any():
        ax.add_collection(mcoll.LineCollection(seg[cut], colors=_C_COMB, linewidths=0.7, alpha=0.3, zorder=2,
                                               label=f"{_lines(cut, 'comb')} clipped at {clip:g} × the automatic length"))
    return _in_view(seg, length, size, clip)


def _draw_radius_plot(ax: Any, mcoll: Any, prof: Any, size: float, radius_scale: float | None,
                      clip: float | None) -> np.ndarray:
    """The radius plot: lines inward, ``radius_scale * |rho|`` long; capped and clipped lines
    paler.  Returns the tips that set the view."""
    r, capped = _capped_inward(prof.radius, prof.capped)
    rsc, length, cut = _tooth_lengths(r, size, radius_scale, clip)
    capped = capped | cut  # a clipped radius line is drawn pale, like a capped one
    seg = comb_segments(prof.points, prof.normals, length)
    ax.add_collection(mcoll.LineCollection(seg[~capped], colors=_C_RADIUS, linewidths=0.7, alpha=0.7, zorder=2))
    tips = seg[:, 1].copy()
    tips[capped] = np.nan  # the outline follows the true radius only
    ax.plot(tips[:, 0], tips[:, 1], color=_C_RADIUS, lw=1.0, zorder=2,
            label=f"radius plot (inward, {rsc:.3g} × ρ)")
    if capped.any():
        ax.add_collection(mcoll.LineCollection(seg[capped], colors=_C_RADIUS_CAPPED, linewidths=0.7, zorder=2,
                                               label=f"radius capped at the limit |ρ| = {prof.radius_limit:.3g}"
                                               + (f" or clipped at {clip:g} × the automatic length" if cut.any() else "")))
    return _in_view(seg, length, size, clip)


def _derivative_scale(prof: Any, grads: list[tuple[int, np.ndarray]], size: float, given: float | None) -> float:
    """Drawn length per unit of |R'| and of the given gradients (one scale for both)."""
    if given is not None:
        return given
    peak = max([float(prof.speed.max())] + [float(np.linalg.norm(g)) for _, g in grads])
    return COMB_FRACTION * size / peak if peak > 0 else 1.0


def _draw_derivative(ax: Any, mcoll: Any, prof: Any, dsc: float) -> np.ndarray:
    """R' turned by 90 degrees outward (Figs. 7-8), ``dsc * |R'|`` long; returns the tips."""
    d1 = prof.tangents * prof.speed[:, None]
    # R' turned +90 degrees is kappa's side (the centre); outward is the other side
    side = np.where(prof.kappa > 0, -1.0, 1.0) * np.where(prof.kappa == 0, -1.0, 1.0)
    rot = side[:, None] * np.c_[-d1[:, 1], d1[:, 0]]
    seg = comb_segments(prof.points, rot, np.full(len(prof.points), dsc))
    ax.add_collection(mcoll.LineCollection(seg, colors=_C_DERIV, linewidths=0.8, alpha=0.9, zorder=2))
    ax.plot(seg[:, 1, 0], seg[:, 1, 1], color=_C_DERIV, lw=1.0, zorder=2, label=f"R′ turned 90° outward ({dsc:.3g} × |R′|)")
    return seg[:, 1]


def _draw_gradients(ax: Any, points: np.ndarray, grads: list[tuple[int, np.ndarray]], dsc: float) -> np.ndarray:
    """The given gradients as arrows from their points, ``dsc * |d|`` long; returns the arrow tips."""
    idx = np.array([i for i, _ in grads])
    vec = np.array([g for _, g in grads]) * dsc
    base = points[idx]
    ax.quiver(base[:, 0], base[:, 1], vec[:, 0], vec[:, 1], angles="xy", scale_units="xy", scale=1, color=_C_POINTS,
              width=0.004, zorder=6, label=f"given gradients ({dsc:.3g} × |d|)")
    return base + vec


def _fit_view(ax: Any, view: list[np.ndarray]) -> None:
    """Limits holding every point of ``view`` (plus 4 %), at equal aspect."""
    box = np.concatenate(view)
    box = box[np.all(np.isfinite(box), axis=1)]  # a cusp (R' = 0) has no comb line
    lo, hi = box.min(axis=0), box.max(axis=0)
    pad = 0.04 * max(float(np.max(hi - lo)), np.finfo(float).tiny)
    # replace the data limits (outlying comb lines would widen them) by the box to show
    ax.ignore_existing_data_limits = True
    ax.update_datalim(np.array([lo - pad, hi + pad]))
    ax.margins(0.0)
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")


def _label_axes(ax: Any, units: str, title: str | None, legend: bool | str) -> None:
    ax.set_xlabel(f"x{_in(units)}")
    ax.set_ylabel(f"y{_in(units)}")
    ax.grid(True, lw=0.3, alpha=0.5)
    if title:
        ax.set_title(title)
    if legend == "below":
        # two columns: a legend wider than the axes would make the layout shrink the axes
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize="small", frameon=False)
    elif legend:
        ax.legend(loc="best", fontsize="small", framealpha=0.85)


def _tooth_lengths(values: np.ndarray, size: float, scale: float | None,
                   clip: float | None) -> tuple[float, np.ndarray, np.ndarray]:
    """(scale, signed tooth lengths, mask of the clipped teeth) of a comb of ``values``: the
    given scale or the robust automatic one (:func:`auto_comb_scale`), then tooth clipping
    (:func:`_clipped`).  Every comb uses it: the planar curvature comb and radius plot, and a
    space curve's curvature, radius and torsion combs.  NaN values (torsion where it is
    undefined) give NaN lengths and are never clipped."""
    values = np.asarray(values, dtype=float)
    sc = scale if scale is not None else auto_comb_scale(values, size)
    length, cut = _clipped(sc * values, clip, size)
    return sc, length, cut


def _clipped(lengths: np.ndarray, clip: float | None, size: float) -> tuple[np.ndarray, np.ndarray]:
    """Signed line lengths with those beyond ``clip * COMB_FRACTION * size`` cut to it, and the
    mask of the cut ones (none without ``clip``)."""
    lengths = np.asarray(lengths, dtype=float)
    if clip is None:
        return lengths, np.zeros(lengths.shape, dtype=bool)
    cap = clip * COMB_FRACTION * size
    cut = np.abs(lengths) > cap
    return np.where(cut, np.sign(lengths) * cap, lengths), cut


def _in(units: str) -> str:
    """" [mm]" for an axis label; nothing when the unit is empty."""
    return f" [{units}]" if units else ""


def _capped_inward(radius: np.ndarray, capped: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Radii for the radius plot and the mask of capped stations.

    At a capped station |kappa| is tiny and its sign is no guide (natural ends give kappa =
    -7e-18 as readily as +7e-18), so a capped line is drawn to the side of the nearest
    uncapped station: inward like its neighbours, never flipping outward at an end.
    """
    r = np.asarray(radius, dtype=float).copy()
    capped = np.asarray(capped, dtype=bool)
    if capped.any() and not capped.all():
        idx = np.arange(r.size)
        free = idx[~capped]
        nearest = free[np.abs(idx[capped, None] - free[None, :]).argmin(axis=1)]
        r[capped] = np.abs(r[capped]) * np.where(r[nearest] < 0, -1.0, 1.0)
    return r, capped


def _drawing_points(curve: BSpline, samples: int) -> int:
    """Parameters at which the curve line is drawn: 16 per segment, at least 600 (and 4 per
    comb station), at most 200 000."""
    return int(min(max(600, 4 * samples, 16 * curve.n_segments), 200_000))


def _gradient_items(gradients: Any, points: np.ndarray | None) -> list[tuple[int, np.ndarray]]:
    if gradients is None:
        return []
    if points is None:
        raise InvalidInputError("gradients must come with points (the points they belong to); got points=None")
    items = gradients.items() if isinstance(gradients, dict) else enumerate(gradients)
    out = []
    m = len(points)
    for i, g in items:
        if g is None:
            continue
        i = _validate.as_int(i, "gradient index", minimum=-m, maximum=m - 1) % m
        out.append((i, _validate.as_vector(g, f"gradients[{i}]", dim=2)))
    return out


@dataclass(frozen=True)
class _Graph:
    """The stations of a distribution graph: parameter, arc length, normalized arc length,
    the value drawn (kappa, or the radius capped at ``limit``), the knots' parameters and arc
    lengths."""

    t: np.ndarray
    s: np.ndarray
    s_bar: np.ndarray
    value: np.ndarray
    knot_t: np.ndarray
    knot_s: np.ndarray


def _graph_stations(curve: BSpline, samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, Any]:
    """(t, s, kappa, arc-length table) of a distribution graph's stations: ``samples`` equally
    spaced in arc length, :data:`_GRAPH_PER_SPAN` per knot span, then bisection in t wherever
    neighbouring curvatures differ by more than :data:`_GRAPH_STEP` in
    ``asinh(kappa / median|kappa|)``: dense where |dkappa/ds| is large (a leading edge, a hook
    in a short end span that equal arc-length stations step over), sparse elsewhere."""
    arc = ArcLength(curve)
    L = arc.total
    a, b = curve.domain
    t_eq = np.asarray(arc.t(np.linspace(0.0, L, samples)), dtype=float)
    br = np.asarray(curve.breakpoints, dtype=float)
    parts = [t_eq, br]
    per = int(min(_GRAPH_PER_SPAN, _GRAPH_MAX_STATIONS // (4 * max(len(br) - 1, 1))))
    if per > 1:
        f = np.linspace(0.0, 1.0, per + 1)[1:-1]
        parts.append((br[:-1, None] + f[None, :] * np.diff(br)[:, None]).ravel())
    t = np.unique(np.clip(np.concatenate(parts), a, b))
    k = np.asarray(curvature(curve, t), dtype=float)
    fin = np.abs(k[np.isfinite(k)])
    ref = float(np.median(fin)) if fin.size else 0.0
    if not ref > 0:
        ref = float(fin.max()) if fin.size and fin.max() > 0 else 1.0
    for _ in range(_GRAPH_LEVELS):
        with np.errstate(invalid="ignore"):
            jump = np.abs(np.diff(np.arcsinh(k / ref)))
        bad = (jump > _GRAPH_STEP) & (np.diff(t) > 1e-12 * (b - a))
        room = _GRAPH_MAX_STATIONS - len(t)
        if not bad.any() or room <= 0:
            break
        where = np.flatnonzero(bad)
        if where.size > room:  # the largest jumps first
            where = np.sort(where[np.argsort(jump[where])[::-1][:room]])
        tm = 0.5 * (t[where] + t[where + 1])
        km = np.asarray(curvature(curve, tm), dtype=float)
        t = np.insert(t, where + 1, tm)
        k = np.insert(k, where + 1, km)
    sv = np.asarray(arc.s(t), dtype=float)
    sv[0], sv[-1] = 0.0, L
    return t, sv, k, arc


def _values(curve: BSpline, kind: str, samples: int, limit: float) -> _Graph:
    t, s, k, arc = _graph_stations(curve, samples)
    L = arc.total
    knot_t = np.asarray(curve.breakpoints, dtype=float)
    knot_s = np.asarray(arc.s(knot_t), dtype=float)
    knot_s[0], knot_s[-1] = 0.0, L
    s_bar = s / L if L > 0 else s
    if kind == "curvature":
        return _Graph(t, s, s_bar, k, knot_t, knot_s)
    # capped stations keep the sign of their uncapped neighbours: no jump from -limit to +limit
    # at a natural end where kappa = 0 has come out as +4e-18
    r = cap_radius(k, limit)
    return _Graph(t, s, s_bar, _capped_inward(r, np.abs(k) * limit <= 1.0)[0], knot_t, knot_s)


def _target_values(target: Any, kind: str, s_bar: np.ndarray, limit: float) -> np.ndarray:
    if kind == "curvature":
        fn = getattr(target, "curvature", None)
        if callable(fn):
            return np.asarray(fn(s_bar), dtype=float)
        r = np.asarray(target.radius(s_bar), dtype=float)
        with np.errstate(divide="ignore"):
            return np.where(r == 0, np.nan, 1.0 / r)
    fn = getattr(target, "radius", None)
    if not callable(fn):
        raise InvalidInputError(f"target must have .radius(s) and .curvature(s); got {type(target).__name__}")
    r = np.asarray(fn(s_bar), dtype=float)
    return np.clip(r, -limit, limit)


def _draw_graph(a: Any, curve: BSpline, k: str, samples: int, limit: float, target: Any, original: BSpline | None,
                knots: bool | str, label: str | None, units: str) -> tuple[list[Any], list[np.ndarray], list[tuple]]:
    """One curvature or radius graph against arc length on ``a`` (planar or space curve): the
    curve's, the original's (dashed), the target's (dotted), the knot values.  Returns the
    legend handles, the values the y range is fitted to (the curve judged and its target, not
    the original: a noisy scan's spikes would flatten the faired curve) and the drawn lines
    (s, values, colour, name) whose values beyond the range are marked at the axis edge."""
    colour = _C_COMB if k == "curvature" else _C_RADIUS
    sym = "κ" if k == "curvature" else "ρ"
    unit = (f"1/{units}" if units else "1/length") if k == "curvature" else units
    g = _values(curve, k, samples, limit)
    s, v = g.s, g.value
    data = [v]
    name = label or ("curvature κ" if k == "curvature" else "radius of curvature ρ")
    handles = a.plot(s, v, color=colour, lw=1.8, label=name)
    lines = [(s, v, colour, sym)]
    if original is not None:
        go = _values(original, k, samples, limit)
        handles += a.plot(go.s, go.value, "--", color=colour, lw=1.0, alpha=0.6, label=f"original {sym}")
        lines.append((go.s, go.value, colour, f"original {sym}"))
    if k == "radius" and any(np.any(np.abs(ln[1]) >= limit) for ln in lines):
        # the plateaus at ±limit, in the legend with the value the radius plot's legend gives
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], color=colour, lw=0.0, marker="_", ms=12, mew=2.5,
                              label=f"ρ capped at the limit |ρ| = {limit:.3g}"))
    if target is not None:
        tv = _target_values(target, k, g.s_bar, limit)
        handles += a.plot(s, tv, ":", color=_C_TARGET, lw=1.8, label=f"target {sym}")
        data.append(tv)
    if knots:
        idx, note = _knot_marks(len(g.knot_t), knots)
        kt, ks = g.knot_t[idx], g.knot_s[idx]
        kv = curvature(curve, kt) if k == "curvature" else radius_of_curvature(curve, kt, limit=limit)
        if k == "radius":  # a capped knot value takes the side of the graph next to it
            at = np.searchsorted(s, ks).clip(0, len(s) - 1)
            kv = np.where(np.abs(kv) >= limit, np.abs(kv) * np.where(v[at] < 0, -1.0, 1.0), kv)
        handles += a.plot(ks, kv, "o", color=colour, ms=3.5, label=f"{sym} at knots{note}")
    a.set_ylabel(f"{'curvature' if k == 'curvature' else 'radius of curvature'} {sym}{_in(unit)}", color=colour)
    a.tick_params(axis="y", colors=colour)
    return handles, data, lines


def _mark_beyond(ax: Any, lines: list[tuple]) -> list[Any]:
    """Small triangles at the top (▲) and bottom (▼) edge of ``ax`` where a drawn line leaves
    the y range, one per run of stations beyond it, at the run's extreme; returns their legend
    handles."""
    lo, hi = ax.get_ylim()
    trans = ax.get_xaxis_transform()  # x in data, y in axes fraction
    handles = []
    for s, v, colour, name in lines:
        s, v = np.asarray(s, dtype=float), np.asarray(v, dtype=float)
        xs: list[float] = []
        ys: list[float] = []
        for side, beyond in ((1.0, v > hi), (0.0, v < lo)):
            if not beyond.any():
                continue
            edges = np.flatnonzero(np.diff(np.r_[0, beyond.astype(int), 0]))
            for i, j in zip(edges[::2], edges[1::2]):
                run = np.arange(i, j)
                at = run[np.argmax(v[run])] if side else run[np.argmin(v[run])]
                xs.append(float(s[at]))
                ys.append(side)
        if not xs:
            continue
        xs_a, ys_a = np.array(xs), np.array(ys)
        for side, marker in ((1.0, "^"), (0.0, "v")):
            m = ys_a == side
            if m.any():
                h = ax.plot(xs_a[m], ys_a[m], ls="none", marker=marker, ms=5, color=colour, mec="white", mew=0.4,
                            transform=trans, clip_on=False, zorder=6,
                            label=f"{name} beyond the axis ({int(m.sum())} × {'▲' if side else '▼'})")
                handles += h
    return handles


def _robust_ylim(ax: Any, arrays: list[np.ndarray], *, robust: bool) -> None:
    """Fit the y range to the data.  With ``robust`` (radius graphs) the range is the 5-95 %
    quantile range widened by 25 %, unless the full range is not much wider: inflections and
    natural ends send the radius towards the limit and would flatten everything else."""
    v = np.concatenate([np.asarray(a, dtype=float).ravel() for a in arrays])
    v = v[np.isfinite(v)]
    if v.size == 0:
        return
    lo, hi = float(v.min()), float(v.max())
    if robust:
        qlo, qhi = (float(x) for x in np.quantile(v, [0.05, 0.95]))
        span = max(qhi - qlo, 1e-12 * max(abs(qhi), 1.0))
        if hi - lo > 2.0 * span:
            lo, hi = max(lo, qlo - 0.25 * span), min(hi, qhi + 0.25 * span)
    pad = 0.06 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.1
    ax.set_ylim(lo - pad, hi + pad)


def plot_distribution(
    curve: BSpline,
    kind: str = "curvature",
    target: Any = None,
    original: BSpline | None = None,
    ax: Any = None,
    *,
    samples: int = 301,
    radius_limit: float | None = None,
    knots: bool | str = True,
    units: str = "units",
    label: str | None = None,
    legend: bool = True,
    title: str | None = None,
    kappa_scale: str = "auto",
) -> Any:
    """Curvature and/or radius of curvature against the perimeter (Figs. 1b, 9c, 9d, 14).

    A curvature graph (``kind="curvature"``) whose peak is :data:`SYMLOG_FACTOR` times its
    median or more (an airfoil's leading edge) gets a symmetric-log axis, linear up to the
    power of ten at or above 3 times the median (``kappa_scale`` chooses); a radius graph's
    range is fitted to its bulk.

    The y range is fitted to the curve judged (and its target), not to ``original``: after
    fairing a noisy scan the original's spikes would flatten the faired graph.  The original
    is drawn and may leave the range; wherever a line leaves it, a small triangle at the top
    (▲) or bottom (▼) edge marks it (one per run of stations, counted in the legend).

    The stations are the ``samples`` equally spaced in arc length, plus a few per knot span,
    refined by bisection where the curvature changes fast (a leading edge, a hook in a short
    end span between two equal arc-length stations): the graph shows what they would step over.

    For a space curve (SPEC §7) two graphs are stacked on one arc length: the curvature (or
    radius, or both) above, the torsion tau(s) below, with its sign, a gap and a cross at each
    station where it is undefined (kappa counts as zero); the torsion graph follows the same
    symmetric-log rule.

    Parameters
    ----------
    curve : BSpline
        A planar or space curve.
    kind : {"curvature", "radius", "both"}, default "curvature"
        "both" draws curvature on ``ax`` and the radius on a twin y axis (right).
    target : fairspline.targets.Target or SpaceTarget, optional
        Drawn dotted: ``target.radius(s̄)`` / ``target.curvature(s̄)`` against s = s̄ L; on a
        space curve also ``target.torsion(s̄)`` in the torsion graph, when the target has a
        torsion part (a torsion target, a space target with one).
    original : BSpline, optional
        The curve before modification, drawn thin and dashed against its own perimeter.
    ax : matplotlib.axes.Axes, optional
        For a space curve: a Figure or SubFigure (the two graphs are laid out in it), or a
        pair of Axes (curvature, torsion).
    samples : int, default 301
        Stations equally spaced in arc length.
    radius_limit : float, optional
        The radius cap; default that of ``curve`` (:func:`~fairspline.geometry.default_radius_limit`;
        :func:`figure_summary` passes the radius plot's own, :func:`display_radius_limit`).
        Capped stations are drawn at ±limit, the legend gives it; the y range is fitted to the rest.
    knots : bool or "all", default True
        Mark the values at the knots with dots (the paper's "point marks"); above
        :data:`KNOT_DOTS_MAX` knots every k-th (said in the legend), unless ``knots="all"``.
    units, label, legend, title : labelling.
    kappa_scale : {"auto", "linear", "symlog"}, default "auto"
        The curvature axis: "auto" is symmetric-log for a spike in a curvature graph alone
        (:data:`SYMLOG_FACTOR`), linear otherwise; "symlog" forces the symmetric-log axis
        (also beside the radius in "both"), "linear" a linear one.

    Returns
    -------
    matplotlib.axes.Axes
        The axes holding the curvature graph (for "both", the radius graph is on its twin; for
        a space curve the torsion graph is the other axes of its figure).

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from matplotlib.figure import Figure
    >>> import numpy as np
    >>> from fairspline import BSpline
    >>> c = BSpline.uniform(np.array([[0, 0], [1, 2], [3, 3], [5, 3], [7, 2], [8, 0], [9, -1.0]]))
    >>> ax = plot_distribution(c, "both", ax=Figure().subplots())
    >>> ax.get_xlabel()
    'arc length s [units]'
    """
    curve = _validate.check_curve(curve)
    kind = _validate.as_choice(kind, "kind", ("curvature", "radius", "both"))
    kappa_scale = _validate.as_choice(kappa_scale, "kappa_scale", _KAPPA_SCALES)
    knots = _knots_option(knots)
    samples = _validate.as_samples(samples)
    if original is not None:
        _validate.check_curve(original, "original")
    _mpl()
    limit = default_radius_limit(curve) if radius_limit is None else _validate.as_positive_float(radius_limit, "radius_limit")
    if curve.dimension == 3:
        return _space_distribution(curve, kind, target, original, ax, samples=samples, limit=limit, knots=knots,
                                   units=units, label=label, legend=legend, title=title, kappa_scale=kappa_scale)
    ax = _new_axes(ax)
    kinds = ["curvature", "radius"] if kind == "both" else [kind]
    axes = [ax] if kind != "both" else [ax, ax.twinx()]
    handles = []
    for k, a in zip(kinds, axes):
        h, data, lines = _draw_graph(a, curve, k, samples, limit, target, original, knots, label, units)
        handles += h
        _graph_range(a, data, robust=(k == "radius"), spiky=_kappa_axis(k, kind, kappa_scale))
        handles += _mark_beyond(a, lines)
    ax.axhline(0.0, color="#cccccc", lw=0.6, zorder=0)
    ax.set_xlabel(f"arc length s{_in(units)}")
    ax.set_xlim(0.0, max(ArcLength(curve).total, ArcLength(original).total if original is not None else 0.0))
    ax.grid(True, lw=0.3, alpha=0.5)
    if title:
        ax.set_title(title)
    if legend and kind == "both":
        # "best" placement cannot see the lines of the other y axis: put the legend below
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  ncol=min(4 if len(handles) <= 4 else 2, len(handles)), fontsize="small", frameon=False)
    elif legend:
        ax.legend(handles=handles, loc="best", fontsize="small", framealpha=0.85)
    return ax


# ---------------------------------------------------------------------------- space curves (SPEC §7)
#: Tooth clipping of a space curve's combs by default: a 3D view cannot let a spike's teeth run
#: out of its box as a planar view does, so teeth longer than this many times the automatic
#: length are drawn at that length, pale, and counted in the legend (``clip`` overrides it).
SPACE_CLIP = 1.5

#: A curvature or torsion graph whose peak is this many times its median |value| or more gets a
#: symmetric-log axis, linear up to a power of ten near the median (``_symlog_threshold``).
SYMLOG_FACTOR = 20.0

_C_TORSION = "#009e73"
_C_UNDEFINED = "#7f7f7f"

#: The three orthographic projections: the coordinates each keeps, and its title.
_PROJECTIONS = ((0, 1, "top view (x, y)"), (0, 2, "front view (x, z)"), (1, 2, "side view (y, z)"))


@dataclass(frozen=True)
class _Teeth:
    """One comb of a space curve: its segments (m, 2, 3), NaN where a station has no tooth,
    the mask of the pale ones (clipped, or a capped radius), colours and legend labels."""

    seg: np.ndarray
    pale: np.ndarray
    colour: str
    pale_colour: str
    label: str
    pale_label: str
    alpha: float
    pale_alpha: float
    in_view: np.ndarray


def _space_combs(prof: Any, size: float, comb: str | None, torsion: bool, scale: float | None,
                 radius_scale: float | None, torsion_scale: float | None, clip: float) -> list[_Teeth]:
    """The combs of a space curve, in 3D: the curvature comb outward (along −N, away from the
    centre of curvature, as in the plane), the radius plot inward (along N; with
    ``radius_scale = 1`` the tips are the centres of curvature), the torsion comb along the
    binormal B, ``scale * tau`` long with its sign (negative torsion points along −B)."""
    out = []
    clipped = f" clipped at {clip:g} × the automatic length"
    if comb in ("curvature", "both"):
        sc, length, cut = _tooth_lengths(prof.kappa, size, scale, clip)
        seg = comb_segments(prof.points, -prof.normals, length)
        out.append(_Teeth(seg, cut, _C_COMB, _C_COMB, f"curvature comb (outward, −N, {sc:.3g} × κ)",
                          f"{_lines(cut, 'curvature')}{clipped}", 0.8, 0.3, _in_view(seg, length, size, clip)))
    if comb in ("radius", "both"):
        capped = ~(prof.radius < prof.radius_limit)
        rsc, length, cut = _tooth_lengths(prof.radius, size, radius_scale, clip)
        seg = comb_segments(prof.points, prof.normals, length)
        out.append(_Teeth(seg, capped | cut, _C_RADIUS, _C_RADIUS_CAPPED, f"radius plot (inward, N, {rsc:.3g} × ρ)",
                          f"radius capped at the limit ρ = {prof.radius_limit:.3g}" + (f" or{clipped}" if cut.any() else ""),
                          0.7, 1.0, _in_view(seg, length, size, clip)))
    if torsion:
        tsc, length, cut = _tooth_lengths(prof.tau, size, torsion_scale, clip)
        seg = comb_segments(prof.points, prof.binormals, length)  # NaN where tau is undefined
        out.append(_Teeth(seg, cut, _C_TORSION, _C_TORSION, f"torsion comb (±B, {tsc:.3g} × τ)",
                          f"{_lines(cut, 'torsion')}{clipped}", 0.8, 0.3, _in_view(seg, length, size, clip)))
    return out


def _lines(mask: np.ndarray, what: str) -> str:
    """"1 torsion line", "3 torsion lines"."""
    n = int(np.count_nonzero(mask))
    return f"{n} {what} line{'' if n == 1 else 's'}"


def _collection(seg: np.ndarray, **kw: Any) -> Any:
    """A LineCollection of planar segments, a Line3DCollection of space ones."""
    mcoll = _mpl()
    if seg.shape[-1] == 3:
        from mpl_toolkits.mplot3d.art3d import Line3DCollection  # type: ignore[import-untyped]

        return Line3DCollection(seg, **kw)
    return mcoll.LineCollection(seg, **kw)


def _add(ax: Any, coll: Any) -> None:
    if getattr(ax, "name", "") == "3d":
        ax.add_collection3d(coll, autolim=False)
    else:
        ax.add_collection(coll, autolim=False)


def _draw_teeth(ax: Any, teeth: _Teeth, dims: list[int]) -> None:
    """A comb on ``ax``, in the coordinates ``dims`` (all three: the 3D view; two: a
    projection): full teeth, the joined tips, the pale teeth."""
    has = np.all(np.isfinite(teeth.seg), axis=(1, 2))
    full = has & ~teeth.pale
    seg = teeth.seg[..., dims]
    _add(ax, _collection(seg[full], colors=teeth.colour, linewidths=0.7, alpha=teeth.alpha, zorder=2))
    tips = seg[:, 1].copy()
    tips[~full] = np.nan  # the outline joins the true teeth only
    ax.plot(*tips.T, color=teeth.colour, lw=1.0, zorder=2, label=teeth.label)
    if (has & teeth.pale).any():
        _add(ax, _collection(seg[has & teeth.pale], colors=teeth.pale_colour, linewidths=0.7, alpha=teeth.pale_alpha,
                             zorder=2, label=teeth.pale_label))


def _space_axes(ax: Any) -> tuple[Any, list[Any], Any]:
    """(3D view, projections, figure for the shared legend) for a space curve's figure."""
    _mpl()
    from matplotlib.figure import FigureBase

    if getattr(ax, "name", "") == "3d":
        return ax, [], None
    fig: Any
    if ax is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(11, 9.5), layout="constrained")
    elif isinstance(ax, FigureBase):
        fig = ax
    else:
        raise InvalidInputError("ax must be a Figure, a SubFigure or a 3D Axes (projection='3d') for a space curve; "
                                f"got {type(ax).__name__}")
    # the drawing-board layout (third-angle): the top view above the front view, the side view
    # beside it, the 3D view in the free corner
    gs = fig.add_gridspec(2, 2)
    view = fig.add_subplot(gs[0, 1], projection="3d")
    return view, [fig.add_subplot(gs[i, j]) for i, j in ((0, 0), (1, 0), (1, 1))], fig


def _plot_space_curve(curve: BSpline, ax: Any, comb: str | None, *, samples: int, scale: float | None,
                      radius_scale: float | None, radius_limit: float | None, clip: float | None, torsion: bool,
                      torsion_scale: float | None, points: Any, knots: bool | str, original: BSpline | None,
                      control_polygon: bool, label: str | None, color: str, units: str, legend: bool | str, title: str | None) -> Any:
    from .space import space_profile

    clip = SPACE_CLIP if clip is None else clip
    pts_given = None if points is None else _validate.as_points(points, "points", dims=(3,))
    if original is not None:
        original = _validate.check_curve(original, "original")
        if original.dimension != 3:
            raise InvalidInputError(f"original must be a space curve (dimension 3) like the curve; got dimension "
                                    f"{original.dimension}")
    if radius_limit is None and comb in ("radius", "both"):
        radius_limit = display_radius_limit(curve)
    prof = space_profile(curve, samples, radius_limit=radius_limit)
    dense = curve.evaluate(np.linspace(*curve.domain, _drawing_points(curve, samples)))
    size = max(float(np.hypot.reduce(dense.max(axis=0) - dense.min(axis=0))), np.finfo(float).tiny)
    combs = _space_combs(prof, size, comb, torsion, scale, radius_scale, torsion_scale, clip)
    od = None if original is None else original.evaluate(np.linspace(*original.domain, _drawing_points(original, samples)))
    view3d, projections, fig = _space_axes(ax)
    undefined = ~prof.tau_defined
    view = [dense] + [t.in_view for t in combs] + [a for a in (od, pts_given) if a is not None]
    for a, dims in [(view3d, [0, 1, 2])] + [(p, [i, j]) for p, (i, j, _) in zip(projections, _PROJECTIONS)]:
        if od is not None:
            a.plot(*od[:, dims].T, color=_C_ORIGINAL, lw=1.2, ls="--", label="original curve", zorder=2)
        if control_polygon:
            a.plot(*curve.control_points[:, dims].T, "--", color="#bbbbbb", lw=0.8, marker="s", ms=3,
                   label="control polygon", zorder=1)
        for t in combs:
            _draw_teeth(a, t, dims)
        a.plot(*dense[:, dims].T, color=color, lw=1.8, label=label, zorder=3)
        if knots:
            idx, note = _knot_marks(len(prof.knot_points), knots)
            a.plot(*prof.knot_points[idx][:, dims].T, "o", color=color, ms=3.5, zorder=4, label=f"knots R(tᵢ){note}")
        if torsion and undefined.any():
            a.plot(*prof.points[undefined][:, dims].T, "x", color=_C_UNDEFINED, ms=5, mew=1.2, zorder=5,
                   label=f"τ undefined (κ ≈ 0): {int(undefined.sum())} stations, no torsion line")
        if pts_given is not None:
            a.plot(*pts_given[:, dims].T, "o", mfc="none", mec=_C_POINTS, mew=1.5, ms=8, zorder=5, label="given points")
    _fit_view_3d(view3d, view)
    for name, a in zip("xyz", (view3d.set_xlabel, view3d.set_ylabel, view3d.set_zlabel)):
        a(f"{name}{_in(units)}")
    view3d.set_title(title or "3D view")
    # every projection holds the 3D view's box: the views of one coordinate span one range
    box = np.concatenate(view)
    box = box[np.all(np.isfinite(box), axis=1)]
    corners = np.array([box.min(axis=0), box.max(axis=0)])
    for p, (i, j, what) in zip(projections, _PROJECTIONS):
        _fit_view(p, [corners[:, [i, j]]])
        p.set_xlabel(f"{'xyz'[i]}{_in(units)}")
        p.set_ylabel(f"{'xyz'[j]}{_in(units)}")
        p.grid(True, lw=0.3, alpha=0.5)
        p.set_title(what)
    if legend and fig is not None:
        handles, labels = view3d.get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize="small", frameon=False)
    elif legend:
        view3d.legend(loc="upper left", fontsize="small", framealpha=0.85)
    return view3d


def _fit_view_3d(ax: Any, view: list[np.ndarray]) -> None:
    """Limits holding every point of ``view`` (plus 4 %), at equal aspect (the box's sides in
    proportion to the data's ranges; a flat side keeps a sliver, so the box stays a box)."""
    box = np.concatenate(view)
    box = box[np.all(np.isfinite(box), axis=1)]
    lo, hi = box.min(axis=0), box.max(axis=0)
    big = max(float(np.max(hi - lo)), np.finfo(float).tiny)
    pad = 0.04 * big
    lo, hi = lo - pad, hi + pad
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo, zoom=1.05)
    from matplotlib.ticker import MaxNLocator

    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))


def _symlog_threshold(values: np.ndarray, *, force: bool = False) -> float | None:
    """The linear range of a symmetric-log graph axis, or None where a linear one serves: a graph
    whose peak |value| is :data:`SYMLOG_FACTOR` times its median or more (a leading edge, a
    torsion spike where kappa nearly vanishes) is linear up to the power of ten at or above 3
    times the median, logarithmic beyond, so that the peak and the bulk both read (and only
    where the peak reaches ten times that linear range).  ``force``: that linear range
    whenever the values are not all zero (``kappa_scale="symlog"``)."""
    v = np.abs(np.asarray(values, dtype=float))
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    med = float(np.median(v))
    if force:
        base = med if med > 0 else float(v.max()) / 10.0
        return float(10.0 ** np.ceil(np.log10(3.0 * base))) if base > 0 else None
    if not (med > 0 and v.max() >= SYMLOG_FACTOR * med):
        return None
    thr = float(10.0 ** np.ceil(np.log10(3.0 * med)))
    # a linear range rounded up to the peak's own decade would compress nothing
    return thr if v.max() >= 10.0 * thr else None


_KAPPA_SCALES = ("auto", "linear", "symlog")


def _kappa_axis(k: str, kind: str, kappa_scale: str) -> bool | str:
    """The ``spiky`` rule of :func:`_graph_range` for a graph of ``k`` in a distribution of
    ``kind``: a curvature graph alone follows ``kappa_scale`` ("auto": symmetric-log for a
    spike); beside a radius graph ("both") it is linear unless "symlog" is asked for."""
    if k != "curvature" or kappa_scale == "linear":
        return False
    return kappa_scale if kind == "curvature" or kappa_scale == "symlog" else False


def _graph_range(ax: Any, data: list[np.ndarray], *, robust: bool, spiky: bool | str) -> None:
    """The y axis of a graph, fitted to ``data`` (the curve judged): symmetric-log where
    ``spiky`` is True (or "auto") and the rule says so, or "symlog"; else linear, fitted
    (robustly for radii, :func:`_robust_ylim`)."""
    if spiky is True:
        spiky = "auto"
    v = np.concatenate([np.ravel(d) for d in data]) if data else np.zeros(0)
    thr = None
    if spiky in ("auto", "symlog"):
        thr = _symlog_threshold(v, force=(spiky == "symlog"))
    if thr is None:
        _robust_ylim(ax, data, robust=robust)
        return
    ax.set_yscale("symlog", linthresh=thr)
    v = v[np.isfinite(v)]
    lo, hi = min(float(v.min()), 0.0), max(float(v.max()), 0.0)
    ax.set_ylim(lo * 1.6 if lo < 0 else -0.1 * thr, hi * 1.6 if hi > 0 else 0.1 * thr)


def _target_parts(target: Any) -> tuple[Any, Any]:
    """(the target's curvature part, its torsion part), either None, by what it offers: a space
    target (``curvature_target`` / ``torsion_target`` fields) has both or either; a target with
    ``space="torsion"`` is a torsion distribution; a curvature or radius target has
    ``.curvature`` / ``.radius``; an object with only ``.torsion`` is a torsion distribution."""
    if target is None:
        return None, None
    if hasattr(target, "curvature_target") or hasattr(target, "torsion_target"):
        return (target if getattr(target, "curvature_target", None) is not None else None,
                target if getattr(target, "torsion_target", None) is not None else None)
    space = getattr(target, "space", None)
    if space == "torsion":
        return None, target
    curv = callable(getattr(target, "curvature", None)) or callable(getattr(target, "radius", None))
    tors = callable(getattr(target, "torsion", None)) and space is None
    if not (curv or tors):
        raise InvalidInputError(f"target must have .curvature(s), .radius(s) or .torsion(s); got {type(target).__name__}")
    return (target if curv else None), (target if tors else None)


def _graph_axes(ax: Any) -> tuple[Any, Any]:
    """(curvature axes above, torsion axes below, sharing the arc length) for a space curve."""
    _mpl()
    from matplotlib.figure import FigureBase

    if ax is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(7.5, 6.5), layout="constrained")
        top, bottom = fig.subplots(2, 1, sharex=True)
    elif isinstance(ax, FigureBase):
        top, bottom = ax.subplots(2, 1, sharex=True)
    elif isinstance(ax, (list, tuple, np.ndarray)) and len(ax) == 2:
        top, bottom = ax
    else:
        raise InvalidInputError("ax must be a Figure, a SubFigure or two Axes (κ above, τ below) for a space curve; "
                                f"got {type(ax).__name__}")
    return top, bottom


def _space_distribution(curve: BSpline, kind: str, target: Any, original: BSpline | None, ax: Any, *, samples: int,
                        limit: float, knots: bool | str, units: str, label: str | None, legend: bool,
                        title: str | None, kappa_scale: str = "auto") -> Any:
    from .space import space_profile, torsion

    if original is not None and original.dimension != 3:
        raise InvalidInputError(f"original must be a space curve (dimension 3) like the curve; got dimension "
                                f"{original.dimension}")
    curv_target, tors_target = _target_parts(target)
    top, bottom = _graph_axes(ax)
    kinds = ["curvature", "radius"] if kind == "both" else [kind]
    axes = [top] if kind != "both" else [top, top.twinx()]
    handles = []
    for k, a in zip(kinds, axes):
        h, data, lines = _draw_graph(a, curve, k, samples, limit, curv_target, original, knots, label, units)
        handles += h
        _graph_range(a, data, robust=(k == "radius"), spiky=_kappa_axis(k, kind, kappa_scale))
        handles += _mark_beyond(a, lines)
    top.axhline(0.0, color="#cccccc", lw=0.6, zorder=0)
    # torsion below: tau(s) with its sign, NaN (a gap) where kappa counts as zero
    prof = space_profile(curve, samples)
    unit = f"1/{units}" if units else "1/length"
    tau_handles = bottom.plot(prof.s, prof.tau, color=_C_TORSION, lw=1.8, label="torsion τ")
    data = [prof.tau]
    tau_lines = []
    if original is not None:
        po = space_profile(original, samples)
        tau_handles += bottom.plot(po.s, po.tau, "--", color=_C_TORSION, lw=1.0, alpha=0.6, label="original τ")
        tau_lines.append((po.s, po.tau, _C_TORSION, "original τ"))
    if tors_target is not None:
        tv = np.asarray(tors_target.torsion(prof.s_bar), dtype=float)
        tau_handles += bottom.plot(prof.s, tv, ":", color=_C_TARGET, lw=1.8, label="target τ")
        data.append(tv)
    if knots:
        idx, note = _knot_marks(len(prof.knot_t), knots)
        tau_handles += bottom.plot(prof.knot_s[idx], torsion(curve, prof.knot_t[idx]), "o", color=_C_TORSION, ms=3.5,
                                   label=f"τ at knots{note}")
    undefined = ~prof.tau_defined
    if undefined.any():
        tau_handles += bottom.plot(prof.s[undefined], np.zeros(int(undefined.sum())), "x", color=_C_UNDEFINED, ms=5,
                                   mew=1.2, label="τ undefined (κ ≈ 0)")
    bottom.set_ylabel(f"torsion τ{_in(unit)}", color=_C_TORSION)
    bottom.tick_params(axis="y", colors=_C_TORSION)
    if np.any(np.isfinite(np.concatenate(data))):
        _graph_range(bottom, data, robust=False, spiky=True)
        tau_handles += _mark_beyond(bottom, tau_lines)
    bottom.axhline(0.0, color="#cccccc", lw=0.6, zorder=0)
    bottom.set_xlabel(f"arc length s{_in(units)}")
    bottom.set_xlim(0.0, max(prof.perimeter, ArcLength(original).total if original is not None else 0.0))
    for a in (top, bottom):
        a.grid(True, lw=0.3, alpha=0.5)
    if title:  # above the legend of "both"
        top.set_title(title, pad=26 if legend and kind == "both" else 6)
    if legend:
        if kind == "both":  # above the graph: "best" cannot see the twin axis's lines
            top.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=min(4, len(handles)),
                       fontsize="small", frameon=False)
        else:
            top.legend(handles=handles, loc="best", fontsize="small", framealpha=0.85)
        bottom.legend(handles=tau_handles, loc="best", fontsize="small", framealpha=0.85)
    return top


def figure_summary(
    curve: BSpline,
    *,
    comb: str | None = "both",
    distribution: str | None = "both",
    target: Any = None,
    original: BSpline | None = None,
    points: Any = None,
    gradients: Any = None,
    derivative: bool = False,
    radius_limit: float | None = None,
    units: str = "units",
    title: str | None = None,
    samples: int = 121,
    scale: float | None = None,
    radius_scale: float | None = None,
    knots: bool | str = True,
    clip: float | None = DEFAULT_CLIP,
    torsion_scale: float | None = None,
    kappa_scale: str = "auto",
    figsize: tuple[float, float] | None = None,
) -> Any:
    """A new :class:`matplotlib.figure.Figure`: the curve with combs, and (optionally) its
    distribution beside it, as in the paper's Figs. 1-2.  Uses no pyplot state.

    ``samples``, ``scale``, ``radius_scale``, ``knots``, ``clip`` and ``torsion_scale`` are
    those of :func:`plot_curve` (``knots`` also marks the knots in the distribution graph),
    except that teeth are clipped at :data:`DEFAULT_CLIP` times the automatic length by
    default, as in the editor (``clip=None``: none clipped).  ``kappa_scale`` is that of
    :func:`plot_distribution`.  The radius limit (default :func:`display_radius_limit`) is one
    value for the radius plot and the radius graph, the one their legends give.
    A space curve gets its 3D view and three projections, with the curvature and torsion
    graphs (:func:`plot_distribution`) in a column at the right.  ``figsize`` (inches)
    replaces the default size."""
    _mpl()
    from matplotlib.figure import Figure

    if distribution is not None:
        distribution = _validate.as_choice(distribution, "distribution", ("curvature", "radius", "both"))
    kappa_scale = _validate.as_choice(kappa_scale, "kappa_scale", _KAPPA_SCALES)
    if radius_limit is None and (comb in ("radius", "both") or distribution in ("radius", "both")):
        radius_limit = display_radius_limit(curve)
    if _validate.check_curve(curve).dimension == 3:
        fig = Figure(figsize=figsize or ((17, 9.5) if distribution is not None else (11, 9.5)), layout="constrained")
        left: Any = fig
        right: Any = None
        if distribution is not None:
            left, right = fig.subfigures(1, 2, width_ratios=[1.65, 1])  # type: ignore[misc]
        plot_curve(curve, left, comb=comb, points=points, gradients=gradients, derivative=derivative,
                   radius_limit=radius_limit, units=units, original=original, samples=samples, scale=scale,
                   radius_scale=radius_scale, knots=knots, clip=clip, torsion_scale=torsion_scale)
        if right is not None and distribution is not None:
            plot_distribution(curve, distribution, target=target, original=original, ax=right,
                              radius_limit=radius_limit, units=units, knots=knots, samples=max(301, samples),
                              kappa_scale=kappa_scale)
        if title:
            fig.suptitle(title, fontsize="x-large")
        return fig
    if distribution is not None:
        fig = Figure(figsize=figsize or (13, 5.2), layout="constrained")
        ax1, ax2 = fig.subplots(1, 2, width_ratios=[1.1, 1])
    else:
        fig = Figure(figsize=figsize or (7.5, 5.5), layout="constrained")
        ax1, ax2 = fig.subplots(), None
    plot_curve(curve, ax1, comb=comb, points=points, gradients=gradients, derivative=derivative,
               radius_limit=radius_limit, units=units, original=original, legend="below", samples=samples,
               scale=scale, radius_scale=radius_scale, knots=knots, clip=clip)
    if ax2 is not None and distribution is not None:  # ax2 exists exactly when distribution is given
        plot_distribution(curve, distribution, target=target, original=original, ax=ax2, radius_limit=radius_limit,
                          units=units, knots=knots, samples=max(301, samples), kappa_scale=kappa_scale)
    if title:
        fig.suptitle(title)
    return fig


def save_figure(fig: Any, path: str | os.PathLike, *, force: bool = False, dpi: int = 110) -> None:
    """Save a figure atomically (format from the suffix: .png, .svg, .pdf); no overwrite
    without ``force``."""
    from ._files import atomic_write_with

    suffix = os.path.splitext(str(path))[1].lower().lstrip(".")
    if suffix not in ("png", "svg", "pdf"):
        raise InvalidInputError(f"figure file must end in .png, .svg or .pdf; got {str(path)!r}")
    atomic_write_with(path, lambda tmp: fig.savefig(tmp, format=suffix, dpi=dpi), force=force)


# ---------------------------------------------------------------------------- notebooks
#: Size (inches) and resolution of the figures notebooks show for curves and results.
REPR_FIGSIZE = (9.0, 3.6)
REPR_DPI = 80


def _repr_figure(obj: Any) -> Any:
    """The small figure a notebook shows for a BSpline, a FairingResult or a FitResult: the
    curve with its curvature comb and its curvature graph (with the original and, for a
    target fairing, the target; with the given points for a fit); None for anything else."""
    from .bspline import BSpline as _B

    if isinstance(obj, _B):
        return figure_summary(obj, comb="curvature", distribution="curvature", figsize=REPR_FIGSIZE)
    curve = getattr(obj, "curve", None)
    if not isinstance(curve, _B):
        return None
    original = getattr(obj, "original", None)
    target = None if getattr(obj, "automatic", True) else getattr(obj, "target", None)
    points = getattr(obj, "points", None)
    if points is not None and np.asarray(points).ndim == 2 and np.asarray(points).shape[1] != curve.dimension:
        points = None
    return figure_summary(curve, comb="curvature", distribution="curvature", original=original, target=target,
                          points=points, figsize=REPR_FIGSIZE)


def _render(obj: Any, fmt: str) -> bytes | None:
    try:
        fig = _repr_figure(obj)
    except MissingDependencyError:
        return None
    if fig is None:
        return None
    import io

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format=fmt, dpi=REPR_DPI)
    finally:
        fig.clear()  # a pyplot-free Figure: nothing registered, nothing left for the notebook to hold
    return buf.getvalue()


def repr_png(obj: Any) -> bytes | None:
    """PNG bytes of the small figure a notebook shows for ``obj`` (a BSpline, FairingResult or
    FitResult; ``_repr_png_``), or None without matplotlib.  The figure is built without
    pyplot (matplotlib's Agg canvas) and dropped once rendered, so no figure accumulates."""
    return _render(obj, "png")

