"""The Cartesian solver: straight lines of a frame (approach, lift, retreat, the pour tilt),
through ``tamp.motion.cartesian`` (see :mod:`stages.solvers`)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from stages.solvers.base import (
    Solver,
    SolverResult,
    check_positive,
    check_scale,
    goal_q,
    solver_budget,
    start_q,
)
from stages.solvers.goals import Goal, JointGoal, PoseGoal, RelativeGoal, WaypointsGoal
from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import frame_pose
from tamp.core.state import RobotState
from tamp.errors import InputError
from tamp.motion.status import MotionStatus

__all__ = ["CartesianPlanner"]


@dataclass(frozen=True)
class CartesianPlanner(Solver):
    """Straight-line motion of a frame (approach, lift, retreat, the pour tilt).

    - ``step`` (m) and ``rotation_step`` (rad): the most the frame moves between waypoints;
    - ``max_joint_jump`` (rad): the most any joint may change between waypoints (a larger
      change is a flip near a singularity and stops the path);
    - ``min_fraction`` in [0, 1]: the part of the line that must be achieved (a stage may ask
      for less, see ``MoveRelative``'s ``min_distance``);
    - ``joint_tolerance`` (rad): a joint goal is reached by a straight line of the tool frame
      to its pose, and must end within this of the goal vector;
    - ``resolution`` (m), ``velocity_scale``, ``acceleration_scale``, ``dt`` (s): as for
      :class:`SamplingPlanner`.
    """

    step: float = 0.01
    rotation_step: float = 0.05
    max_joint_jump: float = 0.2
    min_fraction: float = 1.0
    joint_tolerance: float = 1e-3
    resolution: float = 0.01
    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    dt: float = 0.02

    goal_types = (JointGoal, PoseGoal, RelativeGoal, WaypointsGoal)

    def __post_init__(self) -> None:
        check_positive("step", self.step, "length in metres")
        check_positive("rotation_step", self.rotation_step, "angle in radians")
        check_positive("max_joint_jump", self.max_joint_jump, "joint step in radians")
        check_positive("joint_tolerance", self.joint_tolerance, "joint distance in radians")
        check_positive("resolution", self.resolution, "length in metres")
        check_positive("dt", self.dt, "time in seconds")
        check_scale("velocity_scale", self.velocity_scale)
        check_scale("acceleration_scale", self.acceleration_scale)
        if not 0.0 <= self.min_fraction <= 1.0:
            raise InputError(f"min_fraction must be in [0, 1], got {self.min_fraction!r}")

    def _options(self, min_fraction: float) -> dict[str, Any]:
        return {
            "step": self.step,
            "rotation_step": self.rotation_step,
            "max_joint_jump": self.max_joint_jump,
            "min_fraction": min_fraction,
            "resolution": self.resolution,
        }

    def plan(
        self,
        start: RobotState,
        goal: Goal,
        *,
        group: str,
        checker: CollisionChecker,
        budget: float,
        rng: np.random.Generator,
        min_fraction: float | None = None,
    ) -> SolverResult:
        """As :meth:`Solver.plan`; ``min_fraction`` overrides the planner's own for this call
        (``MoveRelative`` asks for ``min_distance / max_distance``)."""
        from tamp.motion.cartesian import cartesian_path, cartesian_relative

        if not self.supports(goal):
            raise self._refuse(goal)
        robot = checker.robot
        q0 = start_q(robot, start)
        need = self.min_fraction if min_fraction is None else float(min_fraction)
        options = self._options(need)
        deadline = time.perf_counter() + solver_budget(budget)
        if isinstance(goal, RelativeGoal):
            motion = cartesian_relative(
                robot,
                checker,
                q0,
                direction=goal.direction,
                distance=goal.distance,
                twist=goal.twist,
                reference=goal.reference,
                frame=goal.frame,
                group=group,
                **options,
            )
            return self._wrap(robot, checker, motion, group, deadline)
        if isinstance(goal, PoseGoal):
            motion = cartesian_path(
                robot, checker, q0, goal.X_WF, frame=goal.frame, group=group, **options
            )
            return self._wrap(robot, checker, motion, group, deadline)
        if isinstance(goal, WaypointsGoal):
            return self._waypoints(robot, checker, q0, goal, group, need, deadline)
        q1 = goal_q(robot, goal, q0, group)
        frame = robot.end_effector().tool_frame.name if robot.end_effectors else None
        if frame is None:
            raise InputError(
                "a Cartesian planner needs an end effector's tool frame for joint goals"
            )
        motion = cartesian_path(
            robot, checker, q0, frame_pose(robot, q1, frame), frame=frame, group=group, **options
        )
        result = self._wrap(robot, checker, motion, group, deadline)
        if result:
            gap = float(np.abs(result.end_q - q1).max())
            if gap > self.joint_tolerance:
                return SolverResult(
                    False,
                    result.trajectory,
                    result.path,
                    f"the straight line of {frame} ends {gap:.3g} rad from the joint goal "
                    f"(tolerance {self.joint_tolerance:g})",
                    None,
                    result.fraction,
                    status=MotionStatus.APPROXIMATE,
                )
        return result

    def _wrap(self, robot, checker, motion, group: str, deadline: float) -> SolverResult:
        message = "completed" if motion.success and motion.fraction >= 1.0 else motion.message
        return self._result(
            robot,
            checker,
            motion.path,
            group,
            success=bool(motion.success),
            status=motion.status,
            message=message,
            pair=motion.pair,
            fraction=motion.fraction,
            deadline=deadline,
        )

    def _waypoints(
        self,
        robot,
        checker,
        q0: np.ndarray,
        goal: WaypointsGoal,
        group: str,
        need: float,
        deadline: float = math.inf,
    ) -> SolverResult:
        from tamp.motion.cartesian import cartesian_path

        parts = [q0[None, :]]
        q = q0
        n = len(goal.X_WF)
        for k, X in enumerate(goal.X_WF):
            if k and time.perf_counter() > deadline:  # the budget bounds the waypoints
                return self._result(
                    robot,
                    checker,
                    np.vstack(parts),
                    group,
                    success=False,
                    status=MotionStatus.TIMEOUT,
                    message=f"out of time after waypoint {k} of {n}",
                    fraction=k / n,
                    deadline=deadline,
                )
            motion = cartesian_path(
                robot, checker, q, X, frame=goal.frame, group=group, **self._options(1.0)
            )
            parts.append(motion.path[1:])
            q = motion.path[-1]
            if not motion.success:
                fraction = (k + motion.fraction) / n
                path = np.vstack(parts)
                return self._result(
                    robot,
                    checker,
                    path,
                    group,
                    success=fraction >= need,
                    status=motion.status,
                    message=f"waypoint {k + 1} of {n}: {motion.message}",
                    pair=motion.pair,
                    fraction=fraction,
                    deadline=deadline,
                )
        return self._result(
            robot,
            checker,
            np.vstack(parts),
            group,
            success=True,
            status=MotionStatus.SUCCESS,
            message="completed",
            deadline=deadline,
        )
