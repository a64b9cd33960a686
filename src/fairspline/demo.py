"""The paper, figure by figure, on bundled example point sets (``fairspline demo --out DIR``).

:func:`run` generates curves from the point sets in ``fairspline/data`` by every method of
paper §3, modifies them toward target radius-of-curvature distributions (§4), and writes

- ``figNN_*.png``: the figures (combs, radius plots, derivative vectors, distributions);
- ``index.html``: the figures with captions, Table 1 and the §5 metrics;
- ``report.json``: ``{"format": "fairspline.demo", "version": 1, "examples": {...},
  "table1": [...], "figures": [...], "seconds": ...}``.

The bundled data (each file says how it was made):

``logspiral.csv``        12 points of r = 10 exp(0.18 θ) — radius linear in arc length (Figs. 1–2)
``fillet7.csv``, ``fillet7_wide.csv``, ``fillet5.csv``
                         line + fillet arc + line, four gradients at (0, 2, 4, 6) / (0, 1, 3, 4) (Fig. 5)
``arch3.csv``, ``arch5.csv``, ``arch6.json``
                         points with exact gradients of an arch (Figs. 7, 8, 10–14)
``scurve.csv``           an S-curve with one inflection (curvature-space target)
``closed_profile.csv``   a closed cam-like profile (periodic interpolation)
"""

from __future__ import annotations

import html
import json
import os
import time
from importlib import resources
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ._jsonable import jsonable
from .errors import InvalidInputError

__all__ = ["run", "data_path", "load_points", "copy_data", "EXAMPLES", "arch_points", "REPORT_FORMAT"]

REPORT_FORMAT = "fairspline.demo"

#: Bundled point sets, by name.
EXAMPLES = (
    "logspiral.csv",
    "fillet7.csv",
    "fillet7_wide.csv",
    "fillet5.csv",
    "arch3.csv",
    "arch5.csv",
    "arch6.json",
    "scurve.csv",
    "closed_profile.csv",
)

#: Limit value used for the radius-space target fits of the demo, in multiples of the median
#: |radius| of the curve: natural ends (kappa = 0) send the radius towards infinity over the
#: end segments, and those stations must not steer a radius-space fit (SPEC.md §10).
FIT_LIMIT_FACTOR = 2.0


def data_path(name: str) -> Path:
    """Path of a bundled example file (see :data:`EXAMPLES`).

    Examples
    --------
    >>> data_path("logspiral.csv").name
    'logspiral.csv'
    """
    if name not in EXAMPLES:
        raise InvalidInputError(f"name must be one of {', '.join(EXAMPLES)}; got {name!r}")
    return Path(str(resources.files("fairspline") / "data" / name))


def copy_data(out_dir: str | os.PathLike, *, force: bool = False) -> list[Path]:
    """Copy every bundled example point set (:data:`EXAMPLES`) into ``out_dir`` (``fairspline
    demo --data DIR``), so that the examples of ``fairspline COMMAND --help`` run as printed.

    ``out_dir`` must exist.  A file already there with the same content is left alone (a second
    run changes nothing); a different file of the same name is replaced only with ``force``,
    and nothing is written when one is in the way.  Returns the paths, written or already there.
    """
    from .io import atomic_write, check_overwrite

    out = Path(out_dir)
    if not out.is_dir():
        raise InvalidInputError(f"--data must be an existing directory; got {str(out)!r}")
    todo = []
    for name in EXAMPLES:  # check every name first: all or nothing
        data = data_path(name).read_bytes()
        target = out / name
        if target.is_file() and target.read_bytes() == data:
            continue
        check_overwrite(target, force)
        todo.append((target, data))
    for target, data in todo:
        atomic_write(target, data, force=force)
    return [out / name for name in EXAMPLES]


def load_points(name: str) -> Any:
    """The :class:`~fairspline.io.PointSet` of a bundled example.

    Examples
    --------
    >>> ps = load_points("fillet7.csv")
    >>> len(ps.points), sorted(ps.gradient_dict)
    (7, [0, 2, 4, 6])
    """
    from .io import csv_, json_

    p = data_path(name)
    return json_.read_points_json(p) if p.suffix == ".json" else csv_.read_points_csv(p)


