"""tamp bench mbm-convert: MotionBenchMaker's MoveIt YAML problems (VAMP's archive layout) into
the plain JSON sets, and its refusals of bad input."""

from __future__ import annotations

import io
import json
import math
import tarfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from tamp.bench.mbm_convert import ARM_JOINTS, convert_archive, main, read_archive
from tamp.bench.mbm_data import benchmarks_dir, load_mbm_file
from tamp.errors import InputError

FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def _scene(objects: list[dict]) -> dict:
    """A MoveIt planning scene with these collision objects."""
    return {"name": "", "robot_model_name": "panda", "world": {"collision_objects": objects}}


def _request(start: list[float], goal: list[float], fingers: float = 0.065) -> dict:
    """A MoveIt motion plan request from ``start`` to the joint goal ``goal`` (arm values)."""
    return {
        "planner_id": "BKPIECEGood",
        "group_name": "panda_arm",
        "allowed_planning_time": 60,
        "num_planning_attempts": 2,
        "start_state": {
            "joint_state": {
                "name": [*ARM_JOINTS, *FINGERS],
                "position": [*start, fingers, fingers],
            },
            "multi_dof_joint_state": {
                "joint_names": ["virtual_joint"],
                "transforms": [{"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}],
            },
        },
        "goal_constraints": [
            {
                "joint_constraints": [
                    {"joint_name": j, "position": v} for j, v in zip(ARM_JOINTS, goal, strict=False)
                ]
            }
        ],
    }


def _box(name: str, position, quat_xyzw, size) -> dict:
    return {
        "id": name,
        "primitives": [{"type": "box", "dimensions": list(size)}],
        "primitive_poses": [{"position": list(position), "orientation": list(quat_xyzw)}],
    }


def _tar(path: Path, members: dict[str, str | dict]) -> Path:
    """A bzip2 tar archive at ``path`` with these members (YAML text or a dict dumped)."""
    with tarfile.open(path, "w:bz2") as tar:
        for name, content in members.items():
            text = content if isinstance(content, str) else yaml.safe_dump(content)
            data = text.encode()
            info = tarfile.TarInfo(name)
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return path


START = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
GOAL = [0.45, 1.2, 0.19, -0.87, -0.38, 2.6, -0.19]


def _one_set(tmp_path: Path, objects: list[dict] | None = None) -> Path:
    objects = (
        objects if objects is not None else [_box("wall", (0.6, 0, 0.3), (0, 0, 0, 1), (0.1, 1, 1))]
    )
    return _tar(
        tmp_path / "problems.tar.bz2",
        {
            "problems/demo_panda/scene0001.yaml": _scene(objects),
            "problems/demo_panda/request0001.yaml": _request(START, GOAL),
        },
    )


def test_a_set_is_written_in_the_plain_json_format_that_the_benchmark_reads(tmp_path) -> None:
    """One scene and its request become one problem of ``demo.json``: the start, the goal, the
    held fingers and the box, which the benchmark's reader loads back."""
    counts = convert_archive(_one_set(tmp_path), tmp_path / "out")
    problems = load_mbm_file(tmp_path / "out" / "demo.json")

    assert {"demo": 1} == counts
    assert 1 == len(problems)
    assert START == problems[0].start.tolist()
    assert [GOAL] == [g.tolist() for g in problems[0].goals]
    assert {"panda_finger_joint1": 0.065, "panda_finger_joint2": 0.065} == problems[0].fixed_joints
    assert ["wall"] == [o.name for o in problems[0].obstacles]
    assert (0.1, 1.0, 1.0) == tuple(problems[0].obstacles[0].shape.size)


def test_an_object_pose_composes_with_its_primitive_pose(tmp_path) -> None:
    """A primitive posed in its object's frame (the object turned a quarter about z) lands at
    the composed pose; its quaternion and static XYZ Euler angles describe the same turn."""
    s = math.sqrt(0.5)
    box = _box("b", (1.0, 0.0, 0.0), (0, 0, s, s), (0.1, 0.2, 0.3))
    box["pose"] = {"position": [0.5, 0.5, 0.0], "orientation": [0, 0, s, s]}
    data = read_archive(_one_set(tmp_path, [box]))
    obstacle = data["demo"]["problems"][0]["obstacles"][0]

    np.testing.assert_allclose([0.5, 1.5, 0.0], obstacle["center"], atol=1e-12)
    np.testing.assert_allclose([0, 0, 1, 0], obstacle["quat_xyzw"], atol=1e-12)
    np.testing.assert_allclose([0, 0, math.pi], np.abs(obstacle["euler_xyz"]), atol=1e-12)
    assert [0.05, 0.1, 0.15] == obstacle["half_extents"]


def _moveit_of(problem: dict) -> tuple[dict, dict]:
    """The MoveIt scene and request a shared problem was made from (for the round trip)."""
    objects = []
    for o in problem["obstacles"]:
        dims = o["size"] if o["type"] == "box" else [o["length"], o["radius"]]
        objects.append(
            {
                "id": o["name"],
                "primitives": [{"type": o["type"], "dimensions": dims}],
                "primitive_poses": [{"position": o["center"], "orientation": o["quat_xyzw"]}],
            }
        )
    fingers = problem["fixed_joints"]["panda_finger_joint1"]
    return _scene(objects), _request(problem["start"], problem["goals"][0], fingers)


def test_the_shared_sets_come_back_from_their_moveit_form(tmp_path) -> None:
    """Three problems of each shared set, written back as MoveIt YAML, convert to the shared
    file's problems (numbers to 1e-12, names, order and the header exactly)."""
    folder = benchmarks_dir() / "mbm"
    if not folder.is_dir():
        pytest.skip(f"MotionBenchMaker data not found in {folder}")
    members: dict[str, dict] = {}
    shared = {}
    for path in sorted(folder.glob("*.json")):
        shared[path.stem] = json.loads(path.read_text())
        for problem in shared[path.stem]["problems"][:3]:
            scene, request = _moveit_of(problem)
            members[f"problems/{path.stem}_panda/scene{problem['index']:04d}.yaml"] = scene
            members[f"problems/{path.stem}_panda/request{problem['index']:04d}.yaml"] = request
    data = read_archive(_tar(tmp_path / "p.tar.bz2", members))

    assert sorted(shared) == sorted(data)
    for name, content in data.items():
        expected = shared[name]
        assert {k: v for k, v in expected.items() if k != "problems"} == {
            k: v for k, v in content.items() if k != "problems"
        }
        for want, got in zip(expected["problems"][:3], content["problems"], strict=True):
            assert [o["name"] for o in want["obstacles"]] == [o["name"] for o in got["obstacles"]]
            for key in ("start", "goals"):
                np.testing.assert_allclose(want[key], got[key], atol=1e-12)
            for a, b in zip(want["obstacles"], got["obstacles"], strict=True):
                for key in ("center", "quat_xyzw", "euler_xyz"):
                    np.testing.assert_allclose(a[key], b[key], atol=1e-12)
            assert want["fixed_joints"] == got["fixed_joints"]
            assert want["request_meta"] == got["request_meta"]


@pytest.mark.parametrize(
    ("members", "message"),
    [
        ({"problems/demo_panda/notes.txt": "x"}, "is not problems/<set>_panda"),
        ({"problems/demo_panda/scene0001.yaml": _scene([])}, "has no request0001.yaml"),
        (
            {
                "problems/demo_panda/scene0001.yaml": "world: [unclosed\n",
                "problems/demo_panda/request0001.yaml": _request(START, GOAL),
            },
            "scene0001.yaml:2: invalid YAML",
        ),
        (
            {
                "problems/demo_panda/scene0001.yaml": _scene(
                    [
                        {
                            "id": "ball",
                            "primitives": [{"type": "sphere", "dimensions": [0.1]}],
                            "primitive_poses": [
                                {"position": [0, 0, 1], "orientation": [0, 0, 0, 1]}
                            ],
                        }
                    ]
                ),
                "problems/demo_panda/request0001.yaml": _request(START, GOAL),
            },
            "object 'ball': primitive type 'sphere' is not supported",
        ),
        (
            {
                "problems/demo_panda/scene0001.yaml": _scene([]),
                "problems/demo_panda/request0001.yaml": _request(START, GOAL[:6]),
            },
            "no joint constraint for panda_joint7",
        ),
        (
            {
                "problems/demo_panda/scene0001.yaml": _scene(
                    [_box("w", (0, 0, "high"), (0, 0, 0, 1), (1, 1, 1))]
                ),
                "problems/demo_panda/request0001.yaml": _request(START, GOAL),
            },
            "object 'w' primitive_poses[0]: 'position' must be 3 finite numbers",
        ),
    ],
)
def test_bad_archives_are_refused_naming_the_member_and_key(tmp_path, members, message) -> None:
    """Each bad archive raises InputError whose message names what is wrong, and no set file
    is written."""
    tar = _tar(tmp_path / "bad.tar.bz2", members)

    with pytest.raises(InputError, match=message.replace("[", r"\[").replace("]", r"\]")):
        convert_archive(tar, tmp_path / "out")
    assert not list((tmp_path / "out").glob("*.json")) if (tmp_path / "out").exists() else True


def test_a_missing_or_unreadable_archive_and_an_unknown_set_are_refused(tmp_path) -> None:
    """No archive, a file that is not a tar archive, and a set the archive lacks: InputError."""
    junk = tmp_path / "junk.tar.bz2"
    junk.write_bytes(b"not a tar archive")

    with pytest.raises(InputError, match="archive not found"):
        read_archive(tmp_path / "none.tar.bz2")
    with pytest.raises(InputError, match="not a readable tar archive"):
        read_archive(junk)
    with pytest.raises(InputError, match=r"no set\(s\) cage; sets: demo"):
        read_archive(_one_set(tmp_path), ["cage"])


def test_the_command_writes_the_sets_and_prints_json_last(tmp_path, capsys) -> None:
    """``tamp bench mbm-convert TAR --out DIR --json``: the set file, and a last line that is
    one JSON object with the counts."""
    code = main([str(_one_set(tmp_path)), "--out", str(tmp_path / "sets"), "--json"])
    last = capsys.readouterr().out.strip().splitlines()[-1]

    assert 0 == code
    assert {"demo": 1} == json.loads(last)["sets"]
    assert (tmp_path / "sets" / "demo.json").is_file()
