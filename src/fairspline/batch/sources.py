"""Batch sources: every outline and curve in files, directories, globs, fonts, GeoJSON and SVG.

:func:`expand` turns the command line's SOURCES into :class:`Entity` objects (one polyline or
one B-spline curve each, with the file it came from and a name unique within the batch) and a
list of per-source problems.  A source that cannot be read is reported and skipped; the rest
of the batch goes on.

Readers
-------
- point files (.csv, .dat, .txt, .xyz, points .json) through :func:`fairspline.io.read_points`;
- curve files (.json, .step/.stp, .iges/.igs, .3dm): every curve in the file (one isolated read);
- .dxf: every SPLINE with control points (a curve), and every LWPOLYLINE, POLYLINE and SPLINE
  defined by fit points only (a polyline);
- fonts (.ttf, .otf) through fontTools: every contour of every glyph, or of the glyphs of a
  character set.  Quadratic (TrueType) and cubic (CFF) segments are sampled evenly in t, more
  densely where a segment turns (at most 5 degrees per edge), so the polyline's corners are the
  outline's corners and nothing else;
- .geojson (and .json documents of GeoJSON type): LineString, MultiLineString (open),
  Polygon and MultiPolygon rings (closed), in features, collections or bare geometries;
- .svg: the ``d`` of every ``<path>`` (fontTools' SVG path parser: lines, Béziers and arcs),
  each subpath one polyline, closed when it ends with ``Z``.
"""

from __future__ import annotations

import glob
import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Iterator

import numpy as np

from ..errors import FormatError, InvalidInputError

__all__ = ["Entity", "SourceError", "expand", "source_labels", "read_source", "font_outlines", "path_outlines", "SUFFIXES"]

POINT_SUFFIXES = (".csv", ".dat", ".txt", ".xyz")
CURVE_SUFFIXES = (".step", ".stp", ".iges", ".igs", ".3dm")
FONT_SUFFIXES = (".ttf", ".otf")
#: Every suffix a directory source is searched for.
SUFFIXES = POINT_SUFFIXES + CURVE_SUFFIXES + FONT_SUFFIXES + (".json", ".dxf", ".geojson", ".svg")

#: Curved font and SVG segments: at least this many interior samples, and more where the
#: segment turns by more than QUAD_MAX_TURN degrees per edge (so that a corner test at 10
#: degrees finds the real corners only).
MIN_SAMPLES = 2
MAX_TURN = 5.0
#: Safety cap on the number of curves taken from one CAD file.
MAX_CAD_CURVES = 100_000


@dataclass
class Entity:
    """One polyline (``points``) or one B-spline (``curve``) of a source."""

    source: str
    name: str
    points: np.ndarray | None = None
    curve: Any = None
    closed: bool = False
    meta: dict = field(default_factory=dict)
    #: The source outline the entity belongs to (a glyph for a font contour); default its name.
    group: str = ""
    #: The polyline samples an exact outline (a font's or an SVG path's segments, sampled so
    #: that it turns by more than 10 degrees only at the outline's own corners): it is split at
    #: those turns.  Otherwise (point files, GeoJSON, DXF polylines) its corners are decided
    #: from the data (:func:`fairspline.runs.data_corner_indices`).
    sampled: bool = False

    @property
    def outline(self) -> str:
        return self.group or self.name


@dataclass
class SourceError:
    """A source (or one item of it) that could not be read."""

    source: str
    error: str


_SAFE = re.compile(r"[^A-Za-z0-9._+-]+")


def safe_name(text: str) -> str:
    """A file-name-safe version of ``text`` (other characters become ``_``)."""
    s = _SAFE.sub("_", text).strip("._") or "_"
    return s[:120]


# ------------------------------------------------------------------ curved segments as polylines
def _turn(u: np.ndarray, v: np.ndarray) -> float:
    nu, nv = float(np.linalg.norm(u)), float(np.linalg.norm(v))
    if nu == 0.0 or nv == 0.0:
        return 0.0
    return float(np.degrees(np.arccos(np.clip(float(u @ v) / (nu * nv), -1.0, 1.0))))


def _count(turn: float) -> int:
    return max(MIN_SAMPLES, int(np.ceil(turn / MAX_TURN)) - 1)


def _quadratic(p0: np.ndarray, c: np.ndarray, p1: np.ndarray) -> list[np.ndarray]:
    k = _count(_turn(c - p0, p1 - c))
    return [(1 - t) ** 2 * p0 + 2 * t * (1 - t) * c + t**2 * p1 for t in np.arange(1, k + 1) / (k + 1)]


