"""Pick, Place and Connect for every built-in robot (issue 21): the same can-on-a-table task
for the Panda and the xArm 6, with two top grasps built from the end effector's configured
approach and closing axes (no grasp trials), planned once per robot (seed 0). A Panda
assumption in the stages (a tool axis, a group name, the finger joints) fails here for the
other arm."""

from __future__ import annotations

import math

import numpy as np
import pytest

from grasping import load_gripper
from grasping.database import Grasp
from stages import TaskStatus
from tamp.core.collision import checker_for
from tamp.core.kinematics import frame_pose
from tamp.core.robot_model import RobotModel, load_robot
from tamp.core.transforms import quat_wxyz_from_rotation


def top_grasp(robot: RobotModel, p_WO: np.ndarray, length: float, turn: float = 1.0) -> Grasp:
    """A grasp of the upright can at ``p_WO`` (m, world), ``length`` m tall, from above: the
    tool point on the can's axis 3 cm below its top, approaching straight down and closing
    across the can perpendicular to the line from the robot's base (``turn`` -1: the hand
    turned half a turn about the approach), with the tool's axes as the robot config names
    them (``approach_axis``, ``closing_axis``). The can's frame O is parallel to the world's."""
    ee = robot.end_effector()
    approach_O = np.array([0.0, 0.0, -1.0])
    closing_O = turn * np.array([-p_WO[1], p_WO[0], 0.0]) / math.hypot(p_WO[0], p_WO[1])
    a_G, c_G = np.asarray(ee.approach_axis), np.asarray(ee.closing_axis)
    # R_OG maps the tool's approach and closing axes onto the wanted ones in O
    R_OG = np.column_stack([approach_O, closing_O, np.cross(approach_O, closing_O)]) @ (
        np.column_stack([a_G, c_G, np.cross(a_G, c_G)]).T
    )
    gripper = load_gripper(str(robot.config.source), ee.name)
    width = 0.06  # the can's diameter (m)
    opening = min(gripper.width_open, width + 0.02)
    return Grasp(
        index=0 if turn > 0 else 1,
        kind="top",
        tool_frame=ee.tool_frame.name,
        p_OG=(0.0, 0.0, length / 2 - 0.03),
        quat_OG_wxyz=tuple(float(v) for v in quat_wxyz_from_rotation(R_OG)),
        opening=float(opening),
        finger_positions=tuple(float(v) for v in gripper.joint_values(opening)),
        approach_O=tuple(float(v) for v in approach_O),
        closing_O=tuple(float(v) for v in closing_O),
        object_width=width,
        score=1.0,
        holds=True,
        trials=(),
    )


@pytest.fixture(scope="module", params=["panda", "xarm6"])
def arm(request, helpers):
    """``(robot, result)``: the built-in robot's pick-and-place of the can, planned for one
    solution (the budget is a safety stop only: the run ends at the first solution)."""
    robot = load_robot(request.param)
    scene = helpers.table_scene()
    p_WO = scene.object("can").X_WO[:3, 3]
    grasps = [top_grasp(robot, p_WO, helpers.CAN_LENGTH, turn) for turn in (1.0, -1.0)]
    task, _ = helpers.pick_place_task(robot, scene, {"grasps": grasps})
    result = task.plan(max_solutions=1, timeout=300.0, seed=0)
    return robot, result


def _subs(result):
    return list(result.solutions[0].sub_trajectories())


def test_every_built_in_robot_picks_and_places_the_can(arm, helpers) -> None:
    """A solution is found; the can ends upright at the place position, 1 mm above the table,
    and the hand holds nothing."""
    _, result = arm
    assert TaskStatus.ENOUGH_SOLUTIONS == result.reason, result.explanation
    final = result.solutions[0].end.state
    can = final.scene.object("can")
    expected = np.array([*helpers.PLACE_XY, helpers.TABLE_TOP + helpers.CAN_LENGTH / 2 + 0.001])

    assert [] == list(final.scene.attached)
    np.testing.assert_allclose(expected, can.X_WO[:3, 3], atol=2e-4)
    np.testing.assert_allclose([0.0, 0.0, 1.0], can.X_WO[:3, 2], atol=1e-3)


def test_the_approach_and_retreat_follow_the_configured_axis(arm) -> None:
    """The approach moves the tool along the config's approach axis (in the tool frame: down
    onto the can) and the retreat backs out along it, each at least 5 cm."""
    robot, result = arm
    ee = robot.end_effector()
    tool = ee.tool_frame.name
    moved = {}
    for sub in _subs(result):
        if sub.creator.name in ("approach object", "retreat"):
            X0 = frame_pose(robot, sub.start.state.q, tool)
            X1 = frame_pose(robot, sub.end.state.q, tool)
            axis_W = X0[:3, :3] @ np.asarray(ee.approach_axis)
            moved[sub.creator.name] = (X1[:3, 3] - X0[:3, 3], axis_W)

    for name, sign in (("approach object", 1.0), ("retreat", -1.0)):
        d, axis_W = moved[name]
        along = float(d @ axis_W) * sign
        assert along > 0.05, name
        assert np.linalg.norm(d - sign * along * axis_W) < 1e-3, name
    assert moved["approach object"][1][2] < -0.999  # straight down: a top grasp


def test_the_trajectories_pass_a_dense_exact_check(arm, helpers) -> None:
    """Every state of every trajectory, at most 5 mm of robot motion apart, is free by coal
    alone in the scene in force for that segment, and within the joint limits; the mimic
    joints follow their leaders throughout."""
    robot, result = arm
    checked = 0
    moved = set()
    for sub in _subs(result):
        traj = sub.trajectory
        if traj is None:
            continue
        moved.add(sub.creator.name)
        start = sub.start.state
        checker = checker_for(robot, start.scene)
        idx = [robot.joint_index(j) for j in traj.joint_names]
        q = np.asarray(start.q, dtype=float).copy()
        for positions in helpers.trajectory_states(checker, traj, 0.005):
            q[idx] = positions
            assert robot.within_limits(q, 1e-9), sub.creator.path
            np.testing.assert_allclose(robot.apply_mimic(q), q, atol=1e-9)
            assert checker.is_valid_exact(q), (sub.creator.path, checker.colliding_pairs(q))
            checked += 1

    assert checked > 100
    assert set(MOTIONS) <= moved


#: The stages of the pick-and-place that move the robot (Connect, Pick's and Place's).
MOTIONS = (
    "move to pick",
    "approach object",
    "close gripper",
    "lift object",
    "move to place",
    "lower object",
    "open gripper",
    "retreat",
)


def test_the_gripper_closes_where_its_pads_touch_the_can(arm) -> None:
    """The close ends at the grasp's contact values, which by the robot's own gripper model
    (a parallel gripper's finger positions, the xArm's linkage drive angle) put the pads the
    can's 6 cm apart; the open goes back to the config's open values."""
    robot, result = arm
    ee = robot.end_effector()
    gripper = load_gripper(str(robot.config.source), ee.name)
    grasp = result.solutions[0].end.properties["grasp"]
    cols = [robot.joint_index(j) for j in ee.gripper_joints]
    ends = {s.creator.name: s.end.state.q[cols] for s in _subs(result)}

    np.testing.assert_allclose(grasp.grasp_positions, ends["close gripper"], atol=1e-12)
    assert 0.06 == pytest.approx(gripper.width_at(grasp.grasp_positions), abs=1e-3)
    np.testing.assert_allclose(ee.open, ends["open gripper"], atol=1e-12)
