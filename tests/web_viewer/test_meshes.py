"""Decimated robot meshes: fewer triangles, the same shape and colours, kept on disk."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from tamp.errors import InputError
from web_viewer import meshes
from web_viewer.meshes import MIN_FACES, decimate, robot_visuals


def _coloured_sphere() -> trimesh.Trimesh:
    """A unit icosphere (5120 faces), red above z = 0 and blue below."""
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=1.0)
    colours = np.where(sphere.vertices[:, 2:3] > 0.0, [[255, 0, 0, 255]], [[0, 0, 255, 255]])
    return trimesh.Trimesh(
        sphere.vertices, sphere.faces, vertex_colors=colours.astype(np.uint8), process=False
    )


def test_decimate_keeps_the_share_of_triangles_and_the_shape():
    """A fifth of a sphere's triangles remain, every vertex still on the sphere (1 %)."""
    sphere = _coloured_sphere()

    small = decimate(sphere, 0.2)

    assert len(small.faces) <= 0.2 * len(sphere.faces) * 1.05
    assert len(small.faces) >= 0.2 * len(sphere.faces) * 0.8
    radii = np.linalg.norm(small.vertices, axis=1)
    assert np.all(np.abs(radii - 1.0) < 0.01)


def test_decimate_carries_the_vertex_colours():
    """Vertices well above the equator stay red, well below stay blue."""
    small = decimate(_coloured_sphere(), 0.2)

    colours = np.asarray(small.visual.vertex_colors)
    z = small.vertices[:, 2]
    assert np.all(colours[z > 0.2][:, :3] == [255, 0, 0])
    assert np.all(colours[z < -0.2][:, :3] == [0, 0, 255])


def test_decimate_leaves_small_meshes_and_refuses_a_bad_detail():
    """A mesh below MIN_FACES is returned as it is; a detail outside (0, 1] is an error."""
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))

    assert len(box.faces) < MIN_FACES
    assert decimate(box, 0.1) is box
    with pytest.raises(InputError, match="detail"):
        decimate(box, 0.0)
    with pytest.raises(InputError, match="detail"):
        decimate(box, 1.5)


def test_robot_visuals_are_decimated_once_and_read_back_from_disk(panda, tmp_path, monkeypatch):
    """The Panda at detail 0.2: the same parts and colours as at full detail with at most a
    fifth of the triangles (parts below MIN_FACES as they are); a second process start (the
    in-memory cache cleared) reads the same meshes from the disk cache."""
    monkeypatch.setenv("TAMP_CACHE_DIR", str(tmp_path))
    meshes._visual_mesh.cache_clear()
    try:
        full = robot_visuals(panda, detail=1.0)
        small = robot_visuals(panda, detail=0.2)
        cached = list((tmp_path / "viewer").glob("*.npz"))
        meshes._visual_mesh.cache_clear()
        again = robot_visuals(panda, detail=0.2)
    finally:
        meshes._visual_mesh.cache_clear()

    assert [p.name for p in full] == [p.name for p in small]
    assert [p.rgba for p in full] == [p.rgba for p in small]
    for f, s in zip(full, small, strict=True):
        assert len(s.mesh.faces) <= max(MIN_FACES, 0.2 * len(f.mesh.faces) * 1.05)
    assert sum(len(p.mesh.faces) for p in small) < 0.25 * sum(len(p.mesh.faces) for p in full)
    assert len(cached) >= len(small)  # one entry per mesh file and detail
    for s, a in zip(small, again, strict=True):
        np.testing.assert_array_equal(s.mesh.faces, a.mesh.faces)
        np.testing.assert_allclose(s.mesh.vertices, a.mesh.vertices)


