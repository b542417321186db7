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

The package's modules: :mod:`~stages.solvers.goals`, :mod:`~stages.solvers.base` (the
interface, the result, shared helpers), :mod:`~stages.solvers.sampling`,
:mod:`~stages.solvers.cartesian`, :mod:`~stages.solvers.interpolation`. The trajectory algebra
(reverse, hold, concatenate) is :mod:`tamp.motion.trajectory`'s, re-exported here.
"""

from stages.solvers.base import MIN_BUDGET, Solver, SolverResult
from stages.solvers.cartesian import CartesianPlanner
from stages.solvers.goals import Goal, JointGoal, PoseGoal, RelativeGoal, WaypointsGoal
from stages.solvers.interpolation import JointInterpolationPlanner
from stages.solvers.sampling import SamplingPlanner
from tamp.motion.trajectory import (
    concatenate_trajectories,
    hold_trajectory,
    reverse_trajectory,
)

__all__ = [
    "MIN_BUDGET",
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
