"""Task.plan(workers=N): stage jobs in worker processes (stages.stage_jobs, stages.worker_pool).

The determinism across N on a real task is tested in tests/tasks/test_plan_workers.py.
"""

from __future__ import annotations

import dataclasses
import os
import signal
import time
from typing import Any

import numpy as np
import pytest

from stages import Generator, Task
from stages.builtin import Connect, FixedState, MoveTo, set_robot
from stages.solvers import JointInterpolationPlanner
from stages.solvers.goals import RelativeGoal
from stages.stage_jobs import MotionInputs, _value_bytes, job_identity
from stages.testing import FaultySolver
from stages.worker_pool import scene_from_value, scene_to_value, worker_pool
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder
from tamp.core.state import RobotState
from tamp.core.transforms import translation
from tamp.errors import InputError

#: a safety stop only: every plan here ends when its one pair has been tried
BUDGET_S = 120.0


@pytest.fixture(scope="module")
def panda() -> RobotModel:
    return load_robot("panda")


def _scene() -> Scene:
    return Scene.from_objects(
        WorldObject("table", Box((0.6, 1.0, 0.2)), translation((0.5, 0.0, 0.1)), role="support"),
        WorldObject(
            "can",
            Cylinder(0.03, 0.12),
            translation((0.5, -0.2, 0.26)),
            movable=True,
            mass=0.3,
            properties={"note": "kept"},
        ),
    )


def _connect_task(panda: RobotModel, solver) -> Task:
    """Two fixed states of the arm (the same scene) and a Connect between them."""
    scene = _scene()
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[panda.group_indices("arm")[0]] += 0.3
    task = Task(
        "connect",
        FixedState("a", RobotState(scene, q0, panda.joint_names)),
        Connect("move", solver),
        FixedState("b", RobotState(scene, q1, panda.joint_names)),
    )
    set_robot(task, panda)
    return task


def _positions(result) -> list[np.ndarray]:
    """The joint positions of every motion of the result's best solution."""
    subs = result.solutions[0].sub_trajectories()
    return [s.trajectory.positions for s in subs if s.trajectory is not None]


def _same(a: list[np.ndarray], b: list[np.ndarray]) -> bool:
    return len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_a_scene_travels_to_a_worker_as_values_exactly():
    """scene_to_value and back: the same objects, poses bit for bit, the same signature."""
    scene = _scene().allowing("can", "table")

    back = scene_from_value(scene_to_value(scene))

    assert back.collision_signature() == scene.collision_signature()
    assert list(back.objects) == list(scene.objects)
    for name, obj in scene.objects.items():
        assert np.array_equal(back.objects[name].X_WO, obj.X_WO)
        assert dict(back.objects[name].properties) == dict(obj.properties)
    assert back.allowed == scene.allowed


def test_a_jobs_identity_is_pinned():
    """A job's seed comes from the bytes of its inputs: the format is pinned, so that a change
    of the code that writes them cannot silently change every plan's random draws."""
    goal = (
        RelativeGoal("panda_hand", direction=(0.0, 0.0, 1.0), distance=0.1, reference="world"),
        (("min_fraction", None), ("scale", np.float64(0.5))),
    )
    written = _value_bytes(goal)
    assert written == (
        b"T(D(RelativeGoal,'panda_hand',T(0.0,0.0,1.0),0.1,None,'world'),"
        b"T(T('min_fraction',None),T('scale',np.float64(0.5))))"
    )
    inputs = MotionInputs("arm", np.arange(7.0).tobytes(), b"scene", written)
    assert job_identity(3, 5, inputs)[1] == 1317157732600916937


@pytest.mark.parametrize("workers", [0, -1, True, 1.5, "2"])
def test_workers_must_be_a_positive_integer(panda, workers):
    """A bad workers value is an InputError naming it, before anything runs."""
    task = _connect_task(panda, JointInterpolationPlanner())

    with pytest.raises(InputError, match="workers must be a positive integer"):
        task.plan(1, timeout=BUDGET_S, workers=workers)


def test_one_worker_plans_here_as_before(panda):
    """workers=1 (the default) uses no pool and gives what the default gives."""
    default = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S)
    one = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=1)

    assert default.jobs is None and one.jobs is None
    assert one.costs == default.costs
    assert _positions(one) and _same(_positions(one), _positions(default))


def test_two_workers_give_the_same_solution_as_one(panda):
    """The Connect's motion runs in a worker, and is the same motion."""
    one = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S)
    two = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)

    assert two.jobs is not None and (two.jobs.submitted, two.jobs.local) == (1, 0)
    assert two.costs == one.costs
    assert _positions(two) and _same(_positions(two), _positions(one))
    # the workers' processes used at least the CPU time of the job (and of loading the robot)
    pool_cpu = worker_pool(2).process_cpu_s()
    assert pool_cpu is not None and pool_cpu >= two.jobs.worker_cpu_s > 0.0
    # the planning process's own share: the peek that found the job, and taking its result
    assert two.jobs.lookahead_cpu_s > 0.0 and two.jobs.collect_cpu_s > 0.0


