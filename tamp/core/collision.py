"""Collision checking of a robot in a scene: self, world and attached objects.

:class:`CollisionChecker` answers, for one (robot, scene) pair:

- :meth:`~CollisionChecker.is_valid` -- is this joint vector free of collisions?
- :meth:`~CollisionChecker.is_valid_batch` -- the same for many joint vectors at once;
- :meth:`~CollisionChecker.check_motion` -- is the straight joint-space motion between two
  vectors free, checked so densely that no point of the robot (or of what it carries) moves more
  than ``resolution`` metres (1 cm by default) between two checked states;
- :meth:`~CollisionChecker.colliding_pairs` -- which pairs collide, by name (links, objects);
- :meth:`~CollisionChecker.distance` -- the smallest distance and the closest pair.

How: the robot's collision geometry is its links' convex hulls (see
:mod:`tamp.core.robot_model`); obstacles are exact boxes, cylinders and spheres, and convex hulls
of meshes. Every answer is exact with respect to that geometry. A compiled sphere filter
(:mod:`tamp.core.collision_kernels`) settles most states with spheres that provably cover (outer)
or lie inside (inner) each body; the pairs it cannot settle go to coal's GJK through pinocchio,
with coal's cached GJK guess turned off and a tolerance of 1e-8 (with the defaults, coal missed
penetrations of 1 mm here). :meth:`~CollisionChecker.is_valid_exact` skips the filter entirely
and serves as the independent check of the filter.

Every validity check (:meth:`~CollisionChecker.is_valid`, :meth:`~CollisionChecker.is_valid_batch`,
:meth:`~CollisionChecker.is_valid_exact`, :meth:`~CollisionChecker.check_motion`, discrete and
continuous, and :meth:`~CollisionChecker.check_path`) also refuses a state outside the robot's
joint limits (by more than :data:`LIMIT_TOLERANCE`), and
:meth:`~CollisionChecker.limit_violation` says which joint, its value and its limits
(``"panda_finger_joint1 = 0.24 is outside [0, 0.04]"``). A caller that wants the geometry alone
asks for it by name: ``limits=False``. The planners' fast paths
(:meth:`~CollisionChecker.is_valid_unchecked`, :meth:`~CollisionChecker.motion_is_free` and the
compiled planners) test geometry only: they sample within the limits.

Checkers are cached per collision signature of the scene: use :func:`checker_for`.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import math
import operator
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tamp.core import collision_kernels as kernels
from tamp.core import gjk_kernels as gjk
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene
from tamp.core.shapes import Box, Cylinder, Mesh, Shape, Sphere, load_mesh_vertices, to_coal
from tamp.core.sphere_model import (
    SphereSet,
    SphereTree,
    load_sphere_models,
    save_sphere_models,
    sphere_cache_path,
    sphere_model_of_points,
)
from tamp.errors import InputError

__all__ = [
    "LIMIT_TOLERANCE",
    "CollisionChecker",
    "CollisionStats",
    "DistanceReport",
    "MotionCheck",
    "checker_for",
    "clear_checker_cache",
]

log = logging.getLogger(__name__)

#: Default motion-check resolution: no robot point moves more than this between checks (m).
DEFAULT_RESOLUTION = 0.01
#: A joint this far (rad or m) beyond a position limit still counts as within it (rounding).
LIMIT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class MotionCheck:
    """Outcome of a motion check; truthy when the motion is free.

    ``last_valid`` is the fraction of the motion, in [0, 1], up to the last state known free
    before the first collision (1.0 when free; only meaningful with ``ordered=True``).
    ``pair`` names the first colliding pair found, when asked for. ``reason`` says why the
    motion is not free: ``"motion end: panda_finger_joint1 = 0.24 is outside [0, 0.04]"`` (a
    state outside the joint limits; nothing was collision-checked then), ``"in collision:
    panda_hand - box"``, ``"in collision"`` when the pair was not asked for, or ``"not proven
    free: closest pair panda_hand - box at 0.0004 m"`` (within the margin of a continuous
    check); empty when free.
    """

    valid: bool
    last_valid: float
    states_checked: int
    pair: tuple[str, str] | None = None
    q_invalid: np.ndarray | None = None
    reason: str = ""

    def __bool__(self) -> bool:
        return self.valid


@dataclass(frozen=True)
class DistanceReport:
    """Smallest distance (m; negative when penetrating) between two checked bodies, their names
    and the nearest points in the world frame."""

    distance: float
    name_a: str
    name_b: str
    p_WA: np.ndarray
    p_WB: np.ndarray


@dataclass
class CollisionStats:
    """Counters since the checker was made (or :meth:`CollisionChecker.reset_stats`)."""

    state_checks: int = 0
    motion_checks: int = 0
    undecided_states: int = 0
    exact_pair_checks: int = 0
    #: States refused for a joint outside its limits, before any collision test.
    outside_limits: int = 0
    extra: dict[str, int] = field(default_factory=dict)


def _cylinder_points(radius: float, length: float, *, outer: bool, sides: int = 16) -> np.ndarray:
    """Vertices of a prism that contains (outer) or is contained in (inner) the cylinder."""
    r = radius / math.cos(math.pi / sides) if outer else radius
    angles = np.arange(sides) * (2 * math.pi / sides)
    ring = np.stack([r * np.cos(angles), r * np.sin(angles)], axis=1)
    h = length / 2.0
    return np.concatenate(
        [np.column_stack([ring, np.full(sides, -h)]), np.column_stack([ring, np.full(sides, h)])]
    )


@functools.lru_cache(maxsize=512)
def _shape_spheres(shape: Shape) -> tuple[SphereTree, SphereSet]:
    """Outer sphere tree and inner spheres of a primitive or mesh, in the shape's frame."""
    if isinstance(shape, Sphere):
        one = SphereSet(np.zeros((1, 3)), np.array([shape.radius]))
        return SphereTree(one, (one,)), one
    if isinstance(shape, Box):
        h = np.asarray(shape.size) / 2.0
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        return sphere_model_of_points(corners)
    if isinstance(shape, Cylinder):
        # a prism around the cylinder for the outer spheres, one inside it for the inner ones
        tree, _ = sphere_model_of_points(_cylinder_points(shape.radius, shape.length, outer=True))
        _, inner = sphere_model_of_points(_cylinder_points(shape.radius, shape.length, outer=False))
        return tree, inner
    vertices = load_mesh_vertices(shape.path) * np.asarray(shape.scale)
    return sphere_model_of_points(vertices)


@functools.lru_cache(maxsize=512)
def _mesh_planes(path: str, scale: tuple[float, float, float]) -> np.ndarray:
    from scipy.spatial import ConvexHull

    vertices = load_mesh_vertices(path) * np.asarray(scale)
    return np.ascontiguousarray(ConvexHull(vertices).equations, dtype=float)


#: One robot collision geometry as the sphere models see it: ("box", size), ("sphere", radius),
#: ("capsule", radius, length), ("cylinder", radius, length) or ("points", vertices (N, 3)).
_GeometryInput = tuple


