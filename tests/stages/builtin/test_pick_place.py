"""A real pick-and-place with the Panda: a can (r 0.03 m, 0.12 m, 0.3 kg) from one spot on a
table to another, built from Pick, Place, Connect and CurrentState, checked independently."""

from __future__ import annotations

import math

import numpy as np

from stages import TaskStatus
from stages.builtin import GraspChoice
from stages.record import read_solution_file, write_solution_file
from tamp.core.collision import checker_for
from tamp.core.kinematics import frame_pose


def _segments(solution):
    """(sub-trajectory, start robot state, end robot state) in time order."""
    for sub in solution.sub_trajectories():
        yield sub, sub.start.state, sub.end.state


def test_pick_and_place_finds_solutions(planned):
    """Two complete solutions are found well within the budget, cheapest first."""
    result = planned.result

    assert TaskStatus.ENOUGH_SOLUTIONS == result.reason
    assert 2 == len(result.solutions)
    assert sorted(result.costs) == result.costs
    assert all(math.isfinite(c) and c > 0 for c in result.costs)


def test_every_segment_starts_where_the_previous_one_ended(planned, panda):
    """Across the whole best solution the joint vector is continuous (1e-6): each trajectory
    starts at the running joint vector, and states between trajectories match it."""
    q = np.asarray(planned.start.q, dtype=float).copy()
    kinds = []
    for sub, start, end in _segments(planned.result.solutions[0]):
        np.testing.assert_allclose(q, start.q, atol=1e-6, err_msg=sub.creator.path)
        if sub.trajectory is not None:
            idx = [panda.joint_index(j) for j in sub.trajectory.joint_names]
            np.testing.assert_allclose(q[idx], sub.trajectory.positions[0], atol=1e-6)
            q[idx] = sub.trajectory.positions[-1]
            kinds.append("trajectory")
        else:
            kinds.append("scene" if sub.scene_change is not None else "state")
        np.testing.assert_allclose(q, end.q, atol=1e-6, err_msg=sub.creator.path)

    assert kinds.count("trajectory") >= 8  # 2 connects, approach, close, lift, lower, open, retreat
    assert {"trajectory", "scene"} <= set(kinds)


def test_trajectories_respect_joint_limits(planned, panda):
    """Positions stay within the joint limits, velocities and accelerations within the
    robot's limits, in every trajectory of both solutions."""
    for solution in planned.result.solutions:
        for sub, _, _ in _segments(solution):
            traj = sub.trajectory
            if traj is None:
                continue
            idx = [panda.joint_index(j) for j in traj.joint_names]
            P = traj.positions

            assert (P >= panda.lower[idx] - 1e-9).all(), sub.creator.path
            assert (P <= panda.upper[idx] + 1e-9).all(), sub.creator.path
            assert (np.abs(traj.velocities) <= panda.max_velocity[idx] * (1 + 1e-3)).all()
            assert (np.abs(traj.accelerations) <= panda.max_acceleration[idx] * (1 + 1e-3)).all()


def test_trajectories_are_collision_free_under_a_dense_exact_check(planned, panda, helpers):
    """Every state of every trajectory of the best solution, at most 5 mm of robot motion
    apart, is free by coal alone (is_valid_exact) in the scene in force for that segment."""
    checked = 0
    for sub, start, _ in _segments(planned.result.solutions[0]):
        traj = sub.trajectory
        if traj is None:
            continue
        checker = checker_for(panda, start.scene)
        idx = [panda.joint_index(j) for j in traj.joint_names]
        q = np.asarray(start.q, dtype=float).copy()
        for positions in helpers.trajectory_states(checker, traj, 0.005):
            q[idx] = positions
            assert checker.is_valid_exact(q), (sub.creator.path, checker.colliding_pairs(q))
            checked += 1

    assert checked > 200


def test_the_can_moves_with_the_hand(planned, panda, helpers):
    """The can is attached where it stood (no jump), keeps its pose in the hand while held,
    rises with the lift, and is detached where the hand put it."""
    segments = list(_segments(planned.result.solutions[0]))
    X_WO_start = planned.start.scene.object("can").X_WO
    attach = next(
        i
        for i, (s, _, _) in enumerate(segments)
        if s.scene_change and s.scene_change.action == "attach"
    )
    detach = next(
        i
        for i, (s, _, _) in enumerate(segments)
        if s.scene_change and s.scene_change.action == "detach"
    )
    held = segments[attach][2].scene.attachment("can")
    X_WL = frame_pose(panda, segments[attach][2].q, held.link)

    np.testing.assert_allclose(X_WO_start, X_WL @ held.X_LO, atol=1e-9)
    heights = []
    for sub, start, end in segments[attach + 1 : detach]:
        a = start.scene.attachment("can")
        np.testing.assert_allclose(held.X_LO, a.X_LO, atol=1e-12)
        heights.append((frame_pose(panda, end.q, a.link) @ a.X_LO)[2, 3])
        if sub.creator.name == "lift object":
            lifted = heights[-1] - X_WO_start[2, 3]
    assert 0.05 - 1e-4 <= lifted <= 0.1 + 1e-4
    before = segments[detach][1]
    X_WO_released = frame_pose(panda, before.q, held.link) @ held.X_LO
    np.testing.assert_allclose(X_WO_released, segments[detach][2].scene.object("can").X_WO)
    assert max(heights) > X_WO_start[2, 3] + 0.05


