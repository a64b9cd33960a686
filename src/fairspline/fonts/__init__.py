"""Fonts in and out: read glyphs from UFO, TTF and OTF, fair their outlines, write them back.

A library layer beside :mod:`fairspline.io`: it uses the core's public names and fontTools,
ufoLib2 and ufo2ft (the optional extra ``fonts``); the core never imports it.

The glyph model (independent of the file kind)
----------------------------------------------
``Point(x, y, type=None, smooth=False, name=None)``
    One point of a contour in point-pen order (the UFO convention): ``type`` is ``None`` for
    an off-curve point, else the kind of the segment that *ends* at it: ``"move"`` (first point
    of an open contour), ``"line"``, ``"curve"`` (cubic) or ``"qcurve"`` (TrueType quadratic).
``Contour(points: tuple[Point, ...])``
    ``.closed`` (no ``"move"`` point), ``.nodes`` (indices of the on-curve points),
    ``.segments()`` (each as ``(type, control points array)``, starting at the start point).
    The start point and the direction are those of the file.
``Glyph(name, contours: tuple[Contour, ...], components: tuple[Component, ...], width, unicodes)``
    Anchors, guidelines, lib and every other field stay in the font object and are never
    touched; only the contour points of a glyph that is replaced change.
``Component(base, transformation)``.

Reading and converting
----------------------
``read_font(path) -> Font``
    ``.ufo`` (ufoLib2), ``.ttf``/``.otf`` (fontTools, through a point pen).  ``Font.kind`` is
    ``"ufo"``, ``"ttf"`` or ``"otf"``; ``Font.glyph_order``; ``font[name] -> Glyph`` (unknown:
    :class:`~fairspline.errors.InvalidInputError`); ``font.replace(glyph)`` records a changed
    glyph (the input object and file are never changed: the writers apply the changes to a
    copy).  Not a font: :class:`~fairspline.errors.FormatError`.
``font_from_ufo(ufo: ufoLib2.Font) -> Font``
    Wrap an in-memory UFO (a derived master, a converted TTF).
``ttf_to_ufo(path_or_ttfont) -> ufoLib2.Font``
    TrueType/OpenType to UFO with fontTools: info (names, metrics), glyph order, unicodes,
    advance widths, contours (quadratic kept as ``qcurve``), components, and the kerning of a
    legacy ``kern`` table when there is one.

Fairing
-------
``fair_glyph(glyph, tolerance, *, nodes="free", harmonize_only=False, angle=2.0) -> GlyphResult``
    Every contour is split at its corner nodes (one-sided tangents differing by more than
    ``angle`` degrees, or a node flagged not smooth in a font that flags smooth nodes) and at
    its lines (kept as lines).  Corner nodes stay in place with their tangent directions; each
    smooth run is sampled, interpolated and faired automatically (:func:`fairspline.fair`,
    ends ``"G1"``; a contour without corners is one periodic run), then written back as few
    cubic Béziers (:func:`fairspline.to_beziers`) with the contour's start point kept as a node.
    ``nodes="fixed"``: every on-curve node, node type and segment stays; only the handles move,
    along the faired curve's tangents, with lengths that make the curvature equal on both sides
    of each smooth node (G2).  ``harmonize_only=True``: no fairing; each smooth node is moved
    along its handle line so that the curvature is equal on both sides, never by more than
    ``tolerance`` (nodes that would move further are left and reported).
    ``GlyphResult``: ``.glyph`` (the new Glyph; the input one when nothing changed),
    ``.changed`` (bool), ``.report`` (a :class:`GlyphReport`: nodes before/after, curvature
    extrema before/after, max deviation measured independently of the fitting, smooth nodes and
    G2 joins, corners and their largest angle change, time; ``.to_dict()``).
``measure_deviation(a: Glyph, b: Glyph) -> float``
    Two-sided distance between two outlines with the same contours (dense samples, k-d tree
    nearest points, refined on the segments).

Writing
-------
``write_ufo(font, path, *, force=False) -> Path``
    A UFO with the replaced glyphs' contours, written atomically (a temporary folder renamed
    into place).
``write_ttf(font, path, *, max_error=None, force=False) -> Path``
    TTF input: only the ``glyf`` glyphs that changed are replaced (quadratic via cu2qu within
    ``max_error`` font units; their hinting program is dropped), every other table stays.
    UFO input: compiled with ufo2ft.  Reopened and checked before it is renamed into place.
``write_otf(font, path, *, force=False) -> Path``
    OTF (CFF) input: the changed CharStrings are replaced (T2CharStringPen); UFO input: ufo2ft.

Whole fonts
-----------
``fair_font(src, dst=None, tolerance=..., *, glyphs=None, nodes="free", harmonize_only=False,
angle=2.0, progress=None) -> FontReport``
    ``src`` a path or a :class:`Font`; ``dst`` a path whose suffix picks the writer (``.ufo``,
    ``.ttf``, ``.otf``) or None (nothing written).  ``progress(done, total, glyph_name)``.
    ``FontReport.rows`` (one dict per glyph), ``.font`` (the Font with the faired glyphs),
    ``.summary()`` (medians and worst cases), ``.to_dict()``.
``fair_masters(masters, tolerance, *, glyphs=None, harmonize_only=False, angle=2.0) -> list[FontReport]``
    Masters of one design (Fonts or paths): every glyph is faired with its nodes fixed (or
    harmonized), and qcurve segments are converted jointly, so node count, types and segment
    order stay identical and the masters still interpolate.
"""
