"""Command line interface: ``fairspline <command> ...`` (SPEC.md §9).

Every command reads files or ``-`` (stdin) and writes files or ``-`` (stdout).  Output files
are written atomically and never replace an existing file without ``--force``.  Bad input
(any :class:`~fairspline.errors.FairsplineError`, or an OS error on a user's file) is one
line on stderr and exit status 2; ``--debug`` shows the traceback instead.  Only numpy and
scipy are needed for ``fairspline --version``: everything else is imported by the command
that uses it.
"""

from __future__ import annotations

import argparse
import io as _stdio
import json
import os
import re
import sys
import time
import traceback
import warnings
from pathlib import Path
from typing import Any, Callable

from . import __version__
from .errors import FairsplineError, FormatError, InvalidInputError, MissingDependencyError

__all__ = ["main", "EXIT_OK", "EXIT_USAGE", "EXIT_ERROR"]

EXIT_OK = 0
#: Bad input: a usage error, a malformed file, a value that breaks a rule, a missing file.
EXIT_USAGE = 2
#: An unexpected internal error (a bug): the one-line message asks for --debug.
EXIT_ERROR = 1

#: Progress is shown only for fairing runs that last longer than this (seconds).
PROGRESS_DELAY = 1.0


class _UsageError(Exception):
    """argparse's complaint, raised instead of printing usage and exiting."""

    def __init__(self, prog: str, message: str) -> None:
        super().__init__(message)
        self.prog = prog
        self.message = message


def _quoted_list(text: str) -> str:
    return ", ".join(v.strip().strip("'\"") for v in text.split(","))


#: argparse's messages, rewritten into the "<name> must <rule>; got <actual>" form.
_ARGPARSE_REWRITES = (
    (r"argument (\S+): invalid choice: (.+?) \(choose from (.+)\)$",
     lambda m: f"{m[1]} must be one of {_quoted_list(m[3])}; got {m[2]}"),
    (r"argument (\S+): invalid int value: (.+)$", lambda m: f"{m[1]} must be an integer; got {m[2]}"),
    (r"argument (\S+): invalid float value: (.+)$", lambda m: f"{m[1]} must be a number; got {m[2]}"),
    (r"argument (\S+): expected one argument$", lambda m: f"{m[1]} must be followed by a value; got none"),
    (r"argument (\S+): expected (\d+) arguments$", lambda m: f"{m[1]} must be followed by {m[2]} values; got fewer"),
    (r"argument (\S+): expected at least one argument$", lambda m: f"{m[1]} must be followed by at least one value; got none"),
    (r"argument (\S+): not allowed with argument (\S+)$", lambda m: f"{m[1]} must not be combined with {m[2]}; got both"),
    (r"one of the arguments (.+) is required$", lambda m: f"one of {', '.join(m[1].split())} must be given; got none"),
    (r"the following arguments are required: (.+)$", lambda m: f"{m[1]} must be given (a file, or - for stdin); got none"),
    (r"unrecognized arguments: (.+)$", lambda m: f"arguments must be options of this command; got unrecognized {m[1]!r}"),
    (r"argument (\S+): (must .*)$", lambda m: f"{m[1]} {m[2]}"),  # our own type checks
)


def _usage_message(message: str) -> str:
    for pattern, fix in _ARGPARSE_REWRITES:
        m = re.match(pattern, message)
        if m:
            return fix(m)
    return message


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(self.prog, _usage_message(message))


