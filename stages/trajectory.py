"""What a sub-trajectory carries: a timed joint trajectory, or a scene change; plus markers.

All three are frozen values that convert to and from plain JSON-ready dicts.

- :class:`JointTrajectory` (the kernel's :class:`tamp.motion.trajectory.JointTrajectory`):
  times (s, from the segment's start) and joint positions (rad or m) for named joints,
  optionally velocities (per s) and accelerations (per s²).
- :class:`SceneChange`: a discrete change of the scene (attach, detach, allow or forbid a
  collision, add, remove or move an object), with the objects involved and plain-data details
  such as the link and the pose ``X_LO`` (4x4, as nested lists).
- :class:`Marker`: something to draw with a solution (a frame, a point, an arrow, a text), as
  plain data for the viewer.

:class:`SceneChange` and :class:`Marker` belong to the solution file's format and live in
:mod:`tamp.solution_file.values`; :func:`merge_trajectories` belongs to the trajectory algebra
of :mod:`tamp.motion.trajectory` (all re-exported here).
"""

from __future__ import annotations

from tamp.motion.trajectory import JointTrajectory, merge_trajectories
from tamp.solution_file.values import SCENE_ACTIONS, Marker, SceneChange

__all__ = ["SCENE_ACTIONS", "JointTrajectory", "Marker", "SceneChange", "merge_trajectories"]
