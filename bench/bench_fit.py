"""Speed and memory of curve generation against scipy.interpolate.make_interp_spline.

A plain script (not a test).  For m = 1e3, 1e4, 1e5, 1e6 random-walk points it builds the
natural-end quintic interpolant (paper Eqs. 11–14, R'' = R'''' = 0 at both ends) with
``fairspline.interpolate(P, parametrization=...)`` for uniform, chord-length and centripetal
parameters, and with ``scipy.interpolate.make_interp_spline(x, P, k=5, bc_type=([(2, 0), (4,
0)], [(2, 0), (4, 0)]))`` on the same parameters x in the same process (scipy is handed x;
fairspline computes its parameters inside the call).  It checks that both curves agree (max
deviation at the points and between them, relative to the curve size), then times them in
interleaved rounds (each round runs both, in turn, so load on the machine hits them alike)
and prints min / median / max, the ratio of medians ``scipy / fairspline`` (above 1:
fairspline faster), the peak traced memory (tracemalloc) of one call of each, and the load
average.  fairspline runs on the backend FAIRSPLINE_BACKEND selects (the compiled core when
built).  tracemalloc sees the arrays numpy allocates, not the compiled core's own buffers:
the arrays it hands over (parameters, control points) and, on chord and centripetal
parameters, U of its LU while it runs (5 doubles a point, 38 MiB at 1e6), so the compiled
core's figure is a lower bound by about 7 doubles a point (53 MiB at 1e6).

``--fit`` adds ``fairspline.fit`` (every point with a gradient, overdetermined least squares,
banded normal equations); scipy has no routine for the same equations
(``make_lsq_spline`` takes no derivative rows), so it prints fairspline's own times only.

``--magnitudes`` runs the measurement of docs/generation.md instead: curvature extrema (sign
changes of dκ/ds) for each gradient-magnitude rule on nine point sets.

Run:  .venv/bin/python bench/bench_fit.py [--sizes 1e3,1e4,1e5,1e6] [--rounds 5]
      [--parametrizations uniform,chord,centripetal] [--fit] [--magnitudes]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np
from scipy.interpolate import make_interp_spline

import fairspline as fs
from _timing import best_of, interleaved, peak_mib
from fairspline import _backend
from fairspline.errors import ParametrizationWarning
from fairspline.generation import parameters

NATURAL = ([(2, np.zeros(2)), (4, np.zeros(2))], [(2, np.zeros(2)), (4, np.zeros(2))])


def load() -> str:
    """The load average (1, 5, 15 minutes), printed with every figure."""
    return " ".join(f"{v:.2f}" for v in os.getloadavg())


def bench_natural(sizes: list[int], rounds: int, parametrizations: list[str]) -> None:
    print(f"natural-end quintic interpolation, fairspline {_backend.backend()}, {rounds} interleaved rounds (ms)")
    print(
        f"{'param':>11} {'m':>9} {'fs min':>8} {'fs med':>8} {'fs max':>8} {'sp min':>8} {'sp med':>8} {'sp max':>8} "
        f"{'scipy/fs':>9} {'fs MiB':>8} {'scipy MiB':>10} {'max dev':>9}  load (1, 5, 15 min)"
    )
    rng = np.random.default_rng(0)
    for m in sizes:
        P = np.cumsum(rng.normal(size=(m, 2)), axis=0)
        for par in parametrizations:
            x = parameters(P, par)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ParametrizationWarning)  # a random walk is uneven

                def ours(par=par):
                    return fs.interpolate(P, parametrization=par)

                def theirs(x=x):
                    return make_interp_spline(x, P, k=5, bc_type=NATURAL)

                r, ref = ours(), theirs()
                probe = np.interp(np.linspace(0, m - 1, min(2 * m - 1, 200001)), np.arange(m), x)
                dev = np.abs(r.curve.evaluate(probe) - ref(probe)).max() / r.curve.size()
                times = interleaved({"fs": ours, "scipy": theirs}, rounds)
                mem_fs, mem_sp = peak_mib(ours), peak_mib(theirs)
            f, s = np.asarray(times["fs"]) * 1e3, np.asarray(times["scipy"]) * 1e3
            print(
                f"{par:>11} {m:>9d} {f.min():8.2f} {np.median(f):8.2f} {f.max():8.2f} {s.min():8.2f} {np.median(s):8.2f} "
                f"{s.max():8.2f} {np.median(s) / np.median(f):9.2f} {mem_fs:>8.1f} {mem_sp:>10.1f} {dev:>9.1e}  {load()}"
            )


def bench_fit(sizes: list[int]) -> None:
    print("\nfit (every point with a gradient; 2m equations, m + 4 unknowns), best of runs")
    print(f"{'m':>9} {'fit s':>9} {'MiB':>8} {'report s':>9} {'method'}")
    for m in sizes:
        t = np.linspace(0, 3 * np.pi, m)
        P = np.c_[t, np.sin(t)] + 1e-3 * np.random.default_rng(1).normal(size=(m, 2))
        D = np.c_[np.ones(m), np.cos(t)] * (t[1] - t[0])
        repeat = 5 if m <= 10**5 else 2
        t_fit = best_of(lambda: fs.fit(P, D, parametrization="uniform"), repeat)
        mem = peak_mib(lambda: fs.fit(P, D, parametrization="uniform"))
        r = fs.fit(P, D, parametrization="uniform")
        t0 = time.perf_counter()
        _ = (r.max_position_error, r.max_direction_error_deg)
        t_rep = time.perf_counter() - t0
        print(f"{m:>9d} {t_fit:>9.4f} {mem:>8.1f} {t_rep:>9.4f} {r.method}")


# ---------------------------------------------------------------------------- magnitude study
def point_sets() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Points and exact unit tangents sampled from smooth curves (the 'real' shapes designers use)."""
    sets = {}

    def add(name, f, df, a, b, m):
        s = np.linspace(a, b, m)
        P = f(s)
        T = df(s)
        sets[name] = (P, T / np.linalg.norm(T, axis=1, keepdims=True))

    add("ellipse arc", lambda s: np.c_[3 * np.cos(s), np.sin(s)], lambda s: np.c_[-3 * np.sin(s), np.cos(s)], 0.2, 2.8, 9)
    add("log spiral", lambda s: np.exp(0.2 * s)[:, None] * np.c_[np.cos(s), np.sin(s)],
        lambda s: np.exp(0.2 * s)[:, None] * np.c_[0.2 * np.cos(s) - np.sin(s), 0.2 * np.sin(s) + np.cos(s)], 0, 4, 10)
    add("sine wave", lambda s: np.c_[s, np.sin(s)], lambda s: np.c_[np.ones_like(s), np.cos(s)], 0, 2 * np.pi, 11)
    add("parabola", lambda s: np.c_[s, 0.3 * s**2], lambda s: np.c_[np.ones_like(s), 0.6 * s], -3, 3, 8)
    add("fillet (tanh)", lambda s: np.c_[s, np.tanh(2 * s)], lambda s: np.c_[np.ones_like(s), 2 / np.cosh(2 * s) ** 2], -2, 2, 9)
    add("cubic", lambda s: np.c_[s, s**3 - s], lambda s: np.c_[np.ones_like(s), 3 * s**2 - 1], -1.3, 1.3, 9)
    add("circle, uneven", lambda s: np.c_[np.cos(s + 0.25 * np.sin(2 * s)), np.sin(s + 0.25 * np.sin(2 * s))],
        lambda s: (1 + 0.5 * np.cos(2 * s))[:, None] * np.c_[-np.sin(s + 0.25 * np.sin(2 * s)), np.cos(s + 0.25 * np.sin(2 * s))], 0, 3, 9)
    # clothoid (Euler spiral) by numerical quadrature of its tangent angle s^2 / 2
    ss = np.linspace(0, 2.2, 4001)
    th = ss**2 / 2
    xy = np.c_[np.cumsum(np.cos(th)), np.cumsum(np.sin(th))] * (ss[1] - ss[0])
    pick = np.linspace(0, 4000, 9).astype(int)
    sets["clothoid"] = (xy[pick], np.c_[np.cos(th[pick]), np.sin(th[pick])])
    # a digitized-looking car roof line: points of a known quintic with a slight bump
    s = np.linspace(0, 1, 10)
    f = lambda s: np.c_[40 * s, 8 * np.sin(np.pi * s) + 0.6 * np.sin(3 * np.pi * s) * s]
    df = lambda s: np.c_[40 * np.ones_like(s), 8 * np.pi * np.cos(np.pi * s) + 0.6 * (np.sin(3 * np.pi * s) + 3 * np.pi * s * np.cos(3 * np.pi * s))]
    add("roof line", f, df, 0, 1, 10)
    return sets


