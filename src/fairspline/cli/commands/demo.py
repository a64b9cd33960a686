"""``fairspline demo``: the paper's pipeline on the bundled examples, or a copy of the point sets."""

from __future__ import annotations

import argparse
import sys

from .._parser import EXIT_OK
from .._registry import Command, register
from .._shared import info

__all__ = ["Demo"]


@register
class Demo(Command):
    NAME = "demo"
    HELP = "run the paper's pipeline on the bundled examples"
    EXAMPLES = """examples:
  fairspline demo --out demo-output
  fairspline demo --data .

Runs the paper's pipeline figure by figure on the bundled examples and writes PNG figures,
index.html (open it in a browser) and report.json (the §5 metrics and Table 1).  --data
copies the bundled point sets instead, to try the other commands on."""

    @staticmethod
    def add_arguments(p: argparse.ArgumentParser) -> None:
        p.add_argument("--out", default="demo-output", metavar="DIR", help="output directory (default demo-output)")
        p.add_argument("--data", default=None, metavar="DIR",
                       help="instead: copy the bundled example point sets (logspiral.csv, arch5.csv, ...) into DIR and stop")
        p.add_argument("--force", action="store_true",
                       help="write into a directory that holds other files (--out), replace differing files (--data)")
        p.add_argument("-q", "--quiet", action="store_true", help="no progress lines")

    @staticmethod
    def run(args: argparse.Namespace) -> int:
        from ... import demo

        if args.data is not None:
            written = demo.copy_data(args.data, force=args.force)
            info(args, f"demo: wrote {len(written)} example point sets to {args.data}: " + ", ".join(p.name for p in written))
            return EXIT_OK
        demo.run(args.out, force=args.force, log=None if args.quiet else (lambda s: print(s, file=sys.stderr)))
        return EXIT_OK
