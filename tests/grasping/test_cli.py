"""The `tamp grasps` command line: grasping.cli, run through tasks.grasps_cli with the task-spec
reader."""

from __future__ import annotations

from pathlib import Path

import pytest

from grasping.cli import build_objects
from grasping.cli import main as grasping_main
from grasping.objects import GraspObject
from tamp.core.shapes import Box, Sphere
from tamp.errors import InputError
from tasks.grasps_cli import main, read_movable_objects

EXAMPLE = Path(__file__).with_name("example_task.yaml")


def test_reads_the_movable_objects_of_the_example_spec() -> None:
    """The example spec has a fixed table, a movable ball and a movable crate: the reader gives
    the ball and the crate, with the spec's mass and friction (0.8 by default)."""
    objects = read_movable_objects(EXAMPLE)

    assert [
        ("ball", GraspObject(Sphere(0.025), mass=0.1, friction=0.6)),
        ("crate", GraspObject(Box((0.12, 0.12, 0.12)), mass=0.3, friction=0.8)),
    ] == objects


def test_a_bad_spec_names_file_line_and_key(tmp_path: Path) -> None:
    """A movable object without a mass is the spec loader's InputError, with file, line and
    key."""
    task = tmp_path / "task.yaml"
    task.write_text(
        "objects:\n"
        "  - {name: cup, shape: {type: sphere, radius: 0.04}, pose: {xyz: [0.5, 0, 0.1]},"
        " movable: true}\n"
        "goal: holding(cup)\n"
    )

    with pytest.raises(InputError, match=r"task\.yaml:2 .*objects\[0\]\.movable.*mass"):
        main(["build", str(task), "--db", str(tmp_path / "db")])


def test_mesh_paths_are_relative_to_the_spec(tmp_path: Path) -> None:
    """A mesh path in a task spec is read relative to that file."""
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box((0.04, 0.04, 0.04)).export(tmp_path / "meshes" / "cube.stl")
    task = tmp_path / "task.yaml"
    task.write_text(
        "objects:\n"
        "  - {name: cube, shape: {type: mesh, path: meshes/cube.stl},"
        " pose: {xyz: [0.5, 0, 0.1]}, mass: 0.1, movable: true}\n"
        "goal: holding(cube)\n"
    )

    ((name, cube),) = read_movable_objects(task)

    assert "cube" == name
    assert str(tmp_path / "meshes" / "cube.stl") == cube.shape.path


def test_grasping_cli_alone_cannot_build(tmp_path: Path) -> None:
    """grasping.cli does not read task files: `build` without a reader says where to run it."""
    with pytest.raises(InputError, match="tamp grasps build"):
        grasping_main(["build", str(EXAMPLE), "--db", str(tmp_path)])


def test_build_objects_without_objects(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`build_objects` takes the objects as data; with none it says so and builds nothing."""
    assert 0 == build_objects([], db=tmp_path / "db", source="empty.yaml")
    assert "empty.yaml: no movable objects to build grasps for" in capsys.readouterr().out
    assert not (tmp_path / "db").exists()


def test_tamp_grasps_runs_through_the_task_layer() -> None:
    """`tamp grasps` is routed to tasks.grasps_cli."""
    from tasks.cli import COMMANDS

    assert "tasks.grasps_cli" == COMMANDS["grasps"][0]


def test_build_then_show(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`build` fills the database for the movable objects; `show` and `list` read it back."""
    db = str(tmp_path / "db")

    code = main(
        ["build", str(EXAMPLE), "--db", db, "--trials", "1", "--workers", "2", "--no-progress"]
    )
    built = capsys.readouterr().out

    assert 0 == code
    assert "table" not in built
    assert "ball: 20 candidates," in built
    assert "crate: no grasp candidates" in built and "too wide" in built

    assert 0 == main(["show", "ball", "--db", db, "--top", "3"])
    shown = capsys.readouterr().out
    assert "ball: sphere r=25.0 mm, 0.1 kg, friction 0.6, gripper panda/hand" in shown
    assert 3 == sum(1 for line in shown.splitlines() if line.split()[:1] in (["1"], ["2"], ["3"]))

    assert 0 == main(
        ["build", str(EXAMPLE), "--db", db, "--trials", "1", "--object", "ball", "--no-progress"]
    )
    assert "simulated 0 trials" in capsys.readouterr().out

    assert 0 == main(["list", "--db", db])
    assert 2 == len(capsys.readouterr().out.splitlines())


def test_show_unknown_object(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`show` of an object that was never built says so and fails, with or without the task
    layer."""
    assert 1 == main(["show", "teapot", "--db", str(tmp_path)])
    assert "no grasps stored for 'teapot'" in capsys.readouterr().err
    assert 1 == grasping_main(["show", "teapot", "--db", str(tmp_path)])
    assert "no grasps stored for 'teapot'" in capsys.readouterr().err


def test_build_unknown_object_is_an_input_error(tmp_path: Path) -> None:
    """`build --object` with a name not among the task's movable objects names it."""
    with pytest.raises(InputError, match=r"example_task\.yaml: no movable object named teapot"):
        main(["build", str(EXAMPLE), "--db", str(tmp_path), "--object", "teapot"])


def test_usage_errors_return_2(capsys: pytest.CaptureFixture[str]) -> None:
    """A missing subcommand is a usage error with exit code 2."""
    assert 2 == main([])
    assert 2 == grasping_main([])
