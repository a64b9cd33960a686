"""What several commands of :mod:`fairspline.cli` share: option groups, input and output, progress.

Internal to the CLI package.  The option groups are defined once here (:func:`add_output_options`,
:func:`add_target_options`, :func:`add_progress_option`) and so are the helpers that read inputs
through :func:`fairspline.io.read_input`, write results to a file or ``-`` (stdout), build a
target from the target options through :func:`fairspline.targets.from_options`, and draw the
fairing's progress bar.  Library modules are imported inside the functions, so that importing
the CLI (and ``fairspline --version``) needs only the standard library.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from .. import __version__
from ..errors import FairsplineError, InvalidInputError
from ._parser import finite, int_option, nonzero, positive

__all__ = [
    "PROGRESS_DELAY",
    "POINTS_HINT",
    "TARGET_OPTIONS",
    "TORSION_OPTIONS",
    "add_output_options",
    "add_target_options",
    "add_torsion_options",
    "chosen_torsion_option",
    "add_progress_option",
    "chosen_target_option",
    "target_from_args",
    "read_curve",
    "read_points",
    "add_dedupe_option",
    "curve_points",
    "read_target",
    "check_output",
    "write_text",
    "write_curve",
    "info",
    "is_terminal",
    "created_by",
    "fit_meta",
    "fit_summary",
    "Progress",
    "byte_size",
    "apply_input_limit",
    "quiet_libraries",
]

#: Progress is shown only for fairing runs that last longer than this (seconds).
PROGRESS_DELAY = 1.0

#: Added to the message when a file of points is given where a curve is expected.
POINTS_HINT = "; points make a curve first: fairspline interpolate POINTS -o curve.json"


# ---------------------------------------------------------------------- option groups
def add_output_options(p: argparse.ArgumentParser, *, output: bool = True, required: bool = False,
                       out_help: str = "output file, or - for stdout") -> None:
    """``-o/--output`` (default ``-``, or ``required``) and ``--force``, then ``-q/--quiet``."""
    if required:
        p.add_argument("-o", "--output", required=True, metavar="FILE", help=out_help)
    elif output:
        p.add_argument("-o", "--output", default="-", metavar="FILE", help=out_help + " (default: -)")
    if output or required:
        p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary line on stderr")


#: The target options (argparse ``dest``) -> (``targets.from_options`` kind, the names its value
#: fills, the further options of the kind it passes on).  A kind with no further option has a
#: fixed space and samples nothing.
TARGET_OPTIONS: dict[str, tuple[str, tuple[str, ...], tuple[str, ...]]] = {
    "polynomial": ("polynomial_fit", ("degree",), ("space", "samples", "radius_limit")),
    # --samples and --radius-limit do not shape a polynomial given by its coefficients (fair uses them)
    "coefficients": ("polynomial", ("coefficients",), ("space",)),
    "smooth": ("smoothed", ("window",), ("iterations", "space", "samples", "radius_limit")),
    "arc": ("arc", ("radius",), ()),
    "clothoid": ("clothoid", ("curvature_start", "curvature_end"), ()),
    "log_aesthetic": ("log_aesthetic", ("alpha", "radius_start", "radius_end"), ()),
}


def add_target_options(p: argparse.ArgumentParser, *, required: bool) -> None:
    """The target options of ``target`` and ``fair``: one family (``required`` or not) and its settings."""
    g = p.add_argument_group("target (choose one)")
    x = g.add_mutually_exclusive_group(required=required)
    x.add_argument("--polynomial", type=int_option(1, 3, rule="1, 2 or 3 (linear, quadratic, cubic)"), metavar="DEG", help="least-squares fit of degree 1, 2 or 3 to the curve's distribution")
    x.add_argument("--coefficients", type=finite, nargs="+", metavar="C", help="polynomial in s̄ with these ascending coefficients")
    x.add_argument("--smooth", type=int_option(), metavar="WINDOW", help="Eq. (16) moving average over 3, 5, 7 or 9 stations")
    x.add_argument("--arc", type=nonzero, metavar="R", help="constant radius R (signed like the curve's radius)")
    x.add_argument("--clothoid", type=finite, nargs=2, metavar=("K0", "K1"), help="curvature linear in arc length, K0 to K1")
    x.add_argument("--log-aesthetic", type=finite, nargs=3, metavar=("ALPHA", "R0", "R1"), help="linear logarithmic curvature graph")
    g.add_argument("--iterations", type=int_option(0), default=None, metavar="K", help="smoothing iterations for --smooth (default 1)")
    g.add_argument("--space", choices=("auto", "radius", "curvature"), default=None,
                   help="fit / smooth in radius or curvature; default auto: radius where the curve has no inflection, "
                        "curvature where it has one (--coefficients: radius)")
    g.add_argument("--samples", type=int_option(2), default=None, metavar="M",
                   help="stations equally spaced in arc length for the fit or smoothing (fair: and for the fairing)")
    g.add_argument("--radius-limit", type=positive, default=None, metavar="R",
                   help="the radius limit value: |radius| is capped there (default 10 x the curve's size; fair: also the fairing's)")


#: The torsion options of ``target`` and ``fair`` (space curves), argparse ``dest`` -> option.
TORSION_OPTIONS: dict[str, str] = {
    "torsion_constant": "--torsion-constant",
    "torsion_polynomial": "--torsion-polynomial",
    "torsion_smooth": "--torsion-smooth",
    "planar": "--planar",
    "helix": "--helix",
}


def helix_option(text: str) -> tuple[float, float]:
    """``--helix RADIUS,PITCH``: a positive radius and a finite non-zero pitch (rise per turn;
    negative: left-handed)."""
    parts = str(text).split(",")
    try:
        r, h = (float(v) for v in parts) if len(parts) == 2 else (float("nan"), float("nan"))
    except ValueError:
        r = h = float("nan")
    if not (0 < r < float("inf")) or not (abs(h) < float("inf")) or h == 0:
        raise argparse.ArgumentTypeError(f"must be RADIUS,PITCH with RADIUS > 0 and a finite non-zero PITCH (e.g. 2,3); got {text!r}")
    return r, h


def add_torsion_options(p: argparse.ArgumentParser) -> None:
    """The torsion options of ``target`` and ``fair`` for space curves: one, beside a curvature
    option or alone (the curvature is then left free), and the torsion's weight."""
    g = p.add_argument_group("torsion (space curves: choose one, alone or beside a curvature option above)")
    x = g.add_mutually_exclusive_group()
    x.add_argument("--torsion-constant", type=finite, default=None, metavar="T",
                   help="constant torsion T (1 / curve units; the sign is the handedness)")
    x.add_argument("--torsion-polynomial", type=int_option(1, 3, rule="1, 2 or 3 (linear, quadratic, cubic)"), default=None,
                   metavar="DEG", help="least-squares fit of degree 1, 2 or 3 to the curve's torsion")
    x.add_argument("--torsion-smooth", type=int_option(), default=None, metavar="WINDOW",
                   help="Eq. (16) moving average of the curve's torsion over 3, 5, 7 or 9 stations (--iterations K times)")
    x.add_argument("--planar", action="store_const", const=True, default=None,
                   help="torsion zero everywhere: make the curve planar (curvature free unless a curvature option is given)")
    x.add_argument("--helix", type=helix_option, default=None, metavar="RADIUS,PITCH",
                   help="a circular helix: constant curvature r/(r²+c²) and torsion c/(r²+c²), c = PITCH/(2π) "
                        "(sets the curvature too: no curvature option)")
    g.add_argument("--torsion-weight", type=positive, default=None, metavar="W",
                   help="weight of the torsion residuals against the curvature ones (default 1)")


