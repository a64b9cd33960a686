"""``fairspline fair``: modify a curve toward a target distribution (paper Eqs. 17-20), or fair it
automatically within a tolerance."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK, cli_words, int_option, positive
from .._registry import DATA_NOTE, Command, register
from .._shared import (
    Progress,
    add_output_options,
    add_progress_option,
    add_target_options,
    add_torsion_options,
    check_output,
    chosen_target_option,
    chosen_torsion_option,
    created_by,
    info,
    read_curve,
    read_points,
    read_target,
    target_from_args,
    write_curve,
)

__all__ = ["Fair", "fair_summary"]

#: fair's options passed to :func:`fairspline.fair` when given; the stations and the limit value
#: serve the fairing as well as a target built from the options.
_FAIR_OPTIONS = ("ends", "tolerance", "max_iterations", "samples", "radius_limit", "target_rtol")
#: The progress bar's length for automatic fairing (trials of the smoothing weight; about 30–50).
_AUTO_TRIALS = 50


def _percent(x: float) -> str:
    """A relative error as a percentage: 0.001%, 486%, 4.6e+305% or inf%."""
    if x != x or x in (float("inf"), float("-inf")):
        return f"{x}%"
    return f"{x:.3%}" if abs(x) < 1e4 else f"{100 * x:.3g}%"


def fair_summary(res: Any) -> str:
    """The stderr lines of ``fair``: what stopped it and the errors; then how far the curve moved
    and what changed in its fairness (perimeter, curvature extrema, inflections); then, when the
    result is worse than the input on one of these, a ``fair: warning:`` line saying which
    (:attr:`fairspline.FairingResult.warnings`)."""
    if res.automatic:
        line = f"fair: {res.status} ({res.reason})"
    else:
        rms = float(res.rms_relative_error)
        before = float(res.history[0].rms_relative_error)
        space = res.curve.dimension == 3  # the larger of the relative radius and torsion errors per station
        what = "radius and torsion error" if space else "radius error"
        line = f"fair: {res.status} after {res.iterations} iterations, {what} rms {_percent(rms)} (from {_percent(before)})"
        line += f", max {_percent(float(res.max_relative_error))}"
        if res.status != "converged":
            line += f": {cli_words(res.reason)}"
        if rms > before * (1 + 1e-9):
            line += "; worse than the input: the curve cannot follow this target" + (
                "" if space else " (is its radius signed like the curve's? across an inflection use --space curvature)")
    # what the result made worse (inflections or extrema added, an error that rose): said, exit 0
    said = "; ".join(res.warnings).replace(" of kappa", " of κ")
    warning = f"\nfair: warning: {said}" if said else ""
    moved = f"fair: moved at most {float(res.max_deviation):.4g}"
    if res.tolerance is not None:
        moved += f" (tolerance {float(res.tolerance):.4g})"
    moved += (f", perimeter {res.perimeter_before:.6g} -> {res.perimeter_after:.6g}, curvature extrema "
              f"{res.extrema_before} -> {res.extrema_after}, "
              # a space curve's curvature is unsigned: its "inflections" are the zeros of kappa
              f"{'zeros of κ' if res.curve.dimension == 3 else 'inflections'} {res.inflections_before} -> {res.inflections_after}")
    return line + "\n" + moved + warning


def _target(args: argparse.Namespace, curve: Any) -> Any:
    """The target from --target FILE or the target options; None (automatic) with --tolerance alone."""
    given = chosen_target_option(args) is not None or chosen_torsion_option(args) is not None
    if args.target is not None and given:
        raise InvalidInputError("--target must not be combined with another target option; got both")
    if args.target is None and not given:
        if args.tolerance is None:
            raise InvalidInputError(
                "fair must have a target (--target FILE or one of --polynomial, --smooth, --arc, ...) or --tolerance D "
                "for automatic fairing; got neither"
            )
        return None
    return read_target(args.target) if args.target is not None else target_from_args(args, curve, command="fair")


@register
class Fair(Command):
    NAME = "fair"
    HELP = "modify a curve toward a target distribution (paper Eqs. 17-20), or fair it within a tolerance"
    EXAMPLES = f"""examples (curve.json from the first example of interpolate; {DATA_NOTE[1:-1]}):
  fairspline fair curve.json --tolerance 0.5 -o fair_auto.json
  fairspline fair curve.json --tolerance 0.5 --points logspiral.csv --ends G1 -o fair_auto_g1.json
  fairspline fair curve.json --polynomial 1 -o faired.json
  fairspline fair curve.json --polynomial 1 --tolerance 0.5 -o faired_close.json
  fairspline fair curve.json --polynomial 1 --ends fixed-control-points -o faired_paper.json
  fairspline fair helix.json --helix 2,3 --samples 61 -o helix_faired.json   # helix.json: interpolate helix.csv
  fairspline fair helix.json --polynomial 1 --torsion-polynomial 1 --samples 61 -o helix_linear.json