def arch_points(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Points and exact gradients of the bundled arch, the lower part of an ellipse traversed
    left to right (counter-clockwise, so kappa > 0):

    R(θ) = (100 + 110 cos θ, 60 + 60 sin θ),  θ_i = 200° + i Δθ,  Δθ = 140° / (m − 1),

    with gradients dR/dt = Δθ (−110 sin θ, 60 cos θ) for the uniform parameter t = i.  Its
    radius of curvature is smallest at the ends and largest in the middle.  The family
    behind ``arch*.*`` and Table 1.

    Examples
    --------
    >>> P, d = arch_points(3)
    >>> P[1].round(3).tolist(), abs(d[1]).round(3).tolist()
    ([100.0, 0.0], [134.39, 0.0])
    """
    th0, th1 = np.radians(200.0), np.radians(340.0)
    dth = (th1 - th0) / (m - 1)
    th = th0 + dth * np.arange(m)
    P = np.c_[100 + 110 * np.cos(th), 60 + 60 * np.sin(th)]
    d = dth * np.c_[-110 * np.sin(th), 60 * np.cos(th)]
    return P, d


# ---------------------------------------------------------------------- helpers
def _fig(n: int, *, height: float = 4.6, width: float = 5.4) -> tuple[Any, list]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * n, height), layout="constrained")
    axes = fig.subplots(1, n)
    return fig, list(np.atleast_1d(axes))


def _shared_legend(fig: Any, ax: Any, ncol: int = 4) -> None:
    """Move the legend of ``ax`` (the first panel) below the whole figure, where it covers no
    panel's data."""
    leg = ax.get_legend()
    if leg is None:
        return
    handles, labels = leg.legend_handles, [t.get_text() for t in leg.get_texts()]
    leg.remove()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(ncol, len(labels)), fontsize="small", frameon=False)


def _shared_scales(curves: list, gradients: list | None = None) -> dict:
    """One comb scale, one radius-plot scale and limit, and one gradient-arrow scale for several
    panels, so that their lines can be compared line for line and one legend serves them all
    (the scales that fit the largest lines of every panel)."""
    from .geometry import curve_extent, profile
    from .plot import COMB_FRACTION, auto_comb_scale, display_radius_limit

    limit = min(display_radius_limit(c) for c in curves)
    comb, radius, deriv = [], [], []
    for i, c in enumerate(curves):
        size = curve_extent(c)
        prof = profile(c, 121, radius_limit=limit)
        comb.append(auto_comb_scale(prof.kappa, size))
        radius.append(auto_comb_scale(prof.radius, size))
        g = (gradients or [None] * len(curves))[i] or {}
        peak = max([float(prof.speed.max())] + [float(np.linalg.norm(v)) for v in g.values()])
        deriv.append(COMB_FRACTION * size / peak)
    out = {"scale": min(comb), "radius_scale": min(radius), "radius_limit": limit}
    if gradients is not None:
        out["derivative_scale"] = min(deriv)
    return out


def _tight_equal(fig: Any, axes: list, height: float) -> None:
    """Panels of flat curves: let each axes box take the data's own aspect (no empty bands above
    and below), and give the figure the height that needs."""
    for ax in axes:
        ax.set_aspect("equal", adjustable="box")
    fig.set_figheight(height)


def _fit_limit(curve: Any) -> float:
    from .geometry import profile

    prof = profile(curve, 201)
    free = np.abs(prof.radius[~prof.capped])
    return FIT_LIMIT_FACTOR * float(np.median(free)) if free.size else prof.radius_limit


def _fairing_report(res: Any, target: Any, seconds: float) -> dict:
    return {
        "status": res.status,
        "iterations": int(res.iterations),
        "rms_relative_error": jsonable(float(res.rms_relative_error)),
        "max_relative_error": jsonable(float(res.max_relative_error)),
        "initial_rms_relative_error": jsonable(float(res.history[0].rms_relative_error)) if res.history else None,
        "target": target.to_dict(),
        "seconds": round(seconds, 3),
    }


def _deviation(a: Any, b: Any) -> float:
    """Largest distance between two curves at equal parameters (an upper bound of their
    Hausdorff distance), sampled at 400 parameters."""
    t = np.linspace(*a.domain, 400)
    return float(np.linalg.norm(a.evaluate(t) - b.evaluate(t), axis=1).max())


def _analysis(curve: Any) -> dict | None:
    from .analysis import analyze

    return jsonable(analyze(curve).to_dict())


