"""Fingerprints of fairspline's results, to show that a restructuring changed no result.

    python scripts/fingerprint.py OUT.pkl             # every result, bytes and all, into OUT.pkl
    python scripts/fingerprint.py --compare A.pkl B.pkl

Run it on the commit before a change and on the change itself, on the same machine and the same
environment, then compare: a refactoring that moves code must give the identical bytes (the
same arithmetic in the same order).  Across machines or library versions the bytes may differ
in the last digit; that is not what this is for.

The cases: interpolation (three parametrizations, 2D and 3D, gradients, fit, closed), evaluation
to the third derivative, curvature, radius, arc length, profile and analysis; fairing toward
targets (polynomial fits, smoothed, arc) with G0, G1 and G2 ends and a tolerance; automatic
fairing on synthetic curves and on the bundled corpus sample (airfoils, glyph runs, noisy
curves).  Each result is kept as (dtype, shape, bytes), or its repr where it is not an array.
"""

from __future__ import annotations

import argparse
import hashlib
import pickle
import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def collect() -> dict:
    import fairspline as fs
    from fairspline import _backend, targets

    out: dict = {"backend": _backend.NAME}

    def put(key, v):
        if isinstance(v, (list, tuple)):
            for i, x in enumerate(v):
                put(f"{key}[{i}]", x)
            return
        if hasattr(v, "knots") and hasattr(v, "control_points"):
            put(key + ".knots", v.knots)
            put(key + ".cp", v.control_points)
            return
        a = np.asarray(v)
        out[key] = repr(v) if a.dtype == object or a.dtype.kind in "US" else (a.dtype.str, a.shape, a.tobytes())

    def tr(key, f):
        try:
            put(key, f())
        except Exception as exc:  # noqa: BLE001 - a refusal is a result too
            out[key + ".err"] = f"{type(exc).__name__}: {exc}"

    rng = np.random.default_rng(3)
    a = np.linspace(0.0, 4.0, 12)
    th = np.linspace(0, 3, 40)
    x = np.cumsum(rng.uniform(0.2, 1.5, 300))
    sets = {
        "spiral": np.c_[10 * np.exp(0.25 * a) * np.cos(a), 10 * np.exp(0.25 * a) * np.sin(a)] + rng.normal(0, 0.05, (12, 2)),
        "helix3d": np.c_[np.cos(th), np.sin(th), 0.3 * th] + rng.normal(0, 0.01, (40, 3)),
        "wave": np.c_[x, np.sin(x / 3) + rng.normal(0, 0.02, 300)],
    }
    for name, pts in sets.items():
        for param in ("chord", "centripetal", "uniform"):
            try:
                c = fs.interpolate(pts, parametrization=param).curve
            except Exception as exc:  # noqa: BLE001
                out[f"{name}.{param}.err"] = repr(exc)
                continue
            put(f"{name}.{param}.curve", c)
            t = np.linspace(*c.domain, 1001)
            for nu in range(4):
                put(f"{name}.{param}.ev{nu}", c.evaluate(t, nu))
            tr(f"{name}.{param}.kappa", lambda: fs.curvature(c, t))
            tr(f"{name}.{param}.rho", lambda: fs.radius_of_curvature(c, t, limit=1e6))
            tr(f"{name}.{param}.perimeter", lambda: fs.ArcLength(c).total)
            tr(f"{name}.{param}.profile", lambda: [getattr(fs.profile(c, 200), k) for k in ("t", "s", "points", "kappa")])
            tr(f"{name}.{param}.analyze", lambda: repr(fs.analyze(c)))
    p = sets["spiral"]
    tr("spiral.gradients", lambda: fs.interpolate(p, gradients={0: [1.0, 0.0], len(p) - 1: [0.0, 1.0]}).curve)
    tr("spiral.fit", lambda: fs.fit(p, np.gradient(p, axis=0)).curve)
    ring = np.linspace(0, 2 * np.pi, 17)[:-1]
    tr("closed", lambda: fs.interpolate(np.c_[2 * np.cos(ring), np.sin(ring)], closed=True).curve)

    def fair(key, *args, **kw):
        def run():
            f = fs.fair(*args, **kw)
            return [f.curve, repr((f.status, f.iterations, f.rms_relative_error, f.max_deviation))]

        tr(key, run)

    for name in ("spiral", "wave"):
        c = fs.interpolate(sets[name]).curve
        for ends in ("G0", "G1", "G2"):
            for deg in (1, 2):
                fair(f"fair.{name}.{ends}.poly{deg}", c, targets.polynomial_fit(c, deg), ends=ends)
        fair(f"fair.{name}.smoothed", c, targets.smoothed(c, space="curvature"))
        fair(f"fair.{name}.tolerance", c, targets.polynomial_fit(c, 1), tolerance=0.05 * c.size())
        fair(f"auto.{name}", c, tolerance=0.3)
    c = fs.interpolate(sets["spiral"]).curve
    tr("fair.spiral.arc", lambda: fs.fair(c, targets.arc(20.0), ends="G1").curve)

    sys.path.insert(0, str(ROOT / "bench"))
    import corpus

    for case in corpus.load(sample=True):
        def run(case=case):
            c = fs.interpolate(case.points, closed=case.closed, parametrization="chord").curve
            f = fs.fair(c, tolerance=0.005 * case.size)
            return [c, f.curve, repr((f.status, f.max_deviation, f.extrema_before, f.extrema_after))]

        tr(f"corpus.{case.id}", run)
    return out


def digest(out: dict) -> str:
    return hashlib.sha256(pickle.dumps(sorted(out.items()))).hexdigest()[:16]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out", nargs="?", help="write the fingerprints to this pickle")
    ap.add_argument("--compare", nargs=2, metavar=("A", "B"), help="compare two fingerprint files")
    args = ap.parse_args(argv)
    if args.compare:
        a, b = (pickle.loads(Path(f).read_bytes()) for f in args.compare)
        keys = sorted(set(a) | set(b))
        diff = [k for k in keys if a.get(k) != b.get(k)]
        for k in diff[:40]:
            print(f"differs: {k}")
        print(f"{len(keys)} results, {len(diff)} differ ({digest(a)} / {digest(b)})")
        return 1 if diff else 0
    if not args.out:
        ap.error("give OUT.pkl or --compare A B")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        out = collect()
    Path(args.out).write_bytes(pickle.dumps(out))
    errors = sum(k.endswith(".err") for k in out)
    print(f"{len(out)} results ({errors} refusals), backend {out['backend']}, digest {digest(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
