"""The robot model: loading the built-in Panda, names, limits, and clear errors on bad input."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from tamp.core.robot_config import load_robot_config
from tamp.core.robot_model import RobotModel, load_robot
from tamp.errors import InputError

PANDA_YAML = Path(__file__).resolve().parents[3] / "tamp" / "robots" / "panda.yaml"


def test_panda_loads_with_groups_tool_frame_and_ready_pose(panda: RobotModel) -> None:
    """The built-in Panda has 9 joints, the arm and hand groups, a tool frame and `ready`."""
    assert 9 == panda.nq
    assert 7 == len(panda.group_indices("arm"))
    assert ("panda_finger_joint1", "panda_finger_joint2") == panda.groups["hand"]
    assert panda.model.existFrame("panda_tool")
    ready = panda.named_pose("ready")
    assert panda.within_limits(ready)
    assert -2.356 == pytest.approx(ready[3])
    assert 15.0 == panda.max_acceleration[0]


def test_collision_geometry_is_convex(panda: RobotModel) -> None:
    """Every link collision mesh has been replaced by its convex hull."""
    import coal

    for g in panda.collision_model.geometryObjects:
        assert isinstance(g.geometry, coal.ConvexBase), g.name


def test_joint_vector_of_wrong_length_or_nan_is_refused(panda: RobotModel) -> None:
    """A joint vector of the wrong length or with NaN raises InputError naming the problem."""
    with pytest.raises(InputError, match="9 joints"):
        panda.check_q(np.zeros(7))
    q = panda.named_pose("ready")
    q[2] = np.nan
    with pytest.raises(InputError, match="panda_joint3"):
        panda.check_q(q)


def test_unknown_names_are_refused_with_the_known_ones(panda: RobotModel) -> None:
    """Unknown joint, group, link and frame names raise InputError listing what exists."""
    with pytest.raises(InputError, match="panda_joint1"):
        panda.joint_index("elbow")
    with pytest.raises(InputError, match="arm"):
        panda.group_indices("legs")
    with pytest.raises(InputError, match="panda_hand"):
        panda.check_link("gripper")
    with pytest.raises(InputError, match="unknown link or frame"):
        panda.frame_id("nowhere")


def _copy_config(tmp_path: Path, text: str, *, copy_urdf: bool = False) -> Path:
    config = tmp_path / "robot.yaml"
    if copy_urdf:
        import pybullet_data

        src = Path(pybullet_data.getDataPath()) / "franka_panda"
        shutil.copy(src / "panda.urdf", tmp_path / "panda.urdf")
    config.write_text(text)
    return config


def test_missing_urdf_names_the_file_line_and_key(tmp_path: Path) -> None:
    """A config whose URDF does not exist is refused with file, line and key."""
    text = PANDA_YAML.read_text().replace(
        "urdf: pybullet_data:franka_panda/panda.urdf", "urdf: missing.urdf"
    )
    config = _copy_config(tmp_path, text)
    with pytest.raises(InputError, match=r"robot.yaml:\d+ \(urdf\).*missing.urdf"):
        load_robot_config(config)


def test_missing_mesh_names_the_link_and_file(tmp_path: Path) -> None:
    """A URDF whose meshes cannot be found is refused naming the link and the mesh file."""
    text = (
        PANDA_YAML.read_text()
        .replace("urdf: pybullet_data:franka_panda/panda.urdf", "urdf: panda.urdf")
        .replace("package_dirs: [pybullet_data:franka_panda]", "package_dirs: [.]")
    )
    text = text.replace("disabled_collisions_file: panda_disabled_collisions.yaml", "")
    config = _copy_config(tmp_path, text, copy_urdf=True)
    with pytest.raises(InputError, match=r"panda_link0.*link0.obj"):
        RobotModel(load_robot_config(config))


def test_unknown_joint_in_a_group_is_refused(tmp_path: Path) -> None:
    """A group naming a joint the URDF lacks raises InputError naming group and joint."""
    text = PANDA_YAML.read_text().replace("panda_joint7]", "panda_joint8_typo]")
    text = text.replace("disabled_collisions_file: panda_disabled_collisions.yaml", "")
    config = _copy_config(tmp_path, text)
    with pytest.raises(InputError, match=r"groups.arm.*panda_joint8_typo"):
        RobotModel(load_robot_config(config))


def test_unknown_config_key_is_refused_with_its_line(tmp_path: Path) -> None:
    """A misspelt top-level key is refused with the file, its line and the nearest known key."""
    text = PANDA_YAML.read_text() + "\nvelocity_limit: {}\n"
    config = _copy_config(tmp_path, text)
    with pytest.raises(
        InputError, match=r"robot.yaml:\d+ \(velocity_limit\).*did you mean 'velocity_limits'"
    ):
        load_robot_config(config)


def test_sampled_configurations_respect_limits_and_seed(panda: RobotModel) -> None:
    """Random configurations stay within limits, and the same seed gives the same ones."""
    Q1 = panda.sample_q(np.random.default_rng(3), size=500)
    Q2 = panda.sample_q(np.random.default_rng(3), size=500)
    assert np.array_equal(Q1, Q2)
    assert (Q1 >= panda.lower).all() and (Q1 <= panda.upper).all()


def test_load_robot_is_cached() -> None:
    """Loading the built-in robot twice gives the same (read-only) model object."""
    assert load_robot("panda") is load_robot("panda")


def test_an_unknown_built_in_robot_is_reported_where_it_was_asked_for() -> None:
    """An unknown robot name is reported at the file, line and key that named it, with the
    built-in names."""
    with pytest.raises(InputError) as caught:
        load_robot("pande", where="task.yaml:5 (robot)")

    message = str(caught.value)
    assert message.startswith("task.yaml:5 (robot): unknown built-in robot 'pande'")
    assert "built in: panda" in message


def test_a_config_path_with_another_suffix_is_a_file_not_a_robot_name(tmp_path: Path) -> None:
    """``my_robot.YAML`` is looked up as a file (and reported missing as one), not as the name
    of a built-in robot."""
    missing = tmp_path / "my_robot.YAML"

    with pytest.raises(InputError) as caught:
        load_robot_config(missing, where="task.yaml:5 (robot.config)")

    assert f"task.yaml:5 (robot.config): robot config file not found: {missing}" == str(
        caught.value
    )


def test_a_negative_box_size_in_yaml_points_at_the_size_line(tmp_path: Path) -> None:
    """A shape read from YAML with a negative size is reported at the line of ``size:``, not
    at the shape's first line (``type:``); an unknown type at the ``type:`` line."""
    from tamp.core.shapes import shape_from_dict
    from tamp.core.yaml_io import load_yaml

    config = tmp_path / "tool.yaml"
    config.write_text(
        "shapes:\n  - type: box\n    size: [0.1, -0.2, 0.3]\n  - type: cone\n    radius: 0.1\n"
    )
    shapes = load_yaml(config)["shapes"]
    messages = []
    for i, data in enumerate(shapes):
        with pytest.raises(InputError) as caught:
            shape_from_dict(data, where=f"shapes[{i}]", path=config)
        messages.append(str(caught.value).split(": ")[0])

    assert ["tool.yaml:3 (shapes[0].size)", "tool.yaml:4 (shapes[1].type)"] == messages