def chosen_torsion_option(args: argparse.Namespace) -> str | None:
    """The ``dest`` of the torsion option given (they are mutually exclusive), or None."""
    given = vars(args)
    return next((dest for dest in TORSION_OPTIONS if given.get(dest) is not None), None)


def add_progress_option(p: argparse.ArgumentParser) -> None:
    """``--progress auto|always|never`` for the bar drawn by :class:`Progress`."""
    p.add_argument("--progress", choices=("auto", "always", "never"), default="auto",
                   help="progress bar on stderr: auto = only on a terminal and after 1 s (default)")


# ---------------------------------------------------------------------- targets
def chosen_target_option(args: argparse.Namespace) -> str | None:
    """The ``dest`` of the target option given (they are mutually exclusive), or None."""
    given = vars(args)
    return next((dest for dest in TARGET_OPTIONS if given[dest] is not None), None)


def target_recipe(args: argparse.Namespace, *, command: str) -> tuple[str, dict[str, Any]] | None:
    """The target family and the options the command line gives it, checked; None without one.

    The checks here are about the command line's options (which ones go together); the
    values themselves, and every rule of a target (signs, windows, a non-zero radius on
    0 <= s_bar <= 1), are checked by the library (:func:`fairspline.targets.from_options`).
    """
    if args.iterations is not None and args.smooth is None and vars(args).get("torsion_smooth") is None:
        raise InvalidInputError(f"--iterations must be used with --smooth or --torsion-smooth; got --iterations {args.iterations} alone")
    dest = chosen_target_option(args)
    if dest is None:
        return None
    kind, fills, passes = TARGET_OPTIONS[dest]
    if not passes:
        # a torsion fit or smoothing samples the curve: --samples is theirs then
        sampled = vars(args).get("torsion_polynomial") is not None or vars(args).get("torsion_smooth") is not None
        _check_fixed_family(args, "--" + dest.replace("_", "-"), "fair" if sampled else command)
    value = vars(args)[dest]
    options = {fills[0]: value} if len(fills) == 1 else dict(zip(fills, value))
    options.update({name: vars(args)[name] for name in passes})
    return kind, options


