"""Timing and memory helpers shared by the bench scripts (run them as plain scripts)."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

__all__ = ["best_of", "interleaved", "peak_mib"]


def best_of(fn, repeat: int = 5) -> float:
    """Best wall time of ``repeat`` calls, in seconds (the least disturbed by other load)."""
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def peak_mib(fn) -> float:
    """Peak memory traced while ``fn()`` runs, in MiB (numpy allocations included)."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak / 2**20


def interleaved(contenders: dict, rounds: int, *, clock=time.perf_counter, results: dict | None = None) -> dict:
    """Times per contender over ``rounds`` rounds, each round running all in turn.

    Interleaving spreads the machine's changing load over every contender alike.  ``clock`` is
    wall time by default (``time.process_time`` for CPU time on a shared machine); a ``results``
    dict receives each contender's last return value.
    """
    times: dict = {name: [] for name in contenders}
    for _ in range(rounds):
        for name, fn in contenders.items():
            t0 = clock()
            out = fn()
            times[name].append(clock() - t0)
            if results is not None:
                results[name] = out
    return times
