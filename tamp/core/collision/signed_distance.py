"""Signed distances between the robot's bodies and the obstacles, with their joint gradients.

For trajectory optimisation (:mod:`tamp.motion.trajopt`) and clearance costs
(:mod:`tamp.motion.costs`): for every pair a :class:`~tamp.core.collision.CollisionChecker`
checks (robot link hull or attached object against a world object, and robot body against robot
body), coal's signed distance ``d`` (m; negative when the bodies penetrate) with the nearest
points ``p_WA``, ``p_WB`` and the unit normal ``n_W`` from A to B, all in the world frame, and
the gradient of ``d`` with respect to the joint vector,

    ∂d/∂q = n_Wᵀ (J_B(p_WB) − J_A(p_WA)),

where ``J_X(p)`` is the (3, nq) translational Jacobian of the point ``p`` fixed to body X,
built from pinocchio's joint Jacobians (world-aligned axes): ``J_X(p) = J_v − [p − o]ₓ J_ω``
for the body's joint origin ``o``. This is the linearisation TrajOpt uses (Schulman et al.,
"Finding Locally Optimal, Collision-Free Trajectories with Sequential Convex Optimization",
RSS 2013, section IV).

Speed: a cheap lower bound on every pair's distance (spheres covering each robot body, from
:func:`tamp.core.collision.sphere_model.outer_spheres`, against the other body's spheres or against
the oriented bounding box of a world object) is computed for many joint vectors at once in a
compiled kernel; only pairs whose bound is below the caller's ``cutoff`` go to coal. Distances are
reported minus the checker's ``padding``, so ``d < 0`` exactly when the checker calls the pair
colliding.
"""

from __future__ import annotations

import functools
import math
import weakref
from dataclasses import dataclass

import numba as nb
import numpy as np

from tamp.core import fk_kernels, jit_cache
from tamp.core.collision import CollisionChecker
from tamp.core.fk_kernels import joint_poses
from tamp.errors import InputError

__all__ = ["Contacts", "PairDistance", "SignedDistanceModel", "distance_model_for"]


@dataclass(frozen=True)
class PairDistance:
    """Signed distance of one checked pair at one joint vector.

    ``pair`` indexes :attr:`CollisionChecker.pair_names`; ``distance`` in m (negative when
    penetrating, minus the checker's padding); ``p_WA``, ``p_WB`` the nearest (witness) points
    and ``n_W`` the unit normal from A to B, in the world frame: moving body A along ``n_W``
    decreases the distance.
    """

    pair: int
    name_a: str
    name_b: str
    distance: float
    p_WA: np.ndarray
    p_WB: np.ndarray
    n_W: np.ndarray


@dataclass(frozen=True)
class Contacts:
    """Signed distances of many (state, pair) combinations, as arrays of length C.

    ``state`` indexes the rows of the joint vectors they were measured at, ``pair`` the
    checker's pairs, ``distance`` (m), ``p_WA``, ``p_WB``, ``n_W`` (C, 3) as in
    :class:`PairDistance`.
    """

    state: np.ndarray
    pair: np.ndarray
    distance: np.ndarray
    p_WA: np.ndarray
    p_WB: np.ndarray
    n_W: np.ndarray

    def __len__(self) -> int:
        return int(self.state.size)

    def subset(self, index: np.ndarray) -> Contacts:
        """The contacts at ``index`` (an index or boolean array)."""
        return Contacts(
            self.state[index],
            self.pair[index],
            self.distance[index],
            self.p_WA[index],
            self.p_WB[index],
            self.n_W[index],
        )


_JIT = {"cache": True, "nogil": True, "error_model": "numpy"}

#: Largest radius (m) of the spheres that cover a robot body for the distance bounds.
SPHERE_RADIUS = 0.06


