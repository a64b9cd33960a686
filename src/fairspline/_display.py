"""Notebook display of curves and results (``_repr_png_``), without the core importing the
figures: the core asks :func:`png`, and the package facade (``fairspline/__init__.py``, which may
import :mod:`fairspline.plot`) installs the renderer when fairspline is imported."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

__all__ = ["png", "set_png_renderer"]

_renderer: Callable[[Any], bytes | None] | None = None


def set_png_renderer(renderer: Callable[[Any], bytes | None] | None) -> None:
    """Install the function that draws an object as PNG bytes (None: no display)."""
    global _renderer
    _renderer = renderer


def png(obj: Any) -> bytes | None:
    """PNG bytes of ``obj``'s notebook figure, or None (no renderer, or no matplotlib)."""
    return None if _renderer is None else _renderer(obj)
