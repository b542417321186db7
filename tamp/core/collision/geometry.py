"""The collision geometry of a robot and its scene, before it is packed for the kernels.

- Sphere models: outer sphere trees (coarse spheres that cover each convex piece, fine ones that
  cover it more tightly) and inner spheres (inside it) of the robot's collision geometries, of
  attached objects and of obstacles, each in the geometry's own frame (m). The robot's are kept
  on disk across processes (:func:`load_or_build_robot_spheres`), keyed by everything they
  depend on.
- Exact shapes for the compiled GJK (:mod:`tamp.core.collision.gjk_kernels`): polytopes (convex
  hulls of meshes, with their edge graphs), cylinders and boxes, packed by
  :func:`pack_exact_shapes`.

Used by :func:`tamp.core.collision.compile_world`.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tamp.core.collision import gjk_kernels as gjk
from tamp.core.collision import kernels
from tamp.core.collision.sphere_model import (
    SphereSet,
    SphereTree,
    load_sphere_models,
    save_sphere_models,
    sphere_cache_path,
    sphere_model_of_points,
)
from tamp.core.robot_model import RobotModel
from tamp.core.shapes import Box, Cylinder, Shape, Sphere, load_mesh_vertices
from tamp.errors import InputError

__all__ = [
    "BodySpheres",
    "ExactShape",
    "GeometryInput",
    "body_spheres",
    "build_robot_spheres",
    "exact_block",
    "exact_of_geometry",
    "exact_of_shape",
    "load_or_build_robot_spheres",
    "load_or_build_spheres",
    "mesh_hull",
    "mesh_planes",
    "object_spheres",
    "pack_exact_shapes",
    "robot_sphere_inputs",
    "robot_spheres",
    "shape_input",
    "shape_spheres",
    "sphere_cache_key",
    "sphere_sources",
]

log = logging.getLogger(__name__)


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
def shape_spheres(shape: Shape) -> tuple[SphereTree, SphereSet]:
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
def mesh_planes(path: str, scale: tuple[float, float, float]) -> np.ndarray:
    from scipy.spatial import ConvexHull

    vertices = load_mesh_vertices(path) * np.asarray(scale)
    return np.ascontiguousarray(ConvexHull(vertices).equations, dtype=float)


#: One robot collision geometry as the sphere models see it: ("box", size), ("sphere", radius),
#: ("capsule", radius, length), ("cylinder", radius, length) or ("points", vertices (N, 3)).
GeometryInput = tuple


def robot_sphere_inputs(robot: RobotModel) -> list[GeometryInput]:
    """What the sphere models of ``robot``'s collision geometries are built from, in order:
    primitives' kinds and sizes (m) and meshes' scaled vertices (the mesh files are already
    loaded with the robot). Raises InputError for a geometry the checker does not support."""
    import coal

    inputs: list[GeometryInput] = []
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


def build_robot_spheres(
    inputs: list[GeometryInput],
) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """Outer sphere trees and inner spheres of each of ``inputs`` (see
    :func:`robot_sphere_inputs`), each in the geometry's own frame."""
    spheres = []
    for kind, *args in inputs:
        if kind == "box":
            spheres.append(shape_spheres(Box(args[0])))
        elif kind == "sphere":
            spheres.append(shape_spheres(Sphere(args[0])))
        elif kind == "capsule":
            # covered by the cylinder around it; its inner spheres from the cylinder inside it
            r, h = args
            tree, _ = shape_spheres(Cylinder(r, h + 2.0 * r))
            _, inner = shape_spheres(Cylinder(r, h))
            spheres.append((tree, inner))
        elif kind == "cylinder":
            spheres.append(shape_spheres(Cylinder(*args)))
        else:
            spheres.append(sphere_model_of_points(args[0]))
    return tuple(spheres)


