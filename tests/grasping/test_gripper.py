"""The gripper model: measured from the robot's URDF and config, for the Panda and others."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from grasping.gripper import GripperModel, load_gripper
from tamp.core.robot_config import load_robot_config
from tamp.errors import InputError


def test_panda_hand_geometry(panda_hand: GripperModel) -> None:
    """The Panda hand opens to 80 mm, closes to 0, and its tool frame sits between the pads."""
    assert math.isclose(0.08, panda_hand.width_open, abs_tol=1e-3)
    assert math.isclose(0.0, panda_hand.width_closed, abs_tol=1e-3)
    lo, hi = panda_hand.pad_approach
    assert lo < 0.0 < hi
    assert panda_hand.palm_approach < lo
    assert (0.04, 0.04) == panda_hand.open
    assert 70.0 == panda_hand.max_force
    assert "panda_tool" == panda_hand.tool_frame


def test_hand_urdf_is_standalone(panda_hand: GripperModel) -> None:
    """The hand URDF has the hand's links only, no visuals or mimic, and absolute mesh paths."""
    text = panda_hand.urdf_text

    assert "<visual" not in text and "<mimic" not in text
    assert "panda_link7" not in text
    assert "package://" not in text
    assert panda_hand.urdf_file().is_file()


def test_joint_values_follow_the_width(panda_hand: GripperModel) -> None:
    """A width maps linearly onto both finger joints, clipped to the span."""
    half = panda_hand.joint_values((panda_hand.width_open + panda_hand.width_closed) / 2)

    assert pytest.approx((0.02, 0.02), abs=1e-9) == half
    assert (0.04, 0.04) == panda_hand.joint_values(1.0)


def test_unknown_end_effector_is_an_input_error() -> None:
    """Asking for an end effector the config lacks names the config and the known ones."""
    with pytest.raises(InputError, match=r"no end effector 'claw'.*hand"):
        load_gripper("panda", "claw")


def test_gripper_joints_must_be_below_the_hand() -> None:
    """A gripper joint that is not in the hand's subtree is refused with its name."""
    config = load_robot_config("panda")
    ee = dataclasses.replace(
        config.end_effectors["hand"], gripper_joints=("panda_joint7",), open=(0.1,), closed=(0.0,)
    )
    bad = dataclasses.replace(config, end_effectors={"hand": ee})

    with pytest.raises(InputError, match="panda_joint7"):
        load_gripper(bad, "hand")


def test_another_parallel_gripper_through_its_config(jaws: GripperModel) -> None:
    """A two-jaw gripper from its own URDF and config is measured from its box geometry."""

    assert "jaws/gripper" == jaws.name
    assert math.isclose(0.10, jaws.width_open, abs_tol=1e-9)
    assert math.isclose(0.0, jaws.width_closed, abs_tol=1e-9)
    assert pytest.approx((-0.01, 0.03), abs=1e-9) == jaws.pad_approach
    assert math.isclose(-0.02, jaws.palm_approach, abs_tol=1e-9)
    assert 40.0 == jaws.max_force


def test_geometry_hash_changes_with_the_fingers(
    tmp_path: Path, jaws: GripperModel, box_gripper_urdf: str, box_gripper_config: str
) -> None:
    """Longer jaws give another geometry hash (and so other database keys)."""
    (tmp_path / "jaws.yaml").write_text(box_gripper_config)
    (tmp_path / "jaws.urdf").write_text(
        box_gripper_urdf.replace("0.02 0.01 0.04", "0.02 0.01 0.06")
    )
    short = jaws.geometry_hash

    longer = load_gripper(load_robot_config(tmp_path / "jaws.yaml"), "gripper").geometry_hash

    assert short != longer


def test_a_linkage_gripper_with_mimic_joints() -> None:
    """The xArm gripper (one revolute drive joint, five <mimic> joints): its fingers are the
    two finger links, its width is measured from their geometry and inverted monotonically,
    and its hash differs from the Panda's."""
    xarm = load_gripper("xarm6", "hand")

    assert {("left_finger", 1), ("right_finger", -1)} == set(xarm.fingers)
    assert xarm.linkage and len(xarm.mimic_joints) == 5
    assert 0.085 < xarm.width_open < 0.09 and xarm.width_closed < 0.003
    assert (0.0,) == pytest.approx(xarm.joint_values(xarm.width_open), abs=1e-6)
    assert (0.85,) == pytest.approx(xarm.joint_values(0.0), abs=1e-6)
    values = [xarm.joint_values(w)[0] for w in (0.02, 0.04, 0.06, 0.08)]
    assert values == sorted(values, reverse=True)  # wider: nearer open (0)
    assert xarm.geometry_hash != load_gripper("panda", "hand").geometry_hash


