"""The collision world: a robot and its scene compiled once for the checker and the planners.

:func:`compile_world` turns (robot, scene) into a frozen :class:`CollisionWorld` in small named
steps:

1. :func:`_check_names` -- scene names that clash with links, attachments to unknown links;
2. :func:`_collect_bodies` -- the bodies that move with the robot (its link geometries, then the
   attached objects), with their joints, sphere models and exact shapes;
3. :func:`_select_pairs` -- the pairs to check: body-body (not rigidly joined, not disabled by
   the robot's config, not touch links, not allowed by the scene), then body-obstacle;
4. :func:`_geometry_model` -- pinocchio's geometry model of the same bodies, obstacles and pairs
   (for coal: the exact checks, distances, colliding pairs by name), made at its first use;
5. :func:`_pack_filter` -- the sphere filter's arrays (:mod:`tamp.core.collision.kernels`'
   data layout), packed into one float and one int array;
6. :func:`~tamp.core.collision.geometry.pack_exact_shapes` -- the exact shapes for the compiled
   GJK;
7. :func:`lever_arms` -- how far each body moves per unit of each joint.

The bodies' part of steps 2, 5, 6 and 7 depends only on the robot and the attached objects:
it is made once per set of attached objects (:func:`_body_part`) and shared by the worlds of
every scene that holds them.

The world is what the compiled planners (:mod:`tamp.motion.rrt_connect`,
:mod:`tamp.motion.compiled_shortcut`) take: its packed arrays go straight to the kernels, which
read them as named records (:class:`~tamp.core.collision.kernels.FilterModel`,
:class:`~tamp.core.collision.kernels.ExactModel`). Every array in it is read-only.

Frames and units: sphere rows are (x, y, z, r) in each body's joint frame, obstacle poses
``X_WO`` in the world; metres and radians.
"""

from __future__ import annotations

import functools
import threading
import weakref
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np

from tamp.core.collision import kernels
from tamp.core.collision.geometry import (
    BodySpheres,
    ExactShape,
    body_spheres,
    exact_block,
    exact_of_geometry,
    exact_of_shape,
    mesh_planes,
    object_spheres,
    pack_exact_shapes,
    robot_spheres,
)
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere, to_coal
from tamp.errors import InputError

__all__ = ["PAIR_SELF", "PAIR_WORLD", "CollisionWorld", "compile_world", "lever_arms"]

#: ``pair_kind`` of a pair of a body and a world obstacle
PAIR_WORLD = 0
#: ``pair_kind`` of a pair of two bodies (robot links or attached objects)
PAIR_SELF = 1


