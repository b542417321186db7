"""The built-in stages one at a time, in small real tasks with the Panda: what they produce,
both propagation directions, their failures and their configuration errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from stages import Alternatives, StageTreeError, Task
from stages.builtin import (
    ComputeIK,
    Connect,
    CurrentState,
    FixedState,
    GenerateGraspPose,
    GeneratePlacePose,
    GeneratePose,
    Gripper,
    JointInterpolationPlanner,
    ModifyScene,
    MoveRelative,
    MoveTo,
    Pour,
    set_robot,
)
from stages.builtin.generate_place_pose import lowest_offset
from tamp.core.kinematics import attach_object, frame_pose
from tamp.core.scene import WorldObject
from tamp.core.shapes import Box, Cylinder
from tamp.core.transforms import make_pose, rotation_about, translation
from tamp.errors import InputError


@pytest.fixture(scope="module")
def start(panda, helpers):
    return helpers.ready_state(panda, helpers.table_scene())


def _task(panda, *stages, name="t"):
    task = Task(name, *stages)
    set_robot(task, panda)
    return task


def _link():
    """A connector between a generator and a monitoring generator that spawns the same
    state (a joint interpolation that has nothing to do)."""
    return Connect("link", JointInterpolationPlanner())


def _only(stage):
    """The stage's single solution."""
    assert 1 == len(stage.solutions), [f.comment for f in stage.failures]
    return stage.solutions[0]


# ------------------------------------------------------------------ CurrentState / FixedState


def test_current_state_in_collision_is_a_failure_naming_the_pair(panda, start):
    """A start state with the hand in a box fails with the pair, and nothing is planned."""
    X_H = frame_pose(panda, start.q, "panda_hand")
    bad = start.with_scene(start.scene.with_object(WorldObject("box", Box((0.1,) * 3), X_H)))
    current = CurrentState("current", bad)
    task = _task(panda, current, MoveTo("home", "ready"))

    result = task.plan(timeout=10.0)

    assert not result
    assert "current" == current.failures[0].creator.name
    assert current.failures[0].comment.startswith("current state in collision: ")
    assert "box" in current.failures[0].comment
    assert "t/current" == result.explanation.stage


def test_current_state_outside_the_limits_says_which_joint(panda, start):
    """A joint vector outside the limits is a failure naming the joint and the limits."""
    q = start.q.copy()
    q[3] = 0.5  # joint 4 must stay below -0.07 rad
    current = CurrentState("current", start.with_q(q))

    _task(panda, current).plan(timeout=5.0)

    assert "panda_joint4 = 0.5 is outside" in current.failures[0].comment


def test_current_state_reads_a_state_source_when_planning_starts(panda, start):
    """A function as source is called when planning starts; its state is spawned as is."""
    calls = []

    def source():
        calls.append(1)
        return start

    current = CurrentState("current", source)
    _task(panda, current).plan(timeout=5.0)

    assert [1] == calls
    assert start is _only(current).end.state


def test_the_same_seed_plans_the_same_motion(panda, start):
    """Planning a MoveTo around a box twice with the same seed gives the same trajectory
    (the straight line is blocked, so the sampling planner runs)."""
    halfway = start.q.copy()
    halfway[0] = -0.6
    box = WorldObject("box", Box((0.06,) * 3), frame_pose(panda, halfway, "panda_hand"))
    blocked = start.with_scene(start.scene.with_object(box))
    stage = MoveTo("turn", {"panda_joint1": -1.5})
    task = _task(panda, FixedState("s", blocked), stage)

    task.plan(timeout=10.0, seed=3)
    first = _only(stage).trajectory.positions.copy()
    task.plan(timeout=10.0, seed=3)

    assert len(first) > 2
    assert "rrt_connect" in _only(stage).comment
    np.testing.assert_array_equal(first, _only(stage).trajectory.positions)


def test_a_stage_without_robot_is_reported_before_planning(start):
    """Without set_robot or robot=, the tree check names the stage and the remedy."""
    task = Task("t", FixedState("start", start), MoveTo("home", "ready"))

    with pytest.raises(StageTreeError, match="t/home: stage 't/home' has no robot"):
        task.plan()


