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
:mod:`tamp.solution_file.values` (re-exported here); :func:`merge_trajectories` is the
framework's.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from tamp.errors import InputError
from tamp.motion.trajectory import JointTrajectory
from tamp.solution_file.values import SCENE_ACTIONS, Marker, SceneChange

__all__ = ["SCENE_ACTIONS", "JointTrajectory", "Marker", "SceneChange", "merge_trajectories"]


def merge_trajectories(trajectories: Sequence[JointTrajectory]) -> JointTrajectory:
    """One trajectory that runs the given ones at the same time.

    The joints are the union of the joint names (in order of appearance), which must be
    disjoint; the time grid is the union of all time stamps (each trajectory's time counts from
    the common start). Positions are linearly interpolated onto the grid, and a trajectory that
    has finished (or not yet begun) holds its last (first) position. Velocities and
    accelerations are kept only when every trajectory has them: interpolated inside a
    trajectory's time span and zero outside it.

    Raises InputError for overlapping joints or an empty list.
    """
    if not trajectories:
        raise InputError("merge_trajectories needs at least one trajectory")
    seen: dict[str, int] = {}
    overlap: list[str] = []
    for k, traj in enumerate(trajectories):
        for name in traj.joint_names:
            if name in seen and name not in overlap:
                overlap.append(name)
            seen.setdefault(name, k)
    if overlap:
        raise InputError(f"cannot merge trajectories: overlapping joints {', '.join(overlap)}")
    if len(trajectories) == 1:
        return trajectories[0]
    grid = np.unique(np.concatenate([t.times for t in trajectories]))
    with_vel = all(t.velocities is not None for t in trajectories)
    with_acc = all(t.accelerations is not None for t in trajectories)
    names: list[str] = []
    pos: list[np.ndarray] = []
    vel: list[np.ndarray] = []
    acc: list[np.ndarray] = []
    for traj in trajectories:
        inside = (grid >= traj.times[0]) & (grid <= traj.times[-1])
        for j, name in enumerate(traj.joint_names):
            names.append(name)
            pos.append(np.interp(grid, traj.times, traj.positions[:, j]))
            if with_vel and traj.velocities is not None:
                vel.append(
                    np.where(inside, np.interp(grid, traj.times, traj.velocities[:, j]), 0.0)
                )
            if with_acc and traj.accelerations is not None:
                a = np.interp(grid, traj.times, traj.accelerations[:, j])
                acc.append(np.where(inside, a, 0.0))
    return JointTrajectory(
        times=grid,
        positions=np.column_stack(pos),
        velocities=np.column_stack(vel) if with_vel else None,
        accelerations=np.column_stack(acc) if with_acc else None,
        joint_names=tuple(names),
    )
