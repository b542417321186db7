"""Compiled inverse-kinematics kernel: damped least squares on our own forward kinematics.

Pinocchio's Python API costs about 10-20 us per IK iteration in call overhead; this kernel runs
an iteration in well under a microsecond, which lets IK use many restarts and still answer in a
fraction of a millisecond. Its forward kinematics (:func:`tamp.core.fk_kernels.joint_poses`)
is checked against pinocchio in the tests.

The solve: the error of frame F is ``e = (p_target - p_WF, log(R_target R_WF^T))`` in world
axes (m, rad); the geometric Jacobian in world axes is ``(z_i x (p_WF - o_i), z_i)`` for a
revolute joint i with world axis z_i and origin o_i, and ``(z_i, 0)`` for a prismatic one. The
step is ``J^T (J J^T + lambda^2 I)^-1 e`` (Levenberg-Marquardt damping that grows when a step
makes things worse), clamped to a maximum norm and to the joint limits.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from tamp.core import fk_kernels, jit_cache
from tamp.core.fk_kernels import joint_poses

_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}


@nb.njit(**_JIT)
def frame_pose(T, joint, X_JF, out):
    """World pose of a frame fixed at ``X_JF`` in joint ``joint`` (-1 = the world)."""
    if joint < 0:
        for r in range(4):
            for c in range(4):
                out[r, c] = X_JF[r, c]
        return
    A = T[joint]
    for r in range(3):
        for c in range(4):
            out[r, c] = A[r, 0] * X_JF[0, c] + A[r, 1] * X_JF[1, c] + A[r, 2] * X_JF[2, c]
        out[r, 3] += A[r, 3]
    out[3, 0] = 0.0
    out[3, 1] = 0.0
    out[3, 2] = 0.0
    out[3, 3] = 1.0


@nb.njit(**_JIT)
def _log3(R, out):
    """Rotation vector (axis * angle, rad) of a rotation matrix."""
    cos_t = 0.5 * (R[0, 0] + R[1, 1] + R[2, 2] - 1.0)
    cos_t = min(1.0, max(-1.0, cos_t))
    theta = math.acos(cos_t)
    wx = R[2, 1] - R[1, 2]
    wy = R[0, 2] - R[2, 0]
    wz = R[1, 0] - R[0, 1]
    if theta < 1e-6:
        out[0], out[1], out[2] = 0.5 * wx, 0.5 * wy, 0.5 * wz
        return
    if math.pi - theta < 1e-4:
        # near pi: the axis magnitudes from the diagonal, the relative signs from the symmetric
        # part, and the overall sign from the (small) skew part, so that exp(log R) == R
        x = math.sqrt(max(0.0, (R[0, 0] + 1.0) / 2.0))
        y = math.sqrt(max(0.0, (R[1, 1] + 1.0) / 2.0))
        z = math.sqrt(max(0.0, (R[2, 2] + 1.0) / 2.0))
        if x >= y and x >= z:
            y = math.copysign(y, R[0, 1] + R[1, 0])
            z = math.copysign(z, R[0, 2] + R[2, 0])
            if wx < 0.0:
                x, y, z = -x, -y, -z
        elif y >= z:
            x = math.copysign(x, R[0, 1] + R[1, 0])
            z = math.copysign(z, R[1, 2] + R[2, 1])
            if wy < 0.0:
                x, y, z = -x, -y, -z
        else:
            x = math.copysign(x, R[0, 2] + R[2, 0])
            y = math.copysign(y, R[1, 2] + R[2, 1])
            if wz < 0.0:
                x, y, z = -x, -y, -z
        n = math.sqrt(x * x + y * y + z * z)
        out[0], out[1], out[2] = theta * x / n, theta * y / n, theta * z / n
        return
    k = theta / (2.0 * math.sin(theta))
    out[0], out[1], out[2] = k * wx, k * wy, k * wz


@nb.njit(**_JIT)
def _error(T, joint, X_JF, target, X, e, weight_rot, R, w):
    """Pose error of the frame (world axes) into ``e``; ``R`` (3, 3) and ``w`` (3,) scratch."""
    frame_pose(T, joint, X_JF, X)
    e[0] = target[0, 3] - X[0, 3]
    e[1] = target[1, 3] - X[1, 3]
    e[2] = target[2, 3] - X[2, 3]
    # R_err = R_target @ R^T
    for r in range(3):
        for c in range(3):
            R[r, c] = target[r, 0] * X[c, 0] + target[r, 1] * X[c, 1] + target[r, 2] * X[c, 2]
    _log3(R, w)
    e[3], e[4], e[5] = w[0] * weight_rot, w[1] * weight_rot, w[2] * weight_rot


@nb.njit(**_JIT)
def _solve_spd6(M, b, L, y):
    """Solve M y = b for a symmetric positive definite 6x6 M by Cholesky (``L`` scratch)."""
    for i in range(6):
        for j in range(i + 1):
            acc = M[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            if i == j:
                L[i, i] = math.sqrt(max(acc, 1e-300))
            else:
                L[i, j] = acc / L[j, j]
    for i in range(6):  # forward: L z = b
        acc = b[i]
        for k in range(i):
            acc -= L[i, k] * y[k]
        y[i] = acc / L[i, i]
    for i in range(5, -1, -1):  # back: L^T y = z
        acc = y[i]
        for k in range(i + 1, 6):
            acc -= L[k, i] * y[k]
        y[i] = acc / L[i, i]


@nb.njit(**_JIT)
def solve_ik_dls(
    q0,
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
    pos_tol,
    rot_tol,
    weight_rot,
    max_iterations,
    max_step,
    out_q,
):
    """Damped least squares from ``q0`` towards ``target`` (world pose of the frame).

    ``chain[j]`` marks joints that move the frame; ``active[j]`` marks joints IK may change.
    ``weight_rot`` scales the orientation error (0 for position only). Writes the last iterate
    into ``out_q`` and returns (iterations, position error m, orientation error rad); the solve
    converged when both errors are within tolerance.
    """
    n = q0.shape[0]
    q = q0.copy()
    T = np.empty((n, 4, 4))
    X = np.empty((4, 4))
    e = np.zeros(6)
    cols = np.empty(n, dtype=np.int64)
    m = 0
    for j in range(n):
        if chain[j] and active[j]:
            cols[m] = j
            m += 1
    Jac = np.zeros((6, m))
    JJt = np.empty((6, 6))
    M = np.empty((6, 6))
    L = np.zeros((6, 6))
    y = np.empty(6)
    dq = np.empty(m)
    Rs = np.empty((3, 3))
    ws = np.empty(3)
    lam = 1e-3
    joint_poses(q, j_parent, j_place, j_axis, j_kind, T)
    _error(T, joint, X_JF, target, X, e, weight_rot, Rs, ws)
    err_p = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
    err_r = math.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2) / weight_rot if weight_rot > 0 else 0.0
    cost = 0.0
    for r in range(6):
        cost += e[r] * e[r]
    it = 0
    q_new = q.copy()
    e_new = np.zeros(6)
    while it < max_iterations:
        if err_p <= pos_tol and err_r <= rot_tol:
            break
        it += 1
        # geometric Jacobian, world axes, of the frame origin
        px, py, pz = X[0, 3], X[1, 3], X[2, 3]
        for c in range(m):
            j = cols[c]
            A = T[j]
            ax, ay, az = j_axis[j, 0], j_axis[j, 1], j_axis[j, 2]
            zx = A[0, 0] * ax + A[0, 1] * ay + A[0, 2] * az
            zy = A[1, 0] * ax + A[1, 1] * ay + A[1, 2] * az
            zz = A[2, 0] * ax + A[2, 1] * ay + A[2, 2] * az
            if j_kind[j] == 0:
                rx, ry, rz = px - A[0, 3], py - A[1, 3], pz - A[2, 3]
                Jac[0, c] = zy * rz - zz * ry
                Jac[1, c] = zz * rx - zx * rz
                Jac[2, c] = zx * ry - zy * rx
                Jac[3, c] = zx * weight_rot
                Jac[4, c] = zy * weight_rot
                Jac[5, c] = zz * weight_rot
            else:
                Jac[0, c] = zx
                Jac[1, c] = zy
                Jac[2, c] = zz
                Jac[3, c] = 0.0
                Jac[4, c] = 0.0
                Jac[5, c] = 0.0
        for r in range(6):
            for c in range(r + 1):
                acc = 0.0
                for k in range(m):
                    acc += Jac[r, k] * Jac[c, k]
                JJt[r, c] = acc
                JJt[c, r] = acc
        improved = False
        for _ in range(8):
            for r in range(6):
                for c in range(6):
                    M[r, c] = JJt[r, c]
                M[r, r] += lam * lam
            _solve_spd6(M, e, L, y)
            norm = 0.0
            for k in range(m):
                acc = 0.0
                for r in range(6):
                    acc += Jac[r, k] * y[r]
                dq[k] = acc
                norm += acc * acc
            norm = math.sqrt(norm)
            if norm > max_step:
                for k in range(m):
                    dq[k] *= max_step / norm
            for j in range(n):
                q_new[j] = q[j]
            for c in range(m):
                j = cols[c]
                v = q[j] + dq[c]
                q_new[j] = min(upper[j], max(lower[j], v))
            joint_poses(q_new, j_parent, j_place, j_axis, j_kind, T)
            _error(T, joint, X_JF, target, X, e_new, weight_rot, Rs, ws)
            new_cost = 0.0
            for r in range(6):
                new_cost += e_new[r] * e_new[r]
            if new_cost < cost:
                improved = True
                lam = max(lam * 0.3, 1e-6)
                break
            lam *= 4.0
            if lam > 1e3:
                break
        if not improved:
            # restore T and X for q, and stop: a local minimum (or a joint limit) holds us
            joint_poses(q, j_parent, j_place, j_axis, j_kind, T)
            _error(T, joint, X_JF, target, X, e, weight_rot, Rs, ws)
            break
        for j in range(n):
            q[j] = q_new[j]
        for r in range(6):
            e[r] = e_new[r]
        cost = new_cost
        err_p = math.sqrt(e[0] ** 2 + e[1] ** 2 + e[2] ** 2)
        err_r = math.sqrt(e[3] ** 2 + e[4] ** 2 + e[5] ** 2) / weight_rot if weight_rot > 0 else 0.0
    for j in range(n):
        out_q[j] = q[j]
    return it, err_p, err_r


@nb.njit(**_JIT)
def solve_ik_restarts(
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
    pos_tol,
    rot_tol,
    weight_rot,
    max_iterations,
    max_step,
    out_q,
    out_info,
):
    """Run :func:`solve_ik_dls` from each row of ``starts`` until one converges.

    Writes the converged (or last) solution into ``out_q`` and (iterations in total, position
    error, orientation error, restart index) into ``out_info``; returns True on convergence.
    """
    total = 0
    q = np.empty(starts.shape[1])
    for k in range(starts.shape[0]):
        it, ep, er = solve_ik_dls(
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
            pos_tol,
            rot_tol,
            weight_rot,
            max_iterations,
            max_step,
            q,
        )
        total += it
        if ep <= pos_tol and er <= rot_tol:
            out_q[:] = q
            out_info[0], out_info[1], out_info[2], out_info[3] = total, ep, er, k
            return True
        if k == 0 or ep < out_info[1]:
            out_q[:] = q
            out_info[1], out_info[2] = ep, er
    out_info[0], out_info[3] = total, starts.shape[0] - 1
    return False


@nb.njit(**_JIT)
def frame_poses_batch(Q, j_parent, j_place, j_axis, j_kind, joint, X_JF, out):
    """World poses (N, 4, 4) into ``out`` of the frame at ``X_JF`` in joint ``joint``, for every
    row of ``Q``."""
    T = np.empty((Q.shape[1], 4, 4))
    for i in range(Q.shape[0]):
        joint_poses(Q[i], j_parent, j_place, j_axis, j_kind, T)
        frame_pose(T, joint, X_JF, out[i])


# compiled code above calls fk_kernels' (numba's cache would keep an old copy of it)
jit_cache.refresh(__name__, (fk_kernels,))