# ------------------------------------------------------------------ ModifyScene


def test_attach_forward_and_backward_give_the_same_change(panda, start):
    """Attaching forward from the free state and backward from the attached state yield the
    same attached pose and the same scene change; the robot does not move. (The can stands on
    the table: their contact must be allowed, or the attached can collides.)"""
    start = start.with_scene(start.scene.allowing("can", "table"))
    attached = start.with_scene(attach_object(panda, start, "can", "panda_hand"))
    fwd = ModifyScene("attach").attach("can")
    _task(panda, FixedState("s", start), fwd).plan(timeout=5.0)
    bwd = ModifyScene("attach").attach("can")
    _task(panda, bwd, FixedState("s", attached)).plan(timeout=5.0)

    a, b = _only(fwd), _only(bwd)

    assert "attach" == a.scene_change.action == b.scene_change.action
    assert ("can",) == a.scene_change.objects
    np.testing.assert_allclose(a.scene_change.details["X_LO"], b.scene_change.details["X_LO"])
    assert "panda_hand" == a.scene_change.details["link"]
    assert ["can"] == list(a.end.state.scene.attached)
    assert [] == list(b.start.state.scene.attached)
    np.testing.assert_array_equal(start.q, a.end.state.q)


def test_allow_then_forbid_collisions_with_the_end_effector(panda, start):
    """allow_collisions(object) allows the object against every end-effector link; forbid
    takes them back; the change lists the pairs."""
    allow = ModifyScene("allow").allow_collisions("can")
    forbid = ModifyScene("forbid").forbid_collisions("can")
    _task(panda, FixedState("s", start), allow, forbid).plan(timeout=5.0)

    pairs = _only(allow).scene_change.details["pairs"]

    assert [["can", "panda_hand"], ["can", "panda_leftfinger"], ["can", "panda_rightfinger"]] == (
        pairs
    )
    assert _only(allow).end.state.scene.is_allowed("can", "panda_leftfinger")
    assert not _only(forbid).end.state.scene.allowed


def test_a_change_of_two_operations_names_its_object_once(panda, start):
    """Allowing the can against the end effector and against the table (two operations, as
    Pick's ``allow contact`` does) lists the can once, and every pair."""
    allow = ModifyScene("allow").allow_collisions("can").allow_collisions("can", "table")
    _task(panda, FixedState("s", start), allow).plan(timeout=5.0)

    change = _only(allow).scene_change

    assert ("can",) == tuple(change.objects)
    assert ["can", "table"] in change.details["pairs"]
    assert ["can", "panda_hand"] in change.details["pairs"]


def test_one_modify_scene_makes_one_kind_of_change():
    """Mixing an attach and an allow in one stage is refused, naming both."""
    with pytest.raises(InputError, match=r"already does attach.*allow_collision"):
        ModifyScene("m").attach("can").allow_collisions("can")


def test_a_change_that_cannot_be_made_is_a_failure_with_the_reason(panda, start):
    """Detaching an object that is not held fails with the scene's explanation."""
    stage = ModifyScene("detach").detach("can")
    _task(panda, FixedState("s", start), stage).plan(timeout=5.0)

    assert "detach failed: object 'can' is not attached" in stage.failures[0].comment


def test_removing_backwards_is_a_failure(panda, start):
    """A removal cannot be undone from the later state: a failure that says so."""
    stage = ModifyScene("remove").remove_object("can")
    _task(panda, stage, FixedState("s", start)).plan(timeout=5.0)

    assert "cannot apply remove backwards" in stage.failures[0].comment


def test_adding_an_object_into_the_robot_is_a_failure(panda, start):
    """A box added where the hand is leaves the robot in collision: a failure naming it."""
    X_H = frame_pose(panda, start.q, "panda_hand")
    stage = ModifyScene("add").add_object(WorldObject("box", Box((0.1,) * 3), X_H))
    _task(panda, FixedState("s", start), stage).plan(timeout=5.0)

    assert stage.failures[0].comment.startswith("in collision after the change: ")
    assert "box" in stage.failures[0].comment


# ------------------------------------------------------------------ MoveTo