class _Writer:
    def __init__(self, out: Path, log: Callable[[str], None]) -> None:
        self.out = out
        self.log = log
        self.figures: list[dict] = []

    def figure(self, fig: Any, name: str, title: str, caption: str, section: str) -> None:
        from .plot import save_figure

        save_figure(fig, self.out / name, force=True, dpi=100)
        self.figures.append({"file": name, "title": title, "caption": caption, "section": section})
        self.log(f"  wrote {name}: {title}")


# ---------------------------------------------------------------------- the pipeline
def run(out_dir: str | os.PathLike, *, force: bool = False, log: Callable[[str], None] | None = None) -> dict:
    """Run the whole demo and write figures, ``index.html`` and ``report.json`` to ``out_dir``.

    ``out_dir`` is created when missing.  An existing directory is reused when it is empty or
    holds an earlier demo (its ``report.json``); any other non-empty directory needs ``force``.
    ``log`` receives one progress line per step (default: silent).  Returns the report.
    """
    from . import fairing, generation
    from . import targets as T
    from .plot import plot_curve, plot_distribution, figure_summary

    say = log or (lambda s: None)
    out = Path(out_dir)
    _prepare(out, force)
    w = _Writer(out, say)
    t_start = time.monotonic()
    examples: dict[str, dict] = {}

    # -- Figs. 1-2: a curve, its combs and distributions, before and after modification
    say("[1/7] Figs. 1-2: log spiral, natural ends, then a linear radius target")
    ps = load_points("logspiral.csv")
    res = generation.interpolate(ps.points)
    spiral = res.curve
    limit = _fit_limit(spiral)
    target = T.polynomial_fit(spiral, 1, radius_limit=limit)
    t0 = time.monotonic()
    # G0 ends keep the curve's end points, so the modified curve stays close to the original
    # (the paper: the two curves "can hardly be distinguished" without their combs)
    faired = fairing.fair(spiral, target, ends="G0", max_iterations=20)
    fair_s = time.monotonic() - t0
    examples["logspiral"] = {"source": "logspiral.csv", "method": "interpolate (natural ends, Eqs. 11-14)",
                             "generation": res.to_dict(), "fit_radius_limit": limit,
                             "fairing": _fairing_report(faired, target, fair_s),
                             "analysis_before": _analysis(spiral), "analysis_after": _analysis(faired.curve)}
    w.figure(figure_summary(spiral, comb="both", distribution="both", points=ps.points, title="Fig. 1 — B-spline curve through 12 spiral points"),
             "fig01_curve.png", "Fig. 1 — curve, curvature comb, radius plot and distributions",
             "Natural ends (R'' = R'''' = 0, Eqs. 12–14) force κ = 0 at both ends, so the curvature distribution is not "
             "monotone although the points lie on a logarithmic spiral. Curvature comb outward, radius plot inward "
             "(capped), stations equally spaced in arc length; dots mark the knots.", "Figs. 1–2")
    w.figure(figure_summary(faired.curve, comb="both", distribution="both", target=target, original=spiral,
                            title=f"Fig. 2 — modified toward a linear radius target: {faired.iterations} iterations, "
                                  f"rms radius error {_pct(faired.rms_relative_error)}"),
             "fig02_modified.png", "Fig. 2 — modified curve: monotone curvature and radius",
             f"Target: least-squares line fitted to the radius distribution, leaving out stations with |ρ| above the limit "
             f"value {limit:.3g} (2 × median radius). End points kept (G0). After {faired.iterations} damped least-squares iterations "
             f"(Eqs. 17–20) the radius follows the dotted target to {_pct(faired.rms_relative_error)} rms; the thin lines "
             "are the original curve's distributions.", "Figs. 1–2")

    # -- Fig. 5: four-gradient fillets
    say("[2/7] Fig. 5: fillets with four gradients at (0, 2, 4, 6) and (0, 1, 3, 4)")
    fig, axes = _fig(3)
    shapes = {"fillet7.csv": "90° fillet, r = 12, 7 points", "fillet7_wide.csv": "60° fillet, r = 15, 7 points",
              "fillet5.csv": "90° fillet, r = 10, 5 points"}
    fillets = []
    for name in ("fillet7.csv", "fillet7_wide.csv", "fillet5.csv"):
        ps = load_points(name)
        g = ps.gradient_dict
        r = generation.interpolate(ps.points, gradients=g)
        examples[name.removesuffix(".csv")] = {"source": name, "method": f"interpolate, gradients at {sorted(g)} (Eq. 15)",
                                               "generation": r.to_dict(), "analysis": _analysis(r.curve)}
        fillets.append((name, ps, g, r))
    scales = _shared_scales([r.curve for *_, r in fillets], [g for _, _, g, _ in fillets])
    scales.pop("radius_scale"), scales.pop("radius_limit")
    for ax, (name, ps, g, r), letter in zip(axes, fillets, "abc"):
        plot_curve(r.curve, ax, comb="curvature", points=ps.points, gradients=g, legend=(letter == "a"),
                   title=f"({letter}) {shapes[name]}\ngradients at {', '.join(map(str, sorted(g)))}; condition {r.condition:.1e}",
                   **scales)
    _shared_legend(fig, axes[0], ncol=5)
    w.figure(fig, "fig05_fillets.png", "Fig. 5 — filleting curves with four location-specified gradients",
             "Points on a line, a 90° fillet arc and a line. Gradients (arrows) at the curve's ends and at the start and end "
             "of the fillet segment make the system determined; the curvature comb shows the fillet. The condition "
             "number of the system is in each title (interior placements are ill-conditioned, SPEC §10).", "Fig. 5")

    # -- Figs. 7-8: points with gradients, under- and overdetermined, with derivative vectors
    say("[3/7] Figs. 7-8: points with gradients, under- and overdetermined")
    for name, figno in (("arch3.csv", 7), ("arch5.csv", 8)):
        ps = load_points(name)
        grads = [ps.gradient_dict[i] for i in range(len(ps.points))]
        r = generation.fit(ps.points, grads)
        examples[name.removesuffix(".csv")] = {"source": name, "method": "fit (Eqs. 11 + 15 at every point)",
                                               "generation": r.to_dict(), "analysis": _analysis(r.curve)}
        fig, (ax,) = _fig(1, height=4.8, width=9.0)
        plot_curve(r.curve, ax, comb=None, derivative=True, samples=61, points=ps.points, gradients=ps.gradient_dict,
                   title=f"Fig. {figno} — {len(ps.points)} points with gradients: {r.system}, "
                         f"{'exact' if r.exact else 'approximation'} (max position error {r.max_position_error:.2g})")
        kind = "underdetermined" if figno == 7 else "overdetermined"
        w.figure(fig, f"fig{figno:02d}_{kind}.png", f"Fig. {figno} — {kind} system with first-derivative vectors",
                 ("Three points with gradients: 6 equations, 7 control points. The exact solution minimizing ∫|R''|² dt "
                  "(Lagrange multipliers) passes through; the derivative vectors (R' turned 90°, length ∝ |R'|) are "
                  "perpendicular to the given gradients at the points." if figno == 7 else
                  "Five points with gradients: 10 equations, 9 control points. Least squares passes close; at the "
                  f"middle point the derivative line is not exactly perpendicular to the gradient (max direction error "
                  f"{r.max_direction_error_deg:.2g}°)."), "Figs. 7–8")

    # -- Table 1
    say("[4/7] Table 1: m = 2 ... 8 points with gradients")
    table1 = []
    for m in range(2, 9):
        P, d = arch_points(m)
        r = generation.fit(P, d)
        table1.append({"points_with_gradients": m, "control_points": r.curve.n_control_points, "system": r.system,
                       "solution": "exact" if r.exact else "approximation", "passes": "thru" if r.passes_through else "close",
                       "max_position_error": jsonable(r.max_position_error), "max_direction_error_deg": jsonable(r.max_direction_error_deg),
                       "condition": jsonable(r.condition)})

    # -- Figs. 10-11: the three generation methods on one point set
    say("[5/7] Figs. 10-11: natural ends, four gradients, points with gradients")
    ps = load_points("arch6.json")
    m = len(ps.points)
    allg = [ps.gradient_dict[i] for i in range(m)]
    four = {i: allg[i] for i in (0, 1, m - 2, m - 1)}
    methods = [
        ("a", "natural ends", generation.interpolate(ps.points), None),
        ("b", f"four gradients at 0, 1, {m - 2}, {m - 1}", generation.interpolate(ps.points, gradients=four), four),
        ("c", f"{m} points with gradients", generation.fit(ps.points, allg), dict(enumerate(allg))),
    ]
    for letter, label, r, g in methods:
        examples[f"arch6_{letter}"] = {"source": "arch6.json", "method": label, "generation": r.to_dict(), "analysis": _analysis(r.curve)}
    fig, axes = _fig(3, height=3.4)
    scales = _shared_scales([r.curve for _, _, r, _ in methods])
    for ax, (letter, label, r, g) in zip(axes, methods):
        plot_curve(r.curve, ax, comb="both", points=ps.points, gradients=g, legend=(letter == "a"), title=f"({letter}) {label}: {r.system}",
                   **scales)
    _shared_legend(fig, axes[0], ncol=6)
    _tight_equal(fig, axes, 3.5)
    w.figure(fig, "fig10_generation.png", "Fig. 10 — three generation methods with curvature and radius plots",
             "(a) through the points, κ = 0 at both ends; (b) through the points with four gradients; (c) six points with "
             f"gradients, overdetermined: passes close (max position error {methods[2][2].max_position_error:.3g}, "
             f"max direction error {methods[2][2].max_direction_error_deg:.3g}°, perimeter {methods[2][2].perimeter:.6g}). "
             "The combs and radius plots are drawn to one scale in all three panels; pale radius lines reach the limit value.",
             "Figs. 10–11")
    fig, axes = _fig(3, height=3.8)
    for ax, (letter, label, r, g) in zip(axes, methods):
        plot_distribution(r.curve, "both", ax=ax, legend=(letter == "a"), title=f"({letter}) {label}")
    _shared_legend(fig, axes[0])
    w.figure(fig, "fig11_distributions.png", "Fig. 11 — curvature and radius distributions of Fig. 10",
             "Against arc length, knots marked. Notice κ = 0 at both ends in (a).", "Figs. 10–11")

    # -- Figs. 12-14: one quadratic target applied to all three
    say("[6/7] Figs. 12-14: one quadratic radius target applied to all three curves")
    base = methods[1][2].curve
    quad = T.polynomial_fit(base, 2, radius_limit=_fit_limit(base))
    target = T.polynomial(quad.parameters, space="radius")
    modified = []
    for letter, label, r, g in methods:
        t0 = time.monotonic()
        fr = fairing.fair(r.curve, target, ends="G0")
        rep = _fairing_report(fr, target, time.monotonic() - t0)
        rep["ends"] = "G0"
        rep["max_deviation"] = _deviation(fr.curve, r.curve)
        # the paper's own choice, q_0 and q_{N-1} fixed, for comparison
        paper = fairing.fair(r.curve, target)
        rep["paper_ends"] = {"ends": "fixed-control-points", "status": paper.status,
                             "rms_relative_error": jsonable(float(paper.rms_relative_error)),
                             "max_deviation": _deviation(paper.curve, r.curve)}
        examples[f"arch6_{letter}"]["fairing"] = rep
        examples[f"arch6_{letter}"]["analysis_after"] = _analysis(fr.curve)
        modified.append(fr)
        say(f"  ({letter}) {fr.status} after {fr.iterations} iterations, rms radius error {_pct(fr.rms_relative_error)}")
    fig, axes = _fig(3, height=3.4)
    scales = _shared_scales([fr.curve for fr in modified])
    for ax, (letter, label, r, g), fr in zip(axes, methods, modified):
        plot_curve(fr.curve, ax, comb="both", original=r.curve, legend=(letter == "a"),
                   title=f"({letter}) {label}, modified: {_pct(fr.rms_relative_error)} rms", **scales)
    _shared_legend(fig, axes[0], ncol=6)
    _tight_equal(fig, axes, 3.1)
    coeffs = ", ".join(f"{c:.4g}" for c in quad.parameters)
    w.figure(fig, "fig12_modified.png", "Fig. 12 — the curves of Fig. 10 modified toward one quadratic target",
             f"ρ̂(s̄) = {coeffs} (ascending powers of s̄), fitted by least squares to the radius distribution of Fig. 11(b) and "
             "applied to all three curves with the end points kept (G0); dashed: the original curves. With the paper's "
             "choice (only q₀ and q_{N−1} fixed) the curves reach the target too but move by up to "
             + ", ".join(f"{examples[f'arch6_{x}']['fairing']['paper_ends']['max_deviation']:.3g}" for x in "abc")
             + " units (a, b, c) instead of "
             + ", ".join(f"{examples[f'arch6_{x}']['fairing']['max_deviation']:.3g}" for x in "abc") + ".", "Figs. 12–14")
    fig, axes = _fig(3, height=3.8)
    for ax, (letter, label, r, g), fr in zip(axes, methods, modified):
        plot_distribution(fr.curve, "both", target=target, ax=ax, legend=(letter == "a"), title=f"({letter}) {label}, modified")
    _shared_legend(fig, axes[0], ncol=6)
    w.figure(fig, "fig13_modified_distributions.png", "Fig. 13 — distributions of the modified curves",
             "Curvature and radius against arc length; the dotted lines are the target.", "Figs. 12–14")
    fig, axes = _fig(3, height=3.8)
    for ax, (letter, label, r, g), fr in zip(axes, methods, modified):
        plot_distribution(fr.curve, "radius", target=target, original=r.curve, ax=ax, legend=(letter == "a"),
                          title=f"({letter}) {label}")
    _shared_legend(fig, axes[0])
    w.figure(fig, "fig14_radius_vs_original.png", "Fig. 14 — radius distributions, original and modified",
             "Thin lines: the original curves; thick: the modified ones; dotted: the target.", "Figs. 12–14")

    # -- beyond the paper: an inflection (curvature-space target) and a closed profile
    say("[7/7] beyond the paper: S-curve with a curvature-space target, closed profile")
    ps = load_points("scurve.csv")
    r = generation.interpolate(ps.points)
    lin = T.polynomial_fit(r.curve, 1, space="curvature")
    t0 = time.monotonic()
    fr = fairing.fair(r.curve, lin)
    examples["scurve"] = {"source": "scurve.csv", "method": "interpolate (natural ends)", "generation": r.to_dict(),
                          "fairing": _fairing_report(fr, lin, time.monotonic() - t0), "analysis_before": _analysis(r.curve),
                          "analysis_after": _analysis(fr.curve)}
    w.figure(figure_summary(fr.curve, comb="curvature", distribution="curvature", target=lin, original=r.curve,
                            title=f"S-curve toward linear curvature (a clothoid-like target): {_pct(fr.rms_relative_error)} rms"),
             "fig15_scurve.png", "S-curve: a curvature-space target through an inflection",
             "A radius-space target is meaningless across an inflection (ρ passes through ∞), so the straight line is "
             "fitted to the curvature distribution instead and the curve is modified toward it.", "Beyond the paper")
    ps = load_points("closed_profile.csv")
    r = generation.interpolate(ps.points, closed=True)
    examples["closed_profile"] = {"source": "closed_profile.csv", "method": "interpolate (closed, periodic)",
                                  "generation": r.to_dict(), "analysis": _analysis(r.curve)}
    w.figure(figure_summary(r.curve, comb="both", distribution="both", points=ps.points, title="Closed profile, periodic quintic"),
             "fig16_closed.png", "A closed profile: periodic quintic through 12 points",
             "C⁴ everywhere, including where the curve closes; curvature comb and radius plot all round.", "Beyond the paper")

    report = {
        "format": REPORT_FORMAT,
        "version": 1,
        "examples": examples,
        "table1": table1,
        "figures": w.figures,
        "seconds": round(time.monotonic() - t_start, 2),
    }
    from .io import atomic_write

    atomic_write(out / "report.json", json.dumps(jsonable(report), indent=1, allow_nan=False) + "\n", force=True)
    atomic_write(out / "index.html", _html(report), force=True)
    say(f"wrote {len(w.figures)} figures, index.html and report.json to {out} in {report['seconds']:.1f} s")
    return report


