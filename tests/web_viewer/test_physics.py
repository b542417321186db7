"""The physics replay in the viewer: the reader of a solution's ``physics`` block, its
interpolation, and the viewer showing the verdict and playing the simulated poses and liquid."""

from __future__ import annotations

import numpy as np
import pytest

from stages.record import read_solution_file
from tamp.errors import InputError
from web_viewer.app import Viewer
from web_viewer.physics import parse_physics, read_physics
from web_viewer.playback import Timeline

#: how far the hand-made replay lets the bottle slide (m), as conftest's physics_path
DRIFT = 0.05

BLOCK = {
    "verdict": "failure",
    "reasons": ["bottle fell over"],
    "first_drift_segment": 2,
    "sim_speed": 8.0,
    "track": {
        "t": [0.0, 1.0, 2.0],
        "objects": {"box": [[0, 0, 0, 1, 0, 0, 0], [1, 0, 0, 1, 0, 0, 0], [1, 2, 0, 0, 0, 0, 1]]},
        "liquid": {"glass": [[[0, 0, 0]], [[0, 0, 1]], [[0, 0, 3]]]},
    },
}


def test_a_block_is_read_and_interpolated():
    """Positions and liquid are interpolated linearly between samples and clamped at the
    ends; the verdict, reasons and drift segment are kept."""
    record = parse_physics(BLOCK)

    poses = record.track.object_poses(0.5)
    late = record.track.object_poses(5.0)

    assert ("failure", ("bottle fell over",), 2, 8.0) == (
        record.verdict,
        record.reasons,
        record.first_drift_segment,
        record.sim_speed,
    )
    np.testing.assert_allclose([0.5, 0.0, 0.0], poses["box"][:3, 3])
    np.testing.assert_allclose(np.diag([-1.0, -1.0, 1.0]), late["box"][:3, :3], atol=1e-12)
    np.testing.assert_allclose([[0.0, 0.0, 2.0]], record.track.liquid_at(1.5)["glass"])
    assert "physics ✗ (drift in segment 3): bottle fell over" == record.summary()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"verdict": "maybe"}, "physics.verdict: expected one of success, failure"),
        ({"first_drift_segment": -1}, "physics.first_drift_segment: expected an index"),
        (
            {"track": {"t": [0.0, 1.0], "objects": {"box": [[0, 0, 0, 1, 0, 0, 0]]}}},
            "physics.track.objects.box: expected 2 poses",
        ),
        ({"track": {"t": [1.0, 0.0]}}, "physics.track.t: sample times must not decrease"),
        (
            {"track": {"t": [0.0], "objects": {"box": [[0, 0, 0, 0, 0, 0, 0]]}}},
            "physics.track.objects.box: a quaternion is zero",
        ),
    ],
)
def test_a_bad_block_names_its_key(change, message):
    """A bad block is one InputError naming the JSON path and what was expected."""
    with pytest.raises(InputError, match=message.replace("(", r"\(")):
        parse_physics({**BLOCK, **change}, where="f.json")


def test_the_file_block_is_read_by_solution_id(physics_path, demo):
    """read_physics finds the block of the best solution (by its id) and nothing else."""
    table = read_physics(physics_path)

    assert [demo.solutions[0].id] == list(table)
    assert not table[demo.solutions[0].id].ok


@pytest.fixture(scope="module")
def viewer(physics_path, panda):
    v = Viewer(
        read_solution_file(physics_path), port=0, robot=panda, physics=read_physics(physics_path)
    )
    yield v
    v.close()


def test_the_verdict_is_in_the_label_and_the_details(viewer):
    """The best solution's label ends with its verdict; the physics panel gives the reason."""
    viewer.select(0)

    assert viewer._labels[0].endswith("sim ✗")
    assert "drifted 5.0 cm" in viewer._gui_physics_text.content
    assert "simulated at 12.5x real time" in viewer._gui_physics_text.content


def test_simulated_poses_replace_or_join_the_planned_ones(viewer, physics_path):
    """At the end of the lift, "simulated" puts the bottle node DRIFT further along y than
    "planned"; "both" keeps the planned node and shows the simulated copy there; the liquid
    spheres are shown with the simulated objects only."""
    viewer.select(0)
    end = Timeline(viewer.file, 0).duration

    positions = {}
    for mode in ("planned", "simulated", "both"):
        viewer.set_physics_mode(mode)
        viewer.set_time(end)
        positions[mode] = np.array(viewer._objects["bottle"][0].position)
        if mode == "both":
            ghost = np.array(viewer._sim_objects["bottle"].position)
            assert viewer._sim_objects["bottle"].visible
        liquid = viewer._liquid["bottle"]
        assert liquid.visible == (mode != "planned")

    np.testing.assert_allclose(
        DRIFT, positions["simulated"][1] - positions["planned"][1], atol=1e-6
    )
    np.testing.assert_allclose(positions["planned"], positions["both"])
    np.testing.assert_allclose(positions["simulated"], ghost, atol=1e-6)
    np.testing.assert_allclose(
        positions["simulated"][:2], viewer._liquid["bottle"].points[1][:2], atol=1e-3
    )
    viewer.set_physics_mode("simulated")
