"""What Pick and Place share (MoveIt Task Constructor's PickPlaceBase): a serial container
around an IK-wrapped generator, Cartesian moves of the tool before and after it, a gripper
stage, and one move whose direction comes from the end effector's approach axis unless the user
gives one.

Every child forwards :data:`GRASP_PROPERTIES`, so the chosen grasp reaches the end states and
the stages after the container.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from stages.builtin._common import declare_object_properties, resolve_eef, resolve_robot
from stages.builtin.compute_ik import ComputeIK
from stages.builtin.gripper import Gripper
from stages.builtin.move_relative import MoveRelative
from stages.container import SerialContainer
from stages.controller import Controller
from stages.solvers import CartesianPlanner, JointInterpolationPlanner, Solver
from stages.stage import Stage
from tamp.core.robot_model import RobotModel

__all__ = ["GRASP_PROPERTIES", "PickPlaceBase"]

#: Properties the grasp generator puts on its states and the pick's and place's stages carry on.
GRASP_PROPERTIES = ("object", "grasp", "target_pose")


class PickPlaceBase(SerialContainer):
    """The shared part of :class:`~stages.builtin.pick.Pick` and
    :class:`~stages.builtin.place.Place`: it declares the object, the robot and the end
    effector, makes the children with the shared settings, and points the move made by
    :meth:`_axis_move` along the end effector's approach axis (times ``sign``) at ``init``,
    unless a direction was given or set since."""

    def __init__(
        self,
        name: str,
        *,
        object: str,
        cartesian: CartesianPlanner | None,
        gripper_solver: Solver | None,
        robot: RobotModel | None,
        eef: str | None,
        **options: Any,
    ) -> None:
        super().__init__(name, **options)
        declare_object_properties(self, self.kind, object, robot, eef)
        self._cartesian = CartesianPlanner() if cartesian is None else cartesian
        self._gripper_solver = gripper_solver or JointInterpolationPlanner()
        #: the move that follows the approach axis, and the axis's sign for it (None: none)
        self._axis_stage: MoveRelative | None = None
        self._axis_sign = 1.0

    # ------------------------------------------------------------------ children
    def _move(
        self,
        name: str,
        direction: Sequence[float],
        reference: str,
        min_distance: float,
        max_distance: float,
        controller: Controller | None = None,
    ) -> MoveRelative:
        """A Cartesian move of the tool by ``min_distance`` to ``max_distance`` m along
        ``direction`` (in ``reference``: ``"world"`` or ``"frame"``, the tool's axes)."""
        extra = {} if controller is None else {"controller": controller}
        return MoveRelative(
            name,
            direction,
            reference=reference,
            min_distance=min_distance,
            max_distance=max_distance,
            solver=self._cartesian,
            forwarded_properties=GRASP_PROPERTIES,
            **extra,
        )

    def _axis_move(
        self,
        name: str,
        direction: Sequence[float] | None,
        sign: float,
        min_distance: float,
        max_distance: float,
    ) -> MoveRelative:
        """A move in the tool frame along ``direction``, or (None) along ``sign`` times the end
        effector's approach axis, known once the robot is (see :meth:`init`)."""
        stage = self._move(
            name,
            (0.0, 0.0, sign) if direction is None else direction,
            "frame",
            min_distance,
            max_distance,
        )
        self._axis_stage = stage if direction is None else None
        self._axis_sign = sign
        return stage

    def _ik(
        self, name: str, generator: Stage, max_ik_solutions: int, min_solution_distance: float
    ) -> ComputeIK:
        """IK around ``generator``: up to ``max_ik_solutions`` per target, at least
        ``min_solution_distance`` rad apart."""
        return ComputeIK(
            name,
            generator,
            max_ik_solutions=max_ik_solutions,
            min_solution_distance=min_solution_distance,
            forwarded_properties=GRASP_PROPERTIES,
        )

    def _gripper(self, name: str, action: str) -> Gripper:
        """The gripper stage that runs ``action`` (``"open"`` or ``"close"``)."""
        return Gripper(
            name, action, solver=self._gripper_solver, forwarded_properties=GRASP_PROPERTIES
        )

    # ------------------------------------------------------------------ settings
    def _set_motion(
        self,
        stage: MoveRelative,
        direction: Sequence[float],
        min_distance: float,
        max_distance: float,
        reference: str,
    ) -> None:
        """``stage``'s direction and distances; the axis move no longer follows the config."""
        if stage is self._axis_stage:
            self._axis_stage = None
        stage.set_motion(
            direction, reference=reference, min_distance=min_distance, max_distance=max_distance
        )

    def set_monitored_stage(self, stage: Stage) -> PickPlaceBase:
        """The stage whose end states the generator starts from."""
        self.generator.monitored = stage  # type: ignore[attr-defined]
        return self

    def init(self) -> None:
        super().init()
        if self._axis_stage is not None:  # runs before the children's init
            axis = resolve_eef(self, resolve_robot(self)).approach_axis
            self._axis_stage.properties["direction"] = tuple(
                self._axis_sign * float(v) for v in axis
            )