def test_warm_mesh_cache_fills_the_disk_cache_and_not_the_memory(panda, tmp_path, monkeypatch):
    """After warm_mesh_cache the disk cache holds an entry per mesh file and none is held in
    memory, so the next robot_visuals reads the disk as a new process would."""
    monkeypatch.setenv("TAMP_CACHE_DIR", str(tmp_path))
    meshes._visual_mesh.cache_clear()
    try:
        seconds = meshes.warm_mesh_cache(panda, detail=0.2)
        held = meshes._visual_mesh.cache_info().currsize
        entries = len(list((tmp_path / "viewer").glob("*.npz")))
        parts = robot_visuals(panda, detail=0.2)
    finally:
        meshes._visual_mesh.cache_clear()

    assert seconds >= 0.0
    assert 0 == held
    geometries = panda.visual_model.geometryObjects
    assert entries == len({g.meshPath for g in geometries if g.meshPath})  # fingers share one
    assert len(parts) == len(geometries)


def test_part_glb_is_made_once_per_part_colour_and_roughness(panda, monkeypatch):
    """A second viewer's robot parts reuse the first's glTF bytes (the same bytes object);
    another roughness is made anew; a part without a mesh file is always made."""
    monkeypatch.setattr(meshes, "_PART_GLBS", {})
    made = []
    real = meshes.glb_bytes
    monkeypatch.setattr(meshes, "glb_bytes", lambda *a, **k: made.append(1) or real(*a, **k))
    first = [meshes.part_glb(p, roughness=0.5) for p in robot_visuals(panda)]
    again = [meshes.part_glb(p, roughness=0.5) for p in robot_visuals(panda)]
    rough = meshes.part_glb(robot_visuals(panda)[0], roughness=0.9)
    box = meshes.VisualPart("box", 0, np.eye(4), trimesh.creation.box(), (1, 0, 0, 1))
    meshes.part_glb(box)
    meshes.part_glb(box)

    distinct = {(p.source, p.rgba) for p in robot_visuals(panda)}  # the fingers share a mesh
    assert len(distinct) + 3 == len(made)  # each once, the rough one, the box twice
    assert all(a is b for a, b in zip(first, again, strict=True))
    assert rough != first[0] and rough[:4] == b"glTF"


def test_grid_meshes_are_thin_strips_facing_up():
    """A 3 m grid of 0.1 m cells and 0.5 m sections: 31 lines each way, of which 7 each way
    are section lines (not drawn twice), two triangles a line, all facing +z at z = 0.0005."""
    cells, sections = meshes.grid_meshes(3.0, 3.0, cell=0.1, section=0.5)

    assert 2 * (31 - 7) * 2 == len(cells.faces)
    assert 2 * 7 * 2 == len(sections.faces)
    # the outermost lines (at +-1.5 m) are section lines, 6 mm wide
    for mesh, reach in ((cells, 1.5), (sections, 1.503)):
        np.testing.assert_allclose(
            mesh.face_normals, np.tile([0.0, 0.0, 1.0], (len(mesh.faces), 1))
        )
        np.testing.assert_allclose(mesh.vertices[:, 2], 0.0005)
        np.testing.assert_allclose(np.abs(mesh.vertices[:, :2]).max(), reach)
    with pytest.raises(InputError, match="positive sizes"):
        meshes.grid_meshes(3.0, 0.0, cell=0.1, section=0.5)


def test_an_unlit_glb_carries_the_unlit_extension():
    """``unlit=True`` marks the material KHR_materials_unlit (three.js draws it unshaded)."""
    import json
    import struct

    cells, _ = meshes.grid_meshes(1.0, 1.0, cell=0.5, section=1.0)
    glb = meshes.glb_bytes(cells, (0.5, 0.5, 0.5, 1.0), unlit=True)
    length = struct.unpack("<I", glb[12:16])[0]
    tree = json.loads(glb[20 : 20 + length])

    assert "KHR_materials_unlit" in tree["extensionsUsed"]
    assert {"KHR_materials_unlit": {}} == tree["materials"][0]["extensions"]
    plain = meshes.glb_bytes(cells, (0.5, 0.5, 0.5, 1.0))
    assert b"KHR_materials_unlit" not in plain
