"""Evaluation and curvature speed of fairspline against scipy.interpolate.BSpline.

A plain script (not a test): builds the paper's quintic (uniform floating knots) and a
non-uniform quintic, evaluates points (nu = 0) and signed curvature at n parameters (default
1e6) with fairspline, with scipy and with the compiled reference kernel of
``bench_core.py`` (numba, Horner on per-span Taylor tables: the "limit" row, skipped with a
note where numba is not installed), in the same process, checks that all agree, and times
them in interleaved rounds (each round runs every contender once, in turn).  It prints min /
median / max, the ratio of medians ``fairspline / scipy`` and ``fairspline / limit`` (below
1 means fairspline is faster), the peak traced memory of one call, and the load average.

For curvature scipy has no curvature routine: its path is two calls (nu = 1 and nu = 2) and the
numpy combination (x'y'' - y'x'') / |R'|^3, the same formula fairspline uses.

Run:  .venv/bin/python bench/bench_eval.py [n_params] [rounds]
"""

from __future__ import annotations

import os
import sys

import numpy as np

import fairspline as fs
from _timing import peak_mib
from bench_core import interleaved, make_limit_kernels, scipy_curvature
from fairspline import _backend
from fairspline._numeric import PiecewisePolynomial
from fairspline.geometry import curvature


def main() -> None:
    m = int(float(sys.argv[1])) if len(sys.argv) > 1 else 1_000_000
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    rng = np.random.default_rng(20261213)
    n_cp = 25
    cp = np.cumsum(rng.normal(size=(n_cp, 2)), axis=0)
    uniform = fs.BSpline.uniform(cp)
    inner = np.sort(rng.uniform(0.0, 1.0, n_cp - 6))
    knots = np.r_[np.linspace(-0.3, -0.05, 5), 0.0, inner, 1.0, np.linspace(1.05, 1.3, 5)]
    nonuniform = fs.BSpline(knots, cp, 5)
    limit = make_limit_kernels()
    rows = []
    for label, curve in (("uniform (paper)", uniform), ("non-uniform", nonuniform)):
        a, b = curve.domain
        pp = PiecewisePolynomial(curve.knots, curve.control_points, 5)
        spl = curve.to_scipy()
        for order, t in (("sorted", np.sort(rng.uniform(a, b, m))), ("unsorted", rng.uniform(a, b, m))):
            for what in ("evaluate nu=0", "curvature"):
                if order == "unsorted" and what == "curvature":
                    continue
                if what == "evaluate nu=0":
                    c = {"fairspline": lambda: curve(t), "scipy": lambda: spl(t)}
                    if limit is not None:
                        c["limit"] = lambda: limit[0](pp, t)
                else:
                    c = {"fairspline": lambda: curvature(curve, t), "scipy": lambda: scipy_curvature(spl, t)}
                    if limit is not None:
                        c["limit"] = lambda: limit[1](pp, t)
                # agreement first: a benchmark of wrong answers is worthless
                ref = c["scipy"]()
                err = max(float(np.abs(fn() - ref).max() / np.abs(ref).max()) for fn in c.values())
                assert err < 1e-8, (label, what, err)
                times = {k: np.asarray(v) * 1e3 for k, v in interleaved(c, rounds).items()}
                med = {k: float(np.median(v)) for k, v in times.items()}
                rows.append((label, f"{what} {order}", times, med, err, peak_mib(c["fairspline"]), peak_mib(c["scipy"])))
    print(f"fairspline ({_backend.backend()}) vs scipy.interpolate.BSpline, degree 5, {n_cp} control points, "
          f"{m:.0e} parameters, {rounds} interleaved rounds (ms: min / median / max)")
    if limit is None:
        print("note: numba is not installed; the limit column is skipped (pip install numba)")
    head = (f"{'knots':16s} {'task':24s} {'fairspline':>26s} {'scipy':>26s} {'limit (numba)':>26s} "
            f"{'ratio':>6s} {'/limit':>6s} {'max rel diff':>12s} {'peak MiB ours/scipy':>20s}")
    print(head)
    print("-" * len(head))
    fmt = lambda v: f"{v.min():8.2f} {np.median(v):8.2f} {v.max():8.2f}" if v is not None else f"{'-':>26s}"
    for label, what, times, med, err, pa, pb in rows:
        lim = med.get("limit")
        print(f"{label:16s} {what:24s} {fmt(times['fairspline'])} {fmt(times['scipy'])} {fmt(times.get('limit'))} "
              f"{med['fairspline'] / med['scipy']:6.3f} {(med['fairspline'] / lim if lim else float('nan')):6.2f} "
              f"{err:12.1e} {pa:9.1f} / {pb:8.1f}")
    print("ratio = fairspline median / scipy median (lower is better); /limit = fairspline / numba kernel;")
    print(f"output arrays included in peak memory; load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