def _prepare(out: Path, force: bool) -> None:
    if out.exists() and not out.is_dir():
        raise InvalidInputError(f"--out must be a directory; got the file {str(out)!r}")
    if out.is_dir() and any(out.iterdir()) and not force:
        marker = out / "report.json"
        try:
            ok = json.loads(marker.read_text(encoding="utf-8")).get("format") == REPORT_FORMAT
        except (OSError, ValueError, AttributeError):
            ok = False
        if not ok:
            raise InvalidInputError(
                f"--out must be empty or hold an earlier demo (pass --force to write into it); got non-empty {str(out)!r}"
            )
    out.mkdir(parents=True, exist_ok=True)


def _html(report: dict) -> str:
    e = html.escape
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'><title>fairspline demo</title>",
        "<style>body{font-family:system-ui,sans-serif;max-width:1500px;margin:2em auto;padding:0 1em;color:#222}"
        "figure{margin:2em 0}img{max-width:100%;border:1px solid #ddd}figcaption{max-width:70em;line-height:1.4}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}"
        "th{background:#f4f4f4}tr.det td{background:repeating-linear-gradient(45deg,#fff,#fff 4px,#eee 4px,#eee 8px)}</style>",
        "</head><body><h1>fairspline — B-spline curve generation and modification based on specified radius of curvature</h1>",
        "<p>Every figure of Kuragano &amp; Kasono's paper, regenerated by <code>fairspline demo</code> "
        f"in {report['seconds']:.1f} s. Metrics are in <a href='report.json'>report.json</a>.</p>",
    ]
    sections = list(dict.fromkeys(f["section"] for f in report["figures"]))
    anchor = {name: "s-" + "".join(c if c.isalnum() else "-" for c in name).strip("-").lower() for name in sections}
    contents = []
    for name in sections:
        contents.append(f"<li><a href='#{anchor[name]}'>{e(name)}</a></li>")
        if name == "Figs. 7–8":
            contents.append("<li><a href='#table1'>Table 1</a></li>")
    contents.append("<li><a href='#metrics'>§5 metrics of each example</a></li>")
    parts.append("<nav><ul>" + "".join(contents) + "</ul></nav>")
    section = None
    for f in report["figures"]:
        if f["section"] != section:
            if section == "Figs. 7–8":  # Table 1 belongs with §3.2, right after Figs. 7-8
                parts.append("<h2 id='table1'>Table 1</h2>" + _table1_html(report["table1"]))
            section = f["section"]
            parts.append(f"<h2 id='{anchor[section]}'>{e(section)}</h2>")
        parts.append(f"<figure><img src='{e(f['file'])}' alt='{e(f['title'])}'>"
                     f"<figcaption><b>{e(f['title'])}.</b> {e(f['caption'])}</figcaption></figure>")
    parts.append("<h2 id='metrics'>§5 metrics of each example</h2><table><tr><th>example</th><th>method</th><th>system</th>"
                 "<th>max position error</th><th>mean position error</th><th>max direction error [°]</th>"
                 "<th>mean direction error [°]</th><th>perimeter</th><th>curvature extrema</th><th>∫(dκ/ds)² ds</th>"
                 "<th>fairing rms radius error</th></tr>")
    for name, ex in report["examples"].items():
        g = ex["generation"]
        fr = ex.get("fairing")
        cells = [g["system"], _cell(g["max_position_error"]), _cell(g["mean_position_error"]), _cell(g["max_direction_error_deg"]),
                 _cell(g["mean_direction_error_deg"]), _cell(g["perimeter"], ".9g"),
                 _before_after(ex, "n_curvature_extrema", "d"), _before_after(ex, "curvature_variation_energy", ".3g"),
                 _pct(fr["rms_relative_error"]) if fr and fr["rms_relative_error"] is not None else "—"]
        parts.append(f"<tr><td style='text-align:left'>{e(name)}</td><td style='text-align:left'>{e(ex['method'])}</td>"
                     + "".join(f"<td>{e(c)}</td>" for c in cells) + "</tr>")
    parts.append("</table></body></html>\n")
    return "\n".join(parts)


