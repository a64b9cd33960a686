"""``fairspline interpolate``: a curve through given points (paper §3.1)."""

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

__all__ = ["Interpolate", "parse_gradient", "parse_magnitude", "given_gradients"]

def parse_gradient(text: str, option: str = "--gradient") -> tuple[int, list[float] | None]:
    """``I:DX,DY`` (a vector) or, for --gradient, ``I`` alone (a gradient estimated at point I)."""
    if ":" not in text:
        try:
            index = int(text)
        except ValueError:
            index = None
        if index is not None and option == "--gradient":
            return index, None
        shape = "I:DX,DY or I" if option == "--gradient" else "I:DX,DY"
        raise InvalidInputError(f"{option} must look like {shape} (e.g. 0:1,0.5); got {text!r}")
    try:
        i, rest = text.split(":", 1)
        vec = [float(v) for v in rest.split(",")]
        index = int(i)
    except ValueError:
        shape = "I:DX,DY or I" if option == "--gradient" else "I:DX,DY"
        raise InvalidInputError(f"{option} must look like {shape} (e.g. 0:1,0.5); got {text!r}") from None
    if len(vec) not in (2, 3) or not all(abs(v) < float("inf") for v in vec):
        raise InvalidInputError(f"{option} must give 2 or 3 finite components; got {text!r}")
    if option == "--gradient" and not any(vec):
        raise InvalidInputError(f"{option} must give a non-zero direction; got {text!r}")
    return index, vec


def given_gradients(args: argparse.Namespace) -> list[tuple[int, Any]]:
    """--gradient I:DX,DY as directions (length by the magnitude rule), --gradient-vector as exact dR/dt."""
    import numpy as np

    from ...generation import Gradient

    out: list[tuple[int, Any]] = []
    for text in args.gradient or []:
        i, vec = parse_gradient(text)
        out.append((i, None if vec is None else Gradient(i, direction=np.asarray(vec))))
    for text in args.gradient_vector or []:
        i, vec = parse_gradient(text, "--gradient-vector")
        out.append((i, Gradient(i, np.asarray(vec))))  # exact, whatever --magnitude says of the others
    return out


def parse_magnitude(text: str) -> str | float:
    """--magnitude: a rule name (passed on) or a number (an explicit |dR/dt|)."""
    try:
        return float(text)
    except ValueError:
        return text


def _check_once(given: list[tuple[int, Any]], m: int) -> None:
    """Each point gets at most one --gradient (-1 and m - 1 name the same point)."""
    seen: dict[int, int] = {}
    for i, _ in given:
        key = i % m if -m <= i < m else i  # out-of-range indices are reported by interpolate
        if key in seen:
            both = "" if seen[key] == i else f" (as {seen[key]} and {i})"
            raise InvalidInputError(f"--gradient must name each point once; got point {key} twice{both}")
        seen[key] = i


def _moved(old: int, new: int, value: Any) -> tuple[int, Any]:
    """A --gradient at point ``old`` of the file, moved to ``new`` (its place once --dedupe dropped repeats)."""
    import dataclasses

    if value is None or old == new:
        return new, value
    return new, dataclasses.replace(value, index=new)


def _gradient_options(args: argparse.Namespace, gradients: dict) -> dict[str, Any]:
    """The ``gradients`` and ``magnitude`` arguments of interpolate from the file and the options."""
    if args.auto_gradients and gradients:
        raise InvalidInputError("--auto-gradients must not be combined with given gradients; got both")
    kwargs: dict[str, Any] = {}
    if gradients:
        kwargs["gradients"] = gradients
    elif args.auto_gradients:
        kwargs["gradients"] = "auto"
    elif args.magnitude is not None:
        raise InvalidInputError(
            f"--magnitude must be used with gradients (--gradient, --gradient-vector, --auto-gradients or dx,dy columns); "
            f"got --magnitude {args.magnitude} alone"
        )
    if args.magnitude is not None:
        kwargs["magnitude"] = parse_magnitude(args.magnitude)
    return kwargs