@nb.njit(**_JIT)
def _bounds_kernel(
    Q, j_parent, j_place, j_axis, j_kind, g_joint, g_centre, g_radius, g_first, s_centre,
    s_radius, pa, pb, box, box_R, box_h, padding, cutoff, out,
):  # fmt: skip
    """Lower bounds (S, P) of the pairs' signed distances into ``out`` (see lower_bounds)."""
    n_states = Q.shape[0]
    n_geoms = g_joint.shape[0]
    n_spheres = s_radius.shape[0]
    T = np.empty((Q.shape[1], 4, 4))
    C = np.empty((n_geoms, 3))
    S = np.empty((n_spheres, 3))
    for s in range(n_states):
        joint_poses(Q[s], j_parent, j_place, j_axis, j_kind, T)
        for g in range(n_geoms):
            j = g_joint[g]
            if j < 0:
                for r in range(3):
                    C[g, r] = g_centre[g, r]
                for k in range(g_first[g], g_first[g + 1]):
                    for r in range(3):
                        S[k, r] = s_centre[k, r]
            else:
                R = T[j]
                c = g_centre[g]
                for r in range(3):
                    C[g, r] = R[r, 0] * c[0] + R[r, 1] * c[1] + R[r, 2] * c[2] + R[r, 3]
                for k in range(g_first[g], g_first[g + 1]):
                    c = s_centre[k]
                    for r in range(3):
                        S[k, r] = R[r, 0] * c[0] + R[r, 1] * c[1] + R[r, 2] * c[2] + R[r, 3]
        for p in range(pa.shape[0]):
            a = pa[p]
            b = pb[p]
            if box[p]:
                # spheres of A against the oriented box of the (static) obstacle B; the signed
                # distance of a point to a box is negative inside, which keeps the bound valid
                # for penetrations
                Rb = box_R[b]
                h = box_h[b]
                d_single = _point_box(C[a], C[b], Rb, h) - g_radius[a]
                d_multi = np.inf
                if d_single - padding >= cutoff:
                    out[s, p] = d_single - padding
                    continue
                for k in range(g_first[a], g_first[a + 1]):
                    d = _point_box(S[k], C[b], Rb, h) - s_radius[k]
                    if d < d_multi:
                        d_multi = d
            else:
                dx = C[a, 0] - C[b, 0]
                dy = C[a, 1] - C[b, 1]
                dz = C[a, 2] - C[b, 2]
                d_single = math.sqrt(dx * dx + dy * dy + dz * dz) - g_radius[a] - g_radius[b]
                d_multi = np.inf
                if d_single - padding >= cutoff:
                    out[s, p] = d_single - padding
                    continue
                for i in range(g_first[a], g_first[a + 1]):
                    for k in range(g_first[b], g_first[b + 1]):
                        dx = S[i, 0] - S[k, 0]
                        dy = S[i, 1] - S[k, 1]
                        dz = S[i, 2] - S[k, 2]
                        d = math.sqrt(dx * dx + dy * dy + dz * dz) - s_radius[i] - s_radius[k]
                        if d < d_multi:
                            d_multi = d
            # A union of spheres bounds positive distances only; one covering sphere per body
            # bounds any signed distance (separating the spheres separates the bodies).
            bound = d_multi if d_multi > 0.0 else min(d_single, 0.0)
            out[s, p] = max(bound, d_single) - padding


@nb.njit(**_JIT)
def _point_box(p, centre, R, h):
    """Signed distance (m) of point ``p`` to the box (centre, axes R, half extents h)."""
    dx = p[0] - centre[0]
    dy = p[1] - centre[1]
    dz = p[2] - centre[2]
    outside = 0.0
    inside = -np.inf
    for r in range(3):
        e = abs(R[0, r] * dx + R[1, r] * dy + R[2, r] * dz) - h[r]
        if e > 0.0:
            outside += e * e
        if e > inside:
            inside = e
    return math.sqrt(outside) if outside > 0.0 else inside


