"""Paper §3, generating a curve from points and gradients: Fig. 5 (four-gradient fillets, and
Fig. 5' beside a clean fillet), Figs. 7-8 (points with gradients, under- and overdetermined)
and Figs. 10-11 (the three generation methods on one point set)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis import deviation
from ._common import (
    Demo,
    Writer,
    analysis_of,
    extrema,
    fairing_report,
    figure_row,
    pct,
    shared_legend,
    shared_scales,
    subscript,
    tight_equal,
)
from ._data import load_points

__all__ = ["FIG8_TURN", "fig_5", "figs_7_8", "figs_10_11"]

#: Fig. 8: the gradient d2 is the ellipse's tangent turned by this many degrees.
FIG8_TURN = 12.0


def fig_5(state: Demo) -> None:
    """Fig. 5: fillets with four gradients at (0, 2, 4, 6) and (0, 1, 3, 4) (Eq. 15), and Fig. 5'."""
    from .. import generation
    from ..plot import plot_curve

    w, examples = state.writer, state.examples
    fig, axes = figure_row(3)
    shapes = {"fillet7.csv": "90° fillet, r = 12, 7 points", "fillet7_wide.csv": "60° fillet, r = 15, 7 points",
              "fillet5.csv": "90° fillet, r = 10, 5 points"}
    fillets = []
    for name in ("fillet7.csv", "fillet7_wide.csv", "fillet5.csv"):
        ps = load_points(name)
        g = ps.gradient_dict
        r = generation.interpolate(ps.points, gradients=g, parametrization="uniform")
        examples[name.removesuffix(".csv")] = {"source": name, "method": f"interpolate, gradients at {sorted(g)} (Eq. 15)",
                                               "generation": r.to_dict(), "analysis": analysis_of(r.curve)}
        fillets.append((name, ps, g, r))
    scales = shared_scales([r.curve for *_, r in fillets], [g for _, _, g, _ in fillets])
    scales.pop("radius_scale"), scales.pop("radius_limit")
    for ax, (name, ps, g, r), letter in zip(axes, fillets, "abc"):
        an = examples[name.removesuffix(".csv")]["analysis"]
        plot_curve(r.curve, ax, comb="curvature", points=ps.points, gradients=g, legend=(letter == "a"),
                   title=f"({letter}) {shapes[name]}, gradients at {', '.join(map(str, sorted(g)))}\n"
                         f"{an['n_inflections']} inflections, {an['n_curvature_extrema']} curvature extrema",
                   **scales)
    shared_legend(fig, axes[0], ncol=5)
    infl = [examples[n.removesuffix(".csv")]["analysis"]["n_inflections"] for n, *_ in fillets]
    w.figure(fig, "fig05_fillets.png", "Fig. 5 — filleting curves with four location-specified gradients",
             "Points on a line, a fillet arc and a line; gradients (arrows) at the curve's ends and at the start and end "
             "of the fillet segment make the system determined (Eq. 15). The curves pass through every point, but with "
             "only two points per straight line against the jump in curvature where line meets arc, the quintic rings: "
             f"{', '.join(map(str, infl))} inflections (a, b, c) on what should be straight runs, and curvature where the "
             "runs should have none. The gradients' magnitude rule is not the cause: every rule gives the same count. "
             "Fig. 5′ shows the input that makes a clean fillet.", "Fig. 5")
    _fig5_pair(w, examples, fillets[0])


