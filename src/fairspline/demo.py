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
``e387.dat``             the Eppler E387 airfoil (UIUC Airfoil Coordinates Database, M. Selig),
                         as shipped in aerosandbox 4.2.10 (real curves)
``glyph_S.txt``          a smooth run of the outline of "S" in DejaVu Serif (Bitstream Vera
                         Fonts license, DejaVu changes public domain), from matplotlib 3.11.2
                         (real curves)

The paper's own input data are not published, so its numbers (§5: 0.2709 / 0.1081 /
0.0281° / 0.0129°, perimeter 244.398) cannot be reproduced; :data:`PAPER_SECTION5` holds them
and the demo prints them beside its own, and reproduces the paper's *behaviour* instead.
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

__all__ = ["run", "data_path", "load_points", "copy_data", "EXAMPLES", "arch_points", "inconsistent_gradients",
           "check_extras", "PAPER_SECTION5", "REPORT_FORMAT"]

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
    "e387.dat",
    "glyph_S.txt",
)

#: The paper's §5 figures for its Fig. 10(c) (six points with gradients): max and mean
#: position difference, max and mean direction difference [degrees], perimeter.
PAPER_SECTION5 = {
    "points_with_gradients": 6,
    "max_position_error": 0.27094321,
    "mean_position_error": 0.1080901,
    "max_direction_error_deg": 0.02813751,
    "mean_direction_error_deg": 0.01291814,
    "perimeter": 244.398140,
}

#: Table 1's inconsistent gradients: the arch's exact gradients with their magnitudes
#: alternately 10 % too long and too short (directions exact), which no quintic can honour
#: together with the points once the system is overdetermined.
INCONSISTENCY = 0.10

#: Real curves are faired within this fraction of their points' bounding-box diagonal.
REAL_TOLERANCE = 0.005

#: Steps of :func:`run` (its progress lines count them).
STEPS = 9

#: Fig. 8: the gradient d2 is the ellipse's tangent turned by this many degrees.
FIG8_TURN = 12.0

#: The §5 figures of a generated curve (GenerationResult properties), in the paper's order.
SECTION5_KEYS = ("max_position_error", "mean_position_error", "max_direction_error_deg", "mean_direction_error_deg",
                 "perimeter")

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
    from .io import read_points

    return read_points(data_path(name))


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


def inconsistent_gradients(m: int, amount: float = INCONSISTENCY) -> np.ndarray:
    """The arch's gradients (:func:`arch_points`) with magnitudes alternately ``1 + amount``
    and ``1 - amount`` times the exact ones: directions exact, lengths no curve through the
    points can have (Table 1's inconsistent column).

    Examples
    --------
    >>> d = inconsistent_gradients(3)
    >>> (np.linalg.norm(d, axis=1) / np.linalg.norm(arch_points(3)[1], axis=1)).round(2).tolist()
    [1.1, 0.9, 1.1]
    """
    d = arch_points(m)[1]
    return d * (1.0 + amount * (-1.0) ** np.arange(m))[:, None]


def check_extras() -> None:
    """Raise :class:`~fairspline.errors.MissingDependencyError` unless every extra the demo
    needs (matplotlib, ``fairspline[plot]``) is installed: before any step runs."""
    from .plot import require_matplotlib

    require_matplotlib()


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
    lo, hi = a.domain
    t = np.linspace(lo, hi, 400)
    return float(np.linalg.norm(a.evaluate(t) - b.evaluate(t), axis=1).max())


