"""The robust comb scale, one rule for the plots (:mod:`fairspline.plot`) and the SVG export's
comb (:mod:`fairspline.io.svg`): the bulk of the teeth sets the scale, not a spike, and teeth
beyond :data:`DEFAULT_CLIP` times the automatic length are clipped by default (SPEC §7: "combs
and graphs scale robustly by default")."""

from __future__ import annotations

import numpy as np

__all__ = ["COMB_FRACTION", "OUTLIER_FACTOR", "BULK_FACTOR", "DEFAULT_CLIP", "auto_comb_scale"]

#: The automatic scale makes the longest comb / radius / derivative line this fraction of the
#: curve's drawn size (the diagonal of the box around the curve itself, not its control
#: points, which can lie far away): long enough to read, short enough not to swamp the curve.
#: A few outlying lines (a curvature spike) do not set the scale: see :func:`auto_comb_scale`.
COMB_FRACTION = 0.25

#: Lines longer than this many times the 90 % quantile do not set the automatic scale, and the
#: view is not widened to hold them.
OUTLIER_FACTOR = 3.0

#: Nor do lines longer than this many times the median: an airfoil's leading edge bends sharply
#: over more than a tenth of the stations, so its spike reaches into the 90 % quantile, while
#: the median stays with the bulk of the curve.
BULK_FACTOR = 4.0

#: Tooth clipping of :func:`fairspline.plot.figure_summary` (and so of ``fairspline plot``) and
#: of the SVG export's comb by default, as in the editor: lines longer than this many times the
#: automatic length are drawn at that length, pale, and counted in the legend, so that a leading
#: edge's teeth stay in the frame (``clip=None``, ``--no-clip``: no clipping).
DEFAULT_CLIP = 1.5


def auto_comb_scale(values: np.ndarray, size: float, fraction: float = COMB_FRACTION) -> float:
    """Scale making the reference |value| draw as ``fraction * size`` (1.0 when all are zero).

    The reference is the largest |value|, but at most ``OUTLIER_FACTOR`` times the 90 %
    quantile and at most ``BULK_FACTOR`` times the median, so that a spike (an airfoil's
    leading edge, a glyph's tight turn) does not shrink every other line to nothing.  The
    spike's lines are drawn in full and may leave the view, unless clipped (``clip`` of
    :func:`fairspline.plot.plot_curve`).

    Examples
    --------
    >>> auto_comb_scale(np.array([0.5, -2.0]), 10.0, 0.25)
    1.25
    """
    a = np.abs(np.asarray(values, dtype=float))
    a = a[np.isfinite(a)]
    if a.size == 0:
        return 1.0
    peak = min(float(a.max()), OUTLIER_FACTOR * float(np.quantile(a, 0.9)), BULK_FACTOR * float(np.median(a)))
    if not peak > 0:
        peak = min(float(a.max()), OUTLIER_FACTOR * float(np.quantile(a, 0.9)))
    if not peak > 0:
        peak = float(a.max())
    if not peak > 0:
        return 1.0
    return fraction * size / peak
