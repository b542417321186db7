"""Task: stop conditions (enough, timeout, exhausted, preempt), time limits per call and per
stage, reproducibility, failure explanation and introspection data."""

from __future__ import annotations

import json
import threading
import time

import pytest

from stages import Alternatives, Generator, SubTrajectory, Task, TaskStatus
from stages.testing import (
    INF,
    ConnectMock,
    ForwardMock,
    GeneratorMock,
    MockState,
    ScriptedCosts,
    SleepingForward,
    TrajectoryForward,
    costs_of,
)

# A stop must take effect within this time of the request. The sleeping stage polls every 2 ms,
# so this leaves a wide margin for a loaded machine; the check takes the best of a few tries
# so that one unlucky scheduling delay does not decide it.
STOP_LATENCY = 0.05
TRIES = 3


def sleepy_task(duration: float = 5.0) -> tuple[Task, SleepingForward]:
    slow = SleepingForward("slow", duration, step=0.002)
    return Task("t", GeneratorMock("g", ScriptedCosts.constant(0.0)), slow), slow


def test_timeout_stops_within_50_ms():
    """plan(timeout=T) returns within 50 ms after T, even while a stage is computing."""
    latencies = []
    for _ in range(TRIES):
        task, slow = sleepy_task()
        t0 = time.perf_counter()
        result = task.plan(timeout=0.2)
        latencies.append(time.perf_counter() - t0 - 0.2)
        assert TaskStatus.TIMEOUT == result.reason
        assert 1 == slow.stopped_early
        if latencies[-1] < STOP_LATENCY:
            break

    assert min(latencies) < STOP_LATENCY


def test_preempt_from_another_thread_stops_within_50_ms():
    """preempt() from another thread makes plan() return within 50 ms."""
    latencies = []
    for _ in range(TRIES):
        task, _slow = sleepy_task()
        done: dict[str, float | object] = {}

        def run(task=task, done=done) -> None:
            done["result"] = task.plan()
            done["t"] = time.perf_counter()

        thread = threading.Thread(target=run)
        thread.start()
        time.sleep(0.1)
        t_request = time.perf_counter()
        task.preempt()
        thread.join(5.0)
        latencies.append(done["t"] - t_request)  # type: ignore[operator]
        assert TaskStatus.PREEMPTED == done["result"].reason  # type: ignore[union-attr]
        if latencies[-1] < STOP_LATENCY:
            break

    assert min(latencies) < STOP_LATENCY


def test_preempt_before_plan_stops_at_once_and_is_cleared():
    """A preempt request made before plan() stops it before any compute; the next plan runs."""
    g = GeneratorMock("g", ScriptedCosts.constant(0.0))
    f = ForwardMock("f")
    task = Task("t", g, f)
    task.preempt()

    first = task.plan(1)

    assert TaskStatus.PREEMPTED == first.reason
    assert (0, 0) == (g.calls, f.calls)
    assert TaskStatus.ENOUGH_SOLUTIONS == task.plan(1).reason


def test_zero_timeout_computes_nothing():
    """timeout=0 stops before the first step."""
    g = GeneratorMock("g")
    task = Task("t", g, ForwardMock("f"))

    result = task.plan(timeout=0)

    assert (TaskStatus.TIMEOUT, 0, 0) == (result.reason, result.steps, g.calls)


def test_per_call_timeout_limits_each_compute_and_planning_goes_on():
    """A stage's timeout ends each of its compute calls early; other states still get done."""
    slow = SleepingForward("slow", 5.0, step=0.002, timeout=0.02)
    task = Task("t", GeneratorMock("g", [0.0, 0.0, 0.0]), slow)

    t0 = time.perf_counter()
    result = task.plan()

    assert TaskStatus.EXHAUSTED == result.reason
    assert (3, 3) == (slow.calls, slow.stopped_early)
    assert time.perf_counter() - t0 < 3.0  # not 3 x 5 s


def test_cumulative_budget_stops_a_stage():
    """A stage whose cumulative budget is spent computes no more (MTC only limits per call)."""
    slow = SleepingForward("slow", 0.03, step=0.002, budget=0.1)
    task = Task("t", GeneratorMock("g", [0.0] * 20), slow)

    result = task.plan()

    assert TaskStatus.EXHAUSTED == result.reason
    assert slow.calls < 20
    assert len(task.solutions) < 20
    assert slow.compute_time < 1.0


def test_bad_plan_arguments_are_clear_errors():
    """max_solutions, timeout and seed are checked."""
    task = Task("t", GeneratorMock("g"))

    with pytest.raises(ValueError, match="max_solutions"):
        task.plan(0)
    with pytest.raises(ValueError, match="timeout"):
        task.plan(timeout=-1)
    with pytest.raises(ValueError, match="seed"):
        task.plan(seed=-3)


