"""Both shipped tasks planned end to end (seed 0), checked independently: the dense exact
check of every segment, continuity, the bottle in its region, the pour above the glass."""

from __future__ import annotations

import json
import math

import numpy as np

from stages.record import read_solution_file
from tamp.core.kinematics import frame_pose
from tasks.check import check_solution_file
from tasks.pipeline import run_pipeline
from tasks.spec import load_task_spec


def test_both_tasks_find_solutions_in_action_order(planned):
    """Two solutions each, cheapest first; the action containers follow the symbolic plan."""
    pick, pour, place = "pick(bottle, table)", "pour(bottle, glass)", "place(bottle, right_region)"
    for name, plan in (("pick_place", [pick, place]), ("pick_pour_place", [pick, pour, place])):
        run, _ = planned[name]

        assert 2 == len(run.result.solutions), run.explanation()
        assert sorted(run.result.costs) == list(run.result.costs)
        assert plan == [a.label for a in run.actions]


def test_every_segment_passes_the_dense_exact_check(planned):
    """tamp check: continuity, limits, and coal's exact check every 5 mm of robot motion."""
    for name in ("pick_place", "pick_pour_place"):
        report = check_solution_file(planned[name][1])

        assert report, report.violations
        assert 2 == report.solutions
        assert report.states > 1000


def test_the_bottle_ends_upright_in_its_region(planned):
    """In the final scene of every solution the bottle stands upright inside right_region,
    1 mm above the table (the place clearance)."""
    for name in ("pick_place", "pick_pour_place"):
        run, _ = planned[name]
        region = run.spec.region("right_region")
        for solution in run.result.solutions:
            bottle = solution.end.state.scene.object("bottle")
            X = bottle.X_WO

            assert region.contains(X[:3, 3])
            assert abs(X[2, 3] - (0.3 + 0.001)) < 1e-4  # IK tolerance
            assert X[2, 2] > 1 - 1e-6  # upright within the IK tolerance
            assert not solution.end.state.scene.attached


def test_the_pour_happens_above_the_glass(planned):
    """The bottle starts upright beside the glass; during the pour its mouth stays above the
    glass's rim and the bottle above the table, and at the full tilt (past horizontal, 100 deg)
    the mouth is over the glass's opening, low (within 6 cm of the rim), before the bottle
    comes back upright."""
    run, _ = planned["pick_pour_place"]
    robot = run.spec.robot
    glass = run.spec.object("glass")
    p_glass = glass.X_WO[:3, 3]
    rim = p_glass[2] + glass.shape.length / 2
    table_top = rim - glass.shape.length
    for solution in run.result.solutions:
        pours = [s for s in solution.sub_trajectories() if s.creator.name == "pour"]
        assert 1 == len(pours)
        sub = pours[0]
        held = sub.start.state.scene.attachment("bottle")
        q = np.asarray(sub.start.state.q, dtype=float).copy()
        idx = [robot.joint_index(j) for j in sub.trajectory.joint_names]
        tilts, mouths = [], []
        for positions in sub.trajectory.positions:
            q[idx] = positions
            X_WB = frame_pose(robot, q, held.link) @ held.X_LO
            mouth = X_WB[:3, 3] + X_WB[:3, 2] * 0.1  # the top of the 0.2 m bottle
            bottom = X_WB[:3, 3] - X_WB[:3, 2] * 0.1

            assert mouth[2] > rim
            assert bottom[2] - 0.035 * math.sqrt(max(0.0, 1 - X_WB[2, 2] ** 2)) > table_top
            tilts.append(math.degrees(math.acos(np.clip(X_WB[2, 2], -1.0, 1.0))))
            mouths.append(mouth)
        full = mouths[int(np.argmax(tilts))]
        assert math.hypot(*(full[:2] - p_glass[:2])) < glass.shape.radius
        assert rim < full[2] < rim + 0.06
        assert math.hypot(*(mouths[0][:2] - p_glass[:2])) > glass.shape.radius  # beside it
        assert 99.0 < max(tilts) < 101.0
        assert tilts[0] < 0.01 and abs(tilts[-1] - tilts[0]) < 1e-6  # upright, and back


def test_the_solution_file_records_the_plan_and_the_spec(planned):
    """The pipeline section: the symbolic plan with each action's stage, the spec, setup."""
    _, path = planned["pick_pour_place"]
    doc = read_solution_file(path)
    pipeline = doc.pipeline
    stages = {s.id: s.path for s in doc.stages}

    assert ["pick", "pour", "place"] == [a["action"] for a in pipeline["symbolic"]["plan"]]
    for action in pipeline["symbolic"]["plan"]:
        assert action["stage_path"] == stages[action["stage"]]
    assert "pick_pour_place" == pipeline["spec"]["name"]
    assert "(filled bottle)" in pipeline["symbolic"]["facts"]
    assert {"compile_s", "grasps_s"} <= set(pipeline["setup"])
    assert json.loads(path.read_text())["format"] == "tamp-solution/1"


def test_the_same_spec_and_seed_give_the_same_solutions(planned):
    """A second run of pick_place with seed 0 finds the same costs and the same first path."""
    run, _ = planned["pick_place"]
    again = run_pipeline(run.spec, solutions=2, timeout=300.0, seed=0)

    assert run.result.costs == again.result.costs
    first = [
        s.trajectory.positions
        for s in run.result.solutions[0].sub_trajectories()
        if s.trajectory is not None
    ]
    second = [
        s.trajectory.positions
        for s in again.result.solutions[0].sub_trajectories()
        if s.trajectory is not None
    ]
    assert len(first) == len(second)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a, b)


