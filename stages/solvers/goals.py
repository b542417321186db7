"""What a motion solver is asked for: a joint vector, a frame at a pose, a Cartesian
displacement or a frame through waypoints (see :mod:`stages.solvers`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from tamp.core.transforms import as_pose
from tamp.errors import InputError

__all__ = ["Goal", "JointGoal", "PoseGoal", "RelativeGoal", "WaypointsGoal"]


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
        try:
            X = np.asarray(self.X_WF, dtype=float)
        except (TypeError, ValueError):
            raise InputError(
                f"waypoints: expected (K, 4, 4) numbers, got {self.X_WF!r:.80}"
            ) from None
        if X.ndim != 3 or X.shape[1:] != (4, 4) or len(X) == 0:
            raise InputError(f"waypoints: expected (K, 4, 4) poses, got shape {X.shape}")
        X = np.stack([as_pose(x, f"waypoint {k} of frame {self.frame!r}") for k, x in enumerate(X)])
        X.setflags(write=False)
        object.__setattr__(self, "X_WF", X)


Goal = JointGoal | PoseGoal | RelativeGoal | WaypointsGoal


Goal = JointGoal | PoseGoal | RelativeGoal | WaypointsGoal
