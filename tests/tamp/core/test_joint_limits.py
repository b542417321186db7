"""States outside the joint limits are invalid: every validity check refuses them and names the
joint, unless the caller asks for the geometry alone (``limits=False``); states within the
limits are checked as before."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import LIMIT_TOLERANCE, CollisionChecker
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene

FINGERS_OUT = "panda_finger_joint1 = 0.24 is outside [0, 0.04]"


def _fingers_out(panda: RobotModel) -> np.ndarray:
    """The `ready` pose with both fingers at 0.24 m (their limit is 0.04 m): free of
    collision, outside the limits."""
    q = panda.named_pose("ready")
    q[7:9] = 0.24
    return q


@pytest.mark.parametrize("use_filter", [True, False])
def test_a_state_outside_the_limits_is_invalid(panda: RobotModel, use_filter: bool) -> None:
    """is_valid and is_valid_exact refuse fingers at 0.24 m, limit_violation names the joint,
    its value and its limits, and limits=False accepts the (collision-free) state."""
    checker = CollisionChecker(panda, Scene(), use_filter=use_filter)
    q = _fingers_out(panda)

    assert not checker.is_valid(q)
    assert not checker.is_valid_exact(q)
    assert FINGERS_OUT in checker.limit_violation(q)
    assert "panda_finger_joint2 = 0.24" in checker.limit_violation(q)
    assert 2 == checker.stats.outside_limits
    assert checker.is_valid(q, limits=False)
    assert checker.is_valid_exact(q, limits=False)
    assert [] == checker.colliding_pairs(q)


def test_a_revolute_joint_beyond_its_limit_is_named(panda: RobotModel) -> None:
    """A revolute joint past its limit is named with its value and limits (rad)."""
    checker = CollisionChecker(panda, Scene())
    q = panda.named_pose("ready")
    q[3] = 0.3  # panda_joint4's upper limit is 0 rad

    assert not checker.is_valid(q)
    assert "panda_joint4 = 0.3 is outside [-3.142, 0]" == checker.limit_violation(q)
    assert checker.is_valid(q, limits=False)


def test_the_batch_check_refuses_rows_outside_the_limits(panda: RobotModel) -> None:
    """is_valid_batch is False for the rows outside the limits and, with limits=False, gives
    the geometry's verdict for every row; rows within the limits get the same verdict both
    ways."""
    checker = CollisionChecker(panda, Scene())
    folded = panda.named_pose("ready")
    folded[1], folded[3] = 1.8, -3.0  # within the limits, the hand in the base
    joint4_out = panda.named_pose("ready")
    joint4_out[3] = 0.3
    Q = np.stack([panda.named_pose("ready"), _fingers_out(panda), folded, joint4_out])

    assert [True, False, False, False] == checker.is_valid_batch(Q).tolist()
    assert [True, True, False, True] == checker.is_valid_batch(Q, limits=False).tolist()
    assert checker.limit_violation(Q[0]) is None
    assert FINGERS_OUT in checker.limit_violation(Q[1])


@pytest.mark.parametrize("continuous", [False, True])
def test_a_motion_with_an_end_outside_the_limits_is_refused(
    panda: RobotModel, continuous: bool
) -> None:
    """check_motion(q, q + 0.2) refuses the fingers moved to 0.24 m, discrete or continuous,
    with or without the start checked, naming the end and the joint; a start outside the
    limits is named as the start; limits=False accepts the motion."""
    checker = CollisionChecker(panda, Scene())
    q = panda.named_pose("ready")
    q_out = q + 0.2

    for check_start in (True, False):
        result = checker.check_motion(q, q_out, continuous=continuous, check_start=check_start)

        assert not result
        assert result.reason.startswith(f"motion end: {FINGERS_OUT}")
        assert 0 == result.states_checked
        assert 0.0 == result.last_valid
        np.testing.assert_array_equal(q_out, result.q_invalid)
    backwards = checker.check_motion(q_out, q, continuous=continuous, name_pair=True)
    assert not backwards
    assert backwards.reason.startswith(f"motion start: {FINGERS_OUT}")
    assert backwards.pair is None
    assert checker.check_motion(q, q_out, continuous=continuous, limits=False)


def test_a_path_with_a_waypoint_outside_the_limits_is_refused(panda: RobotModel) -> None:
    """check_path names the first waypoint outside the limits and its joint; limits=False
    checks the geometry alone."""
    checker = CollisionChecker(panda, Scene())
    q = panda.named_pose("ready")
    path = np.stack([q, q + 0.05, _fingers_out(panda), q])

    result = checker.check_path(path)

    assert not result
    assert result.reason.startswith("waypoint 1: panda_finger_joint1 = 0.09 is outside")
    assert not checker.check_path(path[2:3])
    assert checker.check_path(path, limits=False)


def test_states_within_the_limits_are_unaffected(panda: RobotModel, clutter: Scene) -> None:
    """On random states and motions within the limits in clutter (and on states at the
    limits, up to the tolerance), every check gives the geometry's verdict."""
    checker = CollisionChecker(panda, clutter)
    rng = np.random.default_rng(3)
    Q = panda.sample_q(rng, size=300)
    Q[:20] = panda.lower
    Q[20:40] = panda.upper + 0.5 * LIMIT_TOLERANCE
    geometry = checker.is_valid_batch(Q, limits=False)

    assert 0.1 < geometry.mean() < 0.95
    np.testing.assert_array_equal(geometry, checker.is_valid_batch(Q))
    np.testing.assert_array_equal(geometry, [checker.is_valid(q) for q in Q])
    np.testing.assert_array_equal(geometry[:60], [checker.is_valid_exact(q) for q in Q[:60]])
    assert all(checker.limit_violation(q) is None for q in Q)
    for q0, q1 in zip(Q[40:100:2], Q[41:100:2], strict=True):
        for continuous in (False, True):
            expected = checker.check_motion(q0, q1, continuous=continuous, limits=False)
            actual = checker.check_motion(q0, q1, continuous=continuous)
            assert (expected.valid, expected.states_checked) == (
                actual.valid,
                actual.states_checked,
            )
    assert 0 == checker.stats.outside_limits


def test_a_straight_motion_stays_within_the_limits_its_ends_are_within(
    panda: RobotModel,
) -> None:
    """The law the motion checks rely on: along a straight joint-space motion whose two ends
    are within the limits, every state is within them (each joint moves monotonically)."""
    rng = np.random.default_rng(0)
    Q0, Q1 = panda.sample_q(rng, size=200), panda.sample_q(rng, size=200)
    t = rng.uniform(0.0, 1.0, size=(200, 1))

    Q = Q0 + t * (Q1 - Q0)

    assert all(panda.within_limits(q, LIMIT_TOLERANCE) for q in Q)
