"""Reading and writing curves, points and targets.

The native JSON formats (SPEC.md §8) are lossless; CAD formats (STEP, IGES, DXF, 3dm) carry
the exact clamped equivalent of a curve in its own degree; SVG is a certified cubic
approximation.  Optional dependencies are imported only by the format that needs them.
"""

from __future__ import annotations

from ._files import PointSet, atomic_write, atomic_write_with, check_overwrite

__all__ = ["PointSet", "atomic_write", "atomic_write_with", "check_overwrite"]
