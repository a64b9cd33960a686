"""IGES curves: entity 126 (rational B-spline curve with unit weights) through OpenCASCADE.

Thin front of :mod:`fairspline.io.occ`; see there for the precision (16 significant digits
instead of OCCT's default 10).
"""

from __future__ import annotations

from .occ import read_all_iges as read_all
from .occ import read_iges as read
from .occ import write_all_iges as write_all
from .occ import write_iges as write

__all__ = ["read", "read_all", "write", "write_all"]
