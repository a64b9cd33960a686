"""Font glyphs in the editor: list the glyphs of an uploaded font, open one as curves, write it back.

An upload is a TrueType or OpenType file (``.ttf``, ``.otf``) or a UFO, which is a folder and so
travels zipped (``.ufoz``, or a ``.zip`` holding one ``.ufo`` folder).  The server keeps nothing
between requests: the page sends the font's bytes with each request (within the API's body
limit, :data:`fairspline.web.models.MAX_BODY_BYTES`), and every request reads them into a
private temporary directory of its own, removed when it answers.  A zip is unpacked member by
member under checks (:func:`unpack_ufo_zip`): no absolute names, no ``..``, no links, at most
:data:`MAX_ZIP_MEMBERS` members and :data:`MAX_UNZIPPED_BYTES` bytes in all, counted on the
bytes actually inflated (a zip bomb stops there).  The font is read by
:func:`fairspline.fonts.read_font` (fontTools and ufoLib2, pure Python: read in the server's
process, as DXF is).

**A glyph as curves.**  Each contour is cut at its corner nodes into smooth runs, with the rule
of :func:`fairspline.fonts.fair_glyph`: a node whose one-sided tangents differ by more than
:data:`CORNER_ANGLE` degrees, a node flagged not smooth in a font that flags smooth nodes, and
both ends of every line segment.  Lines stay lines (shown, not edited); each smooth run is
sampled on its Bézier pieces (:data:`SAMPLES_PER_PIECE` per piece) and interpolated by the
quintic of :func:`fairspline.interpolate` (centripetal parameters), closed and periodic for a
contour without corners.

**Back into the font.**  ``mode="curves"``: the edited runs are converted with
:func:`fairspline.to_beziers` (nodes at ends, inflections and x/y extremes) within a share of the
tolerance, their ends put back exactly on the glyph's corner nodes, the lines kept, and the
contour's start point kept; the result replaces the glyph's contours in a copy of the font
(TrueType: quadratics by cu2qu).  ``mode="fair"``: :func:`fairspline.fonts.fair_glyph` fairs
the original glyph within the tolerance.  Either answer carries the measured deviation from the
original outline (:func:`fairspline.fonts.measure_deviation`).  The uploaded bytes are never
changed; every other glyph and table is the input's.
"""

from __future__ import annotations

import io
import math
import stat
import tempfile
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np

from .. import fonts
from ..beziers import to_beziers
from ..bspline import BSpline
from ..errors import FormatError, InvalidInputError
from ..fonts import fairglyph
from ..generation import interpolate
from .convert import curve_document

__all__ = ["FONT_SUFFIXES", "FONT_EXPORT_FORMATS", "FONT_MEDIA_TYPES", "MAX_ZIP_MEMBERS", "MAX_UNZIPPED_BYTES",
           "CORNER_ANGLE", "SAMPLES_PER_PIECE", "FIT_SHARE", "QUADRATIC_SHARE", "INTERPOLATION_SHARE", "GRID_ROUNDING",
           "MAX_GLYPHS_LISTED", "default_tolerance", "fair_tolerance",
           "unpack_ufo_zip", "open_font", "list_glyphs", "glyph_runs", "glyph_from_curves", "export_glyph", "Run"]

#: Extensions of font uploads.
FONT_SUFFIXES = (".ttf", ".otf", ".ufoz", ".zip")
#: What the export answers with: the whole font as the input's kind, a zipped UFO, or the glyph alone.
FONT_EXPORT_FORMATS = ("font", "ufoz", "glif")
FONT_MEDIA_TYPES = {".ttf": "font/ttf", ".otf": "font/otf", ".ufoz": "application/zip", ".glif": "application/xml"}
#: Members of an uploaded zip, and their inflated bytes in all.
MAX_ZIP_MEMBERS = 20000
MAX_UNZIPPED_BYTES = 64 * 2**20
#: Degrees between one-sided tangents that make a node a corner: fairspline.fonts' own default.
CORNER_ANGLE = fairglyph.DEFAULT_ANGLE
#: Samples per Bézier piece of a run: fairspline.fonts' own.
SAMPLES_PER_PIECE = fairglyph.SAMPLES_PER_PIECE
#: Shares of the tolerance given to the Bézier fit of the edited curves, to cu2qu (TrueType) and
#: to the runs' interpolation of the outline; the rest, less :data:`GRID_ROUNDING` for a binary
#: font, is the fairing's (:func:`fair_tolerance`).
FIT_SHARE = 0.15
QUADRATIC_SHARE = 0.1
INTERPOLATION_SHARE = 0.05
#: TrueType and CFF store integer coordinates: rounding a point moves it by up to sqrt(2) / 2.
GRID_ROUNDING = math.sqrt(0.5)
#: Glyphs listed at most (a bigger font is listed in part, and says so).
MAX_GLYPHS_LISTED = 5000