def test_the_gripper_closes_where_the_fingers_touch_the_can(planned):
    """The close stops at the grasp's contact positions (half the can's 6 cm each, by the
    gripper's width model), and the open goes back to the open values."""
    best = planned.result.solutions[0]
    grasp = best.end.properties["grasp"]
    ends = {s.creator.name: s.end.state.q[7:] for s in best.sub_trajectories()}

    np.testing.assert_allclose(grasp.grasp_positions, ends["close gripper"], atol=1e-12)
    assert 0.029 < grasp.grasp_positions[0] < 0.031
    np.testing.assert_allclose([0.04, 0.04], ends["open gripper"], atol=1e-12)


def test_the_final_scene_has_the_can_at_the_place_pose(planned, helpers):
    """After the place the can stands upright in the world at the place position, 1 mm above
    the table, and the hand holds nothing."""
    final = planned.result.solutions[0].end.state
    can = final.scene.object("can")
    expected = np.array([*helpers.PLACE_XY, helpers.TABLE_TOP + helpers.CAN_LENGTH / 2 + 0.001])

    assert [] == list(final.scene.attached)
    np.testing.assert_allclose(expected, can.X_WO[:3, 3], atol=2e-4)
    np.testing.assert_allclose([0.0, 0.0, 1.0], can.X_WO[:3, 2], atol=1e-3)


def test_the_grasp_travels_from_the_generator_through_ik_to_the_end(planned):
    """The GraspChoice a grasp-generator state carries is the one on the IK state, on the
    lift's end state, on the place generator's state and on the task's final state."""
    pick, place = planned.stages["pick"], planned.stages["place"]
    best = planned.result.solutions[0]
    grasp = best.end.properties["grasp"]
    generated = [s.end.properties["grasp"] for s in pick.generator.solutions]
    ik_states = [s.end for s in pick.grasp_ik.solutions]
    lifted = [s.end.properties.get("grasp") for s in pick.lift.solutions]
    placed = [s.end.properties.get("grasp") for s in place.generator.solutions]

    assert isinstance(grasp, GraspChoice)
    assert any(grasp is g for g in generated)
    assert any(grasp is s.properties["grasp"] for s in ik_states)
    assert any(grasp is g for g in lifted)
    assert any(grasp is g for g in placed)
    assert "can" == grasp.object
    np.testing.assert_allclose(grasp.X_WG, best.start.state.scene.object("can").X_WO @ grasp.X_OG)


def test_the_solution_file_of_the_pick_and_place_reads_back(planned, panda, tmp_path):
    """The solution file of the run is written and read back: two successes with the pick's
    and the place's scene changes in order, the grasp among the state properties."""
    path = write_solution_file(
        tmp_path / "pick_place.json", planned.task, planned.result, panda, planned.start
    )

    f = read_solution_file(path)
    actions = [s.scene_change.action for s in f.successes[0].segments if s.scene_change]
    assert 2 == len(f.successes)
    assert ["allow_collision", "attach", "forbid_collision", "forbid_collision", "detach"] == (
        actions
    )
    final = f.states[f.successes[0].segments[-1].end]
    assert "can" == final.properties["grasp"]["object"]


def test_an_unreachable_object_has_no_solution_and_the_ik_stage_says_why(
    panda, grasp_options, helpers
):
    """A can on a table 1.3 m away: no solution; the explanation names the pick's grasp IK
    stage and says the poses are out of reach."""
    scene = helpers.table_scene((1.3, 0.0), table_x=1.3)
    task, _ = helpers.pick_place_task(panda, scene, grasp_options)

    result = task.plan(max_solutions=1, timeout=30.0, seed=0)

    assert not result
    assert TaskStatus.EXHAUSTED == result.reason
    why = result.explanation
    assert "pick and place/pick/grasp pose IK" == why.stage
    assert all("no IK solution" in c and "out of reach" in c for c, _ in why.comments)
    assert 6 == why.num_failures  # one per grasp


def test_pick_and_place_approach_along_the_configured_axis(tmp_path, grasp_options, helpers):
    """Without an explicit direction, the approach moves along the end effector's
    approach_axis from the robot config and the retreat backs out along it (they used to
    move along the tool's z whatever the config said)."""
    from stages import Task
    from stages.builtin import Connect, CurrentState, Pick, Place, set_robot
    from tamp.core.robot_config import load_robot_config
    from tamp.core.robot_model import RobotModel
    from tamp.core.transforms import translation

    panda_yaml = load_robot_config("panda").source
    text = panda_yaml.read_text().replace(
        "approach_axis: [0.0, 0.0, 1.0]\n    closing_axis: [0.0, 1.0, 0.0]",
        "approach_axis: [-1.0, 0.0, 0.0]\n    closing_axis: [0.0, 1.0, 0.0]",
    )
    text = text.replace(
        "disabled_collisions_file: panda_disabled_collisions.yaml",
        f"disabled_collisions_file: {panda_yaml.parent / 'panda_disabled_collisions.yaml'}",
    )
    (tmp_path / "sideways.yaml").write_text(text)
    robot = RobotModel(load_robot_config(tmp_path / "sideways.yaml"))
    scene = helpers.table_scene()
    task = Task("sideways")
    set_robot(task, robot)
    current = CurrentState("current", helpers.ready_state(robot, scene))
    pick = Pick(object="can", monitored=current, support="table", grasp_options=grasp_options)
    place = Place(object="can", monitored=pick, support="table", pose=translation((0.5, 0.2, 0)))
    task.add(current, Connect("move to pick"), pick, Connect("move to place"), place)

    task.check()

    assert (-1.0, 0.0, 0.0) == pick.approach.properties["direction"]
    assert (1.0, 0.0, 0.0) == place.retreat.properties["direction"]
