"""Triangle meshes for what the viewer draws: the robot's visual geometry and mesh objects.

:func:`robot_visuals` reads the robot's visual ``GeometryModel`` (pinocchio): each geometry
object has a mesh file (``meshPath``, scaled by ``meshScale``; OBJ, STL or DAE, read with
trimesh) or a primitive (box, cylinder, sphere), a ``placement`` in its parent joint's frame
and a colour. A mesh that carries its own material or texture keeps it; otherwise it is
painted in the URDF colour (``meshColor``).

Frames: :attr:`VisualPart.X_JG` is the geometry G in its parent joint J; metres.
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import logging
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tamp.core.shapes import Mesh
from tamp.errors import InputError

__all__ = ["VisualPart", "glb_bytes", "load_mesh", "robot_visuals", "shape_mesh"]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class VisualPart:
    """One visual geometry of the robot: ``name``, ``parent_joint`` (pinocchio joint index),
    pose ``X_JG`` in that joint's frame (4x4), the mesh (a ``trimesh.Trimesh``, already
    scaled, in G) and its colour: ``rgba`` in [0, 1], or None when the mesh carries its own
    vertex colours (sampled from its texture)."""

    name: str
    parent_joint: int
    X_JG: np.ndarray
    mesh: object
    rgba: tuple[float, float, float, float] | None


def _has_own_colours(mesh) -> bool:
    visual = getattr(mesh, "visual", None)
    kind = getattr(visual, "kind", None)
    if visual is None:
        return False
    if kind == "texture":
        return True
    if kind in ("face", "vertex"):
        colours = np.asarray(visual.face_colors if kind == "face" else visual.vertex_colors)
        return bool(len(colours)) and not np.all(colours == colours[0])
    return False


@functools.lru_cache(maxsize=128)
def _load_cached(path: str):
    import trimesh

    try:
        loaded = trimesh.load(path, force="mesh")
    except Exception as error:  # trimesh raises many kinds for unreadable files
        raise InputError(f"cannot read mesh file {path}: {error}") from None
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise InputError(f"mesh file {path} holds no triangles")
    return loaded


def load_mesh(path: str | Path, scale=(1.0, 1.0, 1.0)):
    """The mesh in ``path`` (a new ``trimesh.Trimesh``), scaled per axis by ``scale``."""
    p = Path(path)
    if not p.is_file():
        raise InputError(f"mesh file not found: {p}")
    mesh = _load_cached(str(p.resolve())).copy()
    s = np.asarray(scale, dtype=float).reshape(-1)
    if s.size == 1:
        s = np.repeat(s, 3)
    if not np.allclose(s, 1.0):
        T = np.eye(4)
        T[:3, :3] = np.diag(s)
        mesh.apply_transform(T)
    return mesh


def glb_bytes(mesh, rgba=None, *, roughness: float = 0.6, metallic: float = 0.0) -> bytes:
    """``mesh`` as a binary glTF with normals and one PBR material: base colour ``rgba`` (in
    [0, 1]; None: white, so the mesh's vertex colours show as they are), ``roughness`` and
    ``metallic`` in [0, 1].

    Why not trimesh's own export alone: it writes no material for vertex-coloured meshes, and
    glTF's default material is fully metallic, which renders black without an environment map.
    """
    import trimesh
    from trimesh.exchange.gltf import export_glb

    base = [1.0, 1.0, 1.0, 1.0] if rgba is None else [float(c) for c in rgba]

    def add_material(tree: dict) -> None:
        material: dict = {
            "pbrMetallicRoughness": {
                "baseColorFactor": base,
                "metallicFactor": float(metallic),
                "roughnessFactor": float(roughness),
            }
        }
        if base[3] < 1.0:
            material["alphaMode"] = "BLEND"
        tree["materials"] = [material]
        for m in tree.get("meshes", []):
            for primitive in m.get("primitives", []):
                primitive["material"] = 0

    return export_glb(trimesh.Scene(mesh), include_normals=True, tree_postprocessor=add_material)


def _plain(mesh):
    """``mesh`` without colours of its own (the material gives the colour)."""
    from trimesh.visual import ColorVisuals

    mesh.visual = ColorVisuals(mesh)
    return mesh


#: the ``format`` of a cached coloured mesh (see :func:`_visual_mesh`)
MESH_CACHE_FORMAT = "tamp-viewer-mesh/1"


def mesh_cache_path() -> Path:
    """``$TAMP_CACHE_DIR/viewer`` if that variable is set, else ``~/.cache/tamp/viewer``."""
    root = os.environ.get("TAMP_CACHE_DIR")
    base = Path(root).expanduser() if root else Path.home() / ".cache" / "tamp"
    return base / "viewer"


def _cache_file(path: str) -> tuple[Path, str]:
    st = os.stat(path)
    key = f"{MESH_CACHE_FORMAT}|{path}|{st.st_size}|{st.st_mtime_ns}"
    return mesh_cache_path() / (hashlib.sha1(key.encode()).hexdigest() + ".npz"), key


def _read_cached_colours(path: str):
    """The coloured mesh cached for the textured mesh file ``path``, or None (no cache
    entry, another key, or a file that cannot be read: it is made again)."""
    import trimesh

    try:
        file, key = _cache_file(path)
        with np.load(file, allow_pickle=False) as data:
            if str(data["key"]) != key:
                return None
            return trimesh.Trimesh(
                vertices=data["vertices"],
                faces=data["faces"],
                vertex_colors=data["colors"],
                process=False,
            )
    except Exception:  # a missing or damaged entry: made again (numpy/zipfile raise many kinds)
        return None


def _write_cached_colours(path: str, mesh) -> None:
    """Keep the coloured mesh of ``path`` on disk (atomically); a folder that cannot be
    written only costs the next start the conversion."""
    try:
        file, key = _cache_file(path)
        file.parent.mkdir(parents=True, exist_ok=True)
        fd, partial = tempfile.mkstemp(dir=file.parent, prefix=f".{file.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as out:
                np.savez(
                    out,
                    key=np.array(key),
                    vertices=np.asarray(mesh.vertices),
                    faces=np.asarray(mesh.faces),
                    colors=np.asarray(mesh.visual.vertex_colors, dtype=np.uint8),
                )
            os.chmod(partial, 0o644)  # mkstemp makes it private; the cache is for every user
            os.replace(partial, file)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(partial)
            raise
    except OSError as error:
        log.debug("viewer mesh cache not written for %s: %s", path, error)


def _textured(path: str) -> bool:
    """Whether a mesh file names a texture (an OBJ whose material library has ``map_Kd``)."""
    p = Path(path)
    if p.suffix.lower() != ".obj":
        return False
    try:
        with p.open(encoding="utf-8", errors="replace") as handle:
            libraries = [
                line.split(None, 1)[1].strip() for line in handle if line.startswith("mtllib ")
            ]
        return any(
            "map_Kd" in (p.parent / lib).read_text(encoding="utf-8", errors="replace")
            for lib in libraries
            if (p.parent / lib).is_file()
        )
    except OSError:
        return False


@functools.lru_cache(maxsize=128)
def _visual_mesh(path: str, scale: tuple[float, ...]):
    """A robot visual mesh, read once per process (do not change it: copy it).

    A textured mesh becomes vertex colours sampled from its texture (a much lighter GLB for
    the browser). That conversion (trimesh reading the OBJ and its images, sampling) takes
    about 2-3 s for the Panda, so its result is kept on disk (:func:`mesh_cache_path`, keyed
    by the file's path, size and modification time) and a later start reads it in
    milliseconds."""
    import trimesh
    from trimesh.visual import TextureVisuals

    if not Path(path).is_file():
        raise InputError(f"mesh file not found: {path}")
    mesh = _read_cached_colours(path) if _textured(path) else None
    if mesh is None:
        loaded = _load_cached(path)
        if isinstance(loaded.visual, TextureVisuals):
            # a new mesh, not a copy: copying a textured mesh deep-copies its images
            mesh = trimesh.Trimesh(
                vertices=np.array(loaded.vertices),
                faces=np.array(loaded.faces),
                visual=loaded.visual.to_color(),
                process=False,
            )
            mesh.merge_vertices()  # the UV seams split vertices; colours need no seams
            _write_cached_colours(path, mesh)
        else:
            mesh = loaded.copy()
    s = np.asarray(scale, dtype=float).reshape(-1)
    if s.size == 1:
        s = np.repeat(s, 3)
    if not np.allclose(s, 1.0):
        T = np.eye(4)
        T[:3, :3] = np.diag(s)
        mesh.apply_transform(T)
    return mesh


def _primitive(geometry):
    """A trimesh for a coal primitive, or None for anything else."""
    import coal
    import trimesh

    if isinstance(geometry, coal.Box):
        return trimesh.creation.box(extents=2.0 * np.asarray(geometry.halfSide))
    if isinstance(geometry, coal.Cylinder):
        return trimesh.creation.cylinder(radius=geometry.radius, height=2.0 * geometry.halfLength)
    if isinstance(geometry, coal.Sphere):
        return trimesh.creation.icosphere(subdivisions=3, radius=geometry.radius)
    return None


def robot_visuals(robot, *, default_rgba=(0.92, 0.92, 0.92, 1.0)) -> list[VisualPart]:
    """The visual parts of ``robot`` (a :class:`~tamp.core.robot_model.RobotModel`).

    A part whose mesh has no colours of its own is painted in its URDF colour, or in
    ``default_rgba`` when the URDF gives none. A part whose mesh cannot be read is left out
    with a warning (the viewer still works).
    """
    parts = []
    for g in robot.visual_model.geometryObjects:
        path = getattr(g, "meshPath", "") or ""
        if path and Path(path).is_file():
            scale = tuple(float(v) for v in np.asarray(g.meshScale, dtype=float).reshape(-1))
            try:
                mesh = _visual_mesh(str(Path(path).resolve()), scale).copy()
            except InputError as error:
                log.warning("robot %s: visual %s left out: %s", robot.name, g.name, error)
                continue
        else:
            mesh = _primitive(g.geometry)
            if mesh is None:
                log.warning("robot %s: visual %s: no mesh file, no primitive", robot.name, g.name)
                continue
        rgba: tuple[float, float, float, float] | None = None
        if not _has_own_colours(mesh):
            colour = np.asarray(g.meshColor, dtype=float)
            use = colour if colour.size == 4 and colour[3] > 0 else np.asarray(default_rgba)
            rgba = (float(use[0]), float(use[1]), float(use[2]), float(use[3]))
            _plain(mesh)
        X_JG = np.array(g.placement.homogeneous)
        parts.append(VisualPart(g.name, int(g.parentJoint), X_JG, mesh, rgba))
    return parts


def shape_mesh(shape: Mesh) -> object:
    """A scene object's mesh shape as an uncoloured trimesh in the object frame (m)."""
    return _plain(load_mesh(shape.path, shape.scale))