# ---------------------------------------------------------------------- uploads
def _member_path(name: str) -> PurePosixPath:
    p = PurePosixPath(name.replace("\\", "/"))
    if p.is_absolute() or any(part in ("..", "") for part in p.parts) or ":" in p.parts[0]:
        raise FormatError(f"zip members must have relative paths inside the archive; got {name[:60]!r}")
    return p


def unpack_ufo_zip(data: bytes, dest: Path, name: str) -> Path:
    """Unpack a zipped UFO (``.ufoz`` or a ``.zip`` of one ``.ufo`` folder) into ``dest``; its folder.

    Refused (FormatError): not a zip, a member with an absolute path, ``..``, a drive or a link,
    more than :data:`MAX_ZIP_MEMBERS` members or :data:`MAX_UNZIPPED_BYTES` inflated bytes (counted
    while inflating, not trusted from the directory), anything but exactly one top-level folder
    ending in ``.ufo`` (a ``.ufoz`` may also hold the UFO's files at its top level).
    """
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except (zipfile.BadZipFile, OSError, ValueError) as exc:
        raise FormatError(f"file must be a zip archive holding a .ufo folder; got {type(exc).__name__}", path=name) from exc
    with zf:
        infos = zf.infolist()
        if len(infos) > MAX_ZIP_MEMBERS:
            raise FormatError(f"zip must hold at most {MAX_ZIP_MEMBERS} members; got {len(infos)}", path=name)
        paths = []
        for info in infos:
            mode = info.external_attr >> 16
            if stat.S_ISLNK(mode):
                raise FormatError(f"zip members must not be links; got {info.filename[:60]!r}", path=name)
            paths.append(_member_path(info.filename))
        tops = {p.parts[0] for p in paths if not (p.parts[0] == "__MACOSX")}
        ufo_tops = [t for t in tops if t.lower().endswith(".ufo")]
        if len(ufo_tops) == 1 and len(tops) == 1:
            root = dest / "upload.ufo"
            strip = 1
        elif "metainfo.plist" in tops:  # a UFOZ whose files are at the top level
            root = dest / "upload.ufo"
            strip = 0
        else:
            shown = ", ".join(sorted(tops)[:4]) or "nothing"
            raise FormatError(f"zip must hold exactly one .ufo folder; got {shown}", path=name)
        total = 0
        for info, p in zip(infos, paths):
            if p.parts[0] == "__MACOSX" or len(p.parts) <= strip:
                continue
            target = root.joinpath(*p.parts[strip:])
            if info.is_dir():
                target.mkdir(parents=True, exist_ok=True)
                continue
            target.parent.mkdir(parents=True, exist_ok=True)
            try:
                with zf.open(info) as src, open(target, "wb") as out:
                    while chunk := src.read(1 << 16):
                        total += len(chunk)
                        if total > MAX_UNZIPPED_BYTES:
                            raise FormatError(f"zip must inflate to at most {MAX_UNZIPPED_BYTES} bytes; got more",
                                              path=name)
                        out.write(chunk)
            except (zipfile.BadZipFile, OSError, EOFError, NotImplementedError, RuntimeError) as exc:
                raise FormatError(f"zip member must be readable; got {type(exc).__name__} for {info.filename[:60]!r}",
                                  path=name) from exc
    if not (root / "metainfo.plist").is_file():
        raise FormatError("zip must hold a UFO (a .ufo folder with metainfo.plist); got none", path=name)
    return root


def _display_name(filename: str) -> str:
    name = PurePosixPath(filename.replace("\\", "/")).name or "upload"
    return name if len(name) <= 80 else f"{name[:60]}...{name[-17:]}"


