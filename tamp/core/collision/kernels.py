"""Compiled kernels of the fast collision filter: sphere tests, and motion checks by
conservative advancement (forward kinematics: :mod:`tamp.core.fk_kernels`).

A joint vector is classified as

- ``FREE`` (0): every checked pair is separated by the outer spheres, so the exact geometry is
  separated too;
- ``COLLIDING`` (1): some inner sphere of a body touches an obstacle or another body's inner
  sphere, so the exact geometry collides too;
- ``UNDECIDED`` (2): some pairs could not be told apart by spheres; those pairs are flagged for
  the exact (coal) check.

Outer spheres come in two levels: coarse spheres, each covering one convex piece of a body, and
fine spheres that cover the same piece more tightly. A coarse sphere that touches something is
replaced by its fine spheres before a pair is called undecided.

For a free state the kernels also bound how long the robot stays free along a motion: with
``rates[p]`` the most the distance of pair p can shrink over the whole motion (m; the body's
travel against an obstacle, the two bodies' travel relative to each other for a self pair), a
pair whose spheres are ``g`` apart stays apart for a fraction ``g / rate`` of the motion. That
is conservative advancement, and :func:`check_motion_ca` uses it to skip states.

Against a world obstacle the kernels bound a body's travel more tightly from the state itself
(derived here; the textbook bound is the one above): with the joint velocities ``dq = q1 - q0``
(per unit of the motion's fraction), the body's angular velocity ``w`` and the velocity ``v``
of its bounding-sphere centre at the state (the Jacobian times ``dq``, summed along the
chain), no point of it moves faster than ``V = |v| + |w| r`` there (r: the sphere's radius),
and its speed changes at most at a rate ``C`` over the whole motion (:func:`body_accelerations`).
Within ``s`` of the state it then moves at most ``s V + s^2 C / 2``, so a gap ``g`` lasts at
least ``g / (V + g C / (2 V))`` (the root of ``s V + s^2 C / 2 = g``, bounded below without a
square root), and the kernels take the larger of that and ``g / rate``. It counts the joints'
directions, which the sum over joints of ``|dq_i|`` times a lever arm does not: on the
MotionBenchMaker planners' motions it checks 30 % fewer states for the same verdicts.

The data layout (contiguous arrays built by :func:`tamp.core.collision.compile_world`, packed
by :func:`pack` and read by the kernels as a :class:`FilterModel`, field by name):

- joints ``J``: ``j_parent`` (-1 = the world), ``j_place`` (J, 4, 4) joint placement in its
  parent joint frame, ``j_axis`` (J, 3) axis in the joint frame, ``j_kind`` (0 revolute,
  1 prismatic). Joint ``j`` takes ``q[j]``.
- bodies ``B`` (robot link hulls and attached objects): ``b_joint`` (-1 = fixed in the world),
  ``b_bound`` (B, 4) bounding sphere (centre in the joint frame, radius), coarse outer spheres
  ``outer[b_outer[b]:b_outer[b+1]]``, the fine spheres of coarse sphere k
  ``fine[o_child[k]:o_child[k+1]]``, inner spheres ``inner[b_inner[b]:b_inner[b+1]]``; sphere
  rows are (x, y, z, r) in the joint frame.
- obstacles ``O``: ``o_kind`` (0 box, 1 cylinder, 2 sphere, 3 convex), ``o_X_OW`` (O, 4, 4)
  world-to-object transforms, ``o_param`` (box half extents; cylinder radius and half length;
  sphere radius), ``o_bound`` (O, 4) world bounding sphere, convex facet planes
  ``planes[o_planes[o]:o_planes[o+1]]`` as (nx, ny, nz, d) with n.x + d <= 0 inside, in the
  object frame.
- pairs ``P``: ``p_a`` (a body), ``p_b`` (an obstacle when ``p_kind`` is 0, a body when 1).

Units: metres, radians. ``padding`` (m) is the distance every checked pair must keep (coal's
security margin).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from tamp.core import fk_kernels as fk
from tamp.core import jit_cache
from tamp.core.collision import gjk_kernels as gk
from tamp.core.fk_kernels import joint_poses, world_axis

__all__ = [
    "COLLIDING",
    "CTRL_CHECKED",
    "CTRL_PROVEN",
    "CTRL_SIZE",
    "FREE",
    "MOTION_BAD_INPUT",
    "MOTION_BEYOND_LEVERS",
    "MOTION_COLLIDING",
    "MOTION_FREE",
    "MOTION_NEED_EXACT",
    "MOTION_SCRATCH_SHORT",
    "MOTION_UNDECIDABLE",
    "UNDECIDED",
    "ExactModel",
    "FilterModel",
    "MotionWork",
    "Scratch",
    "body_speed_bounds",
    "classify_batch",
    "evaluate_state",
    "exact_pair_lower",
    "joint_poses",
    "make_scratch",
    "motion_begin",
    "motion_compiled",
    "motion_record",
    "motion_work",
    "pack",
    "pack_exact",
    "pair_travel",
    "unpack_exact",
    "unpack_model",
    "world_axis",
]

FREE = 0
COLLIDING = 1
UNDECIDED = 2

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
# small helpers are inlined into their callers (numba passes every array argument as a struct)
_INLINE = {**_JIT, "inline": "always"}
# Compiled without numba's reference counting (NRT): for a function that allocates nothing and
# keeps no array beyond its call. Numba refuses to compile an allocation there, and the setting
# carries over to every function it calls (compiled anew for that context), so those must not
# allocate either (gjk_kernels.gjk_lower_bound takes its scratch for that reason). Unpacking the
# 21-array model tuple in evaluate_state took an atomic reference count per array, in and out,
# for every state: without it, motion checks took 25-34 % less time (the same verdicts and
# states, measured on MotionBenchMaker's motions).
_NO_REFCOUNT = {**_JIT, "_nrt": False}
# The hot loops index with unsigned integers (``np.uint64(k)``) where an index comes from an
# array or a range that does not start at 0: numba wraps a signed index that could be negative
# around (a compare, a mask and an add for every access). On four MotionBenchMaker sets
# (cage, bookshelf_thin, table_under_pick, box: 400 plans with their shortening, callgrind)
# 7.7 % fewer instructions with GJK's support search (gjk_kernels), the same plans. An index
# converted so must be a valid one (>= 0): the model's are by construction. (Arithmetic on an
# unsigned index turns it into a float in numba: the loops keep the signed one for that.)

_INT_FIELDS = (
    "j_parent",
    "j_kind",
    "b_joint",
    "b_outer",
    "b_inner",
    "o_child",
    "o_kind",
    "o_planes",
    "p_a",
    "p_b",
    "p_kind",
)
_FLOAT_FIELDS = (
    "j_place",
    "j_axis",
    "b_bound",
    "outer",
    "fine",
    "inner",
    "o_X_OW",
    "o_param",
    "o_bound",
    "planes",
)


#: The sphere filter's model as the kernels read it (:func:`unpack_model`): the arrays of the
#: module docstring, by name. A named tuple: numba lays it out as a plain tuple (no cost), and a
#: field is read by name (``model.p_a``), not by its place.
FilterModel = namedtuple(
    "FilterModel",
    (
        "j_parent", "j_place", "j_axis", "j_kind", "b_joint", "b_bound", "b_outer", "outer",
        "o_child", "fine", "b_inner", "inner", "o_kind", "o_X_OW", "o_param", "o_bound",
        "o_planes", "planes", "p_a", "p_b", "p_kind",
    ),
)  # fmt: skip

#: The exact shapes for the compiled GJK as the kernels read them (:func:`unpack_exact`; the
#: fields as :func:`pack_exact` describes them).
ExactModel = namedtuple(
    "ExactModel",
    (
        "b_gkind", "b_gvert", "gverts", "b_gpose", "b_gparam", "o_gkind", "o_gvert", "overts",
        "o_gpose", "o_gparam", "gadj_start", "gadj", "oadj_start", "oadj",
    ),
)  # fmt: skip

#: The scratch space of the state and motion kernels (:func:`make_scratch`), by name: joint poses
#: ``T`` (J, 4, 4); world centres of the coarse, fine and inner spheres and of the bodies' bounding
#: spheres (``*_w``, (N, 3)); per body, which of its centres are known (``level``: bit 1 the coarse,
#: bit 2 the inner); per pair, its clearance fraction this state (``t_pair``) and whether it was
#: refined; the stamp of each coarse sphere's fine centres (``fine_at``); the GJK's float and bool
#: scratch (``gfs``, ``gbs``); the candidates of pass 2 (``top_t``, ``top_p``); the pair cache of
#: one motion (``cache_t``, ``cache_tau``, ``cache_ok``); a state ``q`` (J,); the joint twists (J,
#: 6) and body speeds (B, 3); :func:`motion_rates`' ``axes`` (J, 4), ``contrib`` (B, J), ``body``
#: (B,) and ``mark`` (J,); and the pairs' distance bounds (m) at the last state evaluated (``gap``,
#: (P,): what a motion check is seeded with, see :func:`motion_compiled`).
Scratch = namedtuple(
    "Scratch",
    (
        "T", "outer_w", "fine_w", "inner_w", "bound_w", "level", "t_pair", "refined", "fine_at",
        "gfs", "gbs", "top_t", "top_p", "cache_t", "cache_tau", "cache_ok", "q", "twists",
        "speed", "axes", "contrib", "body", "mark", "gap",
    ),
)  # fmt: skip


def _concat(
    arrays: dict, header: list[int], int_fields, float_fields, float_lead: list[float]
) -> tuple[np.ndarray, np.ndarray]:
    """One contiguous float64 array (``float_lead``, then ``float_fields`` flattened) and one
    int64 array (``header``, then ``int_fields`` flattened)."""
    ints = np.concatenate(
        [np.asarray(header, dtype=np.int64)]
        + [np.asarray(arrays[k], dtype=np.int64).reshape(-1) for k in int_fields]
    )
    floats = np.concatenate(
        [np.asarray(float_lead, dtype=np.float64)]
        + [np.asarray(arrays[k], dtype=np.float64).reshape(-1) for k in float_fields]
    )
    return np.ascontiguousarray(floats), np.ascontiguousarray(ints)


def pack(arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    """Pack the filter arrays (keys as in the module docstring) into one float64 and one int64
    array, so that a kernel call passes 2 arrays instead of 21 (numba's per-argument dispatch
    cost dominated single-state checks)."""
    header = [
        len(arrays["j_parent"]),
        len(arrays["b_joint"]),
        len(arrays["outer"]),
        len(arrays["fine"]),
        len(arrays["inner"]),
        len(arrays["o_kind"]),
        len(arrays["planes"]),
        len(arrays["p_a"]),
    ]
    return _concat(arrays, header, _INT_FIELDS, _FLOAT_FIELDS, [])


@nb.njit(**_JIT)
def unpack_model(F, I):
    """The :class:`FilterModel` of the packed arrays ``F``, ``I`` (:func:`pack`): views, no
    copy. For compiled callers that hold the model across many checks (the planners)."""
    J, B, S, Sf, Si, O, Pl, P = I[0], I[1], I[2], I[3], I[4], I[5], I[6], I[7]
    k = 8
    j_parent = I[k : k + J]
    k += J
    j_kind = I[k : k + J]
    k += J
    b_joint = I[k : k + B]
    k += B
    b_outer = I[k : k + B + 1]
    k += B + 1
    b_inner = I[k : k + B + 1]
    k += B + 1
    o_child = I[k : k + S + 1]
    k += S + 1
    o_kind = I[k : k + O]
    k += O
    o_planes = I[k : k + O + 1]
    k += O + 1
    p_a = I[k : k + P]
    k += P
    p_b = I[k : k + P]
    k += P
    p_kind = I[k : k + P]
    f = 0
    j_place = F[f : f + 16 * J].reshape((J, 4, 4))
    f += 16 * J
    j_axis = F[f : f + 3 * J].reshape((J, 3))
    f += 3 * J
    b_bound = F[f : f + 4 * B].reshape((B, 4))
    f += 4 * B
    outer = F[f : f + 4 * S].reshape((S, 4))
    f += 4 * S
    fine = F[f : f + 4 * Sf].reshape((Sf, 4))
    f += 4 * Sf
    inner = F[f : f + 4 * Si].reshape((Si, 4))
    f += 4 * Si
    o_X_OW = F[f : f + 16 * O].reshape((O, 4, 4))
    f += 16 * O
    o_param = F[f : f + 3 * O].reshape((O, 3))
    f += 3 * O
    o_bound = F[f : f + 4 * O].reshape((O, 4))
    f += 4 * O
    planes = F[f : f + 4 * Pl].reshape((Pl, 4))
    return FilterModel(
        j_parent, j_place, j_axis, j_kind, b_joint, b_bound, b_outer, outer, o_child, fine,
        b_inner, inner, o_kind, o_X_OW, o_param, o_bound, o_planes, planes, p_a, p_b, p_kind,
    )  # fmt: skip


@nb.njit(**_INLINE)
def _to_world_rows(T, joint, rows, start, stop, out):
    """World centres of ``rows[start:stop]`` (fixed in joint ``joint``) into ``out``."""
    for i in range(start, stop):
        k = np.uint64(i)  # (unsigned: see the note on the hot loops' indices, kernels.py)
        cx, cy, cz = rows[k, 0], rows[k, 1], rows[k, 2]
        if joint < 0:
            out[k, 0], out[k, 1], out[k, 2] = cx, cy, cz
        else:
            j = np.uint64(joint)
            out[k, 0] = T[j, 0, 0] * cx + T[j, 0, 1] * cy + T[j, 0, 2] * cz + T[j, 0, 3]
            out[k, 1] = T[j, 1, 0] * cx + T[j, 1, 1] * cy + T[j, 1, 2] * cz + T[j, 1, 3]
            out[k, 2] = T[j, 2, 0] * cx + T[j, 2, 1] * cy + T[j, 2, 2] * cz + T[j, 2, 3]


@nb.njit(**_INLINE)
def _in_obstacle_frame(P, i, o, o_X_OW):
    """World point ``P[i]`` in obstacle ``o``'s frame, as ``(x, y, z)``. Rows are indexed, not
    sliced: a slice in the hot loops costs reference counting that numba cannot remove."""
    px, py, pz = P[i, 0], P[i, 1], P[i, 2]
    x = o_X_OW[o, 0, 0] * px + o_X_OW[o, 0, 1] * py + o_X_OW[o, 0, 2] * pz + o_X_OW[o, 0, 3]
    y = o_X_OW[o, 1, 0] * px + o_X_OW[o, 1, 1] * py + o_X_OW[o, 1, 2] * pz + o_X_OW[o, 1, 3]
    z = o_X_OW[o, 2, 0] * px + o_X_OW[o, 2, 1] * py + o_X_OW[o, 2, 2] * pz + o_X_OW[o, 2, 3]
    return x, y, z


@nb.njit(**_INLINE)
def _point_obstacle(P, i, o, o_kind, o_X_OW, o_param, o_planes, planes):
    """Distance from world point ``P[i]`` to obstacle ``o`` (0 inside); for convex obstacles a
    lower bound (the largest facet-plane distance, negative inside)."""
    u = np.uint64(o)  # (unsigned: see the note on the hot loops' indices, kernels.py)
    x, y, z = _in_obstacle_frame(P, i, u, o_X_OW)
    kind = o_kind[u]
    if kind == 0:
        dx = max(abs(x) - o_param[u, 0], 0.0)
        dy = max(abs(y) - o_param[u, 1], 0.0)
        dz = max(abs(z) - o_param[u, 2], 0.0)
        return math.sqrt(dx * dx + dy * dy + dz * dz)
    if kind == 1:
        dr = max(math.sqrt(x * x + y * y) - o_param[u, 0], 0.0)
        dz = max(abs(z) - o_param[u, 1], 0.0)
        return math.sqrt(dr * dr + dz * dz)
    if kind == 2:
        return max(math.sqrt(x * x + y * y + z * z) - o_param[u, 0], 0.0)
    best = -1e300
    for j in range(o_planes[o], o_planes[o + 1]):
        k = np.uint64(j)
        s = planes[k, 0] * x + planes[k, 1] * y + planes[k, 2] * z + planes[k, 3]
        if s > best:
            best = s
    return best


@nb.njit(**_INLINE)
def _dist3(A, i, B, j):
    """Distance between the points ``A[i]`` and ``B[j]`` (rows indexed, not sliced)."""
    dx = A[i, 0] - B[j, 0]
    dy = A[i, 1] - B[j, 1]
    dz = A[i, 2] - B[j, 2]
    return math.sqrt(dx * dx + dy * dy + dz * dz)


_FAR = 1e9
# at most this many pairs refined for a state's clearance: with the speed bound the sphere gaps
# already rank the pairs well, and on MotionBenchMaker's motions 4 took 4-5 % less time than 8 in
# discrete checks and 12 % less in continuous ones (3 % more states); 2 and 3 were no faster
_REFINE = 4


# The helpers below take the arrays they read one by one: unpacking the model tuple in a
# function that runs per pair costs numba a reference count on every one of its 21 arrays
# (measured: 0.8 us per call against 0.1 us with the arrays passed directly).


@nb.njit(**_INLINE)
def _centres(T, b, level, b_joint, b_outer, outer, outer_w):
    """Make sure the world centres of body ``b``'s coarse spheres are known (``level[b]``: bit
    1 once they are, bit 2 once its inner spheres' are; 0 at the start of every state)."""
    if not level[b] & 1:
        _to_world_rows(T, b_joint[b], outer, b_outer[b], b_outer[b + 1], outer_w)
        level[b] |= 1


