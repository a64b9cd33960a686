"""The glyph model of :mod:`fairspline.fonts` and the readers of UFO, TTF and OTF files.

A contour is a cyclic list of points in point-pen order (the UFO convention, also what
fontTools' ``drawPoints`` gives for TrueType and CFF glyphs): an on-curve point carries the type
of the segment that ends at it, and the off-curve points before it are that segment's handles.
The start point is the first on-curve point of the list (fontTools' ``PointToSegmentPen`` rule).
"""

from __future__ import annotations

import copy
import io
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..errors import FormatError, InvalidInputError, MissingDependencyError

__all__ = ["Point", "Segment", "Contour", "Component", "Glyph", "Font", "read_font", "font_from_ufo", "ttf_to_ufo",
           "SEGMENT_TYPES"]

#: Types of on-curve points (the segment that ends there); off-curve points have type None.
SEGMENT_TYPES = ("move", "line", "curve", "qcurve")


def _require(module: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - the extra is installed in the project's venv
        raise MissingDependencyError(
            f"fairspline.fonts needs the optional dependency {module.split('.')[0]}: pip install 'fairspline[fonts]'"
        ) from exc


@dataclass(frozen=True)
class Point:
    """One contour point: ``type`` None (off-curve) or one of :data:`SEGMENT_TYPES`."""

    x: float
    y: float
    type: str | None = None
    smooth: bool = False
    name: str | None = None

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Segment:
    """One segment of a contour: ``type`` and its control points, start and end node included
    (a line: 2 points, a cubic: 4, a qcurve: its start node, the off-curves, its end node)."""

    type: str
    points: np.ndarray
    #: index in Contour.points of the segment's end node
    end: int


@dataclass(frozen=True)
class Contour:
    """A contour: its points in the file's order (start point and direction kept)."""

    points: tuple[Point, ...]

    @property
    def closed(self) -> bool:
        return not (self.points and self.points[0].type == "move")

    @property
    def nodes(self) -> list[int]:
        """Indices of the on-curve points, in order."""
        return [i for i, p in enumerate(self.points) if p.type is not None]

    def xy(self) -> np.ndarray:
        return np.array([p.xy for p in self.points], dtype=float).reshape(-1, 2)

    def segments(self) -> list[Segment]:
        """The segments from the start point round (closed) or to the end (open).

        A closed contour of off-curve points only (a TrueType circle of implied nodes) is one
        qcurve segment from and to the implied node between its last and first point.
        """
        pts, xy = self.points, self.xy()
        nodes = self.nodes
        if not nodes:
            if not pts:
                return []
            mid = 0.5 * (xy[-1] + xy[0])
            return [Segment("qcurve", np.vstack([mid, xy, mid]), -1)]
        out: list[Segment] = []
        n = len(pts)
        first = nodes[0]
        if not self.closed:
            order = nodes[1:]
        else:
            order = nodes[1:] + [first]
        prev = first
        for end in order:
            idx = list(range(prev, end + 1)) if end > prev else list(range(prev, n)) + list(range(0, end + 1))
            out.append(Segment(pts[end].type or "line", xy[idx], end))
            prev = end
        return out

    def with_xy(self, xy: np.ndarray) -> "Contour":
        """The same points moved to ``xy`` (same types, flags and names)."""
        return Contour(tuple(replace(p, x=float(a), y=float(b)) for p, (a, b) in zip(self.points, np.asarray(xy))))


@dataclass(frozen=True)
class Component:
    base: str
    transformation: tuple[float, float, float, float, float, float] = (1, 0, 0, 1, 0, 0)


@dataclass(frozen=True)
class Glyph:
    """A glyph's outline: contours and components, with its advance width and unicodes."""

    name: str
    contours: tuple[Contour, ...] = ()
    components: tuple[Component, ...] = ()
    width: float = 0.0
    unicodes: tuple[int, ...] = ()

    @property
    def n_nodes(self) -> int:
        return sum(len(c.nodes) for c in self.contours)

    def draw_points(self, pen: Any, *, components: bool = True) -> None:
        """Draw onto a fontTools point pen (contours, then components)."""
        for c in self.contours:
            pen.beginPath()
            for p in c.points:
                pen.addPoint(p.xy, segmentType=p.type, smooth=p.smooth, name=p.name)
            pen.endPath()
        if components:
            for comp in self.components:
                pen.addComponent(comp.base, comp.transformation)


class _Recorder:
    """A point pen collecting contours and components."""

    def __init__(self) -> None:
        self.contours: list[Contour] = []
        self.components: list[Component] = []
        self._cur: list[Point] | None = None

    def beginPath(self, identifier: Any = None, **kw: Any) -> None:
        self._cur = []

    def addPoint(self, pt: Any, segmentType: str | None = None, smooth: bool = False, name: str | None = None,
                 identifier: Any = None, **kw: Any) -> None:
        assert self._cur is not None
        self._cur.append(Point(float(pt[0]), float(pt[1]), segmentType, bool(smooth), name))

    def endPath(self) -> None:
        if self._cur:
            self.contours.append(Contour(tuple(self._cur)))
        self._cur = None

    def addComponent(self, base: str, transformation: Any, identifier: Any = None, **kw: Any) -> None:
        self.components.append(Component(base, tuple(float(v) for v in transformation)))  # type: ignore[arg-type]


def _record(draw: Any) -> tuple[tuple[Contour, ...], tuple[Component, ...]]:
    rec = _Recorder()
    draw(rec)
    return tuple(rec.contours), tuple(rec.components)


class Font:
    """A font read by :func:`read_font`: its glyphs as :class:`Glyph` models and its source.

    ``source`` is the ufoLib2.Font or the fontTools TTFont it was read from; the writers work
    on a copy of it, so the input is never changed.  :meth:`replace` records changed glyphs.
    """

    def __init__(self, kind: str, source: Any, path: Path | None = None, data: bytes | None = None) -> None:
        self.kind = kind
        self.source = source
        self.path = path
        self._data = data  # the binary file's bytes, for the writers' fresh copy
        self.changed: dict[str, Glyph] = {}
        self._cache: dict[str, Glyph] = {}
        if kind == "ufo":
            order = list(source.glyphOrder) or []
            rest = [n for n in source.keys() if n not in set(order)]
            self.glyph_order = [n for n in order if n in source] + sorted(rest)
            self.units_per_em = float(source.info.unitsPerEm or 1000)
        else:
            self.glyph_order = list(source.getGlyphOrder())
            self.units_per_em = float(source["head"].unitsPerEm)
            self._glyphset = source.getGlyphSet()
        self._names = set(self.glyph_order)

    def __contains__(self, name: object) -> bool:
        return name in self._names

    def __iter__(self) -> Iterator[str]:
        return iter(self.glyph_order)

    def __len__(self) -> int:
        return len(self.glyph_order)

    def original(self, name: str) -> Glyph:
        """The glyph as read (ignoring :meth:`replace`)."""
        if name not in self._names:
            raise InvalidInputError(f"glyph must be a glyph of the font; got {name!r}")
        if name not in self._cache:
            if self.kind == "ufo":
                g = self.source[name]
                contours, components = _record(g.drawPoints)
                self._cache[name] = Glyph(name, contours, components, float(g.width or 0.0), tuple(g.unicodes))
            else:
                contours, components = _record(self._glyphset[name].drawPoints)
                width = float(self.source["hmtx"][name][0])
                self._cache[name] = Glyph(name, contours, components, width, tuple(self._unicodes().get(name, ())))
        return self._cache[name]

    def _unicodes(self) -> dict[str, list[int]]:
        if not hasattr(self, "_umap"):
            umap: dict[str, list[int]] = {}
            cmap = self.source["cmap"].getBestCmap() if "cmap" in self.source else None
            for code, gname in sorted((cmap or {}).items()):
                umap.setdefault(gname, []).append(code)
            self._umap = umap
        return self._umap

    def __getitem__(self, name: str) -> Glyph:
        return self.changed.get(name) or self.original(name)

    def replace(self, glyph: Glyph) -> None:
        """Record a changed glyph (only its contours are written; it must be in the font)."""
        if glyph.name not in self._names:
            raise InvalidInputError(f"glyph must be a glyph of the font; got {glyph.name!r}")
        self.changed[glyph.name] = glyph

    def copy_source(self) -> Any:
        """A fresh copy of the source object (the writers change the copy, never the input)."""
        if self.kind == "ufo":
            return copy.deepcopy(self.source)
        TTFont = _require("fontTools.ttLib").TTFont
        if self._data is not None:
            return TTFont(io.BytesIO(self._data))
        buf = io.BytesIO()
        self.source.save(buf)
        return TTFont(io.BytesIO(buf.getvalue()))

    def quadratic(self) -> bool:
        """True when every contour of the font is quadratic (TrueType, or a UFO made from one)."""
        if self.kind == "ttf":
            return True
        if self.kind == "otf":
            return False
        types = {p.type for n in self.glyph_order[:200] for c in self.original(n).contours for p in c.points}
        return "curve" not in types and "qcurve" in types


def font_from_ufo(ufo: Any) -> Font:
    """Wrap an in-memory ``ufoLib2.Font``."""
    return Font("ufo", ufo)


def read_font(path: Any) -> Font:
    """Read a font: ``.ufo`` through ufoLib2, ``.ttf``/``.otf`` (and ``.ttc``-free TrueType or CFF)
    through fontTools.

    Raises
    ------
    FormatError
        The path is not a font fairspline can read (or a damaged one).
    """
    if isinstance(path, Font):
        return path
    p = Path(path)
    if not p.exists():
        raise InvalidInputError(f"path must be an existing font file or UFO folder; got {str(p)!r}")
    if p.is_dir() or p.suffix.lower() == ".ufo":
        ufoLib2 = _require("ufoLib2")
        try:
            ufo = ufoLib2.Font.open(p, lazy=False)
        except Exception as exc:
            raise FormatError(f"font must be a readable UFO ({type(exc).__name__}: {exc})", path=p) from exc
        return Font("ufo", ufo, p)
    TTFont = _require("fontTools.ttLib").TTFont
    data = p.read_bytes()
    try:
        tt = TTFont(io.BytesIO(data))
        kind = "ttf" if "glyf" in tt else "otf" if "CFF " in tt else ""
        tt["maxp"]
    except Exception as exc:
        raise FormatError(f"font must be a TrueType or OpenType file ({type(exc).__name__}: {exc})", path=p) from exc
    if not kind:
        raise FormatError("font must have TrueType (glyf) or CFF outlines; got neither", path=p)
    return Font(kind, tt, p, data)


def ttf_to_ufo(font: Any) -> Any:
    """Convert a TrueType/OpenType font (path, TTFont or :class:`Font`) into a ``ufoLib2.Font``.

    Kept: the info fields fontTools knows (family and style names, version, UPM, ascender,
    descender, x-height, cap height, italic angle, underline), the glyph order, unicodes,
    advance widths, the contours as drawn by the point pen (quadratic kept as ``qcurve``, so no
    conversion error), components, and pair kerning of a legacy ``kern`` table (format 0).
    Not converted: GPOS kerning and features, hinting.
    """
    ufoLib2 = _require("ufoLib2")
    src = font if isinstance(font, Font) else read_font(font) if not hasattr(font, "getGlyphOrder") else Font(
        "ttf" if "glyf" in font else "otf", font)
    tt = src.source
    if src.kind == "ufo":
        return copy.deepcopy(tt)
    ufo = ufoLib2.Font()
    info = ufo.info
    names = tt["name"]
    info.familyName = names.getBestFamilyName()
    info.styleName = names.getBestSubFamilyName()
    info.unitsPerEm = tt["head"].unitsPerEm
    info.versionMajor, minor = divmod(round(tt["head"].fontRevision * 1000), 1000)
    info.versionMinor = int(minor)
    if "OS/2" in tt:
        os2 = tt["OS/2"]
        info.ascender, info.descender = os2.sTypoAscender, os2.sTypoDescender
        info.xHeight = getattr(os2, "sxHeight", None) or None
        info.capHeight = getattr(os2, "sCapHeight", None) or None
    else:
        info.ascender, info.descender = tt["hhea"].ascent, tt["hhea"].descent
    if "post" in tt:
        info.italicAngle = tt["post"].italicAngle
        info.postscriptUnderlinePosition = tt["post"].underlinePosition
        info.postscriptUnderlineThickness = tt["post"].underlineThickness
    for name in src.glyph_order:
        g = src.original(name)
        ug = ufo.newGlyph(name)
        ug.width = g.width
        ug.unicodes = list(g.unicodes)
        g.draw_points(ug.getPointPen())
    ufo.glyphOrder = list(src.glyph_order)
    if "kern" in tt:
        for sub in getattr(tt["kern"], "kernTables", []):
            table = getattr(sub, "kernTable", None)
            if getattr(sub, "format", None) == 0 and table:
                for (left, right), value in table.items():
                    if left in ufo and right in ufo:
                        ufo.kerning[(left, right)] = value
    return ufo


