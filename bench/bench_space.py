"""Space-curve curvature and torsion speed: 3D against the planar curvature, Rust against numpy.

A plain script (not a test).  In one process, with interleaved rounds (each round runs every
contender once, in turn, so load on the machine hits them alike), on two 25-control-point
uniform quintics (random walks, the same number of pieces; one planar, one in space) at n
sorted parameters (default 1e6), it times

- ``fs.curvature`` of the planar curve: the baseline every row is divided by (``/2D``);
- ``fs.curvature``, ``fs.torsion`` and ``space.kappa_squared_torsion`` of the space curve,
  and kappa and tau together (the two public calls);

each on the compiled core (``rust``) and on the numpy reference (``numpy``), with the median
ratio ``numpy / rust``.  The aim: kappa and tau of a space curve within 2x of the planar
curvature on the compiled core.  Then ``fs.space_profile`` and ``fs.profile`` of the space
curve at ``--profile-samples`` stations (default 100001) on both backends, and, once the 3D
fairing is there (``fairspline.targets.helix``), :func:`bench_fair`: ``fs.fair`` of a wobbly
helix toward ``targets.helix`` against the planar ``fs.fair`` of a wobbly arc toward
``targets.arc``.

Times are CPU time (``time.process_time``: the machine may be shared), BLAS on one thread;
every contender's answer is checked against the other backend's first.

Run:  .venv/bin/python bench/bench_space.py [--size 1e6] [--rounds 7] [--profile-samples 100001] [--quick]
"""

# ruff: noqa: E402  (the environment is set before numpy loads BLAS)
from __future__ import annotations

import os

# BLAS on one thread, as bench_fair.py: on a shared machine its idle threads spin after each
# call (the space fairing's banded Cholesky is scipy's) and their CPU time lands on whoever runs
# next.  Set before numpy loads BLAS.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import time

import numpy as np

import fairspline as fs
import fairspline.targets
from _timing import interleaved
from fairspline import _backend, space


def on(name, fn):
    """``fn`` run on the named fairspline backend."""

    def run():
        with _backend.use(name):
            return fn()

    return run


def _fresh(curve):
    # one copy per backend: each keeps its own Taylor form
    return fs.BSpline(curve.knots, curve.control_points, curve.degree)


def _agree(got, ref, what: str, kappa=None) -> float:
    """Relative difference to the largest value, NaN positions required to match; for torsion
    only where kappa is not small (tau is rounding over kappa**2 elsewhere)."""
    got, ref = np.atleast_1d(got), np.atleast_1d(ref)
    assert np.array_equal(np.isnan(got), np.isnan(ref)), what
    keep = np.isfinite(ref)
    if kappa is not None:
        keep &= np.nan_to_num(kappa) > 1e-2 * np.nanmax(kappa)
    err = float(np.max(np.abs(got[keep] - ref[keep]), initial=0.0) / max(np.max(np.abs(ref[keep]), initial=0.0), 1e-300))
    assert err < 1e-10, (what, err)
    return err


def _row(name: str, v: np.ndarray, base: float, vs: float | None) -> str:
    """One table row: times ``v`` in seconds shown in ms, the median over ``base`` and ``vs``."""
    v = np.asarray(v)
    med = float(np.median(v))
    r = f"{med / vs:10.2f}" if vs else f"{'':10s}"
    return f"  {name:38s} {v.min() * 1e3:9.2f} {med * 1e3:9.2f} {v.max() * 1e3:9.2f} {med / base:7.2f} {r}"


def _header(rel: str = "/2D") -> str:
    return f"  {'contender':38s} {'min':>9s} {'median':>9s} {'max':>9s} {rel:>7s} {'numpy/rust':>10s}"


def bench_kernels(m: int, rounds: int) -> None:
    rng = np.random.default_rng(20261223)
    c2 = fs.BSpline.uniform(np.cumsum(rng.normal(size=(25, 2)), axis=0))
    c3 = fs.BSpline.uniform(np.cumsum(rng.normal(size=(25, 3)), axis=0))
    a, b = c3.domain
    t = np.sort(rng.uniform(a, b, m))
    tasks = {
        "2D curvature": (c2, lambda c: fs.curvature(c, t)),
        "3D curvature": (c3, lambda c: fs.curvature(c, t)),
        "3D torsion": (c3, lambda c: fs.torsion(c, t)),
        "3D kappa^2 tau": (c3, lambda c: space.kappa_squared_torsion(c, t)),
        "3D kappa and tau (two calls)": (c3, lambda c: (fs.curvature(c, t), fs.torsion(c, t))),
    }
    backends = ["rust", "numpy"] if _backend.core is not None else ["numpy"]
    contenders, results = {}, {}
    for task, (curve, fn) in tasks.items():
        for name in backends:
            copy = _fresh(curve)
            contenders[f"{task} ({name})"] = on(name, lambda fn=fn, copy=copy: fn(copy))
    # agreement first: a benchmark of wrong answers is worthless
    if len(backends) == 2:
        kappa = on("numpy", lambda: fs.curvature(_fresh(c3), t))()
        for task in ("2D curvature", "3D curvature", "3D torsion", "3D kappa^2 tau"):
            g, r = contenders[f"{task} (rust)"](), contenders[f"{task} (numpy)"]()
            _agree(g, r, task, kappa if task == "3D torsion" else None)
    times = {k: np.asarray(v) for k, v in interleaved(contenders, rounds, clock=time.process_time, results=results).items()}
    med = {k: float(np.median(v)) for k, v in times.items()}
    base = med[f"2D curvature ({backends[0]})"]
    print(f"\ncurvature and torsion at {m:.0e} sorted parameters, 25-control-point quintics, {rounds} rounds "
          f"(CPU ms; /2D = median over the planar curvature's on {backends[0]})")
    print(_header())
    for task in tasks:
        for name in backends:
            key = f"{task} ({name})"
            vs = med[key.replace("(numpy)", "(rust)")] if name == "numpy" and "rust" in backends else None
            print(_row(key, times[key], base, vs))
    if "rust" in backends:
        lo = {k: float(np.min(v)) for k, v in times.items()}
        ratio = lambda d, k: d[f"{k} (rust)"] / d["2D curvature (rust)"]  # noqa: E731
        print("  aim (rust): 3D kappa and tau within 2x of the 2D curvature: "
              f"fs.torsion alone (kappa computed with it) {ratio(med, '3D torsion'):.2f}x "
              f"(minima {ratio(lo, '3D torsion'):.2f}x), two calls {ratio(med, '3D kappa and tau (two calls)'):.2f}x "
              f"(minima {ratio(lo, '3D kappa and tau (two calls)'):.2f}x)")


