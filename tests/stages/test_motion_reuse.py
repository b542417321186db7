"""Task.plan(reuse=MotionReuse()): successful motions kept across runs of different stage trees
(stages.stage_jobs.MotionReuse), as the pipeline's feedback rounds use it."""

from __future__ import annotations

import numpy as np
import pytest

from stages import MotionReuse, Task
from stages.builtin import Connect, FixedState, set_robot
from stages.solvers import JointInterpolationPlanner, SamplingPlanner, SolverResult
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.state import RobotState
from tamp.core.transforms import translation
from tamp.motion.status import MotionStatus

#: a safety stop only: every plan here ends when its one pair has been tried
BUDGET_S = 120.0


@pytest.fixture(scope="module")
def panda() -> RobotModel:
    return load_robot("panda")


def _task(panda: RobotModel, solver, *, name: str = "move", shift: float = 0.3) -> Task:
    """Two fixed arm states over a table and a Connect between them, built anew each call."""
    scene = Scene.from_objects(
        WorldObject("table", Box((0.6, 1.0, 0.2)), translation((0.5, 0.0, 0.1)), role="support")
    )
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[panda.group_indices("arm")[0]] += shift
    task = Task(
        "reuse",
        FixedState("a", RobotState(scene, q0, panda.joint_names)),
        Connect(name, solver),
        FixedState("b", RobotState(scene, q1, panda.joint_names)),
    )
    set_robot(task, panda)
    return task


def _positions(result) -> list[np.ndarray]:
    subs = result.solutions[0].sub_trajectories()
    return [s.trajectory.positions for s in subs if s.trajectory is not None]


def test_the_same_motion_in_a_new_tree_is_not_planned_again(panda):
    """A second tree with the same stages and inputs takes the first run's motion: one kept,
    one handed out, the same trajectory."""
    reuse = MotionReuse()
    first = _task(panda, SamplingPlanner()).plan(1, timeout=BUDGET_S, seed=0, reuse=reuse)
    assert first and 1 == reuse.kept and 0 == reuse.hits

    second = _task(panda, SamplingPlanner()).plan(1, timeout=BUDGET_S, seed=0, reuse=reuse)

    assert second and 1 == reuse.hits
    a, b = _positions(first), _positions(second)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


@pytest.mark.parametrize(
    "changed",
    [
        {"name": "another move"},  # another stage (its path)
        {"shift": 0.25},  # another goal state
    ],
)
def test_another_stage_or_other_inputs_plan_again(panda, changed):
    reuse = MotionReuse()
    assert _task(panda, JointInterpolationPlanner()).plan(1, timeout=BUDGET_S, reuse=reuse)

    again = _task(panda, JointInterpolationPlanner(), **changed)
    assert again.plan(1, timeout=BUDGET_S, reuse=reuse)

    assert 0 == reuse.hits and 2 == reuse.kept


def test_a_failure_is_not_kept():
    """A failed motion may have failed for its budget: it is planned again next time."""
    reuse = MotionReuse()
    reuse.keep(
        b"k",
        SolverResult(
            False, None, np.zeros((1, 9)), "no path in 0.1 s", status=MotionStatus.TIMEOUT
        ),
    )

    assert reuse.get(b"k") is None and 0 == reuse.kept


def test_the_motion_keys_do_not_depend_on_where_the_goal_classes_live() -> None:
    """A solver call's key (and so its job seed) is made from the goal's class name and
    values, not its pickle: moving a goal class to another module leaves every seed as it
    was; other values give other keys."""
    from stages.solvers import JointGoal, RelativeGoal
    from stages.stage_jobs import MotionInputs

    class _State:
        def __init__(self, q):
            self.q = np.asarray(q, dtype=float)
            self.scene = Scene([])

    a = MotionInputs.of(_State([0.0, 1.0]), JointGoal(np.array([1.0, 2.0])), "arm", ())
    b = MotionInputs.of(_State([0.0, 1.0]), JointGoal(np.array([1.0, 2.0])), "arm", ())
    c = MotionInputs.of(_State([0.0, 1.0]), JointGoal(np.array([1.0, 2.5])), "arm", ())
    d = MotionInputs.of(
        _State([0.0, 1.0]), RelativeGoal("tool", (0, 0, 1), 0.1), "arm", (("min_fraction", 0.5),)
    )

    assert a == b
    assert a.goal_options != c.goal_options
    assert b"stages" not in a.goal_options and b"stages" not in d.goal_options
    assert b"JointGoal" in a.goal_options and b"RelativeGoal" in d.goal_options
