"""Shape-modification speed of fairspline.fair against scipy.optimize.least_squares.

A plain script (not a test).  Every case is a natural-end quintic through points on a
logarithmic spiral (with a small deterministic wobble, so the target is not met exactly),
with a quadratic radius fit as the target.  All rows run in one process, in interleaved
rounds (each round runs every peer once, in turn), and report min / median / max of CPU time
(``time.process_time``: the machine may be shared) and the ratio of the minima.

1. At 12 segments: ``fairspline.fair`` on the compiled core (``rust``) and on the numpy
   reference (``numpy``) against ``scipy.optimize.least_squares`` with its defaults (method
   "trf", 2-point finite-difference Jacobian) fed fairing's *own residual function* (relative
   curvature errors at the same m equal-arc-length stations, re-sampled on every evaluation,
   the same ends "fixed-control-points", the same start).  Final costs and their ratio
   (fairspline's over scipy's; at most 1.01 is the goal).
2. Time per iteration from 12 to 8,000 segments ((time for k2 iterations - time for k1) /
   (k2 - k1), setup excluded) and the exponent of a least-squares fit of log(time) on
   log(segments), over the whole range and from 1,000 segments on.
3. Wall time of a default 4,000-segment fair (coarse-to-fine start included).
4. Iterations and status of every bench case ("coarse": iterations on the coarser curves of
   the coarse-to-fine start, which counts as iteration 1).
5. Time per compiled-kernel call (evaluate, linearize, a solve at a new damping) from 12 to
   8,000 segments and its fitted exponent: the per-iteration figure of 2 also depends on how
   many trials an iteration takes, which differs between the cases.
6. ``--noisy`` (also part of the default run): a 4,000-segment spiral of radius about 60 through
   points with gaussian noise (sigma = 0.02, fixed seed), faired by ``fs.fair`` with defaults
   toward the linear curvature fit ``targets.polynomial_fit(curve, 1, space="curvature")``: wall
   and CPU time, iterations, status, final cost and rms relative error, the cost history.
   ``--noisy-segments N`` sets the size; ``--noisy`` alone runs this and 3 (without ``--quick``).
7. With ``--airfoils``: the longest UIUC airfoils of the aerosandbox database (about 500
   points, chord-length interpolation, ``targets.smoothed(curve, 9, 4)``), coarse-to-fine
   against direct: iterations, time, cost, the measured deviation (bench/corpus.py's
   independent Hausdorff distance) and extrema / inflections before and after.

The load (``/proc/loadavg``) is printed with every table.  BLAS runs on one thread (see the
imports): every peer gets one core.

Run:  .venv/bin/python bench/bench_fair.py [--quick] [--airfoils] [--noisy [--noisy-segments N]]
"""

# ruff: noqa: E402  (the environment is set before numpy loads BLAS)
from __future__ import annotations

import os

# One core against one core: BLAS (which scipy's least_squares and numpy call) on one thread.
# Otherwise its idle threads keep spinning after each call and their CPU time lands in whichever
# peer runs next.  Set before numpy loads BLAS.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import sys
import time
from typing import Any
from pathlib import Path

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.optimize import least_squares

import fairspline as fs
from _timing import interleaved
from fairspline import _backend, targets
from fairspline._fair_model import Problem
from fairspline.fairing import default_samples, fair


def load() -> str:
    try:
        return "load " + " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:  # pragma: no cover - not Linux
        return "load n/a"


def natural(points: np.ndarray) -> fs.BSpline:
    sp = make_interp_spline(np.arange(len(points)), points, k=5, bc_type=([(2, 0), (4, 0)], [(2, 0), (4, 0)]))
    return fs.BSpline.from_scipy(sp)


def spiral_curve(n_segments: int) -> fs.BSpline:
    m = n_segments + 1
    a = np.linspace(0.0, 3.0, m)
    r = 10.0 * np.exp(0.2 * a) * (1 + 0.003 * np.sin(7.3 * a))
    return natural(np.c_[r * np.cos(a), r * np.sin(a)])


def noisy_spiral_curve(n_segments: int, sigma: float = 0.02, seed: int = 7) -> fs.BSpline:
    """Two turns of a logarithmic spiral of radius 43 to 83 (about 60) through ``n_segments + 1``
    points with gaussian noise of standard deviation ``sigma`` (curve units) on each coordinate."""
    a = np.linspace(0.0, 4.0 * np.pi, n_segments + 1)
    r = 60.0 * np.exp(0.05 * (a - 2.0 * np.pi))
    pts = np.c_[r * np.cos(a), r * np.sin(a)] + np.random.default_rng(seed).normal(0.0, sigma, (n_segments + 1, 2))
    return natural(pts)