def test_an_error_in_a_worker_is_a_failure_of_the_stage_with_the_reason(panda):
    """A solver that raises in a worker: the Connect records a failure naming the error, and
    the plan ends normally (no traceback, no hang)."""
    task = _connect_task(panda, FaultySolver("raise"))

    result = task.plan(1, timeout=BUDGET_S, workers=2)

    move = task.find_child("move")
    assert not result
    assert result.jobs is not None and result.jobs.errors == 1
    assert [f.comment for f in move.failures] == ["arm: worker error: RuntimeError: scripted fault"]


def test_an_error_with_one_worker_is_raised_as_before(panda):
    """Without workers the solver's exception reaches the caller, as it always did."""
    task = _connect_task(panda, FaultySolver("raise"))

    with pytest.raises(RuntimeError, match="scripted fault"):
        task.plan(1, timeout=BUDGET_S)


def test_a_worker_that_dies_is_reported_and_replaced(panda):
    """A worker process that exits in the middle of a job: the stage records a failure that
    says so (with the exit code), the pool starts a new worker, and the next plan works."""
    task = _connect_task(panda, FaultySolver("exit", exit_code=7))

    result = task.plan(1, timeout=BUDGET_S, workers=2)

    move = task.find_child("move")
    assert not result
    assert result.jobs is not None and result.jobs.worker_deaths == 1
    (failure,) = move.failures
    assert "died (exit code 7)" in failure.comment
    again = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)
    assert again


class _Starts(Generator):
    """Spawns the given robot states, all in its one compute call (so that the stage after it
    has several waiting inputs, which a pass looks ahead at)."""

    def __init__(self, name: str, states: list[RobotState]) -> None:
        super().__init__(name)
        self.states = states
        self._next = 0

    def reset(self) -> None:
        super().reset()
        self._next = 0

    def can_compute(self) -> bool:
        return self._next < len(self.states)

    def compute(self) -> None:
        for state in self.states:
            self.spawn(state)
        self._next = len(self.states)


class _DrawingMove(MoveTo):
    """A MoveTo that draws a number from its own random stream before its solver call and
    writes it into its result's message (so into its solution's comment)."""

    def plan_with(self, state, goal, group, forward):
        draw = float(self.rng.random())
        result = super().plan_with(state, goal, group, forward)
        return dataclasses.replace(result, message=f"{result.message} draw {draw!r}")


def test_a_look_ahead_leaves_a_stages_random_stream_where_it_was(panda):
    """With workers the pass looks at a stage's waiting inputs before it computes them (its
    compute code runs up to the solver call): a stage that draws from its own stream there
    draws the same numbers as without workers."""

    def task() -> Task:
        scene = _scene()
        hand = panda.group_indices("hand")
        starts = []
        for k in range(3):
            q = panda.named_pose("ready")
            q[hand] = 0.01 * (k + 1)
            starts.append(RobotState(scene, q, panda.joint_names))
        t = Task(
            "draws",
            _Starts("starts", starts),
            _DrawingMove("move", "ready", JointInterpolationPlanner(), direction="forward"),
        )
        set_robot(t, panda)
        return t

    one, two = task(), task()
    one.plan(None, timeout=BUDGET_S)
    result = two.plan(None, timeout=BUDGET_S, workers=2)

    comments = [s.comment for s in one.find_child("move").solutions]
    assert len(comments) == 3 and all(" draw " in c for c in comments)
    assert result.jobs is not None and result.jobs.submitted > 0
    assert [s.comment for s in two.find_child("move").solutions] == comments


def _ik_task(panda: RobotModel) -> tuple[Task, Any, Any]:
    """A fixed state, then two alternative IK stages: one for a reachable pose (two solutions)
    and one for a pose out of reach."""
    from stages import Alternatives
    from stages.builtin import ComputeIK, GeneratePose
    from tamp.core.transforms import make_pose, rotation_about

    scene = _scene()
    fixed = FixedState("s", RobotState(scene, panda.named_pose("ready"), panda.joint_names))
    X = make_pose((0.45, 0.1, 0.45), R=rotation_about((1, 0, 0), np.pi))
    near = ComputeIK(
        "near", GeneratePose("p", fixed, pose=X), max_ik_solutions=2, min_solution_distance=0.5
    )
    far = ComputeIK("far", GeneratePose("q", fixed, pose=translation((1.5, 0.0, 0.4))))
    both = Alternatives("both")
    both.add(near, far)
    task = Task("ik", fixed, Connect("link", JointInterpolationPlanner()), both)
    set_robot(task, panda)
    return task, near, far


