"""MoveRelative: move a frame in a straight line by a direction and distance, or a twist."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from stages.builtin._common import (
    arrow_marker,
    ik_pose_goal,
    resolve_eef,
    resolve_group,
)
from stages.builtin._motion import MotionStage
from stages.flags import Direction
from stages.properties import Source
from stages.solvers import CartesianPlanner, Goal, PoseGoal, RelativeGoal, SolverResult
from stages.trajectory import Marker
from tamp.core.kinematics import frame_pose
from tamp.core.robot_model import RobotModel
from tamp.core.state import RobotState
from tamp.core.transforms import rotation_about
from tamp.errors import InputError

__all__ = ["MoveRelative"]

#: How much (m or rad) an achieved distance may fall short of min_distance and still count:
#: each Cartesian waypoint is solved to 1e-5 m, so a path that stops exactly at the minimum
#: measures a hair less.
DISTANCE_TOLERANCE = 1e-4


def _exp(w: np.ndarray) -> np.ndarray:
    angle = float(np.linalg.norm(w))
    return np.eye(3) if angle < 1e-12 else rotation_about(w.tolist(), angle)


class MoveRelative(MotionStage):
    """Moves ``ik_frame`` (default: the end effector's tool frame) in a straight line, with a
    :class:`~stages.solvers.CartesianPlanner`; propagates either way.

    The motion is ``direction`` (3 numbers) or ``twist`` (6: translation in m, then a rotation
    vector in rad about the frame's origin), in the axes of ``reference``: ``"world"`` or
    ``"frame"`` (the frame's own axes where the motion starts; ``(0, 0, 1)`` is the Panda
    tool's approach axis). Distances follow MTC:

    - ``max_distance`` (m; rad for a pure rotation) > 0: the direction is scaled to that
      length; otherwise the direction's (twist's) own length is the distance;
    - ``min_distance`` (m) > 0: the motion succeeds once it achieved at least this much
      (stopping at an obstacle or the arm's reach is fine); ``0``: any distance succeeds;
      < 0 (default ``-1``) or equal to ``max_distance``: the whole distance is needed.

    A motion that falls short is a failure that keeps what was achieved, with the reason
    ("min_distance not reached (0.04 < 0.08): collision panda_hand - crate after ...").
    Backwards (when a generator comes after it) the motion is planned from the later state in
    the opposite direction and reversed (``propagation`` fixes the framework's direction,
    since ``direction`` is the motion's). Cost: the trajectory's duration (s).
    """

    def __init__(
        self,
        name: str,
        direction: Sequence[float] | None = None,
        *,
        twist: Sequence[float] | None = None,
        reference: str = "world",
        min_distance: float = -1.0,
        max_distance: float = 0.0,
        solver: CartesianPlanner | None = None,
        group: str | None = None,
        ik_frame: Any = None,
        robot: RobotModel | None = None,
        propagation: Direction | str = Direction.EITHER,
        **options: Any,
    ) -> None:
        super().__init__(
            name,
            CartesianPlanner() if solver is None else solver,
            robot=robot,
            direction=propagation,
            **options,
        )
        #: (the property values :meth:`_motion` last read, and its answer for them)
        self._motion_memo: tuple[tuple[Any, Any, Any], tuple[Any, ...]] | None = None
        p = self.properties
        p.declare("direction", type=(tuple, list, np.ndarray), description="motion direction")
        p.declare("twist", type=(tuple, list, np.ndarray), description="(v m, ω rad)")
        p.declare("reference", type=str, default="world", description="'world' or 'frame' axes")
        p.declare("min_distance", type=float, default=-1.0, description="m needed; < 0: all")
        p.declare("max_distance", type=float, default=0.0, description="m to move; 0: |dir|")
        p.declare(
            "ik_frame",
            type=(str, tuple, list),
            init_from=Source.INTERFACE,
            description="frame that moves (default: the tool frame)",
        )
        self.set_motion(
            direction,
            twist=twist,
            reference=reference,
            min_distance=min_distance,
            max_distance=max_distance,
        )
        if group is not None:
            p["group"] = group
        if ik_frame is not None:
            p["ik_frame"] = ik_frame

    def set_motion(
        self,
        direction: Sequence[float] | None = None,
        *,
        twist: Sequence[float] | None = None,
        reference: str = "world",
        min_distance: float = -1.0,
        max_distance: float = 0.0,
    ) -> MoveRelative:
        """Set the motion (as in the constructor); returns the stage."""
        p = self.properties
        if direction is not None and twist is not None:
            raise InputError(f"stage {self.name!r}: give a direction or a twist, not both")
        if reference not in ("world", "frame"):
            raise InputError(f"reference must be 'world' or 'frame', got {reference!r}")
        for what, value in (("min_distance", min_distance), ("max_distance", max_distance)):
            if not isinstance(value, int | float) or not math.isfinite(value):
                raise InputError(f"{what} must be a number (m), got {value!r}")
        if max_distance < 0:
            raise InputError(f"max_distance must be >= 0 m, got {max_distance!r}")
        if direction is not None:
            p["direction"] = tuple(float(v) for v in np.asarray(direction, dtype=float).ravel())
            p.unset("twist")
        if twist is not None:
            p["twist"] = tuple(float(v) for v in np.asarray(twist, dtype=float).ravel())
            p.unset("direction")
        p["reference"] = reference
        p["min_distance"] = float(min_distance)
        p["max_distance"] = float(max_distance)
        return self

    def init(self) -> None:
        super().init()
        if not isinstance(self.properties["solver"], CartesianPlanner):
            raise InputError("MoveRelative needs a CartesianPlanner")
        self._motion()  # validates

    def _motion(self) -> tuple[np.ndarray, np.ndarray, float, bool]:
        """(v, ω, distance to achieve, whether the distance is an angle), before the sign of
        the propagation direction; ``v`` and ``ω`` are read-only arrays.

        Remembered for the last values of the properties it reads (every compute call asks
        three times, and the values rarely change)."""
        p = self.properties
        key = (p.get("direction"), p.get("twist"), p["max_distance"])
        memo = self._motion_memo
        try:
            if memo is not None and memo[0] == key:
                return memo[1]
        except (TypeError, ValueError):  # values that do not compare as one bool (arrays)
            pass
        found = self._motion_of(*key)
        found[0].setflags(write=False)
        found[1].setflags(write=False)
        self._motion_memo = (key, found)
        return found

    def _motion_of(
        self, direction: Any, twist: Any, max_distance: Any
    ) -> tuple[np.ndarray, np.ndarray, float, bool]:
        if direction is None and twist is None:
            raise InputError("no motion is set (a direction or a twist)")
        max_d = float(max_distance)
        if direction is not None:
            v = np.array(direction, dtype=float)  # (a copy: it is made read-only)
            if v.shape != (3,) or not np.isfinite(v).all() or np.linalg.norm(v) < 1e-12:
                raise InputError(f"direction must be 3 finite numbers, not all zero: {direction}")
            if max_d > 0:
                v = v / np.linalg.norm(v) * max_d
            return v, np.zeros(3), float(np.linalg.norm(v)), False
        t = np.asarray(twist, dtype=float)
        if t.shape != (6,) or not np.isfinite(t).all() or np.linalg.norm(t) < 1e-12:
            raise InputError(f"twist must be 6 finite numbers, not all zero: {twist}")
        v, w = t[:3].copy(), t[3:].copy()
        rotation = bool(np.linalg.norm(v) < 1e-12)
        if max_d > 0:
            scale = max_d / (np.linalg.norm(w) if rotation else np.linalg.norm(v))
            v, w = v * scale, w * scale
        return v, w, float(np.linalg.norm(w) if rotation else np.linalg.norm(v)), rotation

    def _needed(self, total: float) -> float:
        """The distance that must be achieved (MTC's min/max rules)."""
        p = self.properties
        min_d, max_d = float(p["min_distance"]), float(p["max_distance"])
        if max_d > 0 and abs(max_d - min_d) < 1e-12:
            min_d = -1.0
        return total if min_d < 0 else min_d

    def goal(self, state: RobotState, forward: bool) -> tuple[Goal, str, list[Marker]]:
        robot = self._robot
        group = resolve_group(self, robot)
        v, w, _, _ = self._motion()
        if not forward:
            v, w = -v, -w
        reference = self.properties["reference"]
        ik_frame = self.properties.get("ik_frame")
        tool = resolve_eef(self, robot).tool_frame.name
        if ik_frame is None or (isinstance(ik_frame, str) and ik_frame not in state.scene.attached):
            frame = tool if ik_frame is None else ik_frame
            robot.frame_id(frame)  # raises for an unknown frame, listing them
            if np.linalg.norm(w) > 0:
                goal: Goal = RelativeGoal(frame, twist=(*v, *w), reference=reference)
            else:
                distance = float(np.linalg.norm(v))
                goal = RelativeGoal(
                    frame, direction=tuple(v), distance=distance, reference=reference
                )
            X0 = frame_pose(robot, state.q, frame)
        else:
            # an attached object or an offset frame I: the pose its link L must reach
            unit = ik_pose_goal(robot, state, ik_frame, np.eye(4), default=tool)
            X_LI = np.linalg.inv(unit.X_WF)  # the goal of I at the identity is inv(X_LI)
            X0 = frame_pose(robot, state.q, unit.frame) @ X_LI
            R = X0[:3, :3]
            v_W, w_W = (R @ v, R @ w) if reference == "frame" else (v, w)
            X1 = np.eye(4)
            X1[:3, :3] = _exp(w_W) @ R
            X1[:3, 3] = X0[:3, 3] + v_W
            goal = PoseGoal(X1 @ np.linalg.inv(X_LI), unit.frame)
        R0 = X0[:3, :3]
        v_W = R0 @ v if reference == "frame" else v
        markers = [arrow_marker(f"{self.name} motion", X0[:3, 3], X0[:3, 3] + v_W)]
        return goal, group, markers

    def plan_with(self, state: RobotState, goal: Goal, group: str, forward: bool) -> SolverResult:
        _, _, total, _ = self._motion()
        needed = self._needed(total)
        solver = self.properties["solver"]
        min_fraction = None if needed >= total else 0.0
        return self.plan_motion(
            solver, state, goal, group=group, robot=self._robot, min_fraction=min_fraction
        )

    def judge(
        self, state: RobotState, result: SolverResult, goal: Goal, forward: bool
    ) -> tuple[bool, str]:
        _, _, total, rotation = self._motion()
        needed = self._needed(total)
        if needed >= total:
            return bool(result), result.message
        robot = self._robot
        if not isinstance(goal, RelativeGoal | PoseGoal):
            return bool(result), result.message
        frame = goal.frame
        X0 = frame_pose(robot, state.q, frame)
        X1 = frame_pose(robot, result.end_q, frame)
        if rotation:
            cos = (np.trace(X0[:3, :3].T @ X1[:3, :3]) - 1.0) / 2.0
            achieved = math.acos(min(1.0, max(-1.0, cos)))
        else:
            achieved = float(np.linalg.norm(X1[:3, 3] - X0[:3, 3]))
        if achieved + DISTANCE_TOLERANCE >= needed:
            return True, f"moved {achieved:.4g} of {total:.4g}"
        why = f": {result.message}" if result.message and result.message != "completed" else ""
        return False, f"min_distance not reached ({achieved:.4g} < {needed:.4g}){why}"