def _frozen(array: np.ndarray, dtype: Any = None) -> np.ndarray:
    """A contiguous read-only copy of ``array`` (or ``array`` itself when it already is one)."""
    out = np.ascontiguousarray(array, dtype=dtype)
    if out.flags.writeable:
        out = out.copy() if out is array else out
        out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class CollisionWorld:
    """A robot and its scene compiled for collision checking; see the module docstring.

    Bodies (B) are the robot's collision geometries, then the attached objects; obstacles (O)
    the scene's world objects; pairs (P) the checked ones, by index. Made by
    :func:`compile_world`; shared by every checker of the same (robot, scene) and the planners.
    """

    robot: RobotModel
    scene: Scene
    #: (B,) the bodies' names: link names of the robot's geometries, then attached objects'
    body_names: tuple[str, ...]
    #: how many of the bodies are the robot's own geometries (the rest are attached objects)
    n_robot_bodies: int
    #: (B,) the pinocchio joint index that carries each body (0: the universe)
    body_joint: tuple[int, ...]
    #: (B,) each body's sphere model in its joint's frame
    body_spheres: tuple[BodySpheres, ...]
    #: attached object name -> the link it is attached to
    attached_links: Mapping[str, str]
    #: (O,) the world obstacles' names
    obstacle_names: tuple[str, ...]
    #: (P,) the checked pairs by name, e.g. ``("panda_hand", "table")``
    pair_names: tuple[tuple[str, str], ...]
    #: (P,) int64: the pair's first body
    pair_a: np.ndarray
    #: (P,) int64: the pair's second member, an obstacle (:data:`PAIR_WORLD`) or a body
    pair_b: np.ndarray
    #: (P,) int64: :data:`PAIR_WORLD` or :data:`PAIR_SELF`
    pair_kind: np.ndarray
    #: the sphere filter's packed model (:func:`tamp.core.collision.kernels.pack`): floats, ints
    filter_floats: np.ndarray
    filter_ints: np.ndarray
    #: the compiled GJK's packed exact shapes (:func:`tamp.core.collision.kernels.pack_exact`)
    exact_floats: np.ndarray
    exact_ints: np.ndarray
    #: (B, nq) lever arms (m/rad; 1 for a prismatic joint): see :func:`lever_arms`
    levers: np.ndarray
    #: (nq,) the prismatic extension each lever arm assumes (m; 0 for revolute joints)
    extents: np.ndarray
    #: (nq,) the joint magnitude the lever arms hold up to (inf for revolute joints), as
    #: :func:`~tamp.core.collision.kernels.motion_begin` takes it
    extent_limits: np.ndarray
    #: the indices (in ``q``) of the prismatic joints
    prismatic: np.ndarray
    #: what :attr:`geometry_model` is made of: the bodies' pinocchio geometry objects and the
    #: pairs (a, b, kind)
    _geometry_inputs: tuple[tuple[Any, ...], tuple[list[int], list[int], list[int]]]

    @functools.cached_property
    def _prismatic_limits(self) -> tuple[tuple[int, float], ...]:
        """Each prismatic joint's index and the magnitude its lever arms hold up to (1e-12
        to spare), for :meth:`levers_for`."""
        return tuple((int(j), float(self.extents[j]) + 1e-12) for j in self.prismatic.tolist())

    @functools.cached_property
    def geometry_model(self) -> Any:
        """Pinocchio's ``GeometryModel`` of the bodies, the obstacles and the pairs (in that
        order), for coal; a checker makes its own ``GeometryData`` of it. Not to be modified.
        Made at the first use: a world whose states the spheres and the compiled GJK decide
        never needs it (it had been a fifth of a checker build, and a task that changes its
        scene at every step builds a checker per scene)."""
        objects, pairs = self._geometry_inputs
        return _geometry_model(self.scene, objects, pairs, self.n_bodies)

    @property
    def names(self) -> tuple[str, ...]:
        """Every geometry's name in the geometry model's order: bodies, then obstacles."""
        return self.body_names + self.obstacle_names

    @property
    def n_bodies(self) -> int:
        """The number of bodies B (robot geometries and attached objects)."""
        return len(self.body_names)

    @property
    def n_pairs(self) -> int:
        """The number of checked pairs P."""
        return len(self.pair_names)

    @property
    def exact_everywhere(self) -> bool:
        """Whether the compiled GJK covers every pair, so that the kernels decide every state
        without coal (what the compiled planners need)."""
        return bool(self.exact_floats[0] > 0.0)

    def levers_for(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """The lever arms for the motion ``q0 -> q1``: :attr:`levers`, widened when a prismatic
        joint is beyond the extension they assume."""
        prismatic = self.prismatic
        if not prismatic.size:
            return self.levers
        # (Python floats for the few prismatic joints: the array expressions took 10 us)
        if all(abs(q0[j]) <= limit and abs(q1[j]) <= limit for j, limit in self._prismatic_limits):
            return self.levers
        values = np.maximum(np.abs(q0[prismatic]), np.abs(q1[prismatic]))
        extents = self.extents.copy()
        extents[prismatic] = np.maximum(extents[prismatic], values)
        return lever_arms(self.robot, self.body_joint, self.body_spheres, extents)

    def kernel_models(self) -> tuple[kernels.FilterModel, kernels.ExactModel]:
        """The filter model and the exact shapes as the kernels read them (views of the packed
        arrays), for Python code that calls a kernel taking them."""
        return (
            kernels.unpack_model(self.filter_floats, self.filter_ints),
            kernels.unpack_exact(self.exact_floats, self.exact_ints),
        )


def compile_world(
    robot: RobotModel, scene: Scene | None = None, *, use_gjk: bool = True
) -> CollisionWorld:
    """Compile ``robot`` in ``scene`` (empty by default) into a :class:`CollisionWorld`.

    ``use_gjk=False`` leaves the exact shapes out of the kernels (states the spheres cannot
    decide then go to coal, and the compiled planners are not available). Raises
    :class:`~tamp.errors.InputError` for a scene object named like a robot link, an attachment
    to an unknown link, or a robot geometry the checker does not support."""
    scene = scene if scene is not None else Scene()
    _check_names(robot, scene)
    part = _body_part(robot, scene)
    bodies = part.bodies
    obstacle_names = tuple(scene.objects)
    pairs = _select_pairs(scene, part, obstacle_names)
    pair_names = tuple(
        (bodies.names[a], bodies.names[b] if kind == PAIR_SELF else obstacle_names[b])
        for a, b, kind in zip(*pairs, strict=True)
    )
    filter_floats, filter_ints = _pack_filter(robot, part.sphere_arrays, scene, pairs)
    obstacle_exact = [exact_of_shape(o.shape, o.X_WO) for o in scene.objects.values()]
    exact_floats, exact_ints = pack_exact_shapes(
        bodies.exact, obstacle_exact, use_gjk, body_block=part.exact_block
    )
    extents, extent_limits, prismatic = part.extents, part.extent_limits, part.prismatic
    return CollisionWorld(
        robot=robot,
        scene=scene,
        body_names=tuple(bodies.names),
        n_robot_bodies=bodies.n_robot,
        body_joint=tuple(bodies.joints),
        body_spheres=tuple(bodies.spheres),
        attached_links=MappingProxyType(dict(bodies.attached_links)),
        obstacle_names=obstacle_names,
        pair_names=pair_names,
        pair_a=_frozen(pairs[0], np.int64),
        pair_b=_frozen(pairs[1], np.int64),
        pair_kind=_frozen(pairs[2], np.int64),
        filter_floats=_frozen(filter_floats),
        filter_ints=_frozen(filter_ints),
        exact_floats=_frozen(exact_floats),
        exact_ints=_frozen(exact_ints),
        levers=part.levers,
        extents=extents,
        extent_limits=extent_limits,
        prismatic=prismatic,
        _geometry_inputs=(tuple(bodies.objects), pairs),
    )


# ---------------------------------------------------------------------------- compile steps


def _check_names(robot: RobotModel, scene: Scene) -> None:
    """Refuse scene objects named like robot links and attachments to unknown links."""
    for name in scene.names:
        if name in robot.link_names:
            raise InputError(f"scene object {name!r} has the name of a robot link")
    for a in scene.attached.values():
        robot.check_link(a.link, where=f"attached object {a.name!r}")
        for link in a.touch_links:
            robot.check_link(link, where=f"attached object {a.name!r} touch_links")


@dataclass
class _Bodies:
    """The bodies as they are collected: names, pinocchio joints, sphere models and exact
    shapes (each in its joint's frame), pinocchio geometry objects, attachments."""

    names: list[str]
    joints: list[int]
    spheres: list[BodySpheres]
    exact: list[ExactShape]
    objects: list[Any]
    n_robot: int
    attached_links: dict[str, str]


#: the robot's own bodies (names, joints, sphere models, exact shapes), the same in every scene:
#: made once per robot model (a task that changes its scene at every step compiles a world per
#: scene; the robot's sphere rows had been most of that)
_ROBOT_BODIES: weakref.WeakKeyDictionary[Any, tuple] = weakref.WeakKeyDictionary()


def _robot_bodies(robot: RobotModel) -> tuple:
    """``(names, joints, spheres, exact)`` of the robot's collision geometries (cached)."""
    cached = _ROBOT_BODIES.get(robot)
    if cached is None:
        names, joints, body_rows, exact = [], [], [], []
        spheres = robot_spheres(robot)
        for k, g in enumerate(robot.collision_model.geometryObjects):
            X_JG = g.placement.homogeneous
            tree, inner = spheres[k]
            names.append(robot.geometry_links[k])
            joints.append(int(g.parentJoint))
            body_rows.append(body_spheres(tree, inner, X_JG))
            exact.append(exact_of_geometry(g, X_JG))
        cached = _ROBOT_BODIES[robot] = (
            tuple(names),
            tuple(joints),
            tuple(body_rows),
            tuple(exact),
        )
    return cached


def _collect_bodies(robot: RobotModel, scene: Scene) -> _Bodies:
    """The robot's collision geometries, then the scene's attached objects."""
    import pinocchio as pin

    names, joints, spheres, exact = _robot_bodies(robot)
    bodies = _Bodies(list(names), list(joints), list(spheres), list(exact), [], len(names), {})
    for g in robot.collision_model.geometryObjects:
        bodies.objects.append(g.copy() if hasattr(g, "copy") else g)
    for a in scene.attached.values():
        frame_id = robot.frame_id(a.link)
        frame = robot.model.frames[frame_id]
        X_JO = frame.placement.homogeneous @ a.X_LO
        joint = int(frame.parentJoint)
        bodies.objects.append(
            pin.GeometryObject(
                a.name, joint, frame_id, pin.SE3(X_JO[:3, :3], X_JO[:3, 3]), to_coal(a.shape)
            )
        )
        tree, inner = object_spheres(a.shape)
        bodies.names.append(a.name)
        bodies.joints.append(joint)
        bodies.spheres.append(body_spheres(tree, inner, X_JO))
        bodies.exact.append(exact_of_shape(a.shape, X_JO))
        bodies.attached_links[a.name] = a.link
    return bodies


@dataclass(frozen=True, eq=False)
class _BodyPart:
    """What a world takes from its robot and attached objects alone, the same for every scene
    with those attachments: the bodies, the pairs among them, their sphere filter arrays
    (:func:`_sphere_arrays`), their exact shapes' block
    (:func:`~tamp.core.collision.geometry.exact_block`), the prismatic extents the lever arms
    assume and the lever arms. Shared, read-only."""

    bodies: _Bodies
    #: the body-body pairs checked unless a scene allows them (:func:`_self_pairs`)
    self_pairs: tuple[tuple[int, int], ...]
    sphere_arrays: Mapping[str, np.ndarray]
    exact_block: Mapping[str, Any]
    extents: np.ndarray
    extent_limits: np.ndarray
    prismatic: np.ndarray
    levers: np.ndarray


#: per robot model, the body parts of the sets of attached objects met last (a task that
#: changes its scene at every step compiles a world per scene, but holds fewer sets of objects:
#: hanoi3 planned 222 scenes a run with 62 sets, a disk in one of its grasps or nothing; the
#: robot's and the held objects' rows, lever arms and exact shapes had been about half of each
#: build)
_BODY_PARTS: weakref.WeakKeyDictionary[Any, OrderedDict[tuple, _BodyPart]] = (
    weakref.WeakKeyDictionary()
)
_BODY_PARTS_SIZE = 128
_BODY_PARTS_LOCK = threading.Lock()


def _body_part(robot: RobotModel, scene: Scene) -> _BodyPart:
    """The :class:`_BodyPart` of ``robot`` holding ``scene``'s attached objects (cached by the
    attachments' collision keys, in the scene's order, which is the bodies' order)."""
    key = tuple(a.key() for a in scene.attached.values())
    with _BODY_PARTS_LOCK:
        parts = _BODY_PARTS.get(robot)
        if parts is None:
            parts = _BODY_PARTS[robot] = OrderedDict()
        part = parts.get(key)
        if part is not None:
            parts.move_to_end(key)
            return part
    bodies = _collect_bodies(robot, scene)
    j_kind = robot.kernel_arrays[3]
    prismatic = np.flatnonzero(j_kind == 1)
    extents = np.zeros(robot.nq)
    extents[prismatic] = np.maximum(np.abs(robot.lower[prismatic]), np.abs(robot.upper[prismatic]))
    extent_limits = np.full(robot.nq, np.inf)
    extent_limits[prismatic] = extents[prismatic] + 1e-12
    arrays = {k: _frozen(v) for k, v in _sphere_arrays(bodies).items()}
    block = exact_block(bodies.exact)
    part = _BodyPart(
        bodies=bodies,
        self_pairs=_self_pairs(robot, scene, bodies),
        sphere_arrays=MappingProxyType(arrays),
        exact_block=MappingProxyType(block),
        extents=_frozen(extents),
        extent_limits=_frozen(extent_limits),
        prismatic=_frozen(prismatic, np.int64),
        levers=lever_arms(robot, bodies.joints, bodies.spheres, extents),
    )
    with _BODY_PARTS_LOCK:
        parts[key] = part
        while len(parts) > _BODY_PARTS_SIZE:
            parts.popitem(last=False)
    return part


def _self_pairs(robot: RobotModel, scene: Scene, bodies: _Bodies) -> tuple[tuple[int, int], ...]:
    """The body-body pairs ``(i, k)``, ``i < k``, that are checked unless the scene allows
    them: not rigidly joined, not disabled by the robot's config, not an attached object and
    one of its touch links (all fixed by the robot and the attached objects)."""
    names, joints, n_robot = bodies.names, bodies.joints, bodies.n_robot
    disabled = robot.disabled_pairs
    out = []
    for i in range(len(names)):
        for k in range(i + 1, len(names)):
            if joints[i] == joints[k]:
                continue  # rigidly joined: they cannot move relative to each other
            a_name, b_name = names[i], names[k]
            if i < n_robot and k < n_robot and frozenset((a_name, b_name)) in disabled:
                continue
            if k >= n_robot and i < n_robot and a_name in scene.attached[b_name].touch_links:
                continue
            out.append((i, k))
    return tuple(out)


def _select_pairs(
    scene: Scene, part: _BodyPart, obstacle_names: tuple[str, ...]
) -> tuple[list[int], list[int], list[int]]:
    """``(a, b, kind)`` of every checked pair: the body-body pairs of ``part`` the scene does
    not allow first, then body-obstacle. (Only names that take part in an allowed pair are
    looked up.)"""
    names = part.bodies.names
    involved = {name for pair in scene.allowed for name in pair}
    pair_a: list[int] = []
    pair_b: list[int] = []
    pair_kind: list[int] = []
    for i, k in part.self_pairs:
        if names[i] in involved and names[k] in involved and scene.is_allowed(names[i], names[k]):
            continue
        pair_a.append(i)
        pair_b.append(k)
        pair_kind.append(PAIR_SELF)
    for i, name in enumerate(names):
        some = name in involved
        for o, o_name in enumerate(obstacle_names):
            if some and o_name in involved and scene.is_allowed(name, o_name):
                continue
            pair_a.append(i)
            pair_b.append(o)
            pair_kind.append(PAIR_WORLD)
    return pair_a, pair_b, pair_kind


def _geometry_model(
    scene: Scene,
    objects: tuple[Any, ...],
    pairs: tuple[list[int], list[int], list[int]],
    n_bodies: int,
) -> Any:
    """Pinocchio's ``GeometryModel`` of the bodies' geometry ``objects``, then ``scene``'s
    obstacles, and the pairs."""
    import pinocchio as pin

    gm = pin.GeometryModel()
    for obj in objects:
        gm.addGeometryObject(obj)
    for o in scene.objects.values():
        X = o.X_WO
        gm.addGeometryObject(
            pin.GeometryObject(o.name, 0, 0, pin.SE3(X[:3, :3], X[:3, 3]), to_coal(o.shape))
        )
    for a, b, kind in zip(*pairs, strict=True):
        gm.addCollisionPair(pin.CollisionPair(a, b if kind == PAIR_SELF else n_bodies + b))
    return gm


def _stack(rows: list[np.ndarray]) -> np.ndarray:
    """(N, 4) contiguous sphere rows of ``rows`` one under the other."""
    return np.ascontiguousarray(np.concatenate(rows) if rows else np.zeros((0, 4)), dtype=float)


def _sphere_arrays(bodies: _Bodies) -> dict[str, np.ndarray]:
    """The bodies' filter arrays: ``b_joint``, ``b_bound``, ``b_outer``, ``outer``,
    ``o_child``, ``fine``, ``b_inner``, ``inner`` (see :mod:`tamp.core.collision.kernels`)."""
    outer_rows, inner_rows, fine_rows = [], [], []
    b_outer, b_inner, o_child = [0], [0], [0]
    b_bound = np.zeros((len(bodies.names), 4))
    for b, spheres in enumerate(bodies.spheres):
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
    return {
        "b_joint": np.array([j - 1 for j in bodies.joints], dtype=np.int64),
        "b_bound": b_bound,
        "b_outer": np.array(b_outer, dtype=np.int64),
        "outer": _stack(outer_rows),
        "o_child": np.array(o_child, dtype=np.int64),
        "fine": _stack(fine_rows),
        "b_inner": np.array(b_inner, dtype=np.int64),
        "inner": _stack(inner_rows),
    }


def _obstacle_arrays(scene: Scene) -> dict[str, np.ndarray]:
    """The obstacles' filter arrays: ``o_kind``, ``o_X_OW``, ``o_param``, ``o_bound``,
    ``o_planes``, ``planes`` (see :mod:`tamp.core.collision.kernels`)."""
    n_obs = len(scene.objects)
    o_kind = np.zeros(n_obs, dtype=np.int64)
    o_X_OW = np.zeros((n_obs, 4, 4))
    o_param = np.zeros((n_obs, 3))
    o_bound = np.zeros((n_obs, 4))
    o_planes = [0]
    planes: list[np.ndarray] = []
    for o, obj in enumerate(scene.objects.values()):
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
            planes.append(mesh_planes(shape.path, shape.scale))
        else:  # pragma: no cover -- WorldObject validates its shape
            raise InputError(f"object {obj.name!r}: unsupported shape {shape!r}")
        o_planes.append(o_planes[-1] + (len(planes[-1]) if o_kind[o] == 3 else 0))
        o_bound[o] = (*(X[:3, :3] @ centre_O + X[:3, 3]), radius)
    return {
        "o_kind": o_kind,
        "o_X_OW": o_X_OW,
        "o_param": o_param,
        "o_bound": o_bound,
        "o_planes": np.array(o_planes, dtype=np.int64),
        "planes": _stack(planes),
    }


def _pack_filter(
    robot: RobotModel,
    sphere_arrays: Mapping[str, np.ndarray],
    scene: Scene,
    pairs: tuple[list[int], list[int], list[int]],
) -> tuple[np.ndarray, np.ndarray]:
    """The sphere filter's packed model (:func:`tamp.core.collision.kernels.pack`) of the
    bodies' ``sphere_arrays`` (:func:`_sphere_arrays`), ``scene``'s obstacles and ``pairs``."""
    j_parent, j_place, j_axis, j_kind = robot.kernel_arrays
    return kernels.pack(
        {
            "j_parent": j_parent,
            "j_place": j_place,
            "j_axis": j_axis,
            "j_kind": j_kind,
            **sphere_arrays,
            **_obstacle_arrays(scene),
            "p_a": np.array(pairs[0], dtype=np.int64),
            "p_b": np.array(pairs[1], dtype=np.int64),
            "p_kind": np.array(pairs[2], dtype=np.int64),
        }
    )


def lever_arms(
    robot: RobotModel,
    body_joint: list[int] | tuple[int, ...],
    spheres: list[BodySpheres] | tuple[BodySpheres, ...],
    extents: np.ndarray,
) -> np.ndarray:
    """(B, nq) lever arms, read-only: entry (b, i) bounds how far any point of body b moves per
    unit of joint i (m/rad; 1 for a prismatic joint; 0 when joint i does not move b). It is the
    largest distance from joint i's origin to the body, bounded through the chain by the
    triangle inequality, so it holds in every configuration whose prismatic joints are within
    ``extents`` (nq,) (m)."""
    model = robot.model
    j_kind = robot.kernel_arrays[3]
    parents = [model.parents[j] for j in range(model.njoints)]
    link_len = [0.0] + [
        float(np.linalg.norm(model.jointPlacements[j].translation)) for j in range(1, model.njoints)
    ]
    extent = [0.0] + [float(extents[j - 1]) for j in range(1, model.njoints)]
    levers = np.zeros((len(body_joint), robot.nq))
    for b, joint in enumerate(body_joint):
        rows = np.concatenate([spheres[b].coarse, *spheres[b].fine])
        chain = float((np.linalg.norm(rows[:, :3], axis=1) + rows[:, 3]).max())
        j = joint  # walk from the body's joint to the root, accumulating the chain length
        while j > 0:
            levers[b, j - 1] = 1.0 if j_kind[j - 1] == 1 else chain
            chain += link_len[j] + extent[j]
            j = parents[j]
    levers.setflags(write=False)
    return levers
