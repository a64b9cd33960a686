"""Real curves: the E387 airfoil and a glyph run, interpolated and faired automatically within a
tolerance (``fs.fair(curve, tolerance=δ)``)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..io import jsonable
from ._common import Demo, Writer, analysis_of, extrema, inflections
from ._data import load_points

__all__ = ["REAL_TOLERANCE", "real_curves"]

#: Real curves are faired within this fraction of their points' bounding-box diagonal.
REAL_TOLERANCE = 0.005


def real_curves(state: Demo) -> None:
    """The airfoil and the glyph run, each in one figure."""
    w, examples = state.writer, state.examples
    for name, key, label in (("e387.dat", "airfoil_e387", "E387 airfoil (UIUC database)"),
                             ("glyph_S.txt", "glyph_S", "“S” of DejaVu Serif, one smooth run")):
        _real_curve(w, examples, name, key, label)


def _real_curve(w: Writer, examples: dict, name: str, key: str, label: str) -> None:
    """A real curve from its points: the chord-parametrized interpolant, the automatic fair
    within REAL_TOLERANCE of its size (``fs.fair(curve, tolerance=δ)``), and both curvature
    distributions."""
    from matplotlib.figure import Figure

    from .. import fairing, generation
    from ..geometry import curve_extent, profile
    from ..plot import auto_comb_scale, default_stations, plot_curve, plot_distribution

    ps = load_points(name)
    P = ps.points
    closed = bool(ps.closed) or (len(P) > 3 and bool(np.allclose(P[0], P[-1])))
    if closed and np.allclose(P[0], P[-1]):
        P = P[:-1]
    res = generation.interpolate(P, parametrization="chord", closed=closed)
    before = res.curve
    delta = REAL_TOLERANCE * float(np.linalg.norm(np.ptp(P, axis=0)))
    t0 = time.monotonic()
    fr = fairing.fair(before, tolerance=delta, points=P)
    seconds = time.monotonic() - t0
    after = fr.curve
    rep = {k: jsonable(v) for k, v in fr.to_dict().items() if k in (
        "status", "reason", "max_deviation", "extrema_before", "extrema_after", "inflections_before",
        "inflections_after", "perimeter_before", "perimeter_after")}
    rep.update(tolerance=delta, relative_tolerance=REAL_TOLERANCE, seconds=round(seconds, 3), n_points=int(len(P)),
               rms_relative_error=None)
    examples[key] = {"source": name, "method": f"interpolate (chord), then fair(curve, tolerance={delta:.3g})",
                     "generation": res.to_dict(), "fairing": rep, "analysis_before": analysis_of(before),
                     "analysis_after": analysis_of(after)}
    n = max(default_stations(before), 241)
    size = curve_extent(before)
    scale = auto_comb_scale(profile(before, n).kappa, size)
    wide = np.ptp(P[:, 0]) > 3 * np.ptp(P[:, 1])
    clip = 1.5
    if wide:  # a thin airfoil: shorter teeth, so that the comb does not dwarf the thickness
        scale, clip = 0.4 * scale, 0.6
    if wide:  # an airfoil: one wide panel per curve, stacked
        fig = Figure(figsize=(14, 10.5), layout="constrained")
        axes = fig.subplots(3, 1, height_ratios=[1, 1, 1.1])
    else:
        fig = Figure(figsize=(17, 5.6), layout="constrained")
        axes = fig.subplots(1, 3)
    # the knots of the chord interpolant are the given points, so the points are not drawn again
    plot_curve(before, axes[0], comb="curvature", samples=n, scale=scale, clip=clip, legend="below",
               title=f"(a) interpolant through {len(P)} points:\n{extrema(rep['extrema_before'])}, "
                     f"{inflections(rep['inflections_before'])}")
    plot_curve(after, axes[1], comb="curvature", samples=n, scale=scale, clip=clip, legend=False,
               title=f"(b) faired within δ = {delta:.3g}, moved ≤ {rep['max_deviation']:.3g}:\n"
                     f"{extrema(rep['extrema_after'])}, {inflections(rep['inflections_after'])}")
    if wide:  # the view is set by the clipped comb's height: show the curve's width only
        pad = 0.04 * float(np.ptp(P[:, 0]))
        for ax in axes[:2]:
            ax.set_xlim(float(P[:, 0].min()) - pad, float(P[:, 0].max()) + pad)
            ax.set_aspect("equal", adjustable="box")
    plot_distribution(after, "curvature", original=before, ax=axes[2], samples=max(n, 601), knots=False,
                      title="(c) curvature against arc length, before (thin) and after")
    k_after = profile(after, 601).kappa
    end_k = (abs(float(k_after[0])), abs(float(k_after[-1])))
    spiky = _curvature_axis(axes[2], profile(before, 601).kappa, profile(after, 601).kappa)
    w.figure(fig, f"fig_real_{key}.png", f"Real curve — {label}, faired within a tolerance",
             f"{len(P)} points, interpolated (chord parametrization), then fs.fair(curve, tolerance=δ) with δ = "
             f"{100 * REAL_TOLERANCE:g} % of the points' size = {delta:.3g}: the fairest curve whose deviation from the "
             f"interpolant and from the points stays within δ, end points kept (G0). Measured deviation "
             f"{rep['max_deviation']:.3g} ({rep['status']}); curvature extrema {rep['extrema_before']} → "
             f"{rep['extrema_after']}, inflections {rep['inflections_before']} → {rep['inflections_after']}; "
             f"{seconds:.1f} s. Both combs are drawn to one scale, set by the bulk of the curve; lines longer than "
             f"{clip:g} × the automatic length are clipped (pale)."
             + (" The curvature axis is linear near zero and logarithmic beyond, so that the leading-edge peak and "
                "the bulk both show. The faired curve's peaks at both ends of (c) are the trailing edge: G0 keeps only "
                f"the end points, and the last span turns sharply within δ (|κ| = {end_k[0]:.3g}, {end_k[1]:.3g} at the "
                "ends)." if spiky else ""), "Real curves")


def _curvature_axis(ax: Any, before: np.ndarray, after: np.ndarray) -> bool:
    """A curvature graph whose peaks (an airfoil's leading edge) are 20 times its median or more
    gets a symmetric-log axis, linear up to a power of ten near the median, and a range that
    holds the faired curve (the interpolant's wildest wiggles may run off); returns whether."""
    v = np.abs(np.concatenate([before, after]))
    med = float(np.median(v))
    if not (med > 0 and v.max() > 20 * med):
        return False
    ax.set_yscale("symlog", linthresh=float(10.0 ** np.ceil(np.log10(3 * med))))
    top = 2.0 * float(np.abs(after).max())
    ax.set_ylim(-top, top)
    return True
