"""``fairspline fit``: a curve through or close to points that all have gradients (paper §3.2)."""

from __future__ import annotations

import argparse
from typing import Any

from ...errors import InvalidInputError
from .._parser import EXIT_OK
from .._registry import DATA_NOTE, Command, register
from .._shared import (
    add_dedupe_option,
    add_output_options,
    add_parametrization_option,
    check_output,
    curve_points,
    fit_meta,
    fit_summary,
    info,
    knot_spacing,
    read_points,
    write_curve,
)
from .interpolate import parse_magnitude

__all__ = ["Fit"]


@register
class Fit(Command):
    NAME = "fit"
    HELP = "curve through or close to points with gradients (paper §3.2, Table 1)"
    EXAMPLES = f"""examples {DATA_NOTE}:
  fairspline fit arch5.csv -o arch5.json
  fairspline fit arch3.csv -o arch3.json

Every point needs a gradient (CSV header x,y,dx,dy).  m = 2, 3 points: underdetermined, exact
(fairest solution); m = 4: determined, exact; m >= 5: overdetermined least squares, passes
close (paper §3.2, Table 1).  The §5 report is printed on stderr and stored in the curve's meta."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("points", metavar="POINTS_WITH_GRADIENTS", help="points file with dx,dy for every point, or -")
        add_parametrization_option(p)
        p.add_argument("--magnitude", default=None, metavar="RULE|NUMBER", help="rescale the gradients (see interpolate)")
        add_dedupe_option(p)
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force, writes="curve")
        from ... import generation

        ps = read_points(args.points)
        ps, _ = curve_points(args, ps, args.points, closed=False, command="fit")
        if not ps.has_all_gradients:
            missing = [i for i, g in enumerate(ps.gradients or [None] * len(ps.points)) if g is None]
            raise InvalidInputError(
                f"points must all have a gradient (columns dx,dy) for fit; got none at indices {missing[:8]}"
                + ("..." if len(missing) > 8 else "")
            )
        parametrization = knot_spacing(args, ps, args.points, exact_gradients=args.magnitude is None)
        kwargs: dict[str, Any] = {"parametrization": parametrization}
        if args.magnitude is not None:
            kwargs["magnitude"] = parse_magnitude(args.magnitude)
        res = generation.fit(ps.points, [ps.gradient_dict[i] for i in range(len(ps.points))], **kwargs)
        write_curve(res.curve, args.output, args.force, fit_meta(res, "fit"))
        info(args, fit_summary(res, "fit"))
        return EXIT_OK
