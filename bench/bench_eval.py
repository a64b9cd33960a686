"""Evaluation and curvature speed of fairspline against scipy.interpolate.BSpline.

A plain script (not a test): builds the paper's quintic (uniform floating knots) and a
non-uniform quintic, evaluates points (nu = 0) and signed curvature at 1e6 parameters with
fairspline and with scipy in the same process, checks that both agree, and prints the best of
several runs with the ratio ``fairspline / scipy`` (below 1 means fairspline is faster).

For curvature scipy has no curvature routine: its path is two calls (nu = 1 and nu = 2) and the
numpy combination (x'y'' - y'x'') / |R'|^3, the same formula fairspline uses.

Run:  .venv/bin/python bench/bench_eval.py [n_params]
"""

from __future__ import annotations

import sys

import numpy as np
from scipy.interpolate import BSpline as ScipyBSpline

import fairspline as fs
from _timing import best_of, peak_mib
from fairspline.geometry import curvature




def scipy_curvature(spl: ScipyBSpline, t: np.ndarray) -> np.ndarray:
    d1 = spl(t, 1)
    d2 = spl(t, 2)
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    return cross / np.einsum("ij,ij->i", d1, d1) ** 1.5


def main() -> None:
    m = int(float(sys.argv[1])) if len(sys.argv) > 1 else 1_000_000
    rng = np.random.default_rng(20261213)
    n_cp = 25
    cp = np.cumsum(rng.normal(size=(n_cp, 2)), axis=0)
    uniform = fs.BSpline.uniform(cp)
    inner = np.sort(rng.uniform(0.0, 1.0, n_cp - 6))
    knots = np.r_[np.linspace(-0.3, -0.05, 5), 0.0, inner, 1.0, np.linspace(1.05, 1.3, 5)]
    nonuniform = fs.BSpline(knots, cp, 5)
    rows = []
    for label, curve in (("uniform (paper)", uniform), ("non-uniform", nonuniform)):
        a, b = curve.domain
        t = np.sort(rng.uniform(a, b, m))
        spl = curve.to_scipy()
        # agreement first: a benchmark of wrong answers is worthless
        scale = np.abs(cp).max()
        err_pt = np.abs(curve(t) - spl(t)).max() / scale
        k_ref = scipy_curvature(spl, t)
        err_k = np.abs(curvature(curve, t) - k_ref).max() / np.abs(k_ref).max()
        for what, ours, theirs, err in (
            ("evaluate nu=0", lambda: curve(t), lambda: spl(t), err_pt),
            ("curvature", lambda: curvature(curve, t), lambda: scipy_curvature(spl, t), err_k),
        ):
            ours()  # warm caches on both sides
            theirs()
            t_ours = best_of(ours)
            t_theirs = best_of(theirs)
            rows.append(
                (label, what, t_ours * 1e3, t_theirs * 1e3, t_ours / t_theirs, err, peak_mib(ours), peak_mib(theirs))
            )
    # unsorted parameters (searchsorted on random keys is slower) and small calls on a fresh
    # curve, where building the Taylor table is part of the cost
    t_rand = rng.uniform(*nonuniform.domain, m)
    spl = nonuniform.to_scipy()
    a_ms, b_ms = best_of(lambda: nonuniform(t_rand)) * 1e3, best_of(lambda: spl(t_rand)) * 1e3
    err = np.abs(nonuniform(t_rand) - spl(t_rand)).max() / np.abs(cp).max()
    rows.append(("non-uniform", "eval unsorted", a_ms, b_ms, a_ms / b_ms, err, np.nan, np.nan))
    t_small = np.linspace(*nonuniform.domain, 200)
    reps = 200

    def fresh_ours():
        for _ in range(reps):
            fs.BSpline(knots, cp, 5)(t_small)

    def fresh_scipy():
        for _ in range(reps):
            ScipyBSpline(knots, cp, 5)(t_small)

    a_ms, b_ms = best_of(fresh_ours, 3) * 1e3 / reps, best_of(fresh_scipy, 3) * 1e3 / reps
    rows.append(("non-uniform", "new curve, 200", a_ms, b_ms, a_ms / b_ms, 0.0, np.nan, np.nan))
    print(f"fairspline vs scipy.interpolate.BSpline, degree 5, {n_cp} control points, {m:.0e} parameters")
    head = f"{'knots':16s} {'task':14s} {'ours ms':>9s} {'scipy ms':>9s} {'ratio':>7s} {'max rel diff':>13s} {'peak MiB ours/scipy':>20s}"
    print(head)
    print("-" * len(head))
    for label, what, a_ms, b_ms, ratio, err, pa, pb in rows:
        mem = f"{pa:9.1f} / {pb:8.1f}" if np.isfinite(pa) else ""
        print(f"{label:16s} {what:14s} {a_ms:9.3f} {b_ms:9.3f} {ratio:7.2f} {err:13.1e} {mem}")
    print("ratio = fairspline time / scipy time (lower is better); output arrays included in peak memory;")
    print("'new curve, 200' = construct a curve and evaluate it at 200 parameters (ms per curve)")


if __name__ == "__main__":
    main()
