"""The solver interface and what the solvers share: the result, the checks of their options,
the start and goal vectors, IK goals and the timing of a path (see :mod:`stages.solvers`)."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from stages.solvers.goals import Goal, JointGoal, PoseGoal
from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import IKResult, solve_ik
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.errors import InputError
from tamp.motion.status import MotionStatus
from tamp.motion.trajectory import JointTrajectory

__all__ = [
    "MIN_BUDGET",
    "Solver",
    "SolverResult",
    "check_positive",
    "check_scale",
    "checked_ik",
    "goal_q",
    "goal_vectors",
    "group_joints",
    "ik_goals",
    "pair_text",
    "solver_budget",
    "start_q",
    "timed",
]

#: The shortest time a solver is given when a stage has (almost) no time left (s): planners
#: refuse a zero budget. (It was 50 ms, which let a call near the task's deadline run that long
#: past it; the framework does not start a step whose typical cost exceeds the time left.)
MIN_BUDGET = 0.001


@dataclass(frozen=True, eq=False)
class SolverResult:
    """What a solver returns; truthy when the motion succeeded.

    ``status``: how the request ended, in the motion solvers' one vocabulary
    (:class:`~tamp.motion.status.MotionStatus`: the planner's own status, the local motion's
    stop, or ``IK_FAILURE`` / ``INVALID_GOAL`` for a pose goal without a usable IK solution).
    ``success`` is what the stage asked for: a Cartesian move that stops at a collision after
    the part it needs succeeds with status ``COLLISION``.
    ``trajectory``: the timed motion of the group's joints (None when nothing moved at all,
    e.g. an IK failure). On a failure it holds the part that was achieved, if any.
    ``path`` (M, nq): the full joint vectors it was timed from (at least the start).
    ``end_q``: the last full joint vector reached. ``fraction`` in [0, 1]: the part of the
    requested motion achieved. ``message``: what happened, for people (the failure's comment);
    ``pair``: the colliding bodies' names when a collision stopped it. ``stats``: figures such
    as planning time (s) and lengths (rad).
    """

    success: bool
    trajectory: JointTrajectory | None
    path: np.ndarray
    message: str = ""
    pair: tuple[str, str] | None = None
    fraction: float = 1.0
    stats: Mapping[str, Any] = field(default_factory=dict)
    status: MotionStatus = field(kw_only=True)

    def __bool__(self) -> bool:
        return self.success

    @property
    def end_q(self) -> np.ndarray:
        """The last full joint vector of the path."""
        return self.path[-1]

    @property
    def duration(self) -> float:
        """Duration of the trajectory (s); 0 without one."""
        return 0.0 if self.trajectory is None else self.trajectory.duration


def check_scale(name: str, value: float) -> float:
    if not isinstance(value, int | float) or not math.isfinite(value) or not 0 < value <= 1:
        raise InputError(f"{name} must be in (0, 1], got {value!r}")
    return float(value)


def check_positive(name: str, value: float, unit: str) -> float:
    if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a positive {unit}, got {value!r}")
    return float(value)


def group_joints(robot: RobotModel, group: str) -> tuple[np.ndarray, tuple[str, ...]]:
    idx = robot.group_indices(group)
    return idx, tuple(robot.joint_names[i] for i in idx)


def start_q(robot: RobotModel, start: RobotState) -> np.ndarray:
    if not isinstance(start, RobotState):
        raise InputError(f"a solver plans from a RobotState, got {type(start).__name__}")
    return robot.check_q(start.q, "start state")


def goal_q(robot: RobotModel, goal: JointGoal, q0: np.ndarray, group: str) -> np.ndarray:
    """The goal as a full vector; InputError when it moves joints outside ``group``."""
    q1 = robot.check_q(goal.q, "joint goal")
    idx, _ = group_joints(robot, group)
    held = np.setdiff1d(np.arange(robot.nq), idx)
    moved = [robot.joint_names[i] for i in held if abs(q1[i] - q0[i]) > 1e-9]
    if moved:
        raise InputError(
            f"the joint goal changes {', '.join(moved)}, which are not in group {group!r}"
        )
    return q1


def pair_text(pair: tuple[str, str] | None) -> str:
    """``"a - b"`` for a pair of body names (``"unknown pair"`` for None)."""
    return f"{pair[0]} - {pair[1]}" if pair else "unknown pair"


def timed(
    robot: RobotModel,
    path: np.ndarray,
    group: str,
    checker: CollisionChecker | None,
    *,
    velocity_scale: float = 1.0,
    acceleration_scale: float = 1.0,
    dt: float = 0.02,
    method: str = "toppra",
    deadline: float = math.inf,
) -> JointTrajectory:
    """Time the full joint path ``path`` (M, nq) under the robot's limits (scaled) and keep the
    columns of ``group``'s joints. With ``checker`` a time-parameterised spline that would
    collide is replaced (see :func:`tamp.motion.timing.time_parameterize`); with a
    ``deadline`` (perf_counter time) toppra is not tried when it would not end before it."""
    from tamp.motion.timing import time_parameterize

    idx, names = group_joints(robot, group)
    left = deadline - time.perf_counter()
    timing = time_parameterize(
        path,
        robot,
        velocity_scale=velocity_scale,
        acceleration_scale=acceleration_scale,
        dt=dt,
        method=method,
        checker=checker,
        time_limit=None if math.isinf(left) else max(left, 1e-6),
    )
    traj = timing.trajectory
    return JointTrajectory(
        times=traj.times,
        positions=traj.positions[:, idx],
        velocities=None if traj.velocities is None else traj.velocities[:, idx],
        accelerations=None if traj.accelerations is None else traj.accelerations[:, idx],
        joint_names=names,
    )


def checked_ik(
    robot: RobotModel,
    goal: PoseGoal,
    q0: np.ndarray,
    group: str,
    checker: CollisionChecker | None,
    rng: np.random.Generator,
    *,
    max_solutions: int,
    min_distance: float,
    time_limit: float,
) -> tuple[IKResult, list[np.ndarray] | None]:
    """:func:`~tamp.core.kinematics.solve_ik` of a pose goal from the seed ``q0`` (rad),
    solutions checked with ``checker`` (None: unchecked), and when every solution it found
    collided, those solutions found again without the check, to name the pairs: ``(result,
    collided)``, ``collided`` None unless the result failed for collisions."""
    options = {
        "group": group,
        "q_seed": q0,
        "rng": rng,
        "max_solutions": max_solutions,
        "min_distance": min_distance,
        "time_limit": time_limit,
    }
    ik = solve_ik(robot, goal.frame, goal.X_WF, checker=checker, **options)
    if ik or checker is None or "collision" not in ik.reason:
        return ik, None
    free = solve_ik(robot, goal.frame, goal.X_WF, **options)
    return ik, [s.q for s in free.solutions]


def ik_goals(
    robot: RobotModel,
    goal: PoseGoal,
    q0: np.ndarray,
    group: str,
    checker: CollisionChecker,
    rng: np.random.Generator,
    *,
    max_solutions: int,
    min_distance: float,
    time_limit: float,
) -> tuple[list[np.ndarray], str, tuple[str, str] | None, MotionStatus]:
    """Collision-free IK solutions of a pose goal (the start's seed first), or a reason with
    the colliding pair: ``(solutions, message, pair, status)``; the status is ``SUCCESS``,
    ``IK_FAILURE`` (no solution) or ``INVALID_GOAL`` (every solution collides)."""
    ik, collided = checked_ik(
        robot, goal, q0, group, checker, rng, max_solutions=max_solutions,
        min_distance=min_distance, time_limit=time_limit,
    )  # fmt: skip
    if ik:
        return [s.q for s in ik.solutions], "", None, MotionStatus.SUCCESS
    if collided is None:
        return [], f"IK: {ik.reason}", None, MotionStatus.IK_FAILURE
    pairs: list[tuple[str, str]] = []
    for q in collided:
        pair = checker.first_colliding_pair(q)
        if pair is not None and pair not in pairs:
            pairs.append(pair)
    named = ", ".join(pair_text(p) for p in pairs) or "unknown pairs"
    n = len(collided) or "the"
    return (
        [],
        f"IK: all {n} solution(s) in collision: {named}",
        pairs[0] if pairs else None,
        MotionStatus.INVALID_GOAL,
    )


def goal_vectors(
    robot: RobotModel,
    goal: Goal,
    q0: np.ndarray,
    group: str,
    checker: CollisionChecker,
    rng: np.random.Generator,
    *,
    max_solutions: int,
    min_distance: float,
    time_limit: float,
) -> list[np.ndarray] | SolverResult:
    """The full joint vectors a joint or pose goal stands for: a joint goal's own vector
    (:func:`goal_q`), or up to ``max_solutions`` collision-free IK solutions of a pose goal
    (:func:`ik_goals`); when a pose goal has none, the failed result that says why."""
    if not isinstance(goal, PoseGoal):
        assert isinstance(goal, JointGoal)
        return [goal_q(robot, goal, q0, group)]
    goals, message, pair, status = ik_goals(
        robot,
        goal,
        q0,
        group,
        checker,
        rng,
        max_solutions=max_solutions,
        min_distance=min_distance,
        time_limit=time_limit,
    )
    if not goals:
        return SolverResult(False, None, q0[None, :], message, pair, 0.0, status=status)
    return goals


class Solver:
    """Base of the solvers: see the module docstring. Subclasses implement :meth:`plan` and
    say in :meth:`supports` which goals they take."""

    #: goal types this solver can plan for
    goal_types: tuple[type, ...] = ()

    def supports(self, goal: Any) -> bool:
        """Whether :meth:`plan` accepts ``goal``."""
        return isinstance(goal, self.goal_types)

    def validate(self, robot: RobotModel) -> None:
        """Raise InputError when the solver's options cannot work for ``robot`` (called when
        planning starts, so a bad option is reported with the other stage-tree problems)."""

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
        """Plan from ``start`` to ``goal``; see the module docstring."""
        raise NotImplementedError

    def _refuse(self, goal: Any) -> InputError:
        kinds = ", ".join(t.__name__ for t in self.goal_types)
        return InputError(
            f"{type(self).__name__} cannot plan for a {type(goal).__name__}; it takes {kinds}"
        )

    def _result(
        self,
        robot: RobotModel,
        checker: CollisionChecker,
        path: np.ndarray,
        group: str,
        *,
        success: bool,
        status: MotionStatus,
        message: str,
        pair: tuple[str, str] | None = None,
        fraction: float = 1.0,
        stats: Mapping[str, Any] | None = None,
        deadline: float = math.inf,
    ) -> SolverResult:
        """Time ``path`` (when it moves; by ``deadline``, perf_counter time) and wrap it all
        up."""
        path = np.atleast_2d(np.asarray(path, dtype=float))
        trajectory = None
        if len(path) > 1 or success:
            trajectory = timed(
                robot,
                path,
                group,
                checker,
                velocity_scale=self.velocity_scale,  # type: ignore[attr-defined]
                acceleration_scale=self.acceleration_scale,  # type: ignore[attr-defined]
                dt=self.dt,  # type: ignore[attr-defined]
                deadline=deadline,
            )
        return SolverResult(
            success,
            trajectory,
            path,
            message,
            pair,
            float(fraction),
            dict(stats or {}),
            status=status,
        )


def solver_budget(budget: float) -> float:
    if budget is None or math.isnan(budget):
        raise InputError(f"a solver budget must be a number of seconds, got {budget!r}")
    return max(float(budget), MIN_BUDGET)
