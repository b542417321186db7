"""Triangle meshes for what the viewer draws: the robot's visual geometry and mesh objects.

:func:`robot_visuals` reads the robot's visual ``GeometryModel`` (pinocchio): each geometry
object has a mesh file (``meshPath``, scaled by ``meshScale``; OBJ, STL or DAE, read with
trimesh) or a primitive (box, cylinder, sphere), a ``placement`` in its parent joint's frame
and a colour. A mesh that carries its own material or texture keeps it; otherwise it is
painted in the URDF colour (``meshColor``).

The viewer draws the robot from decimated meshes (:func:`decimate`, quadric edge collapse by
``fast-simplification``, :data:`DETAIL` of the triangles kept): the Panda's visual meshes hold
about 100,000 triangles, which cost a browser that renders in software (headless Chromium,
a machine without a GPU) seconds to parse, upload and draw; at 20 % the arm looks much the same at
the viewer's distances (docs/viewer.md shows both). The decimated mesh is kept on disk
(:func:`mesh_cache_path`) with the colours sampled from a texture, so a later start reads it
in milliseconds.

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

__all__ = [
    "DETAIL",
    "VisualPart",
    "decimate",
    "glb_bytes",
    "grid_meshes",
    "load_mesh",
    "mesh_cache_path",
    "part_glb",
    "robot_visuals",
    "shape_mesh",
    "warm_mesh_cache",
]

log = logging.getLogger(__name__)


@dataclass(frozen=True, eq=False)
class VisualPart:
    """One visual geometry of the robot: ``name``, ``parent_joint`` (pinocchio joint index),
    pose ``X_JG`` in that joint's frame (4x4), the mesh (a ``trimesh.Trimesh``, already
    scaled, in G) and its colour: ``rgba`` in [0, 1], or None when the mesh carries its own
    vertex colours (sampled from its texture). ``source`` names the mesh file, its scale and
    the detail it was drawn at (None for a primitive), so the same part of another start can
    reuse its glTF bytes (:func:`part_glb`)."""

    name: str
    parent_joint: int
    X_JG: np.ndarray
    mesh: object
    rgba: tuple[float, float, float, float] | None
    source: tuple | None = None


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


def glb_bytes(
    mesh, rgba=None, *, roughness: float = 0.6, metallic: float = 0.0, unlit: bool = False
) -> bytes:
    """``mesh`` as a binary glTF with normals and one PBR material: base colour ``rgba`` (in
    [0, 1]; None: white, so the mesh's vertex colours show as they are), ``roughness`` and
    ``metallic`` in [0, 1]; ``unlit``: drawn in its colour whatever the lights
    (``KHR_materials_unlit``, a basic material in three.js).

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
        if unlit:
            material["extensions"] = {"KHR_materials_unlit": {}}
            used = tree.setdefault("extensionsUsed", [])
            if "KHR_materials_unlit" not in used:
                used.append("KHR_materials_unlit")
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


#: the ``format`` of a cached robot visual mesh (see :func:`_visual_mesh`)
MESH_CACHE_FORMAT = "tamp-viewer-mesh/2"
#: the share of a robot visual mesh's triangles the viewer draws (see :func:`decimate`)
DETAIL = 0.2
#: a mesh with fewer triangles than this is drawn as it is
MIN_FACES = 400


def mesh_cache_path() -> Path:
    """``$TAMP_CACHE_DIR/viewer`` if that variable is set, else ``~/.cache/tamp/viewer``."""
    root = os.environ.get("TAMP_CACHE_DIR")
    base = Path(root).expanduser() if root else Path.home() / ".cache" / "tamp"
    return base / "viewer"


def _cache_file(path: str, detail: float) -> tuple[Path, str]:
    st = os.stat(path)
    key = f"{MESH_CACHE_FORMAT}|{path}|{st.st_size}|{st.st_mtime_ns}|{detail:.6g}"
    return mesh_cache_path() / (hashlib.sha1(key.encode()).hexdigest() + ".npz"), key


def _read_cached(path: str, detail: float):
    """The mesh cached for the mesh file ``path`` at ``detail``, or None (no cache entry,
    another key, or a file that cannot be read: it is made again)."""
    import trimesh

    try:
        file, key = _cache_file(path, detail)
        with np.load(file, allow_pickle=False) as data:
            if str(data["key"]) != key:
                return None
            colours = data["colors"]
            return trimesh.Trimesh(
                vertices=data["vertices"],
                faces=data["faces"],
                vertex_colors=colours if len(colours) else None,
                process=False,
            )
    except Exception:  # a missing or damaged entry: made again (numpy/zipfile raise many kinds)
        return None


def _write_cached(path: str, detail: float, mesh) -> None:
    """Keep the mesh made of ``path`` at ``detail`` on disk (atomically); a folder that
    cannot be written only costs the next start the conversion."""
    colours = (
        np.asarray(mesh.visual.vertex_colors, dtype=np.uint8)
        if getattr(mesh.visual, "kind", None) == "vertex"
        else np.zeros((0, 4), dtype=np.uint8)
    )
    try:
        file, key = _cache_file(path, detail)
        file.parent.mkdir(parents=True, exist_ok=True)
        fd, partial = tempfile.mkstemp(dir=file.parent, prefix=f".{file.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as out:
                np.savez(
                    out,
                    key=np.array(key),
                    vertices=np.asarray(mesh.vertices),
                    faces=np.asarray(mesh.faces),
                    colors=colours,
                )
            os.chmod(partial, 0o644)  # mkstemp makes it private; the cache is for every user
            os.replace(partial, file)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(partial)
            raise
    except OSError as error:
        log.debug("viewer mesh cache not written for %s: %s", path, error)


def decimate(mesh, detail: float = DETAIL):
    """``mesh`` (a ``trimesh.Trimesh``) with about ``detail`` (in (0, 1]) of its triangles,
    at least :data:`MIN_FACES`, by quadric edge collapse (``fast-simplification``; Garland and
    Heckbert 1997). Vertex colours follow: a kept vertex gets the mean colour of the vertices
    collapsed into it. Returns ``mesh`` itself when there is nothing to remove, and (with a
    warning) when ``fast-simplification`` is not installed."""
    import trimesh

    if not 0.0 < detail <= 1.0:
        raise InputError(f"mesh detail must be in (0, 1], got {detail!r}")
    faces = np.asarray(mesh.faces)
    target = max(MIN_FACES, int(len(faces) * float(detail)))
    if target >= len(faces):
        return mesh
    try:
        import fast_simplification
    except ImportError:
        log.warning("fast-simplification is not installed: the robot is drawn at full detail")
        return mesh
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    _, _, collapses = fast_simplification.simplify(
        vertices, faces, target_count=target, return_collapses=True
    )
    points, triangles, mapping = fast_simplification.replay_simplification(
        vertices, faces.astype(np.int64), collapses
    )
    colours = None
    if getattr(mesh.visual, "kind", None) == "vertex":
        source = np.asarray(mesh.visual.vertex_colors, dtype=float)
        kept = mapping >= 0
        total = np.zeros((len(points), source.shape[1]))
        count = np.zeros(len(points))
        np.add.at(total, mapping[kept], source[kept])
        np.add.at(count, mapping[kept], 1.0)
        colours = np.round(total / np.maximum(count, 1.0)[:, None]).astype(np.uint8)
    return trimesh.Trimesh(
        vertices=np.asarray(points, dtype=np.float64),
        faces=np.asarray(triangles, dtype=np.int64),
        vertex_colors=colours,
        process=False,
    )


@functools.lru_cache(maxsize=128)
def _visual_mesh(path: str, scale: tuple[float, ...], detail: float = DETAIL):
    """A robot visual mesh at ``detail`` (see :func:`decimate`), read once per process (do
    not change it: copy it).

    A textured mesh becomes vertex colours sampled from its texture (a much lighter GLB for
    the browser). That conversion (trimesh reading the OBJ and its images, sampling) takes
    about 2-3 s for the Panda and the decimation a few tenths, so the result is kept on disk
    (:func:`mesh_cache_path`, keyed by the file's path, size and modification time and the
    detail) and a later start reads it in milliseconds."""
    import trimesh
    from trimesh.visual import TextureVisuals

    if not Path(path).is_file():
        raise InputError(f"mesh file not found: {path}")
    mesh = _read_cached(path, detail)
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
        else:
            mesh = loaded.copy()
        if detail < 1.0:
            mesh = decimate(mesh, detail)
        _write_cached(path, detail, mesh)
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


def robot_visuals(
    robot, *, default_rgba=(0.92, 0.92, 0.92, 1.0), detail: float = DETAIL
) -> list[VisualPart]:
    """The visual parts of ``robot`` (a :class:`~tamp.core.robot_model.RobotModel`), their
    meshes at ``detail`` (the share of triangles kept, in (0, 1]; 1: as in the files; see
    :func:`decimate`).

    A part whose mesh has no colours of its own is painted in its URDF colour, or in
    ``default_rgba`` when the URDF gives none. A part whose mesh cannot be read is left out
    with a warning (the viewer still works).
    """
    detail = float(detail)
    if not 0.0 < detail <= 1.0:
        raise InputError(f"mesh detail must be in (0, 1], got {detail!r}")
    parts = []
    for g in robot.visual_model.geometryObjects:
        path = getattr(g, "meshPath", "") or ""
        source = None
        if path and Path(path).is_file():
            scale = tuple(float(v) for v in np.asarray(g.meshScale, dtype=float).reshape(-1))
            resolved = str(Path(path).resolve())
            try:
                mesh = _visual_mesh(resolved, scale, detail).copy()
            except InputError as error:
                log.warning("robot %s: visual %s left out: %s", robot.name, g.name, error)
                continue
            st = os.stat(resolved)
            source = (resolved, st.st_size, st.st_mtime_ns, scale, detail)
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
        parts.append(VisualPart(g.name, int(g.parentJoint), X_JG, mesh, rgba, source))
    return parts


#: glTF bytes of robot parts made in this process, by (source, colour, roughness)
_PART_GLBS: dict[tuple, bytes] = {}
#: at most this many kept (a robot has tens of parts)
MAX_PART_GLBS = 256


def part_glb(part: VisualPart, *, roughness: float = 0.6) -> bytes:
    """``part``'s mesh as binary glTF (:func:`glb_bytes` with its colour and ``roughness``),
    made once per process for a part read from a mesh file: the next viewer started in
    the process (or the next :meth:`~web_viewer.app.Viewer.load`) sends the same bytes."""
    if part.source is None:
        return glb_bytes(part.mesh, part.rgba, roughness=roughness)
    key = (part.source, part.rgba, float(roughness))
    glb = _PART_GLBS.get(key)
    if glb is None:
        glb = glb_bytes(part.mesh, part.rgba, roughness=roughness)
        if len(_PART_GLBS) >= MAX_PART_GLBS:
            _PART_GLBS.clear()
        _PART_GLBS[key] = glb
    return glb


def warm_mesh_cache(robot, *, detail: float = DETAIL) -> float:
    """Make sure the disk cache (:func:`mesh_cache_path`) holds ``robot``'s visual meshes at
    ``detail`` (the texture colours sampled and the meshes decimated: 3-4 s for the Panda the
    first time on a machine, then nothing) and return the seconds it took. The meshes (and
    their glTF bytes, :func:`part_glb`) are not kept in this process's memory, so the next
    :func:`robot_visuals` reads them from disk as a new process would; a setup step, like
    compiling kernels, that a benchmark reports apart."""
    import time

    t0 = time.perf_counter()
    robot_visuals(robot, detail=detail)
    _visual_mesh.cache_clear()
    _PART_GLBS.clear()
    return time.perf_counter() - t0


def grid_meshes(
    width: float,
    height: float,
    *,
    cell: float,
    section: float,
    cell_width: float = 0.003,
    section_width: float = 0.006,
    z: float = 0.0005,
) -> tuple[object, object]:
    """The lines of a ``width`` x ``height`` grid (m, centred on the origin, in the plane at
    height ``z``) as two triangle meshes of thin flat strips facing +z: the cell lines every
    ``cell`` m (``cell_width`` wide) and the section lines every ``section`` m
    (``section_width`` wide; a section line is not drawn as a cell line too). A strip has
    two triangles, so a 3 m grid of 0.1 m cells is a few hundred triangles that fill only
    the pixels of its lines (viser's grid shades every pixel of its plane)."""
    import trimesh

    if not (width > 0 and height > 0 and cell > 0 and section > 0):
        raise InputError(f"a grid needs positive sizes, got {width}, {height}, {cell}, {section}")
    strips: dict[bool, list[np.ndarray]] = {False: [], True: []}
    for extent, other, axis in ((width, height, 0), (height, width, 1)):
        count = round(extent / cell)
        for k in range(count + 1):
            offset = -0.5 * extent + k * cell
            on_section = abs(offset / section - round(offset / section)) < 1e-6
            half = 0.5 * (section_width if on_section else cell_width)
            a, b = -0.5 * other, 0.5 * other
            if axis == 0:  # a line along y at x = offset
                quad = [
                    (offset - half, a),
                    (offset + half, a),
                    (offset + half, b),
                    (offset - half, b),
                ]
            else:  # a line along x at y = offset
                quad = [
                    (a, offset - half),
                    (b, offset - half),
                    (b, offset + half),
                    (a, offset + half),
                ]
            strips[on_section].append(np.array([(x, y, z) for x, y in quad]))
    meshes = []
    for on_section in (False, True):
        quads = strips[on_section]
        vertices = np.concatenate(quads) if quads else np.zeros((0, 3))
        faces = np.array(
            [
                f
                for i in range(len(quads))
                for f in ((4 * i, 4 * i + 1, 4 * i + 2), (4 * i, 4 * i + 2, 4 * i + 3))
            ],
            dtype=np.int64,
        ).reshape(-1, 3)
        meshes.append(trimesh.Trimesh(vertices=vertices, faces=faces, process=False))
    return meshes[0], meshes[1]


def shape_mesh(shape: Mesh) -> object:
    """A scene object's mesh shape as an uncoloured trimesh in the object frame (m)."""
    return _plain(load_mesh(shape.path, shape.scale))
