"""The fairing model of :func:`fairspline.fair`: residuals, Jacobians and errors (Eqs. 17–19).

Residuals are relative curvature errors ``r_i = w_i (kappa_i - kappa_hat_i)`` with
``w_i = 1 / (max(|kappa_hat_i|, 1 / radius_limit) sqrt(m))`` at m stations equally spaced in
normalized arc length, re-sampled on every evaluation (or held at the input's parameters).
The control points are ``Q = Q_0 + P z`` (:mod:`fairspline._fair_ends`).  :class:`Problem`
evaluates the residuals for a z and gives their exact, analytic Jacobian: at fixed stations
(Eq. 19's partial derivatives) and the parts of the re-sampled one that the banded step
(:mod:`fairspline._fair_step`) assembles.  Internal: the names here are shared with the other
fairing modules and the tests.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse

from . import _backend
from ._cache import RecentCache
from ._fair_ends import end_basis, parametrization
from ._fair_stations import SUB_PER_SPAN, Stations, tables_for
from ._numeric import kappa_from_derivatives, kappa_rate_from_derivatives
from .bspline import BSpline
from .geometry import cap_radius
from .targets import Target

__all__ = ["State", "Problem", "KKTLayout"]


class State:
    """One evaluated point z: control points, stations, derivatives there, residuals, cost.

    ``cost`` is inf when the trial is unusable (non-finite, a flipped end tangent, a cusp at a
    station); the other fields are then partly unset.  On the compiled core ``core`` holds the
    kernel's state: the iteration reads only ``r`` and ``kappa`` of a trial, so the station
    parameters, the derivatives there (``d1``, ``d2``, ``d3``) and ``st`` (the basis at the
    stations, which only the numpy path needs) are fetched from it on first use.
    """

    __slots__ = ("z", "cp", "_st", "_placed", "_prob", "nodes", "_d", "kappa", "r", "cost", "core")

    # Annotations only (no class attributes, so __slots__ stays valid); the fields after ``cost``
    # in evaluation order are unset when the trial is unusable.
    z: np.ndarray
    cp: np.ndarray
    _st: Stations | None
    _placed: tuple | None
    _prob: "Problem | None"
    nodes: np.ndarray | None
    _d: tuple | None
    kappa: np.ndarray
    r: np.ndarray
    cost: float
    core: Any

    def __init__(self) -> None:
        self._st = None
        self._placed = None
        self._prob = None
        self._d = None
        self.core = None

    def _fetch(self) -> None:
        """Station parameters and derivatives from the compiled state (first use only)."""
        if self._prob is None or self.core is None or not self.core.ok:
            raise AttributeError("the stations of an unusable or numpy-path state")
        _, _, t, piece, u, _, d = self.core.arrays()
        self._placed = (self._prob, t, piece, u)
        self._d = (d[:, 0], d[:, 1], d[:, 2])

    def _derivative(self, k: int) -> np.ndarray:
        if self._d is None:
            self._fetch()
        assert self._d is not None
        return self._d[k]

    @property
    def d1(self) -> np.ndarray:
        """R' at the stations, (m, 2)."""
        return self._derivative(0)

    @property
    def d2(self) -> np.ndarray:
        """R'' at the stations, (m, 2)."""
        return self._derivative(1)

    @property
    def d3(self) -> np.ndarray:
        """The third derivative at the stations, (m, 2)."""
        return self._derivative(2)

    @property
    def st(self) -> Stations:
        """The stations: spans and basis derivatives there."""
        if self._st is None:
            if self._placed is None:
                self._fetch()
            assert self._placed is not None
            prob, t, piece, u = self._placed
            self._st = Stations(prob.knots, prob.p, prob.n, t, piece, u, prob.table)
        return self._st

    @st.setter
    def st(self, value: Stations) -> None:
        self._st = value


