#!/usr/bin/env python3
"""Attack the command line with mutated files: every bad file must be exit 2 and one line.

For each of nine input formats (curve JSON, points JSON, CSV, airfoil .dat, .txt, DXF points,
STEP, IGES, 3dm) a good seed file is written by fairspline itself, then ``--mutants`` mutants
are derived from it (truncations, byte flips, insertions, deleted and duplicated lines, huge
numbers) with a fixed seed.  Each mutant is read by ``fairspline import`` (curves) or
``fairspline interpolate`` (points) in a fresh process with a 30 s limit, writing into an
empty directory.  Counted per format: exit 0 (the mutant is still a valid file), exit 2 with
one line on stderr, segfaults (negative exit status), hangs (over the limit), tracebacks,
and files written or left behind after a failure.

    python scripts/attack_cli.py --mutants 300 --jobs 2 --keep crashes/

Mutants that crashed or hung (there must be none) are copied to ``--keep``; with
``--keep-cad`` the mutants that crash or hang the CAD libraries when read in-process (found by
a second, unprotected read) are kept too, for uploading to a running server.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

FORMATS = {
    # name: (suffix, kind)
    "curve.json": (".json", "curve"),
    "points.json": (".json", "points"),
    "csv": (".csv", "points"),
    "dat": (".dat", "points"),
    "txt": (".txt", "points"),
    "dxf": (".dxf", "points"),
    "step": (".step", "curve"),
    "iges": (".iges", "curve"),
    "3dm": (".3dm", "curve"),
}
LIMIT = 30.0


def seeds(root: Path) -> dict[str, bytes]:
    import fairspline as fs
    from fairspline.io import PointSet, write_curve
    from fairspline.io.json_ import write_points_json

    x = np.linspace(0, 10, 12)
    pts = np.c_[x, np.sin(x)]
    curve = fs.interpolate(pts).curve
    out: dict[str, bytes] = {}
    for name, (suffix, _) in FORMATS.items():
        p = root / f"seed-{name.replace('.', '-')}{suffix}"
        if name == "points.json":
            write_points_json(PointSet(pts), p)
        elif name == "csv":
            p.write_text("x,y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in pts))
        elif name == "dat":
            p.write_text("SEED AIRFOIL\n" + "".join(f" {a:.6f} {b:.6f}\n" for a, b in pts))
        elif name == "txt":
            p.write_text("".join(f"{float(a)!r} {float(b)!r}\n" for a, b in pts))
        elif name == "dxf":
            import ezdxf

            doc = ezdxf.new("R2010")
            msp = doc.modelspace()
            for a, b in pts:
                msp.add_point((a, b, 0.0))
            doc.saveas(p)
        else:
            write_curve(curve, p)
        out[name] = p.read_bytes()
    return out


def mutate(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.choice(["truncate", "flip", "insert", "delete", "dup", "number", "lines", "zero"])
        if not b:
            b = bytearray(b"\x00")
        i = rng.randrange(len(b))
        if op == "truncate":
            b = b[: rng.randrange(len(b) + 1)]
        elif op == "flip":
            for _ in range(rng.randint(1, 16)):
                j = rng.randrange(len(b))
                b[j] = rng.randrange(256)
        elif op == "insert":
            b[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 64)))
        elif op == "delete":
            del b[i : i + rng.randint(1, 256)]
        elif op == "dup":
            j = rng.randrange(len(b))
            chunk = b[min(i, j) : max(i, j)][:4096]
            b[i:i] = chunk * rng.randint(1, 8)
        elif op == "number":
            b[i:i] = rng.choice([b"1e308", b"-1e308", b"1e-320", b"nan", b"inf", b"999999999999", b"-0", b"0.0"])
        elif op == "lines":
            lines = bytes(b).split(b"\n")
            k = rng.randrange(len(lines))
            lines.insert(rng.randrange(len(lines) + 1), lines[k])
            if len(lines) > 2:
                del lines[rng.randrange(len(lines))]
            b = bytearray(b"\n".join(lines))
        else:  # zero a run of bytes
            b[i : i + rng.randint(1, 128)] = bytes(min(128, len(b) - i))
    return bytes(b)


def command(kind: str, path: Path, out: Path) -> list[str]:
    sub = "import" if kind == "curve" else "interpolate"
    return [sys.executable, "-m", "fairspline", sub, str(path), "-o", str(out)]


def attack_one(args: tuple[str, int, bytes, Path]) -> dict:
    name, i, data, keep = args
    suffix, kind = FORMATS[name]
    with tempfile.TemporaryDirectory(prefix="fs-attack-") as tmp:
        d = Path(tmp)
        src = d / "in" / f"m{i}{suffix}"
        src.parent.mkdir()
        src.write_bytes(data)
        outdir = d / "out"
        outdir.mkdir()
        out = outdir / "result.json"
        start = time.monotonic()
        try:
            r = subprocess.run(command(kind, src, out), capture_output=True, timeout=LIMIT)
            code, err, hung = r.returncode, r.stderr.decode("utf-8", "replace"), False
        except subprocess.TimeoutExpired:
            code, err, hung = None, "", True
        elapsed = time.monotonic() - start
        left = sorted(os.listdir(outdir))
        res = {"format": name, "i": i, "code": code, "hung": hung, "elapsed": elapsed, "stderr": err.strip(), "left": left}
        bad = hung or (code is not None and code < 0) or "Traceback" in err or code not in (0, 2) \
            or (code == 2 and (len(err.strip().splitlines()) != 1 or left)) or (code == 0 and left != ["result.json"])
        res["bad"] = bool(bad)
        if keep is not None and (bad or "reader crashed" in err or "ran out of" in err):
            keep.mkdir(parents=True, exist_ok=True)
            shutil.copy(src, keep / f"{name.replace('.', '-')}-{i}{suffix}")
        return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mutants", type=int, default=300)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=12)
    ap.add_argument("--formats", nargs="*", default=list(FORMATS))
    ap.add_argument("--keep", type=Path, default=None, help="copy failing mutants here")
    ap.add_argument("--mutants-dir", type=Path, default=None, help="also save every CAD mutant here")
    ap.add_argument("--json", type=Path, default=None, help="write every result here")
    ap.add_argument("--resume", action="store_true",
                    help="keep the results already in the --json file's .jsonl log and run only the rest")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        good = seeds(Path(tmp))
    rng = random.Random(a.seed)
    work = []
    # round robin over the formats: a run stopped early still covers every format evenly
    for i in range(a.mutants):
        for name in a.formats:
            data = mutate(good[name], rng)
            if a.mutants_dir is not None and name in ("step", "iges", "3dm"):
                a.mutants_dir.mkdir(parents=True, exist_ok=True)
                (a.mutants_dir / f"{name}-{i}{FORMATS[name][0]}").write_bytes(data)
            work.append((name, i, data, a.keep))
    results = []
    if a.resume and a.json is not None and a.json.with_suffix(".jsonl").exists():
        # the mutants are drawn in the same order from the same seed: skip the ones run already
        done = {}
        for line in a.json.with_suffix(".jsonl").read_text().splitlines():
            try:
                r = json.loads(line)
            except ValueError:  # the last line of a run that was stopped
                continue
            done[(r["format"], r["i"])] = r
        results = [done[(name, i)] for name, i, _, _ in work if (name, i) in done]
        work = [w for w in work if (w[0], w[1]) not in done]
        print(f"resuming: {len(results)} results kept, {len(work)} to run", flush=True)
    start = time.monotonic()
    log = open(a.json.with_suffix(".jsonl"), "a" if a.resume else "w") if a.json else None  # noqa: SIM115 - closed below
    with ThreadPoolExecutor(a.jobs) as pool:
        for r in pool.map(attack_one, work):
            results.append(r)
            if log is not None:
                log.write(json.dumps(r) + "\n")
                log.flush()
    if log is not None:
        log.close()
    wall = time.monotonic() - start
    print(f"{'format':12} {'mutants':>7} {'exit0':>6} {'exit2':>6} {'segv':>5} {'hang':>5} {'trace':>6} {'bad':>4} {'max s':>6}")
    total_bad = 0
    for name in a.formats:
        rs = [r for r in results if r["format"] == name]
        segv = sum(1 for r in rs if r["code"] is not None and r["code"] < 0)
        row = (name, len(rs), sum(r["code"] == 0 for r in rs), sum(r["code"] == 2 for r in rs), segv,
               sum(r["hung"] for r in rs), sum("Traceback" in r["stderr"] for r in rs), sum(r["bad"] for r in rs),
               max(r["elapsed"] for r in rs))
        total_bad += row[7]
        print(f"{row[0]:12} {row[1]:7} {row[2]:6} {row[3]:6} {row[4]:5} {row[5]:5} {row[6]:6} {row[7]:4} {row[8]:6.1f}")
    crashed = sum("reader crashed" in r["stderr"] for r in results)
    timed = sum("ran out of" in r["stderr"] for r in results)
    longest = max(len(r["stderr"]) for r in results)
    print(f"{len(results)} runs in {wall:.0f} s; isolated reader crashes caught: {crashed}, out of time/memory: {timed}; "
          f"longest stderr line {longest} characters")
    for r in results:
        if r["bad"]:
            print("BAD", r)
    if a.json:
        a.json.write_text(json.dumps(results, indent=1))
    return 1 if total_bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
