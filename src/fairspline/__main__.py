"""``python -m fairspline``: the command line (see :mod:`fairspline.cli`)."""

from .cli import main

if __name__ == "__main__":
    raise SystemExit(main())
