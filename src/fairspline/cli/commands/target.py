"""``fairspline target``: a target radius-of-curvature distribution (paper §4)."""

from __future__ import annotations

import argparse
from typing import Any

from .._parser import EXIT_OK
from .._registry import Command, register
from .._shared import (
    add_output_options,
    add_target_options,
    check_output,
    info,
    read_curve,
    target_from_args,
    write_text,
)

__all__ = ["TargetCommand", "describe_target"]

_POWERS = ["", " s̄", " s̄²", " s̄³"] + [f" s̄^{k}" for k in range(4, 12)]


def describe_target(target: Any) -> str:
    """One line for the stderr summary, e.g. "polynomial in radius: ρ̂(s̄) = 10.9 + 9.4 s̄ + 6.44 s̄²"."""
    p = [float(x) for x in target.parameters]
    kind, space = target.kind, target.space
    if kind == "polynomial":
        sym = "ρ̂" if space == "radius" else "κ̂"
        terms = " + ".join(f"{c:.4g}{_POWERS[k]}" for k, c in enumerate(p)).replace("+ -", "- ")
        return f"polynomial in {space}: {sym}(s̄) = {terms}"
    if kind == "arc":
        return f"arc: ρ̂ = {p[0]:.6g}"
    if kind == "clothoid":
        return f"clothoid: κ̂ from {p[0]:.6g} to {p[1]:.6g}, linear in arc length"
    if kind == "log_aesthetic":
        return f"log-aesthetic: alpha {p[0]:.4g}, ρ̂ from {p[1]:.6g} to {p[2]:.6g}"
    if kind == "samples":
        return f"{len(target.values)} samples in {space} (smoothed or tabulated)"
    return repr(target)


@register
class TargetCommand(Command):
    NAME = "target"
    HELP = "make a target radius-of-curvature distribution (paper §4)"
    EXAMPLES = """examples (curve.json from 'fairspline interpolate logspiral.csv -o curve.json'):
  fairspline target curve.json --polynomial 1 -o target.json
  fairspline target curve.json --polynomial 2 --space curvature -o quadratic.json
  fairspline target curve.json --smooth 5 --iterations 20 -o smooth.json
  fairspline target curve.json --coefficients 10 15 -o linear.json
  fairspline target curve.json --arc 25 -o arc.json

A target is a radius-of-curvature distribution over normalized arc length s̄ in [0, 1] (paper
§4).  Radius-space fits leave out the stations whose |radius| reaches --radius-limit; across
an inflection use --space curvature."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        add_target_options(p, required=True)
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force)
        from ...io import json_

        curve = read_curve(args.curve)
        target = target_from_args(args, curve, command="target")
        write_text(args.output, json_.dumps(json_.target_to_dict(target)), args.force)
        info(args, f"target: {describe_target(target)}")
        return EXIT_OK
