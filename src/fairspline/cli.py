"""Command line interface: ``fairspline <command> ...`` (SPEC.md §9)."""

from __future__ import annotations

import argparse
import sys

from . import __version__

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="fairspline", description="Fair quintic B-spline curves.")
    parser.add_argument("--version", action="version", version=f"fairspline {__version__}")
    sub = parser.add_subparsers(dest="command")
    demo = sub.add_parser("demo", help="run the bundled examples")
    demo.add_argument("--out", default="demo-output")
    args = parser.parse_args(argv)
    if args.command == "demo":
        import numpy as np

        from . import BSpline, ArcLength, profile

        c = BSpline.uniform(np.array([[0, 0], [1, 2], [3, 3], [5, 3], [7, 2], [8, 0], [9, -1]], float))
        p = profile(c, 101)
        print(f"length {ArcLength(c).total:.6f}, curvature {p.kappa.min():.4f} .. {p.kappa.max():.4f}")
        return 0
    parser.print_help(sys.stderr)
    return 2