def _robot_sphere_inputs(robot: RobotModel) -> list[_GeometryInput]:
    """What the sphere models of ``robot``'s collision geometries are built from, in order:
    primitives' kinds and sizes (m) and meshes' scaled vertices (the mesh files are already
    loaded with the robot). Raises InputError for a geometry the checker does not support."""
    import coal

    inputs: list[_GeometryInput] = []
    for g in robot.collision_model.geometryObjects:
        shape = g.geometry
        if isinstance(shape, coal.Box):
            inputs.append(("box", tuple(float(v) for v in 2.0 * np.asarray(shape.halfSide))))
        elif isinstance(shape, coal.Sphere):
            inputs.append(("sphere", float(shape.radius)))
        elif isinstance(shape, coal.Capsule):
            inputs.append(("capsule", float(shape.radius), 2.0 * float(shape.halfLength)))
        elif isinstance(shape, coal.Cylinder):
            inputs.append(("cylinder", float(shape.radius), 2.0 * float(shape.halfLength)))
        elif g.meshPath:
            vertices = load_mesh_vertices(g.meshPath) * np.asarray(g.meshScale)
            inputs.append(("points", np.ascontiguousarray(vertices, dtype=float)))
        else:
            raise InputError(
                f"robot {robot.name!r}: collision geometry {g.name!r} is a "
                f"{type(shape).__name__}, which the checker does not support; use a mesh, box, "
                "cylinder, sphere or capsule"
            )
    return inputs


def _build_robot_spheres(
    inputs: list[_GeometryInput],
) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """Outer sphere trees and inner spheres of each of ``inputs`` (see
    :func:`_robot_sphere_inputs`), each in the geometry's own frame."""
    spheres = []
    for kind, *args in inputs:
        if kind == "box":
            spheres.append(_shape_spheres(Box(args[0])))
        elif kind == "sphere":
            spheres.append(_shape_spheres(Sphere(args[0])))
        elif kind == "capsule":
            # covered by the cylinder around it; its inner spheres from the cylinder inside it
            r, h = args
            tree, _ = _shape_spheres(Cylinder(r, h + 2.0 * r))
            _, inner = _shape_spheres(Cylinder(r, h))
            spheres.append((tree, inner))
        elif kind == "cylinder":
            spheres.append(_shape_spheres(Cylinder(*args)))
        else:
            spheres.append(sphere_model_of_points(args[0]))
    return tuple(spheres)


@functools.cache
def _sphere_sources() -> str:
    """The code the robot's sphere models come from: :mod:`tamp.core.sphere_model`, the
    functions here that call it, and the numpy and scipy (qhull) versions; read once per
    process."""
    import inspect

    import scipy

    from tamp.core import sphere_model

    parts = [Path(sphere_model.__file__).read_text(encoding="utf-8")]
    for function in (_build_robot_spheres, _shape_spheres, _cylinder_points):
        parts.append(inspect.getsource(function))
    parts.append(f"numpy {np.__version__} scipy {scipy.__version__}")
    return "\n".join(parts)


def _sphere_cache_key(inputs: list[_GeometryInput], sources: str) -> str:
    """SHA-256 (hex) of everything the sphere models depend on: the geometry ``inputs``
    (kinds, sizes and the meshes' vertices as loaded and scaled, as exact float bytes: they
    change with a mesh file's contents, its scale or the loader) and the ``sources`` of the
    code that builds them."""
    h = hashlib.sha256(sources.encode())
    for kind, *args in inputs:
        h.update(f"|{kind}".encode())
        for arg in args:
            a = np.ascontiguousarray(arg, dtype=float)
            h.update(str(a.shape).encode())
            h.update(a.tobytes())
    return h.hexdigest()


def _load_or_build_robot_spheres(
    robot: RobotModel, folder: Path | None = None
) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """:func:`_build_robot_spheres` of ``robot``, read from ``folder`` (by default
    :func:`~tamp.core.sphere_model.sphere_cache_path`) when built before from the same inputs
    by the same code, else built and stored there. A cache that cannot be read or written
    (damaged, a read-only folder) is rebuilt or skipped with a debug message, never an error:
    building takes about 3 s for the Panda, reading a few milliseconds."""
    inputs = _robot_sphere_inputs(robot)
    key = _sphere_cache_key(inputs, _sphere_sources())
    file = (folder if folder is not None else sphere_cache_path()) / f"{key[:32]}.npz"
    try:
        return load_sphere_models(file, key=key)
    except FileNotFoundError:
        pass
    except (OSError, ValueError) as error:
        log.debug("sphere cache %s not used, rebuilding: %s", file, error)
    spheres = _build_robot_spheres(inputs)
    try:
        save_sphere_models(file, spheres, key=key)
    except OSError as error:  # (a read-only folder, a full disk): the models are still good
        log.debug("sphere cache %s not written: %s", file, error)
    return spheres


@functools.lru_cache(maxsize=16)
def _robot_spheres(robot: RobotModel) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """Outer sphere trees and inner spheres of every collision geometry of ``robot``, each in
    the geometry's own frame; kept on disk across processes (see
    :func:`_load_or_build_robot_spheres`)."""
    return _load_or_build_robot_spheres(robot)


@dataclass(frozen=True)
class _ExactShape:
    """A body's or obstacle's exact convex shape for the compiled GJK: kind (polytope,
    cylinder, box), polytope vertices, its pose (in the joint frame, or the world), parameters
    (rounding or cylinder radius, cylinder half length, box half extents)."""

    kind: int
    vertices: np.ndarray
    pose: np.ndarray
    radius: float = 0.0
    half: float = 0.0
    half3: tuple[float, float, float] = (0.0, 0.0, 0.0)
    edges: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))