@functools.lru_cache(maxsize=256)
def _cover(vertices_bytes: bytes, count: int, max_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Covering spheres (centres, radii) of the hull of the vertices, cached (robot bodies
    are the same in every checker)."""
    from tamp.core.collision.sphere_model import outer_spheres

    vertices = np.frombuffer(vertices_bytes, dtype=float).reshape(count, 3)
    cover = outer_spheres(vertices, max_radius=max_radius)
    return cover.centres, cover.radii


def _geometry_vertices(geometry) -> np.ndarray | None:
    """Vertices (N, 3) of a coal convex geometry in its own frame, or None for others."""
    points = getattr(geometry, "points", None)
    if points is None or not callable(points):
        return None
    vertices = np.asarray(points(), dtype=float)
    return vertices if vertices.ndim == 2 and len(vertices) >= 4 else None


class SignedDistanceModel:
    """Signed distances and gradients for the pairs of ``checker``; see the module docstring.

    Holds its own pinocchio ``Data`` and ``GeometryData`` (the checker's are not touched). Not
    thread-safe; use one per thread (:func:`distance_model_for` gives one per checker).
    """

    def __init__(self, checker: CollisionChecker) -> None:
        import coal
        import pinocchio as pin

        self._pin = pin
        self._lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        self.checker = checker
        self.robot = checker.robot
        self._model = checker.robot.model
        self._data = self._model.createData()
        gm = checker.geometry_model
        self._gm = gm
        gd = pin.GeometryData(gm)
        for request in gd.distanceRequests:
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
            request.gjk_tolerance = 1e-8
            request.enable_signed_distance = True
        self._gd = gd
        self.padding = float(checker.padding)
        #: Names of the checked pairs, as the checker gives them.
        self.pair_names: list[tuple[str, str]] = checker.pair_names
        obstacle_names = set(checker.scene.objects)

        n_geoms = len(gm.geometryObjects)
        g_joint = np.array([int(g.parentJoint) for g in gm.geometryObjects], dtype=np.int64)
        # Bounding sphere (centre in the joint frame, radius) and oriented box (axes and half
        # extents in the joint frame) of every geometry, from coal's local bounding box.
        centre = np.zeros((n_geoms, 3))
        radius = np.zeros(n_geoms)
        box_R = np.zeros((n_geoms, 3, 3))
        box_h = np.zeros((n_geoms, 3))
        is_obstacle = np.zeros(n_geoms, dtype=bool)
        for k, g in enumerate(gm.geometryObjects):
            geometry = g.geometry
            geometry.computeLocalAABB()
            lo = np.array(geometry.aabb_local.min_)
            hi = np.array(geometry.aabb_local.max_)
            X_JG = np.array(g.placement.homogeneous)
            centre[k] = X_JG[:3, :3] @ (0.5 * (lo + hi)) + X_JG[:3, 3]
            radius[k] = 0.5 * float(np.linalg.norm(hi - lo))
            box_R[k] = X_JG[:3, :3]
            box_h[k] = 0.5 * (hi - lo)
            is_obstacle[k] = g.name in obstacle_names and g.parentJoint == 0
        # Covering spheres of each moving body (convex hulls), in the joint frame; other
        # bodies use their one bounding sphere.
        first = [0]
        s_centre: list[np.ndarray] = []
        s_radius: list[np.ndarray] = []
        for k, g in enumerate(gm.geometryObjects):
            vertices = None if is_obstacle[k] else _geometry_vertices(g.geometry)
            if vertices is not None:
                vertices = np.ascontiguousarray(vertices, dtype=float)
                centres, radii = _cover(vertices.tobytes(), len(vertices), SPHERE_RADIUS)
                X_JG = np.array(g.placement.homogeneous)
                s_centre.append(centres @ X_JG[:3, :3].T + X_JG[:3, 3])
                s_radius.append(radii)
            else:
                s_centre.append(centre[k][None, :])
                s_radius.append(radius[k : k + 1])
            first.append(first[-1] + len(s_radius[-1]))
        pairs = [(int(p.first), int(p.second)) for p in gm.collisionPairs]
        if len(pairs) != len(self.pair_names):
            raise InputError("collision checker: pair names and geometry pairs differ in number")
        self._pa = np.array([a for a, _ in pairs], dtype=np.int64)
        self._pb = np.array([b for _, b in pairs], dtype=np.int64)
        #: (P,) bool: pair k is robot-robot (robot links and attached objects only).
        self.is_self = ~is_obstacle[self._pb] & ~is_obstacle[self._pa]
        #: (P,) pinocchio joint of each pair's bodies A and B (0 for a body fixed in the world).
        self.joint_a = g_joint[self._pa]
        self.joint_b = g_joint[self._pb]
        self._g_joint = g_joint
        self._kernel = (
            g_joint - 1,
            np.ascontiguousarray(centre),
            radius,
            np.array(first, dtype=np.int64),
            np.ascontiguousarray(np.concatenate(s_centre)),
            np.concatenate(s_radius),
            self._pa,
            self._pb,
            is_obstacle[self._pb],
            np.ascontiguousarray(box_R),
            box_h,
        )
        self._placed_q: np.ndarray | None = None

    @property
    def num_pairs(self) -> int:
        """Number of checked pairs P."""
        return len(self.pair_names)

    # ------------------------------------------------------------------ bounds

    def lower_bounds(self, Q: np.ndarray, cutoff: float = math.inf) -> np.ndarray:
        """(S, P) lower bounds (m) on every pair's signed distance for the rows of ``Q`` (S, nq).

        Bounds are tightened only for pairs that may be closer than ``cutoff`` (m); the others
        get a cheaper bound that is at least ``cutoff``.

        Robot bodies are covered by spheres, a world object by its oriented bounding box; for a
        pair that may penetrate the bound uses one covering sphere per body, which bounds the
        penetration depth too.
        """
        Q = self.robot.check_batch(np.atleast_2d(Q))
        out = np.empty((len(Q), self.num_pairs))
        _bounds_kernel(
            Q, *self.robot.kernel_arrays, *self._kernel, self.padding, float(cutoff), out
        )
        return out

    # ------------------------------------------------------------------ distances

    def _place(self, q: np.ndarray) -> None:
        self._pin.updateGeometryPlacements(self._model, self._data, self._gm, self._gd, q)
        self._placed_q = np.array(q)

    def _measure(self, k: int) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """(d, p_WA, p_WB, n_W) of pair ``k`` at the placed state."""
        result = self._pin.computeDistance(self._gm, self._gd, int(k))
        d = float(result.min_distance) - self.padding
        p_a = np.array(result.getNearestPoint1())
        p_b = np.array(result.getNearestPoint2())
        n = np.array(result.normal)
        norm = math.sqrt(float(n @ n))
        if norm > 1e-12:
            n /= norm
        else:  # degenerate normal (touching points): use the witness points' direction
            diff = p_b - p_a
            length = math.sqrt(float(diff @ diff))
            n = diff / length if length > 1e-12 else np.array([0.0, 0.0, 1.0])
            if d < 0:
                n = -n
        return d, p_a, p_b, n

    def contacts(
        self,
        Q: np.ndarray,
        *,
        cutoff: float,
        include_self: bool = True,
        bounds: np.ndarray | None = None,
    ) -> Contacts:
        """Every (state, pair) of ``Q`` (S, nq) whose signed distance is below ``cutoff`` (m).

        ``bounds`` are precomputed :meth:`lower_bounds` of ``Q``. Rows of the result are sorted
        by state, then pair.
        """
        Q = self.robot.check_batch(np.atleast_2d(Q))
        if not math.isfinite(cutoff) and cutoff > 0:
            bounds = np.full((len(Q), self.num_pairs), -np.inf)
        elif bounds is None:
            bounds = self.lower_bounds(Q, cutoff)
        mask = bounds < cutoff
        if not include_self:
            mask &= ~self.is_self[None, :]
        states, pairs = np.nonzero(mask)
        keep_s, keep_p, dist, pa, pb, nn = [], [], [], [], [], []
        last = -1
        for s, k in zip(states.tolist(), pairs.tolist(), strict=True):
            if s != last:
                self._place(Q[s])
                last = s
            d, p_a, p_b, n = self._measure(k)
            if d < cutoff:
                keep_s.append(s)
                keep_p.append(k)
                dist.append(d)
                pa.append(p_a)
                pb.append(p_b)
                nn.append(n)
        if not keep_s:
            empty = np.zeros((0, 3))
            return Contacts(
                np.zeros(0, np.intp), np.zeros(0, np.intp), np.zeros(0), empty, empty, empty
            )
        return Contacts(
            np.array(keep_s, dtype=np.intp),
            np.array(keep_p, dtype=np.intp),
            np.array(dist),
            np.array(pa),
            np.array(pb),
            np.array(nn),
        )

    def distances(
        self, q: np.ndarray, *, cutoff: float = math.inf, include_self: bool = True
    ) -> list[PairDistance]:
        """Signed distances at ``q`` of every pair closer than ``cutoff`` (m), nearest first."""
        q = self.robot.check_q(q)
        found = self.contacts(q[None, :], cutoff=cutoff, include_self=include_self)
        out = [self._pair_distance(found, i) for i in range(len(found))]
        out.sort(key=lambda d: d.distance)
        return out

    def pair_distance(self, q: np.ndarray, pair: int) -> PairDistance:
        """The signed distance of one pair (an index into :attr:`pair_names`) at ``q``."""
        if self._placed_q is None or not np.array_equal(self._placed_q, q):
            self._place(self.robot.check_q(q))
        d, p_a, p_b, n = self._measure(pair)
        a, b = self.pair_names[pair]
        return PairDistance(int(pair), a, b, d, p_a, p_b, n)

    def _pair_distance(self, found: Contacts, i: int) -> PairDistance:
        k = int(found.pair[i])
        a, b = self.pair_names[k]
        return PairDistance(
            k, a, b, float(found.distance[i]), found.p_WA[i], found.p_WB[i], found.n_W[i]
        )

    def min_distance(
        self,
        q: np.ndarray,
        *,
        cutoff: float = math.inf,
        include_self: bool = True,
        bounds: np.ndarray | None = None,
    ) -> PairDistance | None:
        """The nearest pair at ``q`` if it is closer than ``cutoff`` (m), else None.

        Branch and bound: pairs are measured in the order of their lower bounds, and the search
        stops when the next bound is above the best distance found.
        """
        q = self.robot.check_q(q)
        b = self.lower_bounds(q[None, :], cutoff)[0] if bounds is None else bounds
        best: tuple[int, float, np.ndarray, np.ndarray, np.ndarray] | None = None
        best_d = cutoff
        placed = False
        for k in np.argsort(b, kind="stable").tolist():
            if b[k] >= best_d:
                break
            if not include_self and self.is_self[k]:
                continue
            if not placed:
                self._place(q)
                placed = True
            d, p_a, p_b, n = self._measure(k)
            if d < best_d:
                best, best_d = (k, d, p_a, p_b, n), d
        if best is None:
            return None
        k, d, p_a, p_b, n = best
        a, b = self.pair_names[k]
        return PairDistance(k, a, b, d, p_a, p_b, n)

    # ------------------------------------------------------------------ gradients

    def _directional(self, joint: int, p_W: np.ndarray, n_W: np.ndarray) -> np.ndarray:
        """(nq,) ``n_Wᵀ J(p_W)``: the rate at which the world point ``p_W`` fixed to pinocchio
        ``joint`` moves along ``n_W`` per unit of each joint, at the state of the last
        ``computeJointJacobians``.

        With the joint's Jacobian (J_v, J_ω) at its origin o (world axes) the point moves at
        v_p = J_v q̇ + ω × (p − o), so nᵀ v_p = nᵀ J_v q̇ + ((p − o) × n)ᵀ J_ω q̇.
        """
        J = self._pin.getJointJacobian(self._model, self._data, joint, self._lwa)
        r = p_W - self._data.oMi[joint].translation
        rxn = np.array(
            [
                r[1] * n_W[2] - r[2] * n_W[1],
                r[2] * n_W[0] - r[0] * n_W[2],
                r[0] * n_W[1] - r[1] * n_W[0],
            ]
        )
        return n_W @ J[:3] + rxn @ J[3:]

    def gradients(self, Q: np.ndarray, found: Contacts) -> np.ndarray:
        """(C, nq) gradients ∂d/∂q of the contacts ``found`` measured at the rows of ``Q``
        (m per rad, or m per m for prismatic joints)."""
        Q = self.robot.check_batch(np.atleast_2d(Q))
        out = np.zeros((len(found), self.robot.nq))
        last = -1
        for i in range(len(found)):
            s = int(found.state[i])
            if s != last:
                self._pin.computeJointJacobians(self._model, self._data, Q[s])
                self._placed_q = None
                last = s
            k = int(found.pair[i])
            ja, jb = int(self.joint_a[k]), int(self.joint_b[k])
            if ja > 0:
                out[i] -= self._directional(ja, found.p_WA[i], found.n_W[i])
            if jb > 0:
                out[i] += self._directional(jb, found.p_WB[i], found.n_W[i])
        return out

    def point_jacobian(self, q: np.ndarray, contact: PairDistance, body: str = "a") -> np.ndarray:
        """(3, nq) translational Jacobian (world axes, m per joint unit) of the contact's
        nearest point on body ``"a"`` (the robot body) or ``"b"``, as a point fixed to that
        body, at ``q``; zeros for a body fixed in the world."""
        if body not in ("a", "b"):
            raise InputError(f"body must be 'a' or 'b', got {body!r}")
        q = self.robot.check_q(q)
        joint = int((self.joint_a if body == "a" else self.joint_b)[contact.pair])
        if joint == 0:
            return np.zeros((3, self.robot.nq))
        pin = self._pin
        pin.computeJointJacobians(self._model, self._data, q)
        self._placed_q = None
        J = pin.getJointJacobian(self._model, self._data, joint, self._lwa)
        p_W = contact.p_WA if body == "a" else contact.p_WB
        r = p_W - self._data.oMi[joint].translation
        # v_p = v_o + ω × r = J_v q̇ − [r]ₓ J_ω q̇
        return J[:3] - np.cross(r[:, None], J[3:], axis=0)

    def gradient(self, q: np.ndarray, contact: PairDistance) -> np.ndarray:
        """∂d/∂q (nq,) of ``contact`` (measured at ``q``), in m per joint unit."""
        q = self.robot.check_q(q)
        found = Contacts(
            np.zeros(1, np.intp),
            np.array([contact.pair]),
            np.array([contact.distance]),
            contact.p_WA[None, :],
            contact.p_WB[None, :],
            contact.n_W[None, :],
        )
        return self.gradients(q[None, :], found)[0]


_MODELS: weakref.WeakKeyDictionary[CollisionChecker, SignedDistanceModel] = (
    weakref.WeakKeyDictionary()
)


def distance_model_for(checker: CollisionChecker) -> SignedDistanceModel:
    """The :class:`SignedDistanceModel` of ``checker``, made once per checker and kept while
    the checker lives."""
    if not isinstance(checker, CollisionChecker):
        raise InputError(
            f"signed distances need a tamp CollisionChecker, got {type(checker).__name__}"
        )
    model = _MODELS.get(checker)
    if model is None:
        model = _MODELS[checker] = SignedDistanceModel(checker)
    return model


# compiled code above calls fk_kernels' (numba's cache would keep an old copy of it)
jit_cache.refresh(__name__, (fk_kernels,))