def bench_profile(samples: int, rounds: int) -> None:
    rng = np.random.default_rng(20261224)
    c3 = fs.BSpline.uniform(np.cumsum(rng.normal(size=(25, 3)), axis=0))
    backends = ["rust", "numpy"] if _backend.core is not None else ["numpy"]
    contenders = {}
    for name in backends:
        copy = _fresh(c3)
        contenders[f"fs.space_profile ({name})"] = on(name, lambda copy=copy: fs.space_profile(copy, samples))
        contenders[f"fs.profile ({name})"] = on(name, lambda copy=copy: fs.profile(copy, samples))
    if len(backends) == 2:
        pr, pn = contenders["fs.space_profile (rust)"](), contenders["fs.space_profile (numpy)"]()
        for f in ("kappa", "kappa2_tau"):
            _agree(getattr(pr, f), getattr(pn, f), f"space_profile.{f}")
    times = {k: np.asarray(v) for k, v in interleaved(contenders, rounds, clock=time.process_time).items()}
    med = {k: float(np.median(v)) for k, v in times.items()}
    base = med[f"fs.profile ({backends[0]})"]
    print(f"\nprofiles of the space curve at {samples} stations, {rounds} rounds (CPU ms; /profile = over fs.profile "
          f"on {backends[0]})")
    print(_header("/profile"))
    for key in contenders:
        vs = med[key.replace("(numpy)", "(rust)")] if key.endswith("(numpy)") and "rust" in backends else None
        print(_row(key, times[key], base, vs))


def bench_fair(rounds: int, points: int = 40, max_iterations: int | None = None) -> None:
    """``fs.fair`` of a wobbly helix toward ``targets.helix`` against the planar ``fs.fair`` of
    a wobbly arc toward ``targets.arc`` (the same number of points and the same radius);
    ``max_iterations`` caps both (the smoke test's quick run)."""
    if not hasattr(fairspline.targets, "helix"):
        print("\n3D fairing not available (fairspline.targets.helix is missing): bench_fair skipped")
        return
    from fairspline import targets

    radius, rise = 2.0, 0.5  # the helix (r cos u, r sin u, rise u): pitch 2 pi rise per turn
    u = np.linspace(0.0, 3 * np.pi, points)
    wobble = 0.02 * np.sin(7 * u)
    c2 = fs.interpolate(np.c_[(radius + wobble) * np.cos(u), (radius + wobble) * np.sin(u)]).curve
    c3 = fs.interpolate(np.c_[(radius + wobble) * np.cos(u), (radius + wobble) * np.sin(u), rise * u]).curve
    t2, t3 = targets.arc(radius), targets.helix(radius, 2 * np.pi * rise)
    cap = {} if max_iterations is None else {"max_iterations": max_iterations}
    contenders = {"fair 2D toward targets.arc": lambda: fs.fair(c2, t2, **cap),
                  "fair 3D toward targets.helix": lambda: fs.fair(c3, t3, **cap)}
    results: dict = {}
    times = {k: np.asarray(v) for k, v in interleaved(contenders, rounds, clock=time.process_time, results=results).items()}
    med = {k: float(np.median(v)) for k, v in times.items()}
    base = med["fair 2D toward targets.arc"]
    capped = "" if max_iterations is None else f", at most {max_iterations} iterations"
    print(f"\nfs.fair of {points}-point interpolants ({_backend.NAME}{capped}), {rounds} rounds (CPU ms; /2D = over the planar fair)")
    print(_header())
    for key in contenders:
        r = results[key]
        print(_row(key, times[key], base, None) + f"  iterations {r.iterations}, status {r.status}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default="1e6")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--profile-samples", type=int, default=100001)
    ap.add_argument("--quick", action="store_true", help="tiny sizes, one round (the smoke test)")
    args = ap.parse_args()
    m, rounds, samples = int(float(args.size)), args.rounds, args.profile_samples
    if args.quick:
        m, rounds, samples = 2000, 1, 201
    print(f"fairspline backend: {_backend.backend()}")
    if _backend.core is None:
        print("note: the compiled core is not built; the rust rows are skipped")
    bench_kernels(m, rounds)
    bench_profile(samples, rounds)
    bench_fair(rounds, *((8, 2) if args.quick else (40, None)))
    print(f"\nratios are of medians; load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
