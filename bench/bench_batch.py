"""Batch throughput: curves per second for 1 and 2 local Dask workers against a serial loop,
the per-task overhead, and throughput against curves per task.

    python bench/bench_batch.py [--outlines N] [--workers 1,2] [--chunks 1,4,16,64] [--auto] [--json OUT]
    python bench/bench_batch.py --cad-curves N [--json OUT]

``--cad-curves N`` times only the reading of a batch's CAD sources instead: a STEP and a 3dm
file of N curves each, read as ``fairspline batch`` reads them -- all curves in one isolated
read (``fairspline.io.read_curves``) -- against the earlier loop of one isolated
``read_curve(path, index=i)`` per curve (interleaved, the best of REPEAT rounds each).

The input is N synthetic closed outlines (GeoJSON), 4 runs each between their corners: three
straight sides and a bowed side of 5 noisy points, so 4N curves of which N are faired (the
straight ones cost only their export, thumbnail and report row, like a glyph's straight runs).
By default each bowed side is faired with one iteration toward a smoothed target on 21
stations (cheap, so the overheads show); ``--auto`` fairs it automatically within 1e-3 of its
size instead (about a second per curve: the fairing dominates).

Printed:

Each figure is the best of REPEAT runs, and the load average is printed with it (on a shared
machine the figures move with the other load).

- serial: ``fairspline.batch.run(..., workers=0)``, one process, no Dask;
- local W: a LocalCluster of W worker processes (started once, not timed), default chunks;
- per-task overhead: empty tasks on one worker, round trip per task (submit to result);
- chunks: 2 workers (or the largest W), curves per second for each number of curves per task;
- worker memory: resident set of each worker after the runs.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import fairspline as fs
import fairspline.batch as fb
from fairspline.batch.pipeline import process_chunk


def houses(n: int, seed: int = 0) -> dict:
    rng = np.random.default_rng(seed)
    feats = []
    for i in range(n):
        w, h = 1.0 + 0.5 * rng.random(), 0.6 + 0.4 * rng.random()
        s = np.linspace(0, 1, 5)[1:-1]
        top = np.c_[(1 - s) * w, h + 0.04 * np.sin(np.pi * s) + rng.normal(0, 2e-3, 3)]
        ring = np.r_[[[0, 0]], [[w, 0]], [[w, h]], top, [[0, h]], [[0, 0]]] + [3 * i, 0]
        feats.append({"type": "Feature", "properties": {"name": f"h{i:05d}"},
                      "geometry": {"type": "Polygon", "coordinates": [ring.tolist()]}})  # fmt: skip
    return {"type": "FeatureCollection", "features": feats}


def options(auto: bool) -> fb.Options:
    # angle=10: the footprints are polygons given by their vertices only, which the corners the
    # data shows would not split (each would be one smooth closed run); the explicit turning-angle
    # test keeps the workload of 4N runs, N of them faired
    if auto:
        return fb.Options(angle=10.0)
    return fb.Options(tolerance=0.02, target={"kind": "smoothed", "window": 3, "samples": 21}, samples=21, max_iterations=1,
                      angle=10.0)


#: Each figure is the best of this many runs (the machine may be shared: the best is the least disturbed).
REPEAT = 2


def timed_run(src: Path, opts: fb.Options, **kw) -> tuple[float, int]:
    best, n = float("inf"), 0
    for _ in range(REPEAT):
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            res = fb.run([str(src)], out, options=opts, progress="never", resume=False, report=False, **kw)
            best, n = min(best, time.perf_counter() - t0), len(res.rows)
    return best, n


def task_overhead(client, n: int = 200) -> float:
    """Round trip of an empty task (submit, schedule, run, result), seconds per task, one at a time in flight of n."""
    t0 = time.perf_counter()
    futs = [client.submit(process_chunk, [], {}, "", pure=False) for _ in range(n)]
    client.gather(futs)
    return (time.perf_counter() - t0) / n


def cad_reads(n: int) -> dict:
    """Seconds to read every curve of an n-curve STEP and 3dm file: one by index vs read_curves."""
    from fairspline.io import write_curves
    from fairspline.io import read_curve, read_curves

    rng = np.random.default_rng(1)
    curves = []
    for i in range(n):
        x = np.linspace(0, 1, 8)
        curves.append(fs.interpolate(np.c_[x + i, 0.1 * np.sin(3 * x) + rng.normal(0, 1e-3, 8)]).curve)
    out: dict = {"curves": n}
    with tempfile.TemporaryDirectory() as d:
        paths = {"step": Path(d) / "many.step", "3dm": Path(d) / "many.3dm"}
        write_curves(curves, paths["step"])
        import rhino3dm

        from fairspline.io.rhino import to_rhino

        model = rhino3dm.File3dm()
        for c in curves:
            model.Objects.AddCurve(to_rhino(c))
        model.Write(str(paths["3dm"]), 7)
        for fmt, path in paths.items():
            loop, once = float("inf"), float("inf")
            for _ in range(REPEAT):
                t0 = time.perf_counter()
                got = [read_curve(path, index=i) for i in range(n)]
                loop = min(loop, time.perf_counter() - t0)
                t0 = time.perf_counter()
                every = read_curves(path)
                once = min(once, time.perf_counter() - t0)
                assert len(got) == len(every) == n and all(a.allclose(b) for a, b in zip(got, every))
            out[fmt] = {"index_by_index_s": loop, "read_curves_s": once}
            print(f"{fmt:>5}: {n} curves, one isolated read per curve {loop:.2f} s, read_curves {once:.2f} s ({loop / once:.0f}x)")
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--outlines", type=int, default=100)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--chunks", default="1,4,16,64")
    ap.add_argument("--auto", action="store_true")
    ap.add_argument("--json", default=None)
    ap.add_argument("--cad-curves", type=int, default=0, metavar="N", help="time the reading of N-curve CAD files only")
    args = ap.parse_args(argv)
    if args.cad_curves:
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        print(f"reading every curve of a CAD file; {os.cpu_count()} cores, load average {load:.1f} at the start")
        results = cad_reads(args.cad_curves)
        results["load"] = load
        if args.json:
            Path(args.json).write_text(json.dumps(results, indent=1))
        return 0
    from dask.distributed import Client, LocalCluster

    workers = [int(w) for w in args.workers.split(",")]
    chunks = [int(c) for c in args.chunks.split(",")]
    opts = options(args.auto)
    results: dict = {"outlines": args.outlines, "auto": args.auto}
    with tempfile.TemporaryDirectory() as d:
        src = Path(d) / "houses.geojson"
        src.write_text(json.dumps(houses(args.outlines)))
        dt, n = timed_run(src, opts, workers=0)
        results["curves"] = n
        results["serial"] = n / dt
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
        results["load"] = load
        print(f"{n} curves ({args.outlines} faired), {'automatic fairing' if args.auto else 'one smoothing iteration'}; "
              f"{os.cpu_count()} cores, load average {load:.1f} at the start")
        print(f"{'run':<28}{'curves/s':>10}{'speed-up':>10}")
        print(f"{'serial (one process)':<28}{n / dt:>10.1f}{1.0:>10.2f}")
        memory = {}
        for w in workers:
            t0 = time.perf_counter()
            with LocalCluster(n_workers=w, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0") as cluster, Client(cluster) as client:
                start = time.perf_counter() - t0
                dt, _ = timed_run(src, opts, client=client)
                results[f"local{w}"] = n / dt
                results[f"start{w}"] = start
                print(f"{f'local, {w} worker(s)':<28}{n / dt:>10.1f}{(n / dt) / results['serial']:>10.2f}   (cluster start {start:.1f} s, not counted)")
                if w == 1:
                    results["overhead_ms"] = 1e3 * task_overhead(client)
                if w == max(workers):
                    results["chunks"] = {}
                    for c in chunks:
                        dt, _ = timed_run(src, opts, client=client, chunk_size=c)
                        results["chunks"][c] = n / dt
                    rss = client.run(lambda: __import__("psutil").Process().memory_info().rss)
                    memory = {k: v / 2**20 for k, v in rss.items()}
        print(f"per-task overhead (empty task, 1 worker): {results['overhead_ms']:.2f} ms")
        w = max(workers)
        print(f"\ncurves per task ({w} workers)   curves/s   tasks")
        for c, rate in results["chunks"].items():
            print(f"{c:>14}{rate:>14.1f}{math.ceil(n / c):>8}")
        results["worker_rss_mib"] = sorted(memory.values())
        print("worker resident memory after the runs: " + ", ".join(f"{m:.0f} MiB" for m in results["worker_rss_mib"]))
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