def fresh(curve: fs.BSpline) -> fs.BSpline:
    """A new curve object (a curve keeps the Taylor form of the backend it first ran on)."""
    return fs.BSpline(curve.knots, curve.control_points, curve.degree)


def stats(times: list[float]) -> str:
    t = np.asarray(times) * 1e3
    return f"{t.min():9.2f} {np.median(t):9.2f} {t.max():9.2f}"


def interleaved_cpu(peers: dict, rounds: int) -> dict:
    """CPU times of every peer over ``rounds`` interleaved rounds, and each one's last result."""
    last: dict = {}
    times = interleaved(peers, rounds, clock=time.process_time, results=last)
    return {k: (times[k], last[k]) for k in peers}


def versus_scipy(n_segments: int, rounds: int) -> None:
    curve = spiral_curve(n_segments)
    target = targets.polynomial_fit(curve, 2)
    m = default_samples(curve)
    limit = fs.default_radius_limit(curve)
    ends = "fixed-control-points"

    def ours(backend: str):
        def run():
            with _backend.use(backend):
                return fair(fresh(curve), target, samples=m, ends=ends, radius_limit=limit)
        return run

    with _backend.use("numpy"):  # the residual function least_squares gets: the reference
        prob = Problem(fresh(curve), target, m, limit, ends, True)
    big = np.full(m, 1e3)

    def fun(z: np.ndarray) -> np.ndarray:
        s = prob.evaluate(z)
        return s.r if np.isfinite(s.cost) else big

    def scipy_run():
        return least_squares(fun, np.zeros(prob.nz))

    peers = {"scipy": scipy_run, "numpy": ours("numpy")}
    if _backend.core is not None or _rust_available():
        peers["rust"] = ours("rust")
    res = interleaved_cpu(peers, rounds)
    t_ref, ref = res["scipy"]
    cost_ref = float(ref.fun @ ref.fun)
    print(f"fair vs scipy.optimize.least_squares (trf, 2-point FD Jacobian) at {n_segments} segments, "
          f"{prob.nz} unknowns, m = {m}, ends {ends}; {rounds} interleaved rounds; {load()}")
    print(f"{'peer':>8} {'min ms':>9} {'median':>9} {'max':>9} {'speedup':>8} {'its/nfev':>8} "
          f"{'cost':>11} {'/scipy':>8} status")
    print(f"{'scipy':>8} {stats(t_ref)} {1.0:>7.1f}x {ref.nfev:>8} {cost_ref:>11.4e} {1.0:>8.4f}")
    for name in ("numpy", "rust"):
        if name not in res:
            continue
        t, r = res[name]
        print(f"{name:>8} {stats(t)} {min(t_ref) / min(t):>7.1f}x {r.iterations:>8} {r.cost:>11.4e} "
              f"{r.cost / cost_ref:>8.4f} {r.status}")
    print()


def _rust_available() -> bool:
    try:
        from fairspline import _core  # noqa: F401
    except ImportError:
        return False
    return True


def per_iteration(sizes: list[int], rounds: int, backend: str) -> None:
    """Time per iteration: (time for k2 iterations - time for k1) / (k2 - k1), interleaved
    (``multilevel=False``: the cost of one iteration on the curve itself)."""
    k1, k2 = 2, 6
    print(f"time per fair iteration on {backend} (default ends, re-sampled stations; "
          f"({k2} - {k1} iterations) / {k2 - k1}, min of {rounds} rounds); {load()}")
    print(f"{'segments':>8} {'per it ms':>10} {'us/segment':>10}")
    rows = []
    for n in sizes:
        curve = spiral_curve(n)
        target = targets.polynomial_fit(curve, 2)
        best = {k1: np.inf, k2: np.inf}
        its = {}
        for _ in range(rounds):
            for k in (k1, k2):
                with _backend.use(backend):
                    c = fresh(curve)
                    t0 = time.process_time()
                    r = fair(c, target, max_iterations=k, ftol=0.0, gtol=0.0, multilevel=False)
                    best[k] = min(best[k], time.process_time() - t0)
                its[k] = r.iterations
        t = (best[k2] - best[k1]) / max(its[k2] - its[k1], 1)
        rows.append((n, t))
        print(f"{n:>8} {t * 1e3:>10.3f} {t / n * 1e6:>10.2f}", flush=True)
    n_arr = np.array([r[0] for r in rows], dtype=float)
    t_arr = np.array([max(r[1], 1e-9) for r in rows])
    slope = np.polyfit(np.log(n_arr), np.log(t_arr), 1)[0]
    big = n_arr >= 1000
    line = f"fitted exponent (time ~ segments^e): {n_arr[0]:.0f}-{n_arr[-1]:.0f}: e = {slope:.3f}"
    if big.sum() >= 2:
        line += f"; {1000}-{n_arr[-1]:.0f}: e = {np.polyfit(np.log(n_arr[big]), np.log(t_arr[big]), 1)[0]:.3f}"
    print(line + f"; {load()}")
    print()


