"""Natural-end interpolation: the Toeplitz steady-state Cholesky solve against general banded Cholesky.

A plain script (not a test).  ``fairspline._solve.natural_uniform`` solves the SPD pentadiagonal
system of Eqs. (11)–(14) with :func:`fairspline._solve.natural_solve_toeplitz` once it has 4096
or more unknowns, and with LAPACK ``dpbsv`` (``fairspline._banded.solveh``) below.  For
m = 1e3 ... 1e6 random-walk points this prints, side by side in one process, the best of several
runs of

* the bare solve: the Toeplitz path against ``_banded.solveh`` on the same right-hand side
  (their largest difference relative to the solution, which should be rounding), and
* the whole ``fairspline.interpolate(points)`` with either solve in place,

and the ratios ``banded / toeplitz`` (above 1: the Toeplitz path is faster).  The Toeplitz path
needs at least 2 * 64 + 4 unknowns; below that only the banded solve is timed.

Run:  .venv/bin/python bench/bench_banded.py [--sizes 1e3,1e4,1e5,1e6]
"""

from __future__ import annotations

import argparse

import numpy as np

import fairspline as fs
from _timing import best_of
from fairspline import _banded, _solve


def banded_solve(rhs: np.ndarray) -> np.ndarray:
    """The general path: LAPACK dpbsv on the matrix of Eqs. (11)–(14), rhs of shape (d, M)."""
    return _banded.solveh(_solve.natural_uniform_matrix(rhs.shape[1] + 2), rhs.T).T


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sizes", default="1e3,1e4,1e5,1e6")
    sizes = [int(float(s)) for s in ap.parse_args().sizes.split(",")]
    toeplitz = _solve.natural_solve_toeplitz
    print("natural-end interpolation: Toeplitz steady-state Cholesky vs banded Cholesky (dpbsv), best of runs")
    print(
        f"{'m':>9} {'solve toeplitz s':>17} {'solve banded s':>15} {'ratio':>6} {'max diff':>9} "
        f"{'interp toeplitz s':>18} {'interp banded s':>16} {'ratio':>6}"
    )
    rng = np.random.default_rng(0)
    for m in sizes:
        P = np.cumsum(rng.normal(size=(m, 2)), axis=0)
        rhs = np.ascontiguousarray(120.0 * P[1 : m - 1].T)
        repeat = 15 if m <= 10**5 else 5
        t_band = best_of(lambda: banded_solve(rhs), repeat)
        t_toep, diff = float("nan"), float("nan")
        if rhs.shape[1] >= 2 * 64 + 4:
            t_toep = best_of(lambda: toeplitz(rhs), repeat)
            ref = banded_solve(rhs)
            diff = float(np.abs(toeplitz(rhs) - ref).max() / np.abs(ref).max())
        t_int_toep = best_of(lambda: fs.interpolate(P, parametrization="uniform"), repeat)
        _solve.natural_solve_toeplitz = banded_solve  # natural_uniform looks the name up per call
        try:
            t_int_band = best_of(lambda: fs.interpolate(P, parametrization="uniform"), repeat)
        finally:
            _solve.natural_solve_toeplitz = toeplitz
        print(
            f"{m:>9d} {t_toep:>17.5f} {t_band:>15.5f} {t_band / t_toep:>6.2f} {diff:>9.1e} "
            f"{t_int_toep:>18.5f} {t_int_band:>16.5f} {t_int_band / t_int_toep:>6.2f}"
        )


if __name__ == "__main__":
    main()
