"""SVG drawing of a planar curve: a path of cubic Béziers with a certified error.

The curve becomes one ``<path>`` of ``C`` commands from :func:`fairspline.io.to_cubic_beziers`
(default tolerance ``1e-4 * curve.size()``; the certified bound and the tolerance are written
into the file as ``data-`` attributes), or with ``fewest=True`` from :func:`fairspline.to_beziers`
(the fewest segments, nodes at extremes and inflections, G2 joins; its measured error is written).  SVG's y axis points down, so coordinates are written
as (x, -y): the drawing looks as it does in a y-up CAD view, and counter-clockwise stays
counter-clockwise on screen.  The ``viewBox`` is the drawing's bounding box plus a 5 % margin.
With ``comb=True`` the curvature comb (SPEC §7) is drawn too: at stations equally spaced in
arc length, lines perpendicular to the curve pointing away from the centre of curvature,
length proportional to |kappa|, and the line through their tips.  The scale is the robust one
of the plots (:func:`fairspline.plot.auto_comb_scale`: the bulk of the teeth, not a spike, sets
it; the reference tooth is 20 % of the curve's size), and teeth beyond
:data:`fairspline.plot.DEFAULT_CLIP` times that length are cut there and drawn paler
(``class="comb-clipped"``; the count is the ``data-clipped`` attribute), so that an airfoil's
leading edge does not shrink the rest of its comb to nothing.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .._files import atomic_write
from ..beziers import to_beziers
from ..bspline import BSpline
from ..errors import InvalidInputError
from ._bezier import cubic_beziers_with_bound, to_cubic_beziers
from ._common import DEFAULT_SVG_TOLERANCE

__all__ = ["write_svg", "svg_document", "write_all", "curves_document", "COMB_SAMPLES", "COMB_LENGTH"]

#: Number of comb teeth.
COMB_SAMPLES = 201
#: The reference comb tooth (:func:`fairspline.plot.auto_comb_scale`) as a fraction of the
#: curve's size.
COMB_LENGTH = 0.2


def _num(x: float) -> str:
    # 15 significant digits: rounding far below any tolerance that can be certified.
    return f"{x:.15g}"


def _path_data(beziers: np.ndarray, closed: bool = False) -> str:
    """``M x y C ... [Z]`` for consecutive cubics given in SVG coordinates."""
    parts = [f"M {_num(beziers[0, 0, 0])} {_num(beziers[0, 0, 1])}"]
    for b in beziers:
        parts.append("C " + " ".join(f"{_num(x)} {_num(y)}" for x, y in b[1:]))
    if closed:
        parts.append("Z")  # a closed curve: join the ends so the stroke has no end caps
    return " ".join(parts)


def svg_document(curve: BSpline, *, tolerance: float | None = None, comb: bool = False, fewest: bool = False) -> str:
    """The SVG text :func:`write_svg` writes."""
    if not isinstance(curve, BSpline):
        raise InvalidInputError(f"curve must be a fairspline BSpline; got {type(curve).__name__}")
    if curve.dimension != 2:
        raise InvalidInputError(f"curve must be planar (dimension 2) for SVG; got dimension {curve.dimension}")
    size = curve.size()
    tol = DEFAULT_SVG_TOLERANCE * size if tolerance is None else tolerance
    if fewest:
        path = to_beziers(curve, tol)
        beziers = path.segments
        what = (f"the fewest cubic Bezier segments within the tolerance ({len(beziers)}: nodes at the ends, breaks, "
                f"inflections and x/y extrema, {int(path.g2.sum())} G2 nodes); measured maximum error "
                f"{path.max_deviation:.3g}")
        error_attr = f'data-max-deviation="{path.max_deviation:.6g}"'
    else:
        beziers, bound = cubic_beziers_with_bound(curve, tol)
        what = f"{len(beziers)} cubic Bezier pieces; certified maximum error {bound.max():.3g}"
        error_attr = f'data-error-bound="{bound.max():.6g}"'
    a, e = curve.domain
    closed = bool(np.linalg.norm(curve.evaluate(a) - curve.evaluate(e)) <= 1e-12 * max(size, 1e-300))
    flip = np.array([1.0, -1.0])
    b = beziers * flip
    drawn = [b.reshape(-1, 2)]
    comb_svg = ""
    if comb:
        from .._combscale import DEFAULT_CLIP, auto_comb_scale
        from ..geometry import profile

        prof = profile(curve, COMB_SAMPLES)
        kappa = np.nan_to_num(prof.kappa)
        scale = auto_comb_scale(kappa, size, COMB_LENGTH) if np.any(kappa) else 0.0
        # normals point to the left of the tangent; the centre of curvature is at p + n / kappa,
        # so "outward" is -sign(kappa) n and a tooth of length scale |kappa| ends at p - scale kappa n.
        length = scale * kappa
        cap = DEFAULT_CLIP * COMB_LENGTH * size
        cut = np.abs(length) > cap
        length = np.where(cut, np.sign(length) * cap, length)
        tips = prof.points - length[:, None] * prof.normals
        base, tips = prof.points * flip, tips * flip
        drawn.append(tips)

        def teeth(mask: np.ndarray) -> str:
            return " ".join(f"M {_num(x0)} {_num(y0)} L {_num(x1)} {_num(y1)}"
                            for (x0, y0), (x1, y1) in zip(base[mask], tips[mask]))

        # the envelope joins the true (uncut) tips only: a new subpath after each cut run
        env: list[str] = []
        for i, (x, y) in enumerate(tips):
            if not cut[i]:
                env.append(f"{'L' if i and not cut[i - 1] and env else 'M'} {_num(x)} {_num(y)}")
        comb_svg = (
            f'  <path class="comb" d="{teeth(~cut)}" fill="none" stroke="#1f77b4" '
            f'stroke-width="0.5" vector-effect="non-scaling-stroke" data-scale="{scale:.6g}"/>\n'
            f'  <path class="comb-envelope" d="{" ".join(env)}" fill="none" stroke="#1f77b4" '
            f'stroke-width="1" vector-effect="non-scaling-stroke"/>\n'
        )
        if cut.any():
            comb_svg += (f'  <path class="comb-clipped" d="{teeth(cut)}" fill="none" stroke="#9cc3de" '
                         f'stroke-width="0.5" vector-effect="non-scaling-stroke" data-clipped="{int(cut.sum())}" '
                         f'data-clip="{DEFAULT_CLIP:g}"/>\n')
    allpts = np.concatenate(drawn)
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    span = hi - lo
    margin = 0.05 * float(max(span.max(), size, 1e-300))
    x0, y0 = lo - margin
    w, h = span + 2 * margin
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        f'<svg xmlns="http://www.w3.org/2000/svg" version="1.1" viewBox="{_num(x0)} {_num(y0)} {_num(w)} {_num(h)}" '
        f'width="800" height="{_num(800 * h / w)}" preserveAspectRatio="xMidYMid meet">\n'
        "  <title>fairspline curve</title>\n"
        f"  <desc>Degree-{curve.degree} B-spline as {what} (tolerance {tol:.3g}) in curve units; "
        "y axis flipped (y up).</desc>\n"
        f"{comb_svg}"
        f'  <path class="curve" d="{_path_data(b, closed)}" fill="none" stroke="#000000" stroke-width="1.5" '
        f'vector-effect="non-scaling-stroke" data-tolerance="{tol:.6g}" {error_attr} '
        f'data-y-axis="flipped"/>\n'
        "</svg>\n"
    )


def write_svg(
    curve: BSpline,
    path: str | os.PathLike,
    *,
    tolerance: float | None = None,
    comb: bool = False,
    fewest: bool = False,
    force: bool = False,
) -> Path:
    """Write ``curve`` as an SVG path of cubic Béziers within ``tolerance`` (see module doc).

    ``fewest=True``: the fewest segments, nodes where designers expect them
    (:func:`fairspline.to_beziers`, a measured error) instead of the certified conversion.
    """
    return atomic_write(path, svg_document(curve, tolerance=tolerance, comb=comb, fewest=fewest), force=force)


def curves_document(curves: list[BSpline]) -> str:
    """The SVG text :func:`write_all` writes: a drawing of several curves (an outline of runs).

    One ``<path>`` of cubic Béziers per curve, each within ``DEFAULT_SVG_TOLERANCE * curve.size()``
    of its curve (:func:`fairspline.io.to_cubic_beziers`), coordinates with 6 significant
    digits (a drawing, not a curve file: :func:`write_svg` writes one curve at full precision).
    3D curves are drawn by their x and y (the view along z).  The y axis points up (the ``<g>``
    is flipped), the stroke is 1.5 screen pixels at any scale, the image 400 px wide, and the
    ``viewBox`` the drawing's box plus 5 % of its diagonal on each side.
    """
    pieces = [to_cubic_beziers(c, DEFAULT_SVG_TOLERANCE * max(c.size(), 1e-300))[:, :, :2] for c in curves]
    allp = np.concatenate([p.reshape(-1, 2) for p in pieces])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.05 * float(np.linalg.norm(hi - lo) or 1.0)
    w, h = hi - lo + 2 * pad
    # one path per curve, y flipped into SVG's downward axis by the viewBox transform
    paths = []
    for p in pieces:
        d = [f"M {p[0, 0, 0]:.6g} {p[0, 0, 1]:.6g}"] + ["C " + " ".join(f"{x:.6g} {y:.6g}" for x, y in b[1:]) for b in p]
        # a stroke width in screen pixels: the same line on the 400 px file and in a gallery's strip
        paths.append(f'<path d="{" ".join(d)}" fill="none" stroke="black" stroke-width="1.5" vector-effect="non-scaling-stroke"/>')
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{lo[0] - pad:.6g} {-(hi[1] + pad):.6g} {w:.6g} {h:.6g}" '
            f'width="400" height="{400 * h / w:.0f}">\n<g transform="scale(1,-1)">\n' + "\n".join(paths) + "\n</g>\n</svg>\n")  # fmt: skip


def write_all(curves: list[BSpline], path: str | os.PathLike, *, force: bool = False) -> Path:
    """Write ``curves`` as one SVG drawing (:func:`curves_document`)."""
    return atomic_write(path, curves_document(curves), force=force)
