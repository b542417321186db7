"""Straight-line Cartesian motion of a robot frame: approach, lift, retreat, pour tilt.

:func:`cartesian_path` moves a frame (the end effector's tool frame ``panda_tool`` by default)
from where it is at ``q_start`` to a goal pose ``X_WF_goal`` along a straight line: the origin
moves linearly and the orientation turns by spherical linear interpolation (slerp, the geodesic
``R(s) = R₀ exp(s log(R₀ᵀ R₁))``), in steps of at most ``step`` metres and ``rotation_step``
radians. :func:`cartesian_relative` does the same for a displacement given as a direction and a
distance, or as a twist ``(v, ω)`` (metres, radians) in the world's or the frame's own axes.

Every step is solved by damped least squares from the previous step's joint vector (Nakamura &
Hanafusa 1986; Wampler 1986), so the joints follow the line continuously, in a compiled kernel
with the geometric Jacobian of the kinematic tree. A step stops the path when it

- does not converge (``IK_FAILURE``: the pose is out of reach or the arm is singular),
- leaves the joint limits (``JOINT_LIMIT``, naming the joint),
- moves some joint more than ``max_joint_jump`` rad (``JOINT_JUMP``: a flip near a
  singularity), or
- collides on the joint-space motion from the previous step (``COLLISION``, naming the pair),
  checked so that no robot point moves more than ``resolution`` metres between checked states.

The result (:class:`~tamp.motion.interpolation.MotionResult`) holds the joint path up to the
last good step, the fraction of the line achieved, and the status; it succeeds when the
fraction is at least ``min_fraction``. Bad input (a zero-length direction, a non-positive step,
a frame that no joint of the group moves) raises :class:`~tamp.errors.InputError`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence

import numba as nb
import numpy as np

from tamp.core import fk_kernels, jit_cache
from tamp.core.collision import DEFAULT_RESOLUTION, CollisionChecker
from tamp.core.fk_kernels import joint_poses, world_axis
from tamp.core.kinematics import frame_pose
from tamp.core.robot_model import RobotModel
from tamp.core.transforms import as_pose
from tamp.errors import InputError
from tamp.motion.interpolation import MotionResult
from tamp.motion.status import MotionStatus

__all__ = ["cartesian_path", "cartesian_relative", "slerp_poses"]

log = logging.getLogger(__name__)

#: A Cartesian path with more steps than this is refused (the step is too small for the line).
MAX_STEPS = 100_000

_OK, _IK_FAILURE, _JOINT_LIMIT, _JOINT_JUMP = 0, 1, 2, 3
_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


# ---------------------------------------------------------------------- rotations


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _exp3(w: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector (axis * angle, rad) by Rodrigues' formula."""
    theta = float(np.linalg.norm(w))
    K = _skew(w)
    if theta < 1e-9:
        return np.eye(3) + K
    return np.eye(3) + math.sin(theta) / theta * K + (1 - math.cos(theta)) / theta**2 * (K @ K)


def _log3(R: np.ndarray) -> np.ndarray:
    """Rotation vector (axis * angle, rad) of a rotation matrix, angle in [0, pi]."""
    import pinocchio as pin

    return np.array(pin.log3(np.asarray(R, dtype=float)))