class Problem:
    """Residuals, Jacobian and the constrained parametrization Q = Q_0 + P z.

    Parameters
    ----------
    curve : BSpline
        The input curve (checked by :func:`fairspline.fair`).
    target : Target
    m : int
        Number of stations.
    limit : float
        The radius limit.
    ends : str
        One of :data:`fairspline.fairing.ENDS`.
    resample : bool
        Re-place the stations at equal arc length on every evaluation.
    """

    def __init__(self, curve: BSpline, target: Target, m: int, limit: float, ends: str, resample: bool) -> None:
        self.knots = np.asarray(curve.knots)
        self.p = curve.degree
        self.n = curve.n_control_points
        self.m = m
        self.limit = limit
        self.ends = ends
        self.resample = resample
        self.target = target
        self.s_bar, self.kappa_hat, self.w, self._rho_hat = _sampled_target(target, m, limit)
        self._abs_rho_hat = np.abs(self._rho_hat)
        self.constraints = parametrization(curve, ends)
        self.q0 = self.constraints.q0
        self.nz = self.constraints.nz
        self.placer, self.table = tables_for(self.knots, self.p, self.n)
        self.fixed_stations: Stations | None = None if resample else self.stations_for(self.q0)
        self.kkt = KKTLayout.for_problem(self) if resample else None
        #: The compiled kernel (evaluation and linearization of the re-sampled problem), or None.
        self.kernel: Any = _backend.fair_kernel(**self.kernel_tables()) if resample else None
        if self.kernel is not None:  # the parametrization, for the trials in one call
            self.kernel.set_ends(*self.compiled_ends())

    def kernel_tables(self) -> dict:
        """The fixed tables of the compiled kernel: placer, span polynomials, target, KKT layout."""
        pl, tb, kkt = self.placer, self.table, self.kkt
        assert kkt is not None
        checks = []
        for at_start, (_, d_end) in zip((True, False), self.constraints.tangent_checks):
            span, ders = end_basis(self.knots, self.p, self.n, at_start)  # tangent_checks: (a, ...), (b, ...)
            checks.append((span - self.p, np.ascontiguousarray(ders[1]), (float(d_end[0]), float(d_end[1]))))
        i64 = np.int64
        return dict(
            knots=np.ascontiguousarray(self.knots, dtype=float), degree=self.p, n=self.n, m=self.m, g=pl.g,
            piece_start=np.ascontiguousarray(pl.a), piece_length=np.ascontiguousarray(pl.h),
            piece_span=np.ascontiguousarray(pl.span, dtype=i64), b1t=np.ascontiguousarray(pl.b1_t).ravel(),
            anti=np.ascontiguousarray(pl.anti).ravel(), coef=np.ascontiguousarray(tb.coef).ravel(),
            span_length=np.ascontiguousarray(tb.h), grid=np.ascontiguousarray(self.s_bar),
            w=np.ascontiguousarray(self.w), kappa_hat=np.ascontiguousarray(self.kappa_hat, dtype=float),
            checks=checks, offset=kkt.offset, bandwidth=kkt.lower, size=kkt.size,
            rows=kkt.rows.astype(i64, copy=False), cols=kkt.cols.astype(i64, copy=False), values=np.ascontiguousarray(kkt.values, dtype=float),
            slots=kkt.slots.astype(i64, copy=False),
        )

    # -------------------------------------------------------------- evaluation
    def stations_for(self, cp: np.ndarray, nodes: np.ndarray | None = None) -> Stations:
        """Stations of the curve with control points ``cp`` (``nodes``: R' at the placer's nodes)."""
        t, piece, u = self.placer.stations(cp, self.m, nodes)
        return Stations(self.knots, self.p, self.n, t, piece, u, self.table)

    def _tangent_flipped(self, cp: np.ndarray) -> bool:
        """G1 / G2: whether an end tangent turned against the original one."""
        for t_end, d_end in self.constraints.tangent_checks:
            d = BSpline._unchecked(self.knots, cp, self.p)._evaluate(np.array([t_end]), 1)[0]
            if float(d @ d_end) <= 0:
                return True
        return False

    def evaluate(self, z: np.ndarray) -> State:
        """Residuals and cost at z (cost inf for an unusable trial)."""
        s = State()
        s.z = z
        s.cp = self.constraints.control_points(z)
        s.cost = np.inf
        if self.kernel is not None:
            return self._evaluate_compiled(s)
        if not np.all(np.isfinite(s.cp)) or self._tangent_flipped(s.cp):
            return s
        s.nodes = None
        if self.fixed_stations is not None:
            st = self.fixed_stations
        else:
            try:
                s.nodes = self.placer.node_derivatives(s.cp)
                st = self.stations_for(s.cp, s.nodes)
            except (FloatingPointError, ValueError):  # pragma: no cover - degenerate trial
                return s
        s.st = st
        d = np.matmul(st.b, s.cp[st.idx])  # (m, 3, 2): derivatives of orders 1, 2, 3 at the stations
        d1, d2 = d[:, 0], d[:, 1]
        sp2 = np.einsum("ij,ij->i", d1, d1)
        if not np.all(sp2 > 1e-20 * sp2.max()):  # a cusp at a station (speed < 1e-10 max): no curvature
            return s
        s._d = (d1, d2, d[:, 2])
        s.kappa = kappa_from_derivatives(d1, d2, sp2)
        s.r = self.w * (s.kappa - self.kappa_hat)
        cost = float(s.r @ s.r)
        s.cost = cost if np.isfinite(cost) else np.inf
        return s

    def _evaluate_compiled(self, s: State) -> State:
        """:meth:`evaluate` on the compiled kernel: stations, residuals and cost in one call."""
        return self._compiled_state(s, self.kernel.evaluate(s.cp))

    def compiled_state(self, z: np.ndarray, h: Any) -> State:
        """The State of z that the kernel evaluated as ``h`` (a trial of ``FairStep.trials``)."""
        s = State()
        s.z = z
        s.cp = h.control_points()
        return self._compiled_state(s, h)

    def compiled_ends(self) -> tuple:
        """The parametrization as ``FairKernel.set_ends`` takes it."""
        c = self.constraints
        every = np.arange(self.q0.size, dtype=np.int64)  # coordinates are slices or index arrays
        blocks = [(every[coords], sl.start, np.ascontiguousarray(basis, dtype=float)) for coords, sl, basis in c.blocks]
        return (np.ascontiguousarray(self.q0, dtype=float), every[c.interior_coords], c.interior_slice.start, blocks, c.nz)

    def _compiled_state(self, s: State, h: Any) -> State:
        s.cost = np.inf
        s.core = h
        s.nodes = None
        if not h.ok:
            return s
        s.r, s.kappa = h.residuals()
        s._prob, s.cost = self, h.cost
        return s

    def error_stats(self, s: State) -> tuple[float, float]:
        """(rms, max) of :meth:`errors` (on the compiled core without forming them in numpy)."""
        if s.core is not None:
            found = s.core.radius_error_stats(self._rho_hat, self.limit)
            if found is not None:
                return found
        e = self.errors(s)
        with np.errstate(over="ignore"):  # errors of 1e300 (a radius no curve has) make an infinite rms
            rms = float(np.sqrt(np.add.reduce(e * e) / e.size))  # np.mean's own sum, without its dispatch
        return rms, float(e.max())

    def errors(self, s: State) -> np.ndarray:
        """Relative radius errors |rho - rho_hat| / |rho_hat| (both capped at the limit), as
        ``Target.relative_error`` gives them, with the capped target radii computed once.

        The radius is :func:`fairspline.geometry.cap_radius` of kappa, inlined: 1 / kappa, and
        +-limit where |kappa| limit <= 1 (the sign of kappa, +limit at 0); NaN stays NaN.  This
        runs once per iteration, where cap_radius's general checks cost more than the arithmetic.
        """
        if s.core is not None:  # the same arithmetic in the compiled kernel
            out = s.core.radius_errors(self._rho_hat, self.limit)
            if out is not None:
                return out
        kappa, limit = s.kappa, self.limit
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            rho = 1.0 / kappa  # overflows only where |kappa| limit <= 1, replaced next
            capped = np.abs(kappa) * limit <= 1.0
        if capped.any():
            rho[capped] = np.where(kappa[capped] < 0, -limit, limit)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(rho - self._rho_hat) / self._abs_rho_hat

    # -------------------------------------------------------------- Jacobian at fixed stations
    def local_jacobian(self, s: State) -> np.ndarray:
        """d r_i / d q_j for the degree + 1 control points of each station, (m, p + 1, 2).

        At fixed parameters d kappa / d q_j = (B'_j (y'', -x'') + B''_j (-y', x')) / |R'|**3
        - 3 kappa B'_j R' / |R'|**2.
        """
        st, d1, d2, kappa = s.st, s.d1, s.d2, s.kappa
        sp2 = d1[:, 0] ** 2 + d1[:, 1] ** 2
        sp3 = sp2 * np.sqrt(sp2)
        b1, b2 = st.b1, st.b2
        a = (self.w / sp3)[:, None]
        c = (3.0 * self.w * kappa / sp2)[:, None]
        out = np.empty(b1.shape + (2,))
        out[:, :, 0] = a * (b1 * d2[:, 1:2] - b2 * d1[:, 1:2]) - c * b1 * d1[:, 0:1]
        out[:, :, 1] = a * (b2 * d1[:, 0:1] - b1 * d2[:, 0:1]) - c * b1 * d1[:, 1:2]
        return out

    def station_rows(self, st: Stations, vals: np.ndarray) -> scipy.sparse.csr_matrix:
        """The m x 2N matrix whose row i holds ``vals[i]`` (p + 1, 2) at station i's control points."""
        m, k = st.idx.shape
        cols = np.empty((m, k, 2), dtype=np.int64)
        cols[:, :, 0] = 2 * st.idx
        cols[:, :, 1] = 2 * st.idx + 1
        indptr = np.arange(0, m * 2 * k + 1, 2 * k)
        return scipy.sparse.csr_matrix((vals.ravel(), cols.ravel(), indptr), shape=(m, 2 * self.n))

    def jacobian_q(self, s: State) -> scipy.sparse.csr_matrix:
        """d r / d Q (m x 2N, interleaved x, y), analytic (Eq. 19's partial derivatives)."""
        return self.station_rows(s.st, self.local_jacobian(s))

    def jacobian(self, s: State) -> scipy.sparse.csr_matrix:
        """d r / d z = (d r / d Q) P at fixed stations: banded (P is the identity but for the end blocks)."""
        return (self.jacobian_q(s) @ self.constraints.P).tocsr()

    # -------------------------------------------------------------- re-sampled Jacobian
    def _arc_length_gradients(self, s: State) -> tuple[np.ndarray, np.ndarray]:
        """(c, G): c_j = G_j(b) per control point (n, 2) and G_j(t_i) for each station's
        functions (m, p + 1, 2), where G_j(t) = int_a^t T B'_j is d s(t) / d q_j."""
        p, n = self.p, self.n
        st, pl = s.st, self.placer
        # T B'_j at the placer's Gauss nodes, integrated piecewise by the same interpolatory
        # rule that placed the stations: antiderivative coefficients per piece.
        d1n = s.nodes if s.nodes is not None else pl.node_derivatives(s.cp)
        speed = np.hypot(d1n[:, 0], d1n[:, 1])[:, None]
        tang = np.zeros_like(d1n)
        np.divide(d1n, speed, out=tang, where=speed > 0)
        npieces = pl.h.shape[0]
        tang = tang.reshape(npieces, pl.g, 2)
        # integral over each piece: the antiderivative at u = 1 (the Gauss–Legendre weights)
        whole = np.matmul(pl.b1_whole, tang)  # (pieces, p + 1, 2)
        per_span = whole.reshape(-1, SUB_PER_SPAN, p + 1, 2)
        full = np.zeros((n, p + 1, 2))  # row: span index
        full[pl.spans] = per_span.sum(axis=1)
        before = (np.cumsum(per_span, axis=1) - per_span).reshape(npieces, p + 1, 2)  # earlier pieces of the span
        c = np.empty((n, 2))
        fs = full[pl.spans]
        for j in range(2):
            c[:, j] = np.bincount(pl.span_functions, weights=fs[:, :, j].ravel(), minlength=n)
        # whole earlier spans: function span - p + r over span - d is full[span - d, r + d]
        prior = np.zeros((n, p + 1, 2))
        for d in range(1, p + 1):
            prior[d:, : p + 1 - d] += full[: n - d, d:]
        # G_j(t_i) = int_a^t_i T B'_j for the functions local to each station
        sig = st.span
        k, u = st.piece, st.u
        move = pl.span[k] != sig  # a station on a knot: use the first piece of find_spans' span
        if np.any(move):
            k = k.copy()
            u = u.copy()
            k[move] = np.searchsorted(pl.span, sig[move], side="left")
            u[move] = 0.0
        powers = np.empty((u.shape[0], pl.g + 1))
        powers[:, 0] = 1.0
        powers[:, 1:] = u[:, None]
        np.multiply.accumulate(powers, axis=1, out=powers)
        # the antiderivative of the interpolant up to u: node weights (powers of u) @ anti
        q = (powers @ pl.anti) * pl.h[k][:, None]
        gij = np.matmul(pl.b1_t[k] * q[:, None, :], tang[k]) + before[k] + prior[sig]
        return c, gij

    def resampled_parts(self, s: State) -> dict:
        """The pieces of the exact Jacobian of the re-sampled residuals.

        With the stations at equal arc length, t_i depends on Q through s(t_i) = s_bar_i L:
        dt_i = (s_bar_i dL - ds_i) / |R'(t_i)|, ds_i = sum_j G_j(t_i) . dq_j with
        G_j(t) = int_a^t T B'_j, and dL = sum_j c_j . dq_j, c_j = G_j(b).  So
        dr_i = (w_i dkappa/dQ - beta_i G(t_i)) dQ + beta_i (s_bar_i U - u_{k(i)}), with
        beta_i = w_i kappa'(t_i) / |R'(t_i)|, u_k = sum_{j <= k} c_j . dq_j the running sum
        (k(i) = span_i - degree - 1: the functions that end before t_i) and U = u_{N-1} = dL.
        The running sum is what makes the true Jacobian dense; kept as extra unknowns u with
        the local constraints u_k - u_{k-1} = c_k . dq_k, the step stays banded (plus U).

        Returns a dict with ``c`` (n, 2), ``g`` (m, p + 1, 2), ``beta`` (m,) and ``k`` (m,).
        """
        c, gij = self._arc_length_gradients(s)
        d1 = s.d1
        sp2 = d1[:, 0] ** 2 + d1[:, 1] ** 2
        kt = kappa_rate_from_derivatives(d1, s.d2, s.d3, s.kappa, sp2)
        beta = self.w * kt / np.sqrt(sp2)
        return {"c": c, "g": gij, "beta": beta, "k": s.st.span - self.p - 1}