def _cubic(p0: np.ndarray, c1: np.ndarray, c2: np.ndarray, p1: np.ndarray) -> list[np.ndarray]:
    k = _count(_turn(c1 - p0, c2 - c1) + _turn(c2 - c1, p1 - c2))
    ts = np.arange(1, k + 1) / (k + 1)
    return [(1 - t) ** 3 * p0 + 3 * t * (1 - t) ** 2 * c1 + 3 * t**2 * (1 - t) * c2 + t**3 * p1 for t in ts]


def pen_polylines(ops: list) -> list[tuple[np.ndarray, bool]]:
    """A fontTools RecordingPen's operations as ``(polyline, closed)`` pairs.

    On-curve points are kept; curved segments add interior samples (module docstring).  A
    closed polyline does not repeat its first point.
    """
    from fontTools.pens.basePen import decomposeQuadraticSegment, decomposeSuperBezierSegment

    out: list[tuple[np.ndarray, bool]] = []
    cur: list[np.ndarray] = []

    def finish(closed: bool) -> None:
        pts = list(cur)
        if closed and len(pts) > 1 and np.allclose(pts[-1], pts[0]):
            pts = pts[:-1]
        if len(pts) >= 2:
            out.append((np.array(pts, dtype=float), closed and len(pts) >= 3))

    for op, args in ops:
        if op == "moveTo":
            if cur:
                finish(False)
            cur = [np.asarray(args[0], dtype=float)]
        elif op == "lineTo":
            cur.append(np.asarray(args[0], dtype=float))
        elif op == "qCurveTo":
            pts = list(args)
            if pts[-1] is None:  # a contour of off-curve points only: close on the implied point
                pts = pts[:-1]
                start = (np.asarray(pts[-1], float) + np.asarray(pts[0], float)) / 2
                cur = [start]
                pts = pts + [tuple(start)]
            p0 = cur[-1]
            for c, p1 in decomposeQuadraticSegment(pts):
                c_, p1_ = np.asarray(c, float), np.asarray(p1, float)
                cur.extend(_quadratic(p0, c_, p1_))
                cur.append(p1_)
                p0 = p1_
        elif op == "curveTo":
            p0 = cur[-1]
            for c1, c2, p1 in decomposeSuperBezierSegment(list(args)):
                a, b, e = (np.asarray(x, float) for x in (c1, c2, p1))
                cur.extend(_cubic(p0, a, b, e))
                cur.append(e)
                p0 = e
        elif op in ("closePath", "endPath"):
            finish(op == "closePath")
            cur = []
    if cur:
        finish(False)
    return out


# ------------------------------------------------------------------------------------ readers
def font_outlines(path: str | os.PathLike, chars: str | None = None) -> list[Entity]:
    """Every contour of every glyph of a TTF/OTF font (or of the glyphs of ``chars``).

    Raises
    ------
    FormatError
        The file is not a font, or it has no glyph with an outline.
    """
    try:
        from fontTools.pens.recordingPen import RecordingPen
        from fontTools.ttLib import TTFont
    except ImportError as exc:  # pragma: no cover - fonttools is in the batch extra
        from ..errors import MissingDependencyError

        raise MissingDependencyError("font sources need the optional dependency fontTools: pip install 'fairspline[batch]'") from exc
    import logging

    logging.getLogger("fontTools").setLevel(logging.ERROR)  # e.g. "'created' timestamp seems very low"
    try:
        font = TTFont(str(path), lazy=True)
        glyphs = font.getGlyphSet()
        if chars is None:
            names = list(font.getGlyphOrder())
        else:
            cmap = font.getBestCmap() or {}
            names = list(dict.fromkeys(cmap[ord(ch)] for ch in chars if ord(ch) in cmap))
    except Exception as exc:
        raise FormatError(f"is not a readable font ({type(exc).__name__}: {exc})", path=path) from exc
    stem = Path(path).stem
    out: list[Entity] = []
    try:
        for gname in names:
            pen = RecordingPen()
            glyphs[gname].draw(pen)
            for ci, (pts, closed) in enumerate(pen_polylines(pen.value)):
                g = f"{stem}/{safe_name(gname)}"
                out.append(Entity(str(path), f"{g}/c{ci}", points=pts, closed=closed, meta={"glyph": gname}, group=g,
                                  sampled=True))
    except Exception as exc:
        raise FormatError(f"glyph outlines could not be read ({type(exc).__name__}: {exc})", path=path) from exc
    finally:
        font.close()
    if not out:
        raise FormatError("font has no glyph outline" + ("" if chars is None else f" for the characters {chars!r}"), path=path)
    return out


