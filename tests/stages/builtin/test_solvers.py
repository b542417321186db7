"""The solvers of stages.solvers: what they return for reachable, blocked and malformed
requests, timing, and the trajectory helpers."""

from __future__ import annotations

import numpy as np
import pytest

from stages.solvers import (
    CartesianPlanner,
    JointGoal,
    JointInterpolationPlanner,
    PoseGoal,
    RelativeGoal,
    SamplingPlanner,
    concatenate_trajectories,
    hold_trajectory,
    reverse_trajectory,
)
from tamp.core.collision import checker_for
from tamp.core.kinematics import frame_pose
from tamp.core.scene import WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose, rotation_about, translation
from tamp.errors import InputError
from tamp.motion.status import MotionStatus
from tamp.motion.trajectory import JointTrajectory

ARM = slice(0, 7)


@pytest.fixture(scope="module")
def start(panda, helpers):
    return helpers.ready_state(panda, helpers.table_scene())


def _plan(solver, start, goal, group="arm", seed=0, budget=3.0):
    robot = _ROBOT["panda"]
    return solver.plan(
        start,
        goal,
        group=group,
        checker=checker_for(robot, start.scene),
        budget=budget,
        rng=np.random.default_rng(seed),
    )


_ROBOT: dict = {}


@pytest.fixture(autouse=True)
def _robot(panda):
    _ROBOT["panda"] = panda


def test_sampling_planner_reaches_a_joint_goal_at_rest(panda, start):
    """A joint goal is reached exactly; the trajectory holds the arm's joints, starts at the
    start and ends at the goal, at rest at both ends."""
    goal = start.q.copy()
    goal[0] += 0.8
    goal[3] += 0.3

    result = _plan(SamplingPlanner(), start, JointGoal(goal))

    assert result
    assert MotionStatus.SUCCESS is result.status
    traj = result.trajectory
    assert panda.groups["arm"] == traj.joint_names
    np.testing.assert_allclose(start.q[ARM], traj.positions[0], atol=1e-9)
    np.testing.assert_allclose(goal[ARM], traj.positions[-1], atol=1e-9)
    np.testing.assert_allclose(np.zeros(7), traj.velocities[0], atol=1e-9)
    np.testing.assert_allclose(np.zeros(7), traj.velocities[-1], atol=1e-9)
    np.testing.assert_allclose(goal, result.end_q, atol=1e-9)


def test_the_same_rng_seed_gives_the_same_trajectory(start):
    """Planning twice with generators of the same seed gives identical trajectories."""
    goal = start.q.copy()
    goal[0] -= 1.0

    a = _plan(SamplingPlanner(), start, JointGoal(goal), seed=7)
    b = _plan(SamplingPlanner(), start, JointGoal(goal), seed=7)

    np.testing.assert_array_equal(a.trajectory.positions, b.trajectory.positions)


def test_a_goal_in_collision_names_the_pair(panda, start):
    """A joint goal that puts the arm into the table fails with the colliding pair."""
    goal = start.q.copy()
    goal[1], goal[3] = 0.8, -1.5  # shoulder forward, elbow down: the hand into the table

    result = _plan(SamplingPlanner(), start, JointGoal(goal))

    assert not result
    assert MotionStatus.INVALID_GOAL is result.status
    assert result.trajectory is None
    assert "in collision" in result.message
    assert "table" in result.pair


def test_a_pose_inside_the_table_fails_with_every_ik_solution_in_collision(start):
    """IK solutions for a tool pose inside the table all collide: the message says so and
    names the pairs."""
    X = make_pose((0.5, 0.0, 0.1), R=rotation_about((1, 0, 0), np.pi))

    result = _plan(SamplingPlanner(), start, PoseGoal(X, "panda_tool"))

    assert not result
    assert MotionStatus.INVALID_GOAL is result.status
    assert result.message.startswith("IK: all ")
    assert "in collision" in result.message and "table" in result.message


def test_a_pose_out_of_reach_says_so(start):
    """A tool pose 2 m away fails in IK with the out-of-reach reason."""
    result = _plan(SamplingPlanner(), start, PoseGoal(translation((2.0, 0.0, 0.5)), "panda_tool"))

    assert not result
    assert MotionStatus.IK_FAILURE is result.status
    assert result.message.startswith("IK: no joint vector")
    assert "out of reach" in result.message


def test_cartesian_relative_goal_moves_the_tool_in_a_straight_line(panda, start):
    """10 cm up in the world: the tool ends 10 cm higher with the same orientation, and every
    sample of the path stays within 1 mm of the line."""
    result = _plan(CartesianPlanner(), start, RelativeGoal("panda_tool", (0, 0, 1), 0.1))

    assert result
    X0 = frame_pose(panda, start.q, "panda_tool")
    X1 = frame_pose(panda, result.end_q, "panda_tool")
    np.testing.assert_allclose(X0[:3, 3] + [0, 0, 0.1], X1[:3, 3], atol=1e-4)
    np.testing.assert_allclose(X0[:3, :3], X1[:3, :3], atol=1e-3)
    for q in result.path:
        p = frame_pose(panda, q, "panda_tool")[:3, 3]
        assert np.linalg.norm(p[:2] - X0[:2, 3]) < 1e-3


