"""Beyond the paper: an S-curve faired toward a curvature-space target through its inflection,
and a closed profile (periodic interpolation)."""

from __future__ import annotations

import time

from ._common import Demo, analysis_of, fairing_report, pct
from ._data import load_points

__all__ = ["beyond_the_paper"]


def beyond_the_paper(state: Demo) -> None:
    """The S-curve (a linear curvature target, Fig. 15) and the closed profile (Fig. 16)."""
    from .. import fairing, generation
    from .. import targets as T
    from ..plot import figure_summary

    w, examples = state.writer, state.examples
    ps = load_points("scurve.csv")
    r = generation.interpolate(ps.points)
    lin = T.polynomial_fit(r.curve, 1, space="curvature")
    t0 = time.monotonic()
    fr = fairing.fair(r.curve, lin)
    examples["scurve"] = {"source": "scurve.csv", "method": "interpolate (natural ends, chord-length knots)", "generation": r.to_dict(),
                          "fairing": fairing_report(fr, lin, time.monotonic() - t0), "analysis_before": analysis_of(r.curve),
                          "analysis_after": analysis_of(fr.curve)}
    w.figure(figure_summary(fr.curve, comb="curvature", distribution="curvature", target=lin, original=r.curve,
                            title=f"S-curve toward linear curvature (a clothoid-like target): {pct(fr.rms_relative_error)} rms"),
             "fig15_scurve.png", "S-curve: a curvature-space target through an inflection",
             "A radius-space target is meaningless across an inflection (ρ passes through ∞), so the straight line is "
             "fitted to the curvature distribution instead and the curve is modified toward it.", "Beyond the paper")
    ps = load_points("closed_profile.csv")
    r = generation.interpolate(ps.points, closed=True)
    examples["closed_profile"] = {"source": "closed_profile.csv", "method": "interpolate (closed, periodic, chord-length knots)",
                                  "generation": r.to_dict(), "analysis": analysis_of(r.curve)}
    w.figure(figure_summary(r.curve, comb="both", distribution="both", points=ps.points, title="Closed profile, periodic quintic"),
             "fig16_closed.png", "A closed profile: periodic quintic through 12 points",
             "C⁴ everywhere, including where the curve closes; curvature comb and radius plot all round.", "Beyond the paper")