def _analysis(curve: Any) -> dict:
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

    check_extras()  # before the first step: a missing extra fails at once
    say = log or (lambda s: None)
    out = Path(out_dir)
    _prepare(out, force)
    w = _Writer(out, say)
    t_start = time.monotonic()
    examples: dict[str, dict] = {}

    # -- Figs. 1-2: a curve, its combs and distributions, before and after modification
    say(f"[1/{STEPS}] Figs. 1-2: log spiral, natural ends, then a linear radius target")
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
    say(f"[2/{STEPS}] Fig. 5: fillets with four gradients at (0, 2, 4, 6) and (0, 1, 3, 4), and a clean fillet")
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
        an = examples[name.removesuffix(".csv")]["analysis"]
        plot_curve(r.curve, ax, comb="curvature", points=ps.points, gradients=g, legend=(letter == "a"),
                   title=f"({letter}) {shapes[name]}, gradients at {', '.join(map(str, sorted(g)))}\n"
                         f"{an['n_inflections']} inflections, {an['n_curvature_extrema']} curvature extrema",
                   **scales)
    _shared_legend(fig, axes[0], ncol=5)
    infl = [examples[n.removesuffix(".csv")]["analysis"]["n_inflections"] for n, *_ in fillets]
    w.figure(fig, "fig05_fillets.png", "Fig. 5 — filleting curves with four location-specified gradients",
             "Points on a line, a fillet arc and a line; gradients (arrows) at the curve's ends and at the start and end "
             "of the fillet segment make the system determined (Eq. 15). The curves pass through every point, but with "
             "only two points per straight line against the jump in curvature where line meets arc, the quintic rings: "
             f"{', '.join(map(str, infl))} inflections (a, b, c) on what should be straight runs, and curvature where the "
             "runs should have none. The gradients' magnitude rule is not the cause: every rule gives the same count. "
             "Fig. 5′ shows the input that makes a clean fillet.", "Fig. 5")
    _fig5_pair(w, examples, fillets[0])
    # -- Figs. 7-8: points with gradients, under- and overdetermined, with derivative vectors
    say(f"[3/{STEPS}] Figs. 7-8: points with gradients, under- and overdetermined")
    for name, figno in (("arch3.csv", 7), ("arch5.csv", 8)):
        ps = load_points(name)
        grads = [ps.gradient_dict[i] for i in range(len(ps.points))]
        given = dict(ps.gradient_dict)
        if figno == 8:
            # exact samples of the ellipse are honoured to 1e-4 degrees, which no figure can show:
            # turn d2 by FIG8_TURN so that the least-squares curve cannot follow it exactly
            grads[2] = _turn(np.asarray(grads[2], dtype=float), FIG8_TURN)
            given[2] = grads[2]
        r = generation.fit(ps.points, grads)
        examples[name.removesuffix(".csv")] = {"source": name, "method": "fit (Eqs. 11 + 15 at every point)"
                                               + (f", d2 turned by {FIG8_TURN:g}°" if figno == 8 else ""),
                                               "generation": r.to_dict(), "analysis": _analysis(r.curve)}
        fig, (ax,) = _fig(1, height=4.8, width=9.0)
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

    # -- Table 1 and §5, beside the paper's numbers
    say(f"[4/{STEPS}] Table 1: m = 2 ... 8 points with gradients, exact and inconsistent, beside the paper's §5")
    table1 = []
    for m in range(2, 9):
        P, d = arch_points(m)
        r = generation.fit(P, d)
        ri = generation.fit(P, inconsistent_gradients(m))
        table1.append({"points_with_gradients": m, "control_points": r.curve.n_control_points, "system": r.system,
                       "solution": "exact" if r.exact else "approximation", "passes": "thru" if r.passes_through else "close",
                       "max_position_error": jsonable(r.max_position_error), "max_direction_error_deg": jsonable(r.max_direction_error_deg),
                       "condition": jsonable(r.condition),
                       "exact_gradients": {k: jsonable(getattr(r, k)) for k in SECTION5_KEYS},
                       "inconsistent": {k: jsonable(getattr(ri, k)) for k in SECTION5_KEYS}})
    _table1_figure(w, table1)
    # -- Fig. 9: smoothing targets (Eq. 16) and the faired curve
    say(f"[5/{STEPS}] Fig. 9: smoothing g1-g4 and their iterations, the target, the faired curve")
    _fig9(w, examples, spiral)

    # -- Figs. 10-11: the three generation methods on one point set
    say(f"[6/{STEPS}] Figs. 10-11: natural ends, four gradients, points with gradients")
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
    say(f"[7/{STEPS}] Figs. 12-14: one quadratic radius target applied to all three curves")
    base = methods[1][2].curve
    quad = T.polynomial_fit(base, 2, radius_limit=_fit_limit(base))
    target = T.polynomial(quad.parameters, space="radius")
    modified = []
    for letter, label, r, g in methods:
        t0 = time.monotonic()
        fr, direct, first = _fair_from_halfway(r.curve, target)
        rep = _fairing_report(fr, target, time.monotonic() - t0)
        rep["ends"] = "G0"
        rep["iterations"] = int(first.iterations + fr.iterations)
        rep["initial_rms_relative_error"] = jsonable(float(direct.history[0].rms_relative_error))
        rep["direct"] = {"status": direct.status, "iterations": int(direct.iterations),
                         "rms_relative_error": jsonable(float(direct.rms_relative_error)),
                         "n_curvature_extrema": _analysis(direct.curve)["n_curvature_extrema"]}
        rep["max_deviation"] = _deviation(fr.curve, r.curve)
        # the paper's own choice, q_0 and q_{N-1} fixed, for comparison
        paper = fairing.fair(r.curve, target, ends="fixed-control-points")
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
    da = examples["arch6_a"]["fairing"]["direct"]
    na = examples["arch6_a"]["analysis_after"]["n_curvature_extrema"]
    w.figure(fig, "fig12_modified.png", "Fig. 12 — the curves of Fig. 10 modified toward one quadratic target",
             f"ρ̂(s̄) = {coeffs} (ascending powers of s̄), fitted by least squares to the radius distribution of Fig. 11(b) and "
             "applied to all three curves with the end points kept (G0); dashed: the original curves. Each fairing starts "
             "halfway: first toward the mean of the curve's own curvature and the target's, then toward the target. "
             f"Why: started directly from (a), whose natural ends have κ = 0 where the target asks for a finite radius "
             f"(an initial rms radius error of {_pct(examples['arch6_a']['fairing']['initial_rms_relative_error'])}), the "
             f"iteration settles in a local minimum at {_pct(da['rms_relative_error'])} rms with {da['n_curvature_extrema']} "
             f"curvature extrema; neither more stations nor more iterations move it. From halfway, (a) reaches "
             f"{_pct(modified[0].rms_relative_error)} with {na} extremum, like (b) and (c). With the paper's "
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

    # -- real curves: an airfoil and a glyph, faired automatically within a tolerance
    say(f"[8/{STEPS}] real curves: the E387 airfoil and a glyph run, faired within {100 * REAL_TOLERANCE:g} % of their size")
    for name, key, label in (("e387.dat", "airfoil_e387", "E387 airfoil (UIUC database)"),
                             ("glyph_S.txt", "glyph_S", "“S” of DejaVu Serif, one smooth run")):
        _real_curve(w, examples, name, key, label)

    # -- beyond the paper: an inflection (curvature-space target) and a closed profile
    say(f"[9/{STEPS}] beyond the paper: S-curve with a curvature-space target, closed profile")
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
    ax.plot(*np.c_[base, tip_d], color="#009e73", lw=3.0, zorder=7, label=f"R′(t{_sub(i)}) turned 90° at R(t{_sub(i)})")
    ax.plot(*np.c_[base, tip_g], "--", color="#222222", lw=1.6, zorder=7, label=f"perpendicular to d{_sub(i)}")
    ax.annotate(f"{err:.1f}° between them:\nR′(t{_sub(i)}) is not parallel to d{_sub(i)}", xy=0.5 * (tip_d + tip_g),
                xytext=(14, -4), textcoords="offset points", fontsize="medium", va="top",
                bbox={"boxstyle": "round", "fc": "white", "ec": "#888888"})
    ax.legend(loc="upper center", fontsize="small", framealpha=0.9, ncol=2)
    return err


def _sub(i: int) -> str:
    """Subscript digits: 2 -> '₂'."""
    return str(i).translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))


