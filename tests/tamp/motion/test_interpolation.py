"""Tests of checked joint interpolation and gripper motions (tamp.motion.interpolation)."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.errors import InputError
from tamp.motion.interpolation import MotionStatus, gripper_motion, interpolate


def test_free_interpolation_completes_with_the_ends(panda, table_checker) -> None:
    """A free joint move succeeds and its path runs from the start to the goal."""
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[0] += 0.5

    result = interpolate(panda, table_checker, q0, q1, max_step=0.1)

    assert result
    assert MotionStatus.SUCCESS == result.status
    assert 1.0 == result.fraction
    np.testing.assert_array_equal(q0, result.path[0])
    np.testing.assert_allclose(q1, result.path[-1])
    assert np.abs(np.diff(result.path, axis=0)).max() <= 0.1 + 1e-12


def test_gripper_opens_and_closes_holding_the_arm(panda, table_checker) -> None:
    """Closing the gripper moves only the finger joints, to their closed values."""
    q = panda.named_pose("ready")
    arm = panda.group_indices("arm")

    closed = gripper_motion(panda, table_checker, q, "closed")
    opened = gripper_motion(panda, table_checker, closed.path[-1], "open")

    assert closed and opened
    assert [0.0, 0.0] == closed.path[-1][panda.group_indices("hand")].tolist()
    assert [0.04, 0.04] == opened.path[-1][panda.group_indices("hand")].tolist()
    np.testing.assert_array_equal(q[arm], closed.path[-1][arm])


def test_closing_on_an_object_stops_at_it(panda) -> None:
    """Closing the fingers on a block between them stops before the block, naming it."""
    from tamp.core.kinematics import frame_pose

    q = panda.named_pose("ready")
    X_WT = frame_pose(panda, q, "panda_tool")
    block = WorldObject("block", Box((0.03, 0.03, 0.03)), X_WT)
    checker = CollisionChecker(panda, Scene([block]))
    assert checker.is_valid(q)

    result = gripper_motion(panda, checker, q, "closed")

    assert not result
    assert MotionStatus.COLLISION == result.status
    assert "block" in result.pair
    assert 0.0 < result.fraction < 1.0
    assert checker.is_valid(result.path[-1])
    # a 3 cm block stops 8 cm fingers at about 1.5 cm per finger
    assert result.path[-1][panda.group_indices("hand")].min() > 0.014


def test_move_into_the_table_stops_before_it(panda, table_checker) -> None:
    """A joint move that would hit the table stops at the last free state and names it."""
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[1] += 1.2  # shoulder forward and down into the table

    result = interpolate(panda, table_checker, q0, q1)

    assert not result
    assert MotionStatus.COLLISION == result.status
    assert "table" == result.pair[1]
    assert 0.0 < result.fraction < 1.0
    assert table_checker.check_path(result.path)


def test_goal_outside_the_limits_is_a_joint_limit_failure(panda, table_checker) -> None:
    """A goal beyond a joint limit is refused as a result naming the joint."""
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[3] = 1.0  # panda_joint4's upper limit is about -0.07 rad

    result = interpolate(panda, table_checker, q0, q1)

    assert not result
    assert MotionStatus.JOINT_LIMIT == result.status
    assert "panda_joint4" == result.joint


def test_start_in_collision_is_reported(panda, table_checker) -> None:
    """A start that collides is reported with the pair, with no motion."""
    q0 = panda.named_pose("ready")
    q0[1] += 1.2
    assert not table_checker.is_valid(q0)

    result = interpolate(panda, table_checker, q0, panda.named_pose("ready"))

    assert MotionStatus.INVALID_START == result.status
    assert "table" in result.pair
    assert 1 == len(result.path)


def test_bad_input_raises(panda, table_checker) -> None:
    """Vectors of the wrong size, bad steps and unknown gripper targets raise InputError."""
    q = panda.named_pose("ready")
    with pytest.raises(InputError):
        interpolate(panda, table_checker, q[:7], q)
    with pytest.raises(InputError):
        interpolate(panda, table_checker, q, q, resolution=0.0)
    with pytest.raises(InputError):
        interpolate(panda, table_checker, q, q, max_step=-1.0)
    with pytest.raises(InputError):
        gripper_motion(panda, table_checker, q, "half")
    with pytest.raises(InputError):
        gripper_motion(panda, table_checker, q, [0.01])
