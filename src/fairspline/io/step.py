"""STEP (ISO 10303-21, AP214) curves: ``B_SPLINE_CURVE_WITH_KNOTS`` through OpenCASCADE.

Thin front of :mod:`fairspline.io.occ`; see there for the precision (16 significant digits).
"""

from __future__ import annotations

from .occ import read_all_step as read_all
from .occ import read_step as read
from .occ import write_all_step as write_all
from .occ import write_step as write

__all__ = ["read", "read_all", "write", "write_all"]
