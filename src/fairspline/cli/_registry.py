"""The command registry of :mod:`fairspline.cli`: the :class:`Command` base class and :func:`register`.

Internal to the CLI package, shared by the command modules in :mod:`fairspline.cli.commands`.
Each command holds its name, its one-line help, the examples of its ``--help`` (they run as
printed once ``fairspline demo --data .`` has copied the bundled point sets), its arguments
(:meth:`Command.add_arguments`) and its action (:meth:`Command.run`).  :func:`register` puts a
command in :data:`COMMANDS`, in the order ``fairspline --help`` lists them, and
:func:`fairspline.cli.build_parser` builds the parser from it.
"""

from __future__ import annotations

import argparse

from ._parser import formatted

__all__ = ["Command", "COMMANDS", "ORDER", "register", "DATA_NOTE", "add_input_limit_option"]

#: The note of the examples that use the bundled point files.
DATA_NOTE = "(the point files are bundled: 'fairspline demo --data .' copies them here)"


class Command:
    """A subcommand: ``NAME``, ``HELP``, ``EXAMPLES``, :meth:`add_arguments` and :meth:`run`."""

    NAME: str = ""
    #: One line: the subcommand list of ``fairspline --help`` and the description of its own.
    HELP: str = ""
    #: The epilog of ``fairspline NAME --help``: example lines, then notes.
    EXAMPLES: str = ""

    @classmethod
    def add_parser(cls, subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
        """Add this command's parser (help, examples, ``--debug`` and its arguments) to ``subparsers``."""
        p = subparsers.add_parser(cls.NAME, help=cls.HELP, description=cls.HELP, epilog=cls.EXAMPLES, **formatted())
        p.set_defaults(run=cls.run)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show the full traceback on errors")
        add_input_limit_option(p, default=argparse.SUPPRESS)
        cls.add_arguments(p)
        return p

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        """Add the command's positional arguments and options to ``p``."""
        raise NotImplementedError

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        """Carry the command out; returns the exit status (errors are raised, see :func:`fairspline.cli.main`)."""
        raise NotImplementedError


#: The order ``fairspline --help`` lists the commands in: the workflow, generation first.
ORDER = ("interpolate", "fit", "analyze", "target", "fair", "plot", "export", "import", "font", "batch", "demo", "serve")

#: NAME -> Command class, in :data:`ORDER` whatever order the modules were imported in.
COMMANDS: dict[str, type[Command]] = {}


def add_input_limit_option(p: argparse.ArgumentParser, default: object = None) -> None:
    """``--max-input-size SIZE`` and ``--max-control-points N``: the readers' size limit (default
    256M) and the curves' control-point limit (default 100000), on every command."""
    from ._parser import int_option
    from ._shared import byte_size

    p.add_argument("--max-input-size", type=byte_size, default=default, metavar="SIZE",
                   help="largest input file read, e.g. 500M or 2G (default 256M; /dev/zero and the like stop there)")
    p.add_argument("--max-control-points", type=int_option(1), default=default, metavar="N",
                   help="most control points a curve may have (default 100000)")


def register(cls: type[Command]) -> type[Command]:
    """Class decorator: add ``cls`` to :data:`COMMANDS` under ``cls.NAME``, kept in :data:`ORDER`."""
    if cls.NAME in COMMANDS:
        raise ValueError(f"command names must be unique; got {cls.NAME!r} twice")
    if cls.NAME not in ORDER:
        raise ValueError(f"command names must be listed in ORDER; got {cls.NAME!r}")
    COMMANDS[cls.NAME] = cls
    ranked = sorted(COMMANDS.items(), key=lambda kv: ORDER.index(kv[0]))
    COMMANDS.clear()
    COMMANDS.update(ranked)
    return cls