@functools.lru_cache(maxsize=512)
def _hull(path: str, scale: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Hull vertices (V, 3) of a mesh and its edges (E, 2), by qhull."""
    from scipy.spatial import ConvexHull

    vertices = load_mesh_vertices(path) * np.asarray(scale)
    hull = ConvexHull(vertices)
    index = {int(v): k for k, v in enumerate(hull.vertices)}
    edges = set()
    for tri in hull.simplices:
        for i, j in ((tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])):
            a, b = index[int(i)], index[int(j)]
            edges.add((min(a, b), max(a, b)))
    return (
        np.ascontiguousarray(vertices[hull.vertices]),
        np.array(sorted(edges), dtype=np.int64).reshape(-1, 2),
    )


def _exact_of_shape(shape: Shape, X: np.ndarray) -> _ExactShape:
    if isinstance(shape, Box):
        return _ExactShape(gjk.BOX, np.zeros((0, 3)), X, half3=tuple(np.asarray(shape.size) / 2))
    if isinstance(shape, Cylinder):
        return _ExactShape(gjk.CYLINDER, np.zeros((0, 3)), X, shape.radius, shape.length / 2)
    if isinstance(shape, Sphere):
        return _ExactShape(gjk.POLYTOPE, np.zeros((1, 3)), X, shape.radius)
    vertices, edges = _hull(shape.path, shape.scale)
    return _ExactShape(gjk.POLYTOPE, vertices, X, edges=edges)


def _exact_of_geometry(geometry, X_JG: np.ndarray) -> _ExactShape:
    """The exact shape of a robot collision geometry (coal primitive or convexified mesh)."""
    import coal

    shape = geometry.geometry
    if isinstance(shape, coal.Box):
        return _ExactShape(gjk.BOX, np.zeros((0, 3)), X_JG, half3=tuple(shape.halfSide))
    if isinstance(shape, coal.Sphere):
        return _ExactShape(gjk.POLYTOPE, np.zeros((1, 3)), X_JG, float(shape.radius))
    if isinstance(shape, coal.Capsule):
        h = float(shape.halfLength)
        ends = np.array([[0.0, 0.0, -h], [0.0, 0.0, h]])
        return _ExactShape(gjk.POLYTOPE, ends, X_JG, float(shape.radius))
    if isinstance(shape, coal.Cylinder):
        return _ExactShape(
            gjk.CYLINDER, np.zeros((0, 3)), X_JG, float(shape.radius), float(shape.halfLength)
        )
    vertices, edges = _hull(geometry.meshPath, tuple(np.asarray(geometry.meshScale)))
    return _ExactShape(gjk.POLYTOPE, vertices, X_JG, edges=edges)


def _pack_exact(
    bodies: list[_ExactShape], obstacles: list[_ExactShape], enabled: bool
) -> tuple[np.ndarray, np.ndarray]:
    def block(shapes: list[_ExactShape]) -> dict:
        offsets = [0]
        for shape in shapes:
            offsets.append(offsets[-1] + len(shape.vertices))
        vertices = (
            np.concatenate([shape.vertices for shape in shapes]) if shapes else np.zeros((0, 3))
        )
        poses = np.array(
            [
                np.concatenate([shape.pose[:3, :3].reshape(-1), shape.pose[:3, 3]])
                for shape in shapes
            ]
        ).reshape(-1, 12)
        params = np.array([[shape.radius, shape.half, *shape.half3] for shape in shapes]).reshape(
            -1, 5
        )
        kinds = np.array([shape.kind for shape in shapes], dtype=np.int64)
        # the polytopes' edge graphs, as CSR over the concatenated vertices: each vertex's
        # neighbours in the order of the edges (a stable sort of both directions of every edge,
        # interleaved, by their first vertex; in numpy, as a Python loop over the Panda's hull
        # edges this took 15 of a checker build's 23 ms)
        ends = [
            shape.edges.reshape(-1, 2) + first
            for shape, first in zip(shapes, offsets, strict=False)
        ]
        edges = np.concatenate(ends).astype(np.int64) if ends else np.zeros((0, 2), np.int64)
        src = edges.reshape(-1)  # i0, j0, i1, j1, ...
        dst = edges[:, ::-1].reshape(-1)  # j0, i0, j1, i1, ...
        order = np.argsort(src, kind="stable")
        adj = np.ascontiguousarray(dst[order], dtype=np.int64)
        counts = np.bincount(src, minlength=offsets[-1])[: offsets[-1]]
        adj_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        return {
            "kind": kinds,
            "vert": offsets,
            "verts": vertices,
            "pose": poses,
            "param": params,
            "adj_start": adj_start,
            "adj": adj,
        }

    b, o = block(bodies), block(obstacles)
    floats, ints = kernels.pack_exact(
        {
            "b_gkind": b["kind"],
            "b_gvert": b["vert"],
            "gverts": b["verts"],
            "b_gpose": b["pose"],
            "b_gparam": b["param"],
            "o_gkind": o["kind"],
            "o_gvert": o["vert"],
            "overts": o["verts"],
            "o_gpose": o["pose"],
            "o_gparam": o["param"],
            "gadj_start": b["adj_start"],
            "gadj": b["adj"],
            "oadj_start": o["adj_start"],
            "oadj": o["adj"],
        }
    )
    floats[0] = 1.0 if enabled else 0.0
    return floats, ints


def _rows(spheres: SphereSet, X: np.ndarray) -> np.ndarray:
    """(N, 4) rows (x, y, z, r) of ``spheres`` moved by pose ``X``."""
    if len(spheres) == 0:
        return np.zeros((0, 4))
    centres = spheres.centres @ X[:3, :3].T + X[:3, 3]
    return np.column_stack([centres, spheres.radii])


@dataclass(frozen=True)
class _BodySpheres:
    """A body's spheres in its joint's frame: coarse rows, fine rows per coarse row, inner."""

    coarse: np.ndarray
    fine: tuple[np.ndarray, ...]
    inner: np.ndarray


def _body_spheres(tree: SphereTree, inner: SphereSet, X_JB: np.ndarray) -> _BodySpheres:
    return _BodySpheres(
        _rows(tree.coarse, X_JB), tuple(_rows(f, X_JB) for f in tree.fine), _rows(inner, X_JB)
    )


class CollisionChecker:
    """Exact collision checking of ``robot`` in ``scene``; see the module docstring.

    ``padding`` (m) inflates the robot and what it carries (0 by default).
    ``use_filter=False`` turns the sphere filter off (every check then goes to coal). A checker
    is not thread-safe; make one per
    thread with ``checker_for(..., private=True)``.
    """

    def __init__(
        self,
        robot: RobotModel,
        scene: Scene | None = None,
        *,
        padding: float = 0.0,
        use_filter: bool = True,
        continuous: bool = False,
        use_gjk: bool = True,
    ) -> None:
        import coal
        import pinocchio as pin

        if isinstance(padding, bool) or not isinstance(padding, int | float | np.number):
            raise InputError(f"collision padding must be a number of metres, got {padding!r}")
        if not math.isfinite(padding) or padding < 0:
            raise InputError(f"collision padding must be >= 0 m, got {padding!r}")
        #: Motion checks prove the whole motion free, continuously (True), or every state of a
        #: grid at most ``resolution`` of robot motion apart (False, the default: several times
        #: faster near obstacles; :func:`tamp.motion.planning.plan` certifies the paths it
        #: returns continuously). Each motion check can also choose.
        self.continuous = bool(continuous)
        #: In continuous motion checks, a state nearer than this (m) to collision counts as
        #: colliding: the margin that makes a continuous proof finite. Allow the pairs that must
        #: touch (held objects and fingers, an object on its support while placing).
        self.contact_tolerance = 1e-3
        self.robot = robot
        self.scene = scene if scene is not None else Scene()
        self.padding = float(padding)
        self.use_filter = use_filter
        self.stats = CollisionStats()
        self._pin = pin
        model = robot.model
        self._model = model
        self._data = model.createData()

        for name in self.scene.names:
            if name in robot.link_names:
                raise InputError(f"scene object {name!r} has the name of a robot link")
        for a in self.scene.attached.values():
            robot.check_link(a.link, where=f"attached object {a.name!r}")
            for link in a.touch_links:
                robot.check_link(link, where=f"attached object {a.name!r} touch_links")

        # ---------------------------------------------------------------- geometry model
        gm = pin.GeometryModel()
        body_names: list[str] = []
        body_joint: list[int] = []  # pinocchio joint index
        body_spheres: list[_BodySpheres] = []  # in each body's joint frame
        body_exact: list[_ExactShape] = []  # for the compiled GJK
        robot_spheres = _robot_spheres(robot)
        for k, g in enumerate(robot.collision_model.geometryObjects):
            gm.addGeometryObject(g.copy() if hasattr(g, "copy") else g)
            body_names.append(robot.geometry_links[k])
            body_joint.append(int(g.parentJoint))
            X_JG = g.placement.homogeneous
            tree, inner = robot_spheres[k]
            body_spheres.append(_body_spheres(tree, inner, X_JG))
            body_exact.append(_exact_of_geometry(g, X_JG))
        n_robot = len(body_names)
        self._attached_links: dict[str, str] = {}
        for a in self.scene.attached.values():
            frame_id = robot.frame_id(a.link)
            frame = model.frames[frame_id]
            X_JO = frame.placement.homogeneous @ a.X_LO
            geometry = to_coal(a.shape)
            obj = pin.GeometryObject(
                a.name,
                int(frame.parentJoint),
                frame_id,
                pin.SE3(X_JO[:3, :3], X_JO[:3, 3]),
                geometry,
            )
            gm.addGeometryObject(obj)
            body_names.append(a.name)
            body_joint.append(int(frame.parentJoint))
            tree, inner = _shape_spheres(a.shape)
            body_spheres.append(_body_spheres(tree, inner, X_JO))
            body_exact.append(_exact_of_shape(a.shape, X_JO))
            self._attached_links[a.name] = a.link
        n_bodies = len(body_names)
        obstacle_names: list[str] = []
        for o in self.scene.objects.values():
            X = o.X_WO
            gm.addGeometryObject(
                pin.GeometryObject(o.name, 0, 0, pin.SE3(X[:3, :3], X[:3, 3]), to_coal(o.shape))
            )
            obstacle_names.append(o.name)
        self._names = body_names + obstacle_names

        # ---------------------------------------------------------------- pairs
        disabled = robot.disabled_pairs
        pair_a: list[int] = []
        pair_b: list[int] = []
        pair_kind: list[int] = []
        for i in range(n_bodies):
            for k in range(i + 1, n_bodies):
                if body_joint[i] == body_joint[k]:
                    continue  # rigidly joined: they cannot move relative to each other
                a_name, b_name = body_names[i], body_names[k]
                if i < n_robot and k < n_robot and frozenset((a_name, b_name)) in disabled:
                    continue
                if k >= n_robot:
                    attached = self.scene.attached[b_name]
                    if i < n_robot and a_name in attached.touch_links:
                        continue
                if self.scene.is_allowed(a_name, b_name):
                    continue
                pair_a.append(i)
                pair_b.append(k)
                pair_kind.append(1)
        for i in range(n_bodies):
            for o, o_name in enumerate(obstacle_names):
                if self.scene.is_allowed(body_names[i], o_name):
                    continue
                pair_a.append(i)
                pair_b.append(o)
                pair_kind.append(0)
        for a, b, kind in zip(pair_a, pair_b, pair_kind, strict=True):
            gm.addCollisionPair(pin.CollisionPair(a, b if kind == 1 else n_bodies + b))
        self._pair_names = [
            (body_names[a], body_names[b] if kind == 1 else obstacle_names[b])
            for a, b, kind in zip(pair_a, pair_b, pair_kind, strict=True)
        ]
        self.geometry_model = gm
        self.geometry_data = pin.GeometryData(gm)
        for request in self.geometry_data.collisionRequests:
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
            request.gjk_tolerance = 1e-8
            request.security_margin = self.padding
            request.enable_contact = False
        # Pinocchio's broadphase (a dynamic AABB tree) for the reference check.
        self._broadphase = pin.BroadPhaseManager_DynamicAABBTreeCollisionManager(
            model, gm, self.geometry_data
        )
        for request in self.geometry_data.distanceRequests:
            request.gjk_initial_guess = coal.GJKInitialGuess.DefaultGuess
            request.gjk_tolerance = 1e-8
            request.enable_signed_distance = True

        # ---------------------------------------------------------------- filter arrays
        self._j_parent, self._j_place, self._j_axis, self._j_kind = robot.kernel_arrays
        b_joint = np.array([j - 1 for j in body_joint], dtype=np.int64)
        outer_rows, inner_rows, fine_rows = [], [], []
        b_outer, b_inner, o_child = [0], [0], [0]
        b_bound = np.zeros((n_bodies, 4))
        for b, spheres in enumerate(body_spheres):
            outer, inner = spheres.coarse, spheres.inner
            outer_rows.append(outer)
            inner_rows.append(inner)
            for fine in spheres.fine:
                fine_rows.append(fine)
                o_child.append(o_child[-1] + len(fine))
            b_outer.append(b_outer[-1] + len(outer))
            b_inner.append(b_inner[-1] + len(inner))
            lo = (outer[:, :3] - outer[:, 3:]).min(axis=0)
            hi = (outer[:, :3] + outer[:, 3:]).max(axis=0)
            centre = 0.5 * (lo + hi)
            radius = float((np.linalg.norm(outer[:, :3] - centre, axis=1) + outer[:, 3]).max())
            b_bound[b] = (*centre, radius)
        self._b_joint = b_joint
        self._b_bound = b_bound
        self._b_outer = np.array(b_outer, dtype=np.int64)
        self._b_inner = np.array(b_inner, dtype=np.int64)
        self._outer = np.ascontiguousarray(
            np.concatenate(outer_rows) if outer_rows else np.zeros((0, 4)), dtype=float
        )
        self._fine = np.ascontiguousarray(
            np.concatenate(fine_rows) if fine_rows else np.zeros((0, 4)), dtype=float
        )
        self._o_child = np.array(o_child, dtype=np.int64)
        self._inner = np.ascontiguousarray(
            np.concatenate(inner_rows) if inner_rows else np.zeros((0, 4)), dtype=float
        )
        n_obs = len(obstacle_names)
        o_kind = np.zeros(n_obs, dtype=np.int64)
        o_X_OW = np.zeros((n_obs, 4, 4))
        o_param = np.zeros((n_obs, 3))
        o_bound = np.zeros((n_obs, 4))
        o_planes = [0]
        planes: list[np.ndarray] = []
        for o, obj in enumerate(self.scene.objects.values()):
            shape = obj.shape
            X = obj.X_WO
            o_X_OW[o][:3, :3] = X[:3, :3].T
            o_X_OW[o][:3, 3] = -X[:3, :3].T @ X[:3, 3]
            o_X_OW[o][3, 3] = 1.0
            centre_O = np.zeros(3)
            if isinstance(shape, Box):
                o_kind[o] = 0
                o_param[o] = np.asarray(shape.size) / 2.0
                radius = shape.bounding_radius()
            elif isinstance(shape, Cylinder):
                o_kind[o] = 1
                o_param[o] = (shape.radius, shape.length / 2.0, 0.0)
                radius = shape.bounding_radius()
            elif isinstance(shape, Sphere):
                o_kind[o] = 2
                o_param[o] = (shape.radius, 0.0, 0.0)
                radius = shape.radius
            elif isinstance(shape, Mesh):
                o_kind[o] = 3
                vertices = shape.vertices()
                lo, hi = vertices.min(axis=0), vertices.max(axis=0)
                centre_O = 0.5 * (lo + hi)
                radius = float(np.linalg.norm(vertices - centre_O, axis=1).max())
                planes.append(_mesh_planes(shape.path, shape.scale))
            else:  # pragma: no cover -- WorldObject validates its shape
                raise InputError(f"object {obj.name!r}: unsupported shape {shape!r}")
            o_planes.append(o_planes[-1] + (len(planes[-1]) if o_kind[o] == 3 else 0))
            o_bound[o] = (*(X[:3, :3] @ centre_O + X[:3, 3]), radius)
        self._o_kind = o_kind
        self._o_X_OW = o_X_OW
        self._o_param = o_param
        self._o_bound = o_bound
        self._o_planes = np.array(o_planes, dtype=np.int64)
        self._planes = np.ascontiguousarray(
            np.concatenate(planes) if planes else np.zeros((0, 4)), dtype=float
        )
        self._p_a = np.array(pair_a, dtype=np.int64)
        self._p_b = np.array(pair_b, dtype=np.int64)
        self._p_kind = np.array(pair_kind, dtype=np.int64)
        obstacle_exact = [_exact_of_shape(o.shape, o.X_WO) for o in self.scene.objects.values()]
        self._GF, self._GI = _pack_exact(body_exact, obstacle_exact, use_gjk)
        self._F, self._I = kernels.pack(
            {
                "j_parent": self._j_parent,
                "j_kind": self._j_kind,
                "b_joint": self._b_joint,
                "b_outer": self._b_outer,
                "b_inner": self._b_inner,
                "o_child": self._o_child,
                "o_kind": self._o_kind,
                "o_planes": self._o_planes,
                "p_a": self._p_a,
                "p_b": self._p_b,
                "p_kind": self._p_kind,
                "j_place": self._j_place,
                "j_axis": self._j_axis,
                "b_bound": self._b_bound,
                "outer": self._outer,
                "fine": self._fine,
                "inner": self._inner,
                "o_X_OW": self._o_X_OW,
                "o_param": self._o_param,
                "o_bound": self._o_bound,
                "planes": self._planes,
            }
        )
        # largest prismatic extension each lever arm assumes (m); motions beyond it widen them
        self._prismatic = np.flatnonzero(self._j_kind == 1)
        self._extents = np.zeros(robot.nq)
        self._extents[self._prismatic] = np.maximum(
            np.abs(robot.lower[self._prismatic]), np.abs(robot.upper[self._prismatic])
        )
        self._body_joint = body_joint
        self._body_spheres = body_spheres
        # per joint, the magnitude the lever arms assume (inf for revolute joints)
        self._extent_limits = np.full(robot.nq, np.inf)
        self._extent_limits[self._prismatic] = self._extents[self._prismatic] + 1e-12
        self._levers = self._body_levers(body_joint, body_spheres)
        self._motion_scratch: tuple | None = None
        #: Whether the last motion the fast path called free was proven free continuously, at
        #: every point (always so for a continuous check; for a discrete one when the
        #: clearances of its checked states happen to cover the whole motion).
        self.last_motion_proven = False
        self._one_status = np.zeros(1, dtype=np.int64)
        self._one_undecided = np.zeros((1, len(self._p_a)), dtype=np.bool_)
        # The joint limits with the tolerance, as arrays (batches) and lists: one state's test
        # over Python floats takes about 1 us, a third of the same test in numpy ufuncs, on an
        # is_valid of about 11 us.
        self._lower_ok = robot.lower - LIMIT_TOLERANCE
        self._upper_ok = robot.upper + LIMIT_TOLERANCE
        self._lower_list = self._lower_ok.tolist()
        self._upper_list = self._upper_ok.tolist()

    # ------------------------------------------------------------------ bookkeeping

    @property
    def pair_names(self) -> list[tuple[str, str]]:
        """Names of every checked pair (links, attached and world objects)."""
        return list(self._pair_names)

    def reset_stats(self) -> None:
        """Zero the counters in :attr:`stats`."""
        self.stats = CollisionStats()

    def _body_levers(
        self,
        body_joint: list[int],
        body_spheres: list[_BodySpheres],
        extents: np.ndarray | None = None,
    ) -> np.ndarray:
        """(B, nq) lever arms: entry (b, i) bounds how far any point of body b moves per unit of
        joint i (m/rad; 1 for a prismatic joint; 0 when joint i does not move b). It is the
        largest distance from joint i's origin to the body, bounded through the chain by the
        triangle inequality, so it holds in every configuration whose prismatic joints are
        within ``extents`` (m; by default the larger magnitude of each joint's limits)."""
        model = self._model
        parents = [model.parents[j] for j in range(model.njoints)]
        link_len = [0.0] + [
            float(np.linalg.norm(model.jointPlacements[j].translation))
            for j in range(1, model.njoints)
        ]
        if extents is None:
            extents = self._extents
        extent = [0.0] + [float(extents[j - 1]) for j in range(1, model.njoints)]
        levers = np.zeros((len(body_joint), self.robot.nq))
        for b, joint in enumerate(body_joint):
            rows = np.concatenate([body_spheres[b].coarse, *body_spheres[b].fine])
            chain = float((np.linalg.norm(rows[:, :3], axis=1) + rows[:, 3]).max())
            j = joint  # walk from the body's joint to the root, accumulating the chain length
            while j > 0:
                levers[b, j - 1] = 1.0 if self._j_kind[j - 1] == 1 else chain
                chain += link_len[j] + extent[j]
                j = parents[j]
        levers.setflags(write=False)
        return levers

    def body_travel(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """(B,) upper bounds (m) on how far any point of each body moves along the straight
        joint-space motion from ``q0`` to ``q1``."""
        q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        return self._levers_for(q0, q1) @ np.abs(q1 - q0)

    def max_displacement(self, q0: np.ndarray, q1: np.ndarray) -> float:
        """Upper bound (m) on how far any point of the robot or what it carries moves along the
        straight joint-space motion from ``q0`` to ``q1``."""
        travel = self.body_travel(q0, q1)
        return float(travel.max()) if len(travel) else 0.0

    # ------------------------------------------------------------------ states

    def _classify(
        self, Q: np.ndarray, stop_at_collision: bool
    ) -> tuple[np.ndarray, np.ndarray, int]:
        n = len(Q)
        status = np.zeros(n, dtype=np.int64)
        undecided = np.zeros((n, len(self._p_a)), dtype=np.bool_)
        count = kernels.classify_batch(
            Q, self._F, self._I, self._GF, self._GI, self.padding, stop_at_collision, status,
            undecided,
        )  # fmt: skip
        return status, undecided, int(count)

    def _exact_pairs(self, q: np.ndarray, pairs: np.ndarray) -> int:
        """Index of the first of ``pairs`` that collides at ``q`` (exact), or -1."""
        pin = self._pin
        pin.updateGeometryPlacements(
            self._model, self._data, self.geometry_model, self.geometry_data, q
        )
        for p in pairs:
            self.stats.exact_pair_checks += 1
            if pin.computeCollision(self.geometry_model, self.geometry_data, int(p)):
                return int(p)
        return -1

    def _within_limits(self, q: np.ndarray) -> bool:
        """Whether the validated vector ``q`` is within the joint limits (with the tolerance)."""
        v = q.tolist()
        return all(map(operator.le, self._lower_list, v)) and all(
            map(operator.le, v, self._upper_list)
        )

    def _describe_limits(self, q: np.ndarray) -> str:
        """Every joint of ``q`` outside its limits, with its value and the limits (rad or m)."""
        robot = self.robot
        outside = np.flatnonzero((q < self._lower_ok) | (q > self._upper_ok))
        return "; ".join(
            f"{robot.joint_names[i]} = {q[i]:.4g} is outside "
            f"[{robot.lower[i]:.4g}, {robot.upper[i]:.4g}]"
            for i in outside
        )

    def limit_violation(self, q: np.ndarray) -> str | None:
        """Why ``q`` is outside the joint limits, joint by joint (``"panda_finger_joint1 = 0.24
        is outside [0, 0.04]"``, values in rad or m), or None when every joint is within its
        limits (up to :data:`LIMIT_TOLERANCE`). The reason the validity checks give for refusing
        a state that :meth:`colliding_pairs` finds free."""
        q = self.robot.check_q(q)
        return None if self._within_limits(q) else self._describe_limits(q)

    def is_valid(self, q: np.ndarray, *, limits: bool = True) -> bool:
        """True when ``q`` (full joint vector) is within the joint limits and has no collision.

        ``limits=False`` tests the geometry alone. Why ``q`` is invalid:
        :meth:`limit_violation`, else :meth:`first_colliding_pair`."""
        q = self.robot.check_q(q)
        if limits and not self._within_limits(q):
            self.stats.outside_limits += 1
            return False
        return self.is_valid_unchecked(q)

    def is_valid_unchecked(self, q: np.ndarray) -> bool:
        """:meth:`is_valid` of the geometry alone without input validation, for planners' inner
        loops (which sample within the joint limits): ``q`` must be a contiguous float array of
        length ``nq`` with finite values."""
        self.stats.state_checks += 1
        if not self.use_filter:
            return self._exact_geometry(q)
        status, undecided = self._one_status, self._one_undecided
        kernels.classify_batch(
            q[None, :], self._F, self._I, self._GF, self._GI, self.padding, True, status,
            undecided,
        )  # fmt: skip
        if status[0] == kernels.UNDECIDED:
            self.stats.undecided_states += 1
            return self._exact_pairs(q, np.flatnonzero(undecided[0])) < 0
        return bool(status[0] == kernels.FREE)

    def is_valid_batch(self, Q: np.ndarray, *, limits: bool = True) -> np.ndarray:
        """Validity (N,) bool of every row of ``Q`` (N, nq): within the joint limits and free
        of collision. Rows outside the limits are not collision-checked; ``limits=False`` tests
        the geometry alone. Why row i is invalid: :meth:`limit_violation` of ``Q[i]``, else
        :meth:`first_colliding_pair`."""
        Q = self.robot.check_batch(Q)
        if not limits:
            return self._valid_rows(Q, stop_at_collision=False)
        inside = ((Q >= self._lower_ok) & (Q <= self._upper_ok)).all(axis=1)
        if inside.all():
            return self._valid_rows(Q, stop_at_collision=False)
        self.stats.outside_limits += int(len(Q) - inside.sum())
        valid = np.zeros(len(Q), dtype=bool)
        if inside.any():
            valid[inside] = self._valid_rows(
                np.ascontiguousarray(Q[inside]), stop_at_collision=False
            )
        return valid

    def _valid_rows(self, Q: np.ndarray, *, stop_at_collision: bool) -> np.ndarray:
        self.stats.state_checks += len(Q)
        if not self.use_filter:
            return np.array([self._exact_geometry(q) for q in Q], dtype=bool)
        status, undecided, count = self._classify(Q, stop_at_collision)
        valid = status == kernels.FREE
        valid[count:] = False
        for i in np.flatnonzero(status[:count] == kernels.UNDECIDED):
            self.stats.undecided_states += 1
            valid[i] = self._exact_pairs(Q[i], np.flatnonzero(undecided[i])) < 0
        return valid

    def is_valid_exact(self, q: np.ndarray, *, limits: bool = True) -> bool:
        """Validity of ``q`` by coal alone, through pinocchio's broadphase, without the sphere
        filter: the reference the filter is tested against. A state outside the joint limits
        is invalid, unless ``limits=False`` (the geometry alone)."""
        q = self.robot.check_q(q)
        if limits and not self._within_limits(q):
            self.stats.outside_limits += 1
            return False
        return self._exact_geometry(q)

    def _exact_geometry(self, q: np.ndarray) -> bool:
        """:meth:`is_valid_exact` of the geometry alone, for a validated ``q``."""
        if not self._pair_names:
            return True
        return not self._pin.computeCollisions(self._model, self._data, self._broadphase, q, True)

    def colliding_pairs(self, q: np.ndarray) -> list[tuple[str, str]]:
        """Names of every colliding pair at ``q`` (exact, all pairs), e.g.
        ``[("panda_hand", "bottle")]``; empty when free. Geometry only: a joint outside its
        limits is no pair (see :meth:`limit_violation`)."""
        q = self.robot.check_q(q)
        self._pin.computeCollisions(
            self._model, self._data, self.geometry_model, self.geometry_data, q, False
        )
        return [
            self._pair_names[k]
            for k, result in enumerate(self.geometry_data.collisionResults)
            if result.isCollision()
        ]

    def first_colliding_pair(self, q: np.ndarray) -> tuple[str, str] | None:
        """One colliding pair at ``q`` by name, or None when free (geometry only, as
        :meth:`colliding_pairs`)."""
        pairs = self.colliding_pairs(q)
        return pairs[0] if pairs else None

    def distance(self, q: np.ndarray, *, include_self: bool = True) -> DistanceReport:
        """Smallest distance over the checked pairs at ``q`` (m; negative = penetration).

        ``include_self=False`` leaves out robot-robot pairs (clearance to the world only).
        """
        q = self.robot.check_q(q)
        candidates = [
            k for k in range(len(self._pair_names)) if include_self or self._p_kind[k] == 0
        ]
        if not candidates:
            return DistanceReport(math.inf, "", "", np.zeros(3), np.zeros(3))
        pin = self._pin
        pin.computeDistances(self._model, self._data, self.geometry_model, self.geometry_data, q)
        results = self.geometry_data.distanceResults
        best = min(candidates, key=lambda k: results[k].min_distance)
        r = results[best]
        a, b = self._pair_names[best]
        return DistanceReport(
            float(r.min_distance),
            a,
            b,
            np.array(r.getNearestPoint1()),
            np.array(r.getNearestPoint2()),
        )

    # ------------------------------------------------------------------ motions

    def motion_states(
        self, q0: np.ndarray, q1: np.ndarray, resolution: float = DEFAULT_RESOLUTION
    ) -> np.ndarray:
        """The states (n + 1, nq) from ``q0`` to ``q1`` spaced so that no robot point moves more
        than ``resolution`` metres between neighbours (both ends included)."""
        if not math.isfinite(resolution) or resolution <= 0:
            raise InputError(
                f"motion resolution must be a positive length in metres, got {resolution!r}"
            )
        q0 = self.robot.check_q(q0, "motion start")
        q1 = self.robot.check_q(q1, "motion end")
        steps = max(1, math.ceil(self.max_displacement(q0, q1) / resolution))
        t = np.linspace(0.0, 1.0, steps + 1)[:, None]
        return q0[None, :] + t * (q1 - q0)[None, :]

    def _motion(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        resolution: float,
        ordered: bool,
        continuous: bool | None = None,
    ) -> tuple[float, int, np.ndarray, float]:
        """Core of the motion checks: ``(fraction of the motion at the first collision found,
        or -1 when free; states checked; the state there; in ordered mode, the fraction of the
        last free state at most one resolution step before it)``.

        The compiled kernel proves stretches of the motion free with sphere clearances
        (conservative advancement); where spheres cannot decide a state, the undecided pairs'
        exact distances (coal) prove the stretch around it in the same way. The motion is free
        when proven stretches cover all of it, so a motion called free is free continuously,
        not only at the checked states. A state closer than :attr:`contact_tolerance` (m) to
        collision counts as colliding.
        """
        continuous = self.continuous if continuous is None else bool(continuous)
        levers, extents = self._levers, self._extent_limits
        margin = self.motion_margin(continuous)
        scratch = self._motion_scratch
        if scratch is None:
            scratch = self._grow_motion_scratch(256)
        while True:
            found, queue, ivals, ctrl, tcur, undecided, out, rates = scratch
            code, t, steps = kernels.motion_begin(
                q0, q1, levers, resolution, ordered, self._F, self._I, self._GF, self._GI, margin,
                found, queue, ivals, ctrl, tcur, undecided, out, rates, continuous, extents,
            )  # fmt: skip
            if code >= 0:
                break
            if code == -3:  # a prismatic joint beyond the lever arms' assumption: widen them
                levers, extents = self._levers_for(q0, q1), np.full(len(q0), np.inf)
                continue
            scratch = self._grow_motion_scratch(steps + 1)
        if code == kernels.MOTION_BAD_INPUT:
            raise InputError(
                f"motion check: resolution must be a positive length (m), got {resolution!r}, "
                "and joint values must be finite"
            )

        def before(t_bad: float) -> float:
            # the last state checked free, with the contact tolerance to spare
            return float(tcur[1]) if ordered else 0.0

        while code != kernels.MOTION_FREE:
            q = q0 + t * (q1 - q0)
            if code != kernels.MOTION_NEED_EXACT:  # colliding, or a proof too long to finish
                self.stats.state_checks += int(ctrl[3])
                return t, int(ctrl[3]), q, before(t)
            # exact distances of the pairs the spheres could not decide
            self.stats.undecided_states += 1
            reach = float(out[0])
            self._pin.updateGeometryPlacements(
                self._model, self._data, self.geometry_model, self.geometry_data, q
            )
            for p in np.flatnonzero(undecided):
                self.stats.exact_pair_checks += 1
                result = self._pin.computeDistance(self.geometry_model, self.geometry_data, int(p))
                d = float(result.min_distance) - margin
                if not d > 0.0:  # within the margin (or colliding)
                    self.stats.state_checks += int(ctrl[3])
                    return t, int(ctrl[3]), q, before(t)
                rate = rates[p]
                if rate > 0:
                    reach = min(reach, d / rate)
            if not kernels.motion_record(t, reach, steps, found, ivals, ctrl, tcur):
                self.stats.state_checks += int(ctrl[3])
                return t, int(ctrl[3]), q, before(t)
            code, t = kernels.check_motion_ca(
                q0, q1, rates, levers, steps, self._F, self._I, self._GF, self._GI, margin, found,
                queue, ivals, ctrl, tcur, undecided, out,
            )  # fmt: skip
        self.stats.state_checks += int(ctrl[3])
        self.last_motion_proven = bool(ctrl[7])
        return -1.0, int(ctrl[3]), q1, 1.0

    def motion_margin(self, continuous: bool) -> float:
        """The distance (m) a motion check makes every pair keep: the padding, plus in a
        continuous check the contact tolerance (the spheres prove a state free only with it to
        spare)."""
        return self.padding + (self.contact_tolerance if continuous else 0.0)

    def _levers_for(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """The lever arms, widened when a prismatic joint is beyond the extension they assume."""
        if not self._prismatic.size:
            return self._levers
        values = np.maximum(np.abs(q0[self._prismatic]), np.abs(q1[self._prismatic]))
        if (values <= self._extents[self._prismatic] + 1e-12).all():
            return self._levers
        extents = self._extents.copy()
        extents[self._prismatic] = np.maximum(extents[self._prismatic], values)
        return self._body_levers(self._body_joint, self._body_spheres, extents)

    def _grow_motion_scratch(self, states: int) -> tuple:
        size = max(states, 256)
        self._motion_scratch = (
            np.empty(size, dtype=np.bool_),  # grid states proven
            np.empty((2 * size + 2, 2), dtype=np.int64),  # bisection queue
            np.empty((4 * size + 4096, 2)),  # proven stretches [t0, t1]
            np.zeros(kernels.CTRL_SIZE, dtype=np.int64),  # control
            np.zeros(2),  # ordered walk: next state, last free state
            np.empty(len(self._p_a), dtype=np.bool_),
            np.zeros(1),
            np.zeros(len(self._p_a)),  # per-pair travel bounds (m)
        )
        return self._motion_scratch

    def check_motion(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        *,
        resolution: float = DEFAULT_RESOLUTION,
        check_start: bool = True,
        ordered: bool = False,
        name_pair: bool = False,
        continuous: bool | None = None,
        limits: bool = True,
    ) -> MotionCheck:
        """Check the straight joint-space motion from ``q0`` to ``q1``.

        ``resolution`` (m): no point of the robot or of what it carries moves more than this
        between two checked states. A checked state's clearance proves the stretch around it
        free (conservative advancement), and the states inside it are skipped.
        ``continuous=True`` (default: the checker's :attr:`continuous`) asks for more: proven
        stretches must cover the whole motion, so the motion is free at every point, not only
        at the resolution; a state within :attr:`contact_tolerance` of collision then counts
        as colliding. ``check_start=False`` skips ``q0`` (a planner that knows it is free).
        ``ordered=True`` walks from ``q0`` and reports in ``last_valid`` the fraction of the last
        state known free before the first collision; otherwise states are visited in bisection
        order, which finds collisions sooner. ``name_pair=True`` names the colliding pair (or,
        within the contact tolerance, the closest one).

        A motion with an end outside the joint limits is refused before any collision test
        (``reason`` names the joint; ``last_valid`` 0), even with ``check_start=False``;
        ``limits=False`` checks the geometry alone.
        """
        q0 = self.robot.check_q(q0, "motion start")
        q1 = self.robot.check_q(q1, "motion end")
        if not math.isfinite(resolution) or resolution <= 0:
            raise InputError(
                f"motion resolution must be a positive length in metres, got {resolution!r}"
            )
        self.stats.motion_checks += 1
        # The motion is a straight line in joint space: each joint moves monotonically from
        # its start value to its end value, so every state in between is within the limits if
        # and only if both ends are. Two tests stand for the whole motion.
        if limits and not (self._within_limits(q0) and self._within_limits(q1)):
            self.stats.outside_limits += 1
            what, q = ("motion end", q1) if self._within_limits(q0) else ("motion start", q0)
            reason = f"{what}: {self._describe_limits(q)}"
            return MotionCheck(False, 0.0, 0, None, q.copy(), reason)
        if check_start and not self.is_valid_unchecked(q0):
            pair = self.first_colliding_pair(q0) if name_pair else None
            return MotionCheck(False, 0.0, 1, pair, q0.copy(), _collision_reason(pair))
        if not self.use_filter:
            Q = self.motion_states(q0, q1, resolution)
            for k in range(1, len(Q)):
                if not self._exact_geometry(Q[k]):
                    pair = self.first_colliding_pair(Q[k]) if name_pair else None
                    return MotionCheck(
                        False, (k - 1) / (len(Q) - 1), k, pair, Q[k].copy(), _collision_reason(pair)
                    )
            return MotionCheck(True, 1.0, len(Q))
        bad, checked, q_bad, last_valid = self._motion(q0, q1, resolution, ordered, continuous)
        if bad < 0:
            return MotionCheck(True, 1.0, checked)
        pair = None
        reason = "in collision"
        if name_pair:  # a collision, or (within the contact tolerance) the closest pair
            pair = self.first_colliding_pair(q_bad)
            reason = _collision_reason(pair)
            if pair is None:
                closest = self.distance(q_bad)
                pair = (closest.name_a, closest.name_b)
                # (within the motion margin, or a proof too long to finish)
                reason = (
                    f"not proven free: closest pair {pair[0]} - {pair[1]} at "
                    f"{closest.distance:.3g} m"
                )
        return MotionCheck(False, last_valid, checked, pair, q_bad, reason)

    def motion_is_free(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        resolution: float = DEFAULT_RESOLUTION,
        continuous: bool | None = None,
    ) -> bool:
        """Fast path for planners: is the motion from ``q0`` to ``q1`` free, continuously?

        Light validation only (finite values, a positive resolution, checked in the kernel): the
        caller passes contiguous float arrays of length ``nq``. The geometry alone, with no
        joint-limit test: planners sample within the limits; :meth:`check_motion` tests them.
        """
        self.stats.motion_checks += 1
        return self._motion(q0, q1, resolution, False, continuous)[0] < 0

    def check_path(
        self, path: np.ndarray, *, resolution: float = DEFAULT_RESOLUTION, limits: bool = True
    ) -> MotionCheck:
        """Check a piecewise-linear path (M, nq): every waypoint and every segment.

        A path with a waypoint outside the joint limits is refused before any collision test
        (``reason`` names the waypoint and the joint; ``last_valid`` 0): the segments are
        straight in joint space, so the waypoints are the only states to test.
        ``limits=False`` checks the geometry alone.
        """
        path = self.robot.check_batch(path, "path")
        if len(path) == 0:
            raise InputError("path: empty")
        if limits:
            inside = ((path >= self._lower_ok) & (path <= self._upper_ok)).all(axis=1)
            if not inside.all():
                self.stats.outside_limits += 1
                k = int(np.argmin(inside))
                reason = f"waypoint {k}: {self._describe_limits(path[k])}"
                return MotionCheck(False, 0.0, 0, None, path[k].copy(), reason)
        if len(path) == 1:
            ok = self.is_valid(path[0], limits=False)
            return MotionCheck(ok, 1.0 if ok else 0.0, 1, reason="" if ok else "in collision")
        checked = 0
        for k in range(len(path) - 1):
            result = self.check_motion(
                path[k], path[k + 1], resolution=resolution, check_start=k == 0, limits=False
            )
            checked += result.states_checked
            if not result:
                return MotionCheck(
                    False,
                    k / (len(path) - 1),
                    checked,
                    result.pair,
                    result.q_invalid,
                    f"segment {k}: {result.reason}",
                )
        return MotionCheck(True, 1.0, checked)


def _collision_reason(pair: tuple[str, str] | None) -> str:
    """A motion check's ``reason`` for a collision, with the pair when it was named."""
    return f"in collision: {pair[0]} - {pair[1]}" if pair is not None else "in collision"


def _bisection_order(index: np.ndarray) -> np.ndarray:
    """Reorder ``index`` so that the ends come first, then midpoints of ever finer halves
    (the order OMPL's discrete motion validator uses): collisions are found sooner."""
    n = len(index)
    if n <= 2:
        return index
    order = [0, n - 1]
    seen = np.zeros(n, dtype=bool)
    seen[[0, n - 1]] = True
    queue = [(0, n - 1)]
    while queue:
        next_queue = []
        for lo, hi in queue:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if not seen[mid]:
                seen[mid] = True
                order.append(mid)
            next_queue.append((lo, mid))
            next_queue.append((mid, hi))
        queue = next_queue
    return index[np.array(order)]


_CACHE: OrderedDict[tuple, CollisionChecker] = OrderedDict()
_CACHE_SIZE = 64
_CACHE_LOCK = threading.Lock()


def checker_for(
    robot: RobotModel,
    scene: Scene | None = None,
    *,
    padding: float = 0.0,
    continuous: bool = False,
    private: bool = False,
) -> CollisionChecker:
    """The collision checker of (``robot``, ``scene``), cached per collision signature.

    ``private=True`` builds a new one that is not shared (one per thread).
    """
    scene = scene if scene is not None else Scene()
    if private:
        return CollisionChecker(robot, scene, padding=padding, continuous=continuous)
    key = (id(robot), scene.collision_signature(), float(padding), bool(continuous))
    with _CACHE_LOCK:
        checker = _CACHE.get(key)
        if checker is not None and checker.robot is robot:
            _CACHE.move_to_end(key)
            return checker
    checker = CollisionChecker(robot, scene, padding=padding, continuous=continuous)
    with _CACHE_LOCK:
        _CACHE[key] = checker
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.popitem(last=False)
    return checker


def clear_checker_cache() -> None:
    """Forget every cached checker."""
    with _CACHE_LOCK:
        _CACHE.clear()
