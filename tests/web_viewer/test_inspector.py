"""The viewer as an inspector, without a browser: a stage's own solutions and failures,
sorting, a failure drawn in 3D (ghost, colliding pair, IK target, Cartesian parts), markers by
kind, comparing two solutions, the stage playing marked in the tree."""

from __future__ import annotations

import numpy as np
import pytest

from stages.record import Segment, SolutionRecord
from stages.trajectory import JointTrajectory
from web_viewer.app import Viewer
from web_viewer.inspector import colliding_pairs, failure_kind, sort_entries, stage_entries
from web_viewer.overlays import RED, failure_view
from web_viewer.playback import RobotPoser, Timeline


@pytest.fixture(scope="module")
def viewer(demo, panda):
    v = Viewer(demo, port=0, robot=panda)
    yield v
    v.close()


def _stage(file, name):
    return next(s for s in file.stages if s.name == name)


@pytest.mark.parametrize(
    ("comment", "pairs"),
    [
        (
            "IK: all 4 solution(s) in collision: panda_hand - wall, panda_link4 - table",
            [("panda_hand", "wall"), ("panda_link4", "table")],
        ),
        (
            "eef in collision: panda_leftfinger - right_bottle (all 2 IK solution(s))",
            [("panda_leftfinger", "right_bottle")],
        ),
        (
            "arm: rrt_connect: start state in collision: panda_link7 - box3",
            [("panda_link7", "box3")],
        ),
        ("in collision after the change: panda_hand - bottle", [("panda_hand", "bottle")]),
        ("min_distance not reached (0.02 < 0.05): joint panda_joint5 would jump", []),
    ],
)
def test_colliding_pairs_are_read_from_the_comment(comment, pairs):
    """Every comment form the stages write gives its pairs; a comment without one none."""
    assert pairs == colliding_pairs(comment)


def test_a_leaf_lists_its_own_solutions_and_failures(demo):
    """The side grasp (a MoveTo that failed) lists its failure; the top grasp its one
    sub-solution, taken from the task solution that used it; the task lists everything."""
    side, top = _stage(demo, "side grasp"), _stage(demo, "top grasp")

    side_entries = stage_entries(demo, side.id)
    top_entries = stage_entries(demo, top.id)

    assert [(demo.failures[0].id, True)] == [(e.id, e.failed) for e in side_entries]
    assert 1 == len(top_entries)
    assert [top.id] == [s.stage for s in top_entries[0].record.segments]
    assert top_entries[0].id in top.solution_ids
    assert len(demo.solutions) == len(stage_entries(demo, 0))


def test_a_container_lists_its_part_of_each_solution_and_the_failures_below(demo):
    """The alternatives container holds one part per task solution (each one segment of
    its chosen child) and the side grasp's failure."""
    reach = _stage(demo, "reach pre-grasp")

    entries = stage_entries(demo, reach.id)

    assert [False, False, True] == [e.failed for e in entries]
    assert {"top grasp", "top grasp, turned"} == {
        demo.stages[e.record.segments[0].stage].name for e in entries if not e.failed
    }


def test_entries_sort_by_cost_id_and_comment(demo):
    """Cheapest first with failures last; by id ascending; by comment alphabetically."""
    entries = stage_entries(demo, 0)

    by_cost = [e.cost for e in sort_entries(entries, "cost")]
    by_id = [e.id for e in sort_entries(entries, "id")]

    assert sorted(by_cost) == by_cost
    assert sorted(by_id) == by_id
    assert [e.comment.lower() for e in sort_entries(entries, "comment")] == sorted(
        e.comment.lower() for e in entries
    )


def test_choosing_a_stage_lists_it_and_an_entry_plays_it(viewer, demo):
    """Choosing the side grasp lists its failure with the comment; showing that entry plays
    the failure and draws its overlay."""
    side = _stage(demo, "side grasp")

    entries = viewer.select_stage(side.id)
    viewer.show_entry(0)

    assert "in collision: panda_hand - wall" in viewer._gui_entries.content
    assert entries[0].record is viewer.record
    assert viewer.failure_view is not None
    viewer.select_stage(None)
    viewer.select(0)