class RandomGenerator(Generator):
    """Spawns 3 states with random costs drawn from the stage's rng."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.left = 3

    def reset(self) -> None:
        super().reset()
        self.left = 3

    def can_compute(self) -> bool:
        return self.left > 0

    def compute(self) -> None:
        self.left -= 1
        self.spawn(MockState(), float(self.rng.uniform(0.0, 1.0)))


def test_same_seed_same_run_different_seed_different_run():
    """A run is reproducible from the tree and the seed; stages draw independent streams."""
    task = Task("t", RandomGenerator("r"), ForwardMock("f"))

    a = task.plan(seed=7).costs
    b = task.plan(seed=7).costs
    c = task.plan(seed=8).costs

    assert a == b
    assert a != c


def test_solution_and_step_listeners():
    """The solution listener hears each task solution as found; the step listener every step."""
    found, steps = [], []
    task = Task("t", GeneratorMock("g", [2.0, 1.0]), ForwardMock("f"))
    task.add_solution_listener(lambda s: found.append(s.cost))
    task.add_step_listener(lambda t: steps.append(len(t.solutions)))

    result = task.plan()

    assert [2.0, 1.0] == found
    assert [1, 2] == steps
    assert 2 == result.steps


def test_failure_explanation_names_the_first_failing_stage():
    """The first stage without solutions but with failures is named, with its comments."""
    f2 = ForwardMock("f2", ScriptedCosts.constant(INF))
    task = Task("t", GeneratorMock("g", [0.0, 0.0]), ForwardMock("f1"), f2, ForwardMock("f3"))

    result = task.plan()
    e = result.explanation

    assert not result
    assert ("t/f2", 2) == (e.stage, e.num_failures)
    assert (("scripted failure", 2),) == e.comments
    assert "stage 't/f2' failed 2 times" in e.text


def test_failure_explanation_looks_inside_containers():
    """A failure inside Alternatives is found in the child, by its path."""
    alt = Alternatives("alt")
    alt.add(
        ForwardMock("a", ScriptedCosts.constant(INF)), ForwardMock("b", ScriptedCosts.constant(INF))
    )
    task = Task("t", GeneratorMock("g"), alt)

    e = task.plan().explanation

    assert "t/alt/a" == e.stage


def test_failure_explanation_reports_incompatible_pairs():
    """When no stage failed, the pairs a connector dropped as incompatible, and why, explain it."""
    left = GeneratorMock("left", [0.0, 0.0], state=MockState("table"))
    right = GeneratorMock("right", [0.0], state=MockState("shelf"))
    task = Task("t", left, ConnectMock("connect"), right)

    e = task.plan().explanation

    assert None is e.stage
    assert 1 == len(e.dropped_pairs)
    assert ("t/connect", 2) == (e.dropped_pairs[0].stage, e.dropped_pairs[0].count)
    assert "the scenes differ" in e.dropped_pairs[0].reason
    assert "connector 't/connect' dropped 2 state pairs as incompatible" in e.text
    assert ("t/connect",) == e.stages_without_solutions


def test_introspection_data_is_plain_json():
    """to_dict gives the stage tree, statistics, every solution (failures too) and the states,
    as JSON-ready data with consistent ids."""
    f = ForwardMock("f", [1.0, INF])
    traj = TrajectoryForward("move", ["j"])
    task = Task("t", GeneratorMock("g", [0.0, 0.0]), f, traj)
    task.plan()

    d = json.loads(json.dumps(task.to_dict(), allow_nan=False))
    stages = {s["path"]: s for s in d["stages"]}
    stats = {s["id"]: s for s in d["statistics"]}
    sols = {s["id"]: s for s in d["solutions"]}

    assert ["t", "t/g", "t/f", "t/move"] == [s["path"] for s in d["stages"]]
    assert [0, 0, 0] == [stages[p]["parent"] for p in ("t/g", "t/f", "t/move")]
    assert ("propagator", "forward") == (stages["t/f"]["kind"], stages["t/f"]["direction"])
    assert ("reads", "writes") == (
        stages["t/f"]["interface"]["start"],
        stages["t/f"]["interface"]["end"],
    )
    assert (1, 1) == (stats[stages["t/f"]["id"]]["solved"], stats[stages["t/f"]["id"]]["failed"])
    failure = sols[stats[stages["t/f"]["id"]]["failures"][0]]
    assert (None, True, "scripted failure") == (
        failure["cost"],
        failure["failed"],
        failure["comment"],
    )
    top = sols[d["task_solutions"][0]]
    assert ("sequence", 3) == (top["type"], len(top["children"]))
    leaf = sols[top["children"][2]]
    assert ["j"] == leaf["trajectory"]["joint_names"]
    assert {s["id"] for s in d["states"]} >= {leaf["start"], leaf["end"]}
    assert "exhausted" == d["result"]["reason"]
    assert len(task.all_solutions) == len(d["solutions"])


def test_solutions_flatten_to_sub_trajectories_in_time_order():
    """A task solution lists its sub-trajectories in execution order, each with its stage."""
    task = Task("t", GeneratorMock("g", [1.0]), ForwardMock("a", [2.0]), ForwardMock("b", [3.0]))
    task.plan()

    parts = list(task.solutions[0].sub_trajectories())

    assert ["g", "a", "b"] == [p.creator.name for p in parts]
    assert [1.0, 2.0, 3.0] == costs_of(parts)
    assert isinstance(parts[0], SubTrajectory)