def _sampled_target(target: Target, m: int, limit: float) -> tuple[np.ndarray, ...]:
    """(s_bar, kappa_hat, w, capped rho_hat) of ``target`` at m stations, read-only: kept for the
    targets fair saw last (the editor and batch runs fair many curves toward one target)."""
    def build() -> tuple[np.ndarray, ...]:
        s_bar = np.linspace(0.0, 1.0, m)
        kappa_hat = np.asarray(target.curvature(s_bar), dtype=float)
        w = 1.0 / (np.maximum(np.abs(kappa_hat), 1.0 / limit) * np.sqrt(m))
        out = (s_bar, kappa_hat, w, cap_radius(kappa_hat, limit))
        for a in out:
            a.flags.writeable = False
        return out

    found = _targets.get((id(target), m, limit), lambda: (target, build()))
    if found[0] is not target:  # pragma: no cover - cannot happen: an entry keeps its target (and id) alive
        return build()
    return found[1]


#: Sampled targets :func:`_sampled_target` keeps (with the target itself, so its id stays its own).
_targets: RecentCache[tuple[Target, tuple[np.ndarray, ...]]] = RecentCache(16)


# ---------------------------------------------------------------------- KKT layout
def _interleave(*columns: np.ndarray) -> np.ndarray:
    """The columns' entries interleaved, row by row (``np.ravel(np.c_[...])`` without its
    index-trick dispatch, which costs more than the work at fairing's sizes)."""
    out = np.empty((columns[0].shape[0], len(columns)), dtype=np.result_type(*columns))
    for j, col in enumerate(columns):
        out[:, j] = col
    return out.ravel()