def test_move_to_joint_values_of_the_arm(panda, start):
    """A mapping of arm joints is reached; the other joints stay; cost is the duration."""
    stage = MoveTo("turn", {"panda_joint1": 0.7, "panda_joint7": 0.2})
    _task(panda, FixedState("s", start), stage).plan(timeout=10.0)

    sol = _only(stage)
    q = sol.end.state.q
    assert (0.7, 0.2) == (round(q[0], 12), round(q[6], 12))
    np.testing.assert_array_equal(start.q[1:6], q[1:6])
    assert sol.trajectory.duration == sol.cost


def test_move_to_backwards_starts_at_the_goal(panda, start):
    """Before a generator, MoveTo plans from the later state and reverses: the earlier state
    is at the goal and the trajectory runs from it to the later state."""
    later = start.with_q(np.r_[0.5, start.q[1:]])
    stage = MoveTo("from ready", "ready")
    _task(panda, stage, FixedState("s", later)).plan(timeout=10.0)

    sol = _only(stage)
    np.testing.assert_allclose(panda.named_pose("ready")[:7], sol.start.state.q[:7])
    np.testing.assert_allclose(panda.named_pose("ready")[:7], sol.trajectory.positions[0])
    np.testing.assert_allclose(later.q[:7], sol.trajectory.positions[-1])


def test_move_to_a_pose_reaches_it(panda, start):
    """A tool pose goal is reached through IK: the tool ends at it."""
    X = make_pose((0.45, 0.1, 0.45), R=rotation_about((1, 0, 0), math.pi))
    stage = MoveTo("reach", X)
    _task(panda, FixedState("s", start), stage).plan(timeout=10.0)

    X_end = frame_pose(panda, _only(stage).end.state.q, "panda_tool")
    np.testing.assert_allclose(X, X_end, atol=1e-3)


def test_move_to_joints_outside_the_group_is_reported(panda, start):
    """A goal naming a finger joint for the arm group is a tree problem naming the joint."""
    task = _task(panda, FixedState("s", start), MoveTo("bad", {"panda_finger_joint1": 0.0}))

    with pytest.raises(StageTreeError, match="panda_finger_joint1 of the goal are not in group"):
        task.plan()


# ------------------------------------------------------------------ MoveRelative


def _wall_state(panda, start):
    X0 = frame_pose(panda, start.q, "panda_tool")
    wall = WorldObject("wall", Box((0.3, 0.02, 0.1)), translation(X0[:3, 3] + [0, 0.15, 0]))
    return start.with_scene(start.scene.with_object(wall))


def test_move_relative_with_min_distance_accepts_a_blocked_motion(panda, start):
    """A wall stops the motion after about 3 cm: min_distance 2 cm succeeds, 8 cm fails with
    MTC's comment and keeps the partial motion."""
    state = _wall_state(panda, start)
    ok = MoveRelative("short", (0, 1, 0), min_distance=0.02, max_distance=0.2)
    short = MoveRelative("long", (0, 1, 0), min_distance=0.08, max_distance=0.2)
    _task(panda, FixedState("s", state), ok).plan(timeout=10.0)
    _task(panda, FixedState("s", state), short).plan(timeout=10.0)

    moved = frame_pose(panda, _only(ok).end.state.q, "panda_tool")[1, 3]
    failure = short.failures[0]
    assert 0.02 <= moved <= 0.08
    assert failure.comment.startswith("min_distance not reached (0.03 < 0.08): collision")
    assert "wall" in failure.comment
    assert failure.trajectory is not None


def test_move_relative_needs_the_whole_distance_by_default(panda, start):
    """Without min_distance the blocked motion is a failure."""
    stage = MoveRelative("all", (0, 1, 0), max_distance=0.2)
    _task(panda, FixedState("s", _wall_state(panda, start)), stage).plan(timeout=10.0)

    assert "collision panda_hand - wall" in stage.failures[0].comment