@contextmanager
def open_font(filename: str, data: bytes) -> Iterator[tuple[Any, str, str]]:
    """The uploaded font read by :func:`fairspline.fonts.read_font`, its display name and suffix.

    The bytes are stored under names of ours in a private temporary directory that lives for the
    ``with`` block; the upload's own name is only shown in messages.
    """
    name = _display_name(filename)
    suffix = PurePosixPath(name).suffix.lower()
    if suffix not in FONT_SUFFIXES:
        raise InvalidInputError(f"filename must end in {', '.join(FONT_SUFFIXES)} (a UFO is sent zipped); got {name!r}")
    with tempfile.TemporaryDirectory(prefix="fairspline-import-") as tmp:
        if suffix in (".ufoz", ".zip"):
            path = unpack_ufo_zip(data, Path(tmp), name)
        else:
            path = Path(tmp) / f"upload{suffix}"
            path.write_bytes(data)
        try:
            font = fonts.read_font(path)
        except FormatError as exc:
            raise FormatError(str(exc).splitlines()[0].replace(str(path), name)) from exc
        yield font, name, suffix


def list_glyphs(font: Any) -> dict:
    """Name, unicodes, contours and components of each glyph (at most :data:`MAX_GLYPHS_LISTED`)."""
    order = list(font.glyph_order)
    rows = []
    for gname in order[:MAX_GLYPHS_LISTED]:
        g = font[gname]
        rows.append({"name": gname, "unicodes": list(g.unicodes), "contours": len(g.contours),
                     "components": len(g.components)})
    return {"kind": font.kind, "units_per_em": font.units_per_em, "glyphs": rows, "total": len(order),
            "truncated": len(order) > MAX_GLYPHS_LISTED}


# ---------------------------------------------------------------------- a glyph as runs
def _segment(seg: Any) -> tuple[str, np.ndarray]:
    if hasattr(seg, "type"):
        return seg.type, np.asarray(seg.points, dtype=float)
    return seg[0], np.asarray(seg[1], dtype=float)


def _pieces(kind: str, p: np.ndarray) -> list[np.ndarray]:
    """Bernstein pieces of one segment: a line, a cubic, or a TrueType quadratic run (implied nodes)."""
    if kind in ("line", "move") or len(p) == 2:
        return [p[[0, -1]]]
    if kind == "curve":
        return [p]
    offs, out, start = p[1:-1], [], p[0]
    for i, off in enumerate(offs):
        end = p[-1] if i == len(offs) - 1 else 0.5 * (off + offs[i + 1])
        out.append(np.array([start, off, end]))
        start = end
    return out


def _bezier(piece: np.ndarray, u: np.ndarray) -> np.ndarray:
    n = len(piece) - 1
    u = u[:, None]
    out = np.zeros((len(u), piece.shape[1]))
    for k in range(n + 1):
        out += math.comb(n, k) * u**k * (1 - u) ** (n - k) * piece[k]
    return out


@dataclass(frozen=True)
class Run:
    """One piece of a contour between boundaries: a smooth run of curve segments or one line.

    ``segments`` are indices into the contour's segments; ``closed`` a contour without
    boundaries (one periodic run)."""

    contour: int
    kind: str  # "curve" | "line"
    segments: tuple[int, ...]
    closed: bool


def _runs_of(glyph: Any, angle: float = CORNER_ANGLE) -> list[tuple[list[tuple[str, np.ndarray]], list[Run]]]:
    """Per contour: its segments and its runs, in contour order (fairspline.fonts' corner rule)."""
    flags = any(p.smooth for c in glyph.contours for p in c.points)
    out = []
    for ci, contour in enumerate(glyph.contours):
        segs = [_segment(s) for s in contour.segments()]
        n = len(segs)
        closed = bool(contour.closed)
        bnd = fairglyph.boundaries(contour, angle, flags) if n else []  # the node where segment i starts
        runs: list[Run] = []
        if n and not any(bnd):
            runs.append(Run(ci, "curve", tuple(range(n)), True))
        elif n:
            first = bnd.index(True)
            order = [(first + k) % n for k in range(n)] if closed else list(range(n))
            cur: list[int] = []
            for i in order:
                if segs[i][0] == "line":
                    if cur:
                        runs.append(Run(ci, "curve", tuple(cur), False))
                        cur = []
                    runs.append(Run(ci, "line", (i,), False))
                    continue
                if bnd[i] and cur:
                    runs.append(Run(ci, "curve", tuple(cur), False))
                    cur = []
                cur.append(i)
            if cur:
                runs.append(Run(ci, "curve", tuple(cur), False))
        out.append((segs, runs))
    return out


