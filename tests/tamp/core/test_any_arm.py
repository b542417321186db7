"""Robots other than the Panda: mimic joints as one degree of freedom, the default group and
the files named in a robot config (issue 21)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tamp.core.collision.self_collision import SelfCollisionReport, write_disabled_pairs
from tamp.core.robot_config import builtin_robots, command_argument, load_robot_config
from tamp.core.robot_model import RobotModel, load_robot
from tamp.errors import InputError

ROBOTS = Path(__file__).resolve().parents[3] / "tamp" / "robots"
XARM_YAML = ROBOTS / "xarm6.yaml"
XARM_PAIRS = ROBOTS / "xarm6_disabled_collisions.yaml"


def _xarm_config(tmp_path: Path, text: str) -> Path:
    """A copy of the xArm's config in ``tmp_path`` (its pairs file named by absolute path)."""
    text = text.replace(
        "disabled_collisions_file: xarm6_disabled_collisions.yaml",
        f"disabled_collisions_file: {XARM_PAIRS}",
    )
    path = tmp_path / "arm.yaml"
    path.write_text(text)
    return path


def test_the_xarm_is_built_in() -> None:
    """The built-in robots are the Panda and the xArm 6."""
    assert ("panda", "xarm6") == builtin_robots()


def test_mimic_joints_follow_their_joint_as_one_degree_of_freedom() -> None:
    """The xArm's five mimic joints follow drive_joint: 12 joints, 7 degrees of freedom, and
    a joint vector that disagrees is corrected on the way in."""
    robot = load_robot("xarm6")
    q = robot.named_pose("ready")
    q[robot.joint_index("drive_joint")] = 0.4
    q[robot.joint_index("right_finger_joint")] = 0.1  # contradicts drive_joint

    checked = robot.check_q(q)

    assert (12, 7) == (robot.nq, robot.dof)
    followers = [robot.joint_index(name) for name in robot.mimics]
    assert np.allclose(checked[followers], 0.4)
    assert set(robot.group_indices("hand")) == {robot.joint_index("drive_joint"), *followers}


def test_sampling_draws_the_degrees_of_freedom_only() -> None:
    """Sampled states always satisfy the mimic relations (every state the self-collision
    tool and the planners see)."""
    robot = load_robot("xarm6")
    Q = robot.sample_q(np.random.default_rng(0), size=200)

    drive = Q[:, robot.joint_index("drive_joint")]
    for name in robot.mimics:
        assert np.array_equal(drive, Q[:, robot.joint_index(name)])


def test_the_panda_finger_mimic_keeps_its_samples_otherwise_unchanged() -> None:
    """The Panda's second finger mimics the first (URDF <mimic>); the arm joints of a seeded
    sample are what they were before mimic joints were modelled."""
    robot = load_robot("panda")
    rng = np.random.default_rng(3)
    raw = rng.uniform(robot.lower, robot.upper, size=(5, robot.nq))

    Q = robot.sample_q(np.random.default_rng(3), size=5)

    assert np.array_equal(raw[:, :8], Q[:, :8])
    assert np.array_equal(Q[:, 7], Q[:, 8])


def test_a_named_pose_that_contradicts_a_mimic_joint_is_refused(tmp_path: Path) -> None:
    """A named pose giving a mimic joint a value its joint contradicts names the pose."""
    text = XARM_YAML.read_text().replace(
        "    drive_joint: 0.0\n", "    drive_joint: 0.0\n    left_finger_joint: 0.3\n", 1
    )
    config = _xarm_config(tmp_path, text)

    with pytest.raises(InputError, match=r"named_poses.ready.*left_finger_joint.*drive_joint"):
        RobotModel(load_robot_config(config))


def test_the_default_group_comes_from_the_config(tmp_path: Path) -> None:
    """A MoveIt-style 'manipulator' group is the default when the config names it, and a
    config with neither an 'arm' nor default_group gets its only non-gripper group."""
    renamed = XARM_YAML.read_text().replace("  arm: [", "  manipulator: [")
    named = _xarm_config(
        tmp_path, renamed.replace("default_group: arm", "default_group: manipulator")
    )
    robot = RobotModel(load_robot_config(named))
    (tmp_path / "b").mkdir()
    implied = _xarm_config(tmp_path / "b", renamed.replace("default_group: arm\n", ""))

    assert "manipulator" == robot.default_group
    assert "manipulator" == load_robot_config(implied).default_group


def test_an_unknown_default_group_names_the_key(tmp_path: Path) -> None:
    """default_group naming no group is refused at its line."""
    config = _xarm_config(
        tmp_path, XARM_YAML.read_text().replace("default_group: arm", "default_group: arms")
    )

    with pytest.raises(InputError, match=r"arm.yaml:\d+ \(default_group\).*unknown group 'arms'"):
        load_robot_config(config)


def test_a_missing_disabled_collisions_file_names_the_file_and_the_key(tmp_path: Path) -> None:
    """A misspelt disabled_collisions_file is an error (it used to load with no pairs, so
    every plan failed 'start in collision'), and says how to generate the file."""
    config = tmp_path / "arm.yaml"
    config.write_text(
        XARM_YAML.read_text().replace(
            "xarm6_disabled_collisions.yaml", str(tmp_path / "xarm6_disabled_colisions.yaml")
        )
    )

    with pytest.raises(InputError) as caught:
        load_robot_config(config)

    message = str(caught.value)
    assert "(disabled_collisions_file)" in message
    assert "xarm6_disabled_colisions.yaml" in message
    assert f"tamp robot self-collisions {config}" in message
    assert load_robot_config(config, missing_pairs_ok=True).disabled_collisions == ()


def test_a_generated_file_names_the_command_that_regenerates_it(tmp_path: Path) -> None:
    """The header names a built-in robot by its name and any other by its config's path."""
    report = SelfCollisionReport((), 10, 0, {})
    config = tmp_path / "arm.yaml"
    config.write_text("")
    out = tmp_path / "pairs.yaml"

    write_disabled_pairs(out, report, "xarm6", command_robot=command_argument(config))

    assert f"#   tamp robot self-collisions {config} --samples 10 --seed 0" in out.read_text()
    assert "xarm6" == command_argument(XARM_YAML)