def path_outlines(path: str | os.PathLike) -> list[Entity]:
    """The subpaths of every ``<path d=...>`` of an SVG file."""
    import xml.etree.ElementTree as ET

    from fontTools.pens.recordingPen import RecordingPen
    from fontTools.svgLib.path.parser import parse_path

    try:
        root = ET.parse(str(path)).getroot()
    except (ET.ParseError, OSError) as exc:
        raise FormatError(f"is not a readable SVG file ({exc})", path=path) from exc
    stem = Path(path).stem
    out: list[Entity] = []
    k = 0
    for el in root.iter():
        if not el.tag.endswith("path") or not el.get("d"):
            continue
        pen = RecordingPen()
        try:
            parse_path(el.get("d"), pen)
        except Exception as exc:
            raise FormatError(f"path {el.get('id') or k} has a malformed d attribute ({exc})", path=path) from exc
        label = safe_name(el.get("id") or f"path{k}")
        for si, (pts, closed) in enumerate(pen_polylines(pen.value)):
            out.append(Entity(str(path), f"{stem}/{label}/s{si}", points=pts, closed=closed, group=f"{stem}/{label}",
                              sampled=True))
        k += 1
    if not out:
        raise FormatError("SVG file has no path", path=path)
    return out


def _ring(coords: Any, closed: bool) -> np.ndarray:
    p = np.asarray(coords, dtype=float)
    if p.ndim != 2 or p.shape[1] < 2:
        raise FormatError(f"coordinates must be a list of positions; got shape {p.shape}", field="coordinates")
    p = p[:, :3] if p.shape[1] >= 3 and np.any(p[:, 2] != 0) else p[:, :2]
    if closed and len(p) > 1 and np.allclose(p[0], p[-1]):
        p = p[:-1]
    return p


def geojson_outlines(path: str | os.PathLike, document: Any = None) -> list[Entity]:
    """Every LineString and Polygon ring of a GeoJSON document (features, collections, geometries)."""
    if document is None:
        try:
            document = json.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise FormatError(f"is not a readable GeoJSON file ({exc})", path=path) from exc
    stem = Path(path).stem
    out: list[Entity] = []

    def geometries(node: Any, label: str) -> Iterator[tuple[str, dict]]:
        if not isinstance(node, dict):
            return
        kind = node.get("type")
        if kind == "FeatureCollection":
            for i, f in enumerate(node.get("features") or []):
                yield from geometries(f, f"f{i}")
        elif kind == "Feature":
            props = node.get("properties") or {}
            name = props.get("name") if isinstance(props, dict) else None
            yield from geometries(node.get("geometry"), safe_name(str(name)) if name else label)
        elif kind == "GeometryCollection":
            for i, g in enumerate(node.get("geometries") or []):
                yield from geometries(g, f"{label}-g{i}")
        elif isinstance(kind, str):
            yield label, node

    try:
        for label, g in geometries(document, "g0"):
            kind, coords = g.get("type"), g.get("coordinates") or []
            lines: list[tuple[Any, bool]] = []
            if kind == "LineString":
                lines = [(coords, False)]
            elif kind == "MultiLineString":
                lines = [(c, False) for c in coords]
            elif kind == "Polygon":
                lines = [(c, True) for c in coords]
            elif kind == "MultiPolygon":
                lines = [(r, True) for poly in coords for r in poly]
            for i, (c, closed) in enumerate(lines):
                pts = _ring(c, closed)
                if len(pts) >= 2:
                    out.append(Entity(str(path), f"{stem}/{label}/l{i}", points=pts, closed=closed and len(pts) >= 3))
    except (TypeError, ValueError, AttributeError) as exc:
        raise FormatError(f"GeoJSON coordinates must be lists of positions ({exc})", path=path) from exc
    if not out:
        raise FormatError("GeoJSON document has no LineString or Polygon", path=path)
    return out