def test_move_relative_in_the_tool_frame_follows_the_tool_axis(panda, start):
    """(0, 0, 1) in the tool frame is along the tool's z axis (down at the ready pose)."""
    stage = MoveRelative("approach", (0, 0, 1), reference="frame", max_distance=0.05)
    _task(panda, FixedState("s", start), stage).plan(timeout=10.0)

    X0 = frame_pose(panda, start.q, "panda_tool")
    X1 = frame_pose(panda, _only(stage).end.state.q, "panda_tool")
    np.testing.assert_allclose(X0[:3, 3] + 0.05 * X0[:3, 2], X1[:3, 3], atol=1e-4)


def test_move_relative_twist_turns_about_the_tool(panda, start):
    """A twist of 0.5 rad about the tool's z axis keeps its origin and turns it by 0.5 rad."""
    stage = MoveRelative("turn", twist=(0, 0, 0, 0, 0, 0.5), reference="frame")
    _task(panda, FixedState("s", start), stage).plan(timeout=10.0)

    X0 = frame_pose(panda, start.q, "panda_tool")
    X1 = frame_pose(panda, _only(stage).end.state.q, "panda_tool")
    np.testing.assert_allclose(X0[:3, 3], X1[:3, 3], atol=1e-4)
    np.testing.assert_allclose(X0[:3, :3] @ rotation_about((0, 0, 1), 0.5), X1[:3, :3], atol=1e-3)


def test_move_relative_backwards_ends_at_the_later_state(panda, start):
    """Before a generator the motion is planned in reverse: it ends at the later state and
    starts 5 cm back along the tool axis."""
    stage = MoveRelative("approach", (0, 0, 1), reference="frame", max_distance=0.05)
    _task(panda, stage, FixedState("s", start)).plan(timeout=10.0)

    sol = _only(stage)
    np.testing.assert_allclose(start.q[:7], sol.trajectory.positions[-1], atol=1e-9)
    X_start = frame_pose(panda, sol.start.state.q, "panda_tool")
    X_later = frame_pose(panda, start.q, "panda_tool")
    np.testing.assert_allclose(X_later[:3, 3] - 0.05 * X_later[:3, 2], X_start[:3, 3], atol=1e-4)


# ------------------------------------------------------------------ Gripper


def test_gripper_opens_and_closes_to_the_end_effector_values(panda, start):
    """Close goes to the closed values, open back to the open values, as joint motions of
    the fingers only."""
    close, open_ = Gripper("close", "close"), Gripper("open", "open")
    _task(panda, FixedState("s", start), close, open_).plan(timeout=10.0)

    assert ("panda_finger_joint1", "panda_finger_joint2") == _only(close).trajectory.joint_names
    np.testing.assert_allclose([0.0, 0.0], _only(close).end.state.q[7:])
    np.testing.assert_allclose([0.04, 0.04], _only(open_).end.state.q[7:])


def test_gripper_closing_on_an_object_needs_the_contact_allowed(panda, start):
    """A box between the fingers stops a plain close (failure naming a finger and the box);
    after allowing the contact the close goes through."""
    X_T = frame_pose(panda, start.q, "panda_tool")
    box = WorldObject("block", Box((0.02, 0.05, 0.02)), X_T, movable=True, mass=0.1)
    state = start.with_scene(start.scene.with_object(box))
    blocked = Gripper("close", "close", solver=JointInterpolationPlanner())
    _task(panda, FixedState("s", state), blocked).plan(timeout=10.0)
    allowed = Gripper("close", "close")
    allow = ModifyScene("allow").allow_collisions("block")
    _task(panda, FixedState("s", state), allow, allowed).plan(timeout=10.0)

    assert "block" in blocked.failures[0].comment
    assert _only(allowed).end.state.q[7] == 0.0


# ------------------------------------------------------------------ Connect


def test_connect_reports_joints_no_group_plans(panda, start):
    """An arm-only connect between states whose fingers differ never tries the pair; the
    explanation gives the joint and both values."""
    other = start.with_q(np.r_[0.4, start.q[1:7], 0.0, 0.0])
    task = _task(panda, FixedState("a", start), Connect("c"), FixedState("b", other))

    result = task.plan(timeout=10.0)

    assert not result
    reasons = [d.reason for d in result.explanation.dropped_pairs]
    assert ["joint panda_finger_joint1 differs (0.04 vs 0) and no group plans it"] == reasons


