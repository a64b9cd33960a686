"""Writing fonts back: UFO (ufoLib2), TTF (glyf replaced or ufo2ft) and OTF (CFF CharStrings).

Every writer works on a fresh copy of the font read (:meth:`Font.copy_source`), changes only the
contours of the glyphs recorded with :meth:`Font.replace`, writes to a temporary path beside the
output, reopens the result with fontTools or ufoLib2 (a check that it can be read back), and only
then renames it into place: no partial output, and the input is never changed.
"""

from __future__ import annotations

import io
import os
import shutil
import tempfile
from pathlib import Path
from typing import Any

from .._files import atomic_write_with, check_overwrite
from ..errors import FormatError, InvalidInputError
from .model import Font, Glyph, _require, ttf_to_ufo

__all__ = ["write_ufo", "write_ttf", "write_otf", "to_ufo", "DEFAULT_MAX_ERROR"]

#: cu2qu's error bound (font units) when the caller gives none.
DEFAULT_MAX_ERROR = 0.5


def _check_font(font: Any) -> Font:
    if not isinstance(font, Font):
        raise InvalidInputError(f"font must be a fairspline.fonts.Font (from read_font); got {type(font).__name__}")
    return font


def _set_contours(ufo_glyph: Any, glyph: Glyph) -> None:
    ufo_glyph.clearContours()
    glyph.draw_points(ufo_glyph.getPointPen(), components=False)


def to_ufo(font: Font) -> Any:
    """A ``ufoLib2.Font`` with the changes applied (a copy; TTF/OTF converted by :func:`ttf_to_ufo`)."""
    _check_font(font)
    ufo = font.copy_source() if font.kind == "ufo" else ttf_to_ufo(font)
    for name, g in font.changed.items():
        _set_contours(ufo[name], g)
    return ufo


def write_ufo(font: Font, path: Any, *, force: bool = False) -> Path:
    """Write ``font`` (with its replaced glyphs) as a UFO folder, atomically."""
    ufoLib2 = _require("ufoLib2")
    ufo = to_ufo(font)
    p = Path(path)
    if p.exists() and not force:
        raise InvalidInputError(
            f"output must not exist already (pass force=True to overwrite); got {str(p)!r}")
    if not p.parent.exists():
        raise InvalidInputError(f"output must be in an existing directory; got {str(p)!r}")
    tmpdir = Path(tempfile.mkdtemp(prefix=f".{p.name}.", dir=p.parent))
    try:
        tmp = tmpdir / p.name
        ufo.save(tmp, overwrite=True)
        ufoLib2.Font.open(tmp, lazy=False)  # reads back
        old = None
        if p.exists():
            old = tmpdir / (p.name + ".old")
            os.replace(p, old)
        os.replace(tmp, p)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    return p


def _check_binary(data: bytes, kind: str) -> None:
    TTFont = _require("fontTools.ttLib").TTFont
    tt = TTFont(io.BytesIO(data))
    gs = tt.getGlyphSet()
    table = "glyf" if kind == "ttf" else "CFF "
    if table not in tt:
        raise FormatError(f"output must have a {table.strip()} table; got none")
    for name in tt.getGlyphOrder():
        gs[name].draw(_require("fontTools.pens.boundsPen").ControlBoundsPen(gs))


def _save(tt: Any, path: Any, kind: str, force: bool) -> Path:
    buf = io.BytesIO()
    tt.save(buf)
    data = buf.getvalue()
    _check_binary(data, kind)

    def _write(tmp: str) -> None:
        with open(tmp, "wb") as fh:
            fh.write(data)

    return atomic_write_with(path, _write, force=force)