def dxf_entities(path: str | os.PathLike) -> list[Entity]:
    """Every SPLINE (a curve; fit points only: a polyline), LWPOLYLINE and POLYLINE of a DXF modelspace."""
    from ..io import curve_from_cad, require

    ezdxf = require("ezdxf", "DXF")
    try:
        doc = ezdxf.readfile(str(path))
    except Exception as exc:  # ezdxf raises IOError, DXFStructureError, UnicodeError, ...
        raise FormatError(f"is not a readable DXF file ({type(exc).__name__}: {exc})", path=path) from exc
    stem = Path(path).stem
    out: list[Entity] = []
    for e in doc.modelspace():
        kind = e.dxftype()
        label = f"{stem}/{safe_name(e.dxf.layer)}/{kind.lower()}-{e.dxf.handle}"
        if kind == "SPLINE":
            if e.control_point_count() > 0:
                w = np.asarray(e.weights, dtype=float) if len(e.weights) else None
                curve = curve_from_cad(np.asarray(e.knots, float), np.asarray(e.control_points, float), int(e.dxf.degree),
                                       weights=w, path=path, what=f"SPLINE {e.dxf.handle}")
                out.append(Entity(str(path), label, curve=curve, closed=bool(e.closed)))
            elif e.fit_point_count() > 1:
                out.append(Entity(str(path), label, points=_ring(np.asarray(e.fit_points, float), bool(e.closed)), closed=bool(e.closed)))
        elif kind == "LWPOLYLINE" and len(e) > 1:
            ocs, elev = e.ocs(), float(e.dxf.elevation)
            pts = np.asarray(list(ocs.points_to_wcs((x, y, elev) for x, y in e.get_points("xy"))), dtype=float)
            out.append(Entity(str(path), label, points=_ring(pts, bool(e.closed)), closed=bool(e.closed)))
        elif kind == "POLYLINE" and len(e) > 1 and (e.is_2d_polyline or e.is_3d_polyline):
            pts = np.asarray(list(e.points_in_wcs()), dtype=float)
            out.append(Entity(str(path), label, points=_ring(pts, bool(e.is_closed)), closed=bool(e.is_closed)))
    if not out:
        raise FormatError("DXF file has no SPLINE, LWPOLYLINE or POLYLINE", path=path)
    return out


def cad_curves(path: str | os.PathLike) -> list[Entity]:
    """Every curve of a STEP, IGES or 3dm file, from one isolated read (:func:`fairspline.io.read_curves`)."""
    from ..io import read_curves

    stem = Path(path).stem
    curves = read_curves(path)
    if len(curves) > MAX_CAD_CURVES:
        raise FormatError(f"file must hold at most {MAX_CAD_CURVES} curves; got {len(curves)}", path=path)
    return [Entity(str(path), f"{stem}/curve{i}", curve=c, closed=False) for i, c in enumerate(curves)]


def _json_entities(path: Path) -> list[Entity]:
    from ..io import json_

    document = json_.read_json_document(path)
    if isinstance(document, dict) and document.get("type") in (
        "FeatureCollection", "Feature", "GeometryCollection", "LineString", "MultiLineString", "Polygon", "MultiPolygon"
    ):
        return geojson_outlines(path, document)
    try:
        curve = json_.curve_from_dict(document, path=path)
        return [Entity(str(path), path.stem, curve=curve, closed=False)]
    except FormatError:
        ps = json_.points_from_dict(document, path=path)
        return [Entity(str(path), path.stem, points=ps.points, closed=bool(ps.closed))]


def read_source(path: str | os.PathLike, chars: str | None = None) -> list[Entity]:
    """The entities of one file, by suffix (module docstring)."""
    p = Path(path)
    suffix = p.suffix.lower()
    if not p.is_file():
        raise FormatError("file must exist and be a regular file", path=path)
    if suffix in FONT_SUFFIXES:
        return font_outlines(p, chars)
    if suffix == ".svg":
        return path_outlines(p)
    if suffix == ".geojson":
        return geojson_outlines(p)
    if suffix == ".json":
        return _json_entities(p)
    if suffix == ".dxf":
        return dxf_entities(p)
    if suffix in CURVE_SUFFIXES:
        return cad_curves(p)
    if suffix in POINT_SUFFIXES:
        from ..io import read_points

        ps = read_points(p)
        return [Entity(str(p), p.stem, points=ps.points, closed=bool(ps.closed))]
    raise FormatError(f"file type must be one of {', '.join(SUFFIXES)} (by suffix); got {suffix or 'no suffix'!r}", path=path)


