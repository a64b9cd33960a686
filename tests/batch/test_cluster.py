"""A real Dask cluster on loopback: 520 curves through the scheduler, one worker SIGKILLed
mid-run; every curve gets its result and the report equals a LocalCluster run's."""

from __future__ import annotations

import threading
import time

import fairspline.batch as fb
from fairspline.batch.pipeline import ROW_FIELDS

from .batch_helpers import cheap_options, write_houses

#: The cluster run is bounded: past this many seconds the test fails (and the fixture ends the processes).
BOUND_S = 180

N_OUTLINES = 130  # 4 runs each: 520 curves


def _comparable(rows):
    return [{k: r[k] for k in ROW_FIELDS if k not in ("time", "resumed")} for r in rows]


def test_scheduler_survives_a_killed_worker_and_matches_a_local_cluster(dask_cluster, tmp_path):
    src = write_houses(tmp_path / "houses.geojson", N_OUTLINES)
    killed = []

    def kill_mid_run(done, total):
        if not killed and done >= total // 4:
            dask_cluster.kill_worker(0)
            killed.append(done)

    out: dict = {}

    def work():
        try:
            out["res"] = fb.run([str(src)], tmp_path / "cluster", options=cheap_options(), scheduler=dask_cluster.address,
                                chunk_size=20, on_progress=kill_mid_run, progress="never")  # fmt: skip
        except BaseException as exc:  # handed to the test below
            out["exc"] = exc

    t0 = time.perf_counter()
    th = threading.Thread(target=work, daemon=True)
    th.start()
    th.join(BOUND_S)
    cluster_s = time.perf_counter() - t0
    assert not th.is_alive(), f"the cluster run must finish within {BOUND_S} s"
    if "exc" in out:
        raise out["exc"]
    res = out["res"]
    assert killed and killed[0] < len(res.rows), "the worker must be killed while curves were left to do"
    assert dask_cluster.workers[0].poll() is not None and dask_cluster.workers[1].poll() is None
    assert len(res.rows) == 4 * N_OUTLINES >= 500 and res.done == len(res.rows)
    assert not res.source_errors
    assert {r["status"] for r in res.rows} <= {"straight", "max_iterations", "constrained", "converged"}
    assert sum(r["status"] != "straight" for r in res.rows) == N_OUTLINES
    for r in res.rows:  # every curve has its output
        assert (tmp_path / "cluster" / "curves" / f"{r['key']}.json").is_file()
    assert len(list((tmp_path / "cluster" / "outlines").rglob("*.svg"))) == N_OUTLINES

    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0") as lc, Client(lc) as client:
        local = fb.run([str(src)], tmp_path / "local", options=cheap_options(), client=client, chunk_size=20, progress="never")
    assert local.workers == 2 and local.tasks == 26
    assert _comparable(fb.read_report(tmp_path / "cluster")) == _comparable(fb.read_report(tmp_path / "local"))
    assert _comparable(res.rows) == _comparable(local.rows)
    print(f"cluster run with a killed worker: {cluster_s:.1f} s; local cluster: {local.elapsed:.1f} s")
