"""Timing and memory helpers shared by the bench scripts (run them as plain scripts)."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np

__all__ = ["best_of", "peak_mib"]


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
