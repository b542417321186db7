"""Kinematics: forward kinematics of any frame, frame Jacobians, and inverse kinematics.

Forward kinematics and Jacobians go through pinocchio. IK runs damped least squares in a
compiled kernel (:mod:`tamp.core.kinematics_kernels`) from the seed and then from random
restarts, and returns up to ``max_solutions`` distinct solutions (at least ``min_distance``
apart in joint space), within the joint limits, optionally collision-free.

Frames: ``X_WF`` is frame F in the world (the robot's root). Jacobians map joint velocities to
the frame's spatial velocity ``(v, omega)``; ``reference`` says in which axes: ``"world"``
(pinocchio's WORLD: velocity of the point at the world origin), ``"local"`` (the frame's own
axes) or ``"world_aligned"`` (the frame's origin, world axes; the default).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from tamp.core import kinematics_kernels as kk
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene
from tamp.core.seeds import as_generator
from tamp.core.state import RobotState
from tamp.core.transforms import as_pose, invert
from tamp.errors import InputError

__all__ = [
    "IKResult",
    "IKSolution",
    "attach_object",
    "frame_jacobian",
    "frame_pose",
    "frame_poses_batch",
    "solve_ik",
]

_local = threading.local()


def _data(robot: RobotModel):
    """A pinocchio Data for this thread and robot (Data is scratch, Model is shared)."""
    cache = getattr(_local, "data", None)
    if cache is None:
        cache = _local.data = {}
    data = cache.get(id(robot))
    if data is None or data[0] is not robot:
        data = cache[id(robot)] = (robot, robot.model.createData())
    return data[1]


def frame_pose(robot: RobotModel, q: np.ndarray, frame: str) -> np.ndarray:
    """World pose ``X_WF`` (4x4) of ``frame`` (a link, joint or tool frame) at ``q``."""
    import pinocchio as pin

    q = robot.check_q(q)
    frame_id = robot.frame_id(frame)
    data = _data(robot)
    pin.forwardKinematics(robot.model, data, q)
    return np.array(pin.updateFramePlacement(robot.model, data, frame_id).homogeneous)


def frame_poses_batch(robot: RobotModel, Q: np.ndarray, frame: str) -> np.ndarray:
    """World poses (N, 4, 4) of ``frame`` for every row of ``Q`` (N, nq), compiled."""
    Q = robot.check_batch(Q)
    joint, X_JF = robot.frame_in_joint(frame)
    j_parent, j_place, j_axis, j_kind = robot.kernel_arrays
    return _frame_poses_batch(Q, j_parent, j_place, j_axis, j_kind, joint, X_JF)


def _frame_poses_batch(Q, j_parent, j_place, j_axis, j_kind, joint, X_JF):
    out = np.empty((len(Q), 4, 4))
    kk.frame_poses_batch(Q, j_parent, j_place, j_axis, j_kind, joint, X_JF, out)
    return out


_REFERENCES = {"world": "WORLD", "local": "LOCAL", "world_aligned": "LOCAL_WORLD_ALIGNED"}


def frame_jacobian(
    robot: RobotModel, q: np.ndarray, frame: str, reference: str = "world_aligned"
) -> np.ndarray:
    """(6, nq) Jacobian of ``frame`` at ``q``: rows (v, omega), in ``reference`` axes."""
    import pinocchio as pin

    q = robot.check_q(q)
    if reference not in _REFERENCES:
        raise InputError(
            f"unknown Jacobian reference {reference!r}; expected one of {', '.join(_REFERENCES)}"
        )
    frame_id = robot.frame_id(frame)
    data = _data(robot)
    ref = getattr(pin.ReferenceFrame, _REFERENCES[reference])
    return np.array(pin.computeFrameJacobian(robot.model, data, q, frame_id, ref))


@dataclass(frozen=True)
class IKSolution:
    """One IK solution: the full joint vector and its errors (m, rad)."""

    q: np.ndarray
    position_error: float
    orientation_error: float


@dataclass(frozen=True)
class IKResult:
    """IK outcome: the solutions found (best first: the seed's, then in order found), the
    number of attempts and iterations, and when none was found, the reason. Truthy when at
    least one solution was found."""

    solutions: tuple[IKSolution, ...]
    attempts: int
    iterations: int
    reason: str = ""
    best_position_error: float = math.inf
    best_orientation_error: float = math.inf

    def __bool__(self) -> bool:
        return bool(self.solutions)

    @property
    def q(self) -> np.ndarray:
        """The first solution's joint vector; raises InfeasibleError when there is none."""
        if not self.solutions:
            from tamp.errors import InfeasibleError

            raise InfeasibleError(f"IK found no solution: {self.reason}")
        return self.solutions[0].q


def _is_number(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float | np.number)


def solve_ik(
    robot: RobotModel,
    frame: str,
    X_WF: np.ndarray,
    *,
    group: str | Sequence[str] | None = None,
    q_seed: np.ndarray | None = None,
    rng: np.random.Generator | int | None = 0,
    position_tolerance: float = 1e-4,
    orientation_tolerance: float = 1e-3,
    position_only: bool = False,
    max_solutions: int = 1,
    min_distance: float = 0.1,
    max_attempts: int = 60,
    max_iterations: int = 60,
    checker=None,
    time_limit: float | None = None,
) -> IKResult:
    """Joint vectors that put ``frame`` at the world pose ``X_WF``.

    Only the joints of ``group`` (a group name or a list of joint names; default the robot
    config's ``default_group``) move; the others keep their values from ``q_seed`` (the neutral
    configuration by default). Tolerances are in metres and radians; ``position_only`` ignores
    orientation. The first attempt starts from ``q_seed``, later ones from uniform random joint
    vectors drawn from ``rng`` (a Generator or a seed: the same seed gives the same answer).
    Solutions closer than ``min_distance`` (rad, Euclidean over the group's joints) to an
    earlier one are skipped. With ``checker`` (a :class:`~tamp.core.collision.CollisionChecker`),
    solutions in collision are skipped.
    Stops after ``max_solutions``, ``max_attempts`` or ``time_limit`` seconds.

    An unreachable pose is not an error: the result is empty and says why.
    """
    target = as_pose(X_WF, "IK target pose")
    for name, value in (
        ("position_tolerance", position_tolerance),
        ("orientation_tolerance", orientation_tolerance),
    ):
        if not _is_number(value) or not math.isfinite(value) or value <= 0:
            raise InputError(f"IK {name} must be a positive number, got {value!r}")
    if not _is_number(min_distance) or not math.isfinite(min_distance) or min_distance < 0:
        raise InputError(f"IK min_distance must be a number >= 0 (rad), got {min_distance!r}")
    if time_limit is not None and (
        not _is_number(time_limit) or not math.isfinite(time_limit) or time_limit <= 0
    ):
        raise InputError(f"IK time_limit must be positive seconds or None, got {time_limit!r}")
    for name, value in (
        ("max_solutions", max_solutions),
        ("max_attempts", max_attempts),
        ("max_iterations", max_iterations),
    ):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
            raise InputError(f"IK {name} must be an integer >= 1, got {value!r}")
    if group is None:
        group = robot.default_group
    if isinstance(group, str):
        active_idx = robot.group_indices(group)
    else:
        active_idx = np.array([robot.joint_index(j) for j in group], dtype=np.intp)
    generator = as_generator(rng)
    base = robot.neutral() if q_seed is None else robot.check_q(q_seed, "IK seed")
    joint, X_JF = robot.frame_in_joint(frame)
    chain = robot.chain_mask(frame)
    active = np.zeros(robot.nq, dtype=bool)
    active[active_idx] = True
    for j in robot.fixed_joints:
        active[robot.joint_index(j)] = False
    if not (chain & active).any():
        raise InputError(f"IK: no joint of the group moves frame {frame!r}")
    j_parent, j_place, j_axis, j_kind = robot.kernel_arrays
    lower, upper = robot.lower, robot.upper
    weight_rot = 0.0 if position_only else 1.0
    rot_tol = math.inf if position_only else orientation_tolerance
    deadline = None if time_limit is None else time.perf_counter() + time_limit

    moving = np.flatnonzero(chain & active)
    starts = np.tile(base, (max_attempts, 1))
    starts[0, moving] = np.clip(base[moving], lower[moving], upper[moving])
    if q_seed is None:  # the neutral vector is often singular (a straight arm): start mid-range
        starts[0, moving] = 0.5 * (lower[moving] + upper[moving])
    starts[1:, moving] = generator.uniform(
        lower[moving], upper[moving], size=(max_attempts - 1, len(moving))
    )

    solutions: list[IKSolution] = []
    iterations = 0
    best_p, best_r = math.inf, math.inf
    q_out = np.empty(robot.nq)
    info = np.zeros(4)
    attempts = 0
    simple = max_solutions == 1 and checker is None and deadline is None
    if simple:
        ok = kk.solve_ik_restarts(
            starts,
            j_parent,
            j_place,
            j_axis,
            j_kind,
            chain,
            active,
            lower,
            upper,
            joint,
            X_JF,
            target,
            position_tolerance,
            rot_tol,
            weight_rot,
            max_iterations,
            0.5,
            q_out,
            info,
        )
        attempts = int(info[3]) + 1
        iterations = int(info[0])
        best_p, best_r = float(info[1]), float(info[2])
        if ok:
            return IKResult(
                (IKSolution(q_out.copy(), best_p, best_r),),
                attempts,
                iterations,
                "",
                best_p,
                best_r,
            )
    else:
        rejected_collision = 0
        for k in range(max_attempts):
            if deadline is not None and time.perf_counter() > deadline and k > 0:
                break
            attempts += 1
            it, ep, er = kk.solve_ik_dls(
                starts[k],
                j_parent,
                j_place,
                j_axis,
                j_kind,
                chain,
                active,
                lower,
                upper,
                joint,
                X_JF,
                target,
                position_tolerance,
                rot_tol,
                weight_rot,
                max_iterations,
                0.5,
                q_out,
            )
            iterations += int(it)
            best_p, best_r = min(best_p, ep), min(best_r, er if not position_only else 0.0)
            if ep > position_tolerance or er > rot_tol:
                continue
            q = q_out.copy()
            if any(np.linalg.norm((q - s.q)[active_idx]) < min_distance for s in solutions):
                continue
            if checker is not None and not checker.is_valid(q):
                rejected_collision += 1
                continue
            solutions.append(IKSolution(q, float(ep), float(er)))
            if len(solutions) >= max_solutions:
                break
        if solutions:
            return IKResult(tuple(solutions), attempts, iterations, "", best_p, best_r)
        if rejected_collision:
            return IKResult(
                (),
                attempts,
                iterations,
                f"all {rejected_collision} IK solution(s) found were in collision",
                best_p,
                best_r,
            )
    return IKResult(
        (),
        attempts,
        iterations,
        f"no joint vector within tolerance after {attempts} attempt(s) "
        f"(best position error {best_p:.4g} m, orientation error {best_r:.4g} rad): "
        "the pose may be out of reach",
        best_p,
        best_r,
    )


def attach_object(
    robot: RobotModel,
    state: RobotState,
    name: str,
    link: str,
    touch_links: Sequence[str] | None = None,
) -> Scene:
    """A new scene in which world object ``name`` hangs from ``link`` where it is now.

    ``X_LO = inv(X_WL(q)) @ X_WO``. ``touch_links`` default to the links of the end effector
    whose parent link is ``link`` (so a held object may touch the fingers).
    """
    robot.check_link(link, where="attach")
    obj = state.scene.object(name)
    X_WL = frame_pose(robot, state.q, link)
    if touch_links is None:
        touch_links = []
        for ee in robot.end_effectors.values():
            if ee.parent_link == link or link in ee.links:
                touch_links.extend(ee.links)
    return state.scene.attached_to(name, link, invert(X_WL) @ obj.X_WO, touch_links)
