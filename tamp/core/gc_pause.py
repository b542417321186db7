"""Pausing CPython's cyclic garbage collector while a time-budgeted call runs.

Why: a full collection in a process that holds a robot model, scenes and planning data (about
250 000 objects after a task was planned) takes 30-120 ms, and it starts at whatever allocation
crosses the collector's threshold: inside a 10 ms planning call it made that call last 100 ms.
Garbage without reference cycles is still freed at once while paused; cyclic garbage made
meanwhile is collected when the last pause ends (by the collector's next regular run).

The pause is reference counted across threads: overlapping calls (several plans in threads,
a planner inside a task's planning) restore the collector once, when the last one ends, and
only if it was enabled when the first one began.
"""

from __future__ import annotations

import gc
import threading
from types import TracebackType

__all__ = ["pause_gc"]


class pause_gc:  # noqa: N801 -- used as a context manager, like contextlib's
    """``with pause_gc(): ...`` runs the block with the cyclic collector paused (see the
    module docstring)."""

    _lock = threading.Lock()
    _depth = 0
    _was_enabled = False

    def __enter__(self) -> None:
        with pause_gc._lock:
            if pause_gc._depth == 0:
                pause_gc._was_enabled = gc.isenabled()
                if pause_gc._was_enabled:
                    gc.disable()
            pause_gc._depth += 1

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        with pause_gc._lock:
            pause_gc._depth -= 1
            if pause_gc._depth == 0 and pause_gc._was_enabled:
                gc.enable()