def _fig5_pair(w: Writer, examples: dict, fillet: tuple) -> None:
    """Fig. 5′: the four-gradient fillet of Fig. 5(a) beside the same points faired in curvature
    space with G1 ends (end points and end tangents kept) toward their own curvature smoothed by
    g4 of Eq. (16) 100 times: a bump with no sign change."""
    from .. import fairing
    from .. import targets as T
    from ..geometry import profile
    from ..plot import plot_curve

    name, ps, g, r = fillet
    before = r.curve
    target = T.smoothed(before, 9, 100, space="curvature")
    fr = fairing.fair(before, target, ends="G1")
    a0, a1 = analysis_of(before), analysis_of(fr.curve)
    k0 = np.abs(profile(before, 401).kappa)
    end_ratio = float(max(k0[0], k0[-1]) * 12.0)  # the fillet's own curvature is 1/12
    dev = deviation(fr.curve, before)  # two-sided curve distance, as FairingResult.max_deviation
    examples["fillet7_faired"] = {"source": name, "method": "fair toward g4 x 100 of its curvature (curvature space), G1 ends",
                                  "generation": r.to_dict(), "fairing": fairing_report(fr, target, 0.0),
                                  "analysis_before": a0, "analysis_after": a1, "max_deviation": dev,
                                  "end_curvature_over_fillet": end_ratio}
    fig, axes = figure_row(2, width=6.0)
    scales = shared_scales([before, fr.curve], [g, None])
    scales.pop("radius_scale"), scales.pop("radius_limit"), scales.pop("derivative_scale")
    plot_curve(before, axes[0], comb="curvature", points=ps.points, gradients=g, legend=True,
               title=f"(a) four gradients, two points per line:\n{a0['n_inflections']} inflections, "
                     f"{a0['n_curvature_extrema']} curvature extrema", **scales)
    plot_curve(fr.curve, axes[1], comb="curvature", points=ps.points, original=before, legend=False,
               title=f"(b) faired in curvature space, G1 ends:\n{a1['n_inflections']} inflections, "
                     f"{extrema(a1['n_curvature_extrema'])}",
               **scales)
    shared_legend(fig, axes[0], ncol=5)
    w.figure(fig, "fig05b_clean_fillet.png", "Fig. 5′ — what four gradients do, and a clean fillet",
             f"(a) Fig. 5(a) again: the four-gradient curve has {a0['n_inflections']} inflections and, at its ends, "
             f"{end_ratio:.2g} × the fillet's own curvature on what should be straight runs. More points on the lines "
             "do not cure it while the curve must pass through every point (the ringing at a curvature jump only moves). "
             "(b) The same curve faired toward its own curvature smoothed by g4 of Eq. (16) 100 times, in curvature space "
             f"(a radius target cannot cross the straight runs), with G1 ends: {a1['n_inflections']} inflections, "
             f"{a1['n_curvature_extrema']} curvature extremum, moving at most {dev:.3g} units "
             f"({pct(fr.rms_relative_error)} rms from its target, status {fr.status}). One comb scale in both panels.",
             "Fig. 5")


def figs_7_8(state: Demo) -> None:
    """Figs. 7-8: points with gradients, under- and overdetermined, with derivative vectors."""
    from .. import generation
    from ..plot import plot_curve

    w, examples = state.writer, state.examples
    for name, figno in (("arch3.csv", 7), ("arch5.csv", 8)):
        ps = load_points(name)
        grads = [ps.gradient_dict[i] for i in range(len(ps.points))]
        given = dict(ps.gradient_dict)
        if figno == 8:
            # exact samples of the ellipse are honoured to 1e-4 degrees, which no figure can show:
            # turn d2 by FIG8_TURN so that the least-squares curve cannot follow it exactly
            grads[2] = _turn(np.asarray(grads[2], dtype=float), FIG8_TURN)
            given[2] = grads[2]
        r = generation.fit(ps.points, grads, parametrization="uniform")
        examples[name.removesuffix(".csv")] = {"source": name, "method": "fit (Eqs. 11 + 15 at every point)"
                                               + (f", d2 turned by {FIG8_TURN:g}°" if figno == 8 else ""),
                                               "generation": r.to_dict(), "analysis": analysis_of(r.curve)}
        fig, (ax,) = figure_row(1, height=4.8, width=9.0)
        plot_curve(r.curve, ax, comb=None, derivative=True, samples=61, points=ps.points, gradients=given,
                   title=f"Fig. {figno} — {len(ps.points)} points with gradients: {r.system}, "
                         f"{'exact' if r.exact else 'approximation'} (max position error {r.max_position_error:.2g})")
        if figno == 8:
            err2 = _label_direction_error(ax, r, 2)
            examples["arch5"]["direction_error_at_p2_deg"] = err2
        kind = "underdetermined" if figno == 7 else "overdetermined"
        w.figure(fig, f"fig{figno:02d}_{kind}.png", f"Fig. {figno} — {kind} system with first-derivative vectors",
                 ("Three points with gradients: 6 equations, 7 control points. The exact solution minimizing ∫|R''|² dt "
                  "(Lagrange multipliers) passes through; the derivative vectors (R' turned 90°, length ∝ |R'|) are "
                  "perpendicular to the given gradients at the points." if figno == 7 else
                  f"Five points with gradients: 10 equations, 9 control points; d₂ at P₂ is the ellipse's tangent turned by "
                  f"{FIG8_TURN:g}°, a gradient no curve through these points can honour. Least squares passes close, "
                  f"and at P₂ the derivative line (green) is not perpendicular to d₂: the curve's tangent there "
                  f"differs from d₂ by {err2:.2g}° (drawn and labelled; max direction error over the points "
                  f"{r.max_direction_error_deg:.2g}°, max position error {r.max_position_error:.2g}). With the exact "
                  "gradients of the ellipse the difference is below 1e-4° and cannot be seen."), "Figs. 7–8")


def _turn(v: np.ndarray, degrees: float) -> np.ndarray:
    """``v`` turned counter-clockwise by ``degrees``."""
    a = np.radians(degrees)
    return np.array([np.cos(a) * v[0] - np.sin(a) * v[1], np.sin(a) * v[0] + np.cos(a) * v[1]])


