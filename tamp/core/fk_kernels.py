"""Compiled forward kinematics: the world poses of a robot's joint frames and their axes.

One kernel module that the collision kernels (:mod:`tamp.core.collision.kernels`), the IK
kernel (:mod:`tamp.core.kinematics_kernels`), the Cartesian planner and the signed distances
import, so that none of them reaches into another's kernels for it.

The chain comes from :attr:`tamp.core.robot_model.RobotModel.kernel_arrays`: for each joint j
(``q[j]`` moves it), ``j_parent`` (-1 = the world), ``j_place`` (J, 4, 4) the joint's placement
in its parent joint frame, ``j_axis`` (J, 3) its axis in its own frame and ``j_kind`` (0
revolute, 1 prismatic). Units: metres, radians. Checked against pinocchio in
``tests/tamp/core/test_forward_kinematics.py``.
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["joint_poses", "world_axis"]

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
# inlined into its callers (numba passes every array argument as a struct)
_INLINE = {**_JIT, "inline": "always"}


@nb.njit(**_JIT)
def joint_poses(q, j_parent, j_place, j_axis, j_kind, out):
    """World poses (J, 4, 4) of every joint frame at ``q`` into ``out`` (no allocation; every
    element indexed, no row slices, which cost reference counting in numba)."""
    n = j_parent.shape[0]
    for j in range(n):
        # local = j_place[j] @ M(q_j): M is exp(axis * q) for revolute, a translation for prismatic
        x = j_axis[j, 0]
        y = j_axis[j, 1]
        z = j_axis[j, 2]
        if j_kind[j] == 0 and x == 0.0 and y == 0.0 and z == 1.0:
            # about the joint frame's z axis, as most robot descriptions have it: the same
            # values as the general case below, with its zero terms left out
            c = math.cos(q[j])
            s = math.sin(q[j])
            for r in range(3):
                P0, P1 = j_place[j, r, 0], j_place[j, r, 1]
                out[j, r, 0] = P0 * c + P1 * s
                out[j, r, 1] = P1 * c - P0 * s
                out[j, r, 2] = j_place[j, r, 2]
                out[j, r, 3] = j_place[j, r, 3]
        else:
            if j_kind[j] == 0:
                c = math.cos(q[j])
                s = math.sin(q[j])
                C = 1.0 - c
                m00 = c + x * x * C
                m01 = x * y * C - z * s
                m02 = x * z * C + y * s
                m10 = y * x * C + z * s
                m11 = c + y * y * C
                m12 = y * z * C - x * s
                m20 = z * x * C - y * s
                m21 = z * y * C + x * s
                m22 = c + z * z * C
                tx = 0.0
                ty = 0.0
                tz = 0.0
            else:
                m00 = m11 = m22 = 1.0
                m01 = m02 = m10 = m12 = m20 = m21 = 0.0
                tx = x * q[j]
                ty = y * q[j]
                tz = z * q[j]
            for r in range(3):
                # row r of local = P[r] @ [M | t]
                P0, P1, P2 = j_place[j, r, 0], j_place[j, r, 1], j_place[j, r, 2]
                out[j, r, 0] = P0 * m00 + P1 * m10 + P2 * m20
                out[j, r, 1] = P0 * m01 + P1 * m11 + P2 * m21
                out[j, r, 2] = P0 * m02 + P1 * m12 + P2 * m22
                out[j, r, 3] = P0 * tx + P1 * ty + P2 * tz + j_place[j, r, 3]
        p = j_parent[j]
        if p >= 0:  # composed with the parent's world pose
            a00, a01, a02 = out[j, 0, 0], out[j, 0, 1], out[j, 0, 2]
            a10, a11, a12 = out[j, 1, 0], out[j, 1, 1], out[j, 1, 2]
            a20, a21, a22 = out[j, 2, 0], out[j, 2, 1], out[j, 2, 2]
            t0, t1, t2 = out[j, 0, 3], out[j, 1, 3], out[j, 2, 3]
            for r in range(3):
                A0, A1, A2, A3 = out[p, r, 0], out[p, r, 1], out[p, r, 2], out[p, r, 3]
                out[j, r, 0] = A0 * a00 + A1 * a10 + A2 * a20
                out[j, r, 1] = A0 * a01 + A1 * a11 + A2 * a21
                out[j, r, 2] = A0 * a02 + A1 * a12 + A2 * a22
                out[j, r, 3] = A0 * t0 + A1 * t1 + A2 * t2 + A3
        out[j, 3, 0] = 0.0
        out[j, 3, 1] = 0.0
        out[j, 3, 2] = 0.0
        out[j, 3, 3] = 1.0


@nb.njit(**_INLINE)
def world_axis(T, j, j_axis):
    """Joint ``j``'s axis in the world frame at the joint poses ``T`` (a unit vector)."""
    ux, uy, uz = j_axis[j, 0], j_axis[j, 1], j_axis[j, 2]
    return (
        T[j, 0, 0] * ux + T[j, 0, 1] * uy + T[j, 0, 2] * uz,
        T[j, 1, 0] * ux + T[j, 1, 1] * uy + T[j, 1, 2] * uz,
        T[j, 2, 0] * ux + T[j, 2, 1] * uy + T[j, 2, 2] * uz,
    )
