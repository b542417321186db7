"""Geometric shapes of scene objects and attached bodies, as immutable values.

Every shape is described in its own frame O:

- :class:`Box` -- full side lengths ``size = (dx, dy, dz)`` in metres, centred on O.
- :class:`Cylinder` -- ``radius`` and full ``length`` along O's z axis, centred on O.
- :class:`Sphere` -- ``radius``, centred on O.
- :class:`Mesh` -- a triangle mesh file (OBJ or STL) in O's coordinates, times ``scale``;
  collision checking uses its convex hull.

Shapes validate on construction (a negative size raises :class:`~tamp.errors.InputError` that
names the value) and can turn themselves into coal collision geometry with :func:`to_coal`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np

from tamp.core.robot_config import is_file, usable_path
from tamp.errors import InputError

if TYPE_CHECKING:
    import coal

_T = TypeVar("_T")

__all__ = [
    "Box",
    "Cylinder",
    "Mesh",
    "Shape",
    "Sphere",
    "load_mesh_vertices",
    "shape_from_dict",
    "to_coal",
]


def _positive(name: str, value: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise InputError(f"{what}: {name} must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise InputError(f"{what}: {name} must be positive and finite, got {value!r}")
    return value


@dataclass(frozen=True)
class Box:
    """Axis-aligned box in its own frame: full side lengths ``size`` (m), centred."""

    size: tuple[float, float, float]

    def __post_init__(self) -> None:
        if not isinstance(self.size, tuple | list | np.ndarray) or len(self.size) != 3:
            raise InputError(f"box: size must have 3 values, got {self.size!r}")
        object.__setattr__(
            self, "size", tuple(_positive(f"size[{i}]", v, "box") for i, v in enumerate(self.size))
        )

    @property
    def half_extents(self) -> np.ndarray:
        """Half side lengths (m)."""
        return np.asarray(self.size) / 2.0

    def bounding_radius(self) -> float:
        """Radius of the smallest sphere about O that contains the shape (m)."""
        return float(np.linalg.norm(self.half_extents))


@dataclass(frozen=True)
class Cylinder:
    """Cylinder about its frame's z axis: ``radius`` and full ``length`` (m), centred."""

    radius: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("radius", self.radius, "cylinder"))
        object.__setattr__(self, "length", _positive("length", self.length, "cylinder"))

    def bounding_radius(self) -> float:
        """Radius of the smallest sphere about O that contains the shape (m)."""
        return math.hypot(self.radius, self.length / 2.0)


@dataclass(frozen=True)
class Sphere:
    """Sphere of ``radius`` (m) centred on its frame."""

    radius: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", _positive("radius", self.radius, "sphere"))

    def bounding_radius(self) -> float:
        """Radius of the smallest sphere about O that contains the shape (m)."""
        return self.radius


@dataclass(frozen=True)
class Mesh:
    """Triangle mesh from ``path`` (OBJ or STL; metres after ``scale``), in the object frame.

    The file is read on construction so that a missing or broken file is reported at once, with
    its path and the reason.
    """

    path: str
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        object.__setattr__(self, "scale", _mesh_scale(self.scale, f"mesh {self.path}"))
        object.__setattr__(self, "path", _mesh_path(self.path))
        self.vertices()  # fail now, with the file and the reason, not deep inside a checker

    def vertices(self) -> np.ndarray:
        """Vertices (N, 3) in the object frame, scaled (m)."""
        return load_mesh_vertices(self.path) * np.asarray(self.scale)

    def bounding_radius(self) -> float:
        """Radius of the smallest sphere about O that contains the shape (m)."""
        return float(np.linalg.norm(self.vertices(), axis=1).max())


Shape = Box | Cylinder | Sphere | Mesh


def _mesh_scale(scale: Any, what: str) -> tuple[float, float, float]:
    """A mesh scale: one positive number or three; raises InputError naming ``what``."""
    if isinstance(scale, int | float):
        scale = (float(scale),) * 3
    if len(scale) != 3:
        raise InputError(f"{what}: scale must have 3 values, got {scale!r}")
    x, y, z = (_positive(f"scale[{i}]", v, what) for i, v in enumerate(scale))
    return x, y, z


def _mesh_path(path: Any) -> str:
    """The absolute path of a mesh file (``~`` expanded); InputError for a path that names no
    place (a NUL character, ``~user`` of an unknown user)."""
    if not isinstance(path, str | Path):
        raise InputError(f"a mesh path must be a string, got {path!r}")
    return str(usable_path(str(path), what="mesh path"))


@functools.lru_cache(maxsize=256)
def _load_mesh(path: str) -> tuple[np.ndarray, np.ndarray]:
    import trimesh

    file = Path(path)
    if not is_file(file):
        raise InputError(f"mesh file not found: {path}")
    if file.suffix.lower() not in (".obj", ".stl", ".ply", ".off", ".glb", ".gltf", ".dae"):
        raise InputError(f"mesh {path}: unsupported format {file.suffix!r}; use OBJ or STL")
    try:
        loaded = trimesh.load(path, force="mesh", process=False)
    except Exception as error:  # trimesh raises many kinds; all mean "this file does not load"
        raise InputError(f"mesh {path} does not load: {error}") from None
    vertices = np.asarray(getattr(loaded, "vertices", np.zeros((0, 3))), dtype=float)
    faces = np.asarray(getattr(loaded, "faces", np.zeros((0, 3))), dtype=np.int64)
    if len(faces) == 0:
        raise InputError(f"mesh {path} does not load: it has no triangles")
    if not np.isfinite(vertices).all():
        raise InputError(f"mesh {path} does not load: it has non-finite vertices")
    check_solid(vertices, f"mesh {path}")
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return vertices, faces


