"""Space curves with known curvature and torsion, and the real space curves of tests/data/space.

    from space_cases import helix, conical_spiral, log_aesthetic_space, road_alignment, synthetic, load_real
    case = helix(radius=2.0, c=0.5, noise=0.001, seed=11)
    case.points                      # (n, 3) points at equal arc-length stations (plus noise)
    case.kappa(s_bar), case.tau(s_bar)   # the truth at normalized arc length
    case.errors(curve)               # rms kappa / tau errors of a curve against the truth

Every synthetic case is sampled at ``n`` stations equally spaced in arc length; ``noise`` adds
gaussian noise of standard deviation ``noise`` x the clean points' bounding-box diagonal, from
``numpy.random.default_rng(seed)``.  The truths are computed independently of fairspline:

- helix (r cos t, r sin t, c t): kappa = r / (r^2 + c^2), tau = c / (r^2 + c^2) (closed form);
- conical spiral (a t cos t, a t sin t, b t) and the road alignment (a clothoid in the plane,
  curvature linear in horizontal length, plus a parabolic grade z): kappa = |R' x R''| / |R'|^3,
  tau = det(R', R'', R''') / |R' x R''|^2 from the analytic derivatives; arc length by
  composite Simpson on 40001 parameter values, inverted with a cubic spline;
- log-aesthetic space curve: kappa = 1 / rho and tau = 1 / mu with rho^alpha and mu^beta linear
  in s (log-linear for a zero slope), the points by integrating the Frenet-Serret equations
  r' = T, T' = kappa N, N' = -kappa T + tau B, B' = -tau N with ``scipy.integrate.solve_ivp``
  (DOP853, rtol = atol = 1e-12).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from scipy.integrate import cumulative_simpson, solve_ivp
from scipy.interpolate import CubicSpline

ROOT = Path(__file__).resolve().parent.parent
REAL_DIR = ROOT / "tests" / "data" / "space"
#: The window of normalized arc length over which errors are measured (the ends of an
#: interpolant with natural ends have kappa = 0 by construction).
WINDOW = (0.05, 0.95)
_DENSE = 40001

__all__ = ["SpaceCase", "RealCase", "helix", "conical_spiral", "log_aesthetic_space", "road_alignment", "synthetic",
           "load_real", "size_of", "WINDOW"]  # fmt: skip


def size_of(points: np.ndarray) -> float:
    """Bounding-box diagonal."""
    return float(np.linalg.norm(np.ptp(np.asarray(points, dtype=float), axis=0)))


@dataclass
class SpaceCase:
    """A synthetic space curve: its sampled points and the true kappa(s_bar), tau(s_bar)."""

    id: str
    kind: str
    points: np.ndarray
    kappa: Callable[[np.ndarray], np.ndarray]
    tau: Callable[[np.ndarray], np.ndarray]
    length: float
    params: dict = field(default_factory=dict)
    noise: float = 0.0
    seed: int | None = None
    sigma: float = 0.0

    @property
    def size(self) -> float:
        return size_of(self.points)

    def errors(self, curve, *, window: tuple[float, float] = WINDOW, samples: int = 401) -> dict:
        """rms errors of ``curve``'s kappa and tau against the truth over ``window`` of s_bar.

        ``kappa_rms`` and ``tau_rms`` are relative: rms(error) / rms(truth) over the stations
        (stations where the curve's torsion is undefined, kappa counting as zero, are left out
        of ``tau_rms`` and counted in ``tau_undefined``).
        """
        import fairspline as fs

        pr = fs.space_profile(curve, samples=samples)
        m = (pr.s_bar >= window[0]) & (pr.s_bar <= window[1])
        s = pr.s_bar[m]
        k_true, t_true = np.asarray(self.kappa(s), float), np.asarray(self.tau(s), float)
        k, t = pr.kappa[m], pr.tau[m]
        ok = np.isfinite(t)

        def rel(err, truth):
            den = np.sqrt(np.mean(truth**2))
            return float(np.sqrt(np.mean(err**2)) / den) if den > 0 else float(np.sqrt(np.mean(err**2)))

        return {
            "kappa_rms": rel(k - k_true, k_true),
            "tau_rms": rel(t[ok] - t_true[ok], t_true[ok]) if ok.any() else float("nan"),
            "tau_undefined": int((~ok).sum()),
            "stations": int(m.sum()),
        }


def _finish(case_id: str, kind: str, clean: np.ndarray, kappa, tau, length: float, params: dict,
            noise: float, seed: int | None) -> SpaceCase:  # fmt: skip
    sigma = float(noise) * size_of(clean)
    pts = clean.copy()
    if noise:
        pts = pts + np.random.default_rng(seed).normal(0.0, sigma, clean.shape)
    name = case_id + (f"-n{noise:g}-s{seed}" if noise else "")
    return SpaceCase(name, kind, pts, kappa, tau, float(length), dict(params), float(noise), seed, sigma)


def _tabulated(t: np.ndarray, d1: np.ndarray, d2: np.ndarray, d3: np.ndarray):
    """(s, kappa, tau) on the parameter grid from the analytic derivatives."""
    speed = np.linalg.norm(d1, axis=1)
    cross = np.cross(d1, d2)
    c2 = np.einsum("ij,ij->i", cross, cross)
    kappa = np.sqrt(c2) / speed**3
    tau = np.einsum("ij,ij->i", cross, d3) / c2
    s = cumulative_simpson(speed, x=t, initial=0.0)
    return s, kappa, tau


def _by_arc_length(case_id, kind, t, position, d1, d2, d3, n, params, noise, seed) -> SpaceCase:
    """A case from a parametric curve: ``position(t)`` and its derivatives on the dense grid ``t``."""
    s, kappa, tau = _tabulated(t, d1, d2, d3)
    L = float(s[-1])
    sb = s / L
    t_of = CubicSpline(sb, t)
    k_of, tau_of = CubicSpline(sb, kappa), CubicSpline(sb, tau)
    clean = position(t_of(np.linspace(0.0, 1.0, n)))
    return _finish(case_id, kind, clean, lambda x: k_of(np.asarray(x, float)), lambda x: tau_of(np.asarray(x, float)),
                   L, params, noise, seed)  # fmt: skip


# ----------------------------------------------------------------------------- the cases
def helix(radius: float = 2.0, c: float = 0.5, *, turns: float = 2.0, n: int = 41, noise: float = 0.0,
          seed: int | None = None) -> SpaceCase:  # fmt: skip
    """(r cos t, r sin t, c t), t in [0, 2 pi turns]: constant kappa = r/(r^2+c^2), tau = c/(r^2+c^2)."""
    r, c = float(radius), float(c)
    q = r * r + c * c
    t = np.linspace(0.0, 2 * np.pi * turns, n)
    clean = np.c_[r * np.cos(t), r * np.sin(t), c * t]
    k0, t0 = r / q, c / q
    return _finish("helix", "helix", clean, lambda x: np.full(np.shape(x), k0), lambda x: np.full(np.shape(x), t0),
                   2 * np.pi * turns * np.sqrt(q), {"radius": r, "c": c, "turns": turns}, noise, seed)  # fmt: skip


def conical_spiral(a: float = 1.0, b: float = 1.5, *, t0: float = np.pi / 2, t1: float = 4 * np.pi, n: int = 61,
                   noise: float = 0.0, seed: int | None = None) -> SpaceCase:  # fmt: skip
    """(a t cos t, a t sin t, b t), t in [t0, t1]: a spiral on a cone, kappa and tau falling along it."""
    t = np.linspace(t0, t1, _DENSE)
    ct, st = np.cos(t), np.sin(t)
    d1 = np.c_[a * (ct - t * st), a * (st + t * ct), np.full_like(t, b)]
    d2 = np.c_[a * (-2 * st - t * ct), a * (2 * ct - t * st), np.zeros_like(t)]
    d3 = np.c_[a * (-3 * ct + t * st), a * (-3 * st - t * ct), np.zeros_like(t)]

    def position(tt):
        return np.c_[a * tt * np.cos(tt), a * tt * np.sin(tt), b * tt]

    return _by_arc_length("conical-spiral", "conical-spiral", t, position, d1, d2, d3, n,
                          {"a": a, "b": b, "t0": t0, "t1": t1}, noise, seed)  # fmt: skip


def _power_linear(start: float, end: float, slope: float, s_bar: np.ndarray) -> np.ndarray:
    """r(s_bar) with r^slope linear from start to end (log r linear for slope 0)."""
    if slope == 0:
        return start * (end / start) ** s_bar
    return (start**slope + (end**slope - start**slope) * s_bar) ** (1.0 / slope)


def log_aesthetic_space(alpha: float = 1.0, beta: float = 1.0, radius_start: float = 2.0, radius_end: float = 6.0,
                        torsion_radius_start: float = 4.0, torsion_radius_end: float = 12.0, *, length: float = 20.0,
                        n: int = 61, noise: float = 0.0, seed: int | None = None) -> SpaceCase:  # fmt: skip
    """kappa = 1/rho, tau = 1/mu, rho^alpha and mu^beta linear in s over [0, length] (Frenet-Serret, solve_ivp)."""
    L = float(length)

    def kappa(sb):
        return 1.0 / _power_linear(radius_start, radius_end, alpha, np.asarray(sb, float))

    def tau(sb):
        return 1.0 / _power_linear(torsion_radius_start, torsion_radius_end, beta, np.asarray(sb, float))

    def rhs(s, y):
        T, N, B = y[3:6], y[6:9], y[9:12]
        k, w = kappa(s / L), tau(s / L)
        return np.r_[T, k * N, -k * T + w * B, -w * N]

    y0 = np.r_[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    s = np.linspace(0.0, L, n)
    sol = solve_ivp(rhs, (0.0, L), y0, method="DOP853", t_eval=s, rtol=1e-12, atol=1e-12)
    assert sol.success, sol.message
    params = {"alpha": alpha, "beta": beta, "radius_start": radius_start, "radius_end": radius_end,
              "torsion_radius_start": torsion_radius_start, "torsion_radius_end": torsion_radius_end, "length": L}  # fmt: skip
    return _finish("log-aesthetic-space", "log-aesthetic-space", sol.y[:3].T.copy(), kappa, tau, L, params, noise, seed)


def road_alignment(curvature_start: float = 0.0, curvature_end: float = 1.0 / 150.0, *, horizontal_length: float = 300.0,
                   grade_start: float = 0.04, grade_end: float = -0.02, n: int = 61, noise: float = 0.0,
                   seed: int | None = None) -> SpaceCase:  # fmt: skip
    """A clothoid in plan (curvature linear in horizontal length u, from 0 to 1/150 per metre over
    300 m) with a parabolic vertical curve (grade z'(u) linear from +4 % to -2 %)."""
    Lh = float(horizontal_length)
    k0, k1, g0, g1 = float(curvature_start), float(curvature_end), float(grade_start), float(grade_end)
    u = np.linspace(0.0, Lh, _DENSE)
    theta = k0 * u + (k1 - k0) * u**2 / (2 * Lh)
    dth, ddth = k0 + (k1 - k0) * u / Lh, np.full_like(u, (k1 - k0) / Lh)
    dz, ddz = g0 + (g1 - g0) * u / Lh, np.full_like(u, (g1 - g0) / Lh)
    c, s = np.cos(theta), np.sin(theta)
    d1 = np.c_[c, s, dz]
    d2 = np.c_[-s * dth, c * dth, ddz]
    d3 = np.c_[-c * dth**2 - s * ddth, -s * dth**2 + c * ddth, np.zeros_like(u)]
    plan = solve_ivp(lambda uu, y: [np.cos(k0 * uu + (k1 - k0) * uu**2 / (2 * Lh)), np.sin(k0 * uu + (k1 - k0) * uu**2 / (2 * Lh))],
                     (0.0, Lh), [0.0, 0.0], method="DOP853", dense_output=True, rtol=1e-12, atol=1e-12)  # fmt: skip

    def position(uu):
        xy = plan.sol(uu).T
        return np.c_[xy, g0 * uu + (g1 - g0) * uu**2 / (2 * Lh)]

    params = {"curvature_start": k0, "curvature_end": k1, "horizontal_length": Lh, "grade_start": g0, "grade_end": g1}
    return _by_arc_length("road-alignment", "road-alignment", u, position, d1, d2, d3, n, params, noise, seed)


def synthetic(noise: float = 0.0, seed: int | None = None) -> list[SpaceCase]:
    """The four synthetic cases with their default parameters."""
    return [f(noise=noise, seed=seed) for f in (helix, conical_spiral, log_aesthetic_space, road_alignment)]


# ----------------------------------------------------------------------------- real curves
@dataclass
class RealCase:
    """A real space curve from tests/data/space (no truth)."""

    id: str
    kind: str
    points: np.ndarray
    file: str
    meta: dict = field(default_factory=dict)
    source: dict = field(default_factory=dict)

    @property
    def size(self) -> float:
        return size_of(self.points)


def load_real(directory: Path | None = None) -> list[RealCase]:
    """The real space curves (GPS tracks, protein backbones), read with fairspline's CSV reader."""
    from fairspline.io import read_points

    d = Path(directory) if directory is not None else REAL_DIR
    manifest = json.loads((d / "manifest.json").read_text())
    sources = {s["file"]: s for s in json.loads((d / "sources.json").read_text())}
    return [RealCase(row["id"], row["kind"], read_points(d / row["file"]).points, row["file"], row.get("meta", {}),
                     sources.get(row["file"], {})) for row in manifest["cases"]]  # fmt: skip
