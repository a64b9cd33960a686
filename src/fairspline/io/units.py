"""Length units: the one unit every CAD file fairspline writes declares, and reading it back.

fairspline's numbers carry no unit; a CAD file must declare one.  :func:`fairspline.io.write_curve`
declares ``units`` (default :data:`DEFAULT_UNITS`, millimetres) in STEP (``SI_UNIT``), IGES
(global section unit flag), DXF (``$INSUNITS``) and 3dm (the model unit system) alike, and
never scales the numbers: a curve written in metres has the same coordinates in the file,
declared as metres.  :func:`declared_units` reads the unit a file declares; the STEP and IGES
readers read coordinates in that unit (OpenCASCADE would otherwise convert them to millimetres).
"""

from __future__ import annotations

import os
import re
from typing import Any

from ..errors import InvalidInputError

__all__ = ["UNITS", "DEFAULT_UNITS", "check_units", "declared_units", "OCC_UNITS", "IGES_FLAGS", "DXF_CODES"]

#: The units a file may declare (``--units`` on the command line, ``units=`` in the API).
UNITS = ("mm", "cm", "m", "in", "ft")
#: The unit declared when none is chosen.
DEFAULT_UNITS = "mm"

#: OpenCASCADE's names (``write.step.unit``, ``xstep.cascade.unit``, IGES writer unit).
OCC_UNITS = {"mm": "MM", "cm": "CM", "m": "M", "in": "INCH", "ft": "FT"}
#: IGES global section unit flag (parameter 14).
IGES_FLAGS = {"in": 1, "mm": 2, "ft": 4, "m": 6, "cm": 10}
#: DXF ``$INSUNITS`` codes.
DXF_CODES = {"in": 1, "ft": 2, "mm": 4, "cm": 5, "m": 6}
_RHINO = {"mm": "Millimeters", "cm": "Centimeters", "m": "Meters", "in": "Inches", "ft": "Feet"}


def check_units(units: Any) -> str:
    """``units`` lower-cased if it is one of :data:`UNITS`, else InvalidInputError."""
    if isinstance(units, str) and units.lower() in UNITS:
        return units.lower()
    raise InvalidInputError(f"units must be one of {', '.join(UNITS)}; got {units!r}")


def rhino_unit_system(units: str) -> Any:
    """The ``rhino3dm.UnitSystem`` member of ``units``."""
    import rhino3dm

    return getattr(rhino3dm.UnitSystem, _RHINO[units])


def _step_units(text: str) -> str | None:
    # an inch or a foot is a conversion-based unit over an SI length: look for it first
    m = re.search(r"CONVERSION_BASED_UNIT\s*\(\s*'(INCH|FOOT)'", text, re.IGNORECASE)
    if m:
        return "in" if m.group(1).upper() == "INCH" else "ft"
    m = re.search(r"SI_UNIT\s*\(\s*(\.MILLI\.|\.CENTI\.|\$)\s*,\s*\.METRE\.\s*\)", text)
    if m:
        return {".MILLI.": "mm", ".CENTI.": "cm", "$": "m"}[m.group(1)]
    return None


def _iges_params(text: str) -> list[str]:
    """The global-section parameters of an IGES file (Hollerith strings kept whole)."""
    lines = [line for line in text.splitlines() if len(line) >= 73 and line[72] == "G"]
    g = "".join(line[:72] for line in lines)
    delim, end = ",", ";"
    if g.startswith("1H") and len(g) > 3:
        delim = g[2]
    params: list[str] = []
    i, n = 0, len(g)
    while i < n and len(params) < 30:
        m = re.match(r"\s*(\d+)H", g[i:])
        if m:
            count = int(m.group(1))
            start = i + m.end()
            params.append(g[start:start + count])
            i = start + count
        else:
            j = i
            while j < n and g[j] not in (delim, end):
                j += 1
            params.append(g[i:j].strip())
            i = j
        if i < n and g[i] == end:
            break
        i += 1
    return params


def _iges_units(text: str) -> str | None:
    params = _iges_params(text)
    if len(params) < 14:
        return None
    try:
        flag = int(float(params[13]))
    except ValueError:
        return None
    return {v: k for k, v in IGES_FLAGS.items()}.get(flag)


def declared_units(path: str | os.PathLike) -> str | None:
    """The length unit a STEP, IGES, DXF or 3dm file declares (one of :data:`UNITS`), or None.

    None when the file declares no unit, or one outside :data:`UNITS`.  DXF and 3dm files are
    parsed in this process (by ezdxf and openNURBS): use it on files you trust, such as the
    ones fairspline wrote; STEP and IGES are scanned as text.
    """
    from ._files import read_bytes

    suffix = os.path.splitext(os.fspath(path))[1].lower()
    fmt = {".step": "step", ".stp": "step", ".iges": "iges", ".igs": "iges", ".dxf": "dxf", ".3dm": "3dm"}.get(suffix)
    if fmt is None:
        raise InvalidInputError(f"path must end in .step, .stp, .iges, .igs, .dxf or .3dm; got {os.fspath(path)!r}")
    if fmt in ("step", "iges"):
        text = read_bytes(path).decode("latin-1")
        return _step_units(text) if fmt == "step" else _iges_units(text)
    if fmt == "dxf":
        import ezdxf

        code = ezdxf.readfile(os.fspath(path)).header.get("$INSUNITS", 0)
        return {v: k for k, v in DXF_CODES.items()}.get(int(code))
    import rhino3dm

    model = rhino3dm.File3dm.Read(str(path))
    if model is None:
        return None
    system = model.Settings.ModelUnitSystem
    return next((k for k, v in _RHINO.items() if getattr(rhino3dm.UnitSystem, v) == system), None)
