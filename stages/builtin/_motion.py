"""The base of the built-in stages that move the robot with a solver (MoveTo, MoveRelative,
Gripper): either-way propagation, the solver call and the solution they send."""

from __future__ import annotations

import math
from typing import Any

from stages.builtin._common import (
    declare_robot_properties,
    resolve_robot,
    robot_state_of,
)
from stages.compute import Propagator
from stages.controller import Controller
from stages.flags import Direction
from stages.interface import InterfaceState
from stages.solution import SubTrajectory
from stages.solvers import Goal, Solver, SolverResult
from stages.trajectory import Marker
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.errors import InputError
from tamp.motion.trajectory import reverse_trajectory

__all__ = ["MotionStage"]


class MotionStage(Propagator):
    """A propagator that plans a motion with its ``solver`` (either way).

    Forward, the motion starts at the incoming state; backward (when a generator comes after
    the stage) it is planned from the later state and reversed, so the solution always runs
    forward in time. The cost is the trajectory's duration (s) unless a cost term is given.
    A failure keeps the part of the motion that was achieved, if any, and the solver's reason.
    Subclasses implement :meth:`goal`.

    ``controller`` (:class:`~stages.controller.Controller`) says how the trajectory is to be
    driven and goes with the solution into the solution file; default: position control
    (:meth:`controller_for`; the gripper's close drives by force).
    """

    plans_motion = True  # its solver calls go through plan_motion (workers run them)

    def motion_robot(self) -> RobotModel | None:
        """The robot it plans for (set when planning starts)."""
        return getattr(self, "_robot", None)

    def __init__(
        self,
        name: str,
        solver: Solver,
        *,
        robot: RobotModel | None = None,
        direction: Direction | str = Direction.EITHER,
        controller: Controller | None = None,
        **options: Any,
    ) -> None:
        super().__init__(name, direction=direction, **options)
        if not isinstance(solver, Solver):
            raise InputError(
                f"stage {name!r}: solver must be a stages.solvers solver, got "
                f"{type(solver).__name__}"
            )
        self.solver = solver
        p = self.properties
        declare_robot_properties(p, eef=True, group=True)
        p.declare("solver", type=Solver, default=solver, description="how the motion is planned")
        p.declare(
            "controller",
            type=Controller,
            description="how the trajectory is to be driven (default: controller_for)",
        )
        if robot is not None:
            p["robot"] = robot
        if controller is not None:
            p["controller"] = controller

    def init(self) -> None:
        self._robot = resolve_robot(self)
        self.properties["solver"].validate(self._robot)

    # ------------------------------------------------------------------ subclass hooks
    def goal(self, state: RobotState, forward: bool) -> tuple[Goal, str, list[Marker]]:
        """The goal to plan for from ``state`` (forward: the incoming state; backward: the
        later state), the group that moves, and markers to show with the solution."""
        raise NotImplementedError

    def judge(
        self, state: RobotState, result: SolverResult, goal: Goal, forward: bool
    ) -> tuple[bool, str]:
        """Whether the result counts as a success, and its comment (default: the solver's)."""
        return bool(result), result.message

    def controller_for(self, forward: bool) -> Controller:
        """How the trajectory is to be driven: the ``controller`` property when set, else
        position control."""
        controller = self.properties.get("controller")
        return Controller.position() if controller is None else controller

    def plan_with(self, state: RobotState, goal: Goal, group: str, forward: bool) -> SolverResult:
        """Call the solver (subclasses may pass extra options)."""
        return self.plan_motion(
            self.properties["solver"], state, goal, group=group, robot=self._robot
        )

    # ------------------------------------------------------------------ framework
    def compute_forward(self, start: InterfaceState[Any]) -> None:
        self._run(start, forward=True)

    def compute_backward(self, end: InterfaceState[Any]) -> None:
        self._run(end, forward=False)

    def _run(self, source: InterfaceState[Any], *, forward: bool) -> None:
        state = robot_state_of(self, source.state)
        try:
            goal, group, markers = self.goal(state, forward)
        except InputError as error:
            self._send(source, state, SubTrajectory.failure(str(error)), forward)
            return
        result = self.plan_with(state, goal, group, forward)
        ok, comment = self.judge(state, result, goal, forward)
        traj = result.trajectory
        if traj is not None and not forward:
            traj = reverse_trajectory(traj)
        reached = state.with_q(result.end_q)
        cost = traj.duration if (ok and traj is not None) else (0.0 if ok else math.inf)
        controller = None if traj is None else self.controller_for(forward)
        sol = SubTrajectory(
            traj, cost=cost, comment=comment, markers=markers, controller=controller
        )
        self._send(source, reached, sol, forward)

    def _send(
        self, source: InterfaceState[Any], state: RobotState, sol: SubTrajectory, forward: bool
    ) -> None:
        new = InterfaceState(state)  # forwarded properties are copied by the framework
        if forward:
            self.send_forward(source, new, sol)
        else:
            self.send_backward(new, source, sol)