def timed_fairs(curve: fs.BSpline, target, rounds: int) -> tuple[list[float], list[float], Any]:
    """Wall and CPU times of ``rounds`` default fairs of fresh copies of ``curve``, and the last result."""
    times, cpu, res = [], [], None
    for _ in range(rounds):
        c = fresh(curve)
        t0, c0 = time.perf_counter(), time.process_time()
        res = fair(c, target)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    assert res is not None
    return times, cpu, res


def wall_4000(rounds: int) -> None:
    curve = spiral_curve(4000)
    target = targets.polynomial_fit(curve, 2)
    times, cpu, res = timed_fairs(curve, target, rounds)
    print(f"4,000-segment fair (defaults) over {rounds} runs: wall min {min(times):.3f} s, "
          f"median {np.median(times):.3f} s, max {max(times):.3f} s; CPU min {min(cpu):.3f} s; "
          f"{res.iterations} iterations (the first the coarse-to-fine start, after {res.coarse_iterations} "
          f"on coarser curves), {res.status}, cost {res.cost:.5e}; {load()}")
    print()


def noisy_spiral(n_segments: int, rounds: int) -> None:
    """A long noisy curve in target mode: ``fs.fair`` with defaults toward a linear curvature fit."""
    curve = noisy_spiral_curve(n_segments)
    target = targets.polynomial_fit(curve, 1, space="curvature")
    times, cpu, res = timed_fairs(curve, target, rounds)
    print(f"noisy {n_segments}-segment spiral (radius about 60, sigma 0.02, seed 7), linear curvature fit, "
          f"defaults, {rounds} runs: wall min {min(times):.3f} s, median {np.median(times):.3f} s; CPU min "
          f"{min(cpu):.3f} s; {res.iterations} iterations ({res.coarse_iterations} on coarser curves), {res.status}; "
          f"cost {res.initial.cost:.5e} -> {res.cost:.6e}, rms relative error {res.initial.rms_relative_error:.4g} -> "
          f"{res.rms_relative_error:.4g}; {load()}")
    print("cost history: " + " ".join(f"{h.cost:.4e}" for h in res.history))
    print()


def bench_cases(quick: bool) -> None:
    print(f"iterations per bench case ({_backend.NAME}); {load()}")
    print(f"{'case':>38} {'its':>4} {'coarse':>6} {'cost0':>10} {'cost':>10} {'rms err':>9} {'time s':>8} status")
    cases = [(12, "G0"), (12, "fixed-control-points"), (12, "G1"), (12, "G2"), (200, "G0"), (200, "G1")]
    if not quick:
        cases += [(1000, "G0"), (4000, "G0")]
    for n, ends in cases:
        curve = spiral_curve(n)
        target = targets.polynomial_fit(curve, 2)
        t0 = time.perf_counter()
        r = fair(curve, target, ends=ends)
        t = time.perf_counter() - t0
        print(f"{f'spiral {n} segments, {ends}':>38} {r.iterations:>4} {r.coarse_iterations:>6} {r.initial.cost:>10.3e} {r.cost:>10.3e} "
              f"{r.rms_relative_error:>9.2e} {t:>8.3f} {r.status}")
    print()


