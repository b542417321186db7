"""Motion solvers: sampling-based planners, Cartesian paths, interpolation, smoothing,
trajectory optimisation, time parameterisation and cost terms.

The names below load their module on first use (``import tamp.motion`` stays cheap):

- planning: :func:`plan`, :class:`PlanningProblem`, :class:`PlanResult`, :class:`MotionStatus`,
  :data:`PLANNERS`, :class:`Roadmap` (multi-query PRM);
- local solvers: :func:`cartesian_path`, :func:`cartesian_relative`, :func:`interpolate`,
  :func:`gripper_motion`;
- post-processing: :func:`shortcut`, :func:`smooth_bspline`, :func:`perturb`,
  :func:`optimize_path` (TrajOpt-style), :func:`time_parameterize`;
- data: :class:`JointTrajectory`.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "plan": "tamp.motion.planning",
    "PlanningProblem": "tamp.motion.planning",
    "PlanResult": "tamp.motion.planning",
    "PlanStats": "tamp.motion.planning",
    "PLANNERS": "tamp.motion.planning",
    "MotionStatus": "tamp.motion.status",
    "Roadmap": "tamp.motion.roadmap",
    "cartesian_path": "tamp.motion.cartesian",
    "cartesian_relative": "tamp.motion.cartesian",
    "interpolate": "tamp.motion.interpolation",
    "gripper_motion": "tamp.motion.interpolation",
    "shortcut": "tamp.motion.smoothing",
    "smooth_bspline": "tamp.motion.smoothing",
    "perturb": "tamp.motion.smoothing",
    "optimize_path": "tamp.motion.trajopt",
    "time_parameterize": "tamp.motion.timing",
    "JointTrajectory": "tamp.motion.trajectory",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'tamp.motion' has no attribute {name!r}")
    return getattr(importlib.import_module(module), name)


def __dir__() -> list[str]:
    return __all__
