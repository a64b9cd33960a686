"""Paper Table 1 and §5: m = 2 ... 8 points with gradients on the arch, with exact and with
inconsistent gradients, as a figure and as the tables of the page, beside the paper's numbers."""

from __future__ import annotations

import numpy as np

from ..io import jsonable
from ._common import SECTION5_KEYS, Demo, Writer, cell, shared_legend
from ._data import INCONSISTENCY, PAPER_SECTION5, arch_points, inconsistent_gradients

__all__ = ["section5_html", "table1_html", "table_1"]


def table_1(state: Demo) -> None:
    """Table 1: the system, solution and differences for m = 2 ... 8, exact and inconsistent gradients."""
    from .. import generation

    w = state.writer
    table1 = state.table1
    for m in range(2, 9):
        P, d = arch_points(m)
        r = generation.fit(P, d, parametrization="uniform")
        ri = generation.fit(P, inconsistent_gradients(m), parametrization="uniform")
        table1.append({"points_with_gradients": m, "control_points": r.curve.n_control_points, "system": r.system,
                       "solution": "exact" if r.exact else "approximation", "passes": "thru" if r.passes_through else "close",
                       "max_position_error": jsonable(r.max_position_error), "max_direction_error_deg": jsonable(r.max_direction_error_deg),
                       "condition": jsonable(r.condition),
                       "exact_gradients": {k: jsonable(getattr(r, k)) for k in SECTION5_KEYS},
                       "inconsistent": {k: jsonable(getattr(ri, k)) for k in SECTION5_KEYS}})
    _table1_figure(w, table1)


def _table1_figure(w: Writer, table1: list[dict]) -> None:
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
    shared_legend(fig, axes[0], ncol=3)
    w.figure(fig, "table1_section5.png", "Table 1 and §5 — the approximation worsens as m grows",
             "The paper's input data are not published, so its §5 numbers cannot be reproduced; they are marked (★, m = 6). "
             "With the arch's exact gradients an overdetermined fit is still nearly exact (the equations are consistent), "
             "which is not the paper's situation. With gradients no curve can honour together with the points — "
             f"magnitudes alternately {100 * INCONSISTENCY:.0f} % too long and too short — the differences grow with the "
             "number of excess equations, as the paper says. The numbers, side by side with the paper's, are in the "
             "table below.", "Figs. 7–8")


def section5_html(rows: list[dict]) -> str:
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
                   f"<td>{cell(six['exact_gradients'][k], spec)}</td><td>{cell(six['inconsistent'][k], spec)}</td></tr>")
    out.append("</table><table><tr><th>m (inconsistent gradients)</th>"
               + "".join(f"<th>{names[k]}</th>" for k in SECTION5_KEYS[:4]) + "</tr>")
    for r in rows:
        if r["system"] == "overdetermined":
            out.append(f"<tr><td>{r['points_with_gradients']}</td>"
                       + "".join(f"<td>{cell(r['inconsistent'][k], '.4g')}</td>" for k in SECTION5_KEYS[:4]) + "</tr>")
    out.append("</table>")
    return "\n".join(out)


def table1_html(rows: list[dict]) -> str:
    out = ["<p>Linear system condition for m points with gradients on the arch (cross-hatched: determined).</p><table>",
           "<tr><th>(I) points with gradients</th><th>(II) control points</th><th>(III) system</th><th>(IV) solution</th>"
           "<th>(V) passes</th><th>max position error</th><th>condition</th></tr>"]
    for r in rows:
        cls = " class='det'" if r["system"] == "determined" else ""
        out.append(f"<tr{cls}><td>{r['points_with_gradients']}</td><td>{r['control_points']}</td><td>{r['system']}</td>"
                   f"<td>{r['solution']}</td><td>{r['passes']}</td><td>{cell(r['max_position_error'])}</td>"
                   f"<td>{cell(r['condition'], '.2e')}</td></tr>")
    out.append("</table>")
    return "\n".join(out)