def target_from_args(args: argparse.Namespace, curve: Any, *, command: str) -> Any:
    """The target the options describe; None without one.

    The curvature options build a :class:`~fairspline.targets.Target` through
    :func:`fairspline.targets.from_options`; a torsion option (space curves) makes it a
    :class:`~fairspline.targets.SpaceTarget` (:func:`fairspline.targets.space`, ``helix``,
    ``planar``), with the curvature left free when no curvature option is given.
    """
    from .. import targets

    recipe = target_recipe(args, command=command)
    curvature = None if recipe is None else targets.from_options(recipe[0], curve, **recipe[1])
    dest = chosen_torsion_option(args)
    weight = vars(args).get("torsion_weight")
    if dest is None:
        if weight is not None:
            raise InvalidInputError(f"--torsion-weight must be used with a torsion option ({', '.join(TORSION_OPTIONS.values())}); "
                                    f"got --torsion-weight {weight:g} alone")
        return curvature
    return _space_target(args, curve, curvature, dest, command, 1.0 if weight is None else weight)


def _space_target(args: argparse.Namespace, curve: Any, curvature: Any, dest: str, command: str, weight: float) -> Any:
    """The :class:`~fairspline.targets.SpaceTarget` of the torsion option ``dest``."""
    from .. import targets

    option = TORSION_OPTIONS[dest]
    dimension = int(curve.dimension)
    if dimension != 3:
        raise InvalidInputError(f"{option} must be used with a space curve (dimension 3); got dimension {dimension}")
    value = vars(args)[dest]
    sampled = dest in ("torsion_polynomial", "torsion_smooth")
    if curvature is None:
        if args.space is not None:
            raise InvalidInputError(f"--space must be used with a curvature option (the torsion has no radius space); got --space {args.space} with {option} alone")
        if not sampled and args.samples is not None and command == "target":
            raise InvalidInputError(f"--samples must not be given with {option} (nothing is sampled); got --samples {args.samples}")
    if dest == "helix":
        if curvature is not None:
            raise InvalidInputError(f"--helix must not be combined with --{chosen_target_option(args).replace('_', '-')} "  # type: ignore[union-attr]
                                    "(a helix sets the curvature too); got both")
        h = targets.helix(*value)
        return h if weight == 1.0 else targets.space(h.curvature_target, h.torsion_target, weight)
    if dest == "planar":
        if curvature is None and weight == 1.0:
            return targets.planar()
        torsion = targets.planar().torsion_target
    elif dest == "torsion_constant":
        torsion = targets.from_options("polynomial", coefficients=[value], quantity="torsion")
    else:
        fitted = {"samples": args.samples} if args.samples is not None else {}
        if dest == "torsion_polynomial":
            torsion = targets.from_options("polynomial_fit", curve, degree=value, quantity="torsion", **fitted)
        else:
            torsion = targets.from_options("smoothed", curve, window=value, iterations=args.iterations, quantity="torsion", **fitted)
    return targets.space(curvature, torsion, weight)


