"""``fairspline export``: write a curve as STEP, IGES, DXF, 3dm, SVG or JSON."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK, positive
from .._registry import Command, register
from .._shared import add_output_options, info, read_curve

__all__ = ["Export"]


@register
class Export(Command):
    NAME = "export"
    HELP = "write a curve as STEP, IGES, DXF, 3dm, SVG or JSON"
    EXAMPLES = """examples:
  fairspline export curve.json --to step -o curve.step
  fairspline export curve.json --to dxf -o curve.dxf
  fairspline export curve.json --to svg --comb -o curve.svg

STEP, IGES, DXF and 3dm carry the exact clamped curve in its own degree; SVG is a cubic Bézier
approximation within --tolerance."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        p.add_argument("--to", required=True, choices=("json", "step", "iges", "dxf", "3dm", "svg"), help="output format")
        p.add_argument("--tolerance", type=positive, default=None, metavar="D",
                       help="SVG: certified maximum distance of the Bézier path from the curve, in curve units (default 1e-4 x size)")
        p.add_argument("--comb", action="store_true", help="SVG: draw the curvature comb too")
        add_output_options(p, required=True, out_help="output file")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        if args.output == "-":
            raise InvalidInputError("-o must name a file for export (CAD writers need a path); got '-'")
        curve = read_curve(args.curve)
        from ... import io as fio

        kwargs: dict[str, Any] = {"format": args.to, "force": args.force}
        if args.tolerance is not None:
            kwargs["tolerance"] = args.tolerance
        if args.comb:
            kwargs["comb"] = True
        fio.write_curve(curve, args.output, **kwargs)
        info(args, f"export: wrote {args.output} ({args.to})")
        return EXIT_OK
