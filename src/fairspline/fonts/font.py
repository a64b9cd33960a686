"""Whole fonts: :func:`fair_font` (one font, glyph by glyph) and :func:`fair_masters` (the masters
of one design, faired so they still interpolate)."""

from __future__ import annotations

import math
import statistics
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from ..errors import InvalidInputError
from .fairglyph import DEFAULT_ANGLE, GlyphReport, fair_glyph
from .model import Font, Glyph, read_font
from .write import DEFAULT_MAX_ERROR, write_otf, write_ttf, write_ufo

__all__ = ["fair_font", "fair_masters", "FontReport", "write_font", "ROUNDING"]

#: The largest move of an outline whose control points are rounded to integers (font units).
ROUNDING = 0.5 * 2**0.5


@dataclass
class FontReport:
    """Per-glyph rows of a font's fairing, and the font with the faired glyphs."""

    font: Font
    rows: list[dict] = field(default_factory=list)
    tolerance: float = 0.0
    nodes: str = "free"
    harmonize_only: bool = False
    output: Path | None = None
    elapsed: float = 0.0
    notes: list[str] = field(default_factory=list)

    def summary(self) -> dict:
        """Medians and worst cases over the glyphs with contours."""
        rows = [r for r in self.rows if r["contours"] > 0]
        out: dict[str, Any] = {"glyphs": len(self.rows), "with_contours": len(rows),
                               "changed": sum(1 for r in self.rows if r["changed"]),
                               "tolerance": self.tolerance, "nodes": self.nodes, "harmonize_only": self.harmonize_only,
                               "elapsed": self.elapsed, "notes": list(self.notes)}
        if not rows:
            return out

        def med(k: str) -> float:
            return float(statistics.median(r[k] for r in rows))

        for k in ("nodes_before", "nodes_after", "extrema_before", "extrema_after", "deviation", "time"):
            out[f"median_{k}"] = med(k)
        out["total_nodes_before"] = sum(r["nodes_before"] for r in rows)
        out["total_nodes_after"] = sum(r["nodes_after"] for r in rows)
        out["total_extrema_before"] = sum(r["extrema_before"] for r in rows)
        out["total_extrema_after"] = sum(r["extrema_after"] for r in rows)
        worst = max(rows, key=lambda r: r["deviation"])
        out["worst_deviation"] = (worst["glyph"], worst["deviation"])
        worst = max(rows, key=lambda r: r["corner_angle_change"])
        out["worst_corner_angle_change"] = (worst["glyph"], worst["corner_angle_change"])
        worst = max(rows, key=lambda r: r["time"])
        out["slowest"] = (worst["glyph"], worst["time"])
        out["smooth_nodes"] = sum(r["smooth_nodes"] for r in rows)
        out["g2_nodes"] = sum(r["g2_nodes"] for r in rows)
        out["kept_contours"] = sum(r["kept_contours"] for r in rows)
        out["more_nodes"] = sum(1 for r in rows if r["nodes_after"] > r["nodes_before"])
        out["extrema_off_nodes_before"] = sum(r.get("extrema_off_nodes_before", 0) for r in rows)
        out["extrema_off_nodes_after"] = sum(r.get("extrema_off_nodes_after", 0) for r in rows)
        return out

    def to_dict(self) -> dict:
        return {"summary": self.summary(), "rows": self.rows}


def _check_tolerance(tolerance: Any) -> float:
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not (
            math.isfinite(tolerance) and tolerance > 0):
        raise InvalidInputError(f"tolerance must be a positive finite number of font units; got {tolerance!r}")
    return float(tolerance)


def _names(font: Font, glyphs: Sequence[str] | None) -> list[str]:
    if glyphs is None:
        return list(font.glyph_order)
    if isinstance(glyphs, str):
        raise InvalidInputError(f"glyphs must be a sequence of glyph names; got the string {glyphs!r}")
    missing = [g for g in glyphs if g not in font]
    if missing:
        raise InvalidInputError(f"glyphs must be glyphs of the font; got unknown {', '.join(map(repr, missing[:5]))}")
    return list(dict.fromkeys(glyphs))


def write_font(font: Font, dst: Any, *, max_error: float | None = None, force: bool = False) -> Path:
    """Write by the suffix of ``dst``: ``.ufo``, ``.ttf`` or ``.otf``."""
    suffix = Path(dst).suffix.lower()
    if suffix == ".ufo":
        return write_ufo(font, dst, force=force)
    if suffix == ".ttf":
        return write_ttf(font, dst, max_error=max_error, force=force)
    if suffix == ".otf":
        return write_otf(font, dst, force=force)
    raise InvalidInputError(f"output must end in .ufo, .ttf or .otf; got {str(dst)!r}")


