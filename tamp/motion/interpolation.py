"""Joint-space interpolation with collision checks: gripper opening and closing, short moves.

:func:`interpolate` moves the joints in a straight line from one joint vector to another and
checks the motion so densely that no point of the robot moves more than ``resolution`` metres
between checked states. :func:`gripper_motion` does the same for an end effector's gripper
joints (to its ``open`` or ``closed`` values or to given ones), holding every other joint.

The result is a :class:`MotionResult` (truthy when the motion is complete): the waypoints
reached, the fraction of the motion that is free, and why it stopped (:class:`MotionStatus`) with
the colliding pair or the offending joint. A motion that is blocked is a result, not an error;
a malformed request (wrong vector size, unknown end effector) raises
:class:`~tamp.errors.InputError`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.core.robot_model import RobotModel
from tamp.errors import InputError
from tamp.motion.status import MotionStatus

__all__ = ["MotionResult", "MotionStatus", "gripper_motion", "interpolate"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class MotionResult:
    """Outcome of a local motion.

    ``path`` (M, nq) holds the waypoints reached, from the start (M >= 1). ``fraction`` in
    [0, 1] is the part of the requested motion achieved. ``status`` (a
    :class:`~tamp.motion.status.MotionStatus`) says why it stopped; ``pair`` names the
    colliding bodies for a collision, ``joint`` the joint for a limit or a jump. ``success``
    is ``fraction >= min_fraction`` (1 for interpolation); the result is truthy when it
    succeeded. ``message`` is a one-line explanation for people.
    """

    path: np.ndarray
    fraction: float
    status: MotionStatus
    success: bool
    message: str
    pair: tuple[str, str] | None = None
    joint: str | None = None
    collision_checks: int = 0

    def __bool__(self) -> bool:
        return self.success


def _check_resolution(resolution: float) -> float:
    if not math.isfinite(resolution) or resolution <= 0:
        raise InputError(f"resolution must be a positive length in metres, got {resolution!r}")
    return float(resolution)


def _out_of_limits(robot: RobotModel, q: np.ndarray, tolerance: float = 1e-9) -> int:
    """Index of the first joint of ``q`` outside its limits, or -1."""
    bad = np.flatnonzero((q < robot.lower - tolerance) | (q > robot.upper + tolerance))
    return int(bad[0]) if len(bad) else -1


def interpolate(
    robot: RobotModel,
    checker: CollisionChecker,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    *,
    resolution: float = DEFAULT_RESOLUTION,
    max_step: float | None = None,
    check_start: bool = True,
) -> MotionResult:
    """Straight joint-space motion from ``q_start`` to ``q_goal`` (full joint vectors), checked.

    ``resolution`` (m): no robot point moves more than this between checked states.
    ``max_step`` (rad, or m for prismatic joints): when given, the returned path has
    intermediate waypoints so that no joint changes more than this between neighbours;
    otherwise it is ``[q_start, q_goal]``. ``check_start=False`` skips the start state.

    A goal outside the joint limits stops at the start with status ``JOINT_LIMIT``; a
    collision stops at the last free state with status ``COLLISION`` and the pair.
    """
    q0 = robot.check_q(q_start, "interpolation start")
    q1 = robot.check_q(q_goal, "interpolation goal")
    resolution = _check_resolution(resolution)
    if max_step is not None and (not math.isfinite(max_step) or max_step <= 0):
        raise InputError(f"max_step must be a positive joint step (rad or m), got {max_step!r}")
    for q, what in ((q0, "start"), (q1, "goal")):
        j = _out_of_limits(robot, q)
        if j >= 0:
            name = robot.joint_names[j]
            return MotionResult(
                q0[None, :].copy(),
                0.0,
                MotionStatus.JOINT_LIMIT,
                False,
                f"interpolation {what}: joint {name} = {q[j]:.4f} is outside "
                f"[{robot.lower[j]:.4f}, {robot.upper[j]:.4f}]",
                joint=name,
            )
    if check_start and not checker.is_valid(q0):
        pair = checker.first_colliding_pair(q0)
        return MotionResult(
            q0[None, :].copy(),
            0.0,
            MotionStatus.INVALID_START,
            False,
            f"start state in collision: {pair[0]} - {pair[1]}" if pair else "start in collision",
            pair=pair,
            collision_checks=1,
        )
    check = checker.check_motion(
        q0, q1, resolution=resolution, check_start=False, ordered=True, name_pair=True
    )
    fraction = 1.0 if check else float(check.last_valid)
    steps = 1
    if max_step is not None:
        steps = max(1, math.ceil(float(np.abs(q1 - q0).max()) * fraction / max_step))
    t = np.linspace(0.0, fraction, steps + 1)[:, None]
    path = q0[None, :] + t * (q1 - q0)[None, :]
    if check:
        return MotionResult(
            path, 1.0, MotionStatus.SUCCESS, True, "completed", None, None, check.states_checked
        )
    pair = check.pair
    where = f"{pair[0]} - {pair[1]}" if pair else "unknown pair"
    return MotionResult(
        path,
        fraction,
        MotionStatus.COLLISION,
        False,
        f"collision {where} after {100 * fraction:.1f}% of the motion",
        pair=pair,
        collision_checks=check.states_checked,
    )


def gripper_motion(
    robot: RobotModel,
    checker: CollisionChecker,
    q: np.ndarray,
    target: str | Sequence[float],
    *,
    end_effector: str | None = None,
    resolution: float = DEFAULT_RESOLUTION,
    max_step: float | None = None,
) -> MotionResult:
    """Move the gripper joints of ``end_effector`` (the only one by default) from ``q`` to
    ``target``: ``"open"``, ``"closed"``, or one value per gripper joint (rad or m), holding
    every other joint. Collisions are checked as in :func:`interpolate` (allow the fingers to
    touch a grasped object in the scene first, or closing stops at the object)."""
    ee = robot.end_effector(end_effector)
    q0 = robot.check_q(q, "gripper start")
    if isinstance(target, str):
        if target == "open":
            values = np.asarray(ee.open, dtype=float)
        elif target in ("closed", "close"):
            values = np.asarray(ee.closed, dtype=float)
        else:
            raise InputError(
                f"gripper target {target!r}: expected 'open', 'closed' or "
                f"{len(ee.gripper_joints)} joint values"
            )
    else:
        values = np.asarray(target, dtype=float).reshape(-1)
    if values.shape != (len(ee.gripper_joints),) or not np.isfinite(values).all():
        raise InputError(
            f"gripper target for {ee.name!r}: expected {len(ee.gripper_joints)} finite values "
            f"({', '.join(ee.gripper_joints)}), got {values.tolist()}"
        )
    q1 = q0.copy()
    for joint, value in zip(ee.gripper_joints, values, strict=True):
        q1[robot.joint_index(joint)] = value
    return interpolate(robot, checker, q0, q1, resolution=resolution, max_step=max_step)