@nb.njit(**_INLINE)
def _inner_centres(T, b, level, b_joint, b_inner, inner, inner_w):
    """Make sure the world centres of body ``b``'s inner spheres are known: only a pair whose
    fine spheres touch needs them (:func:`_inner_hit`)."""
    if not level[b] & 2:
        _to_world_rows(T, b_joint[b], inner, b_inner[b], b_inner[b + 1], inner_w)
        level[b] |= 2


@nb.njit(**_INLINE)
def _fine_centres(T, b, k, stamp, fine_at, b_joint, o_child, fine, fine_w):
    """Make sure the world centres of the fine spheres of coarse sphere ``k`` (of body ``b``)
    are known in this state (``stamp`` counts states; ``fine_at[k]`` when they were made)."""
    if fine_at[k] != stamp:
        _to_world_rows(T, b_joint[b], fine, o_child[k], o_child[k + 1], fine_w)
        fine_at[k] = stamp


@nb.njit(**_JIT)
def _pair_lower(
    a, other, kind, padding, T, level, stamp, fine_at, outer_w, fine_w, bound_w,
    b_joint, b_bound, b_outer, outer, o_child, fine, o_kind, o_X_OW, o_param, o_planes, planes,
):  # fmt: skip
    """A lower bound (m) on the distance between body ``a`` and ``other`` (an obstacle for
    ``kind`` 0, a body for 1) from the outer spheres, refined with the fine spheres wherever a
    coarse sphere touches; <= 0 when the fine spheres touch. For a self pair this is the full
    gap between the two bodies."""
    _centres(T, a, level, b_joint, b_outer, outer, outer_w)
    lower = _FAR
    if kind == 0:
        for k in range(b_outer[a], b_outer[a + 1]):
            uk = np.uint64(k)  # (unsigned: see the note on the hot loops' indices, kernels.py)
            d = _point_obstacle(outer_w, uk, other, o_kind, o_X_OW, o_param, o_planes, planes)
            d -= outer[uk, 3] + padding
            if d <= 0.0:
                _fine_centres(T, a, k, stamp, fine_at, b_joint, o_child, fine, fine_w)
                d = _FAR
                for f in range(o_child[k], o_child[k + 1]):
                    uf = np.uint64(f)
                    e = _point_obstacle(
                        fine_w, uf, other, o_kind, o_X_OW, o_param, o_planes, planes
                    )
                    e -= fine[uf, 3] + padding
                    if e < d:
                        d = e
            if d < lower:
                lower = d
                if lower <= 0.0:
                    return lower
        return lower
    _centres(T, other, level, b_joint, b_outer, outer, outer_w)
    for k in range(b_outer[a], b_outer[a + 1]):
        uk = np.uint64(k)
        reach = _dist3(outer_w, uk, bound_w, other) - outer[uk, 3] - b_bound[other, 3]
        if reach - padding >= lower:
            continue
        for m in range(b_outer[other], b_outer[other + 1]):
            um = np.uint64(m)
            d = _dist3(outer_w, uk, outer_w, um) - outer[uk, 3] - outer[um, 3] - padding
            if d <= 0.0:
                _fine_centres(T, a, k, stamp, fine_at, b_joint, o_child, fine, fine_w)
                _fine_centres(T, other, m, stamp, fine_at, b_joint, o_child, fine, fine_w)
                d = _FAR
                for f in range(o_child[k], o_child[k + 1]):
                    uf = np.uint64(f)
                    for g in range(o_child[m], o_child[m + 1]):
                        ug = np.uint64(g)
                        e = _dist3(fine_w, uf, fine_w, ug) - fine[uf, 3] - fine[ug, 3] - padding
                        if e < d:
                            d = e
            if d < lower:
                lower = d
                if lower <= 0.0:
                    return lower
    return lower