def _run_samples(segs: list[tuple[str, np.ndarray]], run: Run) -> np.ndarray:
    pcs = [pc for i in run.segments for pc in _pieces(*segs[i])]
    u = np.linspace(0.0, 1.0, SAMPLES_PER_PIECE + 1)[:-1]
    pts = [_bezier(pc, u) for pc in pcs]
    if not run.closed:
        pts.append(pcs[-1][-1:])
    p = np.vstack(pts)
    keep = np.r_[True, np.hypot(*np.diff(p, axis=0).T) > 1e-6]  # no consecutive repeats
    p = p[keep]
    if run.closed and np.hypot(*(p[-1] - p[0])) <= 1e-6:
        p = p[:-1]
    return p


def _run_curve(segs: list[tuple[str, np.ndarray]], run: Run) -> BSpline:
    return interpolate(_run_samples(segs, run), parametrization="centripetal", closed=run.closed).curve


def glyph_runs(font: Any, name: str) -> dict:
    """The glyph ``name`` as the editor opens it: its runs as curves, lines, the size figures.

    ``runs[k]`` is ``{"contour", "kind": "curve" | "line", "closed", "curve" (a fairspline.curve
    document; curves only), "points" (the line's two nodes; lines only)}`` in contour order.
    ``tolerance`` is the suggested glyph tolerance (:func:`default_tolerance`), ``fair_tolerance``
    the share of it the runs may be faired within (:func:`fair_tolerance`), and ``fair_share``,
    ``fair_offset`` the rule the page applies to another tolerance: ``max(share x tol - offset, 0.05 tol)``.
    """
    glyph = font[name]
    runs = []
    for segs, rs in _runs_of(glyph):
        for run in rs:
            entry: dict[str, Any] = {"contour": run.contour, "kind": run.kind, "closed": run.closed}
            if run.kind == "line":
                entry["points"] = segs[run.segments[0]][1][[0, -1]]
            else:
                entry["curve"] = curve_document(_run_curve(segs, run))
            runs.append(entry)
    xy = [p.xy for c in glyph.contours for p in c.points]
    bounds = (np.r_[np.min(xy, axis=0), np.max(xy, axis=0)] if xy else np.zeros(4)).tolist()
    upm = float(font.units_per_em)
    return {"name": name, "unicodes": list(glyph.unicodes), "width": glyph.width, "units_per_em": upm,
            "contours": len(glyph.contours), "components": len(glyph.components), "bounds": bounds,
            "tolerance": default_tolerance(font), "fair_tolerance": fair_tolerance(font, default_tolerance(font)),
            "fair_share": 1.0 - FIT_SHARE - QUADRATIC_SHARE - INTERPOLATION_SHARE,
            "fair_offset": 0.0 if font.kind == "ufo" else GRID_ROUNDING, "runs": runs, "nodes": glyph.n_nodes}


def default_tolerance(font: Any) -> float:
    """The suggested tolerance (font units): 0.5 per 1000 units per em, plus one unit for a binary
    font (its integer grid: :data:`GRID_ROUNDING`)."""
    return 0.5 * float(font.units_per_em) / 1000.0 + (0.0 if font.kind == "ufo" else 1.0)


def fair_tolerance(font: Any, tolerance: float) -> float:
    """The share of ``tolerance`` the runs may be faired within, so that the written glyph stays
    within ``tolerance`` of the original: what the Bézier fit, cu2qu, the interpolation and (binary
    fonts) the integer grid take is set aside.  Never below 5 % of ``tolerance``."""
    rest = 1.0 - FIT_SHARE - QUADRATIC_SHARE - INTERPOLATION_SHARE
    grid = 0.0 if font.kind == "ufo" else GRID_ROUNDING
    return max(rest * tolerance - grid, 0.05 * tolerance)


