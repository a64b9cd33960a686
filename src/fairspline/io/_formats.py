"""Which module of :mod:`fairspline.io` reads and writes each CAD and SVG format, imported on first use.

:mod:`fairspline.io` and the isolated reader's child process (:mod:`fairspline.io._isolate`)
load the format modules through :func:`format_module`; the format modules themselves import
only :mod:`fairspline.io._common` and :mod:`fairspline.io._files`, never this module or the
package, so no import loop goes through a format module.
"""

from __future__ import annotations

import importlib
from typing import Any

from ..errors import MissingDependencyError

__all__ = ["MODULES", "DEPENDENCIES", "format_module", "require_spec"]

#: The package the format modules are in (``fairspline.io``).
_PACKAGE = __name__.rpartition(".")[0]

#: format -> (module inside fairspline.io, the pip extra that provides its dependency)
MODULES = {
    "step": ("step", "cad"),
    "iges": ("iges", "cad"),
    "dxf": ("dxf", "cad"),
    "3dm": ("rhino", "cad"),
    "svg": ("svg", None),
}


def format_module(fmt: str) -> Any:
    """Import the module for ``fmt``; a missing optional dependency names the extra."""
    name, extra = MODULES[fmt]
    try:
        return importlib.import_module(f".{name}", _PACKAGE)
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        if isinstance(exc, MissingDependencyError):
            raise
        raise MissingDependencyError(
            f"{fmt} files need the optional dependency {exc.name or 'that provides them'}: "
            f"pip install 'fairspline[{extra}]'"
        ) from exc


#: format -> the third-party module its reader needs
DEPENDENCIES = {"step": "OCP", "iges": "OCP", "dxf": "ezdxf", "3dm": "rhino3dm"}


def require_spec(fmt: str) -> None:
    """MissingDependencyError when ``fmt``'s library is not installed (found, not imported)."""
    import importlib.util

    module = DEPENDENCIES[fmt]
    if importlib.util.find_spec(module) is None:
        raise MissingDependencyError(
            f"{fmt} files need the optional dependency {module!r}: pip install 'fairspline[{MODULES[fmt][1]}]'"
        )