def test_connect_plans_several_groups_in_sequence(panda, start):
    """With planners for the arm and the hand, the arm moves first, then the fingers, in one
    trajectory of both groups ending at the later state."""
    other = start.with_q(np.r_[0.4, start.q[1:7], 0.0, 0.0])
    connect = Connect(
        "c", planners=[("arm", JointInterpolationPlanner()), ("hand", JointInterpolationPlanner())]
    )
    _task(panda, FixedState("a", start), connect, FixedState("b", other)).plan(timeout=10.0)

    traj = _only(connect).trajectory
    assert panda.joint_names == traj.joint_names
    np.testing.assert_allclose(other.q, traj.positions[-1], atol=1e-9)
    arm_done = np.flatnonzero(np.abs(traj.positions[:, 0] - 0.4) < 1e-9)[0]
    np.testing.assert_allclose([0.04, 0.04], traj.positions[arm_done, 7:])


# ------------------------------------------------------------------ ComputeIK / GeneratePose


def test_compute_ik_gives_distinct_solutions_that_reach_the_pose(panda, start):
    """Three IK solutions at least 0.5 rad apart, each putting the tool at the target; the
    target pose is forwarded."""
    X = make_pose((0.45, 0.0, 0.45), R=rotation_about((1, 0, 0), math.pi))
    fixed = FixedState("s", start)
    ik = ComputeIK(
        "ik",
        GeneratePose("pose", fixed, pose=X),
        max_ik_solutions=3,
        min_solution_distance=0.5,
        forwarded_properties=("target_pose",),
    )
    _task(panda, fixed, _link(), ik).plan(timeout=10.0)

    qs = [s.end.state.q for s in ik.solutions]
    assert 3 == len(qs)
    for i, q in enumerate(qs):
        np.testing.assert_allclose(X, frame_pose(panda, q, "panda_tool"), atol=1e-3)
        np.testing.assert_allclose(X, ik.solutions[i].end.properties["target_pose"])
        for other in qs[i + 1 :]:
            assert np.linalg.norm((q - other)[:7]) >= 0.5


def test_compute_ik_failures_say_why(panda, start):
    """A pose out of reach and a pose with the hand in the table are failures of the IK
    stage with the reason."""
    fixed = FixedState("s", start)
    far = ComputeIK("far", GeneratePose("p", fixed, pose=translation((1.5, 0.0, 0.4))))
    down = make_pose((0.5, 0.2, 0.18), R=rotation_about((1, 0, 0), math.pi))
    low = ComputeIK("low", GeneratePose("p", fixed, pose=down), max_ik_solutions=2)
    both = Alternatives("both")
    both.add(far, low)
    _task(panda, fixed, _link(), both).plan(timeout=10.0)

    assert far.failures[0].comment.startswith("no IK solution: ")
    assert "out of reach" in far.failures[0].comment
    assert low.failures[0].comment.startswith("eef in collision: ")
    assert "table" in low.failures[0].comment


# ------------------------------------------------------------------ GeneratePlacePose


def _holding(panda, start):
    """The start state with the can attached to the hand (wherever it is)."""
    return start.with_scene(attach_object(panda, start, "can", "panda_hand"))


def test_place_poses_stand_the_object_on_the_support(panda, start, helpers):
    """Poses at the given position, the can's bottom 1 mm above the table top, upright, at 4
    yaws, with the object as IK frame; the forwarded grasp property is kept."""
    held = _holding(panda, start)
    fixed = FixedState("s", held, properties={"grasp": "g"})
    gen = GeneratePlacePose(
        "place",
        fixed,
        object="can",
        support="table",
        pose=translation((0.5, 0.2, 0.0)),
        z_rotations=4,
        forwarded_properties=("grasp",),
    )
    _task(panda, fixed, _link(), gen).plan(timeout=5.0)

    poses = [s.end.properties["target_pose"] for s in gen.solutions]
    assert 4 == len(poses)
    for X in poses:
        np.testing.assert_allclose([0.5, 0.2, helpers.TABLE_TOP + 0.061], X[:3, 3], atol=1e-12)
        np.testing.assert_allclose([0.0, 0.0, 1.0], X[:3, 2], atol=1e-12)
    assert {"can"} == {s.end.properties["ik_frame"] for s in gen.solutions}
    assert {"g"} == {s.end.properties["grasp"] for s in gen.solutions}


