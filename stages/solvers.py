"""Motion solvers for the built-in stages: a stage says *what* motion it needs, the solver it
is given says *how* (MoveIt Task Constructor's planner interface).

Every solver answers one question::

    result = solver.plan(start, goal, group="arm", checker=checker, budget=2.0, rng=rng)

- ``start``: the :class:`~tamp.core.state.RobotState` to move from (its scene is the one in
  force; ``checker`` is that scene's :class:`~tamp.core.collision.CollisionChecker`);
- ``goal``: a :class:`JointGoal` (a full joint vector), a :class:`PoseGoal` (a robot frame at a
  world pose, reached through IK or a straight line), a :class:`RelativeGoal` (a Cartesian
  displacement) or a :class:`WaypointsGoal` (a frame through a sequence of poses);
- ``group``: the joint group that moves (all other joints are held);
- ``budget``: seconds this call may take; ``rng``: a ``numpy.random.Generator`` (every random
  choice comes from it, so a call is reproducible).

The answer is a :class:`SolverResult`: truthy on success, with the timed trajectory of the
group's joints (the kernel's :class:`~tamp.motion.trajectory.JointTrajectory`, starting and
ending at rest), the full joint path it was timed from, and on failure the reason and the
colliding pair when there is one. Misuse (a goal the solver cannot handle, an unknown planner
or option) raises :class:`~tamp.errors.InputError`; an outcome is a value.

The three solvers:

- :class:`SamplingPlanner`: a sampling-based planner (``tamp.motion.planning.plan``), with
  simplification, optionally trajectory optimisation (``tamp.motion.trajopt.optimize_path``),
  then time parameterisation (``tamp.motion.timing.time_parameterize``); pose goals through
  several collision-free IK solutions as a multi-goal query;
- :class:`CartesianPlanner`: straight lines of a frame (``tamp.motion.cartesian``);
- :class:`JointInterpolationPlanner`: the straight joint-space line
  (``tamp.motion.interpolation.interpolate``); pose goals through the IK solution nearest the
  start.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from tamp.core.collision import CollisionChecker
from tamp.core.kinematics import frame_pose, solve_ik
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.core.transforms import as_pose
from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory

__all__ = [
    "CartesianPlanner",
    "Goal",
    "JointGoal",
    "JointInterpolationPlanner",
    "PoseGoal",
    "RelativeGoal",
    "SamplingPlanner",
    "Solver",
    "SolverResult",
    "WaypointsGoal",
    "concatenate_trajectories",
    "hold_trajectory",
    "reverse_trajectory",
]

log = logging.getLogger(__name__)

#: The shortest time a solver is given when a stage has (almost) no time left (s): planners
#: refuse a zero budget. (It was 50 ms, which let a call near the task's deadline run that long
#: past it; the framework does not start a step whose typical cost exceeds the time left.)
MIN_BUDGET = 0.001


# ---------------------------------------------------------------------------------- goals


@dataclass(frozen=True, eq=False)
class JointGoal:
    """A full joint vector ``q`` (rad or m, the robot's joint order) to reach. Only the joints
    of the planned group may differ from the start."""

    q: np.ndarray

    def __post_init__(self) -> None:
        q = np.array(self.q, dtype=float).reshape(-1)
        if not np.isfinite(q).all():
            raise InputError("JointGoal.q has non-finite values")
        q.setflags(write=False)
        object.__setattr__(self, "q", q)


@dataclass(frozen=True, eq=False)
class PoseGoal:
    """Robot frame ``frame`` (a link, joint or tool frame) at world pose ``X_WF`` (4x4)."""

    X_WF: np.ndarray
    frame: str

    def __post_init__(self) -> None:
        X = as_pose(self.X_WF, f"pose goal of frame {self.frame!r}")
        X.setflags(write=False)
        object.__setattr__(self, "X_WF", X)


@dataclass(frozen=True, eq=False)
class RelativeGoal:
    """A Cartesian displacement of ``frame``: ``direction`` (3, any non-zero length) and
    ``distance`` (m), or ``twist`` (6: translation ``v`` in m, rotation vector ``ω`` in rad
    about the frame's origin), in the axes of ``reference`` (``"world"`` or ``"frame"``: the
    frame's own axes at the start)."""

    frame: str
    direction: tuple[float, float, float] | None = None
    distance: float | None = None
    twist: tuple[float, ...] | None = None
    reference: str = "world"

    def __post_init__(self) -> None:
        if self.reference not in ("world", "frame"):
            raise InputError(f"reference must be 'world' or 'frame', got {self.reference!r}")
        if (self.twist is None) == (self.direction is None):
            raise InputError("a relative goal needs a direction and a distance, or a twist")
        if self.direction is not None:
            d = np.asarray(self.direction, dtype=float).reshape(-1)
            if d.shape != (3,) or not np.isfinite(d).all() or np.linalg.norm(d) < 1e-12:
                raise InputError(f"direction must be 3 finite numbers, not all zero: {d.tolist()}")
            dist = self.distance
            if dist is None or not math.isfinite(dist) or dist < 0:
                raise InputError(f"distance must be a length >= 0 in metres, got {dist!r}")
            object.__setattr__(self, "direction", tuple(float(v) for v in d))
        else:
            if self.distance is not None:
                raise InputError("distance goes with direction, not with twist")
            t = np.asarray(self.twist, dtype=float).reshape(-1)
            if t.shape != (6,) or not np.isfinite(t).all():
                raise InputError(f"twist must be 6 finite numbers (v in m, ω in rad): {t.tolist()}")
            object.__setattr__(self, "twist", tuple(float(v) for v in t))


@dataclass(frozen=True, eq=False)
class WaypointsGoal:
    """``frame`` through the world poses ``X_WF`` (K, 4, 4) in turn, on straight lines (the
    pour tilt follows an arc this way). ``min_fraction`` of the whole path must be achieved."""

    X_WF: np.ndarray
    frame: str

    def __post_init__(self) -> None:
        X = np.asarray(self.X_WF, dtype=float)
        if X.ndim != 3 or X.shape[1:] != (4, 4) or len(X) == 0:
            raise InputError(f"waypoints: expected (K, 4, 4) poses, got shape {X.shape}")
        X = np.stack([as_pose(x, f"waypoint {k} of frame {self.frame!r}") for k, x in enumerate(X)])
        X.setflags(write=False)
        object.__setattr__(self, "X_WF", X)


Goal = JointGoal | PoseGoal | RelativeGoal | WaypointsGoal


# ---------------------------------------------------------------------------------- result


@dataclass(frozen=True, eq=False)
class SolverResult:
    """What a solver returns; truthy when the motion succeeded.

    ``trajectory``: the timed motion of the group's joints (None when nothing moved at all,
    e.g. an IK failure). On a failure it holds the part that was achieved, if any.
    ``path`` (M, nq): the full joint vectors it was timed from (at least the start).
    ``end_q``: the last full joint vector reached. ``fraction`` in [0, 1]: the part of the
    requested motion achieved. ``message``: what happened, for people (the failure's comment);
    ``pair``: the colliding bodies' names when a collision stopped it. ``stats``: figures such
    as planning time (s), lengths (rad) and the planner's status.
    """

    success: bool
    trajectory: JointTrajectory | None
    path: np.ndarray
    message: str = ""
    pair: tuple[str, str] | None = None
    fraction: float = 1.0
    stats: Mapping[str, Any] = field(default_factory=dict)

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


# ---------------------------------------------------------------------------------- helpers


def _check_scale(name: str, value: float) -> float:
    if not isinstance(value, int | float) or not math.isfinite(value) or not 0 < value <= 1:
        raise InputError(f"{name} must be in (0, 1], got {value!r}")
    return float(value)


def _check_positive(name: str, value: float, unit: str) -> float:
    if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a positive {unit}, got {value!r}")
    return float(value)


def _group_joints(robot: RobotModel, group: str) -> tuple[np.ndarray, tuple[str, ...]]:
    idx = robot.group_indices(group)
    return idx, tuple(robot.joint_names[i] for i in idx)


def _start_q(robot: RobotModel, start: RobotState) -> np.ndarray:
    if not isinstance(start, RobotState):
        raise InputError(f"a solver plans from a RobotState, got {type(start).__name__}")
    return robot.check_q(start.q, "start state")


def _goal_q(robot: RobotModel, goal: JointGoal, q0: np.ndarray, group: str) -> np.ndarray:
    """The goal as a full vector; InputError when it moves joints outside ``group``."""
    q1 = robot.check_q(goal.q, "joint goal")
    idx, _ = _group_joints(robot, group)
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

    idx, names = _group_joints(robot, group)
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


def reverse_trajectory(traj: JointTrajectory) -> JointTrajectory:
    """The same motion run backwards in time: positions reversed, velocities negated,
    accelerations kept (a rest-to-rest trajectory stays within the same limits)."""
    T = traj.duration
    times = (T - traj.times[::-1]).copy()
    times[0] = 0.0
    return JointTrajectory(
        times=times,
        positions=traj.positions[::-1],
        velocities=None if traj.velocities is None else -traj.velocities[::-1],
        accelerations=None if traj.accelerations is None else traj.accelerations[::-1],
        joint_names=traj.joint_names,
    )


def hold_trajectory(
    joint_names: Sequence[str], positions: np.ndarray, duration: float
) -> JointTrajectory:
    """Standing still at ``positions`` (n,) for ``duration`` s (two samples, at rest)."""
    duration = _check_positive("hold duration", duration, "time in seconds")
    p = np.asarray(positions, dtype=float).reshape(1, -1)
    P = np.repeat(p, 2, axis=0)
    return JointTrajectory(
        times=np.array([0.0, duration]),
        positions=P,
        velocities=np.zeros_like(P),
        accelerations=np.zeros_like(P),
        joint_names=tuple(joint_names),
    )


def concatenate_trajectories(
    trajectories: Sequence[JointTrajectory], full_names: Sequence[str], start: np.ndarray
) -> JointTrajectory:
    """One trajectory that runs ``trajectories`` one after the other.

    Its joints are the union of theirs (in ``full_names`` order, e.g. the robot's joint names);
    a joint a trajectory does not move keeps the value it had (from ``start``, the full joint
    vector at the beginning, and the trajectories before). The first sample of each later
    trajectory, which repeats where the previous one ended, is dropped; velocities and
    accelerations are kept when every part has them (zero for joints a part holds).
    """
    if not trajectories:
        raise InputError("concatenate_trajectories needs at least one trajectory")
    full_names = tuple(full_names)
    index = {n: i for i, n in enumerate(full_names)}
    used = sorted({index[n] for t in trajectories for n in t.joint_names})
    names = tuple(full_names[i] for i in used)
    col = {full_names[i]: k for k, i in enumerate(used)}
    current = np.asarray(start, dtype=float)[used].copy()
    timed_all = all(t.velocities is not None and t.accelerations is not None for t in trajectories)
    times: list[np.ndarray] = []
    pos: list[np.ndarray] = []
    vel: list[np.ndarray] = []
    acc: list[np.ndarray] = []
    t0 = 0.0
    for k, traj in enumerate(trajectories):
        cols = [col[n] for n in traj.joint_names]
        P = np.repeat(current[None, :], traj.num_samples, axis=0)
        P[:, cols] = traj.positions
        V = np.zeros_like(P)
        A = np.zeros_like(P)
        if timed_all:
            V[:, cols] = traj.velocities  # type: ignore[index]
            A[:, cols] = traj.accelerations  # type: ignore[index]
        first = 0 if k == 0 else 1
        times.append(t0 + traj.times[first:])
        pos.append(P[first:])
        vel.append(V[first:])
        acc.append(A[first:])
        t0 += traj.duration
        current = P[-1].copy()
    T = np.concatenate(times)
    keep = np.concatenate([[True], np.diff(T) > 1e-12])  # zero-length parts add no sample
    return JointTrajectory(
        times=T[keep],
        positions=np.concatenate(pos)[keep],
        velocities=np.concatenate(vel)[keep] if timed_all else None,
        accelerations=np.concatenate(acc)[keep] if timed_all else None,
        joint_names=names,
    )


def _ik_goals(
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
) -> tuple[list[np.ndarray], str, tuple[str, str] | None]:
    """Collision-free IK solutions of a pose goal (the start's seed first), or a reason with
    the colliding pair: ``(solutions, message, pair)``."""
    ik = solve_ik(
        robot,
        goal.frame,
        goal.X_WF,
        group=group,
        q_seed=q0,
        rng=rng,
        max_solutions=max_solutions,
        min_distance=min_distance,
        checker=checker,
        time_limit=time_limit,
    )
    if ik:
        return [s.q for s in ik.solutions], "", None
    if "collision" not in ik.reason:
        return [], f"IK: {ik.reason}", None
    # every solution collided: find them again without the checker to name the pairs
    free = solve_ik(
        robot,
        goal.frame,
        goal.X_WF,
        group=group,
        q_seed=q0,
        rng=rng,
        max_solutions=max_solutions,
        min_distance=min_distance,
        time_limit=time_limit,
    )
    pairs: list[tuple[str, str]] = []
    for s in free.solutions:
        pair = checker.first_colliding_pair(s.q)
        if pair is not None and pair not in pairs:
            pairs.append(pair)
    named = ", ".join(pair_text(p) for p in pairs) or "unknown pairs"
    n = len(free.solutions) or "the"
    return [], f"IK: all {n} solution(s) in collision: {named}", (pairs[0] if pairs else None)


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
            success, trajectory, path, message, pair, float(fraction), dict(stats or {})
        )


def _budget(budget: float) -> float:
    if budget is None or math.isnan(budget):
        raise InputError(f"a solver budget must be a number of seconds, got {budget!r}")
    return max(float(budget), MIN_BUDGET)


# ---------------------------------------------------------------------------------- sampling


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
        _check_positive("time_limit", self.time_limit, "time in seconds")
        _check_positive("simplify_time", self.simplify_time, "time in seconds")
        _check_positive("trajopt_time", self.trajopt_time, "time in seconds")
        _check_positive("ik_min_distance", self.ik_min_distance, "joint distance in radians")
        _check_positive("resolution", self.resolution, "length in metres")
        _check_positive("dt", self.dt, "time in seconds")
        _check_scale("velocity_scale", self.velocity_scale)
        _check_scale("acceleration_scale", self.acceleration_scale)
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
        from tamp.motion.planning import PlanningProblem, PlanStatus
        from tamp.motion.planning import plan as plan_motion

        if not self.supports(goal):
            raise self._refuse(goal)
        robot = checker.robot
        q0 = _start_q(robot, start)
        budget = min(_budget(budget), self.time_limit)
        deadline = time.perf_counter() + budget  # for the whole call: IK, planning and timing
        if isinstance(goal, PoseGoal):
            goals, message, pair = _ik_goals(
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
            if not goals:
                return SolverResult(False, None, q0[None, :], message, pair, 0.0)
        else:
            assert isinstance(goal, JointGoal)
            goals = [_goal_q(robot, goal, q0, group)]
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
            "status": result.status.value,
            "planning_time": result.stats.planning_time,
            "simplify_time": result.stats.simplify_time,
            "length_before": result.stats.length_before,
            "length_after": result.stats.length_after,
            "goals": len(goals),
        }
        if not result or result.path is None:
            pair = None
            if result.status is PlanStatus.INVALID_START:
                pair = checker.first_colliding_pair(q0)
            elif result.status is PlanStatus.INVALID_GOAL:
                pair = checker.first_colliding_pair(goals[0])
            why = result.message or result.status.value
            return SolverResult(
                False, None, q0[None, :], f"{self.planner}: {why}", pair, 0.0, stats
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
            message=message,
            stats=stats,
            deadline=deadline,
        )


# ---------------------------------------------------------------------------------- Cartesian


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
        _check_positive("step", self.step, "length in metres")
        _check_positive("rotation_step", self.rotation_step, "angle in radians")
        _check_positive("max_joint_jump", self.max_joint_jump, "joint step in radians")
        _check_positive("joint_tolerance", self.joint_tolerance, "joint distance in radians")
        _check_positive("resolution", self.resolution, "length in metres")
        _check_positive("dt", self.dt, "time in seconds")
        _check_scale("velocity_scale", self.velocity_scale)
        _check_scale("acceleration_scale", self.acceleration_scale)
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
        q0 = _start_q(robot, start)
        need = self.min_fraction if min_fraction is None else float(min_fraction)
        options = self._options(need)
        deadline = time.perf_counter() + _budget(budget)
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
        q1 = _goal_q(robot, goal, q0, group)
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
            message="completed",
            deadline=deadline,
        )