def test_ik_runs_as_a_job_with_the_same_solutions_and_failures(panda):
    """ComputeIK's IK goes through plan_motion: with two workers the IK calls are jobs (run in
    a worker or here), the solutions are the same joint vectors as with one, and a pose out of
    reach fails with the same reason."""
    one, near1, far1 = _ik_task(panda)
    r1 = one.plan(2, timeout=BUDGET_S)
    two, near2, far2 = _ik_task(panda)
    r2 = two.plan(2, timeout=BUDGET_S, workers=2)

    assert r1 and r2 and r2.costs == r1.costs
    q1 = [s.end.state.q for s in near1.solutions]
    q2 = [s.end.state.q for s in near2.solutions]
    assert 2 == len(q1) and _same(q1, q2)
    assert [f.comment for f in far2.failures] == [f.comment for f in far1.failures]
    assert far1.failures[0].comment.startswith("no IK solution: ")
    # the two IK calls and the link's motions: all of them jobs
    assert r2.jobs is not None and r2.jobs.submitted + r2.jobs.local >= 2 + len(r2.solutions)


idle_only = pytest.mark.skipif(not hasattr(os, "SCHED_IDLE"), reason="the system has no SCHED_IDLE")


@idle_only
def test_a_worker_lowers_itself_to_idle_priority():
    """stages.worker_process.lower_priority("idle") puts the process at SCHED_IDLE."""
    import subprocess
    import sys

    code = (
        "import os; from stages.worker_process import lower_priority; "
        "print(lower_priority('idle'), os.sched_getscheduler(0) == os.SCHED_IDLE)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["idle", "True"]


@idle_only
def test_workers_at_idle_priority_give_the_same_solution(panda, monkeypatch):
    """TAMP_WORKER_PRIORITY=idle: a pool of idle workers, and the motion is the one planned
    here (where the job ran depends on how busy the machine is: not asserted)."""
    from stages.worker_pool import worker_pool

    monkeypatch.setenv("TAMP_WORKER_PRIORITY", "idle")
    one = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S)
    two = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)

    assert worker_pool(2).priority == "idle"
    assert two.jobs is not None and two.jobs.submitted == 1
    assert two.costs == one.costs
    assert _positions(two) and _same(_positions(two), _positions(one))


def test_a_worker_that_gets_no_cpu_time_is_noticed_and_the_run_plans_on_here(panda):
    """Workers that get no CPU time (stopped here; at idle priority, every core busy with other
    programs): the scheduler stops waiting for them, plans the job itself and submits nothing
    more, and the solution is the same; the next runs do not wait for the workers until one
    delivers a job, and then use them again."""
    from stages.stage_jobs import STARVED_AFTER_S
    from stages.worker_pool import worker_pool

    one = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S)
    _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)
    pool = worker_pool(2)
    for pid in pool.pids:
        os.kill(pid, signal.SIGSTOP)
    try:
        two = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)
    finally:
        for pid in pool.pids:
            os.kill(pid, signal.SIGCONT)

    assert two.jobs is not None
    assert (two.jobs.starved, two.jobs.submitted, two.jobs.local, two.jobs.used) == (1, 1, 1, 0)
    assert two.jobs.wait_s >= STARVED_AFTER_S
    assert two.costs == one.costs
    assert _positions(two) and _same(_positions(two), _positions(one))
    assert pool.starved
    # the next run does not wait for the workers: its job, still running in a worker when the
    # Connect needs it, runs here too
    after = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)
    assert after.jobs is not None and after.jobs.starved == 0 and after.jobs.wait_s == 0.0
    assert after.costs == one.costs
    # once a worker delivers a job (the outcome is read by a later run), they are used again
    deadline = time.monotonic() + BUDGET_S  # a safety stop only
    while pool.starved and time.monotonic() < deadline:
        again = _connect_task(panda, JointInterpolationPlanner()).plan(
            1, timeout=BUDGET_S, workers=2
        )
        assert again.costs == one.costs
    assert not pool.starved
    back = _connect_task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, workers=2)
    assert back.jobs is not None
    assert (back.jobs.submitted, back.jobs.used, back.jobs.local) == (1, 1, 0)


def test_a_bad_worker_priority_is_an_input_error_naming_it(monkeypatch):
    """TAMP_WORKER_PRIORITY must name a priority; a pool's priority too."""
    from stages.worker_pool import WorkerPool, configured_priority

    monkeypatch.setenv("TAMP_WORKER_PRIORITY", "realtime")
    with pytest.raises(InputError, match="TAMP_WORKER_PRIORITY must be one of auto, idle"):
        configured_priority(2)
    with pytest.raises(InputError, match="priority must be one of auto, idle, normal"):
        WorkerPool(1, priority="high")


def test_auto_priority_is_idle_only_when_the_cores_are_fewer_than_the_processes(monkeypatch):
    """auto: idle when the workers and the planning process are more than the cores."""
    from stages.worker_pool import resolve_priority

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    assert resolve_priority("auto", 1) == "normal"
    assert resolve_priority("auto", 2) == "idle"
    monkeypatch.setattr(os, "cpu_count", lambda: 8)
    assert resolve_priority("auto", 2) == "normal"
    assert resolve_priority("normal", 7) == "normal" and resolve_priority("idle", 1) == "idle"