@nb.njit(**_INLINE)
def _inner_hit(
    a, other, kind, T, level, b_joint, b_inner, inner, o_kind, o_X_OW, o_param, o_planes, planes,
    inner_w,
):  # fmt: skip
    """Whether an inner sphere of the pair proves a collision."""
    _inner_centres(T, a, level, b_joint, b_inner, inner, inner_w)
    if kind == 0:
        for k in range(b_inner[a], b_inner[a + 1]):
            d = _point_obstacle(inner_w, k, other, o_kind, o_X_OW, o_param, o_planes, planes)
            if (o_kind[other] == 3 and d <= 0.0) or (o_kind[other] != 3 and d <= inner[k, 3]):
                return True
        return False
    _inner_centres(T, other, level, b_joint, b_inner, inner, inner_w)
    for k in range(b_inner[a], b_inner[a + 1]):
        for m in range(b_inner[other], b_inner[other + 1]):
            if _dist3(inner_w, k, inner_w, m) <= inner[k, 3] + inner[m, 3]:
                return True
    return False


@nb.njit(**_INLINE)
def _covers_motion(t, tau):
    """Whether the stretch ``[t - tau, t + tau]`` covers all of the motion, [0, 1]."""
    return tau >= t and tau >= 1.0 - t


@nb.njit(**_INLINE)
def _remember(p, t, tau, cache_t, cache_tau, cache_ok):
    """Record that pair ``p`` is proven free over ``[t - tau, t + tau]`` of this motion; a
    stretch that covers all of the motion is kept as unbounded, so that no later state of the
    motion tests the pair (:func:`evaluate_state`)."""
    cache_ok[p] = True
    cache_t[p] = t
    cache_tau[p] = _FAR if _covers_motion(t, tau) else tau


@nb.njit(**_INLINE)
def _joint_twists(q0, q1, T, j_parent, j_axis, j_kind, twists):
    """For every joint frame j, the motion's angular velocity ``twists[j, :3]`` (rad per unit
    of the motion's fraction, world frame) and ``twists[j, 3:]``, the sum over the joints up
    to j of ``dq_i a_i x o_i`` (revolute; axis ``a_i`` through ``o_i``) minus ``dq_i a_i``
    (prismatic), so that a point ``c`` fixed in frame j moves at ``w x c - m`` at ``T``."""
    for j in range(j_parent.shape[0]):
        p = j_parent[j]
        for k in range(6):
            twists[j, k] = twists[p, k] if p >= 0 else 0.0
        dq = q1[j] - q0[j]
        if dq == 0.0:
            continue
        ax, ay, az = world_axis(T, j, j_axis)
        if j_kind[j] == 0:
            ox, oy, oz = T[j, 0, 3], T[j, 1, 3], T[j, 2, 3]
            twists[j, 0] += dq * ax
            twists[j, 1] += dq * ay
            twists[j, 2] += dq * az
            twists[j, 3] += dq * (ay * oz - az * oy)
            twists[j, 4] += dq * (az * ox - ax * oz)
            twists[j, 5] += dq * (ax * oy - ay * ox)
        else:
            twists[j, 3] -= dq * ax
            twists[j, 4] -= dq * ay
            twists[j, 5] -= dq * az


@nb.njit(**_INLINE)
def _body_speed(a, b_joint, b_bound, bound_w, twists, speed):
    """Body ``a``'s speed bound V at this state and ``C / (2 V)`` into ``speed[a, :2]`` from
    the joint twists and the motion's C in ``speed[a, 2]`` (see the module's notes); inf and 0
    where the state gives no bound (a body fixed in the world, or moved by a prismatic joint)."""
    j = b_joint[a]
    V = math.inf
    if j >= 0 and speed[a, 2] < math.inf:
        wx, wy, wz = twists[j, 0], twists[j, 1], twists[j, 2]
        cx, cy, cz = bound_w[a, 0], bound_w[a, 1], bound_w[a, 2]
        vx = wy * cz - wz * cy - twists[j, 3]
        vy = wz * cx - wx * cz - twists[j, 4]
        vz = wx * cy - wy * cx - twists[j, 5]
        V = math.sqrt(vx * vx + vy * vy + vz * vz)
        V += math.sqrt(wx * wx + wy * wy + wz * wz) * b_bound[a, 3]
    if 1e-12 < V < math.inf:
        speed[a, 0] = V
        speed[a, 1] = 0.5 * speed[a, 2] / V
    else:
        speed[a, 0] = math.inf
        speed[a, 1] = 0.0


@nb.njit(**_INLINE)
def _stretch(gap, rate, kind, a, b_joint, b_bound, bound_w, twists, speed):
    """The fraction of the motion over which a pair ``gap`` apart (m) stays apart: ``gap /
    rate`` and, against a world obstacle (``kind`` 0), the bound from body ``a``'s speed at
    this state, whichever is longer. ``speed[a, 0]`` < 0 until this state needs the body's
    speed (:func:`_body_speed`)."""
    if rate <= 0.0:
        return _FAR
    if kind != 0:
        return gap / rate
    if speed[a, 0] < 0.0:
        _body_speed(a, b_joint, b_bound, bound_w, twists, speed)
    r = speed[a, 0] + speed[a, 1] * gap
    return gap / (r if r < rate else rate)