def test_place_poses_in_a_region_are_drawn_inside_it_and_over_the_support(panda, start):
    """Positions drawn in the region lie inside it; ones off the table are skipped."""
    held = _holding(panda, start)
    fixed = FixedState("s", held)
    gen = GeneratePlacePose(
        "place",
        fixed,
        object="can",
        support="table",
        region=(0.7, 0.95, -0.1, 0.1),
        samples=20,
        z_rotations=1,
    )
    _task(panda, fixed, _link(), gen).plan(timeout=5.0)

    xs = [s.end.properties["target_pose"][0, 3] for s in gen.solutions]
    assert 0 < len(xs) < 20  # the table ends at x = 0.8
    assert all(0.7 <= x <= 0.8 for x in xs)


def test_placing_an_object_that_is_not_held_is_a_failure(panda, start):
    """The place generator needs the object attached."""
    fixed = FixedState("s", start)
    gen = GeneratePlacePose("place", fixed, object="can", pose=translation((0.5, 0.2, 0.3)))
    _task(panda, fixed, _link(), gen).plan(timeout=5.0)

    assert "object 'can' is not held (attach it first)" == gen.failures[0].comment


def test_lowest_offset_of_turned_shapes():
    """A cylinder lying on its side rests on its radius; a box turned 90 deg on its width."""
    side = rotation_about((1, 0, 0), math.pi / 2)

    assert math.isclose(0.03, lowest_offset(Cylinder(0.03, 0.12), side))
    assert math.isclose(0.06, lowest_offset(Cylinder(0.03, 0.12), np.eye(3)))
    assert math.isclose(0.1, lowest_offset(Box((0.1, 0.2, 0.3)), side))


# ------------------------------------------------------------------ GenerateGraspPose


def test_grasp_poses_come_from_the_database_where_the_object_is(panda, start, grasp_options):
    """From above only (approach_W down): top grasps, each target the object's pose times the
    grasp, the fingers at the open values, the grasp in the state."""
    fixed = FixedState("s", start)
    gen = GenerateGraspPose("grasps", fixed, object="can", approach_W=(0, 0, -1), **grasp_options)
    _task(panda, fixed, _link(), gen).plan(timeout=10.0)

    X_WO = start.scene.object("can").X_WO
    assert 2 == len(gen.solutions)
    for s in gen.solutions:
        g = s.end.properties["grasp"]
        assert "top" == g.kind
        np.testing.assert_allclose(X_WO @ g.X_OG, s.end.properties["target_pose"])
        np.testing.assert_allclose([0.04, 0.04], s.end.state.q[7:])
        assert 0.0 < g.grasp_positions[0] < 0.04


def test_the_pregrasp_opening_can_be_the_grasp_s_own(panda, start, grasp_options):
    """pregrasp="grasp" opens the fingers to the database's pre-grasp opening of each grasp
    (wider than the can, narrower than fully open)."""
    fixed = FixedState("s", start)
    gen = GenerateGraspPose("grasps", fixed, object="can", pregrasp="grasp", **grasp_options)
    link = Connect("link", planners=[("hand", JointInterpolationPlanner())])
    _task(panda, fixed, link, gen).plan(timeout=10.0)

    assert 6 == len(gen.solutions)
    for s in gen.solutions:
        g = s.end.properties["grasp"]
        np.testing.assert_allclose(g.pregrasp_positions, s.end.state.q[7:])
        assert g.grasp_positions[0] < g.pregrasp_positions[0] < 0.04
        assert g.opening > g.object_width


def test_grasping_a_missing_or_held_object_is_a_failure(panda, start, grasp_options):
    """An object not in the scene, and one already attached, are failures that say so."""
    fixed = FixedState("s", start)
    missing = GenerateGraspPose("missing", fixed, object="mug", **grasp_options)
    held = FixedState("h", _holding(panda, start))
    attached = GenerateGraspPose("held", held, object="can", **grasp_options)
    _task(panda, fixed, _link(), missing).plan(timeout=5.0)
    _task(panda, held, _link(), attached).plan(timeout=5.0)

    assert missing.failures[0].comment.startswith("object 'mug' is not in the scene")
    assert "is attached already" in attached.failures[0].comment


