"""Typical step costs (stages.step_costs) and the rule that a task with a deadline does not
start a step whose typical cost exceeds the time left."""

from __future__ import annotations

from stages import Task, TaskStatus
from stages.step_costs import StepCosts, step_costs
from stages.testing import ForwardMock, GeneratorMock, ScriptedCosts

KIND = ("ForwardMock", "slow step")


def test_the_typical_cost_is_the_75th_percentile_of_the_recent_calls():
    """Of 1..8 ms (after a first, cold call of 100 ms that does not count) the typical cost is
    the 6th smallest, 6 ms."""
    costs = StepCosts()
    costs.learn(KIND, [0.1, *[k / 1000 for k in range(1, 9)]])

    assert 0.006 == costs.typical(KIND)


def test_the_first_call_of_a_kind_does_not_count():
    """The first call in the process pays for imports and caches: it is left out, also while
    the run that made it is still going."""
    costs = StepCosts()

    assert 0.0 == costs.typical(KIND, [5.0])
    assert 0.002 == costs.typical(KIND, [5.0, 0.002])
    costs.learn(KIND, [5.0, 0.002])
    assert 0.002 == costs.typical(KIND)
    assert 0.003 == costs.typical(KIND, [0.003])  # a later run's first call counts


def test_a_kind_not_measured_yet_has_the_cost_of_its_class():
    """A ``close gripper`` step costs what the ``open gripper`` steps of its class cost;
    a class never measured costs nothing."""
    costs = StepCosts()
    costs.learn(("Gripper", "open gripper"), [1.0, 0.004, 0.004])

    assert 0.004 == costs.typical(("Gripper", "close gripper"))
    assert 0.0 == costs.typical(("Connect", "transfer"))


def test_only_the_window_of_recent_calls_counts():
    """Old durations leave the window."""
    costs = StepCosts(window=3)
    costs.learn(KIND, [0.5, 9.0, 9.0, 9.0, 0.001, 0.001, 0.001])

    assert 0.001 == costs.typical(KIND)


def _slow_step_task() -> tuple[Task, GeneratorMock, ForwardMock]:
    g = GeneratorMock("g", ScriptedCosts([0.0, 1.0]))
    f = ForwardMock("slow step")
    return Task("t", g, f), g, f


def test_a_step_whose_typical_cost_exceeds_the_time_left_is_not_started():
    """With 1 s left and a typical cost of 10 s the step does not start: the plan stops with
    TIMEOUT before it, and the steps before it ran."""
    step_costs.learn(KIND, [10.0, 10.0, 10.0])
    task, g, f = _slow_step_task()

    result = task.plan(timeout=1.0)

    assert (TaskStatus.TIMEOUT, 1, 0) == (result.reason, g.calls, f.calls)
    assert [] == list(result.solutions)


def test_without_a_deadline_the_typical_cost_changes_nothing():
    """Without a timeout, or with one that leaves time for the typical cost (10 s of 60 s), the
    same steps run as always."""
    for timeout in (None, 60.0):
        step_costs.forget()
        step_costs.learn(KIND, [10.0, 10.0, 10.0])
        task, g, f = _slow_step_task()

        result = task.plan(timeout=timeout)

        assert (TaskStatus.EXHAUSTED, 2, 2) == (result.reason, g.calls, f.calls)
        assert [0.0, 1.0] == result.costs


def test_a_run_teaches_the_next_the_costs_of_its_steps():
    """After a plan the step's kind has a typical cost (of the calls that ran naturally)."""
    task, _, _ = _slow_step_task()
    task.plan()
    task.plan()

    assert 0.0 < step_costs.typical(KIND) < 1.0
