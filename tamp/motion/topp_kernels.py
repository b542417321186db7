"""Time-optimal path parameterisation by reachability analysis, compiled: the timing kernel of
:func:`tamp.motion.timing.time_parameterize`.

A path ``q(s)`` (a spline in its joint-space arc length ``s``) is timed by choosing, at grid
points ``s_0 = 0 < s_1 < ... < s_N``, the squared path speed ``x_i = ṡ²`` and, on each interval,
a constant path acceleration ``u_i = s̈`` (so ``x_{i+1} = x_i + 2 Δ_i u_i``), the fastest such
that at both ends of every interval each joint keeps within its limits:

- velocity: ``|q'_j(s)| ṡ <= v_j``, that is ``x <= (v_j / |q'_j|)²``;
- acceleration: ``|q'_j(s) u + q''_j(s) x| <= a_j`` (toppra's "interpolation" discretisation:
  the constraint of an interval is asked at its start, with ``x_i``, and at its end, with
  ``x_i + 2 Δ_i u_i``).

This is TOPP-RA (Pham and Pham, "A New Approach to Time-Optimal Path Parameterization Based on
Reachability Analysis", IEEE T-RO 2018), the algorithm of the ``toppra`` package: a backward
pass computes each grid point's controllable set (the speeds from which the path can still end
at rest), a forward pass takes the largest acceleration that stays inside the next set. Each
step is a linear programme in two variables ``(x, u)``; here it is solved exactly by eliminating
``u`` (Fourier-Motzkin: every pair of a lower and an upper bound on ``u`` bounds ``x``), which
with ~40 constraints is a few hundred operations. The ``toppra`` package solves the same
programmes in Python and Cython at ~100 µs a grid point (~12 ms for a 100-point grid); this
kernel takes a few µs a point. Written here because no library computes it compiled.

Units: ``s`` in the path's joint-space arc length (rad or m), ``x`` in s-units² per s²,
``u`` in s-units per s²; limits per joint in rad/s and rad/s² (m/s, m/s² for prismatic joints).
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["reachability_profile"]

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}

#: slack on the constraints' right-hand sides (relative): keeps rounding from emptying a set
_EPS = 1e-9


@nb.njit(**_JIT)
def _rows(
    i: int,
    delta: float,
    qs: np.ndarray,
    qss: np.ndarray,
    amax: np.ndarray,
    xv: np.ndarray,
    A: np.ndarray,
    B: np.ndarray,
    C: np.ndarray,
) -> int:
    """The constraints ``A x + B u <= C`` of interval ``i`` (its two ends' accelerations, the
    start's speed bound and ``x >= 0``); returns how many were written."""
    m = 0
    n = qs.shape[1]
    for j in range(n):
        a0, b0 = qss[i, j], qs[i, j]
        a1, b1 = qss[i + 1, j], qs[i + 1, j] + 2.0 * delta * qss[i + 1, j]
        c = amax[j] * (1.0 + _EPS)
        if a0 != 0.0 or b0 != 0.0:
            A[m], B[m], C[m] = a0, b0, c
            A[m + 1], B[m + 1], C[m + 1] = -a0, -b0, c
            m += 2
        if a1 != 0.0 or b1 != 0.0:
            A[m], B[m], C[m] = a1, b1, c
            A[m + 1], B[m + 1], C[m + 1] = -a1, -b1, c
            m += 2
    A[m], B[m], C[m] = 1.0, 0.0, xv[i]
    A[m + 1], B[m + 1], C[m + 1] = -1.0, 0.0, 0.0
    return m + 2


@nb.njit(**_JIT)
def _x_range(
    A: np.ndarray, B: np.ndarray, C: np.ndarray, m: int, x_lo: float, x_hi: float
) -> tuple[float, float]:
    """The range of ``x`` in ``[x_lo, x_hi]`` for which some ``u`` satisfies the ``m`` rows of
    ``A x + B u <= C`` (u eliminated pairwise); ``lo > hi`` when there is none."""
    lo, hi = x_lo, x_hi
    for k in range(m):
        if B[k] == 0.0:  # a bound on x alone
            if A[k] > 0.0:
                hi = min(hi, C[k] / A[k])
            elif A[k] < 0.0:
                lo = max(lo, C[k] / A[k])
            elif C[k] < 0.0:
                return 1.0, 0.0
    for low in range(m):
        if B[low] >= 0.0:
            continue
        # u >= p_l + r_l x
        p_l, r_l = C[low] / B[low], -A[low] / B[low]
        for up in range(m):
            if B[up] <= 0.0:
                continue
            # u <= p_h + r_h x
            p_h, r_h = C[up] / B[up], -A[up] / B[up]
            d = r_l - r_h
            rhs = p_h - p_l
            scale = 1e-12 * (abs(p_h) + abs(p_l) + 1.0)
            if d > 0.0:
                hi = min(hi, rhs / d)
            elif d < 0.0:
                lo = max(lo, rhs / d)
            elif rhs < -scale:
                return 1.0, 0.0
    return lo, hi


@nb.njit(**_JIT)
def _u_range(A: np.ndarray, B: np.ndarray, C: np.ndarray, m: int, x: float) -> tuple[float, float]:
    """The range of ``u`` the ``m`` rows allow at speed ``x``."""
    lo, hi = -np.inf, np.inf
    for k in range(m):
        r = C[k] - A[k] * x
        if B[k] > 0.0:
            hi = min(hi, r / B[k])
        elif B[k] < 0.0:
            lo = max(lo, r / B[k])
    return lo, hi


@nb.njit(**_JIT)
def reachability_profile(
    ss: np.ndarray, qs: np.ndarray, qss: np.ndarray, vmax: np.ndarray, amax: np.ndarray
) -> tuple[np.ndarray, np.ndarray, bool]:
    """The time-optimal rest-to-rest profile on the grid ``ss`` (N+1,) of a path whose first and
    second derivatives there are ``qs``, ``qss`` (N+1, n): the squared path speeds ``x`` (N+1,)
    and the path accelerations ``u`` (N,) of the intervals, and whether a profile exists (False
    when a controllable set is empty: the limits cannot be met on this grid)."""
    N = ss.shape[0] - 1
    n = qs.shape[1]
    x = np.zeros(N + 1)
    u = np.zeros(max(N, 0))
    if N <= 0:
        return x, u, True
    xv = np.empty(N + 1)
    for i in range(N + 1):
        best = np.inf
        for j in range(n):
            d = abs(qs[i, j])
            if d > 0.0:
                best = min(best, (vmax[j] / d) ** 2)
        xv[i] = best
    rows = 4 * n + 4
    A, B, C = np.empty(rows), np.empty(rows), np.empty(rows)
    k_lo, k_hi = np.zeros(N + 1), np.zeros(N + 1)  # controllable sets; the end is at rest
    for i in range(N - 1, -1, -1):
        delta = ss[i + 1] - ss[i]
        m = _rows(i, delta, qs, qss, amax, xv, A, B, C)
        # x + 2 delta u within the next set
        A[m], B[m], C[m] = 1.0, 2.0 * delta, k_hi[i + 1] * (1.0 + _EPS) + _EPS
        A[m + 1], B[m + 1], C[m + 1] = -1.0, -2.0 * delta, -k_lo[i + 1] * (1.0 - _EPS)
        lo, hi = _x_range(A, B, C, m + 2, 0.0, xv[i])
        if lo > hi * (1.0 + 1e-7) + 1e-12:
            return x, u, False
        k_lo[i], k_hi[i] = max(lo, 0.0), max(hi, 0.0)
    if k_lo[0] > 1e-12:  # cannot start at rest
        return x, u, False
    for i in range(N):
        delta = ss[i + 1] - ss[i]
        m = _rows(i, delta, qs, qss, amax, xv, A, B, C)
        A[m], B[m], C[m] = 1.0, 2.0 * delta, k_hi[i + 1]
        A[m + 1], B[m + 1], C[m + 1] = -1.0, -2.0 * delta, -k_lo[i + 1]
        lo, hi = _u_range(A, B, C, m + 2, x[i])
        # the largest acceleration allowed; when rounding leaves the range empty, the upper
        # bound (it keeps the next speed inside the next controllable set)
        step = hi if hi < np.inf else lo
        if not np.isfinite(step):
            return x, u, False
        # the next speed, kept inside its set (rounding), and the acceleration that reaches it
        x[i + 1] = min(max(0.0, x[i] + 2.0 * delta * step), k_hi[i + 1])
        if i == N - 1:
            x[i + 1] = 0.0
        u[i] = (x[i + 1] - x[i]) / (2.0 * delta)
    return x, u, True
