"""What the demo's steps share: the run's state (:class:`Demo`), the writer of figures, the
panel layout and shared scales of multi-panel figures, the records of the report, and the text
of the captions."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..errors import InvalidInputError
from ..io import jsonable

__all__ = ["FIT_LIMIT_FACTOR", "REPORT_FORMAT", "SECTION5_KEYS", "Demo", "Writer", "analysis_of", "cell", "check_extras",
           "extrema", "fairing_report", "figure_row", "fit_limit", "inflections", "pct", "prepare", "shared_legend",
           "shared_scales", "subscript", "tight_equal"]

#: The ``format`` of report.json, by which a later run knows an earlier demo's directory.
REPORT_FORMAT = "fairspline.demo"
#: The §5 figures of a generated curve (FitResult properties), in the paper's order.
SECTION5_KEYS = ("max_position_error", "mean_position_error", "max_direction_error_deg", "mean_direction_error_deg",
                 "perimeter")
#: Limit value used for the radius-space target fits of the demo, in multiples of the median
#: |radius| of the curve: natural ends (kappa = 0) send the radius towards infinity over the
#: end segments, and those stations must not steer a radius-space fit (SPEC.md §10).
FIT_LIMIT_FACTOR = 2.0


def check_extras() -> None:
    """Raise :class:`~fairspline.errors.MissingDependencyError` unless every extra the demo
    needs (matplotlib, ``fairspline[plot]``) is installed: before any step runs."""
    from ..plot import require_matplotlib

    require_matplotlib()


class Writer:
    """Saves the figures into the output directory and keeps their entries for the report."""

    def __init__(self, out: Path, log: Callable[[str], None]) -> None:
        self.out = out
        self.log = log
        self.figures: list[dict] = []

    def figure(self, fig: Any, name: str, title: str, caption: str, section: str) -> None:
        from ..plot import save_figure

        save_figure(fig, self.out / name, force=True, dpi=100)
        self.figures.append({"file": name, "title": title, "caption": caption, "section": section})
        self.log(f"  wrote {name}: {title}")


@dataclass
class Demo:
    """The state of one run that its steps share: the writer of the figures, the report's
    ``examples`` and ``table1``, and the curves that later steps take up again."""

    writer: Writer
    examples: dict[str, dict] = field(default_factory=dict)
    table1: list[dict] = field(default_factory=list)
    #: Figs. 1-2's natural-end spiral, smoothed and faired again in Fig. 9.
    spiral: Any = None
    #: Figs. 10-11's three generation methods (letter, label, result, gradients), modified in Figs. 12-14.
    methods: list = field(default_factory=list)

    def log(self, line: str) -> None:
        self.writer.log(line)


def prepare(out: Path, force: bool) -> None:
    """Create ``out``, or reuse it when it is empty or holds an earlier demo (else ``force``)."""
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


# ---------------------------------------------------------------------- figures
def figure_row(n: int, *, height: float = 4.6, width: float = 5.4) -> tuple[Any, list]:
    """A figure of ``n`` panels side by side and its axes."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * n, height), layout="constrained")
    axes = fig.subplots(1, n)
    return fig, list(np.atleast_1d(axes))


def shared_legend(fig: Any, ax: Any, ncol: int = 4) -> None:
    """Move the legend of ``ax`` (the first panel) below the whole figure, where it covers no
    panel's data."""
    leg = ax.get_legend()
    if leg is None:
        return
    handles, labels = leg.legend_handles, [t.get_text() for t in leg.get_texts()]
    leg.remove()
    fig.legend(handles, labels, loc="outside lower center", ncol=min(ncol, len(labels)), fontsize="small", frameon=False)


def shared_scales(curves: list, gradients: list | None = None) -> dict:
    """One comb scale, one radius-plot scale and limit, and one gradient-arrow scale for several
    panels, so that their lines can be compared line for line and one legend serves them all
    (the scales that fit the largest lines of every panel)."""
    from ..geometry import curve_extent, profile
    from ..plot import COMB_FRACTION, auto_comb_scale, display_radius_limit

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


def tight_equal(fig: Any, axes: list, height: float) -> None:
    """Panels of flat curves: let each axes box take the data's own aspect (no empty bands above
    and below), and give the figure the height that needs."""
    for ax in axes:
        ax.set_aspect("equal", adjustable="box")
    fig.set_figheight(height)


# ---------------------------------------------------------------------- report records
def fit_limit(curve: Any) -> float:
    """The limit value of the demo's radius-space fits: FIT_LIMIT_FACTOR × the median |radius| of
    the uncapped stations."""
    from ..geometry import profile

    prof = profile(curve, 201)
    free = np.abs(prof.radius[~prof.capped])
    return FIT_LIMIT_FACTOR * float(np.median(free)) if free.size else prof.radius_limit


def fairing_report(res: Any, target: Any, seconds: float) -> dict:
    """A fairing's entry in report.json."""
    return {
        "status": res.status,
        "iterations": int(res.iterations),
        "rms_relative_error": jsonable(float(res.rms_relative_error)),
        "max_relative_error": jsonable(float(res.max_relative_error)),
        "initial_rms_relative_error": jsonable(float(res.history[0].rms_relative_error)) if res.history else None,
        "target": target.to_dict(),
        "seconds": round(seconds, 3),
    }


def analysis_of(curve: Any) -> dict:
    """``fs.analyze(curve)`` as report.json holds it."""
    from ..analysis import analyze

    return jsonable(analyze(curve).to_dict())


# ---------------------------------------------------------------------- caption text
def subscript(i: int) -> str:
    """Subscript digits: 2 -> '₂'."""
    return str(i).translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))


def inflections(n: int) -> str:
    """ "1 inflection", "4 inflections"."""
    return f"{n} inflection{'' if n == 1 else 's'}"


def extrema(n: int) -> str:
    """ "1 curvature extremum", "3 curvature extrema"."""
    return f"{n} curvature extrem{'um' if n == 1 else 'a'}"


def pct(x: float) -> str:
    """A relative error as a percentage with two significant digits ("0.0021 %")."""
    return f"{100 * float(x):.2g} %"


def cell(x: Any, spec: str = ".3g") -> str:
    """A table cell: ``x`` formatted by ``spec``, or a dash for a missing value."""
    return "—" if x is None else format(x, spec)
