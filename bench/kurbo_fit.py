"""A Python transcription of kurbo's optimal cubic fit (``fit_to_bezpath_opt``), for comparison only.

kurbo (linebender/kurbo, ``kurbo/src/fit.rs``, Apache-2.0 OR MIT; Raph Levien, "Fitting cubic
Bézier curves", 2021, and "Simplifying Bézier paths", 2023) fits a smooth source curve with few
cubics:

* one segment on [t0, t1]: the cubic keeps the source's end points and end tangent directions
  and matches its signed area and first moment (about the chord) -- a quartic in the first
  handle length ``d0`` (:func:`cubic_fit`, the coefficients a4 ... a0 of ``fit.rs``);
* its error (:class:`CurveDist`): 20 samples of the source; for each, the ray through it normal
  to the source tangent is intersected with the cubic, and the largest distance to the nearest
  intersection is the error (approximate Fréchet distance); where the tangent turns by more than
  about 11 degrees between samples ("spicy") the samples are compared at equal arc-length
  fractions instead.  Handles longer than 0.65 of the chord multiply the error (the "bump"
  penalty);
* the optimal subdivision: with n segments placed greedily (each as long as it can be within an
  accuracy ``x``: ITP root finding on its end), the accuracy ``x`` is itself found by ITP so that
  the last segment's error equals ``x``: the fewest segments, and the smallest error for that count.

Transcribed from kurbo's source as of the fetched snapshot; the one change is the ray
intersection, done by sampling the cubic (65 points) and refining every sign change by Newton
steps instead of kurbo's closed-form cubic solver (the same roots, vectorized).  The source is a
fairspline curve reparametrized to [0, 1] (kurbo's convention); it has no cusps (smooth runs),
so ``break_cusp`` never reports one.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["fit_to_bezpath_opt", "fit_to_cubic", "Source"]

N_SAMPLE = 20
SPICY_THRESH = 0.2
D_PENALTY_ELBOW = 0.65
D_PENALTY_SLOPE = 2.0
_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)
_RAY_GRID = np.linspace(0.0, 1.0, 65)
_ARC_GRID = np.linspace(0.0, 1.0, 257)


class Source:
    """A curve on [0, 1]: ``curve`` (a fairspline BSpline, 2D) over its own domain."""

    def __init__(self, curve):
        self.curve = curve
        self.a, self.b = curve.domain
        self.calls = 0

    def _t(self, u):
        return np.clip(self.a + (self.b - self.a) * np.asarray(u, dtype=float), self.a, self.b)

    def pt_deriv(self, u):
        """Points and derivatives d/du at the parameters u (arrays)."""
        self.calls += 1
        d = self.curve._derivatives(np.atleast_1d(self._t(u)), 1)
        return d[0], d[1] * (self.b - self.a)

    def pt_tangent(self, u: float):
        p, d = self.pt_deriv(np.array([u]))
        return p[0], d[0]

    def moment_integrals(self, u0: float, u1: float):
        """∫ y dx, ∫ x y dx, ∫ y² dx (Green's theorem; kurbo's 16-point Gauss-Legendre)."""
        t0, dt = 0.5 * (u0 + u1), 0.5 * (u1 - u0)
        p, d = self.pt_deriv(t0 + _GL_X * dt)
        a = _GL_W * d[:, 0] * p[:, 1]
        return float(a.sum() * dt), float((p[:, 0] * a).sum() * dt), float((p[:, 1] * a).sum() * dt)


def _bez(c: np.ndarray, t: np.ndarray) -> np.ndarray:
    mt = 1.0 - t
    return (mt**3)[:, None] * c[0] + (3 * mt * mt * t)[:, None] * c[1] + (3 * mt * t * t)[:, None] * c[2] + (t**3)[:, None] * c[3]


def _real_roots(coeffs: list[float]) -> list[float]:
    r = np.roots(coeffs)
    return [float(x.real) for x in r if abs(x.imag) <= 1e-9 * max(1.0, abs(x))]


def cubic_fit(th0: float, th1: float, area: float, mx: float) -> list[tuple[np.ndarray, float, float]]:
    """Cubics on the unit chord (0,0)-(1,0) with end angles th0, th1, area and x moment (fit.rs)."""
    s0, c0 = math.sin(th0), math.cos(th0)
    s1, c1 = math.sin(th1), math.cos(th1)
    a4 = -9.0 * c0 * (((2 * s1 * c1 * c0 + s0 * (2 * c1 * c1 - 1)) * c0 - 2 * s1 * c1) * c0 - c1 * c1 * s0)
    a3 = 12.0 * ((((c1 * (30 * area * c1 - s1) - 15 * area) * c0 + 2 * s0 - c1 * s0 * (c1 + 30 * area * s1)) * c0
                  + c1 * (s1 - 15 * area * c1)) * c0 - s0 * c1 * c1)
    a2 = 12.0 * ((((70 * mx + 15 * area) * s1 * s1 + c1 * (9 * s1 - 70 * c1 * mx - 5 * c1 * area)) * c0
                  - 5 * s0 * s1 * (3 * s1 - 4 * c1 * (7 * mx + area))) * c0 - c1 * (9 * s1 - 70 * c1 * mx - 5 * c1 * area))
    a1 = 16.0 * (((12 * s0 - 5 * c0 * (42 * mx - 17 * area)) * s1 - 70 * c1 * (3 * mx - area) * s0
                  - 75 * c0 * c1 * area * area) * s1 - 75 * c1 * c1 * area * area * s0)
    a0 = 80.0 * s1 * (42 * s1 * mx - 25 * area * (s1 - c1 * area))
    eps = 1e-12
    roots: list[float] = []
    if abs(a4) > eps:
        # kurbo factors the quartic into two quadratics and keeps, of a quadratic without real
        # roots, the real part of its complex pair
        r = np.roots([a4, a3, a2, a1, a0])
        for x in r:
            if abs(x.imag) <= 1e-9 * max(1.0, abs(x)):
                roots.append(float(x.real))
            elif x.imag > 0:
                roots.append(float(x.real))
    elif abs(a3) > eps:
        roots = _real_roots([a3, a2, a1, a0])
    elif abs(a2) > eps or abs(a1) > eps or abs(a0) > eps:
        roots = _real_roots([a2, a1, a0]) if abs(a2) > eps else ([-a0 / a1] if abs(a1) > eps else [])
    else:
        return [(np.array([[0.0, 0.0], [1 / 3, 0.0], [2 / 3, 0.0], [1.0, 0.0]]), 1 / 3, 1 / 3)]
    s01 = s0 * c1 + s1 * c0
    out = []
    for d0 in roots:
        if d0 > 0.0:
            den = 0.5 * d0 * s01 - s1
            d1 = (d0 * s0 - area * (10.0 / 3.0)) / den if den != 0 else -1.0
            if not d1 > 0.0:
                d0, d1 = (s1 / s01 if s01 != 0 else -1.0), 0.0
        else:
            d0, d1 = 0.0, (s0 / s01 if s01 != 0 else -1.0)
        if d0 >= 0.0 and d1 >= 0.0:
            out.append((np.array([[0.0, 0.0], [d0 * c0, d0 * s0], [1.0 - d1 * c1, d1 * s1], [1.0, 0.0]]), d0, d1))
    return out


class CurveDist:
    """kurbo's error measure of a cubic against the source on [u0, u1]."""

    def __init__(self, source: Source, u0: float, u1: float):
        self.source, self.u0, self.u1 = source, u0, u1
        step = (u1 - u0) / (N_SAMPLE + 1)
        p, d = source.pt_deriv(u0 + step * np.arange(N_SAMPLE + 2))
        cross = d[1:, 0] * d[:-1, 1] - d[1:, 1] * d[:-1, 0]
        dot = np.einsum("ij,ij->i", d[1:], d[:-1])
        self.spicy = bool(np.any(np.abs(cross) > SPICY_THRESH * np.abs(dot)))
        self.p, self.tan = p[1:-1], d[1:-1]
        self.arcparams: np.ndarray | None = None

    def _arc_params(self) -> np.ndarray:
        n_sub = 10
        dt = (self.u1 - self.u0) / ((N_SAMPLE + 1) * n_sub)
        t = self.u0 + dt * (np.arange((N_SAMPLE + 1) * n_sub) + 0.5)
        _, d = self.source.pt_deriv(t)
        cum = np.cumsum(np.linalg.norm(d, axis=1))
        arc = cum[n_sub - 1 :: n_sub][:N_SAMPLE]
        return arc / cum[-1]

    def eval_ray(self, c: np.ndarray, acc2: float) -> float | None:
        q = _bez(c, _RAY_GRID)  # (m, 2)
        f = np.einsum("mj,sj->sm", q, self.tan) - np.einsum("sj,sj->s", self.p, self.tan)[:, None]
        sign = np.signbit(f)
        s_idx, m_idx = np.nonzero(sign[:, 1:] != sign[:, :-1])
        zero_s, zero_m = np.nonzero(f == 0.0)
        best = np.full(N_SAMPLE, acc2 + 1.0)
        if zero_s.size:
            dz = np.sum((q[zero_m] - self.p[zero_s]) ** 2, axis=1)
            np.minimum.at(best, zero_s, dz)
        if s_idx.size:
            lo, hi = _RAY_GRID[m_idx], _RAY_GRID[m_idx + 1]
            flo, fhi = f[s_idx, m_idx], f[s_idx, m_idx + 1]
            t = lo - flo * (hi - lo) / (fhi - flo)
            tan = self.tan[s_idx]
            for _ in range(4):  # Newton on (B(t) - p) . tangent, kept in the bracket
                mt = 1.0 - t
                db = (3 * mt * mt)[:, None] * (c[1] - c[0]) + (6 * mt * t)[:, None] * (c[2] - c[1]) + (3 * t * t)[:, None] * (c[3] - c[2])
                g = np.einsum("ij,ij->i", _bez(c, t) - self.p[s_idx], tan)
                gp = np.einsum("ij,ij->i", db, tan)
                with np.errstate(divide="ignore", invalid="ignore"):
                    t = np.clip(np.where(gp != 0, t - g / gp, t), lo, hi)
            d2 = np.sum((_bez(c, t) - self.p[s_idx]) ** 2, axis=1)
            np.minimum.at(best, s_idx, d2)
        m = float(best.max())
        return None if m > acc2 else m

    def eval_arc(self, c: np.ndarray, acc2: float) -> float | None:
        if self.arcparams is None:
            self.arcparams = self._arc_params()
        q = _bez(c, _ARC_GRID)
        cum = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
        t = np.interp(self.arcparams * cum[-1], cum, _ARC_GRID)
        m = float(np.max(np.sum((_bez(c, t) - self.p) ** 2, axis=1)))
        return None if m > acc2 else m

    def eval_dist(self, c: np.ndarray, acc2: float) -> float | None:
        ray = self.eval_ray(c, acc2)
        if ray is None or not self.spicy:
            return ray
        return self.eval_arc(c, acc2)