def test_an_object_too_wide_for_the_gripper_has_no_grasp(panda, start, grasp_options):
    """A 12 cm wide box cannot be grasped: a failure with the database's message."""
    wide = WorldObject("crate", Box((0.12, 0.12, 0.12)), translation((0.5, 0.2, 0.26)),
                       movable=True, mass=0.5)  # fmt: skip
    state = start.with_scene(start.scene.with_object(wide))
    fixed = FixedState("s", state)
    gen = GenerateGraspPose("grasps", fixed, object="crate", **grasp_options)
    _task(panda, fixed, _link(), gen).plan(timeout=5.0)

    assert "too wide" in gen.failures[0].comment


# ------------------------------------------------------------------ Pour


def test_pour_tilts_about_the_pivot_and_comes_back(panda, start):
    """The held can tilts by 90 deg about a horizontal axis through the pivot above the glass
    (the pivot stays put in the hand's frame), holds, and returns to the start."""
    glass = WorldObject("glass", Cylinder(0.04, 0.1), translation((0.45, 0.15, 0.25)))
    X_T = frame_pose(panda, start.q, "panda_tool")
    can = WorldObject("can2", Cylinder(0.03, 0.12), X_T @ translation((0, 0, 0.0)),
                      movable=True, mass=0.3)  # fmt: skip
    scene = start.scene.with_object(glass).with_object(can)
    holding = start.with_scene(attach_object(panda, start.with_scene(scene), "can2", "panda_hand"))
    pivot = np.array([X_T[0, 3], X_T[1, 3], X_T[2, 3] + 0.06])
    pour = Pour("pour", object="can2", target="glass", tilt=math.radians(90), hold=0.5,
                point=pivot)  # fmt: skip
    _task(panda, FixedState("s", holding), pour).plan(timeout=10.0)

    sol = _only(pour)
    traj = sol.trajectory
    p_T = np.linalg.inv(X_T) @ np.r_[pivot, 1.0]
    tilts = []
    for positions in traj.positions:
        q = np.r_[positions[:7], holding.q[7:]]
        X = frame_pose(panda, q, "panda_tool")
        np.testing.assert_allclose(pivot, (X @ p_T)[:3], atol=2e-3)
        tilts.append(math.degrees(math.acos(np.clip(X[:3, 2] @ X_T[:3, 2], -1, 1))))
    assert 89.0 < max(tilts) < 91.0
    np.testing.assert_allclose(holding.q[:7], traj.positions[-1][:7], atol=1e-9)
    assert "glass" == sol.end.properties["poured_into"]


def test_pour_without_the_object_in_hand_fails(panda, start):
    """Pouring a container that is not held is a failure that says so."""
    pour = Pour("pour", object="can", target="table")
    _task(panda, FixedState("s", start), pour).plan(timeout=5.0)

    assert "object 'can' is not held" == pour.failures[0].comment


def test_move_relative_motion_follows_its_properties_when_they_change():
    """The motion a MoveRelative remembers is that of its current properties: a new direction,
    twist or distance gives the new motion, and the arrays handed out are read-only."""
    stage = MoveRelative("m", (0, 0, 2), max_distance=0.1)
    v, w, total, rotation = stage._motion()
    np.testing.assert_allclose(v, [0.0, 0.0, 0.1])
    assert (total, rotation) == (pytest.approx(0.1), False)
    with pytest.raises(ValueError):
        v[0] = 1.0
    stage.properties["direction"] = (0.0, 3.0, 0.0)
    np.testing.assert_allclose(stage._motion()[0], [0.0, 0.1, 0.0])
    stage.properties["max_distance"] = 0.3
    np.testing.assert_allclose(stage._motion()[0], [0.0, 0.3, 0.0])
    stage.properties.unset("direction")
    stage.properties["twist"] = (0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    v, w, total, rotation = stage._motion()
    np.testing.assert_allclose(w, [0.0, 0.0, 0.3])
    assert rotation
