"""Rigid transforms as 4x4 homogeneous matrices, and rotations in the project's conventions.

Conventions (also in ``docs/conventions.md``):

- A pose ``X_AB`` is a 4x4 ``numpy`` array: the pose of frame B expressed in frame A, so that
  ``p_A = X_AB @ p_B`` for homogeneous points, and ``X_AC = X_AB @ X_BC``.
- Quaternions are ``wxyz`` everywhere inside the project. Other orders (pybullet's, ROS's
  ``xyzw``) are converted only with :func:`quat_xyzw_to_wxyz` / :func:`quat_wxyz_to_xyzw`, and
  variables that hold them say so in their name (``quat_xyzw``).
- Roll-pitch-yaw ``rpy`` is fixed-axis XYZ as in URDF: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
- Units: metres and radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from tamp.errors import InputError

_isfinite = math.isfinite

__all__ = [
    "as_pose",
    "compose",
    "identity",
    "invert",
    "make_pose",
    "pose_from_xyz_rpy",
    "pose_to_xyz_wxyz",
    "quat_wxyz_from_rotation",
    "quat_wxyz_to_xyzw",
    "quat_xyzw_to_wxyz",
    "rotation_about",
    "rotation_from_quat_wxyz",
    "rotation_from_rpy",
    "rotation_to_rpy",
    "rotations_about",
    "translation",
]


def identity() -> np.ndarray:
    """The identity pose."""
    return np.eye(4)


def _vector(values: Sequence[float] | np.ndarray, length: int, what: str) -> np.ndarray:
    try:
        array = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected {length} numbers, got {values!r:.80}") from None
    if array.shape != (length,):
        raise InputError(f"{what}: expected {length} numbers, got {np.shape(values)}")
    if not np.isfinite(array).all():
        raise InputError(f"{what}: values must be finite, got {array.tolist()}")
    return array


def _normalised(array: np.ndarray) -> tuple[np.ndarray, float]:
    """``array`` (finite) scaled to unit length, and its length (``inf`` when that overflows).

    The array is divided by its largest magnitude first, so that the norm of a huge vector
    (1e300, 1e300, 0, 0) does not overflow to inf (and the unit vector become zero), nor that
    of a tiny one underflow to 0. A zero array comes back as it is, with length 0.
    """
    largest = float(np.abs(array).max())
    if largest == 0.0:
        return array.copy(), 0.0
    scaled = array / largest
    length = float(np.linalg.norm(scaled))  # between 1 and sqrt(len(array))
    return scaled / length, largest * length  # Python floats: an overflow gives inf, silently


def rotation_from_quat_wxyz(quat_wxyz: Sequence[float] | np.ndarray) -> np.ndarray:
    """3x3 rotation matrix of a quaternion ``(w, x, y, z)`` of any non-zero length (it is
    normalised); InputError for a zero (norm below 1e-9) or non-finite quaternion."""
    q = _vector(quat_wxyz, 4, "quaternion (w, x, y, z)")
    unit, norm = _normalised(q)
    if norm < 1e-9:
        raise InputError("quaternion (w, x, y, z): zero quaternion is not a rotation")
    w, x, y, z = unit
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_wxyz_from_rotation(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(w, x, y, z)`` with ``w >= 0`` of a 3x3 rotation matrix."""
    R = np.asarray(R, dtype=float)
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace > 0.0:
        s = math.sqrt(trace + 1.0) * 2.0
        q = np.array(
            [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
        )
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2.0
        q = np.array(
            [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
        )
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2.0
        q = np.array(
            [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
        )
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2.0
        q = np.array(
            [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
        )
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def quat_xyzw_to_wxyz(quat_xyzw: Sequence[float]) -> np.ndarray:
    """Reorder a quaternion from ``(x, y, z, w)`` (pybullet, ROS) to ``(w, x, y, z)``."""
    q = _vector(quat_xyzw, 4, "quaternion (x, y, z, w)")
    return np.array([q[3], q[0], q[1], q[2]])


def quat_wxyz_to_xyzw(quat_wxyz: Sequence[float]) -> np.ndarray:
    """Reorder a quaternion from ``(w, x, y, z)`` to ``(x, y, z, w)`` (pybullet, ROS)."""
    q = _vector(quat_wxyz, 4, "quaternion (w, x, y, z)")
    return np.array([q[1], q[2], q[3], q[0]])


def rotation_from_rpy(rpy: Sequence[float]) -> np.ndarray:
    """3x3 rotation of URDF roll-pitch-yaw: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    roll, pitch, yaw = _vector(rpy, 3, "rpy")
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def rotation_to_rpy(R: np.ndarray) -> np.ndarray:
    """URDF roll-pitch-yaw of a rotation matrix (pitch in [-pi/2, pi/2])."""
    R = np.asarray(R, dtype=float)
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:  # gimbal lock: put all the rotation into yaw
        return np.array([0.0, pitch, math.atan2(-R[0, 1], R[1, 1])])
    return np.array([math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])])


def rotation_about(axis: Sequence[float], angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` (rad) about ``axis`` (any non-zero length), Rodrigues."""
    a = _vector(axis, 3, "axis")
    unit, norm = _normalised(a)
    if norm < 1e-12:
        raise InputError("axis: a rotation axis must have non-zero length")
    x, y, z = unit
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def rotations_about(axis: Sequence[float], angles: Sequence[float] | np.ndarray) -> np.ndarray:
    """(K, 3, 3) rotations by each of ``angles`` (K,) (rad) about one ``axis`` (any non-zero
    length): :func:`rotation_about` for every angle at once."""
    a = _vector(axis, 3, "axis")
    unit, norm = _normalised(a)
    if norm < 1e-12:
        raise InputError("axis: a rotation axis must have non-zero length")
    angles = np.asarray(angles, dtype=float).reshape(-1)
    x, y, z = unit
    c, s = np.cos(angles), np.sin(angles)
    C = 1.0 - c
    R = np.empty((len(angles), 3, 3))
    R[:, 0, 0] = c + x * x * C
    R[:, 0, 1] = x * y * C - z * s
    R[:, 0, 2] = x * z * C + y * s
    R[:, 1, 0] = y * x * C + z * s
    R[:, 1, 1] = c + y * y * C
    R[:, 1, 2] = y * z * C - x * s
    R[:, 2, 0] = z * x * C - y * s
    R[:, 2, 1] = z * y * C + x * s
    R[:, 2, 2] = c + z * z * C
    return R


def make_pose(
    xyz: Sequence[float] = (0.0, 0.0, 0.0),
    quat_wxyz: Sequence[float] | None = None,
    *,
    R: np.ndarray | None = None,
) -> np.ndarray:
    """Pose from a position (m) and a rotation given as a ``wxyz`` quaternion or a matrix."""
    X = np.eye(4)
    X[:3, 3] = _vector(xyz, 3, "position")
    if quat_wxyz is not None and R is not None:
        raise InputError("give a quaternion or a rotation matrix, not both")
    if quat_wxyz is not None:
        X[:3, :3] = rotation_from_quat_wxyz(quat_wxyz)
    elif R is not None:
        X[:3, :3] = np.asarray(R, dtype=float)
    return X


def pose_from_xyz_rpy(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    """Pose from a position (m) and URDF roll-pitch-yaw (rad)."""
    return make_pose(xyz, R=rotation_from_rpy(rpy))


def translation(xyz: Sequence[float]) -> np.ndarray:
    """Pure translation pose."""
    return make_pose(xyz)


def pose_to_xyz_wxyz(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split a pose into its position (m) and ``wxyz`` quaternion."""
    X = np.asarray(X, dtype=float)
    return X[:3, 3].copy(), quat_wxyz_from_rotation(X[:3, :3])


def invert(X: np.ndarray) -> np.ndarray:
    """Inverse of a rigid pose: ``invert(X_AB) == X_BA``."""
    X = np.asarray(X, dtype=float)
    out = np.eye(4)
    R_T = X[:3, :3].T
    out[:3, :3] = R_T
    out[:3, 3] = -R_T @ X[:3, 3]
    return out


def compose(*poses: np.ndarray) -> np.ndarray:
    """Product of poses, left to right: ``compose(X_AB, X_BC) == X_AC``."""
    out = np.eye(4)
    for X in poses:
        out = out @ np.asarray(X, dtype=float)
    return out


def as_pose(value: np.ndarray | Sequence[Sequence[float]], what: str = "pose") -> np.ndarray:
    """Validate a 4x4 rigid pose (finite, orthonormal rotation, last row 0 0 0 1); returns a copy.

    Raises InputError naming ``what`` for anything else.
    """
    try:
        X = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what}: expected a 4x4 array of numbers, got {value!r:.80}") from None
    if X.shape != (4, 4):
        raise InputError(f"{what}: expected a 4x4 pose, got shape {X.shape}")
    # (on the 16 numbers as Python floats: a fifth of the time of the same tests in numpy,
    # and poses are validated wherever one enters a goal)
    r0, r1, r2, last = X.tolist()
    if not all(map(_isfinite, r0 + r1 + r2 + last)):
        raise InputError(f"{what}: pose has non-finite entries")
    a, b, c, _ = r0
    d, e, f, _ = r1
    g, h, i, _ = r2
    gram = (  # R R^T - I, entry by entry (symmetric: six of them)
        a * a + b * b + c * c - 1.0,
        d * d + e * e + f * f - 1.0,
        g * g + h * h + i * i - 1.0,
        a * d + b * e + c * f,
        a * g + b * h + c * i,
        d * g + e * h + f * i,
    )
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if max(map(abs, gram)) > 1e-6 or det < 0:
        raise InputError(f"{what}: the rotation part is not a rotation matrix")
    if max(abs(last[0]), abs(last[1]), abs(last[2]), abs(last[3] - 1.0)) > 1e-12:
        raise InputError(f"{what}: the last row of a pose must be 0 0 0 1")
    return X