def test_a_linkage_palm_is_checked_line_by_line() -> None:
    """The xArm's inner knuckles reach between its fingers: a line through the middle misses
    the knuckles and meets only the base, a line through a knuckle meets it further out."""
    xarm = load_gripper("xarm6", "hand")

    front = xarm.palm_front(np.array([0.0, 0.06]), np.array([0.0, 0.0]), 0.0)

    assert np.isfinite(front).all()
    assert front[1] > front[0] + 0.01


def _jaws_with(tmp_path: Path, urdf: str, config: str, extra: str) -> Path:
    (tmp_path / "jaws.urdf").write_text(urdf)
    (tmp_path / "jaws.yaml").write_text(config + extra)
    return tmp_path / "jaws.yaml"


def test_a_gripper_closing_by_a_joint_value_per_width(
    tmp_path: Path, jaws: GripperModel, box_gripper_urdf: str, box_gripper_config: str
) -> None:
    """A ``width_table`` in the config gives the joint values per width (linear between its
    rows), not the geometry, and is part of the gripper's key."""
    table = "    width_table: [[0.0, 0.0, 0.0], [0.05, 0.02, 0.02], [0.1, 0.05, 0.05]]\n"
    path = _jaws_with(tmp_path, box_gripper_urdf, box_gripper_config, table)

    tabled = load_gripper(load_robot_config(path), "gripper")

    assert pytest.approx((0.02, 0.02)) == tabled.joint_values(0.05)
    assert pytest.approx((0.035, 0.035)) == tabled.joint_values(0.075)
    assert pytest.approx((0.05, 0.05)) == tabled.joint_values(0.2)  # clipped to the table
    assert pytest.approx((0.025, 0.025)) == jaws.joint_values(0.05)  # the geometry's, linear
    assert tabled.geometry_hash != jaws.geometry_hash
    assert math.isclose(0.125, tabled.width_rate(0.03))  # 50 mm over 0.4 of the joints' travel


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ("    width_table: [[0.05, 0.0, 0.0], [0.01, 0.05, 0.05]]\n", "strictly increasing"),
        ("    width_table: [[0.0, 0.0], [0.1, 0.05, 0.05]]\n", r"width_table\[0\]"),
        ("    width_table: [[0.0, 0.0, 0.0]]\n", "at least 2 item"),
        ("    finger_contact: {stiffness: 30000.0}\n", "needs the other"),
        ("    finger_contact: {lateral_friction: -1.0}\n", ">= 0"),
        ("    finger_contact: {stifness: 30000.0}\n", "stifness"),
    ],
)
def test_bad_width_tables_and_contacts_name_the_key(
    tmp_path: Path, box_gripper_urdf: str, box_gripper_config: str, extra: str, message: str
) -> None:
    """A bad ``width_table`` or ``finger_contact`` is an InputError naming the file, the line
    and the key."""
    path = _jaws_with(tmp_path, box_gripper_urdf, box_gripper_config, extra)

    with pytest.raises(InputError, match=message) as error:
        load_robot_config(path)

    assert "jaws.yaml:15" in str(error.value)


@pytest.mark.parametrize("robot", ["panda", "xarm6"])
def test_width_and_joint_values_round_trip_for_every_builtin_gripper(robot: str) -> None:
    """``width_at(joint_values(w)) == w`` across the span of every built-in gripper, and the
    efforts that squeeze with a force are that force for jaws and force x d width / d q (the
    virtual work) for a linkage."""
    gripper = load_gripper(robot, "hand")
    widths = np.linspace(gripper.width_closed + 1e-3, gripper.width_open - 1e-3, 7)

    back = [gripper.width_at(gripper.joint_values(w)) for w in widths]
    q = gripper.joint_values(0.07)
    h = 1e-4
    dq = (gripper.joint_values(0.07 + h)[0] - gripper.joint_values(0.07 - h)[0]) / (2 * h)

    assert pytest.approx(widths.tolist(), abs=2e-4) == back
    efforts = gripper.joint_efforts(30.0, q)
    if gripper.linkage:
        assert pytest.approx(30.0 / abs(dq), rel=0.05) == efforts[0]
    else:
        assert (30.0,) * len(gripper.joint_names) == efforts