@nb.njit(**_NO_REFCOUNT)
def evaluate_state(
    q, model, exact, use_exact, padding, rates, want_clearance, undecided, work, stamp, t_now,
    q0, q1,
):  # fmt: skip
    """Classify joint vector ``q``; returns ``(status, clearance)``.

    ``model`` is the :class:`FilterModel`, ``exact`` the :class:`ExactModel` (used when
    ``use_exact``); ``undecided`` (P,) receives the pairs for the exact check; ``work`` is the
    :class:`Scratch` and ``stamp`` a number no earlier state evaluated with ``work`` had (it
    marks the fine-sphere centres this state computes).
    With ``want_clearance``, ``clearance`` is the fraction of the motion ``q0 -> q1`` (with
    per-pair travel bounds ``rates``, m; :func:`motion_rates`) over which the state provably
    stays free, capped at 1; otherwise 0. ``speed[:, 2]`` (B,) then holds the motion's bounds on
    how fast each body's speed changes (:func:`body_accelerations`).

    Pass 1 decides every pair whose bounding spheres overlap. Pass 2 (clearance only) takes the
    bounding-sphere gaps of the other pairs as lower bounds and refines the few that bind.

    Along one motion (``want_clearance``; ``q`` at fraction ``t_now``), a pair refined at an
    earlier state stays proven free for ``cache_tau[p]`` around ``cache_t[p]`` (where
    ``cache_ok[p]``): what is left of that stretch at ``t_now`` is a lower bound on its
    clearance here, so the pair needs no sphere test while it lasts (pass 2 may still refine it
    when it binds). A pair that some state (or the motion check's seed, :func:`motion_compiled`)
    proved free along the whole motion is not looked at again in that motion: planning four
    MotionBenchMaker sets (cage, bookshelf_thin, table_under_pick and box, 400 plans with their
    shortening; callgrind's instruction counts) this function ran 22 % fewer instructions and
    the plans 14 % fewer, with the same paths.
    Every state writes its pairs' distance bounds (m) into ``work.gap``. Without
    ``want_clearance`` a pair whose bounding spheres are apart costs its bound alone (the
    stretch and the second pass's bookkeeping serve the clearance only): 2 % fewer instructions
    in planning (callgrind, the 400 plans above), the same states and paths.

    Compiled without reference counting: taking the arrays out of ``model`` and ``work`` then
    costs nothing (with it, an atomic count per array, in and out, for every state).
    """
    (
        j_parent, j_place, j_axis, j_kind, b_joint, b_bound, b_outer, outer, o_child, fine,
        b_inner, inner, o_kind, o_X_OW, o_param, o_bound, o_planes, planes, p_a, p_b, p_kind,
    ) = model  # fmt: skip
    T, outer_w, fine_w = work.T, work.outer_w, work.fine_w
    inner_w, bound_w = work.inner_w, work.bound_w
    level, t_pair, refined, fine_at = work.level, work.t_pair, work.refined, work.fine_at
    gfs, gbs, top_t, top_p = work.gfs, work.gbs, work.top_t, work.top_p
    cache_t, cache_tau, cache_ok = work.cache_t, work.cache_tau, work.cache_ok
    twists, speed, gaps = work.twists, work.speed, work.gap
    joint_poses(q, j_parent, j_place, j_axis, j_kind, T)
    n_bodies = b_joint.shape[0]
    for b in range(n_bodies):
        level[b] = 0
        _to_world_rows(T, b_joint[b], b_bound, b, b + 1, bound_w)
    if want_clearance:
        _joint_twists(q0, q1, T, j_parent, j_axis, j_kind, twists)
        for b in range(n_bodies):
            speed[b, 0] = -1.0  # this state's speeds: computed when a pair needs them
    status = FREE
    n_pairs = p_a.shape[0]
    best_t = 1.0  # the smallest clearance fraction so far
    best_ref = 1.0  # ... of the refined pairs
    best_unref = 1.0  # ... of the others
    for r in range(n_pairs):
        # The pairs from the last: the bodies far down the chain (the fingers, the hand),
        # which collide most, before the base's pairs and the self pairs, so that a colliding
        # state ends sooner, and a clearance's small bounds come first, so that GJK stops
        # sooner on the later pairs (its ``enough``). The verdict does not depend on the order;
        # a clearance may, by a hair. On four MotionBenchMaker sets (the 400 plans of the
        # docstring) 4.5 % fewer instructions; the 700 plans of the seven sets gave the same
        # paths, with 0.3 % more or fewer states.
        p = n_pairs - 1 - r
        u = np.uint64(p)  # (unsigned: see the note on the hot loops' indices, kernels.py)
        undecided[u] = False
        cached = -1.0  # what is left here of a stretch proven at an earlier state
        if want_clearance and cache_ok[u]:
            cached = cache_tau[u] - abs(t_now - cache_t[u])
            if cached >= 1.0:  # proven free along the whole motion: nothing to test here
                refined[u] = False
                t_pair[u] = cached
                continue
        a = p_a[u]
        other = p_b[u]
        ua = np.uint64(a)
        uo = np.uint64(other)
        if p_kind[u] == 1:
            gap = _dist3(bound_w, ua, bound_w, uo) - b_bound[ua, 3] - b_bound[uo, 3]
            gap -= padding
        else:
            # the body's bounding sphere against the exact obstacle (much tighter than two
            # bounding spheres for a wall or a table)
            gap = _dist3(bound_w, ua, o_bound, uo) - b_bound[ua, 3] - o_bound[uo, 3]
            if gap <= 0.0:
                gap = _point_obstacle(bound_w, ua, other, o_kind, o_X_OW, o_param, o_planes, planes)
                gap -= b_bound[ua, 3]
            gap -= padding
        gaps[u] = gap
        if gap > 0.0 and not want_clearance:
            continue  # (the stretch and the pass-2 bookkeeping serve the clearance alone)
        rate = rates[u]
        if gap > 0.0:
            refined[u] = False
            t = max(
                _stretch(gap, rate, p_kind[u], ua, b_joint, b_bound, bound_w, twists, speed), cached
            )
            t_pair[u] = t
            best_unref = min(best_unref, t)
            best_t = min(best_t, t)
            if want_clearance and _covers_motion(t_now, t):
                _remember(u, t_now, t, cache_t, cache_tau, cache_ok)
            continue
        if cached > 0.0:  # free here; pass 2 refines it if it binds
            refined[u] = False
            t_pair[u] = cached
            best_unref = min(best_unref, cached)
            best_t = min(best_t, cached)
            continue
        lower = _pair_lower(
            a, other, p_kind[u], padding, T, level, stamp, fine_at, outer_w, fine_w, bound_w,
            b_joint, b_bound, b_outer, outer, o_child, fine, o_kind, o_X_OW, o_param, o_planes,
            planes,
        )  # fmt: skip
        if lower <= 0.0:  # the fine spheres touch
            if _inner_hit(
                a, other, p_kind[u], T, level, b_joint, b_inner, inner, o_kind, o_X_OW, o_param,
                o_planes, planes, inner_w,
            ):  # fmt: skip
                return COLLIDING, 0.0
            if not use_exact:
                undecided[u] = True
                refined[u] = True
                t_pair[u] = _FAR  # left to the exact check; the others bound the clearance
                status = UNDECIDED
                continue
            # the exact shapes, by compiled GJK; a bound past what would change the answer is
            # not worth iterating for
            enough = (min(best_t, 1.0) * rate if rate > 0.0 else 0.0) if want_clearance else 0.0
            lower = exact_pair_lower(p, model, exact, T, bound_w, padding, gfs, gbs, enough)
            if lower <= 0.0:
                return COLLIDING, 0.0
        refined[u] = True  # proven free by spheres or by GJK, with ``lower`` to spare
        gaps[u] = lower
        t_pair[u] = _stretch(lower, rate, p_kind[u], ua, b_joint, b_bound, bound_w, twists, speed)
        best_ref = min(best_ref, t_pair[u])
        best_t = min(best_t, t_pair[u])
        if want_clearance:
            _remember(u, t_now, t_pair[u], cache_t, cache_tau, cache_ok)
    if not want_clearance:
        return status, 0.0
    # Pass 2: the bound is the smallest t over the pairs. Unrefined pairs only have their
    # bounding-sphere gap; refine them in increasing order of that gap while they could still
    # be the smallest (at most _REFINE of them): one pass keeps the _REFINE + 1 smallest in
    # insertion order (no allocation, no sort of them all). Only a pair below the refined
    # pairs' bound can lower it: when none is, there is nothing to refine (this loop took a
    # quarter of this function's time in a profile).
    best = best_ref
    if best_unref >= best:
        return status, best
    n_top = 0
    for p in range(n_pairs):
        t = t_pair[p]
        if refined[p] or t >= best or (n_top == _REFINE + 1 and t >= top_t[_REFINE]):
            continue
        k = n_top if n_top < _REFINE + 1 else _REFINE
        while k > 0 and top_t[k - 1] > t:
            top_t[k] = top_t[k - 1]
            top_p[k] = top_p[k - 1]
            k -= 1
        top_t[k] = t
        top_p[k] = p
        if n_top < _REFINE + 1:
            n_top += 1
    for r in range(n_top):
        p = top_p[r]
        a = p_a[p]
        other = p_b[p]
        if top_t[r] >= best:
            break  # this and every later candidate is already no smaller than the bound
        if r == _REFINE:  # every earlier candidate was refined
            best = top_t[r]  # not refined: its bounding-sphere gap is the bound
            break
        lower = _pair_lower(
            a, other, p_kind[p], padding, T, level, stamp, fine_at, outer_w, fine_w, bound_w,
            b_joint, b_bound, b_outer, outer, o_child, fine, o_kind, o_X_OW, o_param, o_planes,
            planes,
        )  # fmt: skip
        rate = rates[p]
        t = _stretch(max(lower, 0.0), rate, p_kind[p], a, b_joint, b_bound, bound_w, twists, speed)
        _remember(p, t_now, t, cache_t, cache_tau, cache_ok)
        t = max(t, top_t[r])  # both are lower bounds (the cached one may be the larger)
        if t < best:
            best = t
    clearance = best
    return status, clearance


@nb.njit(**_JIT)
def make_scratch(model):
    """A new :class:`Scratch` for ``model`` (a :class:`FilterModel`): what one thread's state
    and motion checks write, allocated once and kept by a compiled caller across checks."""
    J = model.j_parent.shape[0]
    B = model.b_joint.shape[0]
    return Scratch(
        np.empty((J, 4, 4)),
        np.empty((model.outer.shape[0], 3)),
        np.empty((model.fine.shape[0], 3)),
        np.empty((model.inner.shape[0], 3)),
        np.empty((B, 3)),
        np.zeros(B, dtype=np.int64),
        np.empty(model.p_a.shape[0]),
        np.zeros(model.p_a.shape[0], dtype=np.bool_),
        np.full(model.outer.shape[0], -1, dtype=np.int64),
        np.empty(60),
        np.zeros(8, dtype=np.bool_),
        np.empty(_REFINE + 1),
        np.empty(_REFINE + 1, dtype=np.int64),
        np.empty(model.p_a.shape[0]),
        np.empty(model.p_a.shape[0]),
        np.zeros(model.p_a.shape[0], dtype=np.bool_),
        np.empty(J),
        np.zeros((J, 6)),  # joint twists
        np.zeros((B, 3)),  # body speeds
        np.empty((J, 4)),  # motion_rates: the joints' world axes and steps
        np.empty((B, J)),  # motion_rates: each joint's share of a body's travel
        np.empty(B),  # motion_rates: the bodies' travel
        np.empty(J, dtype=np.int64),  # motion_rates: chain marks
        np.zeros(model.p_a.shape[0]),  # the pairs' distance bounds of the last state
    )


#: The scratch of one motion check at a time (:func:`motion_work`), kept by a caller across
#: motions: ``found`` (the grid states proven), ``queue`` (the bisection queue), ``ivals``
#: (the proven stretches [t0, t1]), ``ctrl`` (:data:`CTRL_SIZE`), ``tcur`` (the ordered walk's
#: next and last free state), ``undecided`` (P,) the pairs left to coal, ``out`` (1,) the
#: fraction the other pairs allow, ``rates`` (P,) the per-pair travel bounds (m).
MotionWork = namedtuple(
    "MotionWork", ("found", "queue", "ivals", "ctrl", "tcur", "undecided", "out", "rates")
)


