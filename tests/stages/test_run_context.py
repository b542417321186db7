"""The run context: stages read the run's seed, deadline and preemption through
``stage.run`` (stages.run_context), and Task.plan sets and clears them."""

from __future__ import annotations

import math
from time import perf_counter

from stages import Generator, RunContext, Task, TaskStatus


class _Recorder(Generator):
    """Sends one state per compute call and notes what its run looked like."""

    def __init__(self, name: str = "recorder", calls: int = 3) -> None:
        super().__init__(name)
        self.calls = calls
        self.seen: list[tuple[int, float, bool, float]] = []

    def can_compute(self) -> bool:
        return len(self.seen) < self.calls

    def compute(self) -> None:
        run = self.run
        self.seen.append((run.seed, run.deadline, run.preempt_requested, self.time_left()))
        self.spawn(len(self.seen), float(len(self.seen)))


def test_stages_see_the_seed_and_the_deadline_of_their_run() -> None:
    """During a plan every stage sees the plan's seed and a deadline ``timeout`` s after its
    start; afterwards the deadline is gone and the seed stays."""
    stage = _Recorder()
    task = Task("t", stage)

    t0 = perf_counter()
    result = task.plan(timeout=100.0, seed=5)

    assert TaskStatus.EXHAUSTED is result.reason
    assert [5, 5, 5] == [seed for seed, *_ in stage.seen]
    deadlines = {deadline for _, deadline, _, _ in stage.seen}
    assert 1 == len(deadlines)
    assert t0 + 100.0 <= deadlines.pop() <= perf_counter() + 100.0
    assert all(0 < left <= 100.0 for *_, left in stage.seen)
    assert task.run is stage.run
    assert 5 == task.run.seed and math.inf == task.run.deadline
    assert not task.run.preempt_requested


def test_a_preemption_asked_before_the_plan_stops_it_and_is_then_cleared() -> None:
    """``task.preempt()`` before ``plan``: the plan stops before any compute call with
    PREEMPTED, and the request is cleared when it returns (the next plan runs)."""
    stage = _Recorder()
    task = Task("t", stage)

    task.preempt()
    assert task.run.preempt_requested and 0.0 == task.run.time_left()
    first = task.plan()
    second = task.plan()

    assert TaskStatus.PREEMPTED is first.reason
    assert TaskStatus.EXHAUSTED is second.reason
    assert 3 == len(stage.seen)
    assert not any(preempted for _, _, preempted, _ in stage.seen)


def test_a_stage_outside_a_task_sees_an_empty_run() -> None:
    """No task: seed 0, no deadline, no preemption, all the time in the world."""
    run = _Recorder().run

    assert isinstance(run, RunContext)
    assert (0, math.inf, False, math.inf) == (
        run.seed,
        run.deadline,
        run.preempt_requested,
        run.time_left(),
    )