@functools.cache
def sphere_sources() -> str:
    """The code the robot's sphere models come from: :mod:`tamp.core.collision.sphere_model`, the
    functions here that call it, and the numpy and scipy (qhull) versions; read once per
    process."""
    import inspect

    import scipy

    from tamp.core.collision import sphere_model

    parts = [Path(sphere_model.__file__).read_text(encoding="utf-8")]
    for function in (build_robot_spheres, shape_spheres, _cylinder_points):
        parts.append(inspect.getsource(function))
    parts.append(f"numpy {np.__version__} scipy {scipy.__version__}")
    return "\n".join(parts)


def sphere_cache_key(inputs: list[GeometryInput], sources: str) -> str:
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


def load_or_build_robot_spheres(
    robot: RobotModel, folder: Path | None = None
) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """:func:`build_robot_spheres` of ``robot``, read from ``folder`` (by default
    :func:`~tamp.core.collision.sphere_model.sphere_cache_path`) when built before from the same
    inputs by the same code, else built and stored there (:func:`load_or_build_spheres`):
    building takes about 3 s for the Panda, reading a few milliseconds."""
    return load_or_build_spheres(robot_sphere_inputs(robot), folder)


def shape_input(shape: Shape) -> GeometryInput:
    """What the sphere models of a scene object's ``shape`` are built from (as
    :func:`robot_sphere_inputs` says it for a robot's geometries): the same models as
    :func:`shape_spheres` gives."""
    if isinstance(shape, Box):
        return ("box", tuple(float(v) for v in shape.size))
    if isinstance(shape, Sphere):
        return ("sphere", float(shape.radius))
    if isinstance(shape, Cylinder):
        return ("cylinder", float(shape.radius), float(shape.length))
    vertices = load_mesh_vertices(shape.path) * np.asarray(shape.scale)
    return ("points", np.ascontiguousarray(vertices, dtype=float))


@functools.lru_cache(maxsize=512)
def object_spheres(shape: Shape) -> tuple[SphereTree, SphereSet]:
    """:func:`shape_spheres` of a scene object (one the robot holds), kept on disk across
    processes like the robot's (:func:`load_or_build_spheres`): each process that plans (the
    planning process, every stage worker) would otherwise build them at its first scene with
    the object held, inside its planning time (the demo bottle, a cylinder: 0.19 s)."""
    return load_or_build_spheres([shape_input(shape)])[0]


def load_or_build_spheres(
    inputs: list[GeometryInput], folder: Path | None = None
) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """:func:`build_robot_spheres` of ``inputs``, read from ``folder`` (by default
    :func:`~tamp.core.collision.sphere_model.sphere_cache_path`) when built before from the same
    inputs by the same code, else built and stored there. A cache that cannot be read or written
    (damaged, a read-only folder) is rebuilt or skipped with a debug message, never an error."""
    key = sphere_cache_key(inputs, sphere_sources())
    file = (folder if folder is not None else sphere_cache_path()) / f"{key[:32]}.npz"
    try:
        return load_sphere_models(file, key=key)
    except FileNotFoundError:
        pass
    except (OSError, ValueError) as error:
        log.debug("sphere cache %s not used, rebuilding: %s", file, error)
    spheres = build_robot_spheres(inputs)
    try:
        save_sphere_models(file, spheres, key=key)
    except OSError as error:  # (a read-only folder, a full disk): the models are still good
        log.debug("sphere cache %s not written: %s", file, error)
    return spheres


@functools.lru_cache(maxsize=16)
def robot_spheres(robot: RobotModel) -> tuple[tuple[SphereTree, SphereSet], ...]:
    """Outer sphere trees and inner spheres of every collision geometry of ``robot``, each in
    the geometry's own frame; kept on disk across processes (see
    :func:`load_or_build_robot_spheres`)."""
    return load_or_build_robot_spheres(robot)


