"""``fairspline target``: a target radius-of-curvature distribution (paper §4)."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK
from .._registry import Command, register
from .._shared import (
    TARGET_OPTIONS,
    TORSION_OPTIONS,
    add_output_options,
    add_target_options,
    add_torsion_options,
    check_output,
    chosen_target_option,
    chosen_torsion_option,
    info,
    read_curve,
    target_from_args,
    write_text,
)

__all__ = ["TargetCommand", "describe_target"]

_POWERS = ["", " s̄", " s̄²", " s̄³"] + [f" s̄^{k}" for k in range(4, 12)]


def describe_target(target: Any) -> str:
    """One line for the stderr summary, e.g. "polynomial in radius: ρ̂(s̄) = 10.9 + 9.4 s̄ + 6.44 s̄²";
    a space target names its curvature and torsion parts."""
    if getattr(target, "kind", None) == "space":
        ct, tt = target.curvature_target, target.torsion_target
        text = f"space curve: curvature {'free' if ct is None else describe_target(ct)}; torsion {'free' if tt is None else describe_target(tt)}"
        if target.torsion_weight != 1.0:
            text += f"; torsion weight {target.torsion_weight:g}"
        return text + (f" ({target.note})" if target.note else "")
    p = [float(x) for x in target.parameters]
    kind, space = target.kind, target.space
    if kind == "polynomial":
        sym = {"radius": "ρ̂", "torsion": "τ̂"}.get(space, "κ̂")
        terms = " + ".join(f"{c:.4g}{_POWERS[k]}" for k, c in enumerate(p)).replace("+ -", "- ")
        return f"polynomial in {space}: {sym}(s̄) = {terms}"
    if kind == "log_aesthetic" and space == "torsion":
        return f"log-aesthetic torsion: beta {p[0]:.4g}, μ̂ = 1/τ̂ from {p[1]:.6g} to {p[2]:.6g}"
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
    EXAMPLES = """examples (curve.json from 'fairspline interpolate logspiral.csv -o curve.json', helix.json from
'fairspline interpolate helix.csv -o helix.json'):
  fairspline target curve.json --polynomial 1 -o target.json
  fairspline target curve.json --polynomial 2 --space curvature -o quadratic.json
  fairspline target curve.json --smooth 5 --iterations 20 -o smooth.json
  fairspline target curve.json --coefficients 10 15 -o linear.json
  fairspline target curve.json --arc 25 -o arc.json
  fairspline target helix.json --torsion-polynomial 1 -o torsion.json
  fairspline target helix.json --polynomial 1 --torsion-constant 0.11 -o space.json
  fairspline target helix.json --helix 2,3 -o helix_target.json

A target is a radius-of-curvature distribution over normalized arc length s̄ in [0, 1] (paper
§4).  Radius-space fits leave out the stations whose |radius| reaches --radius-limit; across
an inflection use --space curvature.  Space curves (3D) also take one torsion option:
--torsion-constant T, --torsion-polynomial DEG, --torsion-smooth WINDOW (with --iterations),
--planar, or --helix RADIUS,PITCH (which sets the curvature too); alone, the curvature is left
free.  The target file is then of kind "space" (a curvature part and a torsion part)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        add_target_options(p, required=False)
        add_torsion_options(p)
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        if chosen_target_option(args) is None and chosen_torsion_option(args) is None:
            names = ["--" + dest.replace("_", "-") for dest in TARGET_OPTIONS] + list(TORSION_OPTIONS.values())
            raise InvalidInputError(f"one of {', '.join(names)} must be given; got none")
        check_output(args.output, args.force, writes="target")
        from ...io import json_

        curve = read_curve(args.curve)
        target = target_from_args(args, curve, command="target")
        write_text(args.output, json_.dumps(json_.target_to_dict(target)), args.force)
        info(args, f"target: {describe_target(target)}")
        return EXIT_OK
