#!/usr/bin/env python3
"""Attack a running ``fairspline serve`` on loopback: hostile uploads, Host headers, load.

    fairspline serve --port 8799 &
    python scripts/attack_server.py --url http://127.0.0.1:8799 --uploads crashes/ --requests 2000 --clients 20

1. Every file in ``--uploads`` (mutants that crash or hang the CAD libraries) is posted to
   ``/api/import``; after each, ``/api/info`` must answer within 1 s.  The server's RSS
   (``--pid``) is reported before and after.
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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--url", default="http://127.0.0.1:8799")
    ap.add_argument("--uploads", type=Path, default=None)
    ap.add_argument("--requests", type=int, default=2000)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--pid", type=int, default=None, help="the server's process id, for its RSS")
    a = ap.parse_args()
    if urlparse(a.url).hostname not in ("127.0.0.1", "localhost", "::1"):
        raise SystemExit("--url must be a loopback address")
    failures = 0
    rss0 = rss_mb(a.pid)
    # 1. hostile uploads
    if a.uploads is not None:
        files = sorted(p for p in a.uploads.iterdir() if p.is_file())
        worst = 0.0
        for p in files:
            body = {"filename": p.name, "content_base64": base64.b64encode(p.read_bytes()).decode()}
            status, payload, elapsed = request(a.url, "POST", "/api/import", body, timeout=120)
            info_status, _, info_time = request(a.url, "GET", "/api/info", timeout=5)
            worst = max(worst, info_time)
            detail = json.loads(payload).get("detail", "") if status >= 400 else "(read)"
            ok = status < 500 and info_status == 200 and info_time < 1.0
            failures += not ok
            print(f"upload {p.name}: {status} in {elapsed:.2f} s ({detail[:90]}); /api/info {info_status} in {info_time * 1000:.0f} ms"
                  + ("" if ok else "  FAIL"))
        print(f"uploads: {len(files)}, slowest /api/info after one: {worst * 1000:.0f} ms; RSS {rss0} -> {rss_mb(a.pid)} MB")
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

    start = time.perf_counter()
    with ThreadPoolExecutor(a.clients) as pool:
        results = list(pool.map(one, jobs))
    wall = time.perf_counter() - start
    times = sorted(t for s, t in results if s == 200)
    errors = sum(s != 200 for s, _ in results)
    q = statistics.quantiles(times, n=100) if len(times) > 1 else [float("nan")] * 99
    print(f"load: {a.requests} requests, {a.clients} clients, {wall:.1f} s ({a.requests / wall:.0f}/s); errors {errors}; "
          f"p50 {q[49] * 1000:.0f} ms, p95 {q[94] * 1000:.0f} ms, p99 {q[98] * 1000:.0f} ms; RSS {rss_mb(a.pid)} MB")
    failures += errors
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