@nb.njit(**_JIT)
def motion_work(model, states, stretches):
    """A new :class:`MotionWork` for ``model``: room for motions of up to ``states`` grid
    states and ``stretches`` proven stretches (a proof that needs more is MOTION_UNDECIDABLE)."""
    n_pairs = model.p_a.shape[0]
    return MotionWork(
        np.empty(states, dtype=np.bool_),
        np.empty((2 * states + 2, 2), dtype=np.int64),
        np.empty((stretches, 2)),
        np.zeros(CTRL_SIZE, dtype=np.int64),
        np.zeros(2),
        np.zeros(n_pairs, dtype=np.bool_),
        np.zeros(1),
        np.zeros(n_pairs),
    )


@nb.njit(**_JIT)
def classify_batch(Q, F, I, GF, GI, padding, stop_at_collision, status, undecided):
    """Classify every row of ``Q`` (N, J) into ``status`` (N,) and ``undecided`` (N, P).

    With ``stop_at_collision``, returns at the first COLLIDING row; the return value is the
    number of rows classified.
    """
    model = unpack_model(F, I)
    exact = unpack_exact(GF, GI)
    use_exact = GF[0] > 0.0
    work = make_scratch(model)
    rates = np.zeros(model.p_a.shape[0])
    n = Q.shape[0]
    for i in range(n):
        s, _ = evaluate_state(
            Q[i], model, exact, use_exact, padding, rates, False, undecided[i], work, i, 0.0,
            Q[i], Q[i],
        )  # fmt: skip
        status[i] = s
        if stop_at_collision and s == COLLIDING:
            return i + 1
    return n


#: codes returned by :func:`check_motion_ca`, :func:`motion_begin` and :func:`motion_compiled`
MOTION_FREE = 0
MOTION_COLLIDING = 1
MOTION_NEED_EXACT = 2
MOTION_UNDECIDABLE = 3  # the proof needs more states than the scratch holds: count as colliding
MOTION_BAD_INPUT = 4
#: (:func:`motion_begin`, :func:`motion_compiled`) the grid scratch ``found`` and ``queue`` is
#: too small for the motion's ``steps + 1`` states: grow it and call again
MOTION_SCRATCH_SHORT = -1
#: (:func:`motion_begin`) a prismatic joint is beyond the extents the lever arms assume: widen
#: them (:meth:`tamp.core.collision.CollisionWorld.levers_for`) and call again
MOTION_BEYOND_LEVERS = -3

# ctrl fields of the resumable motion check
_NEXT_K, _HEAD, _TAIL, _CHECKED, _N_IVALS, _PHASE, _CONTINUOUS, _PROVEN, _FOUND = range(9)
#: ``ctrl[CTRL_CHECKED]``: the states a motion check has evaluated so far
CTRL_CHECKED = _CHECKED
#: ``ctrl[CTRL_PROVEN]``: 1 when the motion a check called free was proven free continuously
CTRL_PROVEN = _PROVEN
#: the length of the ``ctrl`` array a motion check takes
CTRL_SIZE = 9
_PHASE_GRID, _PHASE_GAPS, _PHASE_ORDERED = range(3)


@nb.njit(**_JIT)
def motion_start(steps, ordered, found, queue, ctrl, tcur, continuous=True):
    """Reset the resumable state of a motion check over a grid of ``steps + 1`` states.

    ``continuous=False`` settles for every grid state proven free (the states are at most the
    resolution apart) instead of proven stretches covering the whole motion."""
    ctrl[_CONTINUOUS] = 1 if continuous else 0
    for k in range(steps + 1):
        found[k] = False
    queue[0, 0] = 0
    queue[0, 1] = steps
    ctrl[_NEXT_K] = steps
    ctrl[_HEAD] = 0
    ctrl[_TAIL] = 1
    ctrl[_CHECKED] = 0
    ctrl[_N_IVALS] = 0
    ctrl[_PROVEN] = 0
    ctrl[_FOUND] = 0  # grid states 1..steps known free
    # The start state is assumed free, and a continuous proof does not begin with its
    # clearance: the midpoints of what is left unproven near it serve better (a state at 0
    # proves half of its stretch on the wrong side). On MotionBenchMaker planners' motions,
    # checked continuously, starting at the start took 15 % more states.
    ctrl[_PHASE] = _PHASE_ORDERED if ordered else _PHASE_GRID
    tcur[0] = 0.0
    tcur[1] = 0.0


@nb.njit(**_JIT)
def motion_record(t, c, steps, found, ivals, ctrl, tcur):
    """Record that the state at ``t`` (fraction of the motion) proves ``[t - c, t + c]`` free.

    Marks the grid states inside the interval so that they are not checked again, and in the
    ordered walk moves on to ``t + c``. ``ivals[:n]`` stays sorted by its start, so that
    :func:`_first_gap` needs no sort (nor the allocation one takes). Returns False when
    ``ivals`` is full."""
    n = ctrl[_N_IVALS]
    if n >= ivals.shape[0]:
        return False
    lo = t - c
    k = n
    while k > 0 and ivals[k - 1, 0] > lo:
        ivals[k, 0] = ivals[k - 1, 0]
        ivals[k, 1] = ivals[k - 1, 1]
        k -= 1
    ivals[k, 0] = lo
    ivals[k, 1] = t + c
    ctrl[_N_IVALS] = n + 1
    # grid states inside the stretch need no check of their own (the proof is the stretch)
    lo = max(0, int(math.ceil((t - c) * steps)))  # noqa: RUF046 -- an int in numba too
    hi = min(steps, int(math.floor((t + c) * steps)))  # noqa: RUF046
    for m in range(lo, hi + 1):
        if not found[m]:
            found[m] = True
            ctrl[_FOUND] += 1 if m > 0 else 0
    if ctrl[_PHASE] == _PHASE_ORDERED:
        tcur[0] = t + c  # the next state to check
        tcur[1] = t  # the last state checked free
    return True


@nb.njit(**_JIT)
def _next_midpoint(steps, found, queue, ctrl):
    head, tail = ctrl[_HEAD], ctrl[_TAIL]
    k = -1
    while head < tail:
        lo = queue[head, 0]
        hi = queue[head, 1]
        head += 1
        if hi - lo < 2:
            continue
        mid = (lo + hi) // 2
        queue[tail, 0] = lo
        queue[tail, 1] = mid
        tail += 1
        queue[tail, 0] = mid
        queue[tail, 1] = hi
        tail += 1
        if not found[mid]:
            k = mid
            break
    ctrl[_HEAD], ctrl[_TAIL] = head, tail
    return k


@nb.njit(**_JIT)
def _first_gap(ivals, n):
    """Midpoint of the first stretch of [0, 1] that no recorded interval covers, or -1
    (``ivals[:n]`` sorted by start, as :func:`motion_record` keeps it)."""
    reach = 0.0
    for i in range(n):
        lo = ivals[i, 0]
        hi = ivals[i, 1]
        if lo > reach:
            return 0.5 * (reach + lo)
        if hi > reach:
            reach = hi
        if reach >= 1.0:
            return -1.0
    return 0.5 * (reach + 1.0) if reach < 1.0 else -1.0


@nb.njit(**_JIT)
def check_motion_ca(
    q0, q1, rates, levers, steps, F, I, GF, GI, padding, found, queue, ivals, ctrl, tcur,
    undecided, out,
):  # fmt: skip
    """Resumable, continuous check of the motion ``q0 -> q1``.

    ``rates[p]`` (m) bounds how much pair p's distance shrinks along the whole motion, so a free
    state at fraction t whose pairs are at least g apart proves the whole stretch
    ``[t - g / rate, t + g / rate]`` free (conservative advancement), not only the state. The
    check finishes when recorded stretches cover all of [0, 1]:

    - unordered (``motion_start(..., ordered=False)``): a grid of ``steps + 1`` states in
      bisection order from the end (collisions show up early; states inside proven stretches
      are skipped; the start is assumed free), then the midpoints of whatever stretches are
      still unproven;
    - ordered: from the start onwards, each state proving the stretch up to the next one.

    Returns ``(code, t)``: MOTION_FREE (``ctrl[CTRL_PROVEN]`` then says whether the motion is
    proven free continuously: always in a continuous check, and in a discrete one when the
    proven stretches happen to cover it); MOTION_COLLIDING at fraction t; MOTION_NEED_EXACT when
    the spheres cannot decide the state at t: its undecided pairs are in ``undecided`` and
    ``out[0]`` holds the fraction the other pairs allow -- the caller checks those pairs
    exactly, calls :func:`motion_record` with what the exact distances prove, and calls again
    to resume; MOTION_UNDECIDABLE when the scratch ``ivals`` is full. Every proven stretch has
    positive length (free states have positive clearance; the caller counts exact distances
    under its contact tolerance as collisions), so the check terminates.
    """
    model = unpack_model(F, I)
    exact = unpack_exact(GF, GI)
    clock = np.zeros(1, dtype=np.int64)
    return _check_motion_core(
        q0, q1, rates, levers, steps, model, exact, GF[0] > 0.0, padding, found, queue, ivals,
        ctrl, tcur, undecided, out, make_scratch(model), clock,
    )  # fmt: skip