def test_a_blocked_cartesian_motion_keeps_the_part_achieved(panda, start):
    """A wall 15 cm beside the tool stops a 20 cm move towards it: a failure naming the
    pair, with the part of the motion achieved; asking for a fraction of 0 makes the same
    motion a success."""
    X0 = frame_pose(panda, start.q, "panda_tool")
    wall = WorldObject("wall", Box((0.3, 0.02, 0.1)), translation(X0[:3, 3] + [0, 0.15, 0]))
    blocked = start.with_scene(start.scene.with_object(wall))
    goal = RelativeGoal("panda_tool", (0, 1, 0), 0.2)

    result = _plan(CartesianPlanner(), blocked, goal)
    lenient = CartesianPlanner().plan(
        blocked,
        goal,
        group="arm",
        checker=checker_for(panda, blocked.scene),
        budget=1.0,
        rng=np.random.default_rng(0),
        min_fraction=0.0,
    )

    assert not result
    assert MotionStatus.COLLISION is result.status
    assert "wall" in result.pair
    assert 0.05 < result.fraction < 0.5
    assert result.trajectory is not None and result.trajectory.duration > 0
    assert lenient
    assert MotionStatus.COLLISION is lenient.status  # a success that stopped at the wall
    np.testing.assert_allclose(result.end_q, lenient.end_q)


def test_joint_interpolation_stops_at_an_object_between_the_fingers(panda, start):
    """Closing the fingers on a box between them collides: the message names a finger and
    the box."""
    X_T = frame_pose(panda, start.q, "panda_tool")
    block = WorldObject("block", Box((0.02, 0.05, 0.02)), X_T)
    scene = start.scene.with_object(block)
    state = start.with_scene(scene)
    goal = state.q.copy()
    goal[7:] = 0.0

    result = _plan(JointInterpolationPlanner(), state, JointGoal(goal), group="hand")

    assert not result
    assert MotionStatus.COLLISION is result.status
    assert "block" in result.pair
    assert result.pair[0].startswith("panda_") and "finger" in " ".join(result.pair)


def test_a_smaller_velocity_scale_makes_a_slower_trajectory(start):
    """Half the velocity and a quarter of the acceleration make the same motion take about
    twice as long."""
    goal = start.q.copy()
    goal[0] += 0.5
    fast = _plan(JointInterpolationPlanner(), start, JointGoal(goal))
    slow = _plan(
        JointInterpolationPlanner(velocity_scale=0.5, acceleration_scale=0.25),
        start,
        JointGoal(goal),
    )

    assert 1.9 < slow.duration / fast.duration < 2.1


def test_trajopt_smoothing_keeps_the_ends(start):
    """With trajectory optimisation on, the trajectory still starts and ends exactly at the
    start and the goal."""
    goal = start.q.copy()
    goal[0] += 1.2

    result = _plan(SamplingPlanner(trajopt=True, trajopt_time=0.5), start, JointGoal(goal))

    assert result
    np.testing.assert_allclose(start.q[ARM], result.trajectory.positions[0], atol=1e-9)
    np.testing.assert_allclose(goal[ARM], result.trajectory.positions[-1], atol=1e-9)


def test_bad_solver_options_are_refused_with_the_name():
    """Unknown planners, scales outside (0, 1] and bad steps raise InputError naming them."""
    with pytest.raises(InputError, match="unknown planner 'nope'"):
        SamplingPlanner(planner="nope")
    with pytest.raises(InputError, match="velocity_scale"):
        SamplingPlanner(velocity_scale=0.0)
    with pytest.raises(InputError, match="step"):
        CartesianPlanner(step=-0.01)
    with pytest.raises(InputError, match="min_fraction"):
        CartesianPlanner(min_fraction=1.5)


def test_unknown_planner_options_are_refused_when_validated(panda):
    """An option the planner lacks is reported with the options it has."""
    with pytest.raises(InputError, match="has no option"):
        SamplingPlanner(options={"wobble": 1}).validate(panda)


def test_a_solver_refuses_goals_it_cannot_plan(start):
    """A joint-interpolation planner cannot follow a Cartesian displacement."""
    with pytest.raises(InputError, match="cannot plan for a RelativeGoal"):
        _plan(JointInterpolationPlanner(), start, RelativeGoal("panda_tool", (0, 0, 1), 0.1))


def test_a_joint_goal_that_moves_other_joints_is_refused(start):
    """A joint goal for the arm that also moves the fingers is bad input."""
    goal = start.q.copy()
    goal[7] = 0.0

    with pytest.raises(InputError, match="panda_finger_joint1"):
        _plan(JointInterpolationPlanner(), start, JointGoal(goal), group="arm")


def _ramp():
    t = np.array([0.0, 0.5, 1.0])
    return JointTrajectory(
        times=t,
        positions=np.array([[0.0], [0.25], [1.0]]),
        velocities=np.array([[0.0], [1.0], [0.0]]),
        accelerations=np.array([[2.0], [0.0], [-2.0]]),
        joint_names=("a",),
    )


def test_a_reversed_trajectory_runs_backwards():
    """Reversed: positions in reverse, times from 0, velocities negated."""
    back = reverse_trajectory(_ramp())

    assert [0.0, 0.5, 1.0] == back.times.tolist()
    assert [[1.0], [0.25], [0.0]] == back.positions.tolist()
    assert [[-0.0], [-1.0], [-0.0]] == back.velocities.tolist()


def test_concatenated_trajectories_run_one_after_the_other():
    """Two parts on different joints: the union of joints, one time line, each joint held
    while the other part runs, the shared boundary sample once."""
    a = _ramp()
    b = hold_trajectory(("b",), [3.0], 0.5)

    both = concatenate_trajectories([a, b], ("a", "b"), np.array([0.0, 3.0]))

    assert ("a", "b") == both.joint_names
    assert [0.0, 0.5, 1.0, 1.5] == both.times.tolist()
    assert [[0.0, 3.0], [0.25, 3.0], [1.0, 3.0], [1.0, 3.0]] == both.positions.tolist()
