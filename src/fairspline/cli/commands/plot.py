"""``fairspline plot``: the curve with its curvature comb, radius plot and distributions (paper §2.2)."""

from __future__ import annotations

import argparse
import io
import sys
from pathlib import Path
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK, int_option, positive
from .._registry import Command, register
from .._shared import add_output_options, check_output, info, is_terminal, read_curve, read_points, read_target

__all__ = ["Plot"]

FIGURE_SUFFIXES = (".png", ".svg", ".pdf")


def _check_figure_output(out: str, special: bool) -> None:
    """-o must name a figure file (or be - on a stdout that is not a terminal)."""
    if out != "-" and not special and Path(out).suffix.lower() not in FIGURE_SUFFIXES:
        raise InvalidInputError(f"-o must name a .png, .svg or .pdf file (or - for PNG on stdout); got {out!r}")
    if out == "-" and is_terminal(sys.stdout):
        raise InvalidInputError("-o must name a figure file (.png, .svg, .pdf) when stdout is a terminal; got none "
                                "(a PNG would be written to the terminal)")


@register
class Plot(Command):
    NAME = "plot"
    HELP = "draw the curve with curvature comb / radius plot and its distributions"
    EXAMPLES = """examples (the files from the examples of interpolate, fit, target and fair):
  fairspline plot curve.json -o curve.png
  fairspline plot faired.json --comb both --distribution --original curve.json --target target.json -o faired.png
  fairspline plot faired.json --comb radius --distribution radius --units mm -o faired.svg
  fairspline plot arch5.json --points arch5.csv --derivative --comb none -o derivative.png

Curvature comb outward, radius plot inward (capped at the limit value: capped lines are pale),
stations equally spaced in arc length, knots marked (every k-th above 100 knots), teeth beyond
1.5 x the automatic length clipped (--clip F, --no-clip) (paper §2.2).  The legend gives each
scale ("111 × κ": a line 111 units long per unit of curvature) and the radius cap, one value
for the radius plot and the radius graph.  The graph's range fits the curve plotted (not
--original, which may leave it: triangles at the edge mark where); it is sampled densely
where the curvature changes fast; --symlog gives it a symmetric-log curvature axis.

A space curve (3D) is drawn in a 3D view and its top, front and side projections: the
curvature comb outward along the principal normal, the torsion comb along the binormal (its
sign kept: negative torsion points along -B; crosses where the torsion is undefined), teeth
beyond 1.5 x the automatic length clipped; --distribution adds curvature over torsion against
arc length (a space curve comes from 'fairspline interpolate' on x,y,z points)."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("curve", metavar="CURVE", help="curve file or -")
        p.add_argument("--comb", choices=("curvature", "radius", "both", "none"), default="curvature", help="what to draw along the curve (default curvature)")
        p.add_argument("--distribution", nargs="?", const="both", default=None, choices=("curvature", "radius", "both"),
                       help="add the distribution graph against arc length (default when given: both)")
        p.add_argument("--target", metavar="TARGET.json", help="overlay this target (dotted) on the distribution graph (implies --distribution)")
        p.add_argument("--original", metavar="CURVE", help="overlay this original curve")
        p.add_argument("--points", metavar="POINTS", help="show given points (and their gradients)")
        p.add_argument("--derivative", action="store_true", help="first-derivative vectors turned 90° (Figs. 7-8)")
        p.add_argument("--radius-limit", type=positive, default=None, metavar="R",
                       help="cap for the radius plot and graph (default: 3 x the median radius, at most 10 x the curve's size)")
        p.add_argument("--samples", type=int_option(2, 100_000), default=None, metavar="N",
                       help="stations along the curve, equally spaced in arc length (default: 121, or 4 per "
                            "segment on longer curves)")
        p.add_argument("--scale", type=positive, default=None, metavar="K",
                       help="comb length per unit of curvature (default: the bulk of the comb is a quarter of the curve's size)")
        p.add_argument("--radius-scale", type=positive, default=None, metavar="K",
                       help="radius-plot length per unit of radius (default: automatic, like --scale)")
        p.add_argument("--clip", type=positive, default=None, metavar="F",
                       help="tooth clipping: draw comb and radius lines longer than F x the automatic length at that "
                            "length, pale, counted in the legend (default 1.5, as in the editor: a leading edge's "
                            "spike stays in the frame)")
        p.add_argument("--no-clip", dest="no_clip", action="store_true",
                       help="draw every comb and radius line in full (a spike's lines may leave the frame)")
        p.add_argument("--kappa-scale", choices=("auto", "linear", "symlog"), default="auto",
                       help="curvature axis of the distribution graph: symmetric-log for a spike in a curvature "
                            "graph alone (auto, default), always symmetric-log (a leading edge beside the bulk, "
                            "also beside the radius), or linear")
        p.add_argument("--symlog", dest="kappa_scale", action="store_const", const="symlog",
                       help="the same as --kappa-scale symlog")
        p.add_argument("--torsion-scale", type=positive, default=None, metavar="K",
                       help="space curves: torsion-comb length per unit of torsion (default: automatic, like --scale)")
        p.add_argument("--no-knots", dest="knots", action="store_false", help="do not mark the knots")
        p.add_argument("--all-knots", dest="knots", action="store_const", const="all",
                       help="mark every knot (default: every k-th above 100 knots, so the dots do not cover the curve)")
        p.add_argument("--units", default="units", help="length unit for the axis labels (default 'units')")
        p.add_argument("--title", default=None, help="figure title")
        p.add_argument("--dpi", type=int_option(20, 600), default=110, help="PNG resolution in dots per inch (default 110)")
        add_output_options(p, out_help="figure file .png, .svg or .pdf, or - for PNG on stdout")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        from ... import io as fio

        out = args.output
        special = out != "-" and fio.is_special(out)
        _check_figure_output(out, special)
        check_output(out, args.force)
        from ... import plot

        curve = read_curve(args.curve)
        target = read_target(args.target) if args.target else None
        original = read_curve(args.original) if args.original else None
        points = gradients = None
        if args.points:
            ps = read_points(args.points)
            points, gradients = ps.points, (ps.gradient_dict or None)
        # a target is drawn only in the distribution graph: asking for one asks for the graph
        distribution = args.distribution if args.distribution is not None or target is None else "both"
        fig = plot.figure_summary(curve, comb=None if args.comb == "none" else args.comb, distribution=distribution,
                                  target=target, original=original, points=points, gradients=gradients,
                                  derivative=args.derivative, radius_limit=args.radius_limit, units=args.units,
                                  title=args.title, samples=args.samples or plot.default_stations(curve),
                                  scale=args.scale, radius_scale=args.radius_scale, knots=args.knots,
                                  clip=_clip(args), torsion_scale=args.torsion_scale, kappa_scale=args.kappa_scale)
        if out != "-" and not special:
            plot.save_figure(fig, out, force=args.force, dpi=args.dpi)
        else:
            _write_in_place(fig, out, special, args.dpi)
        if out != "-":
            info(args, f"plot: wrote {out}")
        return EXIT_OK


def _clip(args: argparse.Namespace) -> float | None:
    """The tooth clipping asked for: --clip F, none with --no-clip, else the default."""
    from ... import plot

    if args.no_clip:
        if args.clip is not None:
            raise InvalidInputError(f"--clip must not be given with --no-clip; got --clip {args.clip:g}")
        return None
    return plot.DEFAULT_CLIP if args.clip is None else args.clip


def _write_in_place(fig: Any, out: str, special: bool, dpi: int) -> None:
    """The figure to stdout (PNG) or into a device or pipe (by its suffix, else PNG)."""
    from ... import io as fio

    buf = io.BytesIO()
    suffix = Path(out).suffix.lower().lstrip(".")
    fig.savefig(buf, format=suffix if special and suffix in ("png", "svg", "pdf") else "png", dpi=dpi)
    if special:
        fio.atomic_write(out, buf.getvalue())
    else:
        sys.stdout.buffer.write(buf.getvalue())
        sys.stdout.flush()