# ---------------------------------------------------------------------- option value types
def _int_option(minimum: int | None = None, maximum: int | None = None, allowed: tuple[int, ...] | None = None,
                rule: str | None = None) -> Callable[[str], int]:
    """An argparse ``type`` for integers; the error reads "must <rule>; got <value>"."""
    if rule is None:
        rule = ("an integer" + (f" >= {minimum}" if minimum is not None and maximum is None else "")
                + (f" from {minimum} to {maximum}" if minimum is not None and maximum is not None else ""))

    def convert(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {rule}; got {text!r}") from None
        if (minimum is not None and v < minimum) or (maximum is not None and v > maximum) or (allowed and v not in allowed):
            raise argparse.ArgumentTypeError(f"must be {rule}; got {text!r}")
        return v

    return convert


def _float_option(rule: str = "a finite number", check: Callable[[float], bool] = lambda v: True) -> Callable[[str], float]:
    """An argparse ``type`` for finite floats (NaN and infinity are refused)."""

    def convert(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {rule}; got {text!r}") from None
        if not (v == v and abs(v) != float("inf")) or not check(v):
            raise argparse.ArgumentTypeError(f"must be {rule}; got {text!r}")
        return v

    return convert


_finite = _float_option()
_positive = _float_option("a finite number > 0", lambda v: v > 0)
_nonzero = _float_option("a finite non-zero number", lambda v: v != 0)


def _fmt(**kw: Any) -> dict:
    return dict(formatter_class=argparse.RawDescriptionHelpFormatter, **kw)


# ---------------------------------------------------------------------- input / output
def _read_text(path: str) -> str:
    if path == "-":
        return sys.stdin.read()
    with open(path, encoding="utf-8-sig") as fh:
        return fh.read()


def _read_curve(path: str) -> Any:
    """A curve from a fairspline JSON file, stdin (JSON), or a CAD file via fairspline.io."""
    from .io import json_

    hint = "; points make a curve first: fairspline interpolate POINTS -o curve.json"
    if path == "-":
        try:
            return json_.curve_from_dict(json_._parse(sys.stdin.read(), "<stdin>"), path="<stdin>")
        except FormatError as exc:
            if "'fairspline.points'" in str(exc):
                raise InvalidInputError(f"{exc}{hint}") from exc
            raise
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        raise InvalidInputError(f"{path}: CURVE must be a curve file (.json, .step, .iges, .dxf, .3dm); got a CSV of points{hint}")
    if suffix in (".json", ""):
        try:
            return json_.read_curve_json(path)
        except FormatError as exc:
            if "'fairspline.points'" in str(exc):
                raise InvalidInputError(f"{exc}{hint}") from exc
            raise
    return _io_function("read_curve")(path)


def _read_points(path: str) -> Any:
    """Points from JSON or CSV (stdin: JSON when it starts with '{', CSV otherwise)."""
    from .io import csv_, json_

    if path == "-":
        text = sys.stdin.read()
        if text.lstrip().startswith("{"):
            return json_.points_from_dict(json_._parse(text, "<stdin>"), path="<stdin>")
        return csv_.parse_points_csv(text, path="<stdin>")
    suffix = Path(path).suffix.lower()
    if suffix == ".json":
        return json_.read_points_json(path)
    if suffix == ".csv":
        return csv_.read_points_csv(path)
    if suffix == "":
        text = _read_text(path)
        if text.lstrip().startswith("{"):
            return json_.points_from_dict(json_._parse(text, path), path=path)
        return csv_.parse_points_csv(text, path=path)
    return _io_function("read_points")(path)


def _read_target(path: str) -> Any:
    from .io import json_

    if path == "-":
        return json_.target_from_dict(json_._parse(sys.stdin.read(), "<stdin>"), path="<stdin>")
    return json_.read_target_json(path)


def _io_function(name: str) -> Callable:
    from . import io as fio

    fn = getattr(fio, name, None)
    if fn is None:
        raise MissingDependencyError(f"{name} must be provided by fairspline.io (CAD formats); got a build without it")
    return fn


def _check_output(path: str, force: bool) -> None:
    """Refuse an existing output before any work is done (the write itself re-checks)."""
    if path != "-":
        from .io._files import check_overwrite

        check_overwrite(path, force)


def _write_text(path: str, text: str, force: bool) -> None:
    if path == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    from .io._files import atomic_write

    atomic_write(path, text, force=force)


def _write_curve(curve: Any, path: str, force: bool, meta: dict) -> None:
    from .io import json_

    _write_text(path, json_.dumps(json_.curve_to_dict(curve, meta)), force)


def _info(args: argparse.Namespace, text: str) -> None:
    if not getattr(args, "quiet", False):
        print(text, file=sys.stderr)


def _jsonable(value: Any) -> Any:
    """Plain-JSON copy of a report value (numpy scalars and arrays, NaN -> None)."""
    import math

    import numpy as np

    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


# ---------------------------------------------------------------------- option parsing
def _parse_gradient(text: str) -> tuple[int, list[float] | None]:
    """``I:DX,DY`` (an exact dR/dt) or ``I`` alone (a gradient estimated at point I)."""
    if ":" not in text:
        try:
            return int(text), None
        except ValueError:
            raise InvalidInputError(f"--gradient must look like I:DX,DY or I (e.g. 0:1,0.5); got {text!r}") from None
    try:
        i, rest = text.split(":", 1)
        vec = [float(v) for v in rest.split(",")]
        index = int(i)
    except ValueError:
        raise InvalidInputError(f"--gradient must look like I:DX,DY or I (e.g. 0:1,0.5); got {text!r}") from None
    if len(vec) not in (2, 3) or not all(abs(v) < float("inf") for v in vec):
        raise InvalidInputError(f"--gradient must give 2 or 3 finite components; got {text!r}")
    return index, vec


def _magnitude(text: str) -> str | float:
    """--magnitude: a rule name (passed on) or a number (an explicit |dR/dt|)."""
    try:
        return float(text)
    except ValueError:
        return text


def _add_common(p: argparse.ArgumentParser, *, output: bool = True, out_help: str = "output file, or - for stdout") -> None:
    if output:
        p.add_argument("-o", "--output", default="-", metavar="FILE", help=out_help + " (default: -)")
        p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary line on stderr")


def _add_target_options(p: argparse.ArgumentParser, *, required: bool) -> None:
    g = p.add_argument_group("target (choose one)")
    x = g.add_mutually_exclusive_group(required=required)
    x.add_argument("--polynomial", type=_int_option(1, 3, rule="1, 2 or 3 (linear, quadratic, cubic)"), metavar="DEG", help="least-squares fit of degree 1, 2 or 3 to the curve's distribution")
    x.add_argument("--coefficients", type=_finite, nargs="+", metavar="C", help="polynomial in s̄ with these ascending coefficients")
    x.add_argument("--smooth", type=_int_option(allowed=(3, 5, 7, 9), rule="3, 5, 7 or 9 (Eq. (16) g1 ... g4)"), metavar="WINDOW", help="Eq. (16) moving average over 3, 5, 7 or 9 stations")
    x.add_argument("--arc", type=_nonzero, metavar="R", help="constant radius R (signed like the curve's radius)")
    x.add_argument("--clothoid", type=_finite, nargs=2, metavar=("K0", "K1"), help="curvature linear in arc length, K0 to K1")
    x.add_argument("--log-aesthetic", type=_finite, nargs=3, metavar=("ALPHA", "R0", "R1"), help="linear logarithmic curvature graph")
    g.add_argument("--iterations", type=_int_option(0), default=None, metavar="K", help="smoothing iterations for --smooth (default 1)")
    g.add_argument("--space", choices=("radius", "curvature"), default=None, help="fit / smooth / coefficients in radius (default) or curvature")
    g.add_argument("--samples", type=_int_option(2), default=None, metavar="M",
                   help="stations equally spaced in arc length for the fit or smoothing (fair: and for the fairing)")
    g.add_argument("--radius-limit", type=_positive, default=None, metavar="R",
                   help="the radius limit value: |radius| is capped there (default 10 x the curve's size; fair: also the fairing's)")


def _build_target(args: argparse.Namespace, curve: Any) -> Any:
    from . import targets as T

    if args.iterations is not None and args.smooth is None:
        raise InvalidInputError(f"--iterations must be used with --smooth; got --iterations {args.iterations} alone")
    fixed = next((o for o, v in (("--arc", args.arc), ("--clothoid", args.clothoid), ("--log-aesthetic", args.log_aesthetic))
                  if v is not None), None)
    if fixed and args.space is not None:
        raise InvalidInputError(f"--space must not be given with {fixed} (its space is fixed); got --space {args.space}")
    if fixed and args.samples is not None and getattr(args, "command", None) == "target":
        raise InvalidInputError(f"--samples must not be given with {fixed} (nothing is sampled); got --samples {args.samples}")
    space = args.space or "radius"
    extra = {}
    if args.samples is not None:
        extra["samples"] = args.samples
    if args.radius_limit is not None:
        extra["radius_limit"] = args.radius_limit
    if args.polynomial is not None:
        return T.polynomial_fit(curve, args.polynomial, space=space, **extra)
    if args.coefficients is not None:
        return T.polynomial(args.coefficients, space=space)
    if args.smooth is not None:
        return T.smoothed(curve, args.smooth, 1 if args.iterations is None else args.iterations, space=space, **extra)
    if args.arc is not None:
        return T.arc(args.arc)
    if args.clothoid is not None:
        return T.clothoid(*args.clothoid)
    if args.log_aesthetic is not None:
        _, r0, r1 = args.log_aesthetic
        if r0 == 0 or r1 == 0 or (r0 > 0) != (r1 > 0):
            raise InvalidInputError(f"--log-aesthetic R0 and R1 must be non-zero with the same sign; got {r0:g} and {r1:g}")
        return T.log_aesthetic(*args.log_aesthetic)
    return None


def _check_target(target: Any) -> None:
    """A target the fairing can follow: finite curvature (a non-zero radius) on 0 <= s̄ <= 1."""
    import numpy as np

    s_bar = np.linspace(0.0, 1.0, 1001)
    with np.errstate(all="ignore"):
        k = np.asarray(target.curvature(s_bar), dtype=float)
    bad = ~np.isfinite(k)
    if bad.any():
        i = int(np.argmax(bad))
        raise InvalidInputError(
            f"target must have a non-zero radius (finite curvature) on 0 <= s̄ <= 1; got radius 0 at s̄ = {s_bar[i]:.3g}"
        )


def _describe_target(target: Any) -> str:
    """One line for the stderr summary, e.g. "polynomial in radius: ρ̂(s̄) = 10.9 + 9.4 s̄ + 6.44 s̄²"."""
    p = [float(x) for x in getattr(target, "parameters", [])]
    kind, space = getattr(target, "kind", "?"), getattr(target, "space", "radius")
    sym = "ρ̂" if space == "radius" else "κ̂"
    if kind == "polynomial":
        powers = ["", " s̄", " s̄²", " s̄³"] + [f" s̄^{k}" for k in range(4, 12)]
        terms = " + ".join(f"{c:.4g}{powers[k]}" for k, c in enumerate(p)).replace("+ -", "- ")
        return f"polynomial in {space}: {sym}(s̄) = {terms}"
    if kind == "arc":
        return f"arc: ρ̂ = {p[0]:.6g}"
    if kind == "clothoid":
        return f"clothoid: κ̂ from {p[0]:.6g} to {p[1]:.6g}, linear in arc length"
    if kind == "log_aesthetic":
        return f"log-aesthetic: alpha {p[0]:.4g}, ρ̂ from {p[1]:.6g} to {p[2]:.6g}"
    if kind == "samples":
        return f"{len(getattr(target, 'values', []))} samples in {space} (smoothed or tabulated)"
    return repr(target)


def _any_target_option(args: argparse.Namespace) -> bool:
    return any(getattr(args, k) is not None for k in ("polynomial", "coefficients", "smooth", "arc", "clothoid", "log_aesthetic"))


# ---------------------------------------------------------------------- commands
def _fit_meta(res: Any, command: str) -> dict:
    keys = ("system", "exact", "passes_through", "max_position_error", "mean_position_error",
            "max_direction_error_deg", "mean_direction_error_deg", "perimeter", "condition", "rank")
    meta = {"created_by": f"fairspline {__version__} {command}"}
    if callable(getattr(res, "to_dict", None)):
        meta.update(_jsonable(res.to_dict()))
        return meta
    for k in keys:
        v = getattr(res, k, None)
        if v is not None and not callable(v):
            meta[k] = _jsonable(v)
    return meta


def _fit_summary(res: Any, command: str) -> str:
    c = res.curve
    parts = [f"{command}: {c.n_control_points} control points, {c.n_segments} segment{'s' if c.n_segments != 1 else ''}"]
    if getattr(res, "system", None):
        parts.append(f"{res.system} system, {'exact' if res.exact else 'approximation'}")
    for name, label, unit in (("max_position_error", "max position error", ""), ("max_direction_error_deg", "max direction error", "°")):
        v = getattr(res, name, None)
        if v is not None and v == v:  # NaN: no gradients were given
            parts.append(f"{label} {float(v):.3g}{unit}")
    v = getattr(res, "perimeter", None)
    if v is not None:
        parts.append(f"perimeter {float(v):.6g}")
    return ", ".join(parts)


def cmd_interpolate(args: argparse.Namespace) -> int:
    _check_output(args.output, args.force)
    from . import generation

    given = [_parse_gradient(text) for text in args.gradient or []]
    ps = _read_points(args.points)
    m = len(ps.points)
    seen: dict[int, int] = {}
    for i, _ in given:
        key = i % m if -m <= i < m else i  # out-of-range indices are reported by interpolate
        if key in seen:
            both = "" if seen[key] == i else f" (as {seen[key]} and {i})"
            raise InvalidInputError(f"--gradient must name each point once; got point {key} twice{both}")
        seen[key] = i
    gradients = ps.gradient_dict
    gradients.update(dict(given))
    kwargs: dict[str, Any] = {"parametrization": args.parametrization, "closed": args.closed or ps.closed}
    if args.auto_gradients and gradients:
        raise InvalidInputError("--auto-gradients must not be combined with given gradients; got both")
    if gradients:
        kwargs["gradients"] = gradients
    elif args.auto_gradients:
        kwargs["gradients"] = "auto"
    elif args.magnitude is not None:
        raise InvalidInputError(
            f"--magnitude must be used with gradients (--gradient, --auto-gradients or dx,dy columns); got --magnitude {args.magnitude} alone"
        )
    if args.magnitude is not None:
        kwargs["magnitude"] = _magnitude(args.magnitude)
    res = generation.interpolate(ps.points, **kwargs)
    _write_curve(res.curve, args.output, args.force, _fit_meta(res, "interpolate"))
    _info(args, _fit_summary(res, "interpolate"))
    return EXIT_OK


def cmd_fit(args: argparse.Namespace) -> int:
    _check_output(args.output, args.force)
    from . import generation

    ps = _read_points(args.points)
    if not ps.has_all_gradients:
        missing = [i for i, g in enumerate(ps.gradients or [None] * len(ps.points)) if g is None]
        raise InvalidInputError(
            f"points must all have a gradient (columns dx,dy) for fit; got none at indices {missing[:8]}"
            + ("..." if len(missing) > 8 else "")
        )
    kwargs: dict[str, Any] = {"parametrization": args.parametrization}
    if args.magnitude is not None:
        kwargs["magnitude"] = _magnitude(args.magnitude)
    res = generation.fit(ps.points, [ps.gradient_dict[i] for i in range(len(ps.points))], **kwargs)
    _write_curve(res.curve, args.output, args.force, _fit_meta(res, "fit"))
    _info(args, _fit_summary(res, "fit"))
    return EXIT_OK


def _num(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return str(v).lower() if isinstance(v, bool) else "—"
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, list):
        return "[" + ", ".join(_num(x) for x in v) + "]"
    return str(v)


def _analysis_table(curve: Any, d: dict) -> list[str]:
    """The analyze report as aligned 'label  value' rows (known fields first, then the rest)."""
    a, b = curve.domain
    rows = [("curve", f"degree {curve.degree}, {curve.n_control_points} control points, {curve.n_segments} segment{'s' if curve.n_segments != 1 else ''}, "
                      f"domain [{a:g}, {b:g}]")]
    done = set()

    def take(*keys: str) -> list:
        done.update(keys)
        return [d.get(k) for k in keys]

    def seq(values: list, limit: int = 6) -> str:
        text = ", ".join(_num(v) for v in values[:limit])
        return text + (f", ... ({len(values)} in all)" if len(values) > limit else "")

    if "perimeter" in d:
        rows.append(("perimeter (arc length)", f"{take('perimeter')[0]:.10g}"))
    if "min_curvature" in d or "max_curvature" in d:
        lo, hi = take("min_curvature", "max_curvature")
        rows.append(("curvature κ", f"min {_num(lo)}, max {_num(hi)}"))
    if "min_radius" in d or "max_radius" in d:
        lo, hi, lim = take("min_radius", "max_radius", "radius_limit")
        if lim is not None and hi is not None and hi >= lim * (1 - 1e-12):
            text = f"min {_num(lo)}, max ≥ {_num(lim)} (capped at the limit value: κ ≈ 0 somewhere)"
        else:
            text = f"min {_num(lo)}, max {_num(hi)}" + (f" (limit value {_num(lim)})" if lim is not None else "")
        rows.append(("radius ρ = 1/|κ|", text))
    if "n_inflections" in d:
        n, s_ = take("n_inflections", "inflections_s")
        rows.append(("inflections", f"{n}" + (f" at s = {seq(s_ or [])}" if n else "")))
    if "n_curvature_extrema" in d:
        n, s_, k = take("n_curvature_extrema", "curvature_extrema_s", "curvature_extrema_kappa")
        rows.append(("curvature extrema", f"{n}" + (f" at s = {seq(s_ or [])}" if n else "")))
        if n and k:
            rows.append(("  κ at the extrema", seq(k)))
    if "curvature_variation_energy" in d:
        rows.append(("∫ (dκ/ds)² ds", _num(take("curvature_variation_energy")[0])))
    for k, v in d.items():
        if k not in done:
            rows.append((k, seq(v) if isinstance(v, list) else _num(v)))
    width = max(len(r[0]) for r in rows)
    return [f"{label.ljust(width)}  {value}" for label, value in rows]


def cmd_analyze(args: argparse.Namespace) -> int:
    curve = _read_curve(args.curve)
    from . import analysis

    kwargs = {} if args.radius_limit is None else {"radius_limit": args.radius_limit}
    d = _jsonable(analysis.analyze(curve, **kwargs).to_dict())
    if args.json:
        text = json.dumps(d, indent=1, allow_nan=False) + "\n"
    else:
        text = "\n".join(_analysis_table(curve, d)) + "\n"
    _write_text(args.output, text, args.force)
    return EXIT_OK


def cmd_target(args: argparse.Namespace) -> int:
    _check_output(args.output, args.force)
    from .io import json_

    curve = _read_curve(args.curve)
    target = _build_target(args, curve)
    _check_target(target)
    _write_text(args.output, json_.dumps(json_.target_to_dict(target)), args.force)
    _info(args, f"target: {_describe_target(target)}")
    return EXIT_OK


class _Progress:
    """A one-line progress bar on stderr, shown once a run has lasted PROGRESS_DELAY seconds."""

    def __init__(self, total: int, mode: str, stream: Any = None) -> None:
        self.stream = stream or sys.stderr
        isatty = getattr(self.stream, "isatty", lambda: False)()
        self.enabled = mode == "always" or (mode == "auto" and isatty)
        self.delay = 0.0 if mode == "always" else PROGRESS_DELAY
        self.total = max(int(total), 1)
        self.start = time.monotonic()
        self.shown = False

    def __call__(self, info: Any) -> None:
        if not self.enabled or time.monotonic() - self.start < self.delay:
            return
        get = (lambda k: info.get(k)) if isinstance(info, dict) else (lambda k: getattr(info, k, None))
        it = int(get("iteration") or 0)
        frac = min(it / self.total, 1.0)
        bar = "#" * int(round(24 * frac)) + "." * (24 - int(round(24 * frac)))
        rms, mx = get("rms_relative_error"), get("max_relative_error")
        err = ""
        if rms is not None:
            err += f"  rms {float(rms):.3e}"
        if mx is not None:
            err += f"  max {float(mx):.3e}"
        self.stream.write(f"\rfair [{bar}] iteration {it}/{self.total}{err}  {time.monotonic() - self.start:.1f} s   ")
        self.stream.flush()
        self.shown = True

    def close(self) -> None:
        if self.shown:
            self.stream.write("\n")
            self.stream.flush()


def _fair_summary(res: Any) -> str:
    """The stderr line of ``fair``: status, iterations, rms radius error after (and before)."""
    rms = float(res.rms_relative_error)
    line = f"fair: {res.status} after {res.iterations} iterations, radius error rms {rms:.3%}"
    history = getattr(res, "history", None)
    if history:
        before = float(history[0].rms_relative_error)
        line += f" (from {before:.3%})"
    line += f", max {float(res.max_relative_error):.3%}"
    if history and rms > before * (1 + 1e-9):
        line += ("; worse than the input: the curve cannot follow this target (is its radius signed like the "
                 "curve's? across an inflection use --space curvature)")
    return line


def cmd_fair(args: argparse.Namespace) -> int:
    _check_output(args.output, args.force)
    from . import fairing
    from .io import json_

    curve = _read_curve(args.curve)
    if args.target is not None and _any_target_option(args):
        raise InvalidInputError("--target must not be combined with another target option; got both")
    if args.target is None and not _any_target_option(args):
        raise InvalidInputError("fair must have a target: --target FILE or one of --polynomial, --smooth, --arc, ...; got none")
    target = _read_target(args.target) if args.target is not None else _build_target(args, curve)
    _check_target(target)
    kwargs: dict[str, Any] = {}
    if args.ends is not None:
        kwargs["ends"] = args.ends
    if args.tolerance is not None:
        kwargs["tolerance"] = args.tolerance
    if args.max_iterations is not None:
        kwargs["max_iterations"] = args.max_iterations
    # the stations and the limit value serve the fairing as well as the target built here
    if args.samples is not None:
        kwargs["samples"] = args.samples
    if args.radius_limit is not None:
        kwargs["radius_limit"] = args.radius_limit
    total = args.max_iterations if args.max_iterations is not None else getattr(fairing, "DEFAULT_MAX_ITERATIONS", 100)
    progress = _Progress(total, args.progress)
    try:
        res = fairing.fair(curve, target, callback=progress, **kwargs)
    finally:
        progress.close()
    meta = {
        "created_by": f"fairspline {__version__} fair",
        "status": res.status,
        "iterations": int(res.iterations),
        "rms_relative_error": _jsonable(float(res.rms_relative_error)),
        "max_relative_error": _jsonable(float(res.max_relative_error)),
        "target": json_.target_to_dict(target),
    }
    _write_curve(res.curve, args.output, args.force, meta)
    _info(args, _fair_summary(res))
    return EXIT_OK


def cmd_plot(args: argparse.Namespace) -> int:
    from .io._files import atomic_write, is_special

    out = args.output
    special = out != "-" and is_special(out)
    if out != "-" and not special and Path(out).suffix.lower() not in (".png", ".svg", ".pdf"):
        raise InvalidInputError(f"-o must name a .png, .svg or .pdf file (or - for PNG on stdout); got {out!r}")
    if out == "-" and getattr(sys.stdout, "isatty", lambda: False)():
        raise InvalidInputError("-o must name a figure file (.png, .svg, .pdf) when stdout is a terminal; got none "
                                "(a PNG would be written to the terminal)")
    _check_output(out, args.force)
    from . import plot

    curve = _read_curve(args.curve)
    target = _read_target(args.target) if args.target else None
    original = _read_curve(args.original) if args.original else None
    points = gradients = None
    if args.points:
        ps = _read_points(args.points)
        points, gradients = ps.points, (ps.gradient_dict or None)
    comb = None if args.comb == "none" else args.comb
    # a target is drawn only in the distribution graph: asking for one asks for the graph
    distribution = args.distribution if args.distribution is not None or target is None else "both"
    fig = plot.figure_summary(curve, comb=comb, distribution=distribution, target=target, original=original,
                              points=points, gradients=gradients, derivative=args.derivative,
                              radius_limit=args.radius_limit, units=args.units, title=args.title)
    if out == "-" or special:
        buf = _stdio.BytesIO()
        suffix = Path(out).suffix.lower().lstrip(".")
        fig.savefig(buf, format=suffix if special and suffix in ("png", "svg", "pdf") else "png", dpi=args.dpi)
        if special:
            atomic_write(out, buf.getvalue())
            _info(args, f"plot: wrote {out}")
        else:
            sys.stdout.buffer.write(buf.getvalue())
            sys.stdout.flush()
    else:
        plot.save_figure(fig, out, force=args.force, dpi=args.dpi)
        _info(args, f"plot: wrote {out}")
    return EXIT_OK


def cmd_export(args: argparse.Namespace) -> int:
    if args.output == "-":
        raise InvalidInputError("-o must name a file for export (CAD writers need a path); got '-'")
    curve = _read_curve(args.curve)
    kwargs: dict[str, Any] = {"format": args.to, "force": args.force}
    if args.tolerance is not None:
        kwargs["tolerance"] = args.tolerance
    if args.comb:
        kwargs["comb"] = True
    write = _io_function("write_curve")
    write(curve, args.output, **kwargs)
    _info(args, f"export: wrote {args.output} ({args.to})")
    return EXIT_OK


def cmd_import(args: argparse.Namespace) -> int:
    _check_output(args.output, args.force)
    kwargs: dict[str, Any] = {}
    if args.index is not None:
        kwargs["index"] = args.index
    if args.name is not None:
        kwargs["name"] = args.name
    if Path(args.file).suffix.lower() == ".json" and not kwargs:
        curve = _read_curve(args.file)
    else:
        curve = _io_function("read_curve")(args.file, **kwargs)
    _write_curve(curve, args.output, args.force, {"created_by": f"fairspline {__version__} import", "source": os.path.basename(args.file)})
    _info(args, f"import: {curve.n_control_points} control points, degree {curve.degree}")
    return EXIT_OK


def cmd_demo(args: argparse.Namespace) -> int:
    from . import demo

    if args.data is not None:
        written = demo.copy_data(args.data, force=args.force)
        _info(args, f"demo: wrote {len(written)} example point sets to {args.data}: " + ", ".join(p.name for p in written))
        return EXIT_OK
    demo.run(args.out, force=args.force, log=None if args.quiet else (lambda s: print(s, file=sys.stderr)))
    return EXIT_OK


def _check_listen(host: str, port: int) -> None:
    """Bind once before uvicorn does, so that an unknown host or a busy port is one line, exit 2."""
    import socket

    try:
        family, kind, proto, _, addr = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except socket.gaierror as exc:
        raise InvalidInputError(f"--host must be an address or name of this machine; got {host!r} ({exc.strerror})") from None
    with socket.socket(family, kind, proto) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind(addr)
        except OSError as exc:
            raise InvalidInputError(f"--port must be free to listen on at {host}; got {port} ({exc.strerror})") from None


def cmd_serve(args: argparse.Namespace) -> int:
    try:
        from . import web
    except ImportError as exc:
        raise MissingDependencyError(f"serve must have the web extra installed (pip install 'fairspline[web]'); got {exc}") from exc
    serve = getattr(web, "serve", None)
    if serve is None:
        raise MissingDependencyError("serve must have fairspline.web.serve; got a build without the web application")
    _check_listen(args.host, args.port)
    serve(host=args.host, port=args.port, open_browser=args.open)
    return EXIT_OK


# ---------------------------------------------------------------------- parser
_DATA_NOTE = "(the point files are bundled: 'fairspline demo --data .' copies them here)"

_EXAMPLES = {
    "interpolate": f"""examples {_DATA_NOTE}:
  fairspline interpolate logspiral.csv -o curve.json
  fairspline interpolate fillet7.csv -o fillet.json
  fairspline interpolate logspiral.csv --gradient 0:0,5 --gradient 1:-1.5,5 --gradient -2:10,-3 --gradient -1:11,0 -o g.json
  fairspline interpolate logspiral.csv --auto-gradients --magnitude paper -o auto.json
  fairspline interpolate closed_profile.csv --closed --parametrization centripetal -o closed.json
  cat logspiral.csv | fairspline interpolate - > piped.json

POINTS is a fairspline.points JSON file or a CSV with the header x,y (or x,y,dx,dy: rows with
empty dx,dy have no gradient; fillet7.csv has four).  Gradients given in the file or with
--gradient are dR/dt at those points (paper Eq. 15), used exactly as given; exactly four make
the system determined (Fig. 4); a --gradient replaces the file's gradient at that point.
With --parametrization chord or centripetal, t is no longer the point index: give directions
and a --magnitude rule rather than dR/dt vectors meant for t = index.""",
    "fit": f"""examples {_DATA_NOTE}:
  fairspline fit arch5.csv -o arch5.json
  fairspline fit arch3.csv -o arch3.json

Every point needs a gradient (CSV header x,y,dx,dy).  m = 2, 3 points: underdetermined, exact
(fairest solution); m = 4: determined, exact; m >= 5: overdetermined least squares, passes
close (paper §3.2, Table 1).  The §5 report is printed on stderr and stored in the curve's meta.""",
    "analyze": """examples (curve.json from 'fairspline interpolate logspiral.csv -o curve.json'):
  fairspline analyze curve.json
  fairspline analyze curve.json --json -o report.json

Reports perimeter, curvature extrema and inflections, min/max radius and the fairness
integral of (dkappa/ds)^2 ds, in the curve's own units.""",
    "target": """examples (curve.json from 'fairspline interpolate logspiral.csv -o curve.json'):
  fairspline target curve.json --polynomial 1 -o target.json
  fairspline target curve.json --polynomial 2 --space curvature -o quadratic.json
  fairspline target curve.json --smooth 5 --iterations 20 -o smooth.json
  fairspline target curve.json --coefficients 10 15 -o linear.json
  fairspline target curve.json --arc 25 -o arc.json

A target is a radius-of-curvature distribution over normalized arc length s̄ in [0, 1] (paper
§4).  Radius-space fits leave out the stations whose |radius| reaches --radius-limit; across
an inflection use --space curvature.""",
    "fair": """examples (curve.json and target.json from the examples of interpolate and target):
  fairspline fair curve.json --target target.json -o faired.json
  fairspline fair curve.json --polynomial 1 --ends G0 --max-iterations 50 -o faired_g0.json
  fairspline fair curve.json --polynomial 1 --space curvature --tolerance 0.5 -o faired_close.json

Modifies the control points so the curve's radius of curvature follows the target (paper
Eqs. 17-20, damped least squares).  The summary line gives the rms radius error before and
after.  A progress bar is shown on stderr for runs longer than a second when stderr is a
terminal (--progress always|never to choose).""",
    "plot": """examples (the files from the examples of interpolate, fit, target and fair):
  fairspline plot curve.json -o curve.png
  fairspline plot faired.json --comb both --distribution --original curve.json --target target.json -o faired.png
  fairspline plot faired.json --comb radius --distribution radius --units mm -o faired.svg
  fairspline plot arch5.json --points arch5.csv --derivative --comb none -o derivative.png

Curvature comb outward, radius plot inward (capped at the limit value: capped lines are pale),
stations equally spaced in arc length, knots marked (paper §2.2).  The legend gives each
scale ("111 × κ": a line 111 units long per unit of curvature).""",
    "export": """examples:
  fairspline export curve.json --to step -o curve.step
  fairspline export curve.json --to dxf -o curve.dxf
  fairspline export curve.json --to svg --comb -o curve.svg

STEP, IGES, DXF and 3dm carry the exact clamped curve in its own degree; SVG is a cubic Bézier
approximation within --tolerance.""",
    "import": """examples:
  fairspline import curve.step -o from_step.json
  fairspline import curve.dxf --index 0 -o from_dxf.json
  fairspline import drawing.dxf --name CONTOUR -o contour.json

Reads non-rational B-spline curves of any degree from .step/.stp, .iges/.igs, .dxf and .3dm
(the first curve, or the one chosen by --index or --name).""",
    "demo": """examples:
  fairspline demo --out demo-output
  fairspline demo --data .

Runs the paper's pipeline figure by figure on the bundled examples and writes PNG figures,
index.html (open it in a browser) and report.json (the §5 metrics and Table 1).  --data
copies the bundled point sets instead, to try the other commands on.""",
    "serve": """examples:
  fairspline serve --open
  fairspline serve --host 0.0.0.0 --port 9000""",
}

_QUICK_START = """quick start:
  fairspline demo --data .                      # bundled example points: logspiral.csv, arch5.csv, ...
  fairspline interpolate logspiral.csv -o curve.json
  fairspline target curve.json --polynomial 1 -o target.json
  fairspline fair curve.json --target target.json -o faired.json
  fairspline plot faired.json --comb both --distribution --original curve.json --target target.json -o faired.png
  fairspline demo --out demo-output             # the paper, figure by figure

Run 'fairspline COMMAND --help' for a command's options and examples."""


def _build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="fairspline",
        description="Fair quintic B-spline curves: generation from points and gradients, curvature display,\n"
        "and modification toward a specified radius-of-curvature distribution (Kuragano & Kasono).",
        epilog=_QUICK_START,
        **_fmt(),
    )
    parser.add_argument("--version", action="version", version=f"fairspline {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    def add(name: str, help_: str, func: Callable) -> argparse.ArgumentParser:
        p = sub.add_parser(name, help=help_, description=help_, epilog=_EXAMPLES[name], **_fmt())
        p.set_defaults(func=func)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show the full traceback on errors")
        return p

    p = add("interpolate", "curve through given points (paper §3.1: natural ends or four gradients)", cmd_interpolate)
    p.add_argument("points", metavar="POINTS", help="points file (.json or .csv) or - for stdin")
    p.add_argument("--parametrization", choices=("uniform", "chord", "centripetal"), default="uniform",
                   help="knot spacing: uniform (the paper, default), chord length or centripetal")
    p.add_argument("--closed", action="store_true", help="periodic curve through a closed point sequence")
    p.add_argument("--gradient", action="append", metavar="I:DX,DY",
                   help="gradient dR/dt at point I, or I alone to estimate it there (repeat; negative I counts from the end: --gradient=-1:DX,DY)")
    p.add_argument("--auto-gradients", action="store_true", help="estimate four gradients at points 0, 1, m-2, m-1 (Fig. 4)")
    p.add_argument("--magnitude", default=None, metavar="RULE|NUMBER",
                   help="rescale the gradients: a rule such as 'paper' (1/3 of the distance between the neighbours) or a number")
    _add_common(p)

    p = add("fit", "curve through or close to points with gradients (paper §3.2, Table 1)", cmd_fit)
    p.add_argument("points", metavar="POINTS_WITH_GRADIENTS", help="points file with dx,dy for every point, or -")
    p.add_argument("--parametrization", choices=("uniform", "chord", "centripetal"), default="uniform",
                   help="knot spacing: uniform (the paper, default), chord length or centripetal")
    p.add_argument("--magnitude", default=None, metavar="RULE|NUMBER", help="rescale the gradients (see interpolate)")
    _add_common(p)

    p = add("analyze", "fairness report: perimeter, curvature extrema, inflections, radius range", cmd_analyze)
    p.add_argument("curve", metavar="CURVE", help="curve file (.json, or a CAD file) or - for stdin")
    p.add_argument("--json", action="store_true", help="machine-readable JSON instead of the table")
    p.add_argument("--radius-limit", type=_positive, default=None, metavar="R",
                   help="cap for the reported maximum radius (default 10 x the curve's size)")
    _add_common(p)

    p = add("target", "make a target radius-of-curvature distribution (paper §4)", cmd_target)
    p.add_argument("curve", metavar="CURVE", help="curve file or -")
    _add_target_options(p, required=True)
    _add_common(p)

    p = add("fair", "modify a curve toward a target distribution (paper Eqs. 17-20)", cmd_fair)
    p.add_argument("curve", metavar="CURVE", help="curve file or -")
    p.add_argument("--target", metavar="TARGET.json", help="target file (from 'fairspline target') or -")
    _add_target_options(p, required=False)
    p.add_argument("--ends", default=None, metavar="fixed-control-points|G0|G1|G2",
                   help="what stays at the ends: fixed-control-points (the paper, default: q0 and q_N-1), G0 (end points), "
                        "G1 (and tangents), G2 (and curvature)")
    p.add_argument("--tolerance", type=_positive, default=None, metavar="D",
                   help="bound on how far the curve may move, in curve units (every control point stays within D; default: no bound)")
    p.add_argument("--max-iterations", type=_int_option(0), default=None, metavar="N", help="iteration limit (default 100; 0 only reports the error)")
    p.add_argument("--progress", choices=("auto", "always", "never"), default="auto",
                   help="progress bar on stderr: auto = only on a terminal and after 1 s (default)")
    _add_common(p)

    p = add("plot", "draw the curve with curvature comb / radius plot and its distributions", cmd_plot)
    p.add_argument("curve", metavar="CURVE", help="curve file or -")
    p.add_argument("--comb", choices=("curvature", "radius", "both", "none"), default="curvature", help="what to draw along the curve (default curvature)")
    p.add_argument("--distribution", nargs="?", const="both", default=None, choices=("curvature", "radius", "both"),
                   help="add the distribution graph against arc length (default when given: both)")
    p.add_argument("--target", metavar="TARGET.json", help="overlay this target (dotted) on the distribution graph (implies --distribution)")
    p.add_argument("--original", metavar="CURVE", help="overlay this original curve")
    p.add_argument("--points", metavar="POINTS", help="show given points (and their gradients)")
    p.add_argument("--derivative", action="store_true", help="first-derivative vectors turned 90° (Figs. 7-8)")
    p.add_argument("--radius-limit", type=_positive, default=None, metavar="R",
                   help="cap for the radius plot and graph (default: 3 x the median radius, at most 10 x the curve's size)")
    p.add_argument("--units", default="units", help="length unit for the axis labels (default 'units')")
    p.add_argument("--title", default=None, help="figure title")
    p.add_argument("--dpi", type=_int_option(20, 600), default=110, help="PNG resolution in dots per inch (default 110)")
    _add_common(p, out_help="figure file .png, .svg or .pdf, or - for PNG on stdout")

    p = add("export", "write a curve as STEP, IGES, DXF, 3dm, SVG or JSON", cmd_export)
    p.add_argument("curve", metavar="CURVE", help="curve file or -")
    p.add_argument("--to", required=True, choices=("json", "step", "iges", "dxf", "3dm", "svg"), help="output format")
    p.add_argument("--tolerance", type=_positive, default=None, metavar="D",
                   help="SVG: certified maximum distance of the Bézier path from the curve, in curve units (default 1e-4 x size)")
    p.add_argument("--comb", action="store_true", help="SVG: draw the curvature comb too")
    p.add_argument("-o", "--output", required=True, metavar="FILE", help="output file")
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.add_argument("-q", "--quiet", action="store_true", help="no summary line on stderr")

    p = add("import", "read a curve from a CAD file into fairspline JSON", cmd_import)
    p.add_argument("file", metavar="FILE", help=".step/.stp, .iges/.igs, .dxf, .3dm or .json")
    p.add_argument("--index", type=_int_option(0), default=None, metavar="N", help="which curve (0-based) when the file holds several")
    p.add_argument("--name", default=None, help="choose the curve by name or layer")
    _add_common(p)

    p = add("demo", "run the paper's pipeline on the bundled examples", cmd_demo)
    p.add_argument("--out", default="demo-output", metavar="DIR", help="output directory (default demo-output)")
    p.add_argument("--data", default=None, metavar="DIR",
                   help="instead: copy the bundled example point sets (logspiral.csv, arch5.csv, ...) into DIR and stop")
    p.add_argument("--force", action="store_true",
                   help="write into a directory that holds other files (--out), replace differing files (--data)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")

    p = add("serve", "interactive curve editor in the browser", cmd_serve)
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default 127.0.0.1: this machine only; the API has no authentication)")
    p.add_argument("--port", type=_int_option(1, 65535), default=8765, help="TCP port (default 8765)")
    p.add_argument("--open", action="store_true", help="open the editor in the default web browser")
    return parser


#: Library parameter names and the command-line options that set them: a library message
#: "tolerance must ..." reads "--tolerance must ..." on the command line.
_OPTION_NAMES = {
    "magnitude": "--magnitude",
    "ends": "--ends",
    "radius_limit": "--radius-limit",
    "tolerance": "--tolerance",
    "max_iterations": "--max-iterations",
    "samples": "--samples",
    "index": "--index",
}


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, OSError) and exc.filename is not None:
        return f"{exc.filename}: {exc.strerror or exc}"
    text = " ".join(str(exc).split())
    first, _, rest = text.partition(" ")
    if first in _OPTION_NAMES and rest.startswith("must"):
        text = f"{_OPTION_NAMES[first]} {rest}"
    text = text.replace("space='curvature'", "--space curvature")
    return text or type(exc).__name__


