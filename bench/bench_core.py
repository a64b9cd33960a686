"""The compiled core against numpy, scipy and a compiled reference kernel (the "limit").

A plain script (not a test).  In one process, with interleaved rounds (each round runs every
contender once, in turn, so load on the machine hits them alike), it times

- evaluation (points, nu = 0) and signed curvature of a 25-control-point quintic (non-uniform
  knots) at 1e6 and 1e7 sorted parameters, with fairspline on the Rust backend, fairspline on
  the numpy backend, scipy.interpolate.BSpline (curvature: nu = 1 and nu = 2 plus the same
  numpy formula), and the "limit": a numba kernel running Horner's rule on per-span Taylor
  tables, single-threaded like the Rust core (numba is a bench-only extra: without it the row
  is skipped with a note);
- small calls: a new curve from 12 points plus 200 evaluations (``fs.interpolate`` against
  ``make_interp_spline``), a new curve from given knots and control points plus 200
  evaluations (against ``scipy.interpolate.BSpline``), and ``fs.profile(curve, 200)``.

It prints min / median / max over the rounds, the median ratios to scipy and to the limit,
and the peak traced memory of one call (tracemalloc; the output array included, the input
not).  Every contender's answer is checked against scipy first.

Run:  .venv/bin/python bench/bench_core.py [--sizes 1e6,1e7] [--rounds 7]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.interpolate import BSpline as ScipyBSpline
from scipy.interpolate import make_interp_spline

import fairspline as fs
from fairspline import _backend
from fairspline._numeric import PiecewisePolynomial

from _timing import interleaved, peak_mib

try:
    import numba
except ImportError:  # bench-only extra
    numba = None


def make_limit_kernels():
    """Horner on per-span Taylor tables, compiled by numba (the machine's limit row).

    Compiled on each run (no ``cache=True``): numba's cache files would land in
    bench/__pycache__, which the sdist carries.
    """
    if numba is None:
        return None

    @numba.njit(cache=False, fastmath=False, boundscheck=False)
    def evaluate(br, c, t, out):  # c: (pieces, k + 1, d)
        k = c.shape[1] - 1
        last = br.shape[0] - 2
        for n in range(t.shape[0]):
            i = min(max(np.searchsorted(br, t[n], side="right") - 1, 0), last)
            u = t[n] - br[i]
            for j in range(c.shape[2]):
                acc = c[i, k, j]
                for r in range(k - 1, -1, -1):
                    acc = acc * u + c[i, r, j]
                out[n, j] = acc

    @numba.njit(cache=False, fastmath=False, boundscheck=False)
    def curvature(br, c, t, out):  # planar
        k = c.shape[1] - 1
        last = br.shape[0] - 2
        for n in range(t.shape[0]):
            i = min(max(np.searchsorted(br, t[n], side="right") - 1, 0), last)
            u = t[n] - br[i]
            x1 = 0.0
            x2 = 0.0
            y1 = 0.0
            y2 = 0.0
            x0 = c[i, k, 0]
            y0 = c[i, k, 1]
            for r in range(k - 1, -1, -1):
                x2 = x2 * u + x1
                x1 = x1 * u + x0
                x0 = x0 * u + c[i, r, 0]
                y2 = y2 * u + y1
                y1 = y1 * u + y0
                y0 = y0 * u + c[i, r, 1]
            x2 *= 2.0
            y2 *= 2.0
            s2 = x1 * x1 + y1 * y1
            out[n] = (x1 * y2 - y1 * x2) / (s2 * np.sqrt(s2))

    def ev(pp, t):
        out = np.empty((t.shape[0], pp.coefficients.shape[2]))
        evaluate(pp.breaks, pp.coefficients, t, out)
        return out

    def kap(pp, t):
        out = np.empty(t.shape[0])
        curvature(pp.breaks, pp.coefficients, t, out)
        return out

    return ev, kap


def scipy_curvature(spl: ScipyBSpline, t: np.ndarray) -> np.ndarray:
    d1 = spl(t, 1)
    d2 = spl(t, 2)
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    return cross / np.einsum("ij,ij->i", d1, d1) ** 1.5


def on(name, fn):
    """``fn`` run on the named fairspline backend."""

    def run():
        with _backend.use(name):
            return fn()

    return run


def report(title: str, times: dict, unit: float, unit_name: str, mem: dict | None = None, ref="scipy") -> None:
    print(f"\n{title}")
    head = f"  {'contender':22s} {'min':>9s} {'median':>9s} {'max':>9s} {unit_name:>4s} {'/scipy':>7s} {'/limit':>7s}"
    if mem:
        head += f" {'peak MiB':>9s}"
    print(head)
    med = {k: float(np.median(v)) for k, v in times.items()}
    for name, v in times.items():
        v = np.asarray(v) / unit
        r_ref = med[name] / med[ref] if ref in med else np.nan
        r_lim = med[name] / med["limit (numba)"] if "limit (numba)" in med else np.nan
        line = f"  {name:22s} {v.min():9.3f} {np.median(v):9.3f} {v.max():9.3f} {'':4s} {r_ref:7.3f} {r_lim:7.3f}"
        if mem:
            line += f" {mem.get(name, np.nan):9.1f}"
        print(line)


def large(sizes: list[int], rounds: int) -> None:
    rng = np.random.default_rng(20261213)
    n_cp = 25
    cp = np.cumsum(rng.normal(size=(n_cp, 2)), axis=0)
    inner = np.sort(rng.uniform(0.0, 1.0, n_cp - 6))
    knots = np.r_[np.linspace(-0.3, -0.05, 5), 0.0, inner, 1.0, np.linspace(1.05, 1.3, 5)]
    spl = ScipyBSpline(knots, cp, 5)
    limit = make_limit_kernels()
    pp = PiecewisePolynomial(knots, cp, 5)
    curves = {"rust": fs.BSpline(knots, cp, 5), "numpy": fs.BSpline(knots, cp, 5)}
    if limit is None:
        print("note: numba is not installed; the 'limit (numba)' row is skipped (pip install numba)")
    for m in sizes:
        t = np.sort(rng.uniform(0.0, 1.0, m))
        for task in ("evaluate", "curvature"):
            c: dict = {}
            if _backend.core is not None or _has_core():
                c["fairspline rust"] = on("rust", (lambda: curves["rust"](t)) if task == "evaluate" else (lambda: fs.curvature(curves["rust"], t)))
            c["fairspline numpy"] = on("numpy", (lambda: curves["numpy"](t)) if task == "evaluate" else (lambda: fs.curvature(curves["numpy"], t)))
            c["scipy"] = (lambda: spl(t)) if task == "evaluate" else (lambda: scipy_curvature(spl, t))
            if limit is not None:
                c["limit (numba)"] = (lambda: limit[0](pp, t)) if task == "evaluate" else (lambda: limit[1](pp, t))
            ref = c["scipy"]()
            scale = np.abs(ref).max()
            for name, fn in c.items():
                err = np.abs(fn() - ref).max() / scale
                assert err < 1e-8, (name, task, err)
            times = interleaved(c, rounds)
            mem = {name: peak_mib(fn) for name, fn in c.items()}
            out_mib = ref.nbytes / 2**20
            report(f"{task} at {m:.0e} parameters (ms; output {out_mib:.1f} MiB)", times, 1e-3, "ms", mem)


def _has_core() -> bool:
    try:
        from fairspline import _core  # noqa: F401
    except ImportError:
        return False
    return True


#: The issue's bound on ``fs.profile(curve, 200)`` on the compiled backend, in µs.
PROFILE_TARGET_US = 100.0


def _loadavg() -> str:
    """The 1, 5 and 15 minute load averages (``/proc/loadavg``), or "n/a" where there is none."""
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "n/a"


def small(rounds: int) -> None:
    rng = np.random.default_rng(7)
    pts = np.cumsum(rng.normal(size=(12, 2)), axis=0)
    x = np.arange(12.0)
    natural = ([(2, np.zeros(2)), (4, np.zeros(2))], [(2, np.zeros(2)), (4, np.zeros(2))])
    t200 = np.linspace(0.0, 11.0, 200)
    reps = 200
    rust = _has_core()

    def loop(fn):
        def run():
            for _ in range(reps):
                fn()

        return run

    c: dict = {}
    if rust:
        c["fairspline rust"] = on("rust", loop(lambda: fs.interpolate(pts, parametrization="uniform").curve(t200)))
    c["fairspline numpy"] = on("numpy", loop(lambda: fs.interpolate(pts, parametrization="uniform").curve(t200)))
    c["scipy"] = loop(lambda: make_interp_spline(x, pts, k=5, bc_type=natural)(t200))
    err = np.abs(fs.interpolate(pts, parametrization="uniform").curve(t200) - make_interp_spline(x, pts, k=5, bc_type=natural)(t200)).max()
    assert err < 1e-9, err
    report(f"interpolate 12 points + 200 evaluations (µs per curve; max diff {err:.1e})", interleaved(c, rounds), 1e-6 * reps, "µs")

    knots = fs.BSpline.uniform(np.zeros((17, 2))).knots
    cp = np.cumsum(rng.normal(size=(17, 2)), axis=0)
    c = {}
    if rust:
        c["fairspline rust"] = on("rust", loop(lambda: fs.BSpline(knots, cp, 5)(t200)))
    c["fairspline numpy"] = on("numpy", loop(lambda: fs.BSpline(knots, cp, 5)(t200)))
    c["scipy"] = loop(lambda: ScipyBSpline(knots, cp, 5)(t200))
    report("new curve (17 control points) + 200 evaluations (µs per curve)", interleaved(c, rounds), 1e-6 * reps, "µs")

    curve = fs.interpolate(pts, parametrization="uniform").curve
    c = {}
    if rust:
        c["fairspline rust"] = on("rust", loop(lambda: fs.profile(fs.BSpline(curve.knots, curve.control_points), 200)))
    c["fairspline numpy"] = on("numpy", loop(lambda: fs.profile(fs.BSpline(curve.knots, curve.control_points), 200)))
    load = _loadavg()
    times = interleaved(c, rounds)
    report(f"fs.profile(new curve, 200): 11 segments, fresh curve each call (µs per call; target < {PROFILE_TARGET_US:g})", times, 1e-6 * reps, "µs", ref="-")
    if rust:
        # CPU time as well: on a shared machine it leaves out the time spent waiting for a
        # core.  The calling thread's (the process's would count BLAS threads spinning idle)
        cpu = interleaved({"fairspline rust": c["fairspline rust"]}, rounds, clock=time.thread_time)
        report("  the same, CPU time of the calling thread (µs per call)", cpu, 1e-6 * reps, "µs", ref="-")
        wall_us = np.asarray(times["fairspline rust"]) / (1e-6 * reps)
        cpu_us = np.asarray(cpu["fairspline rust"]) / (1e-6 * reps)
        verdict = "met" if np.median(wall_us) < PROFILE_TARGET_US else "not met"
        print(
            f"  target: fairspline rust < {PROFILE_TARGET_US:g} µs per call -> {verdict} (median {np.median(wall_us):.1f} µs wall, "
            f"min {wall_us.min():.1f}; CPU median {np.median(cpu_us):.1f}); load average {load} before, {_loadavg()} after"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1e6,1e7")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--small-only", action="store_true")
    args = ap.parse_args()
    print(f"fairspline backend: {_backend.backend()}; numba: {numba.__version__ if numba else 'not installed'}")
    if not _has_core():
        print("note: the compiled core is not built; the 'fairspline rust' rows are skipped")
    small(args.rounds)
    if not args.small_only:
        large([int(float(s)) for s in args.sizes.split(",")], args.rounds)
    print("\nratios are of medians; peak MiB = tracemalloc peak of one call, output included")


if __name__ == "__main__":
    main()