def test_an_ik_failure_shows_a_colliding_solution_with_the_pair_in_red(demo, panda, viewer):
    """The side grasp failed because every IK solution collides (hand - wall, link4 -
    table): the overlay's ghost is an IK solution that reaches the target frame, the two
    links are painted red, the wall and the table are drawn red, each name is labelled."""
    failure = demo.failures[0]
    poser = RobotPoser(panda)

    view = failure_view(demo, failure, panda, poser)
    viewer.select(demo.solutions.index(failure))

    X_WT = view.targets[0]
    np.testing.assert_allclose(X_WT, poser.frame_pose(view.q, "panda_tool"), atol=1e-3)
    assert "ik" == view.kind and view.ik_solution
    assert {"panda_hand", "panda_link4"} == set(view.links)
    assert ["wall", "table"] == list(view.objects)
    assert {"panda_hand", "panda_link4", "wall", "table"} <= {text for text, _ in view.labels}
    assert {"panda_hand": RED, "panda_link4": RED} == viewer._failure.ghost._painted
    assert viewer._failure.ghost.visible
    viewer.select(0)
    assert not viewer._failure.ghost.visible


def test_a_cartesian_failure_has_an_achieved_and_a_missing_part(demo, panda):
    """A lift that stopped half way: the achieved part runs from the arrow's start along the
    path the tool took, the missing part from there to the arrow's end."""
    best = demo.solutions[0]
    lift = best.segments[-1]
    half = lift.trajectory
    n = len(half.times) // 2
    cut = JointTrajectory(
        joint_names=half.joint_names, times=half.times[:n], positions=half.positions[:n]
    )
    arrow = next(m for m in lift.markers if m.kind == "arrow")
    failed_lift = Segment(
        stage=lift.stage,
        stage_name=lift.stage_name,
        solution=999,
        kind="trajectory",
        start=lift.start,
        end=None,
        trajectory=cut,
        cost=float("inf"),
        comment="min_distance not reached (0.07 < 0.15)",
        markers=(arrow,),
    )
    record = SolutionRecord(
        999, lift.stage, True, float("inf"), failed_lift.comment, (failed_lift,)
    )

    view = failure_view(demo, record, panda, RobotPoser(panda))

    start, end = np.array(arrow.data["start"]), np.array(arrow.data["end"])
    assert "cartesian" == failure_kind(demo, record)
    np.testing.assert_allclose(start, view.achieved[0])
    np.testing.assert_allclose(view.achieved[-1], view.missing[0])
    np.testing.assert_allclose(end, view.missing[1])
    reached = np.linalg.norm(view.achieved[-1] - start) / np.linalg.norm(end - start)
    assert 0.2 < reached < 0.8


def test_markers_have_a_kind_and_toggle(viewer, demo):
    """The best solution's markers are an IK target (MoveTo) and two Cartesian arrows;
    unticking the arrows hides exactly those."""
    viewer.select(0)

    counts = viewer.marker_counts
    viewer.set_marker_visible("Cartesian arrows", False)
    hidden = {c for c in counts if not viewer.markers_visible(c)}
    viewer.set_marker_visible("Cartesian arrows", True)

    assert {"Cartesian arrows": 2, "IK targets": 1} == counts
    assert {"Cartesian arrows"} == hidden
    assert all(viewer.markers_visible(c) for c in counts)


def test_compare_draws_the_other_solution_as_a_ghost(viewer, demo, panda):
    """Comparing #1 with #2 poses the ghost at #2's joints at the same time and lists
    both costs and durations."""
    viewer.select(0)
    viewer.compare(1)
    t = 0.5 * Timeline(demo, 1).duration

    viewer.set_time(t)

    q_other = Timeline(demo, 1).frame_at(t).q
    X_WJ = RobotPoser(panda).joint_poses(q_other)
    ghost = viewer._compare_ghost
    np.testing.assert_allclose(X_WJ[7][:3, 3], ghost._joints[7].position, atol=1e-6)
    assert ghost.visible
    text = viewer._gui_compare_text.content
    assert f"{demo.solutions[1].cost:.4g}" in text and f"{demo.solutions[0].duration:.2f}" in text
    viewer.compare(None)
    assert not ghost.visible


def test_the_stage_playing_is_marked_in_the_tree(viewer, demo):
    """During the lift the tree marks the lift ▶ and bold."""
    viewer.select(0)
    timeline = Timeline(demo, 0)

    viewer.set_time(timeline.starts[-1] + 0.5 * timeline.segments[-1].duration)

    assert "▶ **lift**" in viewer._gui_tree.content
