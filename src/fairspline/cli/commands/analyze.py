"""``fairspline analyze``: the fairness report of a curve (SPEC.md §9)."""

from __future__ import annotations

import argparse
import json
from typing import Any, Callable

from .._parser import EXIT_OK, positive
from .._registry import Command, register
from .._shared import add_output_options, check_output, read_curve, write_text

__all__ = ["Analyze", "report_table"]


def _num(v: Any) -> str:
    """A report value as the table shows it: 6 significant digits, '—' for None."""
    if isinstance(v, bool) or v is None:
        return str(v).lower() if isinstance(v, bool) else "—"
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return str(v)


def _seq(values: list, limit: int = 6) -> str:
    text = ", ".join(_num(v) for v in values[:limit])
    return text + (f", ... ({len(values)} in all)" if len(values) > limit else "")


def _radius_row(lo: Any, hi: Any, lim: Any) -> list[tuple[str, str]]:
    if lim is not None and hi is not None and hi >= lim * (1 - 1e-12):
        text = f"min {_num(lo)}, max ≥ {_num(lim)} (capped at the limit value: κ ≈ 0 somewhere)"
    else:
        text = f"min {_num(lo)}, max {_num(hi)}" + (f" (limit value {_num(lim)})" if lim is not None else "")
    return [("radius ρ = 1/|κ|", text)]


def _located(n: Any, s: Any) -> str:
    """"N" or "N at s = s1, s2, ..." for inflections and extrema."""
    return f"{n}" + (f" at s = {_seq(s or [])}" if n else "")


def _extrema_rows(n: Any, s: Any, kappa: Any) -> list[tuple[str, str]]:
    rows = [("curvature extrema", _located(n, s))]
    return rows + [("  κ at the extrema", _seq(kappa))] if n and kappa else rows


#: The known report fields, in table order: (fields that start the row, all its fields, rows).
_KNOWN_ROWS: tuple[tuple[tuple[str, ...], tuple[str, ...], Callable[..., list[tuple[str, str]]]], ...] = (
    (("perimeter",), ("perimeter",), lambda p: [("perimeter (arc length)", f"{p:.10g}")]),
    (("min_curvature", "max_curvature"), ("min_curvature", "max_curvature"),
     lambda lo, hi: [("curvature κ", f"min {_num(lo)}, max {_num(hi)}")]),
    (("min_radius", "max_radius"), ("min_radius", "max_radius", "radius_limit"), _radius_row),
    (("n_inflections",), ("n_inflections", "inflections_s"), lambda n, s: [("inflections", _located(n, s))]),
    (("n_curvature_extrema",), ("n_curvature_extrema", "curvature_extrema_s", "curvature_extrema_kappa"), _extrema_rows),
    (("curvature_variation_energy",), ("curvature_variation_energy",), lambda e: [("∫ (dκ/ds)² ds", _num(e))]),
)


def _intervals(spans: Any) -> str:
    """Where the torsion is undefined: "none" or "s in [a, b], [c, d], ..."."""
    spans = list(spans or [])
    if not spans:
        return "none"
    text = ", ".join(f"[{_num(float(lo))}, {_num(float(hi))}]" for lo, hi in spans[:6])
    return "s in " + text + (f", ... ({len(spans)} in all)" if len(spans) > 6 else "") + " (κ ≈ 0 there)"


#: The rows of a space curve's report (SPEC §3): torsion, its sign changes, ∫τ² ds, planarity
#: and where the torsion is undefined.
_SPACE_ROWS: tuple[tuple[tuple[str, ...], tuple[str, ...], Callable[..., list[tuple[str, str]]]], ...] = (
    (("max_abs_torsion",), ("max_abs_torsion",), lambda t: [("torsion τ", f"max |τ| {_num(t)}")]),
    (("torsion_sign_changes_s",), ("torsion_sign_changes_s", "n_torsion_sign_changes"),
     lambda s, n: [("torsion sign changes", _located(len(s or []) if n is None else n, s))]),
    (("torsion_energy",), ("torsion_energy",), lambda e: [("∫ τ² ds", _num(e))]),
    (("planarity",), ("planarity",), lambda p: [("planarity", f"{_num(p)} (largest distance from the best-fit plane)")]),
    (("torsion_undefined_s",), ("torsion_undefined_s",), lambda spans: [("τ undefined", _intervals(spans))]),
)


def report_table(curve: Any, d: dict) -> list[str]:
    """The analyze report as aligned 'label  value' rows (known fields first, then the rest).

    A space curve (``d["dimension"] == 3``) adds the torsion rows, and its "inflections" are the
    zeros of the (unsigned) curvature: they are reported as such."""
    a, b = curve.domain
    space = d.get("dimension", curve.dimension) == 3
    rows = [("curve", f"degree {curve.degree}, {curve.n_control_points} control points, {curve.n_segments} segment{'s' if curve.n_segments != 1 else ''}, "
                      f"domain [{a:g}, {b:g}]" + (", space curve (3D)" if space else ""))]
    done: set[str] = {"dimension"}
    known = _KNOWN_ROWS + (_SPACE_ROWS if space else ())
    for starts, fields, make in known:
        if space and starts == ("n_inflections",):
            done.update(fields)
            rows += [("zeros of κ", _located(d.get("n_inflections"), d.get("inflections_s")))]
            continue
        if any(k in d for k in starts):
            done.update(fields)
            rows += make(*(d.get(k) for k in fields))
    rows += [(k, _seq(v) if isinstance(v, list) else _num(v)) for k, v in d.items() if k not in done]
    width = max(len(r[0]) for r in rows)
    return [f"{label.ljust(width)}  {value}" for label, value in rows]


@register
class Analyze(Command):
    NAME = "analyze"
    HELP = "fairness report: perimeter, curvature extrema, inflections, radius range (space curves: torsion)"
    EXAMPLES = """examples (curve.json from 'fairspline interpolate logspiral.csv -o curve.json'):
  fairspline analyze curve.json
  fairspline analyze curve.json --json -o report.json
  fairspline interpolate helix.csv -o helix.json                 # a space curve (x,y,z)
  fairspline analyze helix.json

Reports perimeter, curvature extrema and inflections, min/max radius and the fairness
integral of (dkappa/ds)^2 ds, in the curve's own units.  A space curve (3D) adds its torsion:
max |tau|, where tau changes sign, the integral of tau^2 ds, the planarity (largest distance
from the best-fit plane) and where tau is undefined (kappa ~ 0); its curvature is unsigned,
so it has zeros of kappa instead of inflections.  --json gives the same fields
(dimension, max_abs_torsion, torsion_sign_changes_s, torsion_energy, planarity,
torsion_undefined_s)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file (.json, or a CAD file) or - for stdin")
        p.add_argument("--json", action="store_true", help="machine-readable JSON instead of the table")
        p.add_argument("--radius-limit", type=positive, default=None, metavar="R",
                       help="cap for the reported maximum radius (default 10 x the curve's size)")
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force)
        curve = read_curve(args.curve)
        from ... import analysis
        from ...io import jsonable

        kwargs = {} if args.radius_limit is None else {"radius_limit": args.radius_limit}
        d = jsonable(analysis.analyze(curve, **kwargs).to_dict())
        if args.json:
            text = json.dumps(d, indent=1, allow_nan=False) + "\n"
        else:
            text = "\n".join(report_table(curve, d)) + "\n"
        write_text(args.output, text, args.force)
        return EXIT_OK
