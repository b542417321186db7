"""Motion for every built-in robot (issue 21): a Cartesian approach along the end effector's
configured approach axis, a Cartesian move stopped by a table, and RRT-Connect over a block,
each in a scene placed around the robot's own tool at its ``ready`` pose, so that the Panda
and the xArm 6 (with its mimic-joint gripper) get the same problems at their own reach. The
tool frame and the group come from each robot's config."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import frame_pose, frame_poses_batch
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose
from tamp.motion.cartesian import cartesian_relative
from tamp.motion.planning import PlanningProblem, plan
from tamp.motion.status import MotionStatus


@pytest.fixture(scope="module", params=["panda", "xarm6"])
def robot(request) -> RobotModel:
    return load_robot(request.param)


def _ready_tool(robot: RobotModel) -> tuple[np.ndarray, np.ndarray, str]:
    """``(q_ready, X_WT, tool frame)``: the ready pose and the tool's pose there."""
    q = robot.named_pose("ready")
    tool = robot.end_effector().tool_frame.name
    return q, frame_pose(robot, q, tool), tool


def test_an_approach_moves_along_the_configured_axis(robot: RobotModel, helpers) -> None:
    """10 cm along the config's approach axis in the tool frame: the tool stays within 1 mm
    of that line, does not turn, ends 10 cm along it, and the path passes the dense check."""
    q, X0, tool = _ready_tool(robot)
    axis = X0[:3, :3] @ np.asarray(robot.end_effector().approach_axis)
    checker = CollisionChecker(robot, Scene())

    result = cartesian_relative(
        robot,
        checker,
        q,
        direction=robot.end_effector().approach_axis,
        distance=0.1,
        reference="frame",
    )
    t = np.linspace(0.0, 1.0, 11)[:-1, None]
    path = result.path
    dense = np.vstack([*(path[k] + t * (path[k + 1] - path[k]) for k in range(len(path) - 1)),
                       path[-1:]])  # fmt: skip
    X = frame_poses_batch(robot, dense, tool)
    offset = X[:, :3, 3] - X0[:3, 3]
    along = offset @ axis
    off_line = np.linalg.norm(offset - np.outer(along, axis), axis=1)
    turn = np.array([np.linalg.norm(R - X0[:3, :3]) for R in X[:, :3, :3]])

    assert MotionStatus.SUCCESS == result.status, result.message
    assert off_line.max() < 1e-3
    assert turn.max() < 1e-3
    assert 0.1 == pytest.approx(along[-1], abs=1e-5)
    assert helpers.dense_exact_valid(checker, path)


def test_a_move_into_a_table_stops_before_it_and_names_the_pair(robot: RobotModel) -> None:
    """A 50 cm move straight down onto a table 10 cm below the tool stops at the last free
    step, above the table, and names the table and a link of this robot."""
    q, X0, tool = _ready_tool(robot)
    top = X0[2, 3] - 0.1
    table = WorldObject(
        "table", Box((0.3, 0.3, 0.05)), make_pose((X0[0, 3], X0[1, 3], top - 0.025))
    )
    checker = CollisionChecker(robot, Scene([table]))
    assert checker.is_valid(q)

    result = cartesian_relative(robot, checker, q, direction=(0, 0, -1), distance=0.5)

    assert not result
    assert MotionStatus.COLLISION == result.status
    assert "table" == result.pair[1]
    assert result.pair[0] == robot.check_link(result.pair[0])
    assert 0.0 < result.fraction < 0.2 + 1e-9
    assert frame_pose(robot, result.path[-1], tool)[2, 3] > top - 0.05
    assert checker.check_path(result.path)


def test_rrt_connect_plans_over_a_block(robot: RobotModel, helpers) -> None:
    """The tool down on either side of a block 5 cm taller than the ready tool height: the
    straight line collides, and RRT-Connect's path (seeds 0 and 1) passes the dense check and
    moves the default group only."""
    _, X0, _ = _ready_tool(robot)
    x, z = X0[0, 3], X0[2, 3]
    block = WorldObject("block", Box((0.3, 0.06, z + 0.05)), make_pose((x, 0.0, (z + 0.05) / 2)))
    checker = CollisionChecker(robot, Scene([block]))
    start = helpers.ik(robot, checker, (x, -0.2, z), R=X0[:3, :3])
    goal = helpers.ik(robot, checker, (x, 0.2, z), R=X0[:3, :3], seed=1)
    assert not checker.check_motion(start, goal)
    others = np.setdiff1d(np.arange(robot.nq), robot.group_indices(robot.default_group))

    for seed in (0, 1):
        result = plan(PlanningProblem(checker, start, [goal], seed=seed, time_limit=20.0))

        assert MotionStatus.SUCCESS == result.status, result.message
        assert len(result.path) > 2
        assert np.array_equal(goal, result.path[-1])
        assert (result.path[:, others] == start[others]).all()
        assert helpers.dense_exact_valid(checker, result.path)
