"""The argument parser's plumbing and the exit statuses, shared by every command of :mod:`fairspline.cli`.

Internal to the CLI package: :class:`Parser` raises :class:`UsageError` instead of exiting, with
argparse's messages rewritten into the ``<name> must <rule>; got <actual>`` form, and the
option value types (:func:`int_option`, :func:`float_option`) refuse what the library would
refuse, before any file is read.  Only the standard library is imported here.
"""

from __future__ import annotations

import argparse
import re
from typing import Any, Callable

__all__ = [
    "EXIT_OK",
    "cli_words",
    "EXIT_USAGE",
    "EXIT_ERROR",
    "UsageError",
    "Parser",
    "usage_message",
    "int_option",
    "float_option",
    "finite",
    "positive",
    "nonzero",
    "formatted",
]

EXIT_OK = 0
#: Bad input: a usage error, a malformed file, a value that breaks a rule, a missing file.
EXIT_USAGE = 2
#: An unexpected internal error (a bug): the one-line message asks for --debug.
EXIT_ERROR = 1


class UsageError(Exception):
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


def usage_message(message: str) -> str:
    """argparse's ``message`` in the ``<name> must <rule>; got <actual>`` form (unchanged if unknown)."""
    for pattern, fix in _ARGPARSE_REWRITES:
        m = re.match(pattern, message)
        if m:
            return fix(m)
    return message


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are :class:`UsageError` (so ``main`` returns, never exits)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(self.prog, usage_message(message))


def formatted(**kwargs: Any) -> dict:
    """Parser keyword arguments that keep the examples' line breaks as written."""
    return dict(formatter_class=argparse.RawDescriptionHelpFormatter, **kwargs)


def int_option(minimum: int | None = None, maximum: int | None = None, allowed: tuple[int, ...] | None = None,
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


def float_option(rule: str = "a finite number", check: Callable[[float], bool] = lambda v: True) -> Callable[[str], float]:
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


finite = float_option()
positive = float_option("a finite number > 0", lambda v: v > 0)
nonzero = float_option("a finite non-zero number", lambda v: v != 0)


#: Library wording in warnings and messages and the command line's own.
_CLI_WORDS = (
    ("space='curvature'", "--space curvature"),
    ("parametrization='chord'", "--parametrization chord"),
    ("target_rtol", "--target-rtol"),
    ("Gradient(i, direction=...) or a magnitude rule", "--gradient I:DX,DY (a direction) or --magnitude"),
    ("as exact dR/dt vectors", "as --gradient-vector or dx,dy columns"),
    ("pass force=True", "pass --force"),
)


def cli_words(text: str) -> str:
    """``text`` with the library's parameter spellings replaced by the command-line options."""
    for library, cli in _CLI_WORDS:
        text = text.replace(library, cli)
    return text
