"""Tests of the path cost terms (tamp.motion.costs)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tamp.core.kinematics import frame_pose
from tamp.errors import InputError
from tamp.motion.cartesian import cartesian_relative
from tamp.motion.costs import clearance, duration, frame_path_length, joint_path_length
from tamp.motion.trajectory import JointTrajectory


def test_joint_path_length_sums_euclidean_steps() -> None:
    """The joint length of a path is the sum of its steps' Euclidean norms."""
    path = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 5.0]])

    assert 6.0 == joint_path_length(path)
    assert 3.0 == joint_path_length(path, joints=[0])
    assert 12.0 == joint_path_length(path, weights=[2.0, 2.0])


def test_frame_path_length_of_a_straight_approach(panda, table_checker) -> None:
    """A 10 cm Cartesian approach moves the tool frame 10 cm and does not turn it."""
    q = panda.named_pose("ready")
    result = cartesian_relative(panda, table_checker, q, direction=(0, 0, -1), distance=0.1)

    travel = frame_path_length(panda, result.path)

    assert "panda_tool" == travel.frame
    assert 0.1 == pytest.approx(travel.translation, abs=1e-4)
    assert 0.0 == pytest.approx(travel.rotation, abs=1e-3)


def test_clearance_matches_the_checker_distance_at_each_state(panda, table_checker) -> None:
    """The clearance of a path is the smallest checker distance over its sampled states."""
    q0 = panda.named_pose("ready")
    q1 = q0.copy()
    q1[1] += 0.4
    path = np.array([q0, q1])
    states = table_checker.motion_states(q0, q1, 0.01)
    expected = min(table_checker.distance(q).distance for q in states)

    result = clearance(path, table_checker, resolution=0.01)

    assert expected == pytest.approx(result.distance, abs=1e-9)
    assert "table" in result.pair
    assert 0 == result.segment
    assert len(states) == result.states


def test_clearance_without_self_pairs_only_counts_the_world(panda, table_checker) -> None:
    """include_self=False reports the nearest world object, never a robot-robot pair."""
    q = panda.named_pose("ready")
    world_only = min(table_checker.distance(q, include_self=False).distance, math.inf)

    result = clearance(q[None, :], table_checker, include_self=False)

    assert world_only == pytest.approx(result.distance, abs=1e-9)
    assert "table" == result.name_b


def test_clearance_cutoff_reports_infinity_beyond_it(panda, table_checker) -> None:
    """Nothing closer than the cutoff: the clearance is inf and names no pair."""
    q = panda.named_pose("ready")
    nearest = table_checker.distance(q).distance

    result = clearance(q[None, :], table_checker, cutoff=nearest - 1e-3)

    assert math.isinf(result.distance)
    assert ("", "") == result.pair


def test_clearance_is_negative_in_collision(panda, table_checker) -> None:
    """A state that penetrates the table has a negative clearance naming the table."""
    q = panda.named_pose("ready")
    result = cartesian_relative(panda, table_checker, q, direction=(0, 0, -1), distance=0.5)
    q_in = result.path[-1].copy()
    # push on into the table by joint motion: lower the shoulder
    q_in[1] += 0.5
    assert not table_checker.is_valid(q_in)

    cl = clearance(q_in[None, :], table_checker)

    assert cl.distance < 0
    assert "table" == cl.name_b


def test_duration_of_a_trajectory() -> None:
    """duration is the time of the last sample."""
    traj = JointTrajectory.from_path(np.zeros((3, 1)), [0.0, 0.5, 1.25])

    assert 1.25 == duration(traj)


def test_bad_paths_raise_input_error(panda) -> None:
    """An empty path or a path of the wrong width is refused with InputError."""
    with pytest.raises(InputError):
        joint_path_length(np.zeros((0, 3)))
    with pytest.raises(InputError):
        frame_path_length(panda, np.zeros((2, 3)))


def test_frame_path_length_of_a_rotation(panda, table_checker) -> None:
    """Turning the tool about its own axis by 0.5 rad reports 0.5 rad and no travel."""
    q = panda.named_pose("ready")
    result = cartesian_relative(
        panda, table_checker, q, twist=(0, 0, 0, 0, 0, 0.5), reference="frame"
    )
    X0 = frame_pose(panda, q, "panda_tool")

    travel = frame_path_length(panda, result.path)

    assert result
    assert 0.5 == pytest.approx(travel.rotation, abs=1e-3)
    assert 0.0 == pytest.approx(travel.translation, abs=1e-4)
    assert X0[2, 3] == pytest.approx(frame_pose(panda, result.path[-1], "panda_tool")[2, 3])