def extrema(curve: fs.BSpline, samples: int = 2001) -> int:
    """Number of curvature extrema: sign changes of dκ/ds at equal-arc-length stations."""
    prof = fs.profile(curve, samples)
    dk = np.diff(prof.kappa)
    dk = dk[np.abs(dk) > 1e-9 * np.abs(prof.kappa).max()]
    return int(np.sum(np.sign(dk[1:]) != np.sign(dk[:-1])))


def bench_magnitudes() -> None:
    rules = ["paper", "bessel", "natural"]
    sets = point_sets()
    print("curvature extrema (sign changes of dκ/ds, 2001 stations); direction-only gradients")
    print("columns: magnitude rule; 'no grad' = natural ends without gradients, for reference")
    for method in ("interpolate, 4 gradients (0, 1, m-2, m-1)", "fit, every point"):
        print(f"\n{method}")
        print(f"{'point set':<16}" + "".join(f"{r:>9}" for r in rules) + f"{'no grad':>9}")
        totals = dict.fromkeys(rules, 0)
        for name, (P, T) in sets.items():
            m = len(P)
            row = []
            for rule in rules:
                if method.startswith("interpolate"):
                    g = {i: T[i] for i in (0, 1, m - 2, m - 1)}
                    r = fs.interpolate(P, gradients=g, magnitude=rule, parametrization="uniform")
                else:
                    r = fs.fit(P, T, magnitude=rule, parametrization="uniform")
                n = extrema(r.curve)
                totals[rule] += n
                row.append(n)
            nat = extrema(fs.interpolate(P, parametrization="uniform").curve)
            print(f"{name:<16}" + "".join(f"{n:>9d}" for n in row) + f"{nat:>9d}")
        print(f"{'total':<16}" + "".join(f"{totals[r]:>9d}" for r in rules))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--parametrizations", default="uniform,chord,centripetal")
    ap.add_argument("--fit", action="store_true")
    ap.add_argument("--magnitudes", action="store_true")
    args = ap.parse_args()
    if args.magnitudes:
        bench_magnitudes()
        return
    sizes = [int(float(s)) for s in args.sizes.split(",")]
    bench_natural(sizes, args.rounds, args.parametrizations.split(","))
    if args.fit:
        bench_fit(sizes)


if __name__ == "__main__":
    main()
