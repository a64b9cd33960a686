"""End conditions of :func:`fairspline.fair` as an exact parametrization Q = Q_0 + P z.

End conditions (fixed end control points, or G0 / G1 / G2 at both ends) are linear
constraints on the control points near each end, which the input curve satisfies: G0 keeps
R(a), G1 also R'(a) (so the tangent direction and the end speed), G2 also the normal part of
R''(a) (so the end curvature).  Each end
block of control points is parametrized by the null space of its constraint rows; interior
control points move freely.  ``P`` is banded (the identity but for the end blocks) with
orthonormal columns, so the constraints hold to rounding whatever z is.  Internal: the names
here are shared with the other fairing modules.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse

from ._cache import RecentCache
from ._numeric import basis_function_derivatives, find_spans
from .bspline import BSpline

__all__ = ["Parametrization", "end_basis", "end_rows", "parametrization"]

#: Orders of the end derivatives each geometric end condition constrains.
_ORDERS = {"G0": 0, "G1": 1, "G2": 2}

# G1 keeps the end derivative R'(a) itself, not only its direction.  With the direction alone
# the end speed |R'(a)| is free, and a target that does not fit the kept end tangents is then
# "met" by letting the speed collapse: the curve turns inside the first station interval,
# where no station sees it.  (A curvature distribution over s/L fixes the shape up to a rigid
# motion and the length L, 4 freedoms; G1 ends ask 6 conditions of it, so a full target is
# usually out of reach with G1.)  On the spiral of README.md with a quadratic radius target
# the speed fell from 4.78 to 0.008 and a hook of radius 0.024 (kappa -41, an inflection)
# appeared at s < 0.2 while every station was within 5 %; with R'(a) kept the result is
# "constrained" at 4.3 %, no inflection, curvature extrema 5 -> 3.  Keeping the speed costs
# one freedom per end; the tangent direction is kept either way.


def _vector_rows(c: np.ndarray) -> list[np.ndarray]:
    """The rows c . x = 0 and c . y = 0 on interleaved (x, y) coordinates."""
    rx = np.zeros(2 * c.shape[0])
    ry = np.zeros(2 * c.shape[0])
    rx[0::2] = c
    ry[1::2] = c
    return [rx, ry]


def _normal_row(c: np.ndarray, nrm: np.ndarray) -> np.ndarray:
    """The row (sum_j c_j q_j) . nrm = 0 on interleaved (x, y) coordinates."""
    r = np.zeros(2 * c.shape[0])
    r[0::2] = c * nrm[0]
    r[1::2] = c * nrm[1]
    return r


#: Knot vectors whose end bases :func:`end_basis` keeps (fair calls on the same knots reuse them).
_end_bases: RecentCache[tuple[int, np.ndarray]] = RecentCache(16)


def end_basis(knots: np.ndarray, degree: int, n_cp: int, at_start: bool) -> tuple[int, np.ndarray]:
    """(span, basis derivatives of orders 0, 1, 2 there, shape (3, degree + 1)) at one end of
    the domain [knots[degree], knots[N]].

    They depend on the knots only, and every fair on a knot vector needs them (the end
    conditions here, the tangent checks of the compiled kernel), so they are computed once per
    knot vector (read-only; the lower orders are exactly those a call with fewer orders gives).
    """
    knots = np.asarray(knots, dtype=float)

    def build() -> tuple[int, np.ndarray]:
        x = np.array([knots[degree] if at_start else knots[n_cp]])
        span = find_spans(knots, degree, n_cp, x)
        ders = basis_function_derivatives(knots, degree, span, x, 2)[:, 0]
        ders.flags.writeable = False
        return int(span[0]), ders

    return _end_bases.get((degree, n_cp, at_start, knots.tobytes()), build)


def end_rows(curve: BSpline, ends: str, at_start: bool) -> tuple[np.ndarray, np.ndarray]:
    """(indices of the end block, constraint matrix on its interleaved coordinates) at one end."""
    knots, p, n = np.asarray(curve.knots), curve.degree, curve.n_control_points
    if ends == "fixed-control-points":
        return np.array([0 if at_start else n - 1]), np.eye(2)
    span, ders = end_basis(knots, p, n, at_start)
    first = span - p
    local = np.arange(first, first + p + 1)
    orders = _ORDERS[ends]
    bas = list(ders[: orders + 1])
    used = np.zeros(p + 1, dtype=bool)
    for v in bas:
        used |= np.abs(v) > 1e-14 * np.abs(v).max()
    keep = np.nonzero(used)[0]
    block = local[keep[0] : keep[-1] + 1]
    coef = [v[keep[0] : keep[-1] + 1] for v in bas]
    rows = _vector_rows(coef[0])  # the end point R(a) (G0)
    if orders >= 1:  # G1: R'(a) kept, hence the tangent direction (see above)
        rows += _vector_rows(coef[1])
    if orders == 2:  # G2: also the normal part of R''(a), hence kappa(a)
        d1 = coef[1] @ np.asarray(curve.control_points)[block]
        nrm = np.array([-d1[1], d1[0]]) / np.hypot(*d1)
        rows.append(_normal_row(coef[2], nrm))
    return block, np.array(rows)


def _null_space(a: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the null space of the small matrix ``a`` (columns).

    The rank rule of ``scipy.linalg.null_space`` (singular values above eps max(shape) times
    the largest), on numpy's SVD directly: the end blocks are a few control points, and at this
    size scipy's checks and driver selection cost more than the factorization.
    """
    if a.shape[0] == a.shape[1] and np.array_equal(a, np.eye(a.shape[0])):
        return np.zeros((a.shape[1], 0))  # a fixed (or clamped G0) end point: nothing moves
    _, s, vh = np.linalg.svd(a, full_matrices=True)
    tol = (s.max() if s.size else 0.0) * np.finfo(float).eps * max(a.shape)
    rank = int(np.sum(s > tol))
    return vh[rank:].T.copy()


