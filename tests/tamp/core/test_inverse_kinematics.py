"""Inverse kinematics: round trips on random reachable poses, distinct solutions, collision
filtering and unreachable poses; the round trips, determinism and distinct solutions for every
built-in robot (its tool frame and default group from its config), the rest on the Panda."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import frame_pose, frame_poses_batch, solve_ik
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose, quat_wxyz_from_rotation
from tamp.errors import InfeasibleError, InputError


def _rotation_error(R_a: np.ndarray, R_b: np.ndarray) -> float:
    cos = np.clip((np.trace(R_a.T @ R_b) - 1.0) / 2.0, -1.0, 1.0)
    return float(np.arccos(cos))


def _tool(robot: RobotModel) -> str:
    """The tool frame of the robot's end effector, as its config names it."""
    return robot.end_effector().tool_frame.name


def test_ik_round_trips_on_1000_random_reachable_poses(builtin_robot: RobotModel) -> None:
    """IK reaches 1,000 poses made by FK of random joint vectors of the default group, within
    0.1 mm and 1 mrad, inside the joint limits, and moves no joint outside that group."""
    robot, tool = builtin_robot, _tool(builtin_robot)
    rng = np.random.default_rng(2024)
    Q = robot.sample_q(rng, group=robot.default_group, size=1000)
    others = np.setdiff1d(np.arange(robot.nq), robot.group_indices(robot.default_group))
    targets = frame_poses_batch(robot, Q, tool)
    failures = 0
    for i, X in enumerate(targets):
        result = solve_ik(robot, tool, X, rng=i)
        if not result:
            failures += 1
            continue
        X_found = frame_pose(robot, result.q, tool)
        assert np.linalg.norm(X_found[:3, 3] - X[:3, 3]) <= 1e-4 + 1e-9
        assert _rotation_error(X_found[:3, :3], X[:3, :3]) <= 1e-3 + 1e-9
        assert robot.within_limits(result.q)
        assert np.array_equal(robot.neutral()[others], result.q[others])
    assert failures <= 10  # >= 99% success


def test_ik_is_deterministic_for_a_seed(builtin_robot: RobotModel) -> None:
    """The same seed gives the same solution."""
    robot, tool = builtin_robot, _tool(builtin_robot)
    q = robot.sample_q(np.random.default_rng(1), group=robot.default_group)
    X = frame_pose(robot, q, tool)
    a = solve_ik(robot, tool, X, rng=5, q_seed=robot.named_pose("ready"))
    b = solve_ik(robot, tool, X, rng=5, q_seed=robot.named_pose("ready"))
    assert np.array_equal(a.q, b.q)


def test_ik_returns_distinct_solutions(builtin_robot: RobotModel) -> None:
    """Several solutions of one pose are at least `min_distance` apart and all reach it."""
    robot, tool = builtin_robot, _tool(builtin_robot)
    X = frame_pose(robot, robot.named_pose("ready"), tool)
    result = solve_ik(robot, tool, X, max_solutions=6, min_distance=0.3, rng=0)
    assert len(result.solutions) >= 3
    arm = robot.group_indices(robot.default_group)
    for i, a in enumerate(result.solutions):
        assert np.linalg.norm(frame_pose(robot, a.q, tool)[:3, 3] - X[:3, 3]) < 1e-4
        for b in result.solutions[i + 1 :]:
            assert np.linalg.norm((a.q - b.q)[arm]) >= 0.3


def test_ik_collision_filter_skips_colliding_solutions(panda: RobotModel) -> None:
    """With a checker, every returned solution is collision-free."""
    X = make_pose((0.5, 0.0, 0.3), quat_wxyz_from_rotation(np.diag([1.0, -1.0, -1.0])))
    scene = Scene([WorldObject("post", Box((0.06, 0.06, 0.5)), make_pose((0.35, 0.15, 0.25)))])
    checker = CollisionChecker(panda, scene)
    result = solve_ik(panda, "panda_tool", X, checker=checker, max_solutions=4, rng=1)
    assert result
    assert all(checker.is_valid(s.q) for s in result.solutions)


def test_unreachable_pose_gives_an_empty_result_with_a_reason(panda: RobotModel) -> None:
    """A pose 3 m away yields no solution, a reason, and `.q` raises InfeasibleError."""
    result = solve_ik(panda, "panda_tool", make_pose((3.0, 0.0, 0.5)), max_attempts=5)
    assert not result
    assert "out of reach" in result.reason
    with pytest.raises(InfeasibleError):
        _ = result.q


def test_position_only_ik_ignores_orientation(panda: RobotModel) -> None:
    """Position-only IK reaches a point whatever the orientation of the target."""
    X = make_pose((0.4, 0.3, 0.5), (0.3, 0.4, 0.5, 0.7))
    result = solve_ik(panda, "panda_tool", X, position_only=True)
    assert result
    assert np.linalg.norm(frame_pose(panda, result.q, "panda_tool")[:3, 3] - X[:3, 3]) < 1e-4


def test_ik_bad_input(panda: RobotModel) -> None:
    """A non-pose target, an unknown frame or a bad tolerance raises InputError."""
    with pytest.raises(InputError):
        solve_ik(panda, "panda_tool", np.eye(3))
    with pytest.raises(InputError):
        solve_ik(panda, "nowhere", np.eye(4))
    with pytest.raises(InputError):
        solve_ik(panda, "panda_tool", np.eye(4), position_tolerance=-1.0)
