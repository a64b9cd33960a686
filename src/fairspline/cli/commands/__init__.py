"""The commands of ``fairspline``: one module per subcommand, each one :class:`Command` class.

Importing this package imports the command modules in the order ``fairspline --help`` lists
them; each registers its command in :data:`COMMANDS` (see :mod:`fairspline.cli._registry`).  A
command module imports the library (and any optional dependency) inside ``run``, so building
the parser, ``--help`` and ``--version`` import nothing beyond the standard library.
"""

from __future__ import annotations

from .._registry import COMMANDS, Command, register
from . import analyze, batch, demo, export, fair, fit, font, import_, interpolate, plot, serve, target  # noqa: F401, I001

__all__ = ["COMMANDS", "Command", "register"]
