"""The symbolic-plan panel of the viewer: shown for a solution file with a ``pipeline``
section (the plan's actions with their stage-subtree counts, the initial facts, the setup
times), absent for a file without one."""

from __future__ import annotations

import json

import pytest
import viser

from stages.record import read_solution_file
from web_viewer.app import Viewer

#: a hand-made pipeline section over the demo's stage tree: "reach" is a prefix of the stage
#: name "reach pre-grasp" but not a stage of its own
PIPELINE = {
    "spec_file": "/specs/pick_bottle.yaml",
    "spec": {"name": "pick up the bottle"},
    "symbolic": {
        "problem": "(define (problem pick_bottle) (:domain manipulation))",
        "algorithm": "astar",
        "time_s": 0.0015,
        "facts": ["(hand-empty)", "(on bottle table)", "(clear bottle)"],
        "plan": [
            {
                "index": 1,
                "action": "pick",
                "args": ["bottle", "table"],
                "stage": 2,
                "stage_path": "pick up the bottle/reach pre-grasp",
            },
            {
                "index": 2,
                "action": "lift",
                "args": ["bottle"],
                "stage": 10,
                "stage_path": "pick up the bottle/lift",
            },
            {
                "index": 3,
                "action": "reach",
                "args": [],
                "stage": 99,
                "stage_path": "pick up the bottle/reach",
            },
        ],
    },
    "setup": {"compile_s": 2.2214, "grasps_s": 0.1387},
}


def _folders(viewer: Viewer) -> list[viser.GuiFolderHandle]:
    containers = viewer.server.gui._container_handle_from_uuid.values()
    return [h for h in containers if isinstance(h, viser.GuiFolderHandle)]


@pytest.fixture(scope="module")
def planned(demo_path, tmp_path_factory):
    """The demo's solution file with the pipeline section added."""
    doc = json.loads(demo_path.read_text())
    doc["pipeline"] = PIPELINE
    path = tmp_path_factory.mktemp("pipeline") / "demo_pipeline.json"
    path.write_text(json.dumps(doc))
    return read_solution_file(path)


@pytest.fixture(scope="module")
def viewer(planned, panda):
    v = Viewer(planned, port=0, robot=panda)
    yield v
    v.close()


def test_plan_lists_actions_with_their_subtree_counts(viewer, planned):
    """One numbered line per action: the call, its stage's own counts and time, then the
    summed counts of the stage and the stages below it; an action whose stage path is not a
    whole stage path of the tree says so."""
    reach, lift = planned.stages[2], planned.stages[10]
    expected = "\n".join(
        [
            "3 action(s), found by `astar` in 1.5 ms from `pick_bottle.yaml`",
            "",
            f"1. `pick(bottle, table)`: ✓ 2 ✗ 0, {reach.compute_time:.2f} s  ",
            "   subtree (4 stages): ✓ 4 ✗ 1",
            f"2. `lift(bottle)`: ✓ 2 ✗ 0, {lift.compute_time:.2f} s  ",
            "   subtree (1 stages): ✓ 2 ✗ 0",
            "3. `reach()`: *no stage in the tree*",
        ]
    )

    assert "pick up the bottle/reach pre-grasp" == reach.path
    assert expected == viewer._gui_plan.content


def test_facts_are_in_a_collapsed_folder(viewer):
    """The initial facts sit in their own folder, closed at first, one fact a line."""
    folder = next(f for f in _folders(viewer) if f.label.startswith("Initial facts"))

    assert "Initial facts (3)" == folder.label
    assert not folder.expand_by_default
    assert "```\n(hand-empty)\n(on bottle table)\n(clear bottle)\n```" == viewer._gui_facts.content


def test_setup_times_are_shown(viewer):
    """Setup times are named without their ``_s`` suffix, in ms below one second."""
    expected = "setup (not in the planning budget): compile 2.22 s, grasps 139 ms"

    assert expected == viewer._gui_setup.content


def test_panel_sits_before_the_stage_tree(viewer):
    """The symbolic-plan folder comes after playback and before the stage inspector and the
    stage tree."""
    labels = [f.label for f in _folders(viewer)]

    assert [
        "Task",
        "Solutions",
        "Playback",
        "Symbolic plan",
        "Initial facts (3)",
        "Stage inspector",
        "Stage tree",
        "Markers",
        "Compare",
    ] == labels


def test_file_without_pipeline_has_no_panel(demo, panda):
    """A file planned without the pipeline gets the same folders less the symbolic plan."""
    with Viewer(demo, port=0, robot=panda) as plain:
        labels = [f.label for f in _folders(plain)]

        assert demo.pipeline is None
        assert [
            "Task",
            "Solutions",
            "Playback",
            "Stage inspector",
            "Stage tree",
            "Markers",
            "Compare",
        ] == labels
        assert plain._gui_plan is None


def test_the_plans_tried_by_feedback_are_listed(planned):
    """With two rounds, the panel lists both plans, their outcome and what the first taught."""
    from web_viewer.app import _plan_markdown

    rounds = [
        {
            "plan": ["pick(bottle, table)"],
            "outcome": "action 1 failed",
            "facts_added": ["(obstructs box bottle)"],
            "reasons": ["3 failure(s) of pick(bottle, table) collide with box"],
        },
        {
            "plan": ["pick(box, table)", "place(box, table)", "pick(bottle, table)"],
            "outcome": "solved",
        },
    ]
    text = _plan_markdown(planned, {**PIPELINE, "rounds": rounds})

    assert "**2 symbolic plans tried**" in text
    assert "1. failed: `pick(bottle, table)`" in text
    assert (
        "   learned `(obstructs box bottle)`: 3 failure(s) of pick(bottle, table) collide with box"
        in text
    )
    assert "2. solved: `pick(box, table), place(box, table), pick(bottle, table)`" in text