# ---------------------------------------------------------------------- back into the font
def _snap(ctrl: np.ndarray, start: np.ndarray | None, end: np.ndarray | None) -> np.ndarray:
    """Bézier segments with the first node moved to ``start`` and the last to ``end``; each move
    carries the neighbouring handle along (tangent directions kept)."""
    c = ctrl.copy()
    if start is not None:
        d = start - c[0, 0]
        c[0, 0] += d
        c[0, 1] += d
    if end is not None:
        d = end - c[-1, -1]
        c[-1, -1] += d
        c[-1, -2] += d
    return c


def _nearest_parameter(curve: BSpline, q: np.ndarray) -> float:
    a, b = curve.domain
    t = np.linspace(a, b, 4001)
    p = curve(t)
    return float(t[np.argmin(np.hypot(*(p - q).T))])


def _contour_from_runs(contour: Any, segs: list[tuple[str, np.ndarray]], runs: list[Run],
                       curves: list[BSpline | None], tolerance: float) -> Any:
    """The contour rebuilt from its runs: lines as they were, curves as few cubics."""
    pieces: list[tuple[str, np.ndarray, bool]] = []  # (type, control points, smooth at its end node)
    start_xy = segs[0][1][0] if segs else None
    for run, curve in zip(runs, curves):
        if run.kind == "line":
            pieces.append(("line", segs[run.segments[0]][1][[0, -1]], False))
            continue
        assert curve is not None
        if run.closed:
            assert start_xy is not None
            t0 = _nearest_parameter(curve, start_xy)
            path = to_beziers(curve, tolerance, nodes=[t0])
            ctrl = np.asarray(path.segments, dtype=float)
            k = int(np.argmin(np.hypot(*(ctrl[:, 0] - start_xy).T)))
            ctrl = np.roll(ctrl, -k, axis=0)
            ctrl = _snap(ctrl, start_xy, start_xy)
            pieces.extend(("curve", s, True) for s in ctrl)
            continue
        path = to_beziers(curve, tolerance)
        ctrl = _snap(np.asarray(path.segments, dtype=float), segs[run.segments[0]][1][0], segs[run.segments[-1]][1][-1])
        pieces.extend(("curve", s, j < len(ctrl) - 1) for j, s in enumerate(ctrl))
    if not pieces:
        return contour
    # rotate so that the contour starts at its own start node again
    if contour.closed and start_xy is not None:
        k = int(np.argmin([np.hypot(*(p[1][0] - start_xy)) for p in pieces]))
        pieces = pieces[k:] + pieces[:k]
    Point = type(contour.points[0])
    pts: list[Any] = []
    if contour.closed:
        last_type, _, last_smooth = pieces[-1]
        pts.append(Point(*pieces[0][1][0], type=last_type, smooth=last_smooth))
        for j, (kind, c, smooth) in enumerate(pieces):
            pts.extend(Point(*q) for q in c[1:-1])
            if j < len(pieces) - 1:
                pts.append(Point(*c[-1], type=kind, smooth=smooth))
    else:
        pts.append(Point(*pieces[0][1][0], type="move"))
        for kind, c, smooth in pieces:
            pts.extend(Point(*q) for q in c[1:-1])
            pts.append(Point(*c[-1], type=kind, smooth=smooth))
        pts[-1] = type(pts[-1])(pts[-1].x, pts[-1].y, type=pts[-1].type, smooth=False)
    pts = [type(p)(float(p.x), float(p.y), type=p.type, smooth=bool(p.smooth)) for p in pts]
    return type(contour)(tuple(pts))


