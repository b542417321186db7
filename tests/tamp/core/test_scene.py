"""Scenes are values: changes make new scenes and never touch the old one."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Sphere
from tamp.core.transforms import make_pose
from tamp.errors import InputError


def _scene() -> Scene:
    return Scene(
        [
            WorldObject("table", Box((1.0, 0.6, 0.05)), make_pose((0.5, 0, 0.2)), role="support"),
            WorldObject(
                "bottle", Cylinder(0.035, 0.2), make_pose((0.5, 0, 0.33)), movable=True, mass=0.5
            ),
        ]
    )


def test_changes_do_not_mutate_the_original() -> None:
    """Moving, attaching, allowing and removing give new scenes; the original is unchanged."""
    scene = _scene()
    before = scene.to_dict()
    moved = scene.moved("bottle", make_pose((0.6, 0.1, 0.33)))
    attached = scene.attached_to("bottle", "panda_hand", np.eye(4), ["panda_leftfinger"])
    allowed = scene.allowing("bottle", "table")
    removed = scene.without_object("table")
    assert before == scene.to_dict()
    assert 0.6 == moved.object("bottle").X_WO[0, 3]
    assert "bottle" in attached.attached and "bottle" not in attached.objects
    assert allowed.is_allowed("table", "bottle") and not scene.is_allowed("table", "bottle")
    assert "table" not in removed and "table" in scene


def test_poses_are_read_only() -> None:
    """An object's pose array cannot be written through."""
    pose = _scene().object("bottle").X_WO
    with pytest.raises(ValueError):
        pose[0, 3] = 1.0


def test_detach_restores_the_object_where_it_is_put() -> None:
    """Detaching brings the object back into the world with its mass and role."""
    scene = _scene().attached_to("bottle", "panda_hand", np.eye(4))
    back = scene.detached("bottle", make_pose((0.2, 0.2, 0.33)))
    assert 0.5 == back.object("bottle").mass
    assert 0.2 == back.object("bottle").X_WO[0, 3]


def test_signature_follows_what_matters_for_collisions() -> None:
    """Equal contents give equal signatures; a moved object or an allowed pair changes it."""
    a, b = _scene(), _scene()
    assert a.collision_signature() == b.collision_signature()
    assert a.collision_signature() != a.moved("bottle", make_pose((0, 0, 1))).collision_signature()
    assert a.collision_signature() != a.allowing("bottle", "table").collision_signature()


def test_signature_bytes_are_the_signatures_repr_made_once() -> None:
    """Equal signatures give equal bytes; a changed scene gets its own; a scene makes them once."""
    a, b = _scene(), _scene()
    assert a.collision_signature_bytes() == repr(a.collision_signature()).encode()
    assert a.collision_signature_bytes() == b.collision_signature_bytes()
    assert a.collision_signature_bytes() is a.collision_signature_bytes()
    moved = a.moved("bottle", make_pose((0, 0, 1)))
    assert moved.collision_signature_bytes() == repr(moved.collision_signature()).encode()
    assert moved.collision_signature_bytes() != a.collision_signature_bytes()


def test_round_trip_through_json() -> None:
    """A scene survives to_dict -> JSON -> from_dict."""
    scene = _scene().with_object(WorldObject("ball", Sphere(0.03), make_pose((0, 0.4, 0.3))))
    scene = scene.attached_to("ball", "panda_hand", make_pose((0, 0, 0.1))).allowing(
        "bottle", "table"
    )
    again = Scene.from_dict(json.loads(json.dumps(scene.to_dict())))
    assert scene.collision_signature() == again.collision_signature()


def test_bad_objects_are_refused() -> None:
    """Negative sizes, a movable object without mass, duplicate names and unknown roles."""
    with pytest.raises(InputError, match="size"):
        Box((0.1, -0.1, 0.1))
    with pytest.raises(InputError, match="mass"):
        WorldObject("cup", Sphere(0.03), np.eye(4), movable=True)
    with pytest.raises(InputError, match="two objects"):
        Scene([WorldObject("a", Sphere(0.1), np.eye(4)), WorldObject("a", Sphere(0.1), np.eye(4))])
    with pytest.raises(InputError, match="role"):
        WorldObject("a", Sphere(0.1), np.eye(4), role="shelf")
    with pytest.raises(InputError, match="no world object"):
        _scene().object("glass")
    with pytest.raises(InputError, match="not found"):
        from tamp.core.shapes import Mesh

        Mesh("/nonexistent/cup.obj")


def test_compatibility_names_what_differs() -> None:
    """compatible_with is None for equal scenes and names the moved or attached object."""
    scene = _scene()
    assert scene.compatible_with(_scene()) is None
    moved = scene.moved("bottle", make_pose((0.6, 0.0, 0.33)))
    assert "bottle" in scene.compatible_with(moved)
    held = scene.attached_to("bottle", "panda_hand", np.eye(4))
    assert "attached" in scene.compatible_with(held)


def test_robot_state_sets_joints_by_name() -> None:
    """with_joint_positions changes only the named joints and keeps the original."""
    from tamp.core.state import RobotState

    state = RobotState(_scene(), np.zeros(3), ("a", "b", "c"))
    new = state.with_joint_positions(["c", "a"], [3.0, 1.0])
    assert [1.0, 0.0, 3.0] == new.q.tolist()
    assert [0.0, 0.0, 0.0] == state.q.tolist()
    with pytest.raises(InputError, match="unknown joint"):
        state.with_joint_positions(["z"], [1.0])