def _check_fixed_family(args: argparse.Namespace, option: str, command: str) -> None:
    """--space and (for ``target``) --samples would be ignored by a family with nothing to fit."""
    if args.space is not None:
        raise InvalidInputError(f"--space must not be given with {option} (its space is fixed); got --space {args.space}")
    if args.samples is not None and command == "target":
        raise InvalidInputError(f"--samples must not be given with {option} (nothing is sampled); got --samples {args.samples}")


# ---------------------------------------------------------------------- input / output
_UNITS = {"": 1, "k": 1024, "m": 1024**2, "g": 1024**3}


def byte_size(text: str) -> int:
    """``--max-input-size`` values: bytes, or with a suffix k, M, G (binary: 1M = 1048576).

    >>> byte_size("256M"), byte_size("1000"), byte_size("2g")
    (268435456, 1000, 2147483648)
    """
    value = str(text).strip().lower().removesuffix("b").removesuffix("i")
    unit = value[-1:] if value[-1:] in ("k", "m", "g") else ""
    try:
        number = float(value[: len(value) - len(unit)])
    except ValueError:
        number = -1.0
    if not number > 0 or number != number:
        raise argparse.ArgumentTypeError(f"must be a positive size like 100M or 2G; got {text!r}")
    return int(number * _UNITS[unit])


def apply_input_limit(args: argparse.Namespace) -> None:
    """Set the readers' size limit (:data:`fairspline.io.input_limits`) from ``--max-input-size``
    and the control-point limit (``fairspline.bspline.curve_limits``) from ``--max-control-points``."""
    size = getattr(args, "max_input_size", None)
    if size is not None:
        from .. import io as fio

        fio.input_limits.max_bytes = int(size)
    count = getattr(args, "max_control_points", None)
    if count is not None:
        from ..bspline import curve_limits

        curve_limits.max_control_points = int(count)


#: Third-party loggers that print on stderr (ezdxf warns about every odd DXF entity).
_LIBRARY_LOGGERS = ("ezdxf", "fontTools", "matplotlib", "PIL", "rhino3dm", "OCP", "uvicorn.error")


def quiet_libraries(debug: bool) -> None:
    """Silence the third-party loggers unless ``--debug``: stderr carries fairspline's own line only."""
    import logging

    for name in _LIBRARY_LOGGERS:
        logger = logging.getLogger(name)
        if debug:
            logger.setLevel(logging.DEBUG)
            continue
        logger.setLevel(logging.CRITICAL + 1)
def read_curve(source: str) -> Any:
    """A curve from a file or ``-``; a file of points says to run ``interpolate`` first."""
    from .. import io as fio
    from ..io.json_ import POINTS_FORMAT

    try:
        return fio.read_input(source, kind="curve", name="CURVE")
    except FairsplineError as exc:
        text = str(exc)
        if f"'{POINTS_FORMAT}'" in text or "got a CSV of points" in text:
            raise InvalidInputError(f"{text}{POINTS_HINT}") from exc
        raise


def read_points(source: str) -> Any:
    """A point set from a file or ``-`` (see :func:`fairspline.io.read_input`)."""
    from .. import io as fio

    return fio.read_input(source, kind="points")


def add_dedupe_option(p: argparse.ArgumentParser) -> None:
    """``--dedupe``: drop points that repeat the point before them (a curve cannot pass twice)."""
    p.add_argument("--dedupe", action="store_true",
                   help="drop each point equal to the one before it (and, closed, a last point equal to the first); "
                        "the count is printed")


