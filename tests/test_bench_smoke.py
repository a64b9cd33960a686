"""The benchmark scripts still run (tiny sizes; their numbers are read by people, not asserted)."""

import subprocess
import sys
from pathlib import Path

BENCH = Path(__file__).resolve().parent.parent / "bench"


def _run(*args: str) -> str:
    out = subprocess.run([sys.executable, *args], capture_output=True, text=True, timeout=120, cwd=BENCH)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_bench_eval_prints_the_ratio_table():
    out = _run("bench_eval.py", "2000")
    assert "evaluate nu=0" in out and "curvature" in out and "ratio" in out


def test_bench_fit_prints_the_ratio_table():
    out = _run("bench_fit.py", "--sizes", "1000")
    assert "scipy/fs" in out and "1000" in out


def test_bench_core_prints_the_side_by_side_table():
    out = _run("bench_core.py", "--sizes", "2000", "--rounds", "1")
    assert "evaluate at 2e+03" in out and "curvature at 2e+03" in out and "fs.profile" in out
    assert "numba" in out  # the limit row, or the note that it is skipped


def test_bench_beziers_prints_the_methods_and_approximate():
    # the kurbo reference is plain Python (about 25 s even on --quick): the bench runs it, the smoke test not
    out = _run("bench_beziers.py", "--quick", "--approximate", "--no-kurbo")
    assert "to_beziers" in out and "certified" in out and "/to_bez" in out and "kurbo-opt" not in out
    assert "uni/approx" in out


def test_bench_autofair_runs_the_space_curves():
    out = _run("bench_autofair.py", "--space", "--limit", "1")
    assert "space curves, fs.fair(curve, tolerance=δ" in out and "helix-n0.001-s11" in out
    assert "1/1 handled, 1 within δ" in out


def test_bench_space_prints_the_ratios():
    out = _run("bench_space.py", "--quick")
    assert "3D torsion" in out and "2D curvature" in out and "/2D" in out and "fs.space_profile" in out
    assert "3D fairing not available" in out or "fair 3D toward targets.helix" in out