# ---------------------------------------------------------------------------------- interpolation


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
            _check_positive("max_step", self.max_step, "joint step (rad or m)")
        _check_positive("resolution", self.resolution, "length in metres")
        _check_positive("dt", self.dt, "time in seconds")
        _check_scale("velocity_scale", self.velocity_scale)
        _check_scale("acceleration_scale", self.acceleration_scale)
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
        q0 = _start_q(robot, start)
        deadline = time.perf_counter() + _budget(budget)
        if isinstance(goal, PoseGoal):
            goals, message, pair = _ik_goals(
                robot,
                goal,
                q0,
                group,
                checker,
                rng,
                max_solutions=1,
                min_distance=0.1,
                time_limit=_budget(budget),
            )
            if not goals:
                return SolverResult(False, None, q0[None, :], message, pair, 0.0)
            q1 = goals[0]
        else:
            assert isinstance(goal, JointGoal)
            q1 = _goal_q(robot, goal, q0, group)
        motion = interpolate(
            robot, checker, q0, q1, resolution=self.resolution, max_step=self.max_step
        )
        return self._result(
            robot,
            checker,
            motion.path,
            group,
            success=bool(motion.success),
            message=motion.message,
            pair=motion.pair,
            fraction=motion.fraction,
            deadline=deadline,
        )
