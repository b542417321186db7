"""Place: lower a held object onto a support, release it (open, forbid, detach) and retreat."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import (
    as_names,
    declare_object_properties,
    resolve_eef,
    resolve_robot,
)
from stages.builtin.compute_ik import ComputeIK
from stages.builtin.generate_place_pose import GeneratePlacePose
from stages.builtin.gripper import Gripper
from stages.builtin.modify_scene import ModifyScene
from stages.builtin.move_relative import MoveRelative
from stages.builtin.pick import GRASP_PROPERTIES
from stages.container import SerialContainer
from stages.controller import Controller
from stages.solvers import CartesianPlanner, JointInterpolationPlanner, Solver
from stages.stage import Stage
from tamp.core.robot_model import RobotModel

__all__ = ["LOWER_CONTROLLER", "Place"]

#: How ``lower object`` is driven by default: it ends with the object on its support, so a
#: joint-space impedance (N·m/rad, N·m·s/rad, every arm joint) that yields a few millimetres
#: to the contact instead of pressing with the joints' full torque.
LOWER_CONTROLLER = Controller.compliant(stiffness=400.0, damping=20.0)


class Place(SerialContainer):
    """Places the held ``object`` (MTC's Place): a serial container of

    1. ``lower object``: :class:`MoveRelative` along ``lower_direction`` (world, default
       down) by ``lower_min_distance`` to ``lower_max_distance`` m; planned backwards from the
       place pose, so it ends there;
    2. ``place pose IK``: :class:`ComputeIK` around the place generator (default a
       :class:`GeneratePlacePose` for ``object`` on ``support`` at ``pose`` or in ``region``
       with ``samples``, ``z_rotations`` and ``clearance``, monitoring ``monitored``, usually
       the pick), up to ``max_ik_solutions`` per pose;
    3. ``open gripper``: :class:`Gripper` to the end effector's open values;
    4. ``forbid contact``: collisions of the object with the end effector's links count again;
    5. ``detach object``: the object stays in the world where it is;
    6. ``retreat``: :class:`MoveRelative` along ``retreat_direction`` (tool frame, default
       back out along the approach axis) by ``retreat_min_distance`` to
       ``retreat_max_distance`` m.

    ``lower_controller`` drives the lowering (default :data:`LOWER_CONTROLLER`, compliant:
    it ends in contact); the others take their stages' defaults (position; the open by
    position).

    The children are attributes (``lower``, ``place_ik``, ``generator``, ``open``,
    ``forbid_contact``, ``detach``, ``retreat``); a Connect belongs before the place (from
    the pick's end to the lowering's start).
    """

    kind = "place"

    def __init__(
        self,
        name: str = "place",
        *,
        object: str,
        monitored: Stage | None = None,
        place_generator: Stage | None = None,
        support: str | None = None,
        pose: np.ndarray | None = None,
        region: Sequence[float] | None = None,
        samples: int = 4,
        z_rotations: int | None = None,
        clearance: float = 0.001,
        lower_direction: Sequence[float] = (0.0, 0.0, -1.0),
        lower_min_distance: float = 0.03,
        lower_max_distance: float = 0.1,
        retreat_direction: Sequence[float] | None = None,
        retreat_min_distance: float = 0.05,
        retreat_max_distance: float = 0.1,
        max_ik_solutions: int = 2,
        min_solution_distance: float = 0.1,
        cartesian: CartesianPlanner | None = None,
        gripper_solver: Solver | None = None,
        lower_controller: Controller = LOWER_CONTROLLER,
        robot: RobotModel | None = None,
        eef: str | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        declare_object_properties(self, "place", object, robot, eef)
        if support is not None:
            as_names(support, "support")
        cartesian = CartesianPlanner() if cartesian is None else cartesian
        fwd = GRASP_PROPERTIES

        self.lower = MoveRelative(
            "lower object",
            lower_direction,
            reference="world",
            min_distance=lower_min_distance,
            max_distance=lower_max_distance,
            solver=cartesian,
            controller=lower_controller,
            forwarded_properties=fwd,
        )
        if place_generator is None:
            place_generator = GeneratePlacePose(
                "generate place pose",
                monitored,
                object=object,
                support=support,
                pose=pose,
                region=region,
                samples=samples,
                z_rotations=z_rotations,
                clearance=clearance,
                forwarded_properties=("grasp",),
            )
        self.generator = place_generator
        self.place_ik = ComputeIK(
            "place pose IK",
            place_generator,
            max_ik_solutions=max_ik_solutions,
            min_solution_distance=min_solution_distance,
            forwarded_properties=fwd,
        )
        self.open = Gripper(
            "open gripper", "open", solver=gripper_solver or JointInterpolationPlanner(),
            forwarded_properties=fwd,
        )  # fmt: skip
        self.forbid_contact = ModifyScene("forbid contact", forwarded_properties=fwd)
        self.forbid_contact.forbid_collisions(object)
        self.detach = ModifyScene("detach object", forwarded_properties=fwd).detach(object)
        # None: back out along the end effector's approach axis, known once the robot is
        self._retreat_from_config = retreat_direction is None
        self.retreat = MoveRelative(
            "retreat",
            (0.0, 0.0, -1.0) if retreat_direction is None else retreat_direction,
            reference="frame",
            min_distance=retreat_min_distance,
            max_distance=retreat_max_distance,
            solver=cartesian,
            forwarded_properties=fwd,
        )
        self.add(
            self.lower, self.place_ik, self.open, self.forbid_contact, self.detach, self.retreat
        )

    def set_place_motion(
        self,
        direction: Sequence[float],
        min_distance: float,
        max_distance: float,
        *,
        reference: str = "world",
    ) -> Place:
        """The lowering onto the support (MTC's setPlaceMotion)."""
        self.lower.set_motion(
            direction, reference=reference, min_distance=min_distance, max_distance=max_distance
        )
        return self

    def set_retreat_motion(
        self,
        direction: Sequence[float],
        min_distance: float,
        max_distance: float,
        *,
        reference: str = "frame",
    ) -> Place:
        """The retreat after releasing (MTC's setRetractMotion)."""
        self._retreat_from_config = False
        self.retreat.set_motion(
            direction, reference=reference, min_distance=min_distance, max_distance=max_distance
        )
        return self

    def init(self) -> None:
        super().init()
        if self._retreat_from_config:  # runs before the children's init
            axis = resolve_eef(self, resolve_robot(self)).approach_axis
            self.retreat.properties["direction"] = tuple(-float(v) for v in axis)

    def set_monitored_stage(self, stage: Stage) -> Place:
        """The stage whose end states the place generator starts from (usually the pick)."""
        self.generator.monitored = stage  # type: ignore[attr-defined]
        return self
