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
``helix.csv``            25 points of a helix of radius 2 and pitch 3 with noise of 0.01 (space
                         curves: torsion options of ``target`` and ``fair``)

The package holds one module per figure group, each step a function of the run's shared state
(:class:`~fairspline.demo._common.Demo`): ``_section3`` (generation: Figs. 5, 5′, 7–8, 10–11),
``_section4`` (modification: Figs. 1–2, 9, 12–14), ``_table1`` (Table 1 and §5), ``_real`` (the
real curves), ``_beyond`` (beyond the paper: Figs. 15–16); ``_data`` the bundled point sets,
``_common`` what the steps share, ``_page`` ``index.html``.

The paper's own input data are not published, so its numbers (§5: 0.2709 / 0.1081 /
0.0281° / 0.0129°, perimeter 244.398) cannot be reproduced; :data:`PAPER_SECTION5` holds them
and the demo prints them beside its own, and reproduces the paper's *behaviour* instead.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Callable

from ..io import jsonable
from . import _beyond, _real, _section3, _section4, _table1
from ._common import REPORT_FORMAT, Demo, Writer, check_extras, prepare
from ._data import EXAMPLES, PAPER_SECTION5, arch_points, copy_data, data_path, inconsistent_gradients, load_points
from ._page import page

__all__ = ["run", "data_path", "load_points", "copy_data", "EXAMPLES", "arch_points", "inconsistent_gradients",
           "check_extras", "PAPER_SECTION5", "REPORT_FORMAT"]

#: The steps of :func:`run`, in order (its progress lines count them): what each one says, and
#: the function that writes its figures and report entries.
STEPS = (
    ("Figs. 1-2: log spiral, natural ends, then a linear radius target", _section4.figs_1_2),
    ("Fig. 5: fillets with four gradients at (0, 2, 4, 6) and (0, 1, 3, 4), and a clean fillet", _section3.fig_5),
    ("Figs. 7-8: points with gradients, under- and overdetermined", _section3.figs_7_8),
    ("Table 1: m = 2 ... 8 points with gradients, exact and inconsistent, beside the paper's §5", _table1.table_1),
    ("Fig. 9: smoothing g1-g4 and their iterations, the target, the faired curve", _section4.fig_9),
    ("Figs. 10-11: natural ends, four gradients, points with gradients", _section3.figs_10_11),
    ("Figs. 12-14: one quadratic radius target applied to all three curves", _section4.figs_12_14),
    (f"real curves: the E387 airfoil and a glyph run, faired within {100 * _real.REAL_TOLERANCE:g} % of their size",
     _real.real_curves),
    ("beyond the paper: S-curve with a curvature-space target, closed profile", _beyond.beyond_the_paper),
)


def run(out_dir: str | os.PathLike, *, force: bool = False, log: Callable[[str], None] | None = None) -> dict:
    """Run the whole demo and write figures, ``index.html`` and ``report.json`` to ``out_dir``.

    ``out_dir`` is created when missing.  An existing directory is reused when it is empty or
    holds an earlier demo (its ``report.json``); any other non-empty directory needs ``force``.
    ``log`` receives one progress line per step (default: silent).  Returns the report.
    """
    check_extras()  # before the first step: a missing extra fails at once
    say = log or (lambda s: None)
    out = Path(out_dir)
    prepare(out, force)
    demo = Demo(Writer(out, say))
    t_start = time.monotonic()
    for n, (title, step) in enumerate(STEPS, 1):
        say(f"[{n}/{len(STEPS)}] {title}")
        step(demo)
    report = {
        "format": REPORT_FORMAT,
        "version": 1,
        "examples": demo.examples,
        "table1": demo.table1,
        "figures": demo.writer.figures,
        "seconds": round(time.monotonic() - t_start, 2),
    }
    from ..io import atomic_write

    atomic_write(out / "report.json", json.dumps(jsonable(report), indent=1, allow_nan=False) + "\n", force=True)
    atomic_write(out / "index.html", page(report), force=True)
    say(f"wrote {len(demo.writer.figures)} figures, index.html and report.json to {out} in {report['seconds']:.1f} s")
    return report
