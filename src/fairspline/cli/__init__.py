"""Command line interface: ``fairspline <command> ...`` (SPEC.md §9).

Every command reads files or ``-`` (stdin) and writes files or ``-`` (stdout).  Output files
are written atomically and never replace an existing file without ``--force``.  Bad input
(any :class:`~fairspline.errors.FairsplineError`, or an OS error on a user's file) is one
line on stderr and exit status 2; ``--debug`` shows the traceback instead.  Only numpy and
scipy are needed for ``fairspline --version``: everything else is imported by the command
that uses it.

Layout: :mod:`fairspline.cli.commands` holds one :class:`~fairspline.cli.commands.Command`
class per subcommand (name, help, examples, arguments, run) in a registry;
:func:`build_parser` builds the parser from that registry, and :func:`main` runs it and turns
errors into one line and an exit status.
"""

from __future__ import annotations

import argparse
import re
import sys
import traceback
import warnings

from .. import __version__, backend
from ..errors import FairsplineError
from ._parser import EXIT_ERROR, EXIT_OK, EXIT_USAGE, Parser, UsageError, cli_words, formatted
from ._registry import add_input_limit_option
from .commands import COMMANDS

__all__ = ["main", "build_parser", "EXIT_OK", "EXIT_USAGE", "EXIT_ERROR"]

_QUICK_START = """quick start:
  fairspline demo --data .                      # bundled example points: logspiral.csv, arch5.csv, ...
  fairspline interpolate logspiral.csv -o curve.json
  fairspline target curve.json --polynomial 1 -o target.json
  fairspline fair curve.json --target target.json -o faired.json
  fairspline plot faired.json --comb both --distribution --original curve.json --target target.json -o faired.png
  fairspline demo --out demo-output             # the paper, figure by figure

Run 'fairspline COMMAND --help' for a command's options and examples."""


def build_parser() -> argparse.ArgumentParser:
    """The ``fairspline`` parser: global options, then one subparser per registered command.

    Its errors raise a usage error (rewritten as ``<name> must <rule>; got <actual>``) instead
    of exiting; :func:`main` prints it.
    """
    parser = Parser(
        prog="fairspline",
        description="Fair quintic B-spline curves: generation from points and gradients, curvature display,\n"
        "and modification toward a specified radius-of-curvature distribution (Kuragano & Kasono).",
        epilog=_QUICK_START,
        **formatted(),
    )
    parser.add_argument("--version", action="version", version=f"fairspline {__version__}, {backend()}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    add_input_limit_option(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for command in COMMANDS.values():
        command.add_parser(sub)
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
    text = cli_words(text)
    if len(text) > _MAX_LINE:  # one line, and a readable one: a message never copies a whole file
        text = text[: _MAX_LINE - 3] + "..."
    return text or type(exc).__name__


#: Longest error line printed (characters).
_MAX_LINE = 400


_NEGATIVE_GRADIENT = re.compile(r"^-\d+(:|$)")
#: ``--helix -2,3``: a negative radius, refused by the option's own rule rather than read as an option
_NEGATIVE_PAIR = re.compile(r"^-\.?\d[^,]*,")


def _join_negative_gradients(argv: list[str]) -> list[str]:
    """``--gradient -1:DX,DY`` as ``--gradient=-1:DX,DY`` (and ``--helix -2,3`` as ``--helix=-2,3``):
    argparse would take the value for an option."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        negative = i + 1 < len(argv) and (
            (argv[i] in ("--gradient", "--gradient-vector") and _NEGATIVE_GRADIENT.match(argv[i + 1]))
            or (argv[i] == "--helix" and _NEGATIVE_PAIR.match(argv[i + 1]))
        )
        if negative:
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _run(parser: argparse.ArgumentParser, argv: list[str], debug: bool, cmd: str) -> int:
    """Parse and run one command line; errors propagate to :func:`main`.

    The library's own warnings (:class:`~fairspline.errors.FairsplineWarning`: a gradient far
    off the point spacing, uniform knots on uneven points) become one ``warning:`` line each
    on stderr, in the command line's words (none with -q); others (numpy's RuntimeWarnings)
    are silent unless --debug.
    """
    from ..errors import FairsplineWarning

    args: argparse.Namespace | None = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always" if debug else "ignore")
        warnings.simplefilter("always", FairsplineWarning)
        try:
            try:
                args = parser.parse_args(argv)
            except SystemExit as exc:  # --help / --version
                return int(exc.code or 0)
            if args.command is None:
                parser.print_help(sys.stderr)
                return EXIT_USAGE
            from ._shared import apply_input_limit

            apply_input_limit(args)
            return int(args.run(args))
        finally:
            quiet = bool(vars(args).get("quiet")) if args is not None else False
            for w in caught:
                if issubclass(w.category, FairsplineWarning):
                    if not quiet:
                        print(f"{cmd}: warning: {cli_words(' '.join(str(w.message).split()))}", file=sys.stderr)
                elif debug:
                    print(warnings.formatwarning(w.message, w.category, w.filename, w.lineno), end="", file=sys.stderr)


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
    command = next((a for a in argv if not a.startswith("-")), None)
    cmd = f"fairspline {command}" if command in COMMANDS else "fairspline"
    from ._shared import quiet_libraries

    quiet_libraries(debug)
    try:
        return _run(build_parser(), argv, debug, cmd)
    except UsageError as exc:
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