@nb.njit(**_NO_REFCOUNT)
def _check_motion_core(
    q0, q1, rates, levers, steps, model, exact, use_exact, padding, found, queue, ivals, ctrl,
    tcur, undecided, out, work, clock,
):  # fmt: skip
    """:func:`check_motion_ca` on an unpacked model and caller-held scratch: ``work`` is
    :class:`Scratch`, kept across motions by a compiled caller, and ``clock`` (1,) a
    state counter that only grows while ``work`` is in use (it stamps the fine-sphere centres
    each state computes, so a later state never takes an earlier state's for its own)."""
    q = work.q
    body_accelerations(q0, q1, levers, model.j_parent, model.j_kind, model.b_joint, work.speed)
    while True:
        phase = ctrl[_PHASE]
        if phase == _PHASE_GRID:
            k = ctrl[_NEXT_K]
            if ctrl[_FOUND] >= steps:
                k = -1  # (the bisection would walk its whole tree to find no state left)
            elif k < 0 or found[k]:
                k = _next_midpoint(steps, found, queue, ctrl)
            ctrl[_NEXT_K] = -1
            if k < 0:
                if ctrl[_CONTINUOUS] == 0:
                    # every grid state is free; the motion is proven free continuously too
                    # when the stretches their clearances prove happen to cover all of it
                    ctrl[_PROVEN] = 1 if _first_gap(ivals, ctrl[_N_IVALS]) < 0.0 else 0
                    return MOTION_FREE, -1.0
                ctrl[_PHASE] = _PHASE_GAPS
                continue
            t = k / steps
        elif phase == _PHASE_GAPS:
            t = _first_gap(ivals, ctrl[_N_IVALS])
            if t < 0.0:
                ctrl[_PROVEN] = 1
                return MOTION_FREE, -1.0
        else:  # ordered
            t = tcur[0]
            if t >= 1.0:
                # the walk went from stretch to stretch, or (discrete) from grid state on
                ctrl[_PROVEN] = 1 if _first_gap(ivals, ctrl[_N_IVALS]) < 0.0 else 0
                return MOTION_FREE, -1.0
            if ctrl[_CONTINUOUS] == 0:  # discrete: the next grid state at or after t
                t = min(1.0, math.ceil(t * steps - 1e-12) / steps)
                if t <= tcur[1]:
                    t = min(1.0, tcur[1] + 1.0 / steps)
                tcur[0] = t
        if ctrl[_N_IVALS] >= ivals.shape[0]:
            return MOTION_UNDECIDABLE, t
        for j in range(q0.shape[0]):
            q[j] = q0[j] + t * (q1[j] - q0[j])
        ctrl[_CHECKED] += 1
        clock[0] += 1
        status, c = evaluate_state(
            q, model, exact, use_exact, padding, rates, True, undecided, work, clock[0], t, q0,
            q1,
        )  # fmt: skip
        if status == COLLIDING:
            return MOTION_COLLIDING, t
        if status == UNDECIDED:
            out[0] = c
            return MOTION_NEED_EXACT, t
        if not motion_record(t, c, steps, found, ivals, ctrl, tcur):
            return MOTION_UNDECIDABLE, t


@nb.njit(**_JIT)
def motion_rates(q0, q1, levers, model, rates, T, axes, contrib, body, mark):
    """Per-pair travel bounds ``rates`` (P,) in metres for the motion ``q0 -> q1``: how much the
    distance of each checked pair can shrink over the whole motion. Returns the most any point
    of any body moves in the world (m), which sets the grid of the discrete check.

    A point of body b moves at most ``sum_i |dq_i| r_i`` where r_i bounds its distance from
    joint i's axis during the motion. The static lever arm ``levers[b, i]`` bounds r_i in every
    configuration; tighter, the distance at ``q0`` (the body's bounding sphere from the axis,
    exact) plus how far the joints after i can carry the body meanwhile,
    ``sum_{j > i} |dq_j| levers[b, j]`` -- joints before i move the body and the axis together,
    and joint i itself turns about it, so neither changes r_i. The smaller of the two is used.

    A body against a world obstacle shrinks their distance by at most the body's travel. Two
    bodies' distance does not change when the joints they share (those above their common
    ancestor) move, since those carry both rigidly: only the joints on the path between them
    count, each body's share measured in the frame of the common ancestor (distance to an axis
    is invariant under a rigid motion of point and axis together).

    Scratch (no allocation: this runs once per motion): ``T`` (J, 4, 4), ``axes`` (J, 4),
    ``contrib`` (B, J), ``body`` (B,) and ``mark`` (J,) int64.
    """
    j_parent, j_place, j_axis, j_kind, b_joint, b_bound = (
        model.j_parent, model.j_place, model.j_axis, model.j_kind, model.b_joint, model.b_bound,
    )  # fmt: skip
    p_a, p_b, p_kind = model.p_a, model.p_b, model.p_kind
    n_joints = q0.shape[0]
    joint_poses(q0, j_parent, j_place, j_axis, j_kind, T)
    for i in range(n_joints):  # each joint's world axis and step, once for every body
        ax, ay, az = world_axis(T, i, j_axis)
        axes[i, 0] = ax
        axes[i, 1] = ay
        axes[i, 2] = az
        axes[i, 3] = abs(q1[i] - q0[i])
        mark[i] = -1
    top = 0.0
    for b in range(levers.shape[0]):
        j = b_joint[b]
        body[b] = 0.0
        if j < 0:  # fixed in the world
            continue
        c = b_bound[b]
        R = T[j]
        cx = R[0, 0] * c[0] + R[0, 1] * c[1] + R[0, 2] * c[2] + R[0, 3]
        cy = R[1, 0] * c[0] + R[1, 1] * c[1] + R[1, 2] * c[2] + R[1, 3]
        cz = R[2, 0] * c[0] + R[2, 1] * c[1] + R[2, 2] * c[2] + R[2, 3]
        acc = 0.0
        carry = 0.0  # sum over the joints after i of |dq_j| levers[b, j]
        i = j
        while i >= 0:  # contrib[b, i] = |dq_i| times b's lever arm about i, up b's chain
            dq = axes[i, 3]
            lever = levers[b, i]
            # (the distance from the axis is at least the radius: no gain unless lever exceeds it)
            if dq > 0.0 and lever > carry + c[3] and j_kind[i] == 0:
                ax, ay, az = axes[i, 0], axes[i, 1], axes[i, 2]
                dx, dy, dz = cx - T[i, 0, 3], cy - T[i, 1, 3], cz - T[i, 2, 3]
                px = dy * az - dz * ay
                py = dz * ax - dx * az
                pz = dx * ay - dy * ax
                r0 = math.sqrt(px * px + py * py + pz * pz) + c[3]
                lever = min(lever, r0 + carry)
            contrib[b, i] = dq * lever
            acc += dq * lever
            carry += dq * levers[b, i]
            i = j_parent[i]
        body[b] = acc
        if acc > top:
            top = acc
    for p in range(p_a.shape[0]):
        a = p_a[p]
        if p_kind[p] == 0:
            rates[p] = body[a]
            continue
        b = p_b[p]
        # the joints above body a (its own included), then b's up to the common ancestor
        j = b_joint[a]
        while j >= 0:
            mark[j] = p
            j = j_parent[j]
        rate = 0.0
        j = b_joint[b]
        while j >= 0 and mark[j] != p:
            rate += contrib[b, j]
            j = j_parent[j]
        common = j  # -1: the world
        j = b_joint[a]
        while j != common:
            rate += contrib[a, j]
            j = j_parent[j]
        rates[p] = rate
    return top


@nb.njit(**_JIT)
def pair_travel(q0, q1, levers, F, I, rates):
    """:func:`motion_rates` on the packed model ``F``, ``I``: per-pair travel bounds (P,) into
    ``rates`` for the motion ``q0 -> q1``; returns the largest travel of any body point (m)."""
    J, B = q0.shape[0], levers.shape[0]
    return motion_rates(
        q0, q1, levers, unpack_model(F, I), rates, np.empty((J, 4, 4)), np.empty((J, 4)),
        np.empty((B, J)), np.empty(B), np.empty(J, dtype=np.int64),
    )  # fmt: skip


@nb.njit(**_JIT)
def body_accelerations(q0, q1, levers, j_parent, j_kind, b_joint, speed):
    """Bounds ``speed[b, 2]`` on how fast the speed of any point of body b can change along the
    motion ``q0 -> q1`` (m per squared unit of the motion's fraction), with the lever arms
    ``levers`` (B, nq); inf when a prismatic joint moving the body moves.

    A point p of the body moves at ``v = sum_i dq_i a_i x (p - o_i)`` over the revolute joints
    i of its chain (axis a_i through o_i). Differentiating, with a_i turning at most at
    ``S_i = sum_{k before i} |dq_k|`` and p moving relative to o_i at most at
    ``S_i |p - o_i| + sum_{k from i on} |dq_k| |p - o_k|``, gives
    ``|dv| <= sum_i |dq_i| (2 S_i L_i + sum_{k from i on} |dq_k| L_k)`` with the lever arm
    ``L_k >= |p - o_k|``."""
    for b in range(b_joint.shape[0]):
        total = 0.0  # sum of |dq| over the body's chain
        j = b_joint[b]
        while j >= 0:
            total += abs(q1[j] - q0[j])
            j = j_parent[j]
        bound = 0.0
        upto = 0.0  # sum of |dq_k| over the joints from the body up to j
        tail = 0.0  # sum of |dq_k| L_k over the same joints
        j = b_joint[b]
        while j >= 0:
            dq = abs(q1[j] - q0[j])
            if dq > 0.0 and j_kind[j] != 0:
                bound = math.inf
                break
            upto += dq
            tail += dq * levers[b, j]
            bound += dq * (2.0 * (total - upto) * levers[b, j] + tail)
            j = j_parent[j]
        speed[b, 2] = bound