def _try_fit_line(source: Source, accuracy: float, u0: float, u1: float, p0, p1):
    acc2 = accuracy * accuracy
    n = 7
    p, _ = source.pt_deriv(u0 + (u1 - u0) * np.arange(1, n + 1) / (n + 1))
    ab = p1 - p0
    den = float(ab @ ab)
    s = np.clip((p - p0) @ ab / den, 0.0, 1.0) if den > 0 else np.zeros(n)
    err2 = np.sum((p - (p0 + s[:, None] * ab)) ** 2, axis=1)
    if np.any(err2 > acc2):
        return None
    return np.array([p0, p0 + (p1 - p0) / 3, p1 + (p0 - p1) / 3, p1]), float(err2.max())


def _mod_2pi(th: float) -> float:
    s = th / (2 * math.pi)
    return 2 * math.pi * (s - round(s))


def fit_to_cubic(source: Source, u0: float, u1: float, accuracy: float):
    """(cubic (4, 2), squared error) of the best area-and-moment cubic on [u0, u1], or None."""
    sp, st = source.pt_tangent(u0)
    ep, et = source.pt_tangent(u1)
    d = ep - sp
    chord2 = float(d @ d)
    acc2 = accuracy * accuracy
    if chord2 <= acc2:
        return _try_fit_line(source, accuracy, u0, u1, sp, ep)
    th = math.atan2(d[1], d[0])
    th0 = _mod_2pi(math.atan2(st[1], st[0]) - th)
    th1 = _mod_2pi(th - math.atan2(et[1], et[0]))
    area, x, y = source.moment_integrals(u0, u1)
    x0, y0 = sp
    dx, dy = d
    area -= dx * (y0 + 0.5 * dy)
    dy_3 = dy / 3.0
    x -= dx * (x0 * y0 + 0.5 * (x0 * dy + y0 * dx) + dy_3 * dx)
    y -= dx * (y0 * y0 + y0 * dy + dy_3 * dy)
    x -= x0 * area
    y = 0.5 * y - y0 * area
    moment = dx * x + dy * y
    unit_area = area / chord2
    mx = moment / chord2**2
    chord = math.sqrt(chord2)
    rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]) * chord
    dist = CurveDist(source, u0, u1)
    best_c, best_e = None, None
    for cand, d0, d1 in cubic_fit(th0, th1, unit_area, mx):
        c = cand @ rot.T + sp
        e2 = dist.eval_dist(c, acc2)
        if e2 is not None:
            scale = max(1.0 + max(d0 - D_PENALTY_ELBOW, 0.0) * D_PENALTY_SLOPE,
                        1.0 + max(d1 - D_PENALTY_ELBOW, 0.0) * D_PENALTY_SLOPE) ** 2
            e2 *= scale
            if e2 < acc2 and (best_e is None or e2 < best_e):
                best_c, best_e = c, e2
    return None if best_c is None else (best_c, best_e)