def kernel_calls(sizes: list[int], rounds: int) -> None:
    """Best time of each compiled-kernel call per size, and the exponent of a fit over sizes."""
    print(f"time per compiled-kernel call (min of {rounds}); {load()}")
    print(f"{'segments':>8} {'evaluate':>10} {'linearize':>10} {'solve':>10} {'us/segment':>10}")
    rows = []
    for n in sizes:
        curve = spiral_curve(n)
        with _backend.use("rust"):
            prob = Problem(fresh(curve), targets.polynomial_fit(curve, 2), default_samples(curve),
                           fs.default_radius_limit(curve), "G0", True)
        z = np.zeros(prob.nz)
        state = prob.evaluate(z)
        step = prob.kernel.linearize(state.core)
        damping = [1e-3]

        def solve() -> None:  # a new damping every call: a new factorization
            damping[0] *= 1.01
            step.solve(damping[0], state.r)

        calls = {"evaluate": lambda: prob.evaluate(z), "linearize": lambda: prob.kernel.linearize(state.core),
                 "solve": solve}
        best = {k: min(interleaved({k: f}, rounds, clock=time.process_time)[k]) for k, f in calls.items()}
        rows.append((n, best))
        total = sum(best.values())
        print(f"{n:>8} {best['evaluate'] * 1e3:>8.3f}ms {best['linearize'] * 1e3:>8.3f}ms {best['solve'] * 1e3:>8.3f}ms "
              f"{total / n * 1e6:>10.2f}", flush=True)
    n_arr = np.array([r[0] for r in rows], dtype=float)
    fits = []
    for k in ("evaluate", "linearize", "solve"):
        t = np.array([r[1][k] for r in rows])
        fits.append(f"{k} e = {np.polyfit(np.log(n_arr), np.log(t), 1)[0]:.3f}")
    print(f"fitted exponents {n_arr[0]:.0f}-{n_arr[-1]:.0f}: " + ", ".join(fits) + f"; {load()}")
    print()


def long_airfoils(count: int = 6) -> None:
    """Coarse-to-fine against direct on the longest UIUC airfoils (about 500 points)."""
    import corpus
    from fairspline.io.dat import parse_points_dat

    source = corpus.airfoil_source()
    names = sorted(source.names(), key=lambda nm: -len(source.read(nm).splitlines()))[:count]
    print(f"longest UIUC airfoils (aerosandbox {source.version}), chord-length interpolation, "
          f"targets.smoothed(curve, 9, 4), ends G0; {load()}")
    print(f"{'airfoil':>10} {'segs':>5} {'multilevel':>10} {'its':>4} {'coarse':>6} {'time s':>7} {'cost0':>10} "
          f"{'cost':>10} {'dev/size':>9} {'extrema':>9} {'inflections':>11} status")
    for name in names:
        pts = corpus.dedupe(parse_points_dat(source.read(name).decode("latin-1")).points)
        curve = fs.interpolate(pts, parametrization="chord").curve
        target = targets.smoothed(curve, 9, 4)
        for ml in (True, False):
            t0 = time.perf_counter()
            r = fair(curve, target, multilevel=ml)
            t = time.perf_counter() - t0
            dev = corpus.hausdorff(curve, r.curve) / corpus.size_of(pts)
            print(f"{name:>10} {curve.n_segments:>5} {str(ml):>10} {r.iterations:>4} {r.coarse_iterations:>6} {t:>7.2f} "
                  f"{r.initial.cost:>10.3e} {r.cost:>10.3e} {dev:>9.2e} {f'{r.extrema_before}->{r.extrema_after}':>9} "
                  f"{f'{r.inflections_before}->{r.inflections_after}':>11} {r.status}", flush=True)
    print()


def main(argv: list[str]) -> int:
    quick = "--quick" in argv
    print(_backend.backend())
    noisy_n = int(argv[argv.index("--noisy-segments") + 1]) if "--noisy-segments" in argv else 4000
    if "--noisy" in argv:
        noisy_spiral(noisy_n, 1 if quick else 2)
        if not quick:
            wall_4000(2)  # the clean spiral of the same size, for comparison
        return 0
    versus_scipy(12, 3 if quick else 7)
    sizes = [12, 50, 200, 1000] if quick else [12, 50, 200, 1000, 2000, 4000, 8000]
    backends = ["rust", "numpy"] if _rust_available() else ["numpy"]
    for b in backends[:1] if not quick else backends:
        per_iteration(sizes, 2 if quick else 3, b)
    if not quick:
        wall_4000(2)
        noisy_spiral(noisy_n, 2)
    bench_cases(quick)
    if _rust_available():
        kernel_calls(sizes, 3 if quick else 7)
    if "--airfoils" in argv:
        long_airfoils()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