@nb.njit(**_JIT)
def body_speed_bounds(q0, q1, t, levers, F, I, out):
    """The bounds the motion checks use for each body along the motion ``q0 -> q1``, at
    fraction ``t``: ``out[b] = (V, C)``, no point of body b moving faster than V there and its
    speed changing no faster than C anywhere on the motion (per unit of the motion's
    fraction; V is inf where the state gives no bound). Within ``s`` of ``t`` a point then
    moves at most ``s V + s^2 C / 2`` (m)."""
    model = unpack_model(F, I)
    work = make_scratch(model)
    T, bound_w, q, twists, speed = work.T, work.bound_w, work.q, work.twists, work.speed
    body_accelerations(q0, q1, levers, model.j_parent, model.j_kind, model.b_joint, speed)
    for j in range(q0.shape[0]):
        q[j] = q0[j] + t * (q1[j] - q0[j])
    joint_poses(q, model.j_parent, model.j_place, model.j_axis, model.j_kind, T)
    _joint_twists(q0, q1, T, model.j_parent, model.j_axis, model.j_kind, twists)
    for b in range(model.b_joint.shape[0]):
        _to_world_rows(T, model.b_joint[b], model.b_bound, b, b + 1, bound_w)
        _body_speed(b, model.b_joint, model.b_bound, bound_w, twists, speed)
        out[b, 0] = speed[b, 0]
        out[b, 1] = speed[b, 2]


@nb.njit(**_JIT)
def motion_begin(
    q0,
    q1,
    levers,
    resolution,
    ordered,
    F,
    I,
    GF,
    GI,
    padding,
    found,
    queue,
    ivals,
    ctrl,
    tcur,
    undecided,
    out,
    rates,
    continuous,
    extents,
):
    """Start checking the motion ``q0 -> q1``: per-pair travel bounds ``rates`` (P,) from the
    lever arms ``levers`` (B, nq), a grid of steps for ``resolution`` (m), then the first
    :func:`check_motion_ca` call. Returns ``(code, t, steps)``; MOTION_SCRATCH_SHORT means the
    scratch holds fewer than ``steps + 1`` grid states (grow it and call again);
    MOTION_BEYOND_LEVERS that a joint is beyond ``extents`` (nq,), the magnitudes the lever arms
    assume (widen them and call again); MOTION_BAD_INPUT a non-finite joint value or a
    resolution that is not a positive length."""
    if not resolution > 0.0 or not math.isfinite(resolution):
        return MOTION_BAD_INPUT, -1.0, 0
    for j in range(q0.shape[0]):
        if not (math.isfinite(q0[j]) and math.isfinite(q1[j])):
            return MOTION_BAD_INPUT, -1.0, 0
        if abs(q0[j]) > extents[j] or abs(q1[j]) > extents[j]:
            return MOTION_BEYOND_LEVERS, -1.0, 0
    top = pair_travel(q0, q1, levers, F, I, rates)
    steps = max(1, int(math.ceil(top / resolution)))  # noqa: RUF046 -- an int in numba too
    if steps + 1 > found.shape[0] or 2 * steps + 2 > queue.shape[0]:
        return MOTION_SCRATCH_SHORT, -1.0, steps
    motion_start(steps, ordered, found, queue, ctrl, tcur, continuous)
    code, t = check_motion_ca(
        q0, q1, rates, levers, steps, F, I, GF, GI, padding, found, queue, ivals, ctrl, tcur,
        undecided, out,
    )  # fmt: skip
    return code, t, steps


#: (m) what a seed state's distance bound must exceed the travel bound by: the caller's state
#: may differ from the motion's own at its fraction by the rounding of the interpolation
_SEED_SLACK = 1e-9


@nb.njit(**_INLINE)
def _seed_whole_motion(seed_t, rates, gaps, cache_t, cache_tau, cache_ok):
    """Mark in the pair cache every pair free along the whole motion by the distance bounds
    ``gaps`` (m) of the state at fraction ``seed_t``: a pair's distance shrinks by at most
    ``rates[p]`` over the whole motion, so by at most ``rates[p] * max(seed_t, 1 - seed_t)``
    between that state and any other of the motion."""
    reach = max(seed_t, 1.0 - seed_t)
    for p in range(gaps.shape[0]):
        if gaps[p] - _SEED_SLACK > rates[p] * reach:
            _remember(p, seed_t, _FAR, cache_t, cache_tau, cache_ok)


@nb.njit(**_NO_REFCOUNT)
def motion_compiled(
    q0, q1, levers, resolution, continuous, model, exact, padding, found, queue, ivals, ctrl,
    tcur, undecided, out, rates, work, clock, end_free, seed_t,
):  # fmt: skip
    """The whole check of the motion ``q0 -> q1`` for a compiled caller (a planner) that holds
    the unpacked model, the exact shapes and the scratch across motions: what
    :func:`motion_begin` and :func:`check_motion_ca` do, without their per-call unpacking and
    allocation. The exact shapes must cover every pair (``GF[0] > 0``), so that no state is
    left to coal. The joints must lie within the extents ``levers`` assume (the caller widens
    them first). Returns ``(code, t, steps)`` as :func:`motion_begin` does
    (MOTION_SCRATCH_SHORT: grow ``found`` and ``queue`` to ``steps + 1`` and ``2 * steps + 2``
    and call again).

    ``end_free``: the caller has just classified ``q1`` free with the same ``padding`` (the
    planners check a new end alone first, where most failing motions fail). A discrete check
    (``continuous`` False) then takes the end as a proven grid state and starts at the grid's
    midpoints, instead of evaluating the end a second time for its clearance: the same verdict
    (a discrete check is free exactly when every grid state is), one state fewer per motion.
    Measured on the seven MotionBenchMaker sets (the same trees and paths, states per plan
    with its shortening, mean): 8 % fewer on cage (2811 to 2583) and bookshelf_small, 2-3 % on
    the others; planning time 10-15 % less on cage and bookshelf_thin in one alternating A/B
    of min-of-8 CPU times, within the noise in another. The motion is then
    proven free continuously (``ctrl[CTRL_PROVEN]``) only when its other states' clearances
    cover it. Ignored by a continuous check, which needs the end's clearance.

    ``seed_t``: the fraction of the motion of a state the caller has just classified free with
    :func:`evaluate_state`, the same ``padding`` and the same ``work`` (its pairs' distance
    bounds are in ``work.gap``), or -1 for none. A pair whose bound there exceeds what the
    motion's travel bound (:func:`motion_rates`) lets it shrink anywhere along the motion is
    free along all of it and is not tested by any state of the check (the planners pass the
    end they checked alone, the shortcutter the midpoint).

    Compiled without reference counting, like :func:`_check_motion_core`: with it, taking the
    arrays out of the three tuples cost an atomic count per array, in and out, on every
    motion -- 11 % of the planner's checking time in a profile (perf) of MotionBenchMaker's
    motions."""
    return _grid_motion(
        q0, q1, levers, resolution, continuous, model, exact, True, padding, found, queue, ivals,
        ctrl, tcur, undecided, out, rates, work, clock, end_free, seed_t,
    )  # fmt: skip


@nb.njit(**_NO_REFCOUNT)
def _grid_motion(
    q0, q1, levers, resolution, continuous, model, exact, use_exact, padding, found, queue,
    ivals, ctrl, tcur, undecided, out, rates, work, clock, end_free, seed_t,
):  # fmt: skip
    """What :func:`motion_begin` and :func:`check_motion_ca` do for the motion ``q0 -> q1``
    (unordered, the start assumed free), on an unpacked model and scratch held across motions:
    :func:`motion_compiled` (``use_exact`` True) and each segment of :func:`path_segments`
    (MOTION_NEED_EXACT when ``use_exact`` is False and the spheres cannot decide a state).
    Returns ``(code, t, steps)`` as :func:`motion_begin` does; ``end_free`` and ``seed_t`` as
    in :func:`motion_compiled`."""
    # (the joint poses' scratch is free: every state computes its own)
    top = motion_rates(
        q0, q1, levers, model, rates, work.T, work.axes, work.contrib, work.body, work.mark
    )  # fmt: skip
    steps = max(1, int(math.ceil(top / resolution)))  # noqa: RUF046 -- an int in numba too
    if steps + 1 > found.shape[0] or 2 * steps + 2 > queue.shape[0]:
        return MOTION_SCRATCH_SHORT, -1.0, steps
    cache_ok = work.cache_ok
    for p in range(cache_ok.shape[0]):  # the pair cache holds for one motion only
        cache_ok[p] = False
    if seed_t >= 0.0:
        _seed_whole_motion(seed_t, rates, work.gap, work.cache_t, work.cache_tau, cache_ok)
    motion_start(steps, False, found, queue, ctrl, tcur, continuous)
    if end_free and not continuous:
        found[steps] = True  # (steps >= 1: grid state ``steps`` is the end)
        ctrl[_FOUND] += 1
        ctrl[_NEXT_K] = -1  # the bisection begins at the grid's midpoint
    code, t = _check_motion_core(
        q0, q1, rates, levers, steps, model, exact, use_exact, padding, found, queue, ivals,
        ctrl, tcur, undecided, out, work, clock,
    )  # fmt: skip
    return code, t, steps


