"""The torsion's low-level pieces, shared by :mod:`fairspline.geometry` (the profile) and
:mod:`fairspline.space` (which documents them): the rule for a vanishing curvature, the bounded
kappa**2 tau, and tau from it.  Internal.
"""

from __future__ import annotations

import numpy as np

from . import _backend
from .bspline import BSpline

__all__ = ["TORSION_KAPPA_RTOL", "kappa_zero", "parts_from_derivatives", "kappa_k2tau", "torsion_from_parts"]

#: kappa below TORSION_KAPPA_RTOL / size counts as zero: torsion is undefined there (NaN).  The
#: same zero as the planar inflection rule's (:data:`fairspline.analysis.INFLECTION_RTOL`); a
#: space curve's kappa is unsigned, so it has no lobes to weigh
#: (:data:`fairspline.analysis.INFLECTION_MIN_TURN` is planar) and every zero counts.
TORSION_KAPPA_RTOL = 1e-6


def kappa_zero(curve: BSpline) -> float:
    """The curvature below which kappa counts as zero on ``curve``: TORSION_KAPPA_RTOL / size."""
    return TORSION_KAPPA_RTOL / max(curve.size(), np.finfo(float).tiny)


def parts_from_derivatives(d1: np.ndarray, d2: np.ndarray, d3: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(kappa, kappa**2 tau) from R', R'', R''' of a space curve, shape (m,) each; NaN where R' = 0."""
    cross = np.cross(d1, d2)
    sp2 = np.einsum("ij,ij->i", d1, d1)
    det = np.einsum("ij,ij->i", cross, d3)
    with np.errstate(divide="ignore", invalid="ignore"):
        kappa = np.sqrt(np.einsum("ij,ij->i", cross, cross)) / (sp2 * np.sqrt(sp2))
        k2tau = det / (sp2 * sp2 * sp2)
    return kappa, k2tau


def kappa_k2tau(curve: BSpline, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(kappa, kappa**2 tau) at parameters t: the compiled kernel on the Rust backend, else
    from the derivatives (:func:`parts_from_derivatives`)."""
    form = curve._pp() if _backend.RUST else None
    if form is not None and hasattr(form, "kappa_torsion"):
        return form.kappa_torsion(np.ascontiguousarray(t, dtype=float))
    d = curve._derivatives(t, 3, 1)
    return parts_from_derivatives(d[0], d[1], d[2])


def torsion_from_parts(kappa: np.ndarray, k2tau: np.ndarray, zero: float) -> np.ndarray:
    """tau = (kappa**2 tau) / kappa**2 where kappa > zero, NaN elsewhere (never 0/0)."""
    ok = kappa > zero
    out = kappa * kappa
    np.divide(k2tau, out, out=out, where=ok)  # in place: no gathered copies (the hot path)
    out[~ok] = np.nan
    return out
