"""Shared fixtures of the grasping tests: the Panda hand, every built-in robot's hand, the demo
bottle, quick settings."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from grasping.candidates import CandidateSettings, GraspCandidate, generate_candidates
from grasping.gripper import GripperModel, load_gripper
from grasping.objects import GraspObject
from grasping.trial import TrialSettings
from tamp.core.shapes import Cylinder

EXAMPLE_TASK = Path(__file__).with_name("example_task.yaml")


@pytest.fixture(scope="session")
def panda_hand() -> GripperModel:
    return load_gripper("panda", "hand")


@pytest.fixture(scope="session", params=["panda", "xarm6"])
def builtin_hand(request) -> GripperModel:
    """The hand of every built-in robot in turn: the Panda's parallel fingers, the xArm 6's
    linkage (one drive joint, five mimic joints)."""
    return load_gripper(request.param, "hand")


@pytest.fixture(scope="session")
def bottle() -> GraspObject:
    """The demo bottle: r = 35 mm, l = 200 mm, 0.5 kg, friction 0.5."""
    return GraspObject(Cylinder(0.035, 0.20), mass=0.5, friction=0.5)


@pytest.fixture(scope="session")
def centred_side_grasp(panda_hand: GripperModel, bottle: GraspObject) -> GraspCandidate:
    """The horizontal side grasp at the bottle's mid-height, approaching along -x."""
    for candidate in generate_candidates(bottle, panda_hand).candidates:
        if (
            candidate.kind == "side"
            and abs(candidate.p_OG[2]) < 1e-9
            and math.isclose(candidate.approach_O[0], -1.0, abs_tol=1e-9)
        ):
            return candidate
    raise AssertionError("no centred side grasp among the bottle's candidates")


BOX_GRIPPER_URDF = """<?xml version="1.0"?>
<robot name="jaws">
  <link name="palm">
    <inertial><mass value="0.5"/>
      <inertia ixx="1e-3" ixy="0" ixz="0" iyy="1e-3" iyz="0" izz="1e-3"/></inertial>
    <collision><origin xyz="0 0 0.01"/><geometry><box size="0.04 0.16 0.02"/></geometry></collision>
  </link>
  <link name="jaw_a">
    <inertial><mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 0.005 0.03"/>
      <geometry><box size="0.02 0.01 0.04"/></geometry></collision>
  </link>
  <link name="jaw_b">
    <inertial><mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
    <collision><origin xyz="0 -0.005 0.03"/>
      <geometry><box size="0.02 0.01 0.04"/></geometry></collision>
  </link>
  <joint name="jaw_a_joint" type="prismatic">
    <parent link="palm"/><child link="jaw_a"/><origin xyz="0 0 0.02"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.05" effort="50" velocity="0.1"/>
  </joint>
  <joint name="jaw_b_joint" type="prismatic">
    <parent link="palm"/><child link="jaw_b"/><origin xyz="0 0 0.02"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.05" effort="50" velocity="0.1"/>
  </joint>
</robot>
"""

BOX_GRIPPER_CONFIG = """name: jaws
urdf: jaws.urdf
groups:
  hand: [jaw_a_joint, jaw_b_joint]
end_effectors:
  gripper:
    group: hand
    parent_link: palm
    tool_frame: {name: jaws_tool, xyz: [0.0, 0.0, 0.04]}
    links: [palm, jaw_a, jaw_b]
    gripper_joints: [jaw_a_joint, jaw_b_joint]
    open: [0.05, 0.05]
    closed: [0.0, 0.0]
    max_grasp_force: 40.0
"""


#: Few candidates per object, so that database and CLI tests simulate little.
FEW_CANDIDATES = CandidateSettings(
    side_yaws=2,
    side_heights=1,
    side_elevations=(0.0,),
    top_yaws=1,
    sphere_directions=3,
    sphere_rolls=1,
)
#: One trial per candidate.
ONE_TRIAL = TrialSettings(trials=1)


@pytest.fixture(scope="session")
def box_gripper_urdf() -> str:
    """URDF of a two-jaw gripper made of boxes."""
    return BOX_GRIPPER_URDF


@pytest.fixture(scope="session")
def box_gripper_config() -> str:
    """Robot config of the two-jaw gripper (end effector ``gripper``)."""
    return BOX_GRIPPER_CONFIG


@pytest.fixture(scope="session")
def jaws(tmp_path_factory: pytest.TempPathFactory) -> GripperModel:
    """A two-jaw box gripper from its own URDF and robot config (opens to 100 mm, 40 N)."""
    folder = tmp_path_factory.mktemp("jaws")
    (folder / "jaws.urdf").write_text(BOX_GRIPPER_URDF)
    (folder / "jaws.yaml").write_text(BOX_GRIPPER_CONFIG)
    return load_gripper(folder / "jaws.yaml", "gripper")
