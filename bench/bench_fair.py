"""Shape-modification speed of fairspline.fair against scipy.optimize.least_squares.

A plain script (not a test).  For each size it builds a natural-end quintic through points on
a logarithmic spiral (with a small deterministic wobble, so the target is not met exactly),
takes a quadratic radius fit as the target, and minimizes the *same residuals*
(relative curvature errors at the same m equal-arc-length stations, re-sampled on every
evaluation, the same end conditions) from the *same start* with

* ``fairspline.fair`` (analytic banded Jacobian, damped Gauss–Newton), and
* ``scipy.optimize.least_squares`` with its defaults (method "trf", 2-point finite-difference
  Jacobian, dense), fed fairing's own residual function.

It prints CPU time (``time.process_time``: the machine may be shared), final cost (sum of squared residuals) and the ratios
``scipy / fairspline`` (time: above 1 means fairspline is faster; cost: fairspline's final
cost over scipy's, at most 1.01 is the goal).  A second table times one fairspline iteration
(Jacobian, banded normal equations, solve, one trial evaluation with re-sampling) from 12 to
2000 segments to show the linear growth.

Run:  .venv/bin/python bench/bench_fair.py [--quick]
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.optimize import least_squares

import fairspline as fs
from fairspline import targets
from fairspline._fair_model import Problem
from fairspline.fairing import default_samples, fair


def natural(points: np.ndarray) -> fs.BSpline:
    sp = make_interp_spline(np.arange(len(points)), points, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


def spiral_curve(n_segments: int) -> fs.BSpline:
    m = n_segments + 1
    a = np.linspace(0.0, 3.0, m)
    r = 10.0 * np.exp(0.2 * a) * (1 + 0.003 * np.sin(7.3 * a))
    return natural(np.c_[r * np.cos(a), r * np.sin(a)])


def run_case(n_segments: int) -> dict:
    curve = spiral_curve(n_segments)
    target = targets.polynomial_fit(curve, 2)
    m = default_samples(curve)
    limit = fs.default_radius_limit(curve)

    t0 = time.process_time()
    ours = fair(curve, target, samples=m)
    t_ours = time.process_time() - t0

    prob = Problem(curve, target, m, limit, "fixed-control-points", True)
    big = np.full(m, 1e3)

    def fun(z: np.ndarray) -> np.ndarray:
        s = prob.evaluate(z)
        return s.r if np.isfinite(s.cost) else big

    t0 = time.process_time()
    ref = least_squares(fun, np.zeros(prob.nz))
    t_ref = time.process_time() - t0
    cost_ref = float(ref.fun @ ref.fun)
    return {
        "n": n_segments,
        "unknowns": prob.nz,
        "m": m,
        "t_ours": t_ours,
        "it_ours": ours.iterations,
        "cost_ours": ours.cost,
        "status": ours.status,
        "t_ref": t_ref,
        "nfev_ref": ref.nfev,
        "cost_ref": cost_ref,
        "cost0": ours.initial.cost,
    }


def per_iteration(n_segments: int, repeat: int = 3) -> float:
    """Time of one iteration: (time for 6 iterations - time for 2) / 4, setup excluded."""
    curve = spiral_curve(n_segments)
    target = targets.polynomial_fit(curve, 2)

    def run(k: int) -> tuple[float, int]:
        best, its = np.inf, 0
        for _ in range(repeat):
            t0 = time.process_time()
            r = fair(curve, target, max_iterations=k, ftol=0.0, gtol=0.0)
            best = min(best, time.process_time() - t0)
            its = r.iterations
        return best, its

    t2, i2 = run(2)
    t6, i6 = run(6)
    return (t6 - t2) / max(i6 - i2, 1)


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    sizes = [12, 50] if quick else [12, 200]
    print("fair vs scipy.optimize.least_squares (trf, 2-point FD Jacobian), same residuals/start/stations")
    print(f"{'segments':>8} {'unknowns':>8} {'m':>6} {'fs time':>9} {'fs it':>5} {'scipy time':>10} "
          f"{'nfev':>5} {'speedup':>8} {'cost fs':>10} {'cost scipy':>10} {'fs/scipy':>8} {'cost0':>9} status")
    for n in sizes:
        r = run_case(n)
        print(f"{r['n']:>8} {r['unknowns']:>8} {r['m']:>6} {r['t_ours']:>8.3f}s {r['it_ours']:>5} "
              f"{r['t_ref']:>9.2f}s {r['nfev_ref']:>5} {r['t_ref'] / r['t_ours']:>7.1f}x "
              f"{r['cost_ours']:>10.3e} {r['cost_ref']:>10.3e} {r['cost_ours'] / r['cost_ref']:>8.4f} "
              f"{r['cost0']:>9.2e} {r['status']}")
    print()
    print("time per fair iteration (re-sampled stations, banded solve)")
    print(f"{'segments':>8} {'per it':>10} {'per it / segment':>16}")
    for n in ([12, 100, 500] if quick else [12, 50, 100, 200, 500, 1000, 2000]):
        t = per_iteration(n)
        print(f"{n:>8} {t * 1e3:>8.2f}ms {t / n * 1e6:>13.1f}us")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