With --tolerance D and no target: the fairest curve within D of the input (fewest curvature
extrema, then least variation of curvature), ends kept as --ends says (default G0: the end
points), no inflection added.  With a target: the control points move so the radius of
curvature follows it (paper Eqs. 17-20, damped least squares); --tolerance then bounds how far
the curve may move.  D is the measured distance between the curves (and from the --points),
in curve units.  The summary gives the status (converged only when the target is met), the
radius error, how far the curve moved, and the perimeter, curvature extrema and inflections
before and after; a 'fair: warning:' line says what the result made worse (inflections or
curvature extrema added, a radius error above the input's).  The exit status is 0 all the same.  Space curves (x,y,z) also take one torsion option (--torsion-constant T,
--torsion-polynomial DEG, --torsion-smooth WINDOW, --planar, --helix RADIUS,PITCH), alone (the
curvature is then free) or beside a curvature option; --ends G3 keeps the end torsion too.  A progress bar is shown on stderr for runs longer than a second when stderr
is a terminal (--progress always|never to choose)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        p.add_argument("--target", metavar="TARGET.json", help="target file (from 'fairspline target') or -")
        add_target_options(p, required=False)
        add_torsion_options(p)
        p.add_argument("--ends", default=None, metavar="G0|G1|G2|G3|fixed-control-points",
                       help="what stays at the ends: G0 (the end points, default), G1 (and the end derivatives R': tangents), "
                            "G2 (and curvature; "
                            "in 3D the curvature vector), G3 (and torsion, 3D), fixed-control-points (the paper's q0 and "
                            "q_N-1; the curve's ends may drift)")
        p.add_argument("--tolerance", type=positive, default=None, metavar="D",
                       help="largest distance the result may have from the input curve (and from --points), measured, "
                            "in curve units; without a target: automatic fairing within D")
        p.add_argument("--points", metavar="POINTS", default=None,
                       help="the given points the curve was made from: their distance to the result counts against --tolerance")
        p.add_argument("--target-rtol", type=positive, default=None, metavar="R",
                       help="rms relative radius error at which the target counts as met (default 0.01)")
        p.add_argument("--max-iterations", type=int_option(0), default=None, metavar="N", help="iteration limit (default 100; 0 only reports the error)")
        add_progress_option(p)
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force, writes="curve")
        from ... import fairing

        curve = read_curve(args.curve)
        target = _target(args, curve)
        points = None if args.points is None else read_points(args.points).points
        given = vars(args)
        kwargs = {name: given[name] for name in _FAIR_OPTIONS if given[name] is not None}
        total = _AUTO_TRIALS if target is None else (fairing.DEFAULT_MAX_ITERATIONS if args.max_iterations is None else args.max_iterations)
        progress = Progress(total, args.progress)
        try:
            res = fairing.fair(curve, target, points=points, callback=progress, **kwargs)
        finally:
            progress.close()
        meta = {"created_by": created_by("fair"), **res.to_dict(), "target": _target_document(res.target)}
        write_curve(res.curve, args.output, args.force, meta)
        info(args, fair_summary(res))
        return EXIT_OK


def _target_document(target: Any) -> dict:
    from ...io import json_

    return json_.target_to_dict(target)