@nb.njit(**_JIT)
def path_segments(P, k0, levers, extents, resolution, continuous, F, I, GF, GI, padding, counts):
    """Check the segments of the piecewise-linear path ``P`` (M, nq) from segment ``k0`` on,
    each one as :meth:`CollisionChecker.check_motion` checks a motion (unordered, its start
    taken as free: the start of the path is the caller's to check), in one compiled call: the
    checker's :meth:`~tamp.core.collision.CollisionChecker.check_path` called the motion check
    once per segment from Python, and a timed path's fine samples are hundreds of segments.

    Returns ``(k, code, t)``: the first segment ``k >= k0`` whose check did not end
    MOTION_FREE, with its code (MOTION_COLLIDING or MOTION_UNDECIDABLE at fraction ``t``;
    MOTION_NEED_EXACT when the exact shapes do not cover every pair and the spheres left a
    state undecided; MOTION_BEYOND_LEVERS when a joint is beyond ``extents``; MOTION_BAD_INPUT
    for a non-finite value or resolution), so that the caller checks that segment its own way
    and goes on from ``k + 1``; or ``(M - 1, MOTION_FREE, -1)`` when every segment is free.
    ``counts`` (2,) int64: ``[motions, states]`` checked in the segments found free are added
    to (the caller counts the segment it checks itself)."""
    M, nq = P.shape
    if not resolution > 0.0 or not math.isfinite(resolution):
        return k0, MOTION_BAD_INPUT, -1.0
    model = unpack_model(F, I)
    exact = unpack_exact(GF, GI)
    use_exact = GF[0] > 0.0
    work = make_scratch(model)
    clock = np.zeros(1, dtype=np.int64)
    size = 256
    found, queue, ivals, ctrl, tcur, undecided, out, rates = motion_work(
        model, size, 4 * size + 4096
    )
    for k in range(k0, M - 1):
        q0 = P[k]
        q1 = P[k + 1]
        for j in range(nq):
            if not (math.isfinite(q0[j]) and math.isfinite(q1[j])):
                return k, MOTION_BAD_INPUT, -1.0
            if abs(q0[j]) > extents[j] or abs(q1[j]) > extents[j]:
                return k, MOTION_BEYOND_LEVERS, -1.0
        while True:
            code, t, steps = _grid_motion(
                q0, q1, levers, resolution, continuous, model, exact, use_exact, padding, found,
                queue, ivals, ctrl, tcur, undecided, out, rates, work, clock, False, -1.0,
            )  # fmt: skip
            if code != MOTION_SCRATCH_SHORT:
                break
            size = max(2 * size, steps + 1)
            found = np.empty(size, dtype=np.bool_)
            queue = np.empty((2 * size + 2, 2), dtype=np.int64)
            ivals = np.empty((4 * size + 4096, 2))
        if code != MOTION_FREE:
            return k, code, t
        counts[0] += 1
        counts[1] += ctrl[CTRL_CHECKED]
    return M - 1, MOTION_FREE, -1.0


# --------------------------------------------------------------------------- exact geometry

_EXACT_INT_FIELDS = (
    "b_gkind", "b_gvert", "o_gkind", "o_gvert", "gadj_start", "gadj", "oadj_start", "oadj",
)  # fmt: skip
_EXACT_FLOAT_FIELDS = ("gverts", "b_gpose", "b_gparam", "overts", "o_gpose", "o_gparam")


def pack_exact(arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    """Pack the exact shapes for the compiled GJK (:mod:`tamp.core.collision.gjk_kernels`).

    Bodies (B): ``b_gkind`` (polytope, cylinder or box), ``b_gvert`` (B+1) offsets into
    ``gverts`` (polytope vertices in the body's geometry frame), ``b_gpose`` (B, 12) the
    geometry frame in the joint frame (rotation row-major, then translation), ``b_gparam``
    (B, 5): rounding radius or cylinder radius, cylinder half length, box half extents.
    Obstacles (O) likewise with ``o_*`` and ``overts``, posed in the world.
    """
    B = len(arrays["b_gkind"])
    O = len(arrays["o_gkind"])
    header = [
        B,
        O,
        len(arrays["gverts"]),
        len(arrays["overts"]),
        len(arrays["gadj_start"]),
        len(arrays["gadj"]),
        len(arrays["oadj_start"]),
        len(arrays["oadj"]),
    ]
    return _concat(arrays, header, _EXACT_INT_FIELDS, _EXACT_FLOAT_FIELDS, [0.0])


@nb.njit(**_JIT)
def unpack_exact(GF, GI):
    """The :class:`ExactModel` of the packed arrays ``GF``, ``GI`` (:func:`pack_exact`): views,
    no copy."""
    B, O, V, Vo = GI[0], GI[1], GI[2], GI[3]
    Ga, Ge, Oa, Oe = GI[4], GI[5], GI[6], GI[7]
    k = 8
    b_gkind = GI[k : k + B]
    k += B
    b_gvert = GI[k : k + B + 1]
    k += B + 1
    o_gkind = GI[k : k + O]
    k += O
    o_gvert = GI[k : k + O + 1]
    k += O + 1
    gadj_start = GI[k : k + Ga]
    k += Ga
    gadj = GI[k : k + Ge]
    k += Ge
    oadj_start = GI[k : k + Oa]
    k += Oa
    oadj = GI[k : k + Oe]
    f = 1
    gverts = GF[f : f + 3 * V].reshape((V, 3))
    f += 3 * V
    b_gpose = GF[f : f + 12 * B].reshape((B, 12))
    f += 12 * B
    b_gparam = GF[f : f + 5 * B].reshape((B, 5))
    f += 5 * B
    overts = GF[f : f + 3 * Vo].reshape((Vo, 3))
    f += 3 * Vo
    o_gpose = GF[f : f + 12 * O].reshape((O, 12))
    f += 12 * O
    o_gparam = GF[f : f + 5 * O].reshape((O, 5))
    return ExactModel(
        b_gkind, b_gvert, gverts, b_gpose, b_gparam, o_gkind, o_gvert, overts, o_gpose,
        o_gparam, gadj_start, gadj, oadj_start, oadj,
    )  # fmt: skip


@nb.njit(**_INLINE)
def _body_frame(T, joint, pose, R, t):
    """World rotation and translation of a body's geometry frame (``pose`` in the joint)."""
    if joint < 0:
        for r in range(3):
            for c in range(3):
                R[r, c] = pose[3 * r + c]
            t[r] = pose[9 + r]
        return
    A = T[joint]
    for r in range(3):
        for c in range(3):
            R[r, c] = A[r, 0] * pose[c] + A[r, 1] * pose[3 + c] + A[r, 2] * pose[6 + c]
        t[r] = A[r, 0] * pose[9] + A[r, 1] * pose[10] + A[r, 2] * pose[11] + A[r, 3]


@nb.njit(**_JIT)
def exact_pair_lower(p, model, exact, T, bound_w, padding, fs, bs, enough):
    """A certified lower bound (m) on the distance of pair ``p`` minus ``padding``, by GJK on
    the exact shapes; <= 0 means colliding (or too close to prove apart). ``fs`` (>= 57 floats)
    and ``bs`` (>= 7 bools) are scratch; GJK stops once the bound (minus padding) reaches
    ``enough`` (m). Against a box GJK's first direction is from the box's point nearest to
    the body's bounding-sphere centre to that centre (nearly the pair's separating direction
    when the box is a wall or a shelf), not between the two bounding spheres' centres."""
    b_joint, o_bound, p_a, p_b, p_kind, o_kind, o_X_OW, o_param = (
        model.b_joint,
        model.o_bound,
        model.p_a,
        model.p_b,
        model.p_kind,
        model.o_kind,
        model.o_X_OW,
        model.o_param,
    )
    (b_gkind, b_gvert, gverts, b_gpose, b_gparam, o_gkind, o_gvert, overts, o_gpose,
     o_gparam, gadj_start, gadj, oadj_start, oadj) = exact  # fmt: skip
    a = p_a[p]
    other = p_b[p]
    Ra = fs[27:36].reshape((3, 3))
    ta = fs[36:39]
    Rb = fs[39:48].reshape((3, 3))
    tb = fs[48:51]
    cab = fs[51:54]
    _body_frame(T, b_joint[a], b_gpose[a], Ra, ta)
    h3a = b_gparam[a, 2:5]
    if p_kind[p] == 1:
        _body_frame(T, b_joint[other], b_gpose[other], Rb, tb)
        for i in range(3):
            cab[i] = bound_w[a, i] - bound_w[other, i]
        d = gk.gjk_lower_bound(
            b_gkind[a], Ra, ta, gverts, b_gvert[a], b_gvert[a + 1], gadj_start, gadj,
            b_gparam[a, 0], b_gparam[a, 1], h3a, b_gkind[other], Rb, tb, gverts,
            b_gvert[other], b_gvert[other + 1], gadj_start, gadj, b_gparam[other, 0],
            b_gparam[other, 1], b_gparam[other, 2:5], cab, fs, bs, enough + padding,
        )  # fmt: skip
    else:
        _body_frame(T, -1, o_gpose[other], Rb, tb)
        direction = False
        if o_kind[other] == 0:
            # the box's point nearest to the centre (box frame: clamped to the half sizes)
            x, y, z = _in_obstacle_frame(bound_w, a, other, o_X_OW)
            dx = x - min(max(x, -o_param[other, 0]), o_param[other, 0])
            dy = y - min(max(y, -o_param[other, 1]), o_param[other, 1])
            dz = z - min(max(z, -o_param[other, 2]), o_param[other, 2])
            # back to the world frame (a direction: the rotation's transpose)
            X = o_X_OW[other]
            for i in range(3):
                cab[i] = X[0, i] * dx + X[1, i] * dy + X[2, i] * dz
            direction = cab[0] * cab[0] + cab[1] * cab[1] + cab[2] * cab[2] > 1e-18
        if not direction:  # (the centre inside the box, or another shape)
            for i in range(3):
                cab[i] = bound_w[a, i] - o_bound[other, i]
        d = gk.gjk_lower_bound(
            b_gkind[a], Ra, ta, gverts, b_gvert[a], b_gvert[a + 1], gadj_start, gadj,
            b_gparam[a, 0], b_gparam[a, 1], h3a, o_gkind[other], Rb, tb, overts,
            o_gvert[other], o_gvert[other + 1], oadj_start, oadj, o_gparam[other, 0],
            o_gparam[other, 1], o_gparam[other, 2:5], cab, fs, bs, enough + padding, direction,
        )  # fmt: skip
    return d - padding


# compiled code above calls other modules' (numba's cache would keep an old copy of it)
jit_cache.refresh(__name__, (fk, gk))
