"""``fairspline fair``: modify a curve toward a target distribution (paper Eqs. 17-20)."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK, int_option, positive
from .._registry import Command, register
from .._shared import (
    Progress,
    add_output_options,
    add_progress_option,
    add_target_options,
    check_output,
    check_target,
    chosen_target_option,
    created_by,
    info,
    read_curve,
    read_target,
    target_from_args,
    write_curve,
)

__all__ = ["Fair", "fair_summary"]

#: fair's options passed to :func:`fairspline.fair` when given; the stations and the limit value
#: serve the fairing as well as a target built from the options.
_FAIR_OPTIONS = ("ends", "tolerance", "max_iterations", "samples", "radius_limit")


def fair_summary(res: Any) -> str:
    """The stderr line of ``fair``: status, iterations, rms radius error after (and before)."""
    rms = float(res.rms_relative_error)
    line = f"fair: {res.status} after {res.iterations} iterations, radius error rms {rms:.3%}"
    if res.history:
        before = float(res.history[0].rms_relative_error)
        line += f" (from {before:.3%})"
    line += f", max {float(res.max_relative_error):.3%}"
    if res.history and rms > before * (1 + 1e-9):
        line += ("; worse than the input: the curve cannot follow this target (is its radius signed like the "
                 "curve's? across an inflection use --space curvature)")
    return line


def _target(args: argparse.Namespace, curve: Any) -> Any:
    """The target from --target FILE or from the target options (exactly one of the two)."""
    given = chosen_target_option(args) is not None
    if args.target is not None and given:
        raise InvalidInputError("--target must not be combined with another target option; got both")
    if args.target is None and not given:
        raise InvalidInputError("fair must have a target: --target FILE or one of --polynomial, --smooth, --arc, ...; got none")
    return read_target(args.target) if args.target is not None else target_from_args(args, curve, command="fair")


@register
class Fair(Command):
    NAME = "fair"
    HELP = "modify a curve toward a target distribution (paper Eqs. 17-20)"
    EXAMPLES = """examples (curve.json and target.json from the examples of interpolate and target):
  fairspline fair curve.json --target target.json -o faired.json
  fairspline fair curve.json --polynomial 1 --ends G0 --max-iterations 50 -o faired_g0.json
  fairspline fair curve.json --polynomial 1 --space curvature --tolerance 0.5 -o faired_close.json

Modifies the control points so the curve's radius of curvature follows the target (paper
Eqs. 17-20, damped least squares).  The summary line gives the rms radius error before and
after.  A progress bar is shown on stderr for runs longer than a second when stderr is a
terminal (--progress always|never to choose)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        p.add_argument("--target", metavar="TARGET.json", help="target file (from 'fairspline target') or -")
        add_target_options(p, required=False)
        p.add_argument("--ends", default=None, metavar="fixed-control-points|G0|G1|G2",
                       help="what stays at the ends: fixed-control-points (the paper, default: q0 and q_N-1), G0 (end points), "
                            "G1 (and tangents), G2 (and curvature)")
        p.add_argument("--tolerance", type=positive, default=None, metavar="D",
                       help="bound on how far the curve may move, in curve units (every control point stays within D; default: no bound)")
        p.add_argument("--max-iterations", type=int_option(0), default=None, metavar="N", help="iteration limit (default 100; 0 only reports the error)")
        add_progress_option(p)
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force)
        from ... import fairing
        from ..._jsonable import jsonable
        from ...io import json_

        curve = read_curve(args.curve)
        target = _target(args, curve)
        check_target(target)
        given = vars(args)
        kwargs = {name: given[name] for name in _FAIR_OPTIONS if given[name] is not None}
        progress = Progress(fairing.DEFAULT_MAX_ITERATIONS if args.max_iterations is None else args.max_iterations, args.progress)
        try:
            res = fairing.fair(curve, target, callback=progress, **kwargs)
        finally:
            progress.close()
        meta = {
            "created_by": created_by("fair"),
            "status": res.status,
            "iterations": int(res.iterations),
            "rms_relative_error": jsonable(float(res.rms_relative_error)),
            "max_relative_error": jsonable(float(res.max_relative_error)),
            "target": json_.target_to_dict(target),
        }
        write_curve(res.curve, args.output, args.force, meta)
        info(args, fair_summary(res))
        return EXIT_OK
