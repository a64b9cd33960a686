"""The option lists of docs/cli.md, rendered from the argument parser itself.

docs/cli.md holds blocks between ``<!-- options: NAME -->`` and ``<!-- end options -->``
(``NAME`` a command, or ``every command`` for the options all of them take).  :func:`render`
replaces each block with the options of ``fairspline NAME --help``: the same names, metavars and
help texts, so the page and ``--help`` cannot say different things.  ``python
scripts/cli_reference.py`` rewrites the page; the suite checks that the page is what this
module renders.  Internal to the CLI package; only the standard library is imported here.
"""

from __future__ import annotations

import argparse
import re

__all__ = ["COMMON", "render", "options_markdown"]

#: The block name of the options every command takes (and the options it lists).
COMMON = "every command"
_COMMON_DESTS = ("help", "debug", "max_input_size", "max_control_points")

_BLOCK = re.compile(r"(<!-- options: (?P<name>[a-z ]+) -->\n)(?P<body>.*?)(<!-- end options -->)", re.DOTALL)
#: argparse's titles of its two default groups.
_DEFAULT_GROUPS = ("positional arguments", "options", "optional arguments")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    raise ValueError("parser must have subcommands; got none")  # pragma: no cover


def _spelling(action: argparse.Action, formatter: argparse.HelpFormatter) -> str:
    """``--name METAVAR`` (choices as a|b|c), ``-o, --output FILE``, or a positional's metavar."""
    if action.choices is not None and action.metavar is None:
        arg = "|".join(str(c) for c in action.choices)
    elif action.nargs == 0:
        arg = ""
    else:
        default = action.dest.upper() if action.option_strings else action.dest
        arg = formatter._format_args(action, default)
    if not action.option_strings:
        return arg
    return ", ".join(action.option_strings) + (f" {arg}" if arg else "")


def _help(action: argparse.Action, formatter: argparse.HelpFormatter) -> str:
    text = formatter._expand_help(action) if action.help else ""
    return " ".join(text.split())


def _items(actions: list, formatter: argparse.HelpFormatter, indent: str = "") -> list[str]:
    out = []
    for action in actions:
        if action.help == argparse.SUPPRESS:
            continue
        help_text = _help(action, formatter)
        out.append(f"{indent}- `{_spelling(action, formatter)}`" + (f": {help_text}" if help_text else ""))
    return out


def options_markdown(parser: argparse.ArgumentParser, name: str) -> str:
    """The Markdown list of the options of command ``name`` (or of :data:`COMMON`)."""
    commands = _subparsers(parser)
    common = name == COMMON
    sub = commands[next(iter(commands))] if common else commands[name]
    formatter = sub._get_formatter()
    lines = ["Options of every command (`fairspline COMMAND --help`):" if common
             else f"Options (`fairspline {name} --help`; those of every command are under Conventions):", ""]
    for group in sub._action_groups:
        actions = [a for a in group._group_actions if (a.dest in _COMMON_DESTS) == common]
        if not actions:
            continue
        if group.title in _DEFAULT_GROUPS or common:
            lines += _items(actions, formatter)
        else:
            lines.append(f"- {group.title}:")
            lines += _items(actions, formatter, "  ")
    return "\n".join(lines) + "\n"


def render(text: str, parser: argparse.ArgumentParser | None = None) -> str:
    """``text`` (docs/cli.md) with every options block rendered anew from ``parser`` (default:
    :func:`fairspline.cli.build_parser`)."""
    if parser is None:
        from . import build_parser

        parser = build_parser()
    known = set(_subparsers(parser)) | {COMMON}

    def block(m: re.Match) -> str:
        name = m["name"]
        if name not in known:
            raise ValueError(f"options blocks must name a command or {COMMON!r}; got {name!r}")
        return f"{m[1]}\n{options_markdown(parser, name)}\n{m[4]}"

    return _BLOCK.sub(block, text)
