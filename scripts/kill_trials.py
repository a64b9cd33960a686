#!/usr/bin/env python3
"""kill -9 a writing ``fairspline`` at random moments: no partial target, no leftover temp file.

    python scripts/kill_trials.py --trials 20

Each trial starts ``fairspline export BIG.json -o out.<fmt> --force`` (a curve of
``--points`` control points, so the write window is long), sends SIGKILL after a random
delay, and checks that ``out.<fmt>`` is either absent or a complete file (it reads back), and
that after the next, uninterrupted run no temporary file is left in the directory.
"""

from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--points", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    import fairspline as fs
    from fairspline.io import read_curve
    from fairspline.io.json_ import write_curve_json

    rng = random.Random(a.seed)
    bad = 0
    with tempfile.TemporaryDirectory(prefix="fs-kill-") as tmp:
        d = Path(tmp)
        x = np.linspace(0, 1000, a.points)
        big = d / "big.json"
        write_curve_json(fs.BSpline.uniform(np.c_[x, np.sin(x)]), big)
        for trial in range(a.trials):
            fmt = ["json", "step", "dxf", "3dm"][trial % 4]
            out = d / f"out.{fmt}"
            cmd = [sys.executable, "-m", "fairspline", "export", str(big), "-o", str(out), "--force", "-q"]
            p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            delay = rng.uniform(0.5, 4.0)
            time.sleep(delay)
            p.send_signal(signal.SIGKILL)
            p.wait()
            leftovers = sorted(n for n in os.listdir(d) if n.startswith("."))
            complete = None
            if out.exists():
                try:
                    read_curve(out, isolated=False)
                    complete = True
                except Exception:  # noqa: BLE001 - any failure is a partial target
                    complete = False
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            after = sorted(n for n in os.listdir(d) if n.startswith("."))
            ok = complete is not False and not after
            bad += not ok
            print(f"trial {trial + 1:2}: {fmt:4} killed after {delay:.2f} s; target "
                  f"{'absent' if complete is None else 'complete' if complete else 'PARTIAL'}; temp files after the kill "
                  f"{len(leftovers)}, after the next run {len(after)}" + ("" if ok else "  FAIL"))
            out.unlink(missing_ok=True)
    print(f"{a.trials} trials, {bad} failures")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
