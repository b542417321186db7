"""Tests of straight-line Cartesian motion (tamp.motion.cartesian)."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import frame_pose, frame_poses_batch
from tamp.core.scene import Scene
from tamp.core.transforms import rotation_about
from tamp.errors import InputError
from tamp.motion.cartesian import cartesian_path, cartesian_relative
from tamp.motion.interpolation import MotionStatus

TABLE_TOP = 0.125  # m: the table below is 5 cm thick, centred at 0.1 m


def _dense(path: np.ndarray, per_segment: int = 10) -> np.ndarray:
    """The joint-space segments of a path sampled ``per_segment`` times each."""
    t = np.linspace(0.0, 1.0, per_segment + 1)[:-1, None]
    rows = [path[k] + t * (path[k + 1] - path[k]) for k in range(len(path) - 1)]
    return np.vstack([*rows, path[-1:]])


def test_approach_keeps_the_tool_on_the_line(panda, table_checker) -> None:
    """A 10 cm approach above a table keeps the tool frame within 1 mm of the line, also
    between waypoints, without turning it, and every state is collision-free."""
    q = panda.named_pose("ready")
    X0 = frame_pose(panda, q, "panda_tool")
    axis = X0[:3, 2]  # the tool's approach axis (pointing down at "ready")

    result = cartesian_relative(
        panda, table_checker, q, direction=(0, 0, 1), distance=0.1, reference="frame"
    )
    X = frame_poses_batch(panda, _dense(result.path), "panda_tool")
    offset = X[:, :3, 3] - X0[:3, 3]
    along = offset @ axis
    off_line = np.linalg.norm(offset - np.outer(along, axis), axis=1)
    turn = np.array([np.linalg.norm(R - X0[:3, :3]) for R in X[:, :3, :3]])

    assert result
    assert MotionStatus.SUCCESS == result.status
    assert off_line.max() < 1e-3
    assert turn.max() < 1e-3
    assert 0.1 == pytest.approx(along[-1], abs=1e-5)
    assert (np.diff(along) >= -1e-9).all()
    assert table_checker.check_path(result.path)


def test_move_into_the_table_stops_before_it_and_names_the_pair(panda, table_checker) -> None:
    """A 50 cm move down into the table stops at the last free step and names the pair."""
    q = panda.named_pose("ready")

    result = cartesian_relative(panda, table_checker, q, direction=(0, 0, -1), distance=0.5)
    z_end = frame_pose(panda, result.path[-1], "panda_tool")[2, 3]

    assert not result
    assert MotionStatus.COLLISION == result.status
    assert "table" == result.pair[1]
    assert result.pair[0].startswith("panda_")
    assert 0.0 < result.fraction < 1.0
    assert z_end > TABLE_TOP
    assert table_checker.check_path(result.path)
    assert "table" in result.message


def test_min_fraction_decides_success(panda, table_checker) -> None:
    """A blocked move succeeds when the fraction achieved reaches min_fraction."""
    q = panda.named_pose("ready")

    blocked = cartesian_relative(
        panda, table_checker, q, direction=(0, 0, -1), distance=0.5, min_fraction=0.2
    )

    assert blocked.fraction >= 0.2
    assert blocked
    assert MotionStatus.COLLISION == blocked.status


def test_move_to_a_pose_with_rotation(panda, table_checker) -> None:
    """Moving to a pose 5 cm away turned 0.4 rad ends at that pose."""
    q = panda.named_pose("ready")
    X0 = frame_pose(panda, q, "panda_tool")
    X_goal = X0.copy()
    X_goal[:3, 3] += (0.0, 0.05, 0.03)
    X_goal[:3, :3] = rotation_about([1.0, 0.0, 0.0], 0.4) @ X0[:3, :3]

    result = cartesian_path(panda, table_checker, q, X_goal)
    X_end = frame_pose(panda, result.path[-1], "panda_tool")

    assert result
    np.testing.assert_allclose(X_goal[:3, 3], X_end[:3, 3], atol=1e-5)
    np.testing.assert_allclose(X_goal[:3, :3], X_end[:3, :3], atol=1e-4)


def test_tilt_about_the_tool_axis_stops_at_the_joint_limit(panda) -> None:
    """Turning the tool 2.7 rad about its axis runs joint 7 into its limit, named."""
    checker = CollisionChecker(panda, Scene())
    q = panda.named_pose("ready")

    result = cartesian_relative(panda, checker, q, twist=(0, 0, 0, 0, 0, 2.7), reference="frame")

    assert not result
    assert MotionStatus.JOINT_LIMIT == result.status
    assert "panda_joint7" == result.joint
    assert 0.5 < result.fraction < 1.0
    assert all(panda.within_limits(q_k) for q_k in result.path)


def test_unreachable_pose_fails_with_a_reason(panda) -> None:
    """A goal 5 m away ends with a failure and a reason, not an endless loop."""
    checker = CollisionChecker(panda, Scene())
    q = panda.named_pose("ready")

    result = cartesian_relative(panda, checker, q, direction=(0, 1, 0), distance=5.0)

    assert not result
    assert result.status in (
        MotionStatus.IK_FAILURE,
        MotionStatus.JOINT_JUMP,
        MotionStatus.JOINT_LIMIT,
    )
    assert result.fraction < 0.5
    assert result.message


def test_start_in_collision_is_reported(panda, table_checker) -> None:
    """A start inside the table fails at once, naming the pair."""
    q = panda.named_pose("ready")
    q[1] += 1.2
    assert not table_checker.is_valid(q)

    result = cartesian_relative(panda, table_checker, q, direction=(0, 0, 1), distance=0.1)

    assert MotionStatus.INVALID_START == result.status
    assert "table" in result.pair


@pytest.mark.parametrize(
    "kwargs",
    [
        {"direction": (0.0, 0.0, 0.0), "distance": 0.1},
        {"direction": (0.0, 0.0, 1.0), "distance": -0.1},
        {"direction": (0.0, 0.0, 1.0)},
        {"direction": (0.0, 1.0), "distance": 0.1},
        {"twist": (0.0, 0.0, 0.1)},
        {"direction": (0.0, 0.0, 1.0), "distance": 0.1, "step": 0.0},
        {"direction": (0.0, 0.0, 1.0), "distance": 0.1, "max_joint_jump": -1.0},
        {"direction": (0.0, 0.0, 1.0), "distance": 0.1, "min_fraction": 1.5},
        {"direction": (0.0, 0.0, 1.0), "distance": 0.1, "reference": "tool"},
        {"direction": (0.0, 0.0, 1.0), "distance": 100.0, "step": 1e-4},
    ],
)
def test_bad_input_raises_input_error(panda, table_checker, kwargs) -> None:
    """Zero directions, negative distances, bad steps and the like raise InputError."""
    q = panda.named_pose("ready")
    with pytest.raises(InputError):
        cartesian_relative(panda, table_checker, q, **kwargs)
