"""Render the option lists of docs/cli.md from the command-line parser.

    python scripts/cli_reference.py          # rewrite docs/cli.md in place
    python scripts/cli_reference.py --check  # exit 1 if docs/cli.md is not what the parser gives

The lists sit between ``<!-- options: NAME -->`` and ``<!-- end options -->``; the rest of the
page is left as written (``fairspline.cli._reference``).  tests/test_cli_reference.py runs the
check.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fairspline.cli._reference import render

PAGE = Path(__file__).resolve().parent.parent / "docs" / "cli.md"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true", help="only check: exit 1 when the page differs")
    args = ap.parse_args(argv)
    text = PAGE.read_text(encoding="utf-8")
    new = render(text)
    if args.check:
        if new != text:
            print(f"{PAGE} differs from the parser's options: run python scripts/cli_reference.py", file=sys.stderr)
            return 1
        return 0
    if new != text:
        PAGE.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