def curve_points(args: argparse.Namespace, ps: Any, source: str, *, closed: bool, command: str) -> tuple[Any, Any]:
    """The point set a curve is made through: repeats dropped with ``--dedupe`` (the count on
    stderr), refused otherwise naming ``FILE:LINE``; too few points refused naming the file.
    Also where each point of the file went (``index[i]``, see
    :func:`fairspline.io.dedupe_with_index`), for indices such as ``--gradient I``."""
    import numpy as np

    from .. import io as fio

    name = "<stdin>" if source == "-" else source
    index = np.arange(len(ps.points))
    if getattr(args, "dedupe", False):
        m = len(ps.points)
        ps, index = fio.dedupe_with_index(ps, closed=closed)
        dropped = m - len(ps.points)
        if dropped:
            info(args, f"{command}: dropped {dropped} duplicate consecutive point{'s' if dropped != 1 else ''}")
    repeats = fio.repeated_points(ps, closed=closed)
    if repeats.size:
        i = int(repeats[0])
        j = 0 if closed and i == len(ps.points) - 1 and not (ps.points[i] == ps.points[i - 1]).all() else i - 1
        if ps.lines is not None:
            pair = f"line {int(ps.lines[j])} == line {int(ps.lines[i])}"
        else:
            pair = f"points[{j}] == points[{i}]"
        rule = ("must not repeat the first point at the end when closed (the closing segment is implied)" if j == 0 and i > 1
                else "must not repeat consecutively")
        raise InvalidInputError(f"{fio.point_location(ps, i, name)}: points {rule}; got {pair} == {ps.points[i].tolist()} "
                                "(--dedupe drops repeated points)")
    need = 3 if closed else 2
    if len(ps.points) < need:
        raise InvalidInputError(f"{name}: points must number at least {need}{' when closed' if closed else ''} to make a curve; "
                                f"got {len(ps.points)}")
    return ps, index


#: The knot spacing of ``interpolate`` and ``fit`` when neither ``--parametrization`` nor the
#: points file names one: chord length (as Rhino's InterpCrv, scipy's ``splprep``, OpenCASCADE).
DEFAULT_PARAMETRIZATION = "chord"


def add_parametrization_option(p: argparse.ArgumentParser) -> None:
    """``--parametrization``: the knot spacing; by default the points file's, else chord length."""
    p.add_argument("--parametrization", choices=("chord", "uniform", "centripetal"), default=None,
                   help="knot spacing: chord length (the default), uniform (the paper: t = point index) or "
                        "centripetal; a points file that names the knots its gradients are for "
                        "(# parametrization=uniform) is read with those unless this option says otherwise")


def knot_spacing(args: argparse.Namespace, ps: Any, source: str, *, exact_gradients: bool) -> str:
    """The parametrization of a curve through ``ps``: ``--parametrization``, else the one the
    file names for its gradients, else :data:`DEFAULT_PARAMETRIZATION`.  Gradients used as
    exact dR/dt on other knots than the file names get a warning: their lengths are for the
    file's parameter (dR/dt of t = point index is about the point spacing, of chord length
    about 1), so the curve overshoots or kinks there."""
    import warnings

    from ..errors import ParametrizationWarning

    named = getattr(ps, "parametrization", None)
    chosen = args.parametrization or named or DEFAULT_PARAMETRIZATION
    if named is not None and chosen != named and exact_gradients and ps.gradients is not None:
        name = "<stdin>" if source == "-" else source
        warnings.warn(
            f"{name} gives its gradients as dR/dt for {named} knots; on {chosen} knots they are used as given "
            f"and their lengths no longer match the parameter: drop --parametrization {chosen}, "
            "or read them as directions with --magnitude natural",
            ParametrizationWarning, stacklevel=2,
        )
    return chosen


def read_target(source: str) -> Any:
    """A target from a file or ``-``."""
    from .. import io as fio

    return fio.read_input(source, kind="target")


#: What a command that writes native JSON writes (``check_output(..., writes=...)``) and
#: where the other formats come from.
WRITES = {
    "curve": "the curve is written as fairspline JSON; figures: fairspline plot, STEP, IGES, DXF, 3dm, SVG: fairspline export",
    "target": "the target is written as fairspline JSON",
}


def check_output(path: str, force: bool, *, writes: str | None = None) -> None:
    """Refuse an existing output before any work is done (the write itself re-checks); with
    ``writes`` (a key of :data:`WRITES`), also an output name whose suffix is not ``.json``
    (no suffix, ``-`` and devices such as /dev/null are fine): a curve is never written
    silently as JSON into ``curve.jpg``."""
    if path == "-":
        return
    from pathlib import Path

    from .. import io as fio

    suffix = Path(path).suffix.lower()
    if writes is not None and suffix not in ("", ".json") and not fio.is_special(path):
        raise InvalidInputError(f"-o must end in .json ({WRITES[writes]}); got {path!r}")
    fio.check_overwrite(path, force)


