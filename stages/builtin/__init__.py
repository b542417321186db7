"""The built-in manipulation stages (MoveIt Task Constructor's stages, in Python).

Generators: :class:`CurrentState`, :class:`FixedState`; monitoring generators that make
target poses for :class:`ComputeIK`: :class:`GenerateGraspPose` (from the grasp database),
:class:`GeneratePlacePose`, :class:`GeneratePose`. Propagators: :class:`ModifyScene`,
:class:`MoveTo`, :class:`MoveRelative`, :class:`Gripper`, :class:`Pour`. Connector:
:class:`Connect`. Composites: :class:`Pick`, :class:`Place`. The motion solvers they take are in
:mod:`stages.solvers`. See docs/builtin_stages.md.
"""

from stages.builtin._common import set_robot as set_robot
from stages.builtin.compute_ik import ComputeIK as ComputeIK
from stages.builtin.connect import Connect as Connect
from stages.builtin.current_state import CurrentState as CurrentState
from stages.builtin.fixed_state import FixedState as FixedState
from stages.builtin.generate_grasp_pose import GenerateGraspPose as GenerateGraspPose
from stages.builtin.generate_grasp_pose import GraspChoice as GraspChoice
from stages.builtin.generate_place_pose import GeneratePlacePose as GeneratePlacePose
from stages.builtin.generate_pose import GeneratePose as GeneratePose
from stages.builtin.gripper import Gripper as Gripper
from stages.builtin.modify_scene import ModifyScene as ModifyScene
from stages.builtin.move_relative import MoveRelative as MoveRelative
from stages.builtin.move_to import MoveTo as MoveTo
from stages.builtin.pick import GRASP_PROPERTIES as GRASP_PROPERTIES
from stages.builtin.pick import Pick as Pick
from stages.builtin.pick_place_base import PickPlaceBase as PickPlaceBase
from stages.builtin.place import Place as Place
from stages.builtin.pour import Pour as Pour
from stages.solvers import CartesianPlanner as CartesianPlanner
from stages.solvers import JointInterpolationPlanner as JointInterpolationPlanner
from stages.solvers import SamplingPlanner as SamplingPlanner

__all__ = [
    "GRASP_PROPERTIES",
    "CartesianPlanner",
    "ComputeIK",
    "Connect",
    "CurrentState",
    "FixedState",
    "GenerateGraspPose",
    "GeneratePlacePose",
    "GeneratePose",
    "GraspChoice",
    "Gripper",
    "JointInterpolationPlanner",
    "ModifyScene",
    "MoveRelative",
    "MoveTo",
    "Pick",
    "PickPlaceBase",
    "Place",
    "Pour",
    "SamplingPlanner",
    "set_robot",
]