def slerp_poses(X_WA: np.ndarray, X_WB: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Poses (len(s), 4, 4) between ``X_WA`` (s = 0) and ``X_WB`` (s = 1): linear translation,
    slerp rotation."""
    s = np.asarray(s, dtype=float).reshape(-1)
    w = _log3(X_WA[:3, :3].T @ X_WB[:3, :3])
    out = np.zeros((len(s), 4, 4))
    out[:, 3, 3] = 1.0
    for i, si in enumerate(s):
        out[i, :3, :3] = X_WA[:3, :3] @ _exp3(si * w)
    out[:, :3, 3] = X_WA[:3, 3] + s[:, None] * (X_WB[:3, 3] - X_WA[:3, 3])
    return out


# ---------------------------------------------------------------------- compiled tracking


@nb.njit(**_JIT)
def _rotation_error(R_target, R, out):
    """Rotation vector of R_target Rᵀ (world axes), rad (both 3x3 blocks of 4x4 poses)."""
    E = np.empty((3, 3))
    for r in range(3):
        for c in range(3):
            E[r, c] = R_target[r, 0] * R[c, 0] + R_target[r, 1] * R[c, 1] + R_target[r, 2] * R[c, 2]
    cos_t = min(1.0, max(-1.0, 0.5 * (E[0, 0] + E[1, 1] + E[2, 2] - 1.0)))
    theta = math.acos(cos_t)
    wx = E[2, 1] - E[1, 2]
    wy = E[0, 2] - E[2, 0]
    wz = E[1, 0] - E[0, 1]
    if theta < 1e-7:
        out[0], out[1], out[2] = 0.5 * wx, 0.5 * wy, 0.5 * wz
    elif math.pi - theta < 1e-4:
        # near pi the antisymmetric part vanishes: take the axis from the symmetric part
        x = math.sqrt(max(0.0, (E[0, 0] + 1.0) / 2.0))
        y = math.copysign(math.sqrt(max(0.0, (E[1, 1] + 1.0) / 2.0)), E[0, 1] + E[1, 0] + 1e-300)
        z = math.copysign(math.sqrt(max(0.0, (E[2, 2] + 1.0) / 2.0)), E[0, 2] + E[2, 0] + 1e-300)
        n = math.sqrt(x * x + y * y + z * z)
        out[0], out[1], out[2] = theta * x / n, theta * y / n, theta * z / n
    else:
        k = theta / (2.0 * math.sin(theta))
        out[0], out[1], out[2] = k * wx, k * wy, k * wz


@nb.njit(**_JIT)
def _track(
    q_start, targets, active, j_parent, j_place, j_axis, j_kind, joint, X_JF, lower, upper,
    tol_p, tol_r, max_iterations, damping, max_jump, out, info,
):  # fmt: skip
    """Follow the poses ``targets`` (n, 4, 4) from ``q_start`` by damped least squares.

    Writes the joint vector of each reached target into ``out`` (n, nq) and returns
    ``(steps reached, code, joint index)``; ``info[0]`` is the total iteration count.
    """
    nq = q_start.shape[0]
    T = np.empty((nq, 4, 4))
    X = np.empty((4, 4))
    J = np.zeros((6, nq))
    e = np.zeros(6)
    w = np.zeros(3)
    A = np.empty((6, 6))
    chain = np.zeros(nq, dtype=np.bool_)
    j = joint
    while j >= 0:
        chain[j] = True
        j = j_parent[j]
    moving = chain & active
    q = q_start.copy()
    iterations = 0
    for k in range(targets.shape[0]):
        target = targets[k]
        q_prev = q.copy()
        converged = False
        for _ in range(max_iterations + 1):
            joint_poses(q, j_parent, j_place, j_axis, j_kind, T)
            Tj = T[joint]
            for r in range(3):
                for c in range(4):
                    X[r, c] = Tj[r, 0] * X_JF[0, c] + Tj[r, 1] * X_JF[1, c] + Tj[r, 2] * X_JF[2, c]
                X[r, 3] += Tj[r, 3]
            for r in range(3):
                e[r] = target[r, 3] - X[r, 3]
            _rotation_error(target, X, w)
            e[3], e[4], e[5] = w[0], w[1], w[2]
            err_p = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
            err_r = math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5])
            if err_p <= tol_p and err_r <= tol_r:
                converged = True
                break
            iterations += 1
            # geometric Jacobian of the frame origin, world axes
            for i in range(nq):
                if not moving[i]:
                    for r in range(6):
                        J[r, i] = 0.0
                    continue
                R = T[i]
                ax, ay, az = world_axis(T, i, j_axis)
                if j_kind[i] == 0:
                    dx = X[0, 3] - R[0, 3]
                    dy = X[1, 3] - R[1, 3]
                    dz = X[2, 3] - R[2, 3]
                    J[0, i] = ay * dz - az * dy
                    J[1, i] = az * dx - ax * dz
                    J[2, i] = ax * dy - ay * dx
                    J[3, i], J[4, i], J[5, i] = ax, ay, az
                else:
                    J[0, i], J[1, i], J[2, i] = ax, ay, az
                    J[3, i], J[4, i], J[5, i] = 0.0, 0.0, 0.0
            # dq = Jᵀ (J Jᵀ + λ² I)⁻¹ e
            for r in range(6):
                for c in range(6):
                    acc = 0.0
                    for i in range(nq):
                        acc += J[r, i] * J[c, i]
                    A[r, c] = acc
                A[r, r] += damping * damping
            y = np.linalg.solve(A, e)
            dq = np.zeros(nq)
            largest = 0.0
            for i in range(nq):
                if moving[i]:
                    acc = 0.0
                    for r in range(6):
                        acc += J[r, i] * y[r]
                    dq[i] = acc
                    largest = max(largest, abs(acc))
            # near a singularity the step blows up: take at most half a jump per iteration
            scale = 1.0 if largest <= 0.5 * max_jump else 0.5 * max_jump / largest
            for i in range(nq):
                q[i] += scale * dq[i]
        info[0] = iterations
        if not converged:
            return k, 1, -1
        for i in range(nq):
            if q[i] < lower[i] - 1e-9 or q[i] > upper[i] + 1e-9:
                return k, 2, i
        for i in range(nq):
            if abs(q[i] - q_prev[i]) > max_jump:
                return k, 3, i
        for i in range(nq):
            out[k, i] = q[i]
    return targets.shape[0], 0, -1


# ---------------------------------------------------------------------- public API


def _positive(name: str, value: float, unit: str) -> float:
    if not isinstance(value, int | float) or not math.isfinite(value) or value <= 0:
        raise InputError(f"{name} must be a positive {unit}, got {value!r}")
    return float(value)


def cartesian_path(
    robot: RobotModel,
    checker: CollisionChecker,
    q_start: np.ndarray,
    X_WF_goal: np.ndarray,
    *,
    frame: str | None = None,
    group: str | None = None,
    step: float = 0.01,
    rotation_step: float = 0.05,
    max_joint_jump: float = 0.2,
    min_fraction: float = 1.0,
    resolution: float = DEFAULT_RESOLUTION,
    position_tolerance: float = 1e-5,
    orientation_tolerance: float = 1e-4,
    max_iterations: int = 30,
    damping: float = 1e-3,
) -> MotionResult:
    """Move ``frame`` from its pose at ``q_start`` to ``X_WF_goal`` (4x4, world) in a straight
    line; see the module docstring.

    ``frame``: a robot frame (default: the end effector's tool frame). ``group``: the joints
    that move (the others are held; default the robot config's ``default_group``). ``step`` (m)
    and ``rotation_step`` (rad) bound the motion of the frame between waypoints.
    ``max_joint_jump`` (rad, or m) bounds any joint's change between waypoints. ``min_fraction``
    in [0, 1]: the result succeeds when at least this fraction of the line is achieved.
    ``resolution`` (m) is the collision-check resolution. ``position_tolerance`` (m) and
    ``orientation_tolerance`` (rad) are how exactly each waypoint puts the frame on the line;
    ``max_iterations`` bounds the solver per waypoint and ``damping`` (dimensionless) is the
    damped-least-squares factor.
    """
    q0 = robot.check_q(q_start, "Cartesian start")
    X_goal = as_pose(X_WF_goal, "Cartesian goal pose")
    frame = frame or robot.end_effector().tool_frame.name
    step = _positive("step", step, "length in metres")
    rotation_step = _positive("rotation_step", rotation_step, "angle in radians")
    max_joint_jump = _positive("max_joint_jump", max_joint_jump, "joint step (rad or m)")
    resolution = _positive("resolution", resolution, "length in metres")
    position_tolerance = _positive("position_tolerance", position_tolerance, "length in metres")
    orientation_tolerance = _positive(
        "orientation_tolerance", orientation_tolerance, "angle in radians"
    )
    if not 0.0 <= min_fraction <= 1.0:
        raise InputError(f"min_fraction must be in [0, 1], got {min_fraction!r}")
    if int(max_iterations) < 1:
        raise InputError(f"max_iterations must be at least 1, got {max_iterations!r}")
    if not math.isfinite(damping) or damping < 0:
        raise InputError(f"damping must be >= 0, got {damping!r}")

    group = robot.default_group if group is None else group
    active = np.zeros(robot.nq, dtype=bool)
    active[robot.group_indices(group)] = True
    for j in robot.fixed_joints:
        active[robot.joint_index(j)] = False
    if not (active & robot.chain_mask(frame)).any():
        raise InputError(f"Cartesian path: no joint of group {group!r} moves frame {frame!r}")

    X_start = frame_pose(robot, q0, frame)
    distance = float(np.linalg.norm(X_goal[:3, 3] - X_start[:3, 3]))
    angle = float(np.linalg.norm(_log3(X_start[:3, :3].T @ X_goal[:3, :3])))
    steps = max(1, math.ceil(distance / step - 1e-9), math.ceil(angle / rotation_step - 1e-9))
    if steps > MAX_STEPS:
        raise InputError(
            f"Cartesian path of {distance:.3f} m and {angle:.3f} rad would need {steps} steps "
            f"of {step} m / {rotation_step} rad (more than {MAX_STEPS}); use a larger step"
        )

    outside = np.flatnonzero((q0 < robot.lower - 1e-9) | (q0 > robot.upper + 1e-9))
    if len(outside):
        name = robot.joint_names[int(outside[0])]
        return MotionResult(
            q0[None, :].copy(),
            0.0,
            MotionStatus.JOINT_LIMIT,
            min_fraction <= 0.0,
            f"start: {checker.limit_violation(q0) or f'joint {name} is outside its limits'}",
            joint=name,
        )
    start_ok = checker.is_valid(q0)
    if not start_ok:
        pair = checker.first_colliding_pair(q0)
        return MotionResult(
            q0[None, :].copy(),
            0.0,
            MotionStatus.INVALID_START,
            min_fraction <= 0.0,
            f"start state in collision: {pair[0]} - {pair[1]}" if pair else "start in collision",
            pair=pair,
            collision_checks=1,
        )
    if distance < 1e-12 and angle < 1e-12:
        return MotionResult(q0[None, :].copy(), 1.0, MotionStatus.SUCCESS, True, "completed")

    s = np.arange(1, steps + 1) / steps
    targets = slerp_poses(X_start, X_goal, s)
    joint, X_JF = robot.frame_in_joint(frame)
    j_parent, j_place, j_axis, j_kind = robot.kernel_arrays
    Q = np.empty((steps, robot.nq))
    info = np.zeros(1)
    reached, code, bad_joint = _track(
        q0, targets, active, j_parent, j_place, j_axis, j_kind, joint, X_JF,
        robot.lower, robot.upper, position_tolerance, orientation_tolerance,
        int(max_iterations), float(damping), max_joint_jump, Q, info,
    )  # fmt: skip

    # Collision-check the steps in order; the first collision ends the path.
    path = np.vstack([q0[None, :], Q[:reached]])
    checks = 1
    for k in range(reached):
        check = checker.check_motion(
            path[k], path[k + 1], resolution=resolution, check_start=False, ordered=True,
            name_pair=True,
        )  # fmt: skip
        checks += check.states_checked
        if not check:
            fraction = k / steps
            pair = check.pair
            where = f"{pair[0]} - {pair[1]}" if pair else "unknown pair"
            return MotionResult(
                path[: k + 1].copy(),
                fraction,
                MotionStatus.COLLISION,
                fraction >= min_fraction,
                f"collision {where} after {fraction * distance:.4f} m of {distance:.4f} m "
                f"({100 * fraction:.0f}%)",
                pair=pair,
                collision_checks=checks,
            )
    fraction = reached / steps
    if code == _OK:
        return MotionResult(
            path, 1.0, MotionStatus.SUCCESS, True, "completed", collision_checks=checks
        )
    name = robot.joint_names[bad_joint] if bad_joint >= 0 else None
    if code == _IK_FAILURE:
        reason = MotionStatus.IK_FAILURE
        message = (
            f"no joint vector puts {frame} on the line after {100 * fraction:.0f}% "
            f"(out of reach or singular)"
        )
    elif code == _JOINT_LIMIT:
        reason = MotionStatus.JOINT_LIMIT
        message = f"joint {name} would leave its limits after {100 * fraction:.0f}%"
    else:
        reason = MotionStatus.JOINT_JUMP
        message = (
            f"joint {name} would jump by more than {max_joint_jump} after {100 * fraction:.0f}%"
        )
    log.debug("Cartesian path stopped: %s", message)
    return MotionResult(
        path, fraction, reason, fraction >= min_fraction, message, joint=name,
        collision_checks=checks,
    )  # fmt: skip


def cartesian_relative(
    robot: RobotModel,
    checker: CollisionChecker,
    q_start: np.ndarray,
    *,
    direction: Sequence[float] | np.ndarray | None = None,
    distance: float | None = None,
    twist: Sequence[float] | np.ndarray | None = None,
    reference: str = "world",
    frame: str | None = None,
    **options,
) -> MotionResult:
    """Move ``frame`` by a displacement, in a straight line (see :func:`cartesian_path`).

    Give either ``direction`` (3, any length but zero) and ``distance`` (m, >= 0), or
    ``twist`` (6,): translation ``v`` (m) and rotation vector ``ω`` (rad, about the frame's
    origin). ``reference`` says in which axes: ``"world"`` or ``"frame"`` (the frame's own
    axes at the start; e.g. ``direction=(0, 0, 1)`` with ``"frame"`` is the tool's approach
    axis). ``options`` go to :func:`cartesian_path`.
    """
    q0 = robot.check_q(q_start, "Cartesian start")
    frame = frame or robot.end_effector().tool_frame.name
    if reference not in ("world", "frame"):
        raise InputError(f"reference must be 'world' or 'frame', got {reference!r}")
    if (twist is None) == (direction is None):
        raise InputError("give either direction and distance, or twist")
    if twist is not None:
        if distance is not None:
            raise InputError("distance goes with direction, not with twist")
        tw = np.asarray(twist, dtype=float).reshape(-1)
        if tw.shape != (6,) or not np.isfinite(tw).all():
            raise InputError(f"twist must be 6 finite numbers (v in m, ω in rad), got {twist!r}")
        v, w = tw[:3], tw[3:]
    else:
        d = np.asarray(direction, dtype=float).reshape(-1)
        if d.shape != (3,) or not np.isfinite(d).all():
            raise InputError(f"direction must be 3 finite numbers, got {direction!r}")
        norm = float(np.linalg.norm(d))
        if norm < 1e-12:
            raise InputError("direction has zero length")
        if distance is None or not math.isfinite(distance) or distance < 0:
            raise InputError(f"distance must be a length >= 0 in metres, got {distance!r}")
        v, w = d / norm * float(distance), np.zeros(3)
    X_start = frame_pose(robot, q0, frame)
    R0 = X_start[:3, :3]
    X_goal = np.eye(4)
    if reference == "world":
        X_goal[:3, 3] = X_start[:3, 3] + v
        X_goal[:3, :3] = _exp3(w) @ R0
    else:
        X_goal[:3, 3] = X_start[:3, 3] + R0 @ v
        X_goal[:3, :3] = R0 @ _exp3(w)
    return cartesian_path(robot, checker, q0, X_goal, frame=frame, **options)


# compiled code above calls fk_kernels' (numba's cache would keep an old copy of it)
jit_cache.refresh(__name__, (fk_kernels,))