_NEGATIVE_GRADIENT = re.compile(r"^-\d+(:|$)")


def _join_negative_gradients(argv: list[str]) -> list[str]:
    """``--gradient -1:DX,DY`` as ``--gradient=-1:DX,DY``: argparse would take the value for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        if argv[i] == "--gradient" and i + 1 < len(argv) and _NEGATIVE_GRADIENT.match(argv[i + 1]):
            out.append(f"--gradient={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the ``fairspline`` command line; returns the exit status.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 2 for bad input (one line on stderr), 1 for an internal error, 130 when
        interrupted.

    Examples
    --------
    >>> main(["--version"])  # doctest: +ELLIPSIS
    fairspline ...
    0
    """
    argv = _join_negative_gradients(list(sys.argv[1:] if argv is None else argv))
    debug = "--debug" in argv
    parser = _build_parser()
    command = next((a for a in argv if not a.startswith("-")), None)
    cmd = f"fairspline {command}" if command in _EXAMPLES else "fairspline"
    try:
        with warnings.catch_warnings():
            # numpy's RuntimeWarnings would add lines to the one-line error; --debug shows them
            if not debug:
                warnings.simplefilter("ignore")
            try:
                args = parser.parse_args(argv)
            except SystemExit as exc:  # --help / --version
                return int(exc.code or 0)
            if args.command is None:
                parser.print_help(sys.stderr)
                return EXIT_USAGE
            return int(args.func(args))
    except _UsageError as exc:
        prog = exc.prog if exc.prog != "fairspline" else cmd
        print(f"{prog}: error: {exc.message} (see '{prog} --help')", file=sys.stderr)
        return EXIT_USAGE
    except (FairsplineError, OSError) as exc:
        if debug:
            traceback.print_exc()
        else:
            print(f"{cmd}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("fairspline: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: one line, traceback with --debug
        if debug:
            traceback.print_exc()
        else:
            print(f"fairspline: internal error: {type(exc).__name__}: {_one_line(exc)} (run with --debug for the traceback)", file=sys.stderr)
        return EXIT_ERROR


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
