"""Gripper: open or close the end effector's fingers by joint interpolation."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import resolve_eef
from stages.builtin._motion import MotionStage
from stages.controller import Controller
from stages.flags import Direction
from stages.properties import Source
from stages.solvers import Goal, JointGoal, JointInterpolationPlanner, Solver
from stages.trajectory import Marker
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.errors import InputError

__all__ = ["Gripper"]

_ACTIONS = ("open", "close")


class Gripper(MotionStage):
    """Opens or closes the end effector ``eef`` (default: the robot's only one) with ``solver``
    (default :class:`~stages.solvers.JointInterpolationPlanner`); propagates either way.

    ``action="open"`` moves the gripper joints to the end effector's ``open`` values,
    ``"close"`` to its ``closed`` values, except that when the incoming state carries a
    ``grasp`` property with ``grasp_positions`` (a
    :class:`~stages.builtin.GraspChoice` from :class:`~stages.builtin.GenerateGraspPose`) the
    fingers stop where they touch the object (set ``use_grasp=False`` to close fully).
    ``positions`` (m each) overrides both. The motion is collision-checked: closing on an
    object needs the contact allowed first (``ModifyScene.allow_collisions``). Cost: the
    duration (s). Backwards (when a generator comes after it) the motion ends in the later
    state, whose fingers must be at the target, and starts from the other end (open before a
    close, closed before an open).

    Controller (unless ``controller`` is given): a close is driven by force, at most the end
    effector's ``max_grasp_force`` per finger, and keeps squeezing until the gripper is
    driven again (the planned close stops where the fingers touch the model, so a position
    close would not squeeze an object a little smaller than its model); an open by position.
    """

    def __init__(
        self,
        name: str,
        action: str = "close",
        *,
        positions: Sequence[float] | None = None,
        use_grasp: bool = True,
        solver: Solver | None = None,
        eef: str | None = None,
        robot: RobotModel | None = None,
        direction: Direction | str = Direction.EITHER,
        **options: Any,
    ) -> None:
        super().__init__(
            name,
            JointInterpolationPlanner() if solver is None else solver,
            robot=robot,
            direction=direction,
            **options,
        )
        if action not in _ACTIONS:
            raise InputError(f"Gripper {name!r}: action must be 'open' or 'close', got {action!r}")
        p = self.properties
        p.declare("action", type=str, default=action, description="'open' or 'close'")
        p.declare(
            "positions",
            type=(tuple, list),
            description="gripper joint values (m) to move to, overriding open/closed",
        )
        p.declare("use_grasp", type=bool, default=use_grasp, description="close to the grasp")
        p.declare(
            "grasp",
            type=object,
            init_from=Source.INTERFACE,
            description="the grasp chosen by the grasp generator (for its finger positions)",
        )
        if positions is not None:
            p["positions"] = tuple(float(v) for v in positions)
        if eef is not None:
            p["eef"] = eef

    def init(self) -> None:
        super().init()
        if self.properties["action"] not in _ACTIONS:
            raise InputError(f"action must be 'open' or 'close', got {self.properties['action']!r}")
        ee = resolve_eef(self, self._robot)
        positions = self.properties.get("positions")
        if positions is not None and len(positions) != len(ee.gripper_joints):
            raise InputError(
                f"positions: {len(ee.gripper_joints)} values needed "
                f"({', '.join(ee.gripper_joints)}), got {len(positions)}"
            )

    def controller_for(self, forward: bool) -> Controller:
        """The ``controller`` property when set; else effort at the end effector's
        ``max_grasp_force`` (N per finger) for a close, position control for an open."""
        controller = self.properties.get("controller")
        if controller is not None:
            return controller
        if self.properties["action"] == "close":
            ee = resolve_eef(self, self._robot)
            return Controller.effort(float(ee.max_grasp_force))
        return Controller.position()

    def target_positions(self, forward: bool) -> np.ndarray:
        """The gripper joint values (m) this stage moves to (forward) or comes from
        (backward: the stage's motion, run backwards, starts there)."""
        ee = resolve_eef(self, self._robot)
        p = self.properties
        if p.get("positions") is not None:
            return np.asarray(p["positions"], dtype=float)
        if p["action"] == "open":
            return np.asarray(ee.open, dtype=float)
        grasp = p.get("grasp")
        if p["use_grasp"] and grasp is not None and getattr(grasp, "grasp_positions", None):
            return np.asarray(grasp.grasp_positions, dtype=float)
        return np.asarray(ee.closed, dtype=float)

    def goal(self, state: RobotState, forward: bool) -> tuple[Goal, str, list[Marker]]:
        robot = self._robot
        ee = resolve_eef(self, robot)
        values = self.target_positions(forward)
        if not forward:
            # backwards the motion ends in the given later state, which must be at the target;
            # it starts from the other end (closed before opening, open before closing)
            have = np.array([state.q[robot.joint_index(j)] for j in ee.gripper_joints])
            if np.abs(have - values).max() > 1e-6:
                raise InputError(
                    f"the later state's gripper is at {have.round(4).tolist()}, not at the "
                    f"{self.properties['action']} target {values.round(4).tolist()}"
                )
            values = np.asarray(ee.closed if self.properties["action"] == "open" else ee.open)
        q = np.asarray(state.q, dtype=float).copy()
        for joint, value in zip(ee.gripper_joints, values, strict=True):
            q[robot.joint_index(joint)] = float(value)
        return JointGoal(q), ee.group, []