def check_solid(vertices: np.ndarray, what: str) -> None:
    """Raise InputError unless ``vertices`` span three dimensions (a convex hull with volume).

    Coal's hull (qhull) crashes the process on flat or degenerate point sets, so this runs
    before any hull is built.
    """
    points = np.asarray(vertices, dtype=float).reshape(-1, 3)
    if len(points) < 4:
        raise InputError(f"{what}: a solid needs at least 4 vertices, got {len(points)}")
    centred = points - points.mean(axis=0)
    singular = np.linalg.svd(centred, compute_uv=False)
    size = float(np.abs(centred).max())
    if size <= 0 or singular[-1] <= 1e-9 * max(size, 1e-12) * np.sqrt(len(points)):
        raise InputError(
            f"{what}: its vertices are flat (they span no volume), so it has no convex hull "
            "to check collisions with"
        )


def load_mesh_vertices(path: str | Path) -> np.ndarray:
    """Vertices (N, 3) of a mesh file, unscaled; cached by path. Raises InputError naming the
    file when it is missing or does not load."""
    return _load_mesh(str(path))[0]


def load_mesh_faces(path: str | Path) -> np.ndarray:
    """Triangle indices (M, 3) of a mesh file; cached by path."""
    return _load_mesh(str(path))[1]


def shape_from_dict(
    data: Mapping[str, Any], *, where: str = "shape", path: str | Path | None = None
) -> Shape:
    """Build a shape from ``{"type": "box", "size": [...]}`` and the like (as in task YAML).

    Raises InputError naming ``where`` (``object 'table'``) and what is wrong. Given the YAML
    file ``path`` that ``data`` was read from (a :class:`~tamp.core.yaml_io.LineDict`), with
    ``where`` its key path (``objects[0].shape``), the error points at the key at fault and
    its line: ``size`` for a negative box size (``robot.yaml:14 (objects[0].shape.size)``),
    ``radius`` or ``length`` for a cylinder, ``type`` for an unknown type, the shape's own
    line for a missing key.
    """

    def at(key: str) -> str:
        if path is not None:
            from tamp.core.yaml_io import where as yaml_where

            return yaml_where(path, data, key, f"{where}.{key}")
        return where

    if not isinstance(data, Mapping):
        raise InputError(f"a shape must be a mapping with a 'type', got {data!r}", where=where)
    kind = data.get("type")
    if not isinstance(kind, str) or kind not in _SHAPE_KEYS:
        raise InputError(
            f"unknown shape type {kind!r}; expected box, cylinder, sphere, mesh", where=at("type")
        )
    for key in _SHAPE_KEYS[kind]:
        if key not in data:
            raise InputError(f"a {kind} needs the key {key!r}", where=at(key))
    if kind == "box":
        return _at_key(at("size"), lambda: Box(tuple(data["size"])))
    if kind == "cylinder":
        radius = _at_key(at("radius"), lambda: _positive("radius", data["radius"], "cylinder"))
        length = _at_key(at("length"), lambda: _positive("length", data["length"], "cylinder"))
        return Cylinder(radius, length)
    if kind == "sphere":
        return _at_key(at("radius"), lambda: Sphere(data["radius"]))
    scale = data.get("scale", (1.0, 1.0, 1.0))
    scale = tuple(scale) if isinstance(scale, list | tuple) else scale
    mesh_scale = _at_key(at("scale"), lambda: _mesh_scale(scale, f"mesh {data['path']}"))
    return _at_key(at("path"), lambda: Mesh(data["path"], mesh_scale))


#: The keys each shape type needs.
_SHAPE_KEYS: dict[str, tuple[str, ...]] = {
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "sphere": ("radius",),
    "mesh": ("path",),
}


def _at_key(where: str, build: Callable[[], _T]) -> _T:
    """``build()``, with an InputError or a bad value reported at ``where``."""
    try:
        return build()
    except InputError as error:
        raise InputError(str(error), where=where) from None
    except (TypeError, ValueError) as error:
        raise InputError(f"bad value: {error}", where=where) from None


@functools.lru_cache(maxsize=512)
def _mesh_hull(path: str, scale: tuple[float, float, float]) -> coal.ConvexBase:
    import coal

    vertices = np.ascontiguousarray(load_mesh_vertices(path) * np.asarray(scale), dtype=float)
    # coal's buildConvexHull (qhull) computes a real hull; buildConvexRepresentation does not.
    bvh = coal.BVHModelOBBRSS()
    bvh.beginModel(0, len(vertices))
    bvh.addVertices(vertices)
    bvh.endModel()
    bvh.buildConvexHull(True, "Qt")
    return bvh.convex


def to_coal(shape: Shape) -> coal.CollisionGeometry:
    """Coal geometry for ``shape``: exact primitives, the convex hull for meshes.

    Coal's ``Cylinder(radius, length)`` is about z, centred, as ours; ``Box`` takes full sizes.
    """
    import coal

    if isinstance(shape, Box):
        return coal.Box(*shape.size)
    if isinstance(shape, Cylinder):
        return coal.Cylinder(shape.radius, shape.length)
    if isinstance(shape, Sphere):
        return coal.Sphere(shape.radius)
    if isinstance(shape, Mesh):
        return _mesh_hull(shape.path, shape.scale)
    raise InputError(f"not a shape: {shape!r}")
