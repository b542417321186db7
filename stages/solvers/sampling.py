"""The sampling-based solver: free-space motion through ``tamp.motion.planning`` (see
:mod:`stages.solvers`)."""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from stages.solvers.base import (
    MIN_BUDGET,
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
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.errors import InputError
from tamp.motion.status import MotionStatus

__all__ = ["SamplingPlanner"]


@dataclass(frozen=True)
class SamplingPlanner(Solver):
    """A sampling-based planner for free-space motion.

    - ``planner``: a name of :data:`tamp.motion.planning.PLANNERS` (RRT-Connect by default);
      ``options``: its own settings (e.g. ``{"range": 0.5}`` in rad);
    - ``time_limit`` (s): the most a query may take (less when the stage has less time left);
    - ``simplify`` and ``simplify_time`` (s): OMPL's path simplification;
    - ``trajopt``: smooth the path with TrajOpt-style optimisation (``trajopt_options``, a
      :class:`tamp.motion.trajopt.TrajOptOptions`; ``trajopt_time`` s at most);
    - pose goals: up to ``ik_solutions`` collision-free IK solutions at least
      ``ik_min_distance`` rad apart, planned to as one multi-goal query;
    - ``resolution`` (m): no robot point moves more than this between checked states;
    - timing: ``velocity_scale`` and ``acceleration_scale`` in (0, 1] of the robot's limits,
      ``dt`` (s) between trajectory samples.
    """

    planner: str = "rrt_connect"
    options: Mapping[str, Any] = field(default_factory=dict)
    time_limit: float = 5.0
    simplify: bool = True
    simplify_time: float = 0.25
    trajopt: bool = False
    trajopt_options: Any = None
    trajopt_time: float = 1.0
    ik_solutions: int = 4
    ik_min_distance: float = 0.1
    resolution: float = 0.01
    velocity_scale: float = 1.0
    acceleration_scale: float = 1.0
    dt: float = 0.02

    goal_types = (JointGoal, PoseGoal)

    def __post_init__(self) -> None:
        from tamp.motion.planning import PLANNERS

        if self.planner not in PLANNERS:
            raise InputError(f"unknown planner {self.planner!r}; planners: {', '.join(PLANNERS)}")
        object.__setattr__(self, "options", dict(self.options))
        check_positive("time_limit", self.time_limit, "time in seconds")
        check_positive("simplify_time", self.simplify_time, "time in seconds")
        check_positive("trajopt_time", self.trajopt_time, "time in seconds")
        check_positive("ik_min_distance", self.ik_min_distance, "joint distance in radians")
        check_positive("resolution", self.resolution, "length in metres")
        check_positive("dt", self.dt, "time in seconds")
        check_scale("velocity_scale", self.velocity_scale)
        check_scale("acceleration_scale", self.acceleration_scale)
        if not isinstance(self.ik_solutions, int) or self.ik_solutions < 1:
            raise InputError(f"ik_solutions must be a positive integer, got {self.ik_solutions!r}")

    def validate(self, robot: RobotModel) -> None:
        from tamp.motion.planning import planner_options

        allowed = planner_options(self.planner)
        unknown = sorted(set(self.options) - set(allowed))
        if unknown:
            raise InputError(
                f"planner {self.planner!r} has no option(s) {', '.join(unknown)}; options: "
                f"{', '.join(sorted(allowed)) or '(none)'}"
            )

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
        from tamp.motion.planning import PlanningProblem
        from tamp.motion.planning import plan as plan_motion

        if not self.supports(goal):
            raise self._refuse(goal)
        robot = checker.robot
        q0 = start_q(robot, start)
        budget = min(solver_budget(budget), self.time_limit)
        deadline = time.perf_counter() + budget  # for the whole call: IK, planning and timing
        goals = goal_vectors(
            robot,
            goal,
            q0,
            group,
            checker,
            rng,
            max_solutions=self.ik_solutions,
            min_distance=self.ik_min_distance,
            time_limit=max(0.3 * budget, MIN_BUDGET),
        )
        if isinstance(goals, SolverResult):
            return goals
        problem = PlanningProblem(
            checker,
            q0,
            goals,
            group=group,
            planner=self.planner,
            time_limit=budget,
            seed=int(rng.integers(2**31 - 1)),
            options=self.options,
            resolution=self.resolution,
            simplify=self.simplify,
            # simplification runs after the planner's budget: bound it too (a quarter of the
            # budget; with time to spare that is the configured simplify_time)
            simplify_time=min(self.simplify_time, max(0.25 * budget, MIN_BUDGET)),
        )
        result = plan_motion(problem)
        stats: dict[str, Any] = {
            "planning_time": result.stats.planning_time,
            "simplify_time": result.stats.simplify_time,
            "length_before": result.stats.length_before,
            "length_after": result.stats.length_after,
            "goals": len(goals),
        }
        if not result or result.path is None:
            pair = None
            if result.status is MotionStatus.INVALID_START:
                pair = checker.first_colliding_pair(q0)
            elif result.status is MotionStatus.INVALID_GOAL:
                pair = checker.first_colliding_pair(goals[0])
            why = result.message or result.status.value
            return SolverResult(
                False,
                None,
                q0[None, :],
                f"{self.planner}: {why}",
                pair,
                0.0,
                stats,
                status=result.status,
            )
        path = result.path
        if self.trajopt and len(path) > 2:
            from tamp.motion.trajopt import TrajOptOptions, optimize_path

            options = self.trajopt_options or TrajOptOptions()
            optimized = optimize_path(
                path, checker, group=group, options=options, time_limit=self.trajopt_time
            )
            stats["trajopt"] = optimized.reason if not optimized.improved else "improved"
            if optimized.improved:
                path = optimized.path
        message = f"{self.planner}: {len(path)} waypoints"
        return self._result(
            robot,
            checker,
            path,
            group,
            success=True,
            status=result.status,
            message=message,
            stats=stats,
            deadline=deadline,
        )
