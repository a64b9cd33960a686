"""``fairspline import``: read a curve from a CAD file into fairspline JSON."""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from .._parser import EXIT_OK, int_option
from .._registry import Command, register
from .._shared import add_output_options, check_output, created_by, info, read_curve, write_curve

__all__ = ["Import"]


@register
class Import(Command):
    NAME = "import"
    HELP = "read a curve from a CAD file into fairspline JSON"
    EXAMPLES = """examples:
  fairspline import curve.step -o from_step.json
  fairspline import curve.dxf --index 0 -o from_dxf.json
  fairspline import drawing.dxf --name CONTOUR -o contour.json

Reads non-rational B-spline curves of any degree from .step/.stp, .iges/.igs, .dxf and .3dm
(the first curve, or the one chosen by --index or --name)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("file", metavar="FILE", help=".step/.stp, .iges/.igs, .dxf, .3dm or .json")
        p.add_argument("--index", type=int_option(0), default=None, metavar="N", help="which curve (0-based) when the file holds several")
        p.add_argument("--name", default=None, help="choose the curve by name or layer")
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force, writes="curve")
        kwargs: dict[str, Any] = {}
        if args.index is not None:
            kwargs["index"] = args.index
        if args.name is not None:
            kwargs["name"] = args.name
        if Path(args.file).suffix.lower() == ".json" and not kwargs:
            curve = read_curve(args.file)
        else:
            from ... import io as fio

            curve = fio.read_curve(args.file, **kwargs)
        write_curve(curve, args.output, args.force, {"created_by": created_by("import"), "source": os.path.basename(args.file)})
        info(args, f"import: {curve.n_control_points} control points, degree {curve.degree}")
        return EXIT_OK