def fair_font(src: Any, dst: Any, tolerance: float, *, glyphs: Sequence[str] | None = None,
              nodes: str = "free", harmonize_only: bool = False, angle: float = DEFAULT_ANGLE,
              keep_fewer: bool = False, progress: Callable[[int, int, str], Any] | None = None,
              force: bool = False) -> FontReport:
    """Fair the glyphs of a font within ``tolerance`` font units and write it to ``dst``.

    Parameters
    ----------
    src : path or Font
    dst : path or None
        ``.ufo``, ``.ttf`` or ``.otf`` (:func:`write_font`); None writes nothing.
    tolerance : float
        The largest distance of each faired outline from its input (font units), measured.
    glyphs : sequence of str, optional
        Only these (default: every glyph); the others pass through.
    nodes, harmonize_only, angle, keep_fewer
        As :func:`~fairspline.fonts.fair_glyph`.
    progress : callable(done, total, glyph_name), optional
    force : bool
        Replace an existing ``dst``.

    Returns
    -------
    FontReport
    """
    tol = _check_tolerance(tolerance)
    if dst is not None:  # refuse a bad output before the work, not after
        if Path(dst).suffix.lower() not in (".ufo", ".ttf", ".otf"):
            raise InvalidInputError(f"output must end in .ufo, .ttf or .otf; got {str(dst)!r}")
        if Path(dst).exists() and not force:
            raise InvalidInputError(f"output must not exist already (pass force=True to overwrite); got {str(dst)!r}")
    t0 = time.perf_counter()
    font = read_font(src)
    names = _names(font, glyphs)
    report = FontReport(font, tolerance=tol, nodes=nodes, harmonize_only=harmonize_only)
    # binary outputs store integer coordinates: rounding moves each control point by up to
    # sqrt(2)/2 and hence the outline (a convex combination of them) by as much; TrueType adds
    # cu2qu's error.  The glyphs are faired within what is left.
    glyph_tol, err = tol, None
    suffix = Path(dst).suffix.lower() if dst is not None else ""
    if suffix in (".ttf", ".otf"):
        err = min(DEFAULT_MAX_ERROR, 0.1 * tol) if suffix == ".ttf" else 0.0
        glyph_tol = tol - ROUNDING - err
        if glyph_tol < 0.25 * tol:
            glyph_tol = 0.25 * tol
            report.notes.append(f"tolerance {tol:g} is below the integer rounding of {suffix} output "
                                f"({ROUNDING:.3f} font units): the written outlines may exceed it")
        report.notes.append(f"glyphs faired within {glyph_tol:.3g} font units: {ROUNDING:.3f} kept for the integer "
                            f"coordinates of {suffix}" + (f" and {err:.3g} for cu2qu" if err else ""))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k, name in enumerate(names):
            res = fair_glyph(font.original(name), glyph_tol, nodes=nodes, harmonize_only=harmonize_only, angle=angle,
                             keep_fewer=keep_fewer)
            if res.changed:
                font.replace(res.glyph)
            report.rows.append({**res.report.to_dict(), "changed": res.changed})
            if progress is not None:
                progress(k + 1, len(names), name)
    if dst is not None:
        report.output = write_font(font, dst, max_error=err or None, force=force)
        if Path(dst).suffix.lower() == ".ttf" and font.kind == "ttf" and font.changed:
            report.notes.append(f"hinting instructions dropped for the {len(font.changed)} replaced glyphs; "
                                f"cu2qu max error {err:.3g} font units")
    report.elapsed = time.perf_counter() - t0
    return report


def _structure(g: Glyph) -> list[list[str | None]]:
    return [[p.type for p in c.points] for c in g.contours]


def fair_masters(masters: Sequence[Any], tolerance: float, *, glyphs: Sequence[str] | None = None,
                 harmonize_only: bool = False, angle: float = DEFAULT_ANGLE,
                 progress: Callable[[int, int, str], Any] | None = None) -> list[FontReport]:
    """Fair the masters of one design so that they stay compatible.

    Every glyph of every master is faired with its nodes fixed (:func:`fair_glyph` with
    ``nodes="fixed"``: node count, types and point count stay) or harmonized; a glyph whose
    masters are not compatible to begin with, or whose result in some master falls back to the
    input contour where another master's does not, is faired in no master (so the set stays
    compatible) and noted in the rows (``status`` ``"incompatible"`` or ``"kept"``).

    Returns
    -------
    list of FontReport
        One per master, in order; ``report.font`` holds the faired glyphs (write each with
        :func:`write_font`).
    """
    tol = _check_tolerance(tolerance)
    if len(masters) < 2:
        raise InvalidInputError(f"masters must be at least 2 fonts; got {len(masters)}")
    fonts = [read_font(m) for m in masters]
    names = _names(fonts[0], glyphs)
    for f in fonts[1:]:
        missing = [n for n in names if n not in f]
        if missing:
            raise InvalidInputError(f"masters must have the same glyphs; got {missing[0]!r} missing in one")
    reports = [FontReport(f, tolerance=tol, nodes="fixed", harmonize_only=harmonize_only) for f in fonts]
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k, name in enumerate(names):
            originals = [f.original(name) for f in fonts]
            same = all(_structure(g) == _structure(originals[0]) for g in originals[1:])
            results = [fair_glyph(g, tol, nodes="fixed", harmonize_only=harmonize_only, angle=angle)
                       for g in originals] if same else None
            ok = results is not None and all(_structure(r.glyph) == _structure(originals[0]) for r in results)
            for i, f in enumerate(fonts):
                if ok and results is not None:
                    res = results[i]
                    if res.changed:
                        f.replace(res.glyph)
                    reports[i].rows.append({**res.report.to_dict(), "changed": res.changed})
                else:
                    rep = GlyphReport(name, status="incompatible" if not same else "kept",
                                      contours=len(originals[i].contours), nodes_before=originals[i].n_nodes,
                                      nodes_after=originals[i].n_nodes)
                    rep.notes.append("masters not compatible as read" if not same else
                                     "a master's result changed structure: glyph kept in every master")
                    reports[i].rows.append({**rep.to_dict(), "changed": False})
            if progress is not None:
                progress(k + 1, len(names), name)
    for r in reports:
        r.elapsed = time.perf_counter() - t0
    return reports


