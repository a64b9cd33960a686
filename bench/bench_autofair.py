"""Measure a fairing path over the corpus (airfoils, glyph runs, noisy curves with truth).

    python bench/bench_autofair.py [--path baseline|default|auto] [--limit N] [--json OUT] [--sample] [--progress]

For every case the tolerance is δ = 0.5 % of the given points' bounding-box diagonal.  A *path*
is ``path(points, *, tolerance, closed) -> (curve_before, curve_after)``: the curve it starts
from (the plain interpolant) and the one it returns; an exception is a refusal.

Printed per kind:

- handled: the share of cases without a refusal;
- dev ≤ δ: cases whose deviation is within δ, where the deviation is the larger of the
  Hausdorff distance before ↔ after and the distance from the given points to the result,
  both measured independently of the solver (``corpus.closest_distances``), and the worst
  deviation / δ;
- curvature extrema and inflections before → after (``fairspline.analyze``): medians, the
  share of cases with extrema halved or better, the median ratio after / before, and the
  count of cases with more inflections after than before;
- noisy curves: rms curvature error against the truth at 201 equal normalized arc-length
  stations, times the truth's length (dimensionless), for the interpolant and the result;
- noisy curves: the mean signed offset of the result from the truth (arc-length weighted,
  positive away from the truth's centres of curvature: negative is shrinkage), in units of the
  noise σ, and the perimeter's error against the truth's length, before and after;
- time per curve (the path call): median and worst.

``--space`` runs the space curves instead (``bench/space_cases.py``): the synthetic cases with
known truth (helix, conical spiral, log-aesthetic space curve, road alignment, each with noise
of 0.1 % of the size, seeds 11 and 12) and the real ones of tests/data/space (GPS tracks,
protein backbones), interpolated with chord parametrization and put through
``fs.fair(curve, tolerance=δ, ends="G0")`` (automatic fairing of a space curve).  Per case: rms relative kappa and tau errors against the truth over s_bar in
[0.05, 0.95] before and after, ∫τ² ds before and after (and the truth's), the deviation / δ, and the time.
Until the library fairs space curves automatically it prints that and stops.

Paths: ``default`` takes every library default (chord-length knots, a quadratic fit in the
space ``"auto"`` picks, ``fair`` with its default ends and the tolerance); ``baseline`` interpolates with chord parametrization, fits a cubic curvature target
(``targets.polynomial_fit(curve, 3, space="curvature")``) and fairs toward it with
``ends="G0", tolerance=δ``; ``auto`` calls ``fs.fair(curve, tolerance=δ, ends="G0")`` with no
target (automatic fairing).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import corpus  # noqa: E402
import space_cases  # noqa: E402

REL_TOLERANCE = 0.005
STATIONS = 201


def interpolant(points, closed):
    import fairspline as fs

    return fs.interpolate(points, parametrization="chord", closed=closed).curve


def baseline_path(points, *, tolerance, closed=False):
    import fairspline as fs
    from fairspline import targets

    before = interpolant(points, closed)
    target = targets.polynomial_fit(before, 3, space="curvature")
    return before, fs.fair(before, target, ends="G0", tolerance=tolerance).curve


def default_path(points, *, tolerance, closed=False):
    """Every library default: interpolate (chord-length knots), a quadratic fit (space "auto"), fair."""
    import warnings

    import fairspline as fs
    from fairspline import targets

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fs.errors.FairsplineWarning)  # uneven spacing: said, not refused
        before = fs.interpolate(points, closed=closed).curve
    target = targets.polynomial_fit(before, 2)
    return before, fs.fair(before, target, tolerance=tolerance, points=points).curve


def auto_path(points, *, tolerance, closed=False):
    import fairspline as fs

    before = interpolant(points, closed)
    return before, fs.fair(before, tolerance=tolerance, ends="G0", points=points).curve


PATHS = {"baseline": baseline_path, "default": default_path, "auto": auto_path}


def _kappa_at(curve, s_bar):
    from fairspline import profile

    pr = profile(curve, STATIONS)
    return np.interp(s_bar, pr.s_bar, pr.kappa)


def measure(case: corpus.Case, path, rel_tolerance: float = REL_TOLERANCE) -> dict:
    """One report row for ``case`` run through ``path``, δ = ``rel_tolerance`` x its size."""
    import fairspline as fs

    delta = rel_tolerance * case.size
    row = {"id": case.id, "kind": case.kind, "n_points": len(case.points), "closed": case.closed, "delta": delta}
    t0 = time.perf_counter()
    try:
        before, after = path(case.points, tolerance=delta, closed=case.closed)
    except Exception as exc:  # a refusal: recorded, the bench goes on
        row.update(refused=True, error=f"{type(exc).__name__}: {str(exc)[:200]}", time=time.perf_counter() - t0)
        return row
    row["time"] = time.perf_counter() - t0
    row["refused"] = False
    h = corpus.hausdorff(before, after)
    pd = corpus.points_to_curve(case.points, after)
    row.update(hausdorff=h, points_deviation=pd, deviation_over_delta=max(h, pd) / delta)
    row["within_tolerance"] = max(h, pd) <= delta * (1 + 1e-9)
    a, b = fs.analyze(before), fs.analyze(after)
    row.update(
        extrema_before=len(a.curvature_extrema_s),
        extrema_after=len(b.curvature_extrema_s),
        inflections_before=len(a.inflections_s),
        inflections_after=len(b.inflections_s),
        energy_before=a.curvature_variation_energy,
        energy_after=b.curvature_variation_energy,
    )
    if case.truth is not None:
        s = np.linspace(0.0, 1.0, STATIONS)
        k_true = corpus.truth_kappa(case.truth, s)
        L = case.truth["length"]
        row["kappa_rms_before"] = float(np.sqrt(np.mean((_kappa_at(before, s) - k_true) ** 2)) * L)
        row["kappa_rms_after"] = float(np.sqrt(np.mean((_kappa_at(after, s) - k_true) ** 2)) * L)
        sigma = case.meta.get("sigma")
        if sigma:  # shrinkage: the mean offset from the truth (outward positive), in noise sigmas
            row["offset_before"] = corpus.outward_offset(case.truth, before) / sigma
            row["offset_after"] = corpus.outward_offset(case.truth, after) / sigma
            row["perimeter_error_before"] = a.perimeter / L - 1.0
            row["perimeter_error_after"] = b.perimeter / L - 1.0
    return row


def _ratio(after: int, before: int) -> float:
    if before == 0:
        return 1.0 if after == 0 else float("inf")
    return after / before


def summarize(rows: list[dict]) -> list[dict]:
    """Per-kind summary (the printed table)."""
    out = []
    for kind in corpus.KINDS:
        rs = [r for r in rows if r["kind"] == kind]
        if not rs:
            continue
        ok = [r for r in rs if not r["refused"]]
        s = {"kind": kind, "cases": len(rs), "handled": len(ok) / len(rs)}
        times = np.array([r["time"] for r in rs])
        s["time_median"], s["time_worst"] = float(np.median(times)), float(times.max())
        if ok:
            s["within_tolerance"] = sum(r["within_tolerance"] for r in ok)
            s["worst_deviation_over_delta"] = max(r["deviation_over_delta"] for r in ok)
            s["extrema_before_median"] = float(np.median([r["extrema_before"] for r in ok]))
            s["extrema_after_median"] = float(np.median([r["extrema_after"] for r in ok]))
            s["inflections_before_median"] = float(np.median([r["inflections_before"] for r in ok]))
            s["inflections_after_median"] = float(np.median([r["inflections_after"] for r in ok]))
            s["extrema_halved"] = sum(2 * r["extrema_after"] <= r["extrema_before"] for r in ok) / len(ok)
            s["extrema_ratio_median"] = float(np.median([_ratio(r["extrema_after"], r["extrema_before"]) for r in ok]))
            s["new_inflections"] = sum(r["inflections_after"] > r["inflections_before"] for r in ok)
            if "kappa_rms_before" in ok[0]:
                kb = np.median([r["kappa_rms_before"] for r in ok])
                ka = np.median([r["kappa_rms_after"] for r in ok])
                s.update(kappa_rms_before_median=float(kb), kappa_rms_after_median=float(ka), kappa_rms_ratio=float(ka / kb))
            if "offset_before" in ok[0]:
                for key in ("offset_before", "offset_after", "perimeter_error_before", "perimeter_error_after"):
                    s[key + "_mean"] = float(np.mean([r[key] for r in ok if key in r]))
        out.append(s)
    return out


def format_table(summary: list[dict], path_name: str, rel_tolerance: float = REL_TOLERANCE) -> str:
    lines = [
        f"path {path_name}: δ = {rel_tolerance:.1%} of the bounding-box diagonal",
        f"{'kind':8} {'cases':>5} {'handled':>8} {'dev≤δ':>7} {'worst dev/δ':>11} {'extrema b→a':>12} {'halved':>7} "
        f"{'ratio':>6} {'inflect b→a':>12} {'new infl':>8} {'κ rms b→a (×L)':>18} {'κ ratio':>7} {'t med':>7} {'t worst':>8}",
    ]
    for s in summary:
        if "within_tolerance" in s:
            handled_n = round(s["handled"] * s["cases"])
            dev = f"{s['within_tolerance']}/{handled_n}"
            worst = f"{s['worst_deviation_over_delta']:.3f}"
            ext = f"{s['extrema_before_median']:g}→{s['extrema_after_median']:g}"
            infl = f"{s['inflections_before_median']:g}→{s['inflections_after_median']:g}"
            halved, ratio, new = f"{s['extrema_halved']:.0%}", f"{s['extrema_ratio_median']:.2f}", str(s["new_inflections"])
        else:
            dev = worst = ext = infl = halved = ratio = new = "-"
        if "kappa_rms_before_median" in s:
            krms = f"{s['kappa_rms_before_median']:.3g}→{s['kappa_rms_after_median']:.3g}"
            kr = f"{s['kappa_rms_ratio']:.2f}"
        else:
            krms = kr = "-"
        lines.append(
            f"{s['kind']:8} {s['cases']:>5} {s['handled']:>8.0%} {dev:>7} {worst:>11} {ext:>12} {halved:>7} {ratio:>6} "
            f"{infl:>12} {new:>8} {krms:>18} {kr:>7} {s['time_median']:>6.2f}s {s['time_worst']:>7.2f}s"
        )
    for s in summary:
        if "offset_before_mean" in s:
            lines.append(f"{s['kind']}: mean offset from the truth (outward +, in noise σ) {s['offset_before_mean']:+.3f} → "
                         f"{s['offset_after_mean']:+.3f}; perimeter error {s['perimeter_error_before_mean']:+.3%} → "
                         f"{s['perimeter_error_after_mean']:+.3%}")  # fmt: skip
    return "\n".join(lines)


# ----------------------------------------------------------------------------- space curves
SPACE_NOISE = 0.001
SPACE_SEEDS = (11, 12)
SPACE_UNAVAILABLE = "3D automatic fairing is unavailable: fs.fair(curve3d, tolerance=...) refuses space curves in this version"


def _torsion_energy(curve, samples: int = 401) -> float:
    """∫ τ² ds by the trapezoidal rule over the stations where τ is defined."""
    import fairspline as fs

    pr = fs.space_profile(curve, samples=samples)
    t2 = np.where(np.isfinite(pr.tau), pr.tau, 0.0) ** 2
    return float(np.sum(0.5 * (t2[1:] + t2[:-1]) * np.diff(pr.s)))


def space_cases_list(limit: int | None = None) -> list:
    cases: list = [c for seed in SPACE_SEEDS for c in space_cases.synthetic(SPACE_NOISE, seed)]
    cases += space_cases.load_real()
    return cases[:limit] if limit else cases


def measure_space(case, rel_tolerance: float = REL_TOLERANCE) -> dict:
    """One row for a space case through automatic fairing; raises when the library refuses 3D."""
    import fairspline as fs

    delta = rel_tolerance * case.size
    row = {"id": case.id, "kind": case.kind, "n_points": len(case.points), "delta": delta}
    before = interpolant(case.points, False)
    t0 = time.perf_counter()
    after = fs.fair(before, tolerance=delta, ends="G0", points=case.points).curve
    row["time"] = time.perf_counter() - t0
    h = corpus.hausdorff(before, after)
    pd = corpus.points_to_curve(case.points, after)
    row.update(deviation_over_delta=max(h, pd) / delta, within_tolerance=max(h, pd) <= delta * (1 + 1e-9))
    row.update(tau_energy_before=_torsion_energy(before), tau_energy_after=_torsion_energy(after))
    if hasattr(case, "errors"):
        eb, ea = case.errors(before), case.errors(after)
        row.update(kappa_rms_before=eb["kappa_rms"], kappa_rms_after=ea["kappa_rms"],
                   tau_rms_before=eb["tau_rms"], tau_rms_after=ea["tau_rms"])  # fmt: skip
        sb = np.linspace(0.0, 1.0, 2001)
        t2 = np.asarray(case.tau(sb), float) ** 2
        row["tau_energy_truth"] = float(np.sum(0.5 * (t2[1:] + t2[:-1]) * np.diff(sb)) * case.length)
    return row


def _refuses_space(exc: Exception) -> bool:
    import fairspline as fs

    return isinstance(exc, fs.errors.InvalidInputError) and "dimension" in str(exc)


def format_space_table(rows: list[dict], rel_tolerance: float = REL_TOLERANCE) -> str:
    lines = [
        f"space curves, fs.fair(curve, tolerance=δ, ends='G0'): δ = {rel_tolerance:.1%} of the bounding-box diagonal; "
        f"κ and τ errors rms relative over s̄ in {list(space_cases.WINDOW)}",
        f"{'case':36} {'pts':>4} {'dev/δ':>6} {'κ rms b→a':>17} {'τ rms b→a':>17} {'∫τ² ds b→a (truth)':>27} {'time':>7}",
    ]
    for r in rows:
        if "error" in r:
            lines.append(f"{r['id']:36} {r['n_points']:>4} refused: {r['error'][:100]}")
            continue
        k = f"{r['kappa_rms_before']:.3g}→{r['kappa_rms_after']:.3g}" if "kappa_rms_before" in r else "-"
        t = f"{r['tau_rms_before']:.3g}→{r['tau_rms_after']:.3g}" if "tau_rms_before" in r else "-"
        e = f"{r['tau_energy_before']:.3g}→{r['tau_energy_after']:.3g}"
        if "tau_energy_truth" in r:
            e += f" ({r['tau_energy_truth']:.3g})"
        lines.append(f"{r['id']:36} {r['n_points']:>4} {r['deviation_over_delta']:>6.3f} {k:>17} {t:>17} {e:>27} {r['time']:>6.2f}s")
    ok = [r for r in rows if "error" not in r]
    if ok:
        times = [r["time"] for r in ok]
        lines.append(f"{len(ok)}/{len(rows)} handled, {sum(r['within_tolerance'] for r in ok)} within δ, "
                     f"time median {np.median(times):.2f}s worst {max(times):.2f}s")  # fmt: skip
    return "\n".join(lines)


def run_space(args) -> int:
    rows = []
    cases = space_cases_list(args.limit)
    for i, case in enumerate(cases, start=1):
        try:
            rows.append(measure_space(case, args.relative_tolerance))
        except Exception as exc:
            if _refuses_space(exc):
                print(f"{SPACE_UNAVAILABLE} ({exc})")
                return 0
            rows.append({"id": case.id, "kind": case.kind, "n_points": len(case.points),
                         "error": f"{type(exc).__name__}: {str(exc)[:200]}"})  # fmt: skip
        if args.progress:
            print(f"[{i}/{len(cases)}] {case.id}", file=sys.stderr, flush=True)
    print(format_space_table(rows, args.relative_tolerance))
    if args.json:
        args.json.write_text(json.dumps({"path": "space-auto", "rows": rows}, indent=1, default=float) + "\n")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Measure a fairing path over the corpus.")
    ap.add_argument("--path", choices=sorted(PATHS), default="baseline")
    ap.add_argument("--limit", type=int, help="at most N cases per kind")
    ap.add_argument("--json", type=Path, help="write the per-case rows and the summary here")
    ap.add_argument("--sample", action="store_true", help="use the small sample in tests/data/corpus (no build)")
    ap.add_argument("--corpus", type=Path, help="corpus directory (default $FAIRSPLINE_CORPUS or ~/.cache/fairspline-corpus)")
    ap.add_argument("--progress", action="store_true", help="one line per case on stderr")
    ap.add_argument("--kind", choices=corpus.KINDS, help="only this kind of case")
    ap.add_argument("--relative-tolerance", type=float, default=REL_TOLERANCE,
                    help=f"δ as a fraction of each case's bounding-box diagonal (default {REL_TOLERANCE})")
    ap.add_argument("--space", action="store_true",
                    help="the space curves (bench/space_cases.py) through 3D automatic fairing, instead of the corpus")
    args = ap.parse_args(argv)
    if args.space:
        return run_space(args)
    cases = corpus.load(args.kind, limit=args.limit, sample=args.sample, directory=args.corpus)
    path = PATHS[args.path]
    rows = []
    for i, case in enumerate(cases, start=1):
        rows.append(measure(case, path, args.relative_tolerance))
        if args.progress:
            r = rows[-1]
            state = "refused" if r["refused"] else f"dev/δ {r['deviation_over_delta']:.3f}"
            print(f"[{i}/{len(cases)}] {case.id}: {state}, {r['time']:.2f}s", file=sys.stderr, flush=True)
    summary = summarize(rows)
    print(format_table(summary, args.path, args.relative_tolerance))
    refusals: dict[str, int] = {}
    for r in rows:
        if r["refused"]:
            key = r["error"][:80]
            refusals[key] = refusals.get(key, 0) + 1
    for msg, n in sorted(refusals.items(), key=lambda kv: -kv[1]):
        print(f"refused {n}x: {msg}")
    if args.json:
        args.json.write_text(json.dumps({"path": args.path, "summary": summary, "rows": rows}, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