def test_the_robot_config_reference_is_generated_from_the_schema() -> None:
    """docs/robot_config.md holds the reference the schema makes today, and the JSON Schema
    knows every top-level key the loader reads."""
    from tamp.core.robot_config import ROBOT_CONFIG_SCHEMA, robot_config_json_schema
    from tamp.core.schema import markdown_reference

    docs = (Path(__file__).resolve().parents[3] / "docs" / "robot_config.md").read_text()
    schema = robot_config_json_schema()

    assert markdown_reference(ROBOT_CONFIG_SCHEMA) in docs
    assert {"name", "urdf", "groups"} == set(schema["required"])
    assert set(ROBOT_CONFIG_SCHEMA.fields) == set(schema["properties"])


def test_frame_lookups_are_remembered_and_hand_out_fresh_arrays(panda: RobotModel) -> None:
    """frame_id, frame_in_joint and chain_mask answer from a per-name memory: the same values
    as pinocchio's, an unknown frame still an InputError (and not remembered), and arrays a
    caller may change without changing the next answer."""
    assert panda.frame_id("panda_hand") == int(panda.model.getFrameId("panda_hand"))
    assert panda.frame_id("panda_hand") == panda.frame_id("panda_hand")
    for _ in range(2):
        with pytest.raises(InputError, match="unknown link or frame 'no_such_frame'"):
            panda.frame_id("no_such_frame")
    joint, X_JF = panda.frame_in_joint("panda_tool")
    frame = panda.model.frames[panda.model.getFrameId("panda_tool")]
    assert joint == int(frame.parentJoint) - 1
    np.testing.assert_array_equal(X_JF, frame.placement.homogeneous)
    X_JF[:] = 0.0
    again = panda.frame_in_joint("panda_tool")[1]
    np.testing.assert_array_equal(again, frame.placement.homogeneous)
    mask = panda.chain_mask("panda_hand")
    assert mask.tolist() == [True] * 7 + [False, False]
    mask[:] = False
    assert panda.chain_mask("panda_hand").tolist() == [True] * 7 + [False, False]