@dataclass(frozen=True, slots=True, eq=False)
class KKTLayout:
    """Band layout of the re-sampled step's KKT matrix: fixed per problem.

    Unknowns, per control point j: (x_j, y_j, u_j, multiplier of u_j's constraint) at
    ``offset + 4 j``, after the multipliers of the start constraints and before those of the
    end constraints; U = u_{N-1} and its multiplier border the band.

    Attributes
    ----------
    lower, upper : int
        Band widths below and above the diagonal.
    size : int
        Order of the band part.
    offset : int
        Band position of x_0 (the number of start constraint rows).
    rows, cols, values : ndarray
        The constraint entries, mirrored into both triangles (the KKT matrix is symmetric).
    slots : ndarray
        Where in ``values`` the arc-length derivatives -c go (they change every iteration):
        the first half for the upper, the second for the lower triangle.
    coord_pos : ndarray
        Band positions of the x, y unknowns, interleaved.
    """

    lower: int
    upper: int
    size: int
    offset: int
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    slots: np.ndarray
    coord_pos: np.ndarray

    @classmethod
    def for_problem(cls, prob: Problem) -> "KKTLayout":
        """The layout of ``prob``: built once per (degree, N, end constraint rows) and shared
        (read-only), since fair calls on one curve family repeat them."""
        (bs, rs), (be, re) = prob.constraints.end_rows
        key = (prob.p, prob.n, bs.tobytes(), rs.shape, rs.tobytes(), be.tobytes(), re.shape, re.tobytes())

        def build() -> "KKTLayout":
            layout = cls._build(prob.p, prob.n, prob.constraints.end_rows)
            for value in (layout.rows, layout.cols, layout.values, layout.slots, layout.coord_pos):
                value.flags.writeable = False
            return layout

        return _layouts.get(key, build)

    @classmethod
    def _build(cls, p: int, n: int, end_rows: tuple) -> "KKTLayout":
        (bs, rs), (be, re) = end_rows
        ns, ne = rs.shape[0], re.shape[0]
        off = ns
        bw = max(4 * p + 3, ns + 4 * (bs[-1] + 1), ne + 4 * (n - be[0]), 5)
        k = np.arange(n)
        # running sums: u_k - u_{k-1} - c_k . dq_k = 0, multiplier at off + 4k + 3
        cr = [np.repeat(off + 4 * k + 3, 3), off + 4 * k[1:] + 3]
        cc = [_interleave(off + 4 * k + 2, off + 4 * k, off + 4 * k + 1), off + 4 * k[1:] - 2]
        cv = [_interleave(np.ones(n), np.zeros(n), np.zeros(n)), -np.ones(n - 1)]
        slots = _interleave(3 * k + 1, 3 * k + 2)
        for rows, block, mpos in ((rs, bs, np.arange(ns)), (re, be, off + 4 * n + np.arange(ne))):
            coords = _interleave(off + 4 * block, off + 4 * block + 1)
            rr, ci = np.nonzero(rows)
            cr.append(mpos[rr])
            cc.append(coords[ci])
            cv.append(rows[rr, ci])
        r_all, c_all, v_all = np.concatenate(cr), np.concatenate(cc), np.concatenate(cv)
        return cls(
            lower=bw,
            upper=bw,
            size=off + 4 * n + ne,
            offset=off,
            rows=np.concatenate([r_all, c_all]),
            cols=np.concatenate([c_all, r_all]),
            values=np.concatenate([v_all, v_all]),
            slots=np.concatenate([slots, slots + v_all.shape[0]]),
            coord_pos=_interleave(off + 4 * k, off + 4 * k + 1),
        )


#: KKT layouts :meth:`KKTLayout.for_problem` keeps, most recently used last.
_layouts: RecentCache[KKTLayout] = RecentCache(16)
