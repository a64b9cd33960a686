"""Paper §4, modifying a curve toward a target radius distribution: Figs. 1-2 (a curve before
and after), Fig. 9 (the smoothing operators of Eq. 16 and the fair toward them) and Figs. 12-14
(one quadratic target applied to the three curves of Fig. 10)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from ..analysis import deviation
from ..io import jsonable
from ._common import (
    Demo,
    analysis_of,
    extrema,
    fairing_report,
    figure_row,
    fit_limit,
    pct,
    shared_legend,
    shared_scales,
    tight_equal,
)
from ._data import load_points

__all__ = ["figs_1_2", "fig_9", "figs_12_14"]


def figs_1_2(state: Demo) -> None:
    """Figs. 1-2: the log spiral through 12 points with natural ends, its combs and
    distributions, then modified toward a linear radius target (Eqs. 17-20)."""
    from .. import fairing, generation
    from .. import targets as T
    from ..plot import figure_summary

    w, examples = state.writer, state.examples
    ps = load_points("logspiral.csv")
    res = generation.interpolate(ps.points, parametrization="uniform")
    spiral = res.curve
    limit = fit_limit(spiral)
    target = T.polynomial_fit(spiral, 1, radius_limit=limit)
    t0 = time.monotonic()
    # G0 ends keep the curve's end points, so the modified curve stays close to the original
    # (the paper: the two curves "can hardly be distinguished" without their combs)
    faired = fairing.fair(spiral, target, ends="G0", max_iterations=20)
    fair_s = time.monotonic() - t0
    examples["logspiral"] = {"source": "logspiral.csv", "method": "interpolate (natural ends, Eqs. 11-14)",
                             "generation": res.to_dict(), "fit_radius_limit": limit,
                             "fairing": fairing_report(faired, target, fair_s),
                             "analysis_before": analysis_of(spiral), "analysis_after": analysis_of(faired.curve)}
    w.figure(figure_summary(spiral, comb="both", distribution="both", points=ps.points, title="Fig. 1 — B-spline curve through 12 spiral points"),
             "fig01_curve.png", "Fig. 1 — curve, curvature comb, radius plot and distributions",
             "Natural ends (R'' = R'''' = 0, Eqs. 12–14) force κ = 0 at both ends, so the curvature distribution is not "
             "monotone although the points lie on a logarithmic spiral. Curvature comb outward, radius plot inward "
             "(capped), stations equally spaced in arc length; dots mark the knots.", "Figs. 1–2")
    w.figure(figure_summary(faired.curve, comb="both", distribution="both", target=target, original=spiral,
                            title=f"Fig. 2 — modified toward a linear radius target: {faired.iterations} iterations, "
                                  f"rms radius error {pct(faired.rms_relative_error)}"),
             "fig02_modified.png", "Fig. 2 — modified curve: monotone curvature and radius",
             f"Target: least-squares line fitted to the radius distribution, leaving out stations with |ρ| above the limit "
             f"value {limit:.3g} (2 × median radius). End points kept (G0). After {faired.iterations} damped least-squares iterations "
             f"(Eqs. 17–20) the radius follows the dotted target to {pct(faired.rms_relative_error)} rms; the thin lines "
             "are the original curve's distributions.", "Figs. 1–2")
    state.spiral = spiral


def fig_9(state: Demo) -> None:
    """Fig. 9: the radius distribution of the natural-end spiral, the smoothing operators g1-g4
    of Eq. (16) and their iterations, the chosen target over the current distribution with the
    differences delta_i (Eq. 17), and the faired curve (Eqs. 18-20)."""
    from matplotlib.figure import Figure

    from .. import fairing
    from .. import targets as T
    from ..geometry import profile
    from ..plot import plot_curve

    w, examples, spiral = state.writer, state.examples, state.spiral
    prof = profile(spiral, T.DEFAULT_SAMPLES)
    live = ~prof.capped
    rho = np.where(live, prof.radius, np.nan)  # capped ends are not drawn: they sit at the limit
    window, iterations = 9, 100
    target = T.smoothed(spiral, window, iterations)
    t0 = time.monotonic()
    fr = fairing.fair(spiral, target)
    seconds = time.monotonic() - t0
    once = T.smoothed(spiral, 3, 1)
    ends_once = [float(once.radius(0.0)), float(once.radius(1.0))]
    ends_live = [float(prof.radius[live][0]), float(prof.radius[live][-1])]
    a0, a1 = analysis_of(spiral), analysis_of(fr.curve)
    examples["logspiral_smoothed"] = {
        "source": "logspiral.csv", "method": f"fair toward g{window // 2} x {iterations} of its radius (Eq. 16)",
        "generation": examples["logspiral"]["generation"], "fairing": fairing_report(fr, target, seconds),
        "analysis_before": a0, "analysis_after": a1, "g1_once_end_radii": ends_once, "live_end_radii": ends_live,
        "radius_limit": float(prof.radius_limit), "capped_end_stations": int((~live).sum())}
    fig = Figure(figsize=(17, 9.4), layout="constrained")
    axes = fig.subplots(2, 3).ravel()
    L = prof.s[-1]
    # the natural ends send ρ towards the cap: the range follows the target, and the end
    # spikes run off the top (the caption says so)
    hi = 2.5 * float(np.max(np.asarray(target.radius(prof.s_bar))))

    def graph(ax: Any, title: str) -> None:
        ax.plot(prof.s, rho, color="#0072b2", lw=2.2, label="current ρ (capped ends left out)")
        ax.set_ylim(0.0, hi)
        ax.set_xlim(0.0, L)
        ax.set_xlabel("arc length s [units]")
        ax.set_ylabel("radius of curvature ρ [units]")
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.set_title(title)

    plot_curve(spiral, axes[0], comb="radius", legend="below",
               title=f"(a) the spiral, natural ends: radius plot\n{a0['n_curvature_extrema']} curvature extrema")
    graph(axes[1], "(b) the operators g1 … g4 of Eq. (16), 10 passes each")
    for win, colour in zip((3, 5, 7, 9), ("#e69f00", "#56b4e9", "#009e73", "#cc79a7")):
        t = T.smoothed(spiral, win, 10)
        axes[1].plot(prof.s, t.radius(prof.s_bar), color=colour, lw=1.2, label=f"g{win // 2} × 10")
    axes[1].legend(fontsize="small", loc="upper left")
    graph(axes[2], "(c) g4 iterated: towards a straight line, then an arc")
    for k, colour in zip((1, 10, 100, 1000, 10000), ("#e69f00", "#56b4e9", "#009e73", "#cc79a7", "#666666")):
        t = T.smoothed(spiral, 9, k)
        axes[2].plot(prof.s, t.radius(prof.s_bar), color=colour, lw=1.2, label=f"g4 × {k}")
    axes[2].legend(fontsize="small", loc="upper left")
    graph(axes[3], f"(d) target g4 × {iterations} over the current ρ; δᵢ (Eq. 17)")
    tv = np.asarray(target.radius(prof.s_bar))
    axes[3].plot(prof.s, tv, ":", color="black", lw=2.0, label=f"target ρ̂ = g4 × {iterations}")
    step = max(1, len(prof.s) // 40)
    for j in range(0, len(prof.s), step):
        if live[j]:
            axes[3].plot([prof.s[j]] * 2, [rho[j], tv[j]], color="#d55e00", lw=0.8)
    axes[3].plot([], [], color="#d55e00", lw=0.8, label="δᵢ = ρᵢ − ρ̂ᵢ")
    axes[3].legend(fontsize="small", loc="upper left")
    after = profile(fr.curve, T.DEFAULT_SAMPLES)
    axes[4].plot(after.s, np.where(after.capped, np.nan, after.radius), color="#0072b2", lw=2.2, label="faired ρ")
    axes[4].plot(prof.s, rho, color="#0072b2", lw=1.0, alpha=0.45, label="original ρ")
    axes[4].plot(after.s, target.radius(after.s_bar), ":", color="black", lw=2.0, label="target ρ̂")
    axes[4].set_ylim(0.0, hi)
    axes[4].set_xlim(0.0, max(L, after.s[-1]))
    axes[4].set_xlabel("arc length s [units]")
    axes[4].set_ylabel("radius of curvature ρ [units]")
    axes[4].grid(True, lw=0.3, alpha=0.5)
    axes[4].legend(fontsize="small", loc="upper left")
    axes[4].set_title(f"(e) faired: {fr.status} after {fr.iterations} iterations, {pct(fr.rms_relative_error)} rms")
    plot_curve(fr.curve, axes[5], comb="radius", original=spiral, legend="below", radius_limit=hi,
               title=f"(f) the faired curve: {extrema(a1['n_curvature_extrema'])}")
    w.figure(fig, "fig09_smoothing.png", "Fig. 9 — smoothing the radius distribution (Eq. 16) and fairing toward it",
             f"(a) The natural-end spiral of Fig. 1 and its radius plot. (b) The four operators g1 … g4 of Eq. (16) on "
             f"its radius distribution, and (c) g4 iterated: the profile flattens towards a straight line and, for "
             f"infinitely many passes, the constant of an arc. (d) g4 × {iterations} as the target over the current "
             f"distribution, with the differences δᵢ of Eq. (17). (e) After fairing (Eqs. 18–20, end points kept, G0) "
             f"the radius follows the target to {pct(fr.rms_relative_error)} rms ({fr.status}, {fr.iterations} "
             f"iterations); (f) the faired curve has {extrema(a1['n_curvature_extrema'])} against "
             f"{a0['n_curvature_extrema']} before, and a perimeter of {a1['perimeter']:.4g} against {a0['perimeter']:.4g}: "
             f"the shape changes visibly. Natural ends put κ = 0 at both ends, so ρ rises steeply there (the graphs' "
             f"tops cut it) and {int((~live).sum())} end stations sit at the radius cap {prof.radius_limit:.3g}. The "
             f"smoothed target gives those stations the nearest live radius before smoothing, so the cap does not leak "
             f"into the target's ends: g1 once gives ρ̂(0), ρ̂(1) = {ends_once[0]:.3g}, {ends_once[1]:.3g}, the radii of "
             f"the last live stations, not {prof.radius_limit:.3g}.", "Fig. 9")


def figs_12_14(state: Demo) -> None:
    """Figs. 12-14: one quadratic radius target, fitted to Fig. 11(b), applied to the three
    curves of Fig. 10 (each faired from halfway), and the distributions after."""
    from .. import fairing
    from .. import targets as T
    from ..plot import plot_curve, plot_distribution

    w, examples, methods = state.writer, state.examples, state.methods
    base = methods[1][2].curve
    quad = T.polynomial_fit(base, 2, radius_limit=fit_limit(base))
    target = T.polynomial(quad.parameters, space="radius")
    modified = []
    for letter, label, r, g in methods:
        t0 = time.monotonic()
        fr, direct, first = _fair_from_halfway(r.curve, target)
        rep = fairing_report(fr, target, time.monotonic() - t0)
        rep["ends"] = "G0"
        rep["iterations"] = int(first.iterations + fr.iterations)
        rep["initial_rms_relative_error"] = jsonable(float(direct.history[0].rms_relative_error))
        rep["direct"] = {"status": direct.status, "iterations": int(direct.iterations),
                         "rms_relative_error": jsonable(float(direct.rms_relative_error)),
                         "n_curvature_extrema": analysis_of(direct.curve)["n_curvature_extrema"]}
        # max_deviation: the two-sided curve distance (fs.analysis.deviation), the quantity that
        # FairingResult.max_deviation names, here from the curve before the two-stage fair
        rep["max_deviation"] = deviation(fr.curve, r.curve)
        # the paper's own choice, q_0 and q_{N-1} fixed, for comparison
        paper = fairing.fair(r.curve, target, ends="fixed-control-points")
        rep["paper_ends"] = {"ends": "fixed-control-points", "status": paper.status,
                             "rms_relative_error": jsonable(float(paper.rms_relative_error)),
                             "max_deviation": deviation(paper.curve, r.curve)}
        examples[f"arch6_{letter}"]["fairing"] = rep
        examples[f"arch6_{letter}"]["analysis_after"] = analysis_of(fr.curve)
        modified.append(fr)
        state.log(f"  ({letter}) {fr.status} after {fr.iterations} iterations, rms radius error {pct(fr.rms_relative_error)}")
    fig, axes = figure_row(3, height=3.4)
    scales = shared_scales([fr.curve for fr in modified])
    for ax, (letter, label, r, g), fr in zip(axes, methods, modified):
        plot_curve(fr.curve, ax, comb="both", original=r.curve, legend=(letter == "a"),
                   title=f"({letter}) {label}, modified: {pct(fr.rms_relative_error)} rms", **scales)
    shared_legend(fig, axes[0], ncol=6)
    tight_equal(fig, axes, 3.1)
    coeffs = ", ".join(f"{c:.4g}" for c in quad.parameters)
    da = examples["arch6_a"]["fairing"]["direct"]
    na = examples["arch6_a"]["analysis_after"]["n_curvature_extrema"]
    w.figure(fig, "fig12_modified.png", "Fig. 12 — the curves of Fig. 10 modified toward one quadratic target",
             f"ρ̂(s̄) = {coeffs} (ascending powers of s̄), fitted by least squares to the radius distribution of Fig. 11(b) and "
             "applied to all three curves with the end points kept (G0); dashed: the original curves. Each fairing starts "
             "halfway: first toward the mean of the curve's own curvature and the target's, then toward the target. "
             f"Why: started directly from (a), whose natural ends have κ = 0 where the target asks for a finite radius "
             f"(an initial rms radius error of {pct(examples['arch6_a']['fairing']['initial_rms_relative_error'])}), the "
             f"iteration settles in a local minimum at {pct(da['rms_relative_error'])} rms with {da['n_curvature_extrema']} "
             f"curvature extrema; neither more stations nor more iterations move it. From halfway, (a) reaches "
             f"{pct(modified[0].rms_relative_error)} with {na} extremum, like (b) and (c). With the paper's "
             "choice (only q₀ and q_{N−1} fixed) the curves reach the target too but move by up to "
             + ", ".join(f"{examples[f'arch6_{x}']['fairing']['paper_ends']['max_deviation']:.3g}" for x in "abc")
             + " units (a, b, c) instead of "
             + ", ".join(f"{examples[f'arch6_{x}']['fairing']['max_deviation']:.3g}" for x in "abc") + ".", "Figs. 12–14")
    fig, axes = figure_row(3, height=3.8)
    for ax, (letter, label, r, g), fr in zip(axes, methods, modified):
        plot_distribution(fr.curve, "both", target=target, ax=ax, legend=(letter == "a"), title=f"({letter}) {label}, modified")
    shared_legend(fig, axes[0], ncol=6)
    w.figure(fig, "fig13_modified_distributions.png", "Fig. 13 — distributions of the modified curves",
             "Curvature and radius against arc length; the dotted lines are the target.", "Figs. 12–14")
    fig, axes = figure_row(3, height=3.8)
    for ax, (letter, label, r, g), fr in zip(axes, methods, modified):
        plot_distribution(fr.curve, "radius", target=target, original=r.curve, ax=ax, legend=(letter == "a"),
                          title=f"({letter}) {label}")
    shared_legend(fig, axes[0])
    w.figure(fig, "fig14_radius_vs_original.png", "Fig. 14 — radius distributions, original and modified",
             "Thin lines: the original curves; thick: the modified ones; dotted: the target.", "Figs. 12–14")


def _fair_from_halfway(curve: Any, target: Any) -> tuple[Any, Any, Any]:
    """Fair ``curve`` toward ``target`` in two stages: first toward the mean of its own
    curvature and the target's (a curvature-space target), then toward the target.  Returns
    (the result, the direct attempt from ``curve`` for comparison, the first stage)."""
    from .. import fairing
    from .. import targets as T
    from ..geometry import profile

    direct = fairing.fair(curve, target)
    prof = profile(curve, T.DEFAULT_SAMPLES)
    half = T.from_samples(prof.s_bar, curvature=0.5 * (prof.kappa + np.asarray(target.curvature(prof.s_bar))))
    first = fairing.fair(curve, half)
    return fairing.fair(first.curve, target), direct, first