def write_text(path: str, text: str, force: bool) -> None:
    """``text`` to stdout (``-``) or atomically to ``path``."""
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    from .. import io as fio

    fio.atomic_write(path, text, force=force)


def write_curve(curve: Any, path: str, force: bool, meta: dict) -> None:
    """A curve as fairspline JSON (with ``meta``) to ``path`` or stdout."""
    from ..io import json_

    write_text(path, json_.dumps(json_.curve_to_dict(curve, meta)), force)


def info(args: argparse.Namespace, text: str) -> None:
    """The one-line summary on stderr, unless ``--quiet``."""
    if not args.quiet:
        print(text, file=sys.stderr)


def is_terminal(stream: Any) -> bool:
    """Whether ``stream`` is a terminal; a stand-in stream without ``isatty`` is not one (callers
    and tests may replace sys.stdout and sys.stderr with minimal objects)."""
    isatty = getattr(stream, "isatty", None)
    return bool(isatty is not None and isatty())


def created_by(command: str) -> str:
    """The ``meta.created_by`` of a file written by ``command``."""
    return f"fairspline {__version__} {command}"


# ---------------------------------------------------------------------- interpolate / fit
def fit_meta(res: Any, command: str) -> dict:
    """The curve file's ``meta``: who wrote it and the §5 report of the solve."""
    from ..io import jsonable

    return {"created_by": created_by(command), **jsonable(res.to_dict())}


def fit_summary(res: Any, command: str) -> str:
    """The stderr line of ``interpolate`` and ``fit``: size, system, §5 errors, perimeter."""
    import numpy as np

    c = res.curve
    # the position error relative to the size of the points (their box diagonal): "exact" only
    # when the solve was exact and every point is met to FitResult.passes_through's tolerance
    extent = float(np.hypot.reduce(np.ptp(res.points, axis=0))) if len(res.points) else 0.0
    error = float(res.max_position_error)
    relative = error / extent if extent > 0 else float("nan")
    if res.exact and res.passes_through:
        status = "exact"
    elif res.exact:
        status = "not exact: the points are missed"
    else:
        status = "approximation"
    parts = [f"{command}: {c.n_control_points} control points, {c.n_segments} segment{'s' if c.n_segments != 1 else ''}",
             f"{res.system} system, {status}"]
    if error == error:
        rel = f" ({relative:.2g} of the point extent)" if relative == relative else ""
        parts.append(f"max position error {error:.3g}{rel}")
    if res.max_direction_error_deg == res.max_direction_error_deg:  # NaN: no gradients were given
        parts.append(f"max direction error {float(res.max_direction_error_deg):.3g}°")
    parts.append(f"perimeter {float(res.perimeter):.6g}")
    return ", ".join(parts)


# ---------------------------------------------------------------------- fair
class Progress:
    """A one-line progress bar on stderr, shown once a run has lasted PROGRESS_DELAY seconds.

    Called with each :class:`~fairspline.fairing.IterationInfo` (the fairing's ``callback``).
    """

    def __init__(self, total: int, mode: str, stream: Any = None) -> None:
        self.stream = stream or sys.stderr
        self.enabled = mode == "always" or (mode == "auto" and is_terminal(self.stream))
        self.delay = 0.0 if mode == "always" else PROGRESS_DELAY
        self.total = max(int(total), 1)
        self.start = time.monotonic()
        self.shown = False

    def __call__(self, info: Any) -> None:
        if not self.enabled or time.monotonic() - self.start < self.delay:
            return
        it = int(info.iteration)
        filled = int(round(24 * min(it / self.total, 1.0)))
        bar = "#" * filled + "." * (24 - filled)
        if info.status == "searching":  # automatic fairing: one trial of the smoothing weight
            step, err = "trial", ""
        else:
            step = "iteration"
            err = f"  rms {float(info.rms_relative_error):.3e}  max {float(info.max_relative_error):.3e}"
            if info.status == "coarse":  # the coarse-to-fine start of a long curve
                err += "  (from a coarser curve)"
        self.stream.write(f"\rfair [{bar}] {step} {it}/{self.total}{err}  {time.monotonic() - self.start:.1f} s   ")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()
