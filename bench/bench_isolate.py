"""The cost of reading STEP, IGES and 3dm files in a child process (fairspline.io._isolate).

For each format: a good curve file read in a fresh interpreter, in-process (the library
imported and the file read) versus isolated (the same, with the read in a child process
under time and memory limits).  Both include interpreter start-up, as the command line pays
it; the difference is the cost of isolation.

    python bench/bench_isolate.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    import fairspline as fs
    from fairspline.io import write_curve

    x = np.linspace(0, 10, 30)
    curve = fs.interpolate(np.c_[x, np.sin(x)]).curve
    with tempfile.TemporaryDirectory() as tmp:
        for suffix in (".step", ".iges", ".3dm"):
            path = write_curve(curve, Path(tmp) / f"c{suffix}")
            row = {}
            for isolated in (False, True):
                code = f"from fairspline.io import read_curve; read_curve({str(path)!r}, isolated={isolated})"
                times = []
                for _ in range(a.repeat):
                    start = time.perf_counter()
                    subprocess.run([sys.executable, "-c", code], check=True)
                    times.append(time.perf_counter() - start)
                row[isolated] = statistics.median(times)
            print(f"{suffix:6} in-process {row[False]:.3f} s, isolated {row[True]:.3f} s, "
                  f"added {row[True] - row[False]:+.3f} s (median of {a.repeat})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
