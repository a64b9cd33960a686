"""Batch test helpers: small cheap sources, and a real Dask cluster on loopback.

The cluster is a ``dask scheduler`` and two ``dask worker`` processes (no nanny, so that a
SIGKILL ends the worker itself), each on 127.0.0.1 with a free port; the finalizer ends every
process it started, by its id.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("distributed")

DASK = Path(sys.executable).with_name("dask")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def house_outlines(n: int, seed: int = 0) -> dict:
    """A GeoJSON FeatureCollection of ``n`` closed outlines, 4 runs each between their 4 corners
    (three straight sides and a bowed one of 5 noisy points), so 4n curves, n of them faired."""
    rng = np.random.default_rng(seed)
    features = []
    for i in range(n):
        w, h = 1.0 + 0.5 * rng.random(), 0.6 + 0.4 * rng.random()
        s = np.linspace(0, 1, 5)[1:-1]
        top = np.c_[(1 - s) * w, h + 0.04 * np.sin(np.pi * s) + rng.normal(0, 2e-3, 3)]
        ring = np.r_[[[0, 0]], [[w, 0]], [[w, h]], top, [[0, h]], [[0, 0]]] + [3 * i, 0]
        features.append({"type": "Feature", "properties": {"name": f"house{i:04d}"},
                         "geometry": {"type": "Polygon", "coordinates": [ring.tolist()]}})  # fmt: skip
    return {"type": "FeatureCollection", "features": features}


def write_houses(path: Path, n: int, seed: int = 0) -> Path:
    path.write_text(json.dumps(house_outlines(n, seed)))
    return path


#: Cheap options: one iteration toward a smoothed target on few stations, within a tolerance.
def cheap_options(**kw):
    from fairspline.batch import Options

    base = dict(tolerance=0.02, target={"kind": "smoothed", "window": 3, "samples": 21}, samples=21, max_iterations=1)
    base.update(kw)
    return Options(**base)


class Cluster:
    def __init__(self, address: str, scheduler: subprocess.Popen, workers: list[subprocess.Popen]) -> None:
        self.address, self.scheduler, self.workers = address, scheduler, workers

    def kill_worker(self, k: int = 0) -> None:
        self.workers[k].send_signal(signal.SIGKILL)
        self.workers[k].wait(timeout=10)


@pytest.fixture
def dask_cluster(tmp_path_factory):
    if not DASK.exists() and shutil.which("dask") is None:
        pytest.skip("the dask command is not installed")
    dask = str(DASK) if DASK.exists() else "dask"
    logs = tmp_path_factory.mktemp("dask-logs")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    procs: list[subprocess.Popen] = []

    def start(args: list[str], name: str) -> subprocess.Popen:
        log = open(logs / f"{name}.log", "wb")
        p = subprocess.Popen([dask, *args], stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True)
        log.close()
        procs.append(p)
        return p

    try:
        sched = start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--dashboard-address", f"127.0.0.1:{free_port()}",
                       "--no-show"], "scheduler")  # fmt: skip
        workers = [start(["worker", address, "--host", "127.0.0.1", "--nthreads", "1", "--no-nanny", "--no-dashboard",
                          "--name", f"w{k}"], f"worker{k}") for k in range(2)]  # fmt: skip
        from dask.distributed import Client

        deadline = time.monotonic() + 60
        while True:
            try:
                with Client(address, timeout=5) as c:
                    c.wait_for_workers(2, timeout=max(1, deadline - time.monotonic()))
                break
            except OSError:
                if time.monotonic() > deadline or sched.poll() is not None:
                    raise
                time.sleep(0.5)
        yield Cluster(address, sched, workers)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=10)
            except subprocess.TimeoutExpired:
                p.send_signal(signal.SIGKILL)
                p.wait(timeout=10)