@register
class Interpolate(Command):
    NAME = "interpolate"
    HELP = "curve through given points (paper §3.1: natural ends or four gradients)"
    EXAMPLES = f"""examples {DATA_NOTE}:
  fairspline interpolate logspiral.csv -o curve.json
  fairspline interpolate fillet7.csv -o fillet.json
  fairspline interpolate logspiral.csv --gradient 0:0,1 --gradient 1:-0.3,1 --gradient -2:1,-0.3 --gradient -1:1,0 -o g.json
  fairspline interpolate logspiral.csv --gradient-vector 0:0,1 --gradient-vector 1:-0.3,1 --gradient-vector -2:1,-0.3 --gradient-vector -1:1,0 -o gv.json
  fairspline interpolate logspiral.csv --parametrization uniform --gradient-vector 0:0,5 --gradient-vector 1:-1.5,5 --gradient-vector -2:10,-3 --gradient-vector -1:11,0 -o paper.json
  fairspline interpolate logspiral.csv --auto-gradients --magnitude paper -o auto.json
  fairspline interpolate closed_profile.csv --closed --parametrization centripetal -o closed.json
  cat logspiral.csv | fairspline interpolate - > piped.json

POINTS is a fairspline.points JSON file or a CSV with the header x,y (or x,y,dx,dy: rows with
empty dx,dy have no gradient; fillet7.csv has four), or an airfoil .dat, or whitespace x y
columns.  CSV may use , ; tab or | with quoted cells; header names in any case with units
("X (mm)") and extra columns, or no header (the first 2 or 3 numbers of each line).
--dedupe drops points that repeat the point before them.  --gradient I:DX,DY is a direction
at point I: its length comes from --magnitude (a rule or a number; default natural, the speed
of the natural-end curve there).
--gradient-vector I:DX,DY and the file's dx,dy columns are dR/dt (paper Eq. 15), used exactly
as given; a gradient far longer or shorter than the point spacing gets a warning (a unit
direction given as a vector kinks the curve).  Exactly four gradients make the system
determined (Fig. 4); a --gradient replaces the file's gradient at that point.
Knots: chord length by default, so t is close to arc length and dR/dt about a unit vector;
--parametrization uniform is the paper's t = point index, where dR/dt is about the point
spacing.  A file may name the knots its dx,dy are for (a comment line
"# parametrization=uniform", as the bundled paper figures do); it is then read with those."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("points", metavar="POINTS", help="points file (.json, .csv, .dat, .txt, .xyz, .dxf) or - for stdin")
        add_parametrization_option(p)
        p.add_argument("--closed", action="store_true", help="periodic curve through a closed point sequence")
        p.add_argument("--gradient", action="append", metavar="I:DX,DY",
                       help="a gradient DIRECTION at point I, not dR/dt: only its direction is used, its length comes "
                            "from --magnitude (default natural); I alone estimates the gradient there (repeatable; "
                            "negative I counts from the end: --gradient=-1:DX,DY).  For an exact dR/dt use --gradient-vector")
        p.add_argument("--gradient-vector", action="append", metavar="I:DX,DY",
                       help="an exact gradient dR/dt at point I (paper Eq. 15), used as given whatever --magnitude says "
                            "(repeatable; --gradient-vector=-1:DX,DY from the end)")
        p.add_argument("--auto-gradients", action="store_true", help="estimate four gradients at points 0, 1, m-2, m-1 (Fig. 4)")
        p.add_argument("--magnitude", default=None, metavar="RULE|NUMBER",
                       help="the length of the gradients given as directions (--gradient; with this option the file's "
                            "dx,dy columns too): a rule, paper (1/3 of the distance between the neighbours), bessel or "
                            "natural (the natural-end curve's speed), or a number; --gradient-vector stays exact")
        add_dedupe_option(p)
        add_output_options(p)

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        check_output(args.output, args.force, writes="curve")
        from ... import generation

        given = given_gradients(args)
        ps = read_points(args.points)
        m = len(ps.points)
        ps, index = curve_points(args, ps, args.points, closed=args.closed or ps.closed, command="interpolate")
        # --gradient I names point I of the file: where it is once --dedupe dropped repeats
        if len(ps.points) != m:
            given = [_moved(i, int(index[i]), v) if -m <= i < m else (i, v) for i, v in given]
        _check_once(given, len(ps.points))
        gradients = ps.gradient_dict
        gradients.update(dict(given))
        options = _gradient_options(args, gradients)
        parametrization = knot_spacing(args, ps, args.points, exact_gradients="magnitude" not in options)
        kwargs = {"parametrization": parametrization, "closed": args.closed or ps.closed, **options}
        res = generation.interpolate(ps.points, **kwargs)
        write_curve(res.curve, args.output, args.force, fit_meta(res, "interpolate"))
        info(args, fit_summary(res, "interpolate"))
        return EXIT_OK