def _files(source: str) -> tuple[list[Path], Path]:
    """The files of one source, and the folder their output names are taken relative to."""
    p = Path(source)
    if p.is_dir():
        return sorted(f for f in p.rglob("*") if f.is_file() and f.suffix.lower() in SUFFIXES), p
    if any(ch in source for ch in "*?["):
        head = Path(re.split(r"[*?\[]", source, maxsplit=1)[0] + "x").parent  # the folder before the first pattern
        return sorted(Path(f) for f in glob.glob(source, recursive=True) if Path(f).is_file()), head
    return [p], p.parent


def source_labels(files: list[Path], bases: list[Path]) -> list[str]:
    """The output name of each file: its path without suffix, relative to the common folder of
    the sources' folders (a directory source: itself; a file: its folder; a glob: the folder
    before its first pattern), each part made file-name safe.  ``DIR/sub/a.csv`` of the source
    ``DIR`` is ``sub/a``.  Two files that differ only in their suffix keep it (``a.csv``, ``a.dat``)."""
    if not files:
        return []
    absf = [Path(os.path.abspath(f)) for f in files]
    try:
        root = Path(os.path.commonpath([os.path.abspath(b) for b in bases] + [str(f.parent) for f in absf]))
    except ValueError:  # different drives
        root = Path(absf[0].anchor)

    def label(f: Path, keep_suffix: bool) -> str:
        rel = f.relative_to(root) if f.is_relative_to(root) else Path(f.name)
        parts = [*rel.parts[:-1], rel.name if keep_suffix else rel.stem]
        return "/".join(safe_name(x) for x in parts)

    plain = [label(f, False) for f in absf]
    clash = {x for x in plain if plain.count(x) > 1}
    # (the same file given twice keeps one name: the batch's ~2 marks the second)
    return [label(f, True) if x in clash and len({g for g, y in zip(absf, plain) if y == x}) > 1 else x
            for f, x in zip(absf, plain)]


def _rename(found: list[Entity], path: Path, label: str) -> None:
    """Name a file's entities after its output name: the file itself when it holds one entity,
    ``LABEL/ENTITY`` (the reader's name of the entity within the file) when it holds more."""
    stem = path.stem
    for e in found:
        if len(found) == 1:
            e.name, e.group = label, ""
            continue
        e.name = label + e.name[len(stem):] if e.name.startswith(stem) else f"{label}/{e.name}"
        if e.group:
            e.group = label + e.group[len(stem):] if e.group.startswith(stem) else f"{label}/{e.group}"


def expand(sources: Iterable[str | os.PathLike], chars: str | None = None) -> tuple[list[Entity], list[SourceError]]:
    """All entities of ``sources`` (files, directories searched recursively, globs), and the problems.

    Entities are named after their file's path without suffix (:func:`source_labels`: folders
    kept, relative to the sources' common folder), followed by the entity's name within the
    file when the file holds more than one (``sub/a``, ``parts/curve1``, ``font/S/c0``).  A name
    that is still repeated (the same file given twice) gets ``~2``, ``~3``...  A source that
    matches no file, or a file that cannot be read, gives a :class:`SourceError` and the
    others are still read.
    """
    if isinstance(sources, (str, os.PathLike)):
        raise InvalidInputError(f"sources must be a list of paths; got a single {type(sources).__name__}")
    entities: list[Entity] = []
    errors: list[SourceError] = []
    seen: dict[str, int] = {}
    listed: list[tuple[str, list[Path], Path]] = [(os.fspath(src), *_files(os.fspath(src))) for src in sources]
    all_files = [f for _, files, _ in listed for f in files]
    labels = iter(source_labels(all_files, [b for _, files, b in listed if files]))
    for src, files, _ in listed:
        if not files:
            errors.append(SourceError(src, "matches no readable file"))
        for f in files:
            label = next(labels)
            try:
                found = read_source(f, chars)
            except (FormatError, InvalidInputError, OSError) as exc:
                errors.append(SourceError(str(f), str(exc)))
                continue
            except Exception as exc:  # a reader library's own error: report it, go on
                errors.append(SourceError(str(f), f"{type(exc).__name__}: {exc}"))
                continue
            _rename(found, f, label)
            for e in found:
                n = seen.get(e.name, 0) + 1
                seen[e.name] = n
                if n > 1:
                    e.name = f"{e.name}~{n}"
                    e.group = e.group and f"{e.group}~{n}"
                entities.append(e)
    return entities, errors
