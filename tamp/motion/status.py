"""How a motion request ended: one vocabulary for every motion solver.

The sampling planners (:func:`tamp.motion.planning.plan`), the local motions
(:func:`tamp.motion.interpolation.interpolate`, :mod:`tamp.motion.cartesian`) and the stages'
solvers (:class:`stages.solvers.SolverResult`) all report a :class:`MotionStatus`. The task
layer has its own, :class:`stages.stage.TaskStatus` (why a task's planning stopped).
"""

from __future__ import annotations

import enum

__all__ = ["MotionStatus"]


class MotionStatus(enum.Enum):
    """How a motion request ended; truthy only for :attr:`SUCCESS`.

    - ``SUCCESS``: the motion reaches its goal (a planner's exact solution; a local motion run
      to its end);
    - ``APPROXIMATE``: a planner's path ends near the goal, not at it (or a straight line ends
      beyond the tolerance of its joint goal);
    - ``TIMEOUT``: the time ran out first;
    - ``INVALID_START`` / ``INVALID_GOAL``: the start / every goal is in collision or outside
      the joint limits (for a pose goal: every IK solution collides);
    - ``INFEASIBLE``: the planner proved or exhausted the problem without a path;
    - ``COLLISION``, ``JOINT_LIMIT``, ``JOINT_JUMP``: a local motion stopped there;
    - ``IK_FAILURE``: no IK solution (of a pose goal, or along a Cartesian line);
    - ``ERROR``: the solver raised (e.g. in a worker process); the message says what.

    A local motion may stop early and still succeed when a part of it is enough
    (``min_fraction``): its result's ``success`` says so, its status says why it stopped.
    """

    SUCCESS = "success"
    APPROXIMATE = "approximate"
    TIMEOUT = "timeout"
    INVALID_START = "invalid start"
    INVALID_GOAL = "invalid goal"
    INFEASIBLE = "infeasible"
    COLLISION = "collision"
    JOINT_LIMIT = "joint limit"
    JOINT_JUMP = "joint jump"
    IK_FAILURE = "IK failure"
    ERROR = "error"

    def __bool__(self) -> bool:
        return self is MotionStatus.SUCCESS