def _label_direction_error(ax: Any, r: Any, i: int) -> float:
    """At R(t_i), draw the derivative line (R'(t_i) turned 90° outward, thick green) beside the
    line perpendicular to the given gradient d_i (dashed), both to one length, label the angle
    between them and return it in degrees: zero when the curve honours d_i."""
    d1 = r.curve.derivatives(np.array([r.params[i]]), 1)[1][0]
    k = int(np.flatnonzero(r.gradient_indices == i)[0])
    g = r.gradients[k]
    err = float(np.degrees(np.arctan2(abs(d1[0] * g[1] - d1[1] * g[0]), float(d1 @ g))))
    base = r.curve.evaluate(np.array([r.params[i]]))[0]
    length = 0.24 * float(np.linalg.norm(np.ptp(r.points, axis=0)))
    outward = 1.0 if float(np.cross(d1, r.curve.derivatives(np.array([r.params[i]]), 2)[2][0])) < 0 else -1.0

    def turned(v: np.ndarray) -> np.ndarray:  # v turned 90° to the outside, to the drawn length
        n = outward * np.array([-v[1], v[0]])
        return length * n / np.linalg.norm(n)

    tip_d, tip_g = base + turned(d1), base + turned(g)
    ax.plot(*np.c_[base, tip_d], color="#009e73", lw=3.0, zorder=7, label=f"R′(t{subscript(i)}) turned 90° at R(t{subscript(i)})")
    ax.plot(*np.c_[base, tip_g], "--", color="#222222", lw=1.6, zorder=7, label=f"perpendicular to d{subscript(i)}")
    ax.annotate(f"{err:.1f}° between them:\nR′(t{subscript(i)}) is not parallel to d{subscript(i)}", xy=0.5 * (tip_d + tip_g),
                xytext=(14, -4), textcoords="offset points", fontsize="medium", va="top",
                bbox={"boxstyle": "round", "fc": "white", "ec": "#888888"})
    ax.legend(loc="upper center", fontsize="small", framealpha=0.9, ncol=2)
    return err


def figs_10_11(state: Demo) -> None:
    """Figs. 10-11: natural ends, four gradients and points with gradients on one point set,
    with their combs, radius plots and distributions."""
    from .. import generation
    from ..plot import plot_curve, plot_distribution

    w, examples = state.writer, state.examples
    ps = load_points("arch6.json")
    m = len(ps.points)
    allg = [ps.gradient_dict[i] for i in range(m)]
    four = {i: allg[i] for i in (0, 1, m - 2, m - 1)}
    methods = [
        ("a", "natural ends", generation.interpolate(ps.points, parametrization="uniform"), None),
        ("b", f"four gradients at 0, 1, {m - 2}, {m - 1}", generation.interpolate(ps.points, gradients=four, parametrization="uniform"), four),
        ("c", f"{m} points with gradients", generation.fit(ps.points, allg, parametrization="uniform"), dict(enumerate(allg))),
    ]
    for letter, label, r, g in methods:
        examples[f"arch6_{letter}"] = {"source": "arch6.json", "method": label, "generation": r.to_dict(), "analysis": analysis_of(r.curve)}
    fig, axes = figure_row(3, height=3.4)
    scales = shared_scales([r.curve for _, _, r, _ in methods])
    for ax, (letter, label, r, g) in zip(axes, methods):
        plot_curve(r.curve, ax, comb="both", points=ps.points, gradients=g, legend=(letter == "a"), title=f"({letter}) {label}: {r.system}",
                   **scales)
    shared_legend(fig, axes[0], ncol=6)
    tight_equal(fig, axes, 3.5)
    w.figure(fig, "fig10_generation.png", "Fig. 10 — three generation methods with curvature and radius plots",
             "(a) through the points, κ = 0 at both ends; (b) through the points with four gradients; (c) six points with "
             f"gradients, overdetermined: passes close (max position error {methods[2][2].max_position_error:.3g}, "
             f"max direction error {methods[2][2].max_direction_error_deg:.3g}°, perimeter {methods[2][2].perimeter:.6g}). "
             "The combs and radius plots are drawn to one scale in all three panels; pale radius lines reach the limit value.",
             "Figs. 10–11")
    fig, axes = figure_row(3, height=3.8)
    for ax, (letter, label, r, g) in zip(axes, methods):
        plot_distribution(r.curve, "both", ax=ax, legend=(letter == "a"), title=f"({letter}) {label}")
    shared_legend(fig, axes[0])
    w.figure(fig, "fig11_distributions.png", "Fig. 11 — curvature and radius distributions of Fig. 10",
             "Against arc length, knots marked. Notice κ = 0 at both ends in (a).", "Figs. 10–11")
    state.methods = methods