def write_ttf(font: Font, path: Any, *, max_error: float | None = None, force: bool = False) -> Path:
    """Write a TrueType font.

    TTF input: only the ``glyf`` entries of the replaced glyphs change (cubic segments through
    cu2qu's ``Cu2QuPointPen`` within ``max_error`` font units, quadratic ones as they are;
    their instructions are dropped, the other glyphs keep theirs; bounding boxes and the
    left side bearings in ``hmtx`` follow); every other table is copied.  UFO input: compiled
    by ``ufo2ft.compileTTF`` (cubic contours converted with ``cubicConversionError`` =
    ``max_error``; contour direction reversed only for cubic UFOs, the PostScript convention).
    OTF input: not supported (write UFO or OTF) -- :class:`InvalidInputError`.
    """
    _check_font(font)
    err = DEFAULT_MAX_ERROR if max_error is None else float(max_error)
    if not (err > 0):
        raise InvalidInputError(f"max_error must be positive; got {max_error!r}")
    check_overwrite(path, force)
    if font.kind == "otf":
        raise InvalidInputError("font must be TrueType or UFO to write TTF; got CFF outlines (write .otf or .ufo)")
    if font.kind == "ufo":
        ufo2ft = _require("ufo2ft")
        ufo = to_ufo(font)
        try:
            tt = ufo2ft.compileTTF(ufo, cubicConversionError=err / max(font.units_per_em, 1.0),
                                   reverseDirection=not font.quadratic())
        except Exception as exc:
            raise FormatError(f"UFO must compile with ufo2ft ({type(exc).__name__}: {exc})") from exc
        return _save(tt, path, "ttf", force)
    tt = font.copy_source()
    Cu2QuPointPen = _require("fontTools.pens.cu2quPen").Cu2QuPointPen
    TTGlyphPointPen = _require("fontTools.pens.ttGlyphPen").TTGlyphPointPen
    Program = _require("fontTools.ttLib.tables.ttProgram").Program
    glyf, hmtx = tt["glyf"], tt["hmtx"]
    for name, g in font.changed.items():
        pen = TTGlyphPointPen(None)
        g.draw_points(Cu2QuPointPen(pen, err, reverse_direction=False), components=False)
        new = pen.glyph()
        prog = Program()
        prog.fromBytecode(b"")
        new.program = prog
        glyf[name] = new
        new.recalcBounds(glyf)
        width, _ = hmtx[name]
        hmtx[name] = (width, getattr(new, "xMin", 0))
    return _save(tt, path, "ttf", force)


def write_otf(font: Font, path: Any, *, force: bool = False) -> Path:
    """Write a CFF OpenType font.

    OTF input: the replaced glyphs' CharStrings are redrawn with fontTools' ``T2CharStringPen``
    (their hints dropped), every other table copied.  UFO input: ``ufo2ft.compileOTF``.
    TTF input: :class:`InvalidInputError` (quadratic outlines; write .ttf or .ufo).
    """
    _check_font(font)
    check_overwrite(path, force)
    if font.kind == "ttf":
        raise InvalidInputError("font must be CFF or UFO to write OTF; got TrueType outlines (write .ttf or .ufo)")
    if font.kind == "ufo":
        ufo2ft = _require("ufo2ft")
        try:
            tt = ufo2ft.compileOTF(to_ufo(font))
        except Exception as exc:
            raise FormatError(f"UFO must compile with ufo2ft ({type(exc).__name__}: {exc})") from exc
        return _save(tt, path, "otf", force)
    tt = font.copy_source()
    T2CharStringPen = _require("fontTools.pens.t2CharStringPen").T2CharStringPen
    PointToSegmentPen = _require("fontTools.pens.pointPen").PointToSegmentPen
    cff = tt["CFF "].cff
    top = cff.topDictIndex[0]
    cs = top.CharStrings
    for name, g in font.changed.items():
        old = cs[name]
        private = getattr(old, "private", None) or top.Private
        width = tt["hmtx"][name][0]
        nominal = getattr(private, "nominalWidthX", 0)
        default = getattr(private, "defaultWidthX", 0)
        pen = T2CharStringPen(None if width == default else width - nominal, None)
        g.draw_points(PointToSegmentPen(pen), components=False)
        new = pen.getCharString(private=private, globalSubrs=cff.GlobalSubrs)
        cs[name] = new
    return _save(tt, path, "otf", force)