def _null_space_blocks(start: tuple, end: tuple) -> list[tuple[np.ndarray, np.ndarray]]:
    """(control-point indices, null-space basis) of the end blocks: two, or one if they overlap."""
    (bs, rs), (be, re) = start, end
    if bs[-1] < be[0]:
        return [(bs, _null_space(rs)), (be, _null_space(re))]
    # the end blocks overlap (very few control points): one block with every row
    idx = np.arange(min(bs[0], be[0]), max(bs[-1], be[-1]) + 1)
    full = np.zeros((rs.shape[0] + re.shape[0], 2 * idx.shape[0]))
    o = 2 * (bs[0] - idx[0])
    full[: rs.shape[0], o : o + rs.shape[1]] = rs
    o = 2 * (be[0] - idx[0])
    full[rs.shape[0] :, o : o + re.shape[1]] = re
    return [(idx, _null_space(full))]


def _coords(idx: np.ndarray) -> np.ndarray | slice:
    """Interleaved (x, y) coordinates of the control points ``idx``: a slice when they are
    consecutive (always, for the blocks fair makes; a slice indexes without a gather).
    ``idx`` is increasing (an arange or a nonzero), so first and last tell."""
    if idx.shape[0] == 0 or int(idx[-1]) - int(idx[0]) == idx.shape[0] - 1:
        first = int(idx[0]) if idx.shape[0] else 0
        return slice(2 * first, 2 * (first + idx.shape[0]))
    out = np.empty(2 * idx.shape[0], dtype=np.int64)
    out[0::2] = 2 * idx
    out[1::2] = 2 * idx + 1
    return out


