"""Place: lower a held object onto a support, release it (open, forbid, detach) and retreat."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import as_names
from stages.builtin.generate_place_pose import GeneratePlacePose
from stages.builtin.modify_scene import ModifyScene
from stages.builtin.pick_place_base import GRASP_PROPERTIES, PickPlaceBase
from stages.controller import Controller
from stages.solvers import CartesianPlanner, Solver
from stages.stage import Stage
from tamp.core.robot_model import RobotModel

__all__ = ["LOWER_CONTROLLER", "Place"]

#: How ``lower object`` is driven by default: it ends with the object on its support, so a
#: joint-space impedance (N·m/rad, N·m·s/rad, every arm joint) that yields a few millimetres
#: to the contact instead of pressing with the joints' full torque.
LOWER_CONTROLLER = Controller.compliant(stiffness=400.0, damping=20.0)


class Place(PickPlaceBase):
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
        super().__init__(
            name,
            object=object,
            cartesian=cartesian,
            gripper_solver=gripper_solver,
            robot=robot,
            eef=eef,
            **options,
        )
        if support is not None:
            as_names(support, "support")
        fwd = GRASP_PROPERTIES
        self.lower = self._move(
            "lower object",
            lower_direction,
            "world",
            lower_min_distance,
            lower_max_distance,
            controller=lower_controller,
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
        self.place_ik = self._ik(
            "place pose IK", place_generator, max_ik_solutions, min_solution_distance
        )
        self.open = self._gripper("open gripper", "open")
        self.forbid_contact = ModifyScene("forbid contact", forwarded_properties=fwd)
        self.forbid_contact.forbid_collisions(object)
        self.detach = ModifyScene("detach object", forwarded_properties=fwd).detach(object)
        # None: back out along the end effector's approach axis, known once the robot is
        self.retreat = self._axis_move(
            "retreat", retreat_direction, -1.0, retreat_min_distance, retreat_max_distance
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
        self._set_motion(self.lower, direction, min_distance, max_distance, reference)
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
        self._set_motion(self.retreat, direction, min_distance, max_distance, reference)
        return self
