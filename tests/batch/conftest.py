"""A real Dask cluster on loopback for the batch tests.

The cluster is a ``dask scheduler`` and two ``dask worker`` processes (no nanny, so that a
SIGKILL ends the worker itself), each on 127.0.0.1 with a free port; the finalizer ends every
process it started, by its id.
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

DASK = Path(sys.executable).with_name("dask")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    def __init__(self, address: str, scheduler: subprocess.Popen, workers: list[subprocess.Popen]) -> None:
        self.address, self.scheduler, self.workers = address, scheduler, workers

    def kill_worker(self, k: int = 0) -> None:
        self.workers[k].send_signal(signal.SIGKILL)
        self.workers[k].wait(timeout=10)


@pytest.fixture
def dask_cluster(tmp_path_factory):
    pytest.importorskip("distributed")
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