def _fig9(w: "_Writer", examples: dict, spiral: Any) -> None:
    """Fig. 9: the radius distribution of the natural-end spiral, the smoothing operators g1-g4
    of Eq. (16) and their iterations, the chosen target over the current distribution with the
    differences delta_i (Eq. 17), and the faired curve (Eqs. 18-20)."""
    from matplotlib.figure import Figure

    from . import fairing
    from . import targets as T
    from .geometry import profile
    from .plot import plot_curve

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
    a0, a1 = _analysis(spiral), _analysis(fr.curve)
    examples["logspiral_smoothed"] = {
        "source": "logspiral.csv", "method": f"fair toward g{window // 2} x {iterations} of its radius (Eq. 16)",
        "generation": examples["logspiral"]["generation"], "fairing": _fairing_report(fr, target, seconds),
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
    axes[4].set_title(f"(e) faired: {fr.status} after {fr.iterations} iterations, {_pct(fr.rms_relative_error)} rms")
    plot_curve(fr.curve, axes[5], comb="radius", original=spiral, legend="below", radius_limit=hi,
               title=f"(f) the faired curve: {_extrema(a1['n_curvature_extrema'])}")
    w.figure(fig, "fig09_smoothing.png", "Fig. 9 — smoothing the radius distribution (Eq. 16) and fairing toward it",
             f"(a) The natural-end spiral of Fig. 1 and its radius plot. (b) The four operators g1 … g4 of Eq. (16) on "
             f"its radius distribution, and (c) g4 iterated: the profile flattens towards a straight line and, for "
             f"infinitely many passes, the constant of an arc. (d) g4 × {iterations} as the target over the current "
             f"distribution, with the differences δᵢ of Eq. (17). (e) After fairing (Eqs. 18–20, end points kept, G0) "
             f"the radius follows the target to {_pct(fr.rms_relative_error)} rms ({fr.status}, {fr.iterations} "
             f"iterations); (f) the faired curve has {_extrema(a1['n_curvature_extrema'])} against "
             f"{a0['n_curvature_extrema']} before, and a perimeter of {a1['perimeter']:.4g} against {a0['perimeter']:.4g}: "
             f"the shape changes visibly. Natural ends put κ = 0 at both ends, so ρ rises steeply there (the graphs' "
             f"tops cut it) and {int((~live).sum())} end stations sit at the radius cap {prof.radius_limit:.3g}. The "
             f"smoothed target gives those stations the nearest live radius before smoothing, so the cap does not leak "
             f"into the target's ends: g1 once gives ρ̂(0), ρ̂(1) = {ends_once[0]:.3g}, {ends_once[1]:.3g}, the radii of "
             f"the last live stations, not {prof.radius_limit:.3g}.", "Fig. 9")


def _table1_figure(w: "_Writer", table1: list[dict]) -> None:
    """Table 1 as a figure: the §5 differences against m, for exact and inconsistent gradients,
    with the paper's m = 6 values marked."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 4.8), layout="constrained")
    axes = fig.subplots(1, 2)
    m = np.array([r["points_with_gradients"] for r in table1])
    over = m >= 5
    for ax, (kmax, kmean, unit) in zip(axes, (("max_position_error", "mean_position_error", "units"),
                                              ("max_direction_error_deg", "mean_direction_error_deg", "degrees"))):
        for key, ls in ((kmax, "-"), (kmean, "--")):
            what = "max" if key == kmax else "mean"
            ax.plot(m[over], [r["inconsistent"][key] for r in table1 if r["points_with_gradients"] >= 5], ls, marker="o",
                    color="#d55e00", label=f"{what}, inconsistent gradients (±{100 * INCONSISTENCY:.0f} % magnitudes)")
            exact = [r["exact_gradients"][key] for r in table1 if r["points_with_gradients"] >= 5]
            ax.plot(m[over], exact, ls, marker="s", color="#0072b2", label=f"{what}, exact gradients of the arch")
            ax.plot([PAPER_SECTION5["points_with_gradients"]], [PAPER_SECTION5[key]], marker="*", ms=13, ls="none",
                    color="black" if key == kmax else "#777777", label=f"paper §5, {what} (its inputs are not published)")
        ax.set_yscale("log")
        ax.set_xlabel("m, points with gradients (overdetermined: m ≥ 5)")
        ax.set_ylabel(f"difference [{unit}]")
        ax.set_xticks(m[over])
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.set_title("position: given points vs R(tᵢ)" if unit == "units" else "direction: given gradients vs R′(tᵢ)")
        if ax is axes[0]:
            ax.legend()
    _shared_legend(fig, axes[0], ncol=3)
    w.figure(fig, "table1_section5.png", "Table 1 and §5 — the approximation worsens as m grows",
             "The paper's input data are not published, so its §5 numbers cannot be reproduced; they are marked (★, m = 6). "
             "With the arch's exact gradients an overdetermined fit is still nearly exact (the equations are consistent), "
             "which is not the paper's situation. With gradients no curve can honour together with the points — "
             f"magnitudes alternately {100 * INCONSISTENCY:.0f} % too long and too short — the differences grow with the "
             "number of excess equations, as the paper says. The numbers, side by side with the paper's, are in the "
             "table below.", "Figs. 7–8")


def _fair_from_halfway(curve: Any, target: Any) -> tuple[Any, Any, Any]:
    """Fair ``curve`` toward ``target`` in two stages: first toward the mean of its own
    curvature and the target's (a curvature-space target), then toward the target.  Returns
    (the result, the direct attempt from ``curve`` for comparison, the first stage)."""
    from . import fairing
    from . import targets as T
    from .geometry import profile

    direct = fairing.fair(curve, target)
    prof = profile(curve, T.DEFAULT_SAMPLES)
    half = T.from_samples(prof.s_bar, curvature=0.5 * (prof.kappa + np.asarray(target.curvature(prof.s_bar))))
    first = fairing.fair(curve, half)
    return fairing.fair(first.curve, target), direct, first


def _real_curve(w: "_Writer", examples: dict, name: str, key: str, label: str) -> None:
    """A real curve from its points: the chord-parametrized interpolant, the automatic fair
    within REAL_TOLERANCE of its size (``fs.fair(curve, tolerance=δ)``), and both curvature
    distributions."""
    from matplotlib.figure import Figure

    from . import fairing, generation
    from .geometry import curve_extent, profile
    from .plot import auto_comb_scale, default_stations, plot_curve, plot_distribution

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
                     "generation": res.to_dict(), "fairing": rep, "analysis_before": _analysis(before),
                     "analysis_after": _analysis(after)}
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
               title=f"(a) interpolant through {len(P)} points:\n{_extrema(rep['extrema_before'])}, "
                     f"{_inflections(rep['inflections_before'])}")
    plot_curve(after, axes[1], comb="curvature", samples=n, scale=scale, clip=clip, legend=False,
               title=f"(b) faired within δ = {delta:.3g}, moved ≤ {rep['max_deviation']:.3g}:\n"
                     f"{_extrema(rep['extrema_after'])}, {_inflections(rep['inflections_after'])}")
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


def _fig5_pair(w: "_Writer", examples: dict, fillet: tuple) -> None:
    """Fig. 5′: the four-gradient fillet of Fig. 5(a) beside the same points faired in curvature
    space with G1 ends (end points and end tangents kept) toward their own curvature smoothed by
    g4 of Eq. (16) 100 times: a bump with no sign change."""
    from . import fairing
    from . import targets as T
    from .geometry import profile
    from .plot import plot_curve

    name, ps, g, r = fillet
    before = r.curve
    target = T.smoothed(before, 9, 100, space="curvature")
    fr = fairing.fair(before, target, ends="G1")
    a0, a1 = _analysis(before), _analysis(fr.curve)
    k0 = np.abs(profile(before, 401).kappa)
    end_ratio = float(max(k0[0], k0[-1]) * 12.0)  # the fillet's own curvature is 1/12
    dev = _deviation(fr.curve, before)
    examples["fillet7_faired"] = {"source": name, "method": "fair toward g4 x 100 of its curvature (curvature space), G1 ends",
                                  "generation": r.to_dict(), "fairing": _fairing_report(fr, target, 0.0),
                                  "analysis_before": a0, "analysis_after": a1, "max_deviation": dev,
                                  "end_curvature_over_fillet": end_ratio}
    fig, axes = _fig(2, width=6.0)
    scales = _shared_scales([before, fr.curve], [g, None])
    scales.pop("radius_scale"), scales.pop("radius_limit"), scales.pop("derivative_scale")
    plot_curve(before, axes[0], comb="curvature", points=ps.points, gradients=g, legend=True,
               title=f"(a) four gradients, two points per line:\n{a0['n_inflections']} inflections, "
                     f"{a0['n_curvature_extrema']} curvature extrema", **scales)
    plot_curve(fr.curve, axes[1], comb="curvature", points=ps.points, original=before, legend=False,
               title=f"(b) faired in curvature space, G1 ends:\n{a1['n_inflections']} inflections, "
                     f"{_extrema(a1['n_curvature_extrema'])}",
               **scales)
    _shared_legend(fig, axes[0], ncol=5)
    w.figure(fig, "fig05b_clean_fillet.png", "Fig. 5′ — what four gradients do, and a clean fillet",
             f"(a) Fig. 5(a) again: the four-gradient curve has {a0['n_inflections']} inflections and, at its ends, "
             f"{end_ratio:.2g} × the fillet's own curvature on what should be straight runs. More points on the lines "
             "do not cure it while the curve must pass through every point (the ringing at a curvature jump only moves). "
             "(b) The same curve faired toward its own curvature smoothed by g4 of Eq. (16) 100 times, in curvature space "
             f"(a radius target cannot cross the straight runs), with G1 ends: {a1['n_inflections']} inflections, "
             f"{a1['n_curvature_extrema']} curvature extremum, moving at most {dev:.3g} units "
             f"({_pct(fr.rms_relative_error)} rms from its target, status {fr.status}). One comb scale in both panels.",
             "Fig. 5")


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
                parts.append("<h2 id='table1'>Table 1</h2>" + _table1_html(report["table1"])
                             + "<h3>§5, side by side with the paper</h3>" + _section5_html(report["table1"]))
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


def _inflections(n: int) -> str:
    """ "1 inflection", "4 inflections"."""
    return f"{n} inflection{'' if n == 1 else 's'}"


def _extrema(n: int) -> str:
    """ "1 curvature extremum", "3 curvature extrema"."""
    return f"{n} curvature extrem{'um' if n == 1 else 'a'}"


def _pct(x: float) -> str:
    """A relative error as a percentage with two significant digits ("0.0021 %")."""
    return f"{100 * float(x):.2g} %"


def _cell(x: Any, spec: str = ".3g") -> str:
    return "—" if x is None else format(x, spec)


def _section5_html(rows: list[dict]) -> str:
    """The paper's §5 numbers beside the demo's, for m = 6 points with gradients, and the
    inconsistent-gradient differences for every overdetermined m."""
    names = {"max_position_error": "max position difference", "mean_position_error": "mean position difference",
             "max_direction_error_deg": "max direction difference [°]",
             "mean_direction_error_deg": "mean direction difference [°]", "perimeter": "perimeter"}
    six = next(r for r in rows if r["points_with_gradients"] == PAPER_SECTION5["points_with_gradients"])
    out = ["<p>The paper's input data (Fig. 10(c)) are not published, so its numbers cannot be reproduced. With "
           "the arch's exact gradients an overdetermined fit stays nearly exact; with gradients whose magnitudes are "
           f"alternately {100 * INCONSISTENCY:.0f} % too long and too short the fit shows the paper's behaviour: the "
           "differences grow with m.</p>",
           "<table id='section5'><tr><th style='text-align:left'>m = 6</th><th>paper §5</th><th>demo, exact gradients</th>"
           "<th>demo, inconsistent gradients</th></tr>"]
    for k in SECTION5_KEYS:
        spec = ".9g" if k == "perimeter" else ".4g"
        out.append(f"<tr><td style='text-align:left'>{names[k]}</td><td>{PAPER_SECTION5[k]:{spec}}</td>"
                   f"<td>{_cell(six['exact_gradients'][k], spec)}</td><td>{_cell(six['inconsistent'][k], spec)}</td></tr>")
    out.append("</table><table><tr><th>m (inconsistent gradients)</th>"
               + "".join(f"<th>{names[k]}</th>" for k in SECTION5_KEYS[:4]) + "</tr>")
    for r in rows:
        if r["system"] == "overdetermined":
            out.append(f"<tr><td>{r['points_with_gradients']}</td>"
                       + "".join(f"<td>{_cell(r['inconsistent'][k], '.4g')}</td>" for k in SECTION5_KEYS[:4]) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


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