def test_an_object_out_of_reach_fails_with_the_action_stage_and_reason(tmp_path, helpers, grasp_db):
    """A bottle 1.4 m away (on a long table): no solution; the explanation names the pick
    action, the grasp IK stage and that the pose is out of reach."""
    objects = helpers.read(helpers.SPECS / "pick_place.yaml")["objects"]
    objects[0]["shape"]["size"] = [1.4, 1.0, 0.2]
    objects[0]["pose"]["xyz"] = [1.0, 0.0, 0.1]
    objects[1]["pose"]["xy"] = [1.4, -0.2]
    spec = load_task_spec(
        helpers.spec_copy(tmp_path, "pick_place", grasp_db=grasp_db, objects=objects)
    )
    run = run_pipeline(spec, solutions=1, timeout=300.0, seed=0)
    explanation = run.explanation()

    assert not run.result
    assert explanation.startswith("action 1 pick(bottle, table) failed: stage ")
    assert "grasp pose IK" in explanation
    assert "out of reach" in explanation


def test_an_explicit_stage_tree_plans_and_passes_the_check(tmp_path, helpers, grasp_db):
    """pick_place_stages.yaml (the stage tree written by hand) finds its 2 solutions, each
    passes the dense check and leaves the bottle where its goal says."""
    spec = load_task_spec(helpers.spec_copy(tmp_path, "pick_place_stages", grasp_db=grasp_db))
    run = run_pipeline(spec, timeout=300.0)
    report = check_solution_file(run.write(tmp_path / "tree.json"))

    assert 2 == len(run.result.solutions), run.explanation()
    assert run.symbolic is None and () == run.actions
    assert [True, True] == run.goal_holds()
    assert report, report.violations


def test_per_action_templates_expand_the_goals_actions(tmp_path, helpers, grasp_db):
    """pick_place_templates.yaml: the symbolic plan's actions expand into the user's templates
    (their stage names filled in), and the solutions pass the dense check."""
    spec = load_task_spec(helpers.spec_copy(tmp_path, "pick_place_templates", grasp_db=grasp_db))
    run = run_pipeline(spec, timeout=300.0)
    names = [c.name for a in run.actions for c in a.stage.children]
    report = check_solution_file(run.write(tmp_path / "templates.json"))

    assert 2 == len(run.result.solutions), run.explanation()
    assert ["pick bottle off table", "put bottle on right_region"] == names
    assert report, report.violations


def test_the_sussman_anomaly_is_planned_and_stacked(tmp_path, helpers, grasp_db):
    """blocks_sussman.yaml: C off A first, then B onto C and A onto B; the final scene has A
    on B on C (each 5 cm block resting on the one below), and the solution checks densely."""
    from tasks.facts import scene_facts

    spec = load_task_spec(helpers.spec_copy(tmp_path, "blocks_sussman", grasp_db=grasp_db))
    run = run_pipeline(spec, timeout=300.0)
    report = check_solution_file(run.write(tmp_path / "sussman.json"))

    assert run.result, run.explanation()
    plan = [a.label for a in run.actions]
    assert plan[0] == "unstack(c, a)" and plan[-1] == "stack(a, b)"
    final = scene_facts(spec, run.result.solutions[0].end.state.scene)
    assert final.holds("on", "a", "b") and final.holds("on", "b", "c")
    assert report, report.violations


def test_feedback_finds_the_bottle_in_the_way(tmp_path, helpers, grasp_db):
    """cluttered_pick.yaml: the first plan's grasps collide with front_bottle; the pipeline
    learns (obstructs front_bottle bottle), plans again, moves front_bottle first, and the
    solution checks densely. The solution file records both plans and what was learned."""
    spec = load_task_spec(helpers.spec_copy(tmp_path, "cluttered_pick", grasp_db=grasp_db))
    run = run_pipeline(spec, timeout=300.0)
    doc = read_solution_file(run.write(tmp_path / "cluttered.json"))

    assert run.result, run.explanation()
    assert 2 == len(run.rounds)
    assert ["(obstructs front_bottle bottle)"] == run.rounds[0]["facts_added"]
    assert "pick(front_bottle, table)" == run.actions[0].label
    assert "place(bottle, right_region)" == run.actions[-1].label
    assert ["(obstructs front_bottle bottle)"] == doc.pipeline["learned"]
    assert 2 == len(doc.pipeline["rounds"])
    assert check_solution_file(doc.source)


def test_feedback_ends_when_nothing_can_help(tmp_path, helpers, grasp_db):
    """With a fixed box where front_bottle stood, moving things cannot free the grasp: the
    pipeline learns (blocked bottle), the goal is then unreachable symbolically, and planning
    ends with that explanation instead of looping."""
    objects = helpers.read(helpers.SPECS / "cluttered_pick.yaml")["objects"]
    for o in objects:
        if o["name"] == "front_bottle":
            o.update(
                movable=False, role="obstacle", shape={"type": "box", "size": [0.07, 0.07, 0.2]}
            )
            del o["mass"]
    spec = load_task_spec(
        helpers.spec_copy(tmp_path, "cluttered_pick", grasp_db=grasp_db, objects=objects)
    )
    run = run_pipeline(spec, timeout=300.0)

    assert not run.result
    assert ["(blocked bottle)"] == run.rounds[0]["facts_added"]
    assert "cannot be reached symbolically" in run.rounds[0]["replan"]
