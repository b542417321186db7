"""Typical costs of compute steps, measured in this process.

A task with a deadline does not start a compute call whose typical cost exceeds the time left
(see :mod:`stages.stage`): a step that cannot be interrupted (building a collision checker,
a Cartesian path) would otherwise run past the deadline when it starts just before it.

- A step's *kind* is its stage's class and name (every ``"transfer"`` Connect is one kind);
  each kind also counts for its class (``Connect``), which answers for a kind not measured yet
  (a ``"close gripper"`` Gripper after some ``"open gripper"`` ones).
- The typical cost is the :data:`QUANTILE` of the last :data:`WINDOW` durations of the kind
  (with the running call's own earlier durations of this run), in seconds.
- Only *natural* durations count: calls that ended well within the time they had (a call the
  budget cut short says nothing of what the step costs). The first call of each kind in the
  process does not count either: it pays for imports and caches (0.3 s for the first
  collision checker with an attached object, 10 ms later).
- Unknown kinds cost 0: they are always started.

This only acts when the budget is about to run out; with time to spare, what is planned does
not depend on it.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from collections.abc import Iterable

__all__ = ["QUANTILE", "WINDOW", "StepCosts", "step_costs"]

#: How many recent durations of a kind (and of a class) its typical cost is taken from.
WINDOW = 20
#: The quantile of those durations that is the typical cost.
QUANTILE = 0.75

Kind = tuple[str, str]


class StepCosts:
    """Recent natural durations (s) per step kind and per stage class; see the module
    docstring. Safe to share between threads."""

    def __init__(self, window: int = WINDOW, quantile: float = QUANTILE) -> None:
        self.window = window
        self.quantile = quantile
        self._lock = threading.Lock()
        self._recent: dict[Kind, deque[float]] = {}
        self._seen: set[Kind] = set()

    def typical(self, kind: Kind, current: Iterable[float] = ()) -> float:
        """The typical duration (s) of a call of ``kind``, given the durations of the calls
        this planning run has made of it (``current``, oldest first; not learnt yet)."""
        values = list(current)
        if values and kind not in self._seen:
            del values[0]  # this run made the first call of the kind in the process
        past = self._recent.get(kind)
        if past:
            values.extend(past)
        if not values:
            past = self._recent.get((kind[0], ""))
            if not past:
                return 0.0
            values = list(past)
        values.sort()
        return values[max(0, math.ceil(self.quantile * len(values)) - 1)]

    def learn(self, kind: Kind, durations: Iterable[float]) -> None:
        """Keep the natural durations (s) of a run's calls of ``kind``, oldest first."""
        values = list(durations)
        if not values:
            return
        with self._lock:
            if kind not in self._seen:
                self._seen.add(kind)
                del values[0]
            for key in (kind, (kind[0], "")):
                recent = self._recent.get(key)
                if recent is None:
                    recent = self._recent[key] = deque(maxlen=self.window)
                recent.extend(values)

    def forget(self) -> None:
        """Forget everything measured."""
        with self._lock:
            self._recent.clear()
            self._seen.clear()


#: The costs every task of this process learns from.
step_costs = StepCosts()