def glyph_from_curves(font: Any, name: str, curves: list[BSpline | None], tolerance: float) -> Any:
    """The glyph ``name`` with its runs replaced by ``curves`` (in the order of :func:`glyph_runs`;
    None for a line), each converted within ``FIT_SHARE x tolerance``."""
    glyph = font[name]
    structure = _runs_of(glyph)
    n_runs = sum(len(rs) for _, rs in structure)
    if len(curves) != n_runs:
        raise InvalidInputError(f"curves must have one entry per run of glyph {name!r} ({n_runs}); got {len(curves)}")
    k = 0
    contours = []
    for contour, (segs, runs) in zip(glyph.contours, structure):
        cs: list[BSpline | None] = []
        for run in runs:
            c = curves[k]
            k += 1
            if run.kind == "line":
                cs.append(None)
                continue
            if c is None:
                raise InvalidInputError(f"curves[{k - 1}] must be a curve (run {k - 1} of {name!r} is curved); got null")
            if c.degree < 2:
                raise InvalidInputError(f"curves[{k - 1}] must have degree >= 2; got {c.degree}")
            cs.append(c)
        contours.append(_contour_from_runs(contour, segs, runs, cs, FIT_SHARE * tolerance))
    return type(glyph)(glyph.name, tuple(contours), glyph.components, glyph.width, glyph.unicodes)


def _glif_bytes(glyph: Any) -> bytes:
    from fontTools.ufoLib.glifLib import writeGlyphToString

    class _G:
        pass

    g = _G()
    g.width = glyph.width  # type: ignore[attr-defined]
    g.unicodes = list(glyph.unicodes)  # type: ignore[attr-defined]
    text = writeGlyphToString(glyph.name, g, drawPointsFunc=lambda pen: glyph.draw_points(pen), formatVersion=2)
    return text.encode("utf-8")


def _write(font: Any, dest: Path, fmt: str, tolerance: float) -> Path:
    """The font with its replaced glyphs written into ``dest``: the input's kind, or a UFO
    (:func:`fairspline.fonts.write_ufo`, which converts a TrueType or OpenType input)."""
    if fmt == "ufoz" or font.kind == "ufo":
        return fonts.write_ufo(font, dest / "font.ufo")
    if font.kind == "ttf":
        return fonts.write_ttf(font, dest / "font.ttf", max_error=QUADRATIC_SHARE * tolerance)
    return fonts.write_otf(font, dest / "font.otf")


def _zip_folder(folder: Path, arcroot: str) -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for f in sorted(folder.rglob("*")):
            if f.is_file():
                zf.write(f, f"{arcroot}/{f.relative_to(folder).as_posix()}")
    return buf.getvalue()


def _deviation(a: Any, b: Any) -> float:
    return float(fonts.measure_deviation(a, b)) if a.contours else 0.0


def export_glyph(font: Any, display: str, name: str, tolerance: float, *, mode: str, fmt: str,
                 curves: list[BSpline | None] | None = None) -> tuple[bytes, str, str, dict]:
    """The font (or the glyph alone) with glyph ``name`` replaced: ``(bytes, filename, media type, report)``.

    ``report`` has the measured ``max_deviation`` of the glyph as written from the original (font
    units; :func:`fairspline.fonts.measure_deviation` on the output read back), the node counts
    before, after and as written, and the mode.
    """
    if not (math.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be a positive number of font units; got {tolerance!r}")
    original = font[name]
    if mode == "fair":
        new = fonts.fair_glyph(original, tolerance).glyph
    else:
        if curves is None:
            raise InvalidInputError("curves must be given for mode 'curves'; got none")
        new = glyph_from_curves(font, name, curves, tolerance)
    report = {"mode": mode, "tolerance": tolerance, "nodes_before": original.n_nodes, "nodes_after": new.n_nodes}
    stem = PurePosixPath(display).stem or "font"
    if fmt == "glif":
        report["max_deviation"] = _deviation(original, new)
        return _glif_bytes(new), f"{name}.glif", FONT_MEDIA_TYPES[".glif"], report
    if original.contours:  # a glyph of components only passes through as it is
        font.replace(new)
    with tempfile.TemporaryDirectory(prefix="fairspline-export-") as tmp:
        out = _write(font, Path(tmp), fmt, tolerance)
        # measured on the file as written (TrueType: after cu2qu and the integer grid)
        written = fonts.read_font(out)[name]
        report["max_deviation"] = _deviation(original, written)
        report["nodes_written"] = written.n_nodes
        if out.is_dir():
            return _zip_folder(out, f"{stem}-faired.ufo"), f"{stem}-faired.ufoz", FONT_MEDIA_TYPES[".ufoz"], report
        return out.read_bytes(), f"{stem}-faired{out.suffix}", FONT_MEDIA_TYPES[out.suffix], report
