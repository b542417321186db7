"""The joint-interpolation solver: the straight joint-space line (gripper moves, short
moves), through ``tamp.motion.interpolation`` (see :mod:`stages.solvers`)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from stages.solvers.base import (
    Solver,
    SolverResult,
    check_positive,
    check_scale,
    goal_vectors,
    solver_budget,
    start_q,
)
from stages.solvers.goals import Goal, JointGoal, PoseGoal
from tamp.core.collision import CollisionChecker
from tamp.core.state import RobotState
from tamp.errors import InputError

__all__ = ["JointInterpolationPlanner"]


@dataclass(frozen=True)
class JointInterpolationPlanner(Solver):
    """The straight joint-space motion (gripper opening and closing, short moves).

    - ``max_step`` (rad or m): waypoints so that no joint changes more than this between
      neighbours (None: just the two ends; the collision check is dense either way);
    - pose goals: the collision-free IK solution nearest the start (``ik_attempts`` restarts);
    - ``resolution`` (m), ``velocity_scale``, ``acceleration_scale``, ``dt`` (s): as for
      :class:`SamplingPlanner`.
    """

    max_step: float | None = 0.1
    ik_attempts: int = 60
    resolution: float = 0.01
    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    dt: float = 0.02

    goal_types = (JointGoal, PoseGoal)

    def __post_init__(self) -> None:
        if self.max_step is not None:
            check_positive("max_step", self.max_step, "joint step (rad or m)")
        check_positive("resolution", self.resolution, "length in metres")
        check_positive("dt", self.dt, "time in seconds")
        check_scale("velocity_scale", self.velocity_scale)
        check_scale("acceleration_scale", self.acceleration_scale)
        if not isinstance(self.ik_attempts, int) or self.ik_attempts < 1:
            raise InputError(f"ik_attempts must be a positive integer, got {self.ik_attempts!r}")

    def plan(
        self,
        start: RobotState,
        goal: Goal,
        *,
        group: str,
        checker: CollisionChecker,
        budget: float,
        rng: np.random.Generator,
    ) -> SolverResult:
        from tamp.motion.interpolation import interpolate

        if not self.supports(goal):
            raise self._refuse(goal)
        robot = checker.robot
        q0 = start_q(robot, start)
        deadline = time.perf_counter() + solver_budget(budget)
        goals = goal_vectors(
            robot,
            goal,
            q0,
            group,
            checker,
            rng,
            max_solutions=1,
            min_distance=0.1,
            time_limit=solver_budget(budget),
        )
        if isinstance(goals, SolverResult):
            return goals
        q1 = goals[0]
        motion = interpolate(
            robot, checker, q0, q1, resolution=self.resolution, max_step=self.max_step
        )
        return self._result(
            robot,
            checker,
            motion.path,
            group,
            success=bool(motion.success),
            status=motion.status,
            message=motion.message,
            pair=motion.pair,
            fraction=motion.fraction,
            deadline=deadline,
        )