def _itp(f, a: float, b: float, eps: float, n0: int, k1: float, ya: float, yb: float) -> tuple[float, float]:
    """kurbo's ``solve_itp_fallible``: the bracket (a, b) around the zero of f (ya < 0 < yb)."""
    n1_2 = max(math.ceil(math.log2((b - a) / eps)) - 1, 0)
    scaled = eps * float(1 << (n0 + n1_2))
    while b - a > 2 * eps:
        x12 = 0.5 * (a + b)
        r = scaled - 0.5 * (b - a)
        xf = (yb * a - ya * b) / (yb - ya)
        sigma = x12 - xf
        delta = k1 * (b - a) ** 2
        xt = xf + math.copysign(delta, sigma) if delta <= abs(x12 - xf) else x12
        xitp = xt if abs(xt - x12) <= r else x12 - math.copysign(r, sigma)
        y = f(xitp)
        if y > 0:
            b, yb = xitp, y
        elif y < 0:
            a, ya = xitp, y
        else:
            return xitp, xitp
        scaled *= 0.5
    return a, b


def _seg_err(source: Source, u0: float, u1: float, limit: float) -> float | None:
    r = fit_to_cubic(source, u0, u1, limit)
    return None if r is None else math.sqrt(r[1])


def _fit_opt_segment(source: Source, accuracy: float, u0: float, u1: float) -> tuple[str, float]:
    missing = 2.0 * accuracy
    err = _seg_err(source, u0, u1, accuracy)
    err = missing if err is None else err
    if err <= accuracy:
        return "error", err

    def f(x: float) -> float:
        e = _seg_err(source, u0, x, accuracy)
        return (missing if e is None else e) - accuracy

    lo, _ = _itp(f, u0, u1, 1e-9, 1, 2.0 / (u1 - u0), -accuracy, err - accuracy)
    return "param", lo


