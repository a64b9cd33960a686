#!/usr/bin/env python3
"""Hunt for CAD files that hang or crash the native readers (openNURBS, OpenCASCADE).

    python scripts/attack_hunt.py --format 3dm --mutants 20000 --keep hostile/

Mutants of a good file written by fairspline (the mutations of ``scripts/attack_cli.py``,
plus overwritten 32- and 64-bit integers: chunk lengths and counts) are read by the format's
reader *unprotected*, each in a child forked from a parent that has imported the CAD library
already (milliseconds per mutant instead of an interpreter start).  The child has an address
space of ``--memory`` MB and ``--limit`` seconds; one that is killed by a signal, runs out of
memory or is still running at the limit is a candidate.  Each candidate is then read the way
``fairspline`` reads untrusted files (:func:`fairspline.io.read_curve`, the isolated reader
with its 30 s / 2 GiB limits) to confirm it is refused as "could not be read: the reader
crashed / ran out of time / ran out of memory", and copied to ``--keep`` (for
``scripts/attack_server.py --uploads``).
"""

from __future__ import annotations

import argparse
import os
import random
import resource
import signal
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from attack_cli import FORMATS, mutate, seeds  # noqa: E402 - the same mutations and seeds

SUFFIX = {"3dm": "3dm", "step": "step", "iges": "iges"}


def mutate_ints(data: bytes, rng: random.Random) -> bytes:
    """Overwrite a few 32- or 64-bit little-endian integers (chunk lengths, counts) with hostile values."""
    b = bytearray(data)
    for _ in range(rng.randint(1, 3)):
        width = rng.choice([4, 8])
        if len(b) <= width:
            break
        i = rng.randrange(len(b) - width)
        value = rng.choice([0, 1, 2**31 - 1, 2**31, 2**32 - 1, 2**63 - 1, 2**64 - 1, rng.randrange(2**width * 8)])
        b[i : i + width] = (value % 2 ** (8 * width)).to_bytes(width, "little")
    return bytes(b)


def probe(fmt: str, path: Path, limit: float, memory: int) -> tuple[str, float, int]:
    """Read ``path`` unprotected in a forked child: ("ok" | "error" | "signal N" | "memory" | "hang", s, max RSS kB)."""
    from fairspline.io._formats import format_module as _format_module  # noqa: PLC2701 - the readers themselves, unprotected

    module = _format_module(fmt)
    start = time.monotonic()
    pid = os.fork()
    if pid == 0:  # child
        os.setpgid(0, 0)
        resource.setrlimit(resource.RLIMIT_AS, (memory, memory))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        code = 0
        try:
            module.read(str(path))
        except MemoryError:
            code = 3
        except BaseException:  # noqa: BLE001 - a refusal is the good outcome
            code = 1
        os._exit(code)
    while True:
        done, status, usage = os.wait4(pid, os.WNOHANG)
        if done:
            break
        if time.monotonic() - start > limit:
            os.killpg(pid, signal.SIGKILL)
            _, status, usage = os.wait4(pid, 0)
            return "hang", time.monotonic() - start, usage.ru_maxrss
        time.sleep(0.002)
    elapsed = time.monotonic() - start
    if os.WIFSIGNALED(status):
        return f"signal {signal.Signals(os.WTERMSIG(status)).name}", elapsed, usage.ru_maxrss
    code = os.WEXITSTATUS(status)
    return {0: "ok", 1: "error", 3: "memory"}.get(code, f"exit {code}"), elapsed, usage.ru_maxrss


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--format", choices=sorted(SUFFIX), default="3dm")
    ap.add_argument("--mutants", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--limit", type=float, default=5.0, help="seconds before an unprotected read counts as a hang")
    ap.add_argument("--memory", type=int, default=2048, help="MB of address space of the unprotected read")
    ap.add_argument("--keep", type=Path, default=None)
    ap.add_argument("--stop-after", type=int, default=0, help="stop after this many confirmed hangs (0: never)")
    a = ap.parse_args()
    import fairspline.io as fio
    from fairspline.errors import FormatError

    fio.require("rhino3dm" if a.format == "3dm" else "OCP", a.format)
    __import__("rhino3dm" if a.format == "3dm" else "OCP.STEPControl")
    name = a.format
    with tempfile.TemporaryDirectory(prefix="fs-hunt-") as tmp:
        d = Path(tmp)
        good = seeds(d)[name]
        rng = random.Random(a.seed)
        counts: dict[str, int] = {}
        found = []
        hangs = 0
        start = time.monotonic()
        for i in range(a.mutants):
            data = mutate_ints(good, rng) if rng.random() < 0.5 else mutate(good, rng)
            path = d / f"m{i}{FORMATS[name][0]}"
            path.write_bytes(data)
            verdict, elapsed, rss = probe(a.format, path, a.limit, a.memory * 2**20)
            kind = verdict.split()[0]
            counts[kind] = counts.get(kind, 0) + 1
            if kind in ("hang", "signal", "memory"):
                t0 = time.monotonic()
                try:
                    fio.read_curve(path)
                    isolated = "read (no error)"
                except FormatError as exc:
                    isolated = str(exc).split(": ", 1)[-1]
                iso_time = time.monotonic() - t0
                print(f"mutant {i}: unprotected {verdict} after {elapsed:.1f} s, max RSS {rss / 1024:.0f} MB; "
                      f"isolated: {isolated!r} in {iso_time:.1f} s", flush=True)
                found.append((i, verdict))
                if a.keep is not None:
                    a.keep.mkdir(parents=True, exist_ok=True)
                    (a.keep / f"hunt-{name}-{kind}-{i}{FORMATS[name][0]}").write_bytes(data)
                hangs += kind == "hang"
                if a.stop_after and hangs >= a.stop_after:
                    break
            path.unlink()
        print(f"{i + 1} mutants in {time.monotonic() - start:.0f} s: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
