"""The run context: what the stages of a task read of the planning run they compute in.

One :class:`RunContext` belongs to each :class:`~stages.task.Task` (``task.run``), and a stage
reaches it as ``stage.run``. :meth:`Task.plan` sets the run's ``seed`` and ``deadline`` and
clears them when it returns; :meth:`Task.preempt` asks the run to stop (from any thread, and
before a plan starts: the request holds until that plan returns). Stages read it, never write
it: their random generators are seeded from ``seed`` and their ids, their time left counts to
``deadline``, and a requested preemption ends their compute calls.
"""

from __future__ import annotations

import math
from time import perf_counter

__all__ = ["RunContext"]


class RunContext:
    """The seed, the deadline and the preemption of one task's planning run.

    ``seed``: the non-negative integer :meth:`Task.plan` was given (0 before the first);
    ``deadline``: the run's end as a ``time.perf_counter()`` time in seconds (``math.inf``
    without a timeout, and between runs); :attr:`preempt_requested`: whether a stop was asked.
    """

    __slots__ = ("_preempt", "deadline", "seed")

    def __init__(self, seed: int = 0, deadline: float = math.inf) -> None:
        self.seed = seed
        self.deadline = deadline
        self._preempt = False

    @property
    def preempt_requested(self) -> bool:
        """Whether :meth:`request_preempt` was called since the last :meth:`end`."""
        return self._preempt

    def request_preempt(self) -> None:
        """Ask the run to stop (an attribute write: safe from another thread)."""
        self._preempt = True

    def time_left(self, now: float | None = None) -> float:
        """Seconds until the deadline (``now``: a perf_counter time; default the present);
        0 once a preemption was requested; never negative."""
        if self._preempt:
            return 0.0
        if self.deadline == math.inf:
            return math.inf
        return max(self.deadline - (perf_counter() if now is None else now), 0.0)

    def end(self) -> None:
        """The run is over: no deadline, no preemption (the seed stays: it is what the last
        run was given)."""
        self.deadline = math.inf
        self._preempt = False

    def __repr__(self) -> str:
        return (
            f"RunContext(seed={self.seed}, deadline={self.deadline}, "
            f"preempt_requested={self._preempt})"
        )
