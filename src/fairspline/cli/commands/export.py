"""``fairspline export``: write a curve as STEP, IGES, DXF, 3dm, SVG or JSON."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK, positive
from .._registry import Command, register
from .._shared import add_output_options, check_output, info, read_curve

__all__ = ["Export"]


@register
class Export(Command):
    NAME = "export"
    HELP = "write a curve as STEP, IGES, DXF, 3dm, SVG or JSON"
    EXAMPLES = """examples:
  fairspline export curve.json --to step -o curve.step
  fairspline export curve.json --to dxf -o curve.dxf
  fairspline export curve.json --to svg --comb -o curve.svg
  fairspline export curve.json --fewest --tolerance 0.01 -o fewest.svg
  fairspline export curve.json -o curve.igs --units in

STEP, IGES, DXF and 3dm carry the exact clamped curve in its own degree; SVG is a cubic Bézier
approximation within --tolerance.  Without --to the format comes from the -o suffix.  Every CAD
file declares the same unit (--units, default mm); the numbers are written as they are."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        p.add_argument("--to", default=None, choices=("json", "step", "iges", "dxf", "3dm", "svg"),
                       help="output format (default: from the -o suffix: .json, .step/.stp, .iges/.igs, .dxf, .3dm, .svg)")
        p.add_argument("--units", default="mm", choices=("mm", "cm", "m", "in", "ft"),
                       help="length unit the STEP, IGES, DXF or 3dm file declares (default mm)")
        p.add_argument("--tolerance", type=positive, default=None, metavar="D",
                       help="SVG: certified maximum distance of the Bézier path from the curve, in curve units (default 1e-4 x size)")
        p.add_argument("--comb", action="store_true", help="SVG: draw the curvature comb too")
        p.add_argument("--fewest", action="store_true",
                       help="SVG: the fewest Bézier segments within --tolerance, nodes at extremes and inflections, "
                            "G2 joins (a measured error) instead of the certified conversion (one or more per knot span)")
        add_output_options(p, required=True, out_help="output file")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        if args.output == "-":
            raise InvalidInputError("-o must name a file for export (CAD writers need a path); got '-'")
        from ... import io as fio

        fmt = args.to
        if fmt is None:
            try:
                fmt = fio.format_from_path(args.output)
            except InvalidInputError:
                raise InvalidInputError(
                    f"-o must end in .json, .step, .stp, .iges, .igs, .dxf, .3dm or .svg when --to is not given; got {args.output!r}"
                ) from None
        check_output(args.output, args.force)  # before the work: a refusal is instant
        curve = read_curve(args.curve)
        kwargs: dict[str, Any] = {"format": fmt, "force": args.force}
        if fmt in ("step", "iges", "dxf", "3dm"):
            kwargs["units"] = args.units
        if args.tolerance is not None:
            kwargs["tolerance"] = args.tolerance
        if args.comb:
            kwargs["comb"] = True
        if args.fewest:
            if fmt != "svg":
                raise InvalidInputError(f"--fewest must go with an SVG output (the CAD formats carry the exact curve); got {fmt}")
            kwargs["fewest"] = True
        fio.write_curve(curve, args.output, **kwargs)
        info(args, f"export: wrote {args.output} ({fmt}{', ' + args.units if 'units' in kwargs else ''})")
        return EXIT_OK
