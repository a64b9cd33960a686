"""Shape modification jobs of the editor (``POST /api/fair``): progress as server-sent events.

A modification (:func:`fairspline.fair`, Eqs. 17–20) runs in a worker thread and keeps a CPU
core busy for seconds, so the server runs at most ``max_fair_jobs`` at once, streamed or not
(:class:`FairJobs`); more get 429.  The worker reports through a queue: one ``progress`` event
per iteration, then a ``result`` (the modified curve, status, history, errors before and after)
or an ``error``.  Setting the job's cancel flag — ``POST /api/fair/{job}/cancel`` or the client
closing the connection — makes the fairing callback answer False, so the fairing stops at its
next iteration and the best iterate so far is the result.  A non-streamed run
(``stream=false``) watches its connection the same way while it computes.
"""

from __future__ import annotations

import asyncio
import json
import queue
import threading
import uuid
from collections.abc import AsyncIterator
from typing import Any

from fastapi import Request
from fastapi.responses import Response, StreamingResponse

from ..bspline import BSpline
from ..errors import ConvergenceError, FairsplineError
from ..fairing import FairingResult, IterationInfo, fair
from ..io import jsonable
from ..io.json_ import target_to_dict
from ..targets import SpaceTarget, Target
from .convert import SafeJSONResponse, curve_document, error_response, first_line, target_error

__all__ = ["MAX_FAIR_JOBS", "FairJobs", "FairRun", "fair_answer", "fair_stream"]

#: Modifications allowed to run at once; more get 429 (each one keeps a CPU core busy).
MAX_FAIR_JOBS = 4


class FairJobs:
    """The streamed modifications running in one application, by job id, with their limit.

    Parameters
    ----------
    limit : int
        Modifications allowed to run at once.
    """

    def __init__(self, limit: int) -> None:
        self.limit = limit
        self._cancels: dict[str, threading.Event] = {}
        self._lock = threading.Lock()

    def add(self, job: str, cancel: threading.Event) -> int | None:
        """Register a job; None when it may run, else how many run already (the limit is reached)."""
        with self._lock:
            if len(self._cancels) >= self.limit:
                return len(self._cancels)
            self._cancels[job] = cancel
            return None

    def cancel(self, job: str) -> bool:
        """Set the cancel flag of a running job; False when no such job runs."""
        with self._lock:
            event = self._cancels.get(job)
        if event is None:
            return False
        event.set()
        return True

    def remove(self, job: str) -> None:
        with self._lock:
            self._cancels.pop(job, None)


class FairRun:
    """One modification of ``curve`` toward ``target``, reporting events through a queue.

    Parameters
    ----------
    curve, target
        What :func:`fairspline.fair` modifies, and toward what; target None: automatic fairing
        within ``options["tolerance"]``.
    options : dict
        Keyword arguments of :func:`fairspline.fair` (``max_iterations``, ``ends``, ``tolerance``).
    samples : int
        Stations of the before/after errors in the result (as ``/api/target`` reports them).
    """

    def __init__(self, curve: BSpline, target: Target | SpaceTarget | None, options: dict[str, Any], samples: int) -> None:
        self.curve = curve
        self.target = target
        self.options = options
        self.samples = samples
        self.job = uuid.uuid4().hex
        self.cancel = threading.Event()
        #: ("progress" | "result" | "error", payload) items, then None when the run is over
        self.events: queue.Queue = queue.Queue()

    def _callback(self, info: IterationInfo) -> bool:
        self.events.put(("progress", info.to_dict()))
        return not self.cancel.is_set()

    def _payload(self, result: FairingResult) -> dict:
        # automatic fairing has no given target: the result's own distribution is the one met
        target = result.target if self.target is None else self.target
        report = result.to_dict()
        return {
            **{k: report[k] for k in ("reason", "automatic", "tolerance", "ends", "perimeter_before", "perimeter_after",
                                      "extrema_before", "extrema_after", "inflections_before", "inflections_after")},
            "target": target_to_dict(target) if self.target is None else None,
            "curve": curve_document(result.curve),
            "status": result.status,
            "converged": result.converged,
            "iterations": result.iterations,
            "rms_relative_error": result.rms_relative_error,
            "max_relative_error": result.max_relative_error,
            "history": [h.to_dict() for h in result.history],
            "message": result.message,
            "warnings": list(result.warnings),
            "max_deviation": result.max_deviation,
            "error": target_error(result.curve, target, self.samples, reference=self.curve),
            "original_error": target_error(self.curve, target, self.samples),
            "cancelled": self.cancel.is_set(),
        }

    def run(self) -> None:
        """Fair the curve (in the calling thread), queueing every event; the last item is None."""
        try:
            result = fair(self.curve, self.target, callback=self._callback, **self.options)
            self.events.put(("result", self._payload(result)))
        except ConvergenceError as exc:
            if isinstance(exc.result, FairingResult):  # the best iterate found is still an answer
                self.events.put(("result", {**self._payload(exc.result), "warning": first_line(exc)}))
            else:
                self.events.put(("error", {"detail": first_line(exc), "status": 422}))
        except (FairsplineError, ValueError) as exc:
            self.events.put(("error", {"detail": first_line(exc), "status": 400}))
        except Exception as exc:  # noqa: BLE001 - reported to the client, not swallowed
            self.events.put(("error", {"detail": f"fairing failed: {type(exc).__name__}: {first_line(exc)}", "status": 500}))
        finally:
            self.events.put(None)


