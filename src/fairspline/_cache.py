"""A small least-recently-used cache that threads can share (internal).

Fairing keeps a few tables per knot vector (the end bases, the station placer and span tables,
the KKT layout): the editor, automatic fairing and batch runs fair curves on the same knots
again and again.  The editor server fairs in threads and a Dask worker may run tasks in
threads, so the cache's bookkeeping is done under a lock.  Values are built outside it (a build
can take milliseconds); two threads that miss at once both build, and the later one is kept.
Cached values must be read-only: they are shared by every caller.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable
from typing import Generic, TypeVar

__all__ = ["RecentCache"]

V = TypeVar("V")


class RecentCache(Generic[V]):
    """The ``size`` most recently used values, by key."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._items: OrderedDict[Hashable, V] = OrderedDict()
        self._lock = threading.Lock()

    def __len__(self) -> int:
        return len(self._items)

    def get(self, key: Hashable, build: Callable[[], V]) -> V:
        """The value kept for ``key``, or ``build()`` kept from now on."""
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        value = build()
        with self._lock:
            self._items[key] = value
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        return value
