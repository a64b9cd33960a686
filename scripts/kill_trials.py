#!/usr/bin/env python3
"""kill -9 a writing ``fairspline`` inside its write window: no partial target, no leftover temp file.

    python scripts/kill_trials.py --trials 20

Each trial runs ``fairspline export BIG.json -o out.<fmt> --force`` (a curve of ``--points``
control points, so the write takes a while) over a complete ``out.<fmt>`` written before.
The directory is watched (every 0.5 ms) for the writer's temporary file
``.out.<fmt>.fairspline-<pid>-*``: the write window is the time that file exists.  Once it
has appeared, the writer is killed (SIGKILL) after a random fraction of the window measured
for that format in a calibration run.  A trial counts as *landed* only when the temporary
file is still there after the kill (the process is dead, so it existed at the moment of the
kill, before the rename); missed attempts are repeated, up to ``--attempts`` in all.

Checked for every landed trial: the target is byte-identical to the complete file written
before (never partial, never missing), and after the next, uninterrupted run no temporary
file is left in the directory.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import random
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

FORMATS = ("json", "step", "dxf", "3dm")


def temporaries(d: Path, target: str, pid: int | None = None) -> list[str]:
    """Names of the writer's temporary files for ``target`` (of process ``pid`` when given)."""
    pattern = re.compile(re.escape(f".{target}.fairspline-") + (str(pid) if pid else r"\d+") + "-")
    return sorted(n for n in os.listdir(d) if pattern.match(n))


def digest(p: Path) -> str:
    return hashlib.sha256(p.read_bytes()).hexdigest()


def run_watched(cmd: list[str], d: Path, target: str, kill_after: float | None) -> tuple[float | None, list[str]]:
    """Start ``cmd``; when its temporary file appears wait ``kill_after`` s and SIGKILL it.

    Returns (the time the temporary file was seen to exist, its names after the process
    ended).  With ``kill_after=None`` the process runs to its end and the first value is how
    long the temporary file existed (the write window).
    """
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    seen = None
    while p.poll() is None:
        if temporaries(d, target, p.pid):
            seen = time.perf_counter()
            break
        time.sleep(0.0005)
    if seen is not None and kill_after is not None:
        time.sleep(kill_after)
        p.send_signal(signal.SIGKILL)
        p.wait()
        return time.perf_counter() - seen, temporaries(d, target, p.pid)
    if seen is not None:
        while p.poll() is None and temporaries(d, target, p.pid):
            time.sleep(0.0005)
        window = time.perf_counter() - seen
        p.wait()
        return window, temporaries(d, target, p.pid)
    p.wait()
    return None, temporaries(d, target, p.pid)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--trials", type=int, default=20, help="landed kills wanted")
    ap.add_argument("--attempts", type=int, default=80, help="kills tried at most")
    ap.add_argument("--points", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=3)
    a = ap.parse_args()
    import fairspline as fs
    from fairspline.io import read_curve
    from fairspline.io.json_ import write_curve_json

    rng = random.Random(a.seed)
    bad = landed = attempts = 0
    with tempfile.TemporaryDirectory(prefix="fs-kill-") as tmp:
        d = Path(tmp)
        x = np.linspace(0, 1000, a.points)
        big = d / "big.json"
        write_curve_json(fs.BSpline.uniform(np.c_[x, np.sin(x)]), big)

        def cmd(fmt: str) -> list[str]:
            return [sys.executable, "-m", "fairspline", "export", str(big), "-o", str(d / f"out.{fmt}"), "--force", "-q"]

        windows = {}
        for fmt in FORMATS:  # calibration: a complete target, and how long its write window is
            window, left = run_watched(cmd(fmt), d, f"out.{fmt}", None)
            read_curve(d / f"out.{fmt}", isolated=False)
            windows[fmt] = window
            print(f"calibration {fmt:4}: write window {'not seen' if window is None else f'{window * 1000:.1f} ms'}, "
                  f"{(d / f'out.{fmt}').stat().st_size / 1e6:.1f} MB, temporary files left {len(left)}")
        while landed < a.trials and attempts < a.attempts:
            fmt = FORMATS[attempts % len(FORMATS)]
            attempts += 1
            out = d / f"out.{fmt}"
            before = digest(out)
            window = windows[fmt] or 0.0
            delay = rng.uniform(0.0, 0.8) * window
            elapsed, left = run_watched(cmd(fmt), d, out.name, delay)
            if elapsed is None or not left:
                print(f"attempt {attempts:2}: {fmt:4} missed the window (the write had ended)")
                continue
            landed += 1
            partial = os.path.getsize(d / left[0])
            intact = out.exists() and digest(out) == before
            subprocess.run(cmd(fmt), check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            after = temporaries(d, out.name)
            read_curve(out, isolated=False)
            ok = intact and not after
            bad += not ok
            print(f"trial {landed:2}: {fmt:4} killed {elapsed * 1000:6.1f} ms after its temporary file appeared (calibrated window {window * 1000:.0f} ms); "
                  f"temporary file at the kill: {len(left)} ({partial / 1e6:.2f} of {out.stat().st_size / 1e6:.2f} MB); target "
                  f"{'unchanged' if intact else 'PARTIAL OR CHANGED'}; temporary files after the next run {len(after)}"
                  + ("" if ok else "  FAIL"))
    print(f"{landed} kills landed inside the write window in {attempts} attempts, {bad} failures")
    return 1 if bad or landed < a.trials else 0


if __name__ == "__main__":
    raise SystemExit(main())
