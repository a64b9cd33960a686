"""Fonts in and out: read glyphs from UFO, TTF and OTF, fair their outlines, write them back.

A library layer beside :mod:`fairspline.io`: it uses the core's public names and fontTools,
ufoLib2 and ufo2ft (the optional extra ``fonts``); the core never imports it, and it imports no
client (cli, web, batch, demo) nor plot.

.. code-block:: python

    import fairspline.fonts as ff

    report = ff.fair_font("Font.ttf", "Font-faired.ttf", 2.0)    # font units
    print(report.summary())
    font = ff.read_font("Font.ufo")
    result = ff.fair_glyph(font["S"], 2.0, nodes="fixed")
    font.replace(result.glyph)
    ff.write_ufo(font, "Font-faired.ufo")

**The glyph model** (independent of the file kind)

``Point(x, y, type=None, smooth=False, name=None)``
    One point of a contour in point-pen order (the UFO convention): ``type`` is ``None`` for
    an off-curve point, else the kind of the segment that *ends* at it: ``"move"`` (first point
    of an open contour), ``"line"``, ``"curve"`` (cubic) or ``"qcurve"`` (TrueType quadratic).
``Contour(points)``
    ``.closed`` (no ``"move"`` point), ``.nodes`` (indices of the on-curve points),
    ``.segments()`` (``Segment(type, points, end)`` from the start point round).  The start
    point (the first on-curve point of the list) and the direction are those of the file.
``Glyph(name, contours, components, width, unicodes)``, ``Component(base, transformation)``
    Anchors, guidelines, lib and every other field stay in the font object and are never
    touched; only the contour points of a replaced glyph change.

**Reading and converting**

``read_font(path) -> Font``
    ``.ufo`` (ufoLib2), ``.ttf``/``.otf`` (fontTools, through a point pen).  ``Font.kind`` is
    ``"ufo"``, ``"ttf"`` or ``"otf"``; ``Font.glyph_order``; ``font[name] -> Glyph`` (unknown:
    :class:`~fairspline.errors.InvalidInputError`); ``font.original(name)``;
    ``font.replace(glyph)`` records a changed glyph (the input object and file are never
    changed: the writers apply the changes to a copy).  Not a font:
    :class:`~fairspline.errors.FormatError`.
``font_from_ufo(ufo) -> Font``
    Wrap an in-memory ``ufoLib2.Font`` (a derived master, a converted TTF).
``ttf_to_ufo(path_or_ttfont) -> ufoLib2.Font``
    TrueType/OpenType to UFO with fontTools: info, glyph order, unicodes, advance widths,
    contours (quadratic kept as ``qcurve``), components, legacy ``kern`` pairs.

**Fairing**

``fair_glyph(glyph, tolerance, *, nodes="free", harmonize_only=False, angle=5.0, keep_fewer=False) -> GlyphResult``
    Every contour is split at its corner nodes (one-sided tangents differing by more than
    ``angle`` degrees, or a node flagged not smooth in a glyph that flags smooth nodes) and at
    its lines (kept as lines).  Corner nodes stay in place with their tangent directions; each
    smooth run is sampled, interpolated and faired automatically (:func:`fairspline.fair`,
    ends ``"G1"``; a contour without corners is one periodic run), then written back as few
    cubic Béziers (:func:`fairspline.to_beziers`) with the contour's start point kept.
    ``nodes="fixed"``: every on-curve node, node type, point count and segment stays; only the
    off-curve points move, fitted to the faired curve with G2 at the smooth nodes.
    ``harmonize_only=True``: no fairing; each smooth node moves along its handle line so that
    the curvature is equal on both sides, never by more than ``tolerance`` (nodes that would
    move further are left, and counted in the report).  ``keep_fewer=True`` (free nodes): a
    contour to which ``to_beziers`` gives more nodes than it had keeps its own nodes instead
    (fitted as with fixed nodes) when that is within the tolerance.  ``GlyphResult``: ``.glyph`` (the input
    glyph when nothing changed), ``.changed``, ``.report`` (:class:`GlyphReport`, ``.to_dict()``:
    nodes, curvature extrema before and after, the measured deviation, smooth nodes and G2
    joins, corners and their largest tangent change, time, notes).
``measure_deviation(a, b) -> float``, ``outline_deviation(contours_a, contours_b) -> float``
    Two-sided distance between two outlines with the same contours (dense samples, k-d tree,
    refined on the segments), independent of the fitting.
``count_curvature_extrema(contour, angle=5.0) -> int``
    The same counting rule for any outline (before and after compare).

**Writing** (atomic: a temporary path beside the output, reopened, then renamed)

``write_ufo(font, path, *, force=False) -> Path``
    A UFO folder with the replaced glyphs' contours (ufoLib2).
``write_ttf(font, path, *, max_error=None, force=False) -> Path``
    TTF input: only the ``glyf`` entries of replaced glyphs change (cu2qu within ``max_error``
    font units; their instructions dropped), every other table stays.  UFO input: ufo2ft.
``write_otf(font, path, *, force=False) -> Path``
    OTF input: the replaced CharStrings are redrawn (T2CharStringPen); UFO input: ufo2ft.
``write_font(font, path, *, max_error=None, force=False) -> Path``
    By suffix (``.ufo``, ``.ttf``, ``.otf``).  ``to_ufo(font) -> ufoLib2.Font``: the changes applied.

**Whole fonts**

``fair_font(src, dst, tolerance, *, glyphs=None, nodes="free", harmonize_only=False, angle=5.0, keep_fewer=False, progress=None, force=False) -> FontReport``
    ``src`` a path or a :class:`Font`; ``dst`` a path (suffix picks the writer) or None.
    ``progress(done, total, glyph_name)``.  ``FontReport.rows`` (one dict per glyph),
    ``.font`` (the Font with the faired glyphs), ``.summary()`` (medians and worst cases),
    ``.notes``, ``.to_dict()``.
``fair_masters(masters, tolerance, *, glyphs=None, harmonize_only=False, angle=5.0, progress=None) -> list[FontReport]``
    Masters of one design: every glyph faired with fixed nodes (or harmonized), so node
    count, types and segment order stay identical and the masters still interpolate; a glyph
    incompatible as read, or whose result falls back in one master, is left in all.
"""

from __future__ import annotations

from .fairglyph import GlyphReport, GlyphResult, fair_glyph
from .font import FontReport, fair_font, fair_masters, write_font
from .measure import count_curvature_extrema, measure_deviation, outline_deviation
from .model import Component, Contour, Font, Glyph, Point, font_from_ufo, read_font, ttf_to_ufo
from .write import to_ufo, write_otf, write_ttf, write_ufo

__all__ = [
    "Point", "Contour", "Component", "Glyph", "Font", "read_font", "font_from_ufo", "ttf_to_ufo",
    "fair_glyph", "GlyphResult", "GlyphReport", "measure_deviation", "outline_deviation", "count_curvature_extrema",
    "write_ufo", "write_ttf", "write_otf", "write_font", "to_ufo", "fair_font", "fair_masters", "FontReport",
]  # fmt: skip
