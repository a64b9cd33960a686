#!/usr/bin/env python3
"""Attack a running ``fairspline serve`` on loopback: hostile uploads, Host headers, load.

    fairspline serve --port 8799 &
    python scripts/attack_server.py --url http://127.0.0.1:8799 --uploads crashes/ --requests 2000 --clients 20

1. Every file in ``--uploads`` (mutants that crash or hang the CAD libraries) is posted to
   ``/api/import``; while it is being read (every 0.25 s) and after it, ``/api/info`` must
   answer within 1 s.  The RSS of the server (``--pid``) and the peak RSS of its child
   readers are reported: the server's own must not grow by more than ``--rss-growth`` MB.
2. ``Host: evil.example`` must be refused (400) and ``Host: localhost`` served.
3. A bounded load test: ``--requests`` requests from ``--clients`` concurrent clients, half
   ``/api/interpolate`` and half ``/api/analyze``; errors and p50 / p95 / p99 latency.
Loopback only: the URL must name 127.0.0.1, localhost or [::1].
"""

from __future__ import annotations

import argparse
import base64
import http.client
import json
import os
import statistics
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import urlparse


def request(url: str, method: str, path: str, body: dict | None = None, host: str | None = None,
            timeout: float = 60.0) -> tuple[int, bytes, float]:
    u = urlparse(url)
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=timeout)
    data = None if body is None else json.dumps(body).encode()
    headers = {"Content-Type": "application/json"} if data is not None else {}
    if host is not None:
        headers["Host"] = host
    start = time.perf_counter()
    conn.request(method, path, body=data, headers=headers)
    r = conn.getresponse()
    payload = r.read()
    elapsed = time.perf_counter() - start
    conn.close()
    return r.status, payload, elapsed


def rss_mb(pid: int | None) -> float | None:
    if pid is None:
        return None
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return None


def children_rss_mb(pid: int | None) -> float:
    """Summed RSS of the processes whose parent is ``pid`` (the isolated readers)."""
    if pid is None:
        return 0.0
    total = 0.0
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            if int(fields[1]) == pid:
                total += rss_mb(int(entry.name)) or 0.0
        except (OSError, IndexError, ValueError):
            continue
    return total


def upload_watched(url: str, path: Path, pid: int | None) -> tuple[int, bytes, float, float, float]:
    """Post ``path`` to /api/import; meanwhile poll /api/info.  (status, payload, s, slowest info s, peak child MB)."""
    import threading

    body = {"filename": path.name, "content_base64": base64.b64encode(path.read_bytes()).decode()}
    done = threading.Event()
    slowest, peak = [0.0], [0.0]

    def poll() -> None:
        while not done.is_set():
            try:
                status, _, t = request(url, "GET", "/api/info", timeout=5)
                slowest[0] = max(slowest[0], t if status == 200 else 99.0)
            except OSError:
                slowest[0] = 99.0
            peak[0] = max(peak[0], children_rss_mb(pid))
            done.wait(0.25)

    watcher = threading.Thread(target=poll)
    watcher.start()
    try:
        status, payload, elapsed = request(url, "POST", "/api/import", body, timeout=120)
    finally:
        done.set()
        watcher.join()
    return status, payload, elapsed, slowest[0], peak[0]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", default="http://127.0.0.1:8799")
    ap.add_argument("--uploads", type=Path, default=None)
    ap.add_argument("--requests", type=int, default=2000)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--pid", type=int, default=None, help="the server's process id, for its RSS")
    ap.add_argument("--rss-growth", type=float, default=100.0, help="MB the server's own RSS may grow by the uploads")
    a = ap.parse_args()
    if urlparse(a.url).hostname not in ("127.0.0.1", "localhost", "::1"):
        raise SystemExit("--url must be a loopback address")
    failures = 0
    rss0 = rss_mb(a.pid)
    # 1. hostile uploads
    if a.uploads is not None:
        files = sorted(p for p in a.uploads.iterdir() if p.is_file())
        worst = peak_children = 0.0
        statuses: dict[int, int] = {}
        for p in files:
            status, payload, elapsed, during, peak = upload_watched(a.url, p, a.pid)
            info_status, _, info_time = request(a.url, "GET", "/api/info", timeout=5)
            worst = max(worst, during, info_time)
            peak_children = max(peak_children, peak)
            statuses[status] = statuses.get(status, 0) + 1
            detail = json.loads(payload).get("detail", "") if status >= 400 else "(read)"
            ok = status < 500 and info_status == 200 and max(during, info_time) < 1.0
            failures += not ok
            print(f"upload {p.name}: {status} in {elapsed:.2f} s ({detail[:90]}); /api/info slowest {during * 1000:.0f} ms "
                  f"during, {info_time * 1000:.0f} ms after; readers' RSS peak {peak:.0f} MB" + ("" if ok else "  FAIL"))
        rss1 = rss_mb(a.pid)
        grew = None if rss0 is None or rss1 is None else rss1 - rss0
        failures += grew is not None and grew > a.rss_growth
        print(f"uploads: {len(files)} ({', '.join(f'{k}: {v}' for k, v in sorted(statuses.items()))}); slowest /api/info "
              f"during or after one: {worst * 1000:.0f} ms; server RSS {rss0} -> {rss1} MB; readers' RSS peak {peak_children:.0f} MB")
    # 2. Host header
    evil, payload, _ = request(a.url, "GET", "/api/info", host="evil.example")
    local, _, _ = request(a.url, "GET", "/api/info", host="localhost:1")
    print(f"Host: evil.example -> {evil} {payload.decode()[:120]}; Host: localhost -> {local}")
    failures += evil != 400 or local != 200
    # 3. load
    pts = [[i, (i * 7919) % 13 / 3.0] for i in range(12)]
    status, payload, _ = request(a.url, "POST", "/api/interpolate", {"points": pts})
    curve = json.loads(payload)["curve"]
    jobs = [("/api/interpolate", {"points": pts}) if i % 2 == 0 else ("/api/analyze", {"curve": curve, "samples": 201})
            for i in range(a.requests)]

    def one(job: tuple[str, dict]) -> tuple[int, float]:
        try:
            s, _, t = request(a.url, "POST", job[0], job[1])
            return s, t
        except OSError:
            return 0, float("nan")

    load0 = os.getloadavg()
    start = time.perf_counter()
    with ThreadPoolExecutor(a.clients) as pool:
        results = list(pool.map(one, jobs))
    wall = time.perf_counter() - start
    times = sorted(t for s, t in results if s == 200)
    errors = sum(s != 200 for s, _ in results)
    q = statistics.quantiles(times, n=100) if len(times) > 1 else [float("nan")] * 99
    print(f"load: {a.requests} requests, {a.clients} clients, {wall:.1f} s ({a.requests / wall:.0f}/s); errors {errors}; "
          f"p50 {q[49] * 1000:.0f} ms, p95 {q[94] * 1000:.0f} ms, p99 {q[98] * 1000:.0f} ms; RSS {rss_mb(a.pid)} MB; "
          f"load average {' '.join(f'{v:.2f}' for v in load0)} before, {' '.join(f'{v:.2f}' for v in os.getloadavg())} after")
    failures += errors
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
