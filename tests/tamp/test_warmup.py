"""The warm-up compiles what planning runs: no kernel specialises again inside a budget."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import checker_for
from tamp.core.collision import kernels as collision_kernels
from tamp.core.robot_model import load_robot
from tamp.core.scene import Scene
from tamp.core.state import RobotState
from tamp.warmup import warm_up


def _signatures() -> dict[str, set[str]]:
    kernels = ("classify_batch", "motion_begin")
    return {k: {str(s) for s in getattr(collision_kernels, k).signatures} for k in kernels}


@pytest.mark.parametrize("robot_name", ["panda", "xarm6"])
def test_checks_with_frozen_states_need_no_new_specialisation(robot_name: str) -> None:
    """Stages pass frozen joint vectors (a RobotState's ``q``), with a fresh goal beside them
    (the gripper's interpolation); after the warm-up such checks use the specialisations it
    made: on a cold cache the xArm's plan compiled 57 s of kernels inside its budget."""
    robot = load_robot(robot_name)
    warm_up(robot)
    before = _signatures()
    state = RobotState(Scene(), robot.named_pose("ready"), robot.joint_names)
    checker = checker_for(robot, state.scene)
    goal = np.array(state.q, dtype=float)
    goal[0] += 0.1

    checker.is_valid(state.q)
    checker.check_motion(state.q, goal, ordered=True, name_pair=True)

    assert not state.q.flags.writeable
    assert before == _signatures()
