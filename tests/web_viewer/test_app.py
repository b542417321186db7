"""The viewer application without a browser: choosing solutions, playback, and the scene
nodes following the file's scene changes."""

from __future__ import annotations

import time

import numpy as np
import pytest

from web_viewer.app import Viewer, solution_label
from web_viewer.playback import Timeline


@pytest.fixture(scope="module")
def viewer(demo, panda):
    v = Viewer(demo, port=0, robot=panda)
    yield v
    v.close()


def test_serves_on_localhost(viewer):
    """The server listens on 127.0.0.1 at the port it reports."""
    assert f"http://127.0.0.1:{viewer.port}/" == viewer.url


def test_labels_rank_solutions_and_name_failures(demo):
    """Solutions are labelled #1, #2 with their cost; a failure with its stage and reason."""
    labels = [solution_label(demo, i) for i in range(len(demo.solutions))]

    assert labels[0].startswith("#1  cost ")
    assert labels[1].startswith("#2  cost ")
    assert labels[2].startswith("✗ side grasp: IK: all ")


def test_selecting_a_failure_shows_where_it_failed(viewer, demo):
    """Choosing the failure shows its failed state and its comment in the details."""
    index = demo.solutions.index(demo.failures[0])

    viewer.select(index)

    np.testing.assert_array_equal(demo.states[demo.failures[0].failed_state].q, viewer.frame().q)
    assert "in collision" in viewer._gui_details.content
    viewer.select(0)


def test_scene_nodes_follow_the_attach(viewer, demo):
    """Object nodes exist for every object; after the attach the bottle node moves with the
    hand, before it the node stays where the bottle stood."""
    timeline = Timeline(demo, 0)
    t_attach = next(t for t, s in timeline.scene_changes() if s.scene_change.action == "attach")
    viewer.select(0)

    viewer.set_time(t_attach / 2)
    at_rest = np.array(viewer._objects["bottle"][0].position)
    viewer.set_time(timeline.duration)
    lifted = np.array(viewer._objects["bottle"][0].position)

    assert {"table", "bottle", "wall", "crate"} == set(viewer._objects)
    np.testing.assert_allclose(demo.initial_scene.object("bottle").X_WO[:3, 3], at_rest)
    assert 0.14 < lifted[2] - at_rest[2] < 0.16


def test_the_robot_parts_are_posed_by_forward_kinematics(viewer, demo, panda):
    """Each visual part is one node at ``X_WJ(q) X_JG`` (no node per joint), and the robot's
    toggle hides all of them at once (their common parent)."""
    from tamp.core.transforms import pose_to_xyz_wxyz
    from web_viewer.playback import RobotPoser

    viewer.select(0)
    t = 0.5 * Timeline(demo, 0).duration
    viewer.set_time(t)
    X_WG = RobotPoser(panda).visual_poses(viewer.frame().q)
    names = [g.name for g in panda.visual_model.geometryObjects]

    assert len(names) == len(viewer._part_nodes)
    for name, (_, _, handle) in zip(names, viewer._part_nodes, strict=True):
        xyz, wxyz = pose_to_xyz_wxyz(X_WG[name])
        np.testing.assert_allclose(handle.position, xyz, atol=1e-9)
        assert abs(abs(float(np.dot(handle.wxyz, wxyz))) - 1.0) < 1e-9  # q and -q: one rotation
    viewer.set_robot_visible(False)
    assert not viewer._robot_root.visible
    viewer.set_robot_visible(True)
    assert viewer._robot_root.visible


def test_playback_advances_and_stops_at_the_end(viewer):
    """Playing at 4x speed without looping reaches the end and pauses there."""
    viewer.select(0)
    viewer._gui_loop.value = False
    viewer._gui_speed.value = 4.0

    viewer.play()
    deadline = time.monotonic() + 10.0
    while viewer.playing and time.monotonic() < deadline:
        time.sleep(0.05)

    assert not viewer.playing
    assert viewer.timeline.duration == viewer.time


def test_a_live_update_keeps_what_plays(viewer, demo):
    """A newer snapshot of the same task (here: the same file read again) relabels the
    lists but keeps the solution shown and its time."""
    from stages.record import read_solution_file

    viewer.select(1)
    viewer.set_time(0.5)
    shown = viewer.record.id

    viewer.update(read_solution_file(demo.source))

    assert shown == viewer.record.id
    assert 0.5 == viewer.time
    assert viewer._labels[1] == viewer._gui_solution.value
    viewer.select(0)


def test_loading_another_file_rebuilds_the_panel(demo, panda, physics_path):
    """load() shows another file in the same server: its solutions, from the first."""
    from stages.record import read_solution_file
    from web_viewer.physics import read_physics

    with Viewer(demo, port=0, robot=panda) as v:
        v.select(1)

        v.load(read_solution_file(physics_path), read_physics(physics_path))

        assert v._labels[0].endswith("sim ✗")
        assert v.file.solutions[0].id == v.record.id
        assert 0.0 == v.time