def _fit_opt_err_delta(source: Source, accuracy: float, limit: float, u0: float, u1: float, n: int) -> float:
    for _ in range(n - 1):
        kind, v = _fit_opt_segment(source, accuracy, u0, u1)
        if kind == "error":
            return accuracy
        u0 = v
    e = _seg_err(source, u0, u1, limit)
    return accuracy - (2.0 * accuracy if e is None else e)


def fit_to_bezpath_opt(source: Source, accuracy: float, *, accuracy_eps: float = 1e-9) -> np.ndarray:
    """Cubics (k, 4, 2) on the whole source: kurbo's ``fit_to_bezpath_opt_inner`` on [0, 1].

    ``accuracy_eps`` is the bracket width of the outer ITP on the accuracy (kurbo: 1e-9 in the
    curve's units).
    """
    r = fit_to_cubic(source, 0.0, 1.0, accuracy)
    if r is not None and math.sqrt(r[1]) < accuracy:
        return r[0][None]
    err = 2.0 * accuracy if r is None else math.sqrt(r[1])
    t0, n = 0.0, 0
    while True:
        n += 1
        kind, v = _fit_opt_segment(source, accuracy, t0, 1.0)
        if kind == "error":
            last_err = v
            break
        t0 = v
    _, x = _itp(lambda acc: _fit_opt_err_delta(source, acc, accuracy, 0.0, 1.0, n), 0.0, accuracy, accuracy_eps, 1,
                0.2 / accuracy, -err, accuracy - last_err)
    out = []
    t0 = 0.0
    for i in range(n):
        if i < n - 1:
            kind, v = _fit_opt_segment(source, x, t0, 1.0)
            t1 = v if kind == "param" else 1.0
        else:
            t1 = 1.0
        fit = fit_to_cubic(source, t0, t1, accuracy)
        if fit is None:  # kurbo unwraps here (it cannot fail on its own bracket); take any fit
            fit = fit_to_cubic(source, t0, t1, 1e300)
        if fit is None:
            raise RuntimeError(f"no cubic on [{t0}, {t1}]")
        out.append(fit[0])
        t0 = t1
        if t0 == 1.0:
            break
    return np.array(out)