@dataclass(frozen=True, slots=True, eq=False)
class Parametrization:
    """Control points Q = Q_0 + P z that satisfy the end conditions for every z.

    P is the identity on the free interior points and a small dense null-space basis on each
    end block; :meth:`apply` and :meth:`apply_t` use that structure (a few slices and small
    products, no sparse-matrix machinery on the per-trial path).

    Attributes
    ----------
    q0 : ndarray, shape (N, 2)
        The input control points.
    P, PT : scipy.sparse.csr_matrix, shape (2N, nz) and (nz, 2N)
        Interleaved (x, y) coordinates from z, and its transpose; orthonormal columns.  Built
        on first access.
    nz : int
        Number of free unknowns.
    end_rows : tuple
        ((block, rows) at the start, (block, rows) at the end): :func:`end_rows`.
    tangent_checks : tuple
        (t, R'(t)) at both ends for G1 / G2, whose tangent may not flip; empty otherwise.
    point_slices : tuple
        (control-point indices, slice of z) of the constrained end blocks.
    interior_slice : slice
        The z coordinates of the free interior points, (x, y) per point.
    blocks : tuple
        (interleaved coordinates, slice of z, dense basis) of each end block: P's entries
        there.  Coordinates are a slice, or an index array if the block were not consecutive.
    interior_coords : slice or ndarray
        The interleaved coordinates of the interior points (P's identity part).
    """

    q0: np.ndarray
    nz: int
    end_rows: tuple
    tangent_checks: tuple
    point_slices: tuple
    interior_slice: slice
    blocks: tuple
    interior_coords: np.ndarray | slice
    _sparse: dict = field(default_factory=dict, repr=False)

    @property
    def P(self) -> scipy.sparse.csr_matrix:
        if "P" not in self._sparse:
            every = np.arange(self.q0.size)
            interior = every[self.interior_coords]
            rows = [interior]
            cols = [np.arange(self.interior_slice.start, self.interior_slice.stop)]
            vals = [np.ones(interior.shape[0])]
            for coords, sl, basis in self.blocks:
                rr, cc = np.nonzero(np.abs(basis) > 0)
                rows.append(every[coords][rr])
                cols.append(sl.start + cc)
                vals.append(basis[rr, cc])
            self._sparse["P"] = scipy.sparse.csr_matrix(
                (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(self.q0.size, self.nz)
            )
        return self._sparse["P"]

    @property
    def PT(self) -> scipy.sparse.csr_matrix:
        if "PT" not in self._sparse:
            self._sparse["PT"] = self.P.T.tocsr()
        return self._sparse["PT"]

    def apply(self, z: np.ndarray) -> np.ndarray:
        """P z: interleaved control-point displacements, shape (2N,)."""
        out = np.empty(self.q0.size)
        out[self.interior_coords] = z[self.interior_slice]
        for coords, sl, basis in self.blocks:
            out[coords] = basis @ z[sl]
        return out

    def apply_t(self, v: np.ndarray) -> np.ndarray:
        """P^T v for interleaved coordinates v (2N,): the free unknowns' part, shape (nz,)."""
        out = np.empty(self.nz)
        out[self.interior_slice] = v[self.interior_coords]
        for coords, sl, basis in self.blocks:
            out[sl] = basis.T @ v[coords]
        return out

    def control_points(self, z: np.ndarray) -> np.ndarray:
        return self.q0 + self.apply(z).reshape(-1, 2)

    def retract(self, z: np.ndarray, hull_slack: float) -> np.ndarray:
        """Bring every control point within ``hull_slack`` of its original position.

        By the convex hull property the curve then moves at most ``hull_slack`` too: the bound
        :func:`fairspline.fair` keeps on the modification (Eqs. 17–20) after scaling back a
        result beyond its tolerance.  Interior points: projected onto the disc of radius
        ``hull_slack``.  End blocks (constrained): the block's null-space coordinates scaled
        down together, which keeps the end constraints.
        """
        z = z.copy()
        si = self.interior_slice
        d = z[si].reshape(-1, 2)
        norm = np.hypot(d[:, 0], d[:, 1])
        with np.errstate(divide="ignore", invalid="ignore"):
            scale = np.where(norm > hull_slack, hull_slack / np.where(norm > 0, norm, 1.0), 1.0)
        z[si] = (d * scale[:, None]).ravel()
        for _, sl, basis in self.blocks:
            if sl.stop == sl.start:
                continue
            disp = (basis @ z[sl]).reshape(-1, 2)
            worst = float(np.hypot(disp[:, 0], disp[:, 1]).max())
            if worst > hull_slack:
                z[sl] *= hull_slack / worst * (1 - 1e-12)
        return z


def parametrization(curve: BSpline, ends: str) -> Parametrization:
    """The exact parametrization of the control points under ``ends`` (one of fairing.ENDS)."""
    n = curve.n_control_points
    rows = (end_rows(curve, ends, True), end_rows(curve, ends, False))
    checks: tuple = ()
    if ends in ("G1", "G2"):
        a, b = curve.domain
        d = curve._evaluate(np.array([a, b]), 1)
        checks = ((a, d[0]), (b, d[1]))
    blocks = _null_space_blocks(*rows)
    in_block = np.zeros(n, dtype=bool)
    for idx, _ in blocks:
        in_block[idx] = True
    interior = np.nonzero(~in_block)[0]
    # z layout: first block's null-space coordinates, interior points (x, y), last block.
    point_slices, dense = [], []
    interior_slice = slice(0, 0)
    col = 0
    for idx, basis in [blocks[0], (interior, None)] + blocks[1:]:
        if basis is None:  # the interior points: x and y of each, unconstrained
            interior_slice = slice(col, col + 2 * idx.shape[0])
            col += 2 * idx.shape[0]
            continue
        sl = slice(col, col + basis.shape[1])
        point_slices.append((idx, sl))
        dense.append((_coords(idx), sl, basis))
        col += basis.shape[1]
    return Parametrization(
        q0=np.array(curve.control_points),
        nz=col,
        end_rows=rows,
        tangent_checks=checks,
        point_slices=tuple(point_slices),
        interior_slice=interior_slice,
        blocks=tuple(dense),
        interior_coords=_coords(interior),
    )