@dataclass(frozen=True)
class ExactShape:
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
def mesh_hull(path: str, scale: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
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


def exact_of_shape(shape: Shape, X: np.ndarray) -> ExactShape:
    if isinstance(shape, Box):
        return ExactShape(gjk.BOX, np.zeros((0, 3)), X, half3=tuple(np.asarray(shape.size) / 2))
    if isinstance(shape, Cylinder):
        return ExactShape(gjk.CYLINDER, np.zeros((0, 3)), X, shape.radius, shape.length / 2)
    if isinstance(shape, Sphere):
        return ExactShape(gjk.POLYTOPE, np.zeros((1, 3)), X, shape.radius)
    vertices, edges = mesh_hull(shape.path, shape.scale)
    return ExactShape(gjk.POLYTOPE, vertices, X, edges=edges)


def exact_of_geometry(geometry, X_JG: np.ndarray) -> ExactShape:
    """The exact shape of a robot collision geometry (coal primitive or convexified mesh)."""
    import coal

    shape = geometry.geometry
    if isinstance(shape, coal.Box):
        return ExactShape(gjk.BOX, np.zeros((0, 3)), X_JG, half3=tuple(shape.halfSide))
    if isinstance(shape, coal.Sphere):
        return ExactShape(gjk.POLYTOPE, np.zeros((1, 3)), X_JG, float(shape.radius))
    if isinstance(shape, coal.Capsule):
        h = float(shape.halfLength)
        ends = np.array([[0.0, 0.0, -h], [0.0, 0.0, h]])
        return ExactShape(gjk.POLYTOPE, ends, X_JG, float(shape.radius))
    if isinstance(shape, coal.Cylinder):
        return ExactShape(
            gjk.CYLINDER, np.zeros((0, 3)), X_JG, float(shape.radius), float(shape.halfLength)
        )
    vertices, edges = mesh_hull(geometry.meshPath, tuple(np.asarray(geometry.meshScale)))
    return ExactShape(gjk.POLYTOPE, vertices, X_JG, edges=edges)


def exact_block(shapes: list[ExactShape] | tuple[ExactShape, ...]) -> dict[str, Any]:
    """The compiled GJK's arrays of ``shapes`` (one side of :func:`pack_exact_shapes`: the
    bodies' or the obstacles'): kinds, vertex offsets, vertices, poses, parameters and the
    polytopes' edge graphs as CSR. Read-only use: a world's robot side is made once and
    shared (:func:`tamp.core.collision.world.compile_world`)."""
    offsets = [0]
    for shape in shapes:
        offsets.append(offsets[-1] + len(shape.vertices))
    vertices = np.concatenate([shape.vertices for shape in shapes]) if shapes else np.zeros((0, 3))
    poses = np.array(
        [np.concatenate([shape.pose[:3, :3].reshape(-1), shape.pose[:3, 3]]) for shape in shapes]
    ).reshape(-1, 12)
    params = np.array([[shape.radius, shape.half, *shape.half3] for shape in shapes]).reshape(-1, 5)
    kinds = np.array([shape.kind for shape in shapes], dtype=np.int64)
    # the polytopes' edge graphs, as CSR over the concatenated vertices: each vertex's
    # neighbours in the order of the edges (a stable sort of both directions of every edge,
    # interleaved, by their first vertex; in numpy, as a Python loop over the Panda's hull
    # edges this took 15 of a checker build's 23 ms)
    ends = [
        shape.edges.reshape(-1, 2) + first for shape, first in zip(shapes, offsets, strict=False)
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


def pack_exact_shapes(
    bodies: list[ExactShape],
    obstacles: list[ExactShape],
    enabled: bool,
    *,
    body_block: Mapping[str, Any] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """The exact shapes of ``bodies`` and ``obstacles`` packed for the compiled GJK
    (:func:`tamp.core.collision.kernels.pack_exact`); ``enabled`` False marks them unused
    (states the spheres cannot decide then go to coal). ``body_block``: the bodies'
    :func:`exact_block`, when the caller keeps it."""
    b = exact_block(bodies) if body_block is None else body_block
    o = exact_block(obstacles)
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
class BodySpheres:
    """A body's spheres in its joint's frame: coarse rows, fine rows per coarse row, inner."""

    coarse: np.ndarray
    fine: tuple[np.ndarray, ...]
    inner: np.ndarray


def body_spheres(tree: SphereTree, inner: SphereSet, X_JB: np.ndarray) -> BodySpheres:
    return BodySpheres(
        _rows(tree.coarse, X_JB), tuple(_rows(f, X_JB) for f in tree.fine), _rows(inner, X_JB)
    )
