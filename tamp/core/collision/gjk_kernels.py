"""Compiled GJK distance between convex shapes, for the pairs the sphere filter cannot decide.

Coal answers these pairs exactly too, but each call from Python costs tens of microseconds in
overhead, and continuous motion checks ask for many of them; this kernel answers in the same
compiled loop. Coal stays the independent reference (``CollisionChecker.is_valid_exact``), and
the tests compare the two.

Gilbert, Johnson and Keerthi, "A fast procedure for computing the distance between complex
objects in three-dimensional space", IEEE J. Robotics and Automation 1988; the closest points
on simplices follow Ericson, "Real-Time Collision Detection" (2005), 5.1.

:func:`gjk_lower_bound` returns a **certified lower bound** on the distance: GJK's iterate ``v``
is a point of the Minkowski difference A - B, and the support point ``w`` in direction ``-v``
proves every point ``x`` of A - B satisfies ``x . v >= w . v``, so the distance is at least
``(w . v) / |v|``. A result <= 0 means "intersecting, or too close to tell" -- callers count it
as a collision, which is the safe side.

Shapes, each placed by a rotation ``R`` (3, 3) and translation ``t`` (3,) in the world:

- kind 0, a polytope: ``verts`` (V, 3) in its own frame, Minkowski-summed with a ball of
  ``radius`` (0 for a plain hull; a sphere is one vertex with a radius; a capsule two);
- kind 1, a cylinder about its z axis: ``radius`` and ``half`` (half length);
- kind 2, a box: half extents ``half3``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

_JIT = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
_INLINE = {**_JIT, "inline": "always"}

POLYTOPE = 0
CYLINDER = 1
BOX = 2


@nb.njit(**_INLINE)
def _dot(a0, a1, a2, b0, b1, b2):
    return a0 * b0 + a1 * b1 + a2 * b2


@nb.njit(**_JIT)
def support(kind, R, t, verts, v0, v1, adj_start, adj, hint, radius, half, half3, d, out):
    """World support point of a shape in direction ``d`` into ``out`` (3,); returns the
    polytope vertex used (the hint for the next call), or -1.

    A polytope with an edge graph (``adj_start``/``adj``, CSR over vertex indices) climbs from
    ``hint`` to the vertex furthest along ``d`` -- on a convex polytope a vertex no neighbour
    improves on is the furthest -- otherwise every vertex is tried."""
    # the direction in the shape's frame
    lx = R[0, 0] * d[0] + R[1, 0] * d[1] + R[2, 0] * d[2]
    ly = R[0, 1] * d[0] + R[1, 1] * d[1] + R[2, 1] * d[2]
    lz = R[0, 2] * d[0] + R[1, 2] * d[1] + R[2, 2] * d[2]
    k_best = -1
    if kind == POLYTOPE:
        if adj_start.shape[0] > v1 and v1 - v0 > 8 and hint >= v0 and hint < v1:
            k_best = hint
            best = verts[k_best, 0] * lx + verts[k_best, 1] * ly + verts[k_best, 2] * lz
            improved = True
            while improved:
                improved = False
                for e in range(adj_start[k_best], adj_start[k_best + 1]):
                    # (unsigned: see the note on the hot loops' indices, kernels.py)
                    k = adj[np.uint64(e)]
                    uk = np.uint64(k)
                    s = verts[uk, 0] * lx + verts[uk, 1] * ly + verts[uk, 2] * lz
                    if s > best:
                        best = s
                        k_best = k
                        improved = True
        else:
            best = -1e300
            k_best = v0
            for k in range(v0, v1):
                uk = np.uint64(k)
                s = verts[uk, 0] * lx + verts[uk, 1] * ly + verts[uk, 2] * lz
                if s > best:
                    best = s
                    k_best = k
        px, py, pz = verts[k_best, 0], verts[k_best, 1], verts[k_best, 2]
        if radius > 0.0:
            n = math.sqrt(lx * lx + ly * ly + lz * lz)
            if n > 0.0:
                px += radius * lx / n
                py += radius * ly / n
                pz += radius * lz / n
    elif kind == CYLINDER:
        r = math.sqrt(lx * lx + ly * ly)
        if r > 0.0:
            px = radius * lx / r
            py = radius * ly / r
        else:
            px = 0.0
            py = 0.0
        pz = half if lz >= 0.0 else -half
    else:
        px = half3[0] if lx >= 0.0 else -half3[0]
        py = half3[1] if ly >= 0.0 else -half3[1]
        pz = half3[2] if lz >= 0.0 else -half3[2]
    out[0] = R[0, 0] * px + R[0, 1] * py + R[0, 2] * pz + t[0]
    out[1] = R[1, 0] * px + R[1, 1] * py + R[1, 2] * pz + t[1]
    out[2] = R[2, 0] * px + R[2, 1] * py + R[2, 2] * pz + t[2]
    return k_best


@nb.njit(**_JIT)
def _closest_segment(W, v):
    """Closest point to the origin on segment W[0]W[1]; reduces W; returns the count."""
    ax, ay, az = W[0, 0], W[0, 1], W[0, 2]
    ex, ey, ez = W[1, 0] - ax, W[1, 1] - ay, W[1, 2] - az
    den = ex * ex + ey * ey + ez * ez
    s = -(ax * ex + ay * ey + az * ez) / den if den > 0.0 else 0.0
    if s <= 0.0:
        v[0], v[1], v[2] = ax, ay, az
        return 1
    if s >= 1.0:
        v[0], v[1], v[2] = W[1, 0], W[1, 1], W[1, 2]
        W[0, 0], W[0, 1], W[0, 2] = W[1, 0], W[1, 1], W[1, 2]
        return 1
    v[0], v[1], v[2] = ax + s * ex, ay + s * ey, az + s * ez
    return 2


@nb.njit(**_JIT)
def _closest_triangle(a, b, c, v, keep):
    """Closest point to the origin on triangle abc (Ericson 5.1.5) into ``v``; ``keep`` marks
    the vertices of the feature it lies on. Returns the squared distance."""
    abx, aby, abz = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    acx, acy, acz = c[0] - a[0], c[1] - a[1], c[2] - a[2]
    # p = origin, so ap = -a
    d1 = -(abx * a[0] + aby * a[1] + abz * a[2])
    d2 = -(acx * a[0] + acy * a[1] + acz * a[2])
    keep[0] = keep[1] = keep[2] = False
    if d1 <= 0.0 and d2 <= 0.0:
        v[0], v[1], v[2] = a[0], a[1], a[2]
        keep[0] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    d3 = -(abx * b[0] + aby * b[1] + abz * b[2])
    d4 = -(acx * b[0] + acy * b[1] + acz * b[2])
    if d3 >= 0.0 and d4 <= d3:
        v[0], v[1], v[2] = b[0], b[1], b[2]
        keep[1] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        s = d1 / (d1 - d3)
        v[0], v[1], v[2] = a[0] + s * abx, a[1] + s * aby, a[2] + s * abz
        keep[0] = keep[1] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    d5 = -(abx * c[0] + aby * c[1] + abz * c[2])
    d6 = -(acx * c[0] + acy * c[1] + acz * c[2])
    if d6 >= 0.0 and d5 <= d6:
        v[0], v[1], v[2] = c[0], c[1], c[2]
        keep[2] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        s = d2 / (d2 - d6)
        v[0], v[1], v[2] = a[0] + s * acx, a[1] + s * acy, a[2] + s * acz
        keep[0] = keep[2] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        s = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        v[0] = b[0] + s * (c[0] - b[0])
        v[1] = b[1] + s * (c[1] - b[1])
        v[2] = b[2] + s * (c[2] - b[2])
        keep[1] = keep[2] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    den = va + vb + vc
    if den == 0.0:  # degenerate triangle: fall back to its first vertex
        v[0], v[1], v[2] = a[0], a[1], a[2]
        keep[0] = True
        return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    s = vb / den
    u = vc / den
    v[0] = a[0] + abx * s + acx * u
    v[1] = a[1] + aby * s + acy * u
    v[2] = a[2] + abz * s + acz * u
    keep[0] = keep[1] = keep[2] = True
    return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]


@nb.njit(**_JIT)
def _reduce(W, n, keep):
    m = 0
    for i in range(n):
        if keep[i]:
            W[m, 0], W[m, 1], W[m, 2] = W[i, 0], W[i, 1], W[i, 2]
            m += 1
    return m


@nb.njit(**_JIT)
def _outside(a, b, c, d):
    """Whether the origin and ``d`` lie on opposite sides of the plane abc."""
    nx = (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1])
    ny = (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2])
    nz = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    sign_o = -(nx * a[0] + ny * a[1] + nz * a[2])
    sign_d = nx * (d[0] - a[0]) + ny * (d[1] - a[1]) + nz * (d[2] - a[2])
    return sign_o * sign_d < 0.0


@nb.njit(**_JIT)
def _closest_simplex(W, n, v, keep3, keep4, tmp):
    """Closest point on the simplex W[:n] to the origin into ``v``; reduces W to the feature's
    vertices and returns their count (4 when the origin is inside a tetrahedron)."""
    if n == 1:
        v[0], v[1], v[2] = W[0, 0], W[0, 1], W[0, 2]
        return 1
    if n == 2:
        return _closest_segment(W, v)
    if n == 3:
        _closest_triangle(W[0], W[1], W[2], v, keep3)
        return _reduce(W, 3, keep3)
    # tetrahedron: the closest face the origin is outside of; none means the origin is inside
    # (a flat tetrahedron has no inside: then every face is a candidate)
    ex = (W[1, 0] - W[0, 0], W[1, 1] - W[0, 1], W[1, 2] - W[0, 2])
    ey = (W[2, 0] - W[0, 0], W[2, 1] - W[0, 1], W[2, 2] - W[0, 2])
    ez = (W[3, 0] - W[0, 0], W[3, 1] - W[0, 1], W[3, 2] - W[0, 2])
    volume = (
        ex[0] * (ey[1] * ez[2] - ey[2] * ez[1])
        - ex[1] * (ey[0] * ez[2] - ey[2] * ez[0])
        + ex[2] * (ey[0] * ez[1] - ey[1] * ez[0])
    )
    scale = max(
        ex[0] * ex[0] + ex[1] * ex[1] + ex[2] * ex[2],
        ey[0] * ey[0] + ey[1] * ey[1] + ey[2] * ey[2],
        ez[0] * ez[0] + ez[1] * ez[1] + ez[2] * ez[2],
    )
    flat = abs(volume) <= 1e-9 * scale * math.sqrt(scale)
    best = 1e300
    faces = ((0, 1, 2, 3), (0, 1, 3, 2), (0, 2, 3, 1), (1, 2, 3, 0))
    found = False
    for f in faces:
        i, j, k, o = f
        if flat or _outside(W[i], W[j], W[k], W[o]):
            d = _closest_triangle(W[i], W[j], W[k], tmp, keep3)
            if d < best:
                best = d
                found = True
                v[0], v[1], v[2] = tmp[0], tmp[1], tmp[2]
                for m in range(4):
                    keep4[m] = False
                keep4[i] = keep3[0]
                keep4[j] = keep3[1]
                keep4[k] = keep3[2]
    if not found:
        return 4
    return _reduce(W, 4, keep4)


#: GJK stops once its iterate ``v`` (a point of A - B, so ``|v|`` is at least the distance) is
#: within this (m) of the certified lower bound: the bound is then within a micrometre of the
#: distance. Until it converged to 1e-12 of the distance it took, on MotionBenchMaker's cage
#: (the arm's hulls of 102-260 vertices against thin walls), 10.3 iterations per call in the
#: planner's checks on average; with this 7.0 (1e-5 and 1e-4 m: 6.99 and 6.93). On the seven
#: MotionBenchMaker sets 697 of the 700 plans checked the same states as before, the other
#: three 2 to 6 more or fewer, and every path came out as long as before.
TOLERANCE = 1e-6


@nb.njit(**_JIT)
def gjk_lower_bound(
    ka, Ra, ta, verts_a, a0, a1, adj_start_a, adj_a, ra, ha, h3a,
    kb, Rb, tb, verts_b, b0, b1, adj_start_b, adj_b, rb, hb, h3b, cab, fs, bs, enough=1e300,
    cab_is_direction=False,
):  # fmt: skip
    """A certified lower bound (m) on the distance between shapes A and B (see the module
    docstring), within :data:`TOLERANCE` of it when the search runs to its end; <= 0 when they
    intersect or GJK cannot prove them apart. ``cab`` (3,) is any point of A - B (the
    difference of two interior points) to start from. ``fs`` (>= 27 floats) and ``bs`` (>= 7
    bools) are scratch space: the function allocates nothing, because the collision kernels
    call it from code compiled without reference counting, where numba refuses allocations.
    The search stops as soon as the bound reaches ``enough`` (m): a caller that only needs to
    know the shapes are that far apart gets its answer early. With ``cab_is_direction``,
    ``cab`` is only the first search direction (any nonzero vector: the bound along it is
    certified all the same), not a point of A - B: the first iteration then does not test for
    convergence, which needs ``|v|`` to be at least the distance."""
    v = fs[0:3]
    W = fs[3:15].reshape((4, 3))
    d = fs[15:18]
    sa = fs[18:21]
    sb = fs[21:24]
    tmp = fs[24:27]
    keep3 = bs[0:3]
    keep4 = bs[3:7]
    v[0], v[1], v[2] = cab[0], cab[1], cab[2]
    if v[0] * v[0] + v[1] * v[1] + v[2] * v[2] < 1e-24:
        v[0] = 1.0
    n = 0
    lower = 0.0
    hint_a = a0
    hint_b = b0
    for _ in range(128):
        vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        if vv < 1e-24:
            return 0.0  # touching or intersecting
        # support of A - B in direction -v
        d[0], d[1], d[2] = -v[0], -v[1], -v[2]
        hint_a = support(
            ka, Ra, ta, verts_a, a0, a1, adj_start_a, adj_a, hint_a, ra, ha, h3a, d, sa
        )
        d[0], d[1], d[2] = v[0], v[1], v[2]
        hint_b = support(
            kb, Rb, tb, verts_b, b0, b1, adj_start_b, adj_b, hint_b, rb, hb, h3b, d, sb
        )
        wx, wy, wz = sa[0] - sb[0], sa[1] - sb[1], sa[2] - sb[2]
        vw = v[0] * wx + v[1] * wy + v[2] * wz
        norm_v = math.sqrt(vv)
        if vw > 0.0 and vw / norm_v > lower:
            lower = vw / norm_v
            if lower >= enough:
                return lower
        # converged: |v| - w.v/|v|, how far the bound can still rise, is within TOLERANCE
        # (this implies the former 1e-12 of |v| for any |v| up to a million metres)
        if vv - vw <= TOLERANCE * norm_v and not (cab_is_direction and n == 0):
            return lower
        # w already in the simplex: no progress possible
        for i in range(n):
            dx, dy, dz = W[i, 0] - wx, W[i, 1] - wy, W[i, 2] - wz
            if dx * dx + dy * dy + dz * dz < 1e-24:
                return lower
        W[n, 0], W[n, 1], W[n, 2] = wx, wy, wz
        n += 1
        n = _closest_simplex(W, n, v, keep3, keep4, tmp)
        if n == 4:
            return 0.0  # the origin is inside: intersecting
    return lower