def _before_after(ex: dict, key: str, spec: str) -> str:
    before = (ex.get("analysis") or ex.get("analysis_before") or {}).get(key)
    after = (ex.get("analysis_after") or {}).get(key)
    if after is None:
        return _cell(before, spec)
    return f"{_cell(before, spec)} → {_cell(after, spec)}"


def _pct(x: float) -> str:
    """A relative error as a percentage with two significant digits ("0.0021 %")."""
    return f"{100 * float(x):.2g} %"


def _cell(x: Any, spec: str = ".3g") -> str:
    return "—" if x is None else format(x, spec)


def _table1_html(rows: list[dict]) -> str:
    out = ["<p>Linear system condition for m points with gradients on the arch (cross-hatched: determined).</p><table>",
           "<tr><th>(I) points with gradients</th><th>(II) control points</th><th>(III) system</th><th>(IV) solution</th>"
           "<th>(V) passes</th><th>max position error</th><th>condition</th></tr>"]
    for r in rows:
        cls = " class='det'" if r["system"] == "determined" else ""
        out.append(f"<tr{cls}><td>{r['points_with_gradients']}</td><td>{r['control_points']}</td><td>{r['system']}</td>"
                   f"<td>{r['solution']}</td><td>{r['passes']}</td><td>{_cell(r['max_position_error'])}</td>"
                   f"<td>{_cell(r['condition'], '.2e')}</td></tr>")
    out.append("</table>")
    return "\n".join(out)
