"""The sphere models of the robot and of held objects on disk: read back equal to a fresh
computation, keyed by their inputs and code, rebuilt from a damaged file, and never an error
when the folder cannot be written."""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np
import pytest

from tamp.core.collision import geometry
from tamp.core.collision.sphere_model import load_sphere_models, sphere_cache_path
from tamp.core.robot_model import RobotModel


def _arrays(models) -> list[np.ndarray]:
    """Every array of a robot's sphere models, in order."""
    out = []
    for tree, inner in models:
        out += [tree.coarse.centres, tree.coarse.radii, inner.centres, inner.radii]
        for fine in tree.fine:
            out += [fine.centres, fine.radii]
    return out


def _assert_equal_models(expected, actual) -> None:
    assert len(expected) == len(actual)
    assert [len(tree.fine) for tree, _ in expected] == [len(tree.fine) for tree, _ in actual]
    for a, b in zip(_arrays(expected), _arrays(actual), strict=True):
        assert (a.shape, a.dtype) == (b.shape, b.dtype)
        np.testing.assert_array_equal(a, b)


@pytest.fixture(scope="module")
def fresh(panda: RobotModel):
    """The Panda's sphere models computed without any cache."""
    return geometry.build_robot_spheres(geometry.robot_sphere_inputs(panda))


def test_a_second_build_reads_the_cache(
    panda: RobotModel, fresh, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The first build writes one file; the second reads it (building is made to fail) and
    gives arrays equal to a fresh computation."""
    first = geometry.load_or_build_robot_spheres(panda, tmp_path)
    files = list(tmp_path.glob("*.npz"))

    # (the key's code sources are read once per process, so the patch does not change it)
    def no_build(inputs):
        raise AssertionError("built again instead of read from the cache")

    monkeypatch.setattr(geometry, "build_robot_spheres", no_build)
    second = geometry.load_or_build_robot_spheres(panda, tmp_path)

    assert 1 == len(files)
    assert [] == list(tmp_path.glob("*.tmp"))
    _assert_equal_models(fresh, first)
    _assert_equal_models(fresh, second)


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty"])
def test_a_damaged_cache_file_is_rebuilt(
    panda: RobotModel, fresh, tmp_path: Path, caplog: pytest.LogCaptureFixture, damage: str
) -> None:
    """A cache file that does not load is rebuilt (with a debug message) and written again."""
    geometry.load_or_build_robot_spheres(panda, tmp_path)
    (file,) = tmp_path.glob("*.npz")
    data = file.read_bytes()
    file.write_bytes(
        {"garbage": b"not a sphere file", "truncated": data[:200], "empty": b""}[damage]
    )

    with caplog.at_level(logging.DEBUG, logger="tamp.core.collision"):
        rebuilt = geometry.load_or_build_robot_spheres(panda, tmp_path)

    _assert_equal_models(fresh, rebuilt)
    assert "rebuilding" in caplog.text
    key = geometry.sphere_cache_key(geometry.robot_sphere_inputs(panda), geometry.sphere_sources())
    _assert_equal_models(fresh, load_sphere_models(file, key=key))


def test_a_file_under_another_key_is_not_used(panda: RobotModel, fresh, tmp_path: Path) -> None:
    """A file whose stored key is not the one asked for is refused on reading."""
    geometry.load_or_build_robot_spheres(panda, tmp_path)
    (file,) = tmp_path.glob("*.npz")

    with pytest.raises(ValueError, match="key"):
        load_sphere_models(file, key="0" * 64)


def test_an_unwritable_cache_folder_falls_back_to_computing(
    panda: RobotModel, fresh, tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    """A cache folder that cannot be made (a file is in its way) gives the computed models
    and a debug message, not an error."""
    blocker = tmp_path / "blocker"
    blocker.write_text("a file, not a folder")

    with caplog.at_level(logging.DEBUG, logger="tamp.core.collision"):
        spheres = geometry.load_or_build_robot_spheres(panda, blocker / "spheres")

    _assert_equal_models(fresh, spheres)
    assert "not written" in caplog.text


def test_the_key_follows_the_inputs_and_the_code(panda: RobotModel) -> None:
    """The key is the same for the same inputs and code, and changes with a mesh's vertices,
    a primitive's size and the source of the code."""
    inputs = geometry.robot_sphere_inputs(panda)
    sources = geometry.sphere_sources()
    scaled = [(kind, *args) for kind, *args in inputs]
    scaled[3] = ("points", inputs[3][1] * 1.001)

    key = geometry.sphere_cache_key(inputs, sources)

    assert key == geometry.sphere_cache_key(geometry.robot_sphere_inputs(panda), sources)
    assert key != geometry.sphere_cache_key(scaled, sources)
    assert key != geometry.sphere_cache_key(inputs, sources + " ")
    assert geometry.sphere_cache_key([("box", (0.1, 0.2, 0.3))], sources) != (
        geometry.sphere_cache_key([("box", (0.1, 0.2, 0.31))], sources)
    )
    assert "def build_robot_spheres" in sources
    assert "def sphere_model_of_points" in sources


def test_the_default_folder_follows_tamp_cache_dir(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The default folder is $TAMP_CACHE_DIR/spheres, else ~/.cache/tamp/spheres."""
    monkeypatch.setenv("TAMP_CACHE_DIR", str(tmp_path))
    assert tmp_path / "spheres" == sphere_cache_path()
    monkeypatch.delenv("TAMP_CACHE_DIR")
    assert Path.home() / ".cache" / "tamp" / "spheres" == sphere_cache_path()


@pytest.mark.parametrize("which", ["mesh", "box", "cylinder"])
def test_a_held_objects_spheres_are_read_back_equal_to_its_shapes(
    which: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """object_spheres (what the checker takes for an attached object) is shape_spheres, kept on
    disk: the second build of the same shape reads the file (building is made to fail), and
    every array equals shape_spheres' own."""
    import trimesh

    from tamp.core.shapes import Box, Cylinder, Mesh

    if which == "mesh":
        path = tmp_path / "capsule.stl"
        trimesh.creation.capsule(height=0.06, radius=0.025).export(path)
        shape = Mesh(str(path))
    else:
        shape = Box((0.05, 0.04, 0.12)) if which == "box" else Cylinder(0.035, 0.2)
    cache = tmp_path / "spheres"
    expected = (geometry.shape_spheres(shape),)
    first = geometry.load_or_build_spheres([geometry.shape_input(shape)], cache)

    def no_build(inputs):
        raise AssertionError("built again instead of read from the cache")

    monkeypatch.setattr(geometry, "build_robot_spheres", no_build)
    second = geometry.load_or_build_spheres([geometry.shape_input(shape)], cache)

    assert 1 == len(list(cache.glob("*.npz")))
    _assert_equal_models(expected, first)
    _assert_equal_models(expected, second)