def _refuse(jobs: FairJobs, running: int) -> Response:
    return error_response(429, f"running modifications must be at most {jobs.limit}; got another while {running} run")


async def fair_answer(run: FairRun, jobs: FairJobs, request: Request) -> Response:
    """Run to the end and answer once (``stream=false``): the result with every progress record.

    The run counts against ``jobs`` like a streamed one (429 when full), and a client that
    goes away cancels it: nobody would read the answer.
    """
    running = jobs.add(run.job, run.cancel)
    if running is not None:
        return _refuse(jobs, running)
    try:
        task = asyncio.ensure_future(asyncio.to_thread(run.run))
        while not task.done():
            await asyncio.wait({task}, timeout=0.1)
            if not task.done() and await request.is_disconnected():
                run.cancel.set()
        await task
    finally:
        run.cancel.set()
        jobs.remove(run.job)
    items: list[tuple[str, dict[str, Any]]] = []
    while (item := run.events.get()) is not None:
        items.append(item)
    progress = [payload for kind, payload in items if kind == "progress"]
    last: tuple[str, dict[str, Any]] = items[-1] if items else ("error", {"detail": "fairing gave no result", "status": 500})
    kind, payload = last
    if kind == "error":
        return error_response(int(payload["status"]), str(payload["detail"]))
    return SafeJSONResponse({**payload, "progress": progress})


def _sse(kind: str, data: Any) -> str:
    return f"event: {kind}\ndata: {json.dumps(jsonable(data), allow_nan=False)}\n\n"


async def _events(run: FairRun, jobs: FairJobs, request: Request) -> AsyncIterator[str]:
    thread = threading.Thread(target=run.run, name=f"fair-{run.job[:8]}", daemon=True)
    thread.start()
    try:
        yield _sse("start", {"job": run.job, "max_iterations": run.options["max_iterations"]})
        while True:
            try:
                item = run.events.get_nowait()
            except queue.Empty:
                # a closed connection cancels the run: nobody would read its result
                if await request.is_disconnected():
                    run.cancel.set()
                await asyncio.sleep(0.01)
                continue
            if item is None:
                break
            yield _sse(*item)
    finally:
        run.cancel.set()
        jobs.remove(run.job)


def fair_stream(run: FairRun, jobs: FairJobs, request: Request) -> Response:
    """Start ``run`` as a job of ``jobs`` and stream its events; 429 when ``jobs`` is full."""
    running = jobs.add(run.job, run.cancel)
    if running is not None:
        return _refuse(jobs, running)
    return StreamingResponse(
        _events(run, jobs, request),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"},
    )
