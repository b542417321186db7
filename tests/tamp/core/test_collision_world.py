"""The compiled collision world: one compile for the checker and the planners, frozen, read by
name in the kernels."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from tamp.core.collision import (
    PAIR_SELF,
    PAIR_WORLD,
    CollisionChecker,
    compile_world,
    kernels,
)
from tamp.core.robot_model import RobotModel
from tamp.core.scene import AttachedObject, Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose
from tamp.errors import InputError


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene.from_objects(
        WorldObject("table", Box((0.6, 0.8, 0.05)), make_pose((0.5, 0.0, 0.2))),
        WorldObject("wall", Box((0.05, 0.8, 0.6)), make_pose((0.8, 0.0, 0.5))),
    )


def test_the_world_names_its_pairs_and_its_arrays_are_read_only(
    panda: RobotModel, scene: Scene
) -> None:
    """Every pair is named by its two members; body-obstacle pairs against the scene's
    obstacles; no array of the world can be written, and no field rebound."""
    world = compile_world(panda, scene)

    assert world.n_pairs == len(world.pair_names) == len(world.pair_a)
    for (a, b), i, j, kind in zip(
        world.pair_names, world.pair_a, world.pair_b, world.pair_kind, strict=True
    ):
        assert a == world.body_names[i]
        assert b == (world.body_names[j] if kind == PAIR_SELF else world.obstacle_names[j])
    assert {"table", "wall"} == {
        b for (_, b), k in zip(world.pair_names, world.pair_kind, strict=True) if k == PAIR_WORLD
    }
    for field in dataclasses.fields(world):
        value = getattr(world, field.name)
        if isinstance(value, np.ndarray):
            assert not value.flags.writeable, field.name
    with pytest.raises(dataclasses.FrozenInstanceError):
        world.levers = np.zeros(1)  # type: ignore[misc]
    assert world.exact_everywhere


def test_the_kernels_read_the_packed_model_by_name(panda: RobotModel, scene: Scene) -> None:
    """The unpacked filter model's pair fields are the world's pairs, and its joint fields the
    robot's kinematic arrays."""
    world = compile_world(panda, scene)
    model, exact = world.kernel_models()

    np.testing.assert_array_equal(model.p_a, world.pair_a)
    np.testing.assert_array_equal(model.p_b, world.pair_b)
    np.testing.assert_array_equal(model.p_kind, world.pair_kind)
    np.testing.assert_array_equal(model.j_parent, panda.kernel_arrays[0])
    assert len(model.b_joint) == world.n_bodies == len(exact.b_gkind)
    assert len(model.o_kind) == len(world.obstacle_names) == len(exact.o_gkind)


def test_checkers_share_a_world_and_answer_alike(panda: RobotModel, scene: Scene) -> None:
    """A checker given a compiled world answers as one that compiles its own; a world of
    another scene is refused."""
    world = compile_world(panda, scene)
    own = CollisionChecker(panda, scene)
    shared = CollisionChecker(panda, scene, world=world)
    rng = np.random.default_rng(0)
    Q = np.array([panda.sample_q(rng) for _ in range(200)])

    assert shared.world is world
    np.testing.assert_array_equal(own.is_valid_batch(Q), shared.is_valid_batch(Q))
    assert [bool(own.check_motion(Q[k], Q[k + 1])) for k in range(20)] == [
        bool(shared.check_motion(Q[k], Q[k + 1])) for k in range(20)
    ]
    with pytest.raises(InputError, match="another scene"):
        CollisionChecker(panda, Scene(), world=world)


def test_lever_arms_widen_for_a_prismatic_joint_beyond_its_extent(panda: RobotModel) -> None:
    """Beyond the fingers' limits the lever arms are widened; within them they are the
    world's own."""
    world = compile_world(panda)
    q = panda.named_pose("ready")
    far = q.copy()
    far[world.prismatic[0]] = 0.5

    assert world.levers_for(q, q) is world.levers
    widened = world.levers_for(q, far)
    assert (widened >= world.levers).all() and (widened > world.levers).any()


def test_motion_codes_are_named() -> None:
    """The kernels' return codes for a short scratch and for lever arms to widen are named
    and apart from the verdicts."""
    codes = {
        kernels.MOTION_FREE,
        kernels.MOTION_COLLIDING,
        kernels.MOTION_NEED_EXACT,
        kernels.MOTION_UNDECIDABLE,
        kernels.MOTION_BAD_INPUT,
        kernels.MOTION_SCRATCH_SHORT,
        kernels.MOTION_BEYOND_LEVERS,
    }

    assert len(codes) == 7


def _held(name: str, x: float) -> AttachedObject:
    """A box held in the Panda's hand, ``x`` m along the hand's x axis."""
    box = WorldObject(
        name, Box((0.04, 0.04, 0.1)), make_pose((0.5, 0.0, 0.3)), movable=True, mass=0.2
    )
    return AttachedObject(
        box, "panda_hand", make_pose((x, 0.0, 0.1)), ("panda_leftfinger", "panda_rightfinger")
    )


def test_worlds_of_scenes_that_hold_the_same_objects_share_the_bodies_part(
    panda: RobotModel, scene: Scene
) -> None:
    """A world compiled with the bodies' part of an earlier scene (the same attached objects,
    other obstacles) has every array and name of a world compiled from nothing; scenes that
    hold other objects, or the same object in another grasp, get parts of their own."""
    from tamp.core.collision import world as world_module

    obstacles = list(scene.objects.values())
    moved = WorldObject("crate", Box((0.2, 0.2, 0.2)), make_pose((0.3, 0.4, 0.1)))
    scenes = [
        Scene(obstacles, [_held("block", 0.0)]),
        Scene([*obstacles, moved], [_held("block", 0.0)]),  # same hold, another obstacle
        Scene(obstacles, [_held("block", 0.02)]),  # another grasp
        Scene(obstacles, [_held("block", 0.0), _held("lid", 0.05)]),
        scene,
    ]
    cached = [compile_world(panda, s) for s in scenes]
    fresh = []
    for s in scenes:
        world_module._BODY_PARTS.clear()
        fresh.append(compile_world(panda, s))

    for a, b in zip(cached, fresh, strict=True):
        for field in dataclasses.fields(a):
            x, y = getattr(a, field.name), getattr(b, field.name)
            if isinstance(x, np.ndarray):
                np.testing.assert_array_equal(x, y, err_msg=field.name)
            elif field.name not in ("robot", "scene", "_geometry_inputs", "body_spheres"):
                assert x == y, field.name
    assert cached[0].levers is cached[1].levers  # one part for the same hold
    assert cached[0].levers is not cached[2].levers  # another grasp, another part
    assert cached[0].n_bodies + 1 == cached[3].n_bodies


def test_the_geometry_model_is_made_at_its_first_use(panda: RobotModel, scene: Scene) -> None:
    """Compiling a world and building its checker make no pinocchio geometry model; the first
    exact check makes it, with every body and obstacle and every checked pair, and it agrees
    with the compiled check."""
    held = Scene(list(scene.objects.values()), [_held("block", 0.0)])
    checker = CollisionChecker(panda, held)
    world = checker.world

    assert "geometry_model" not in vars(world)
    rng = np.random.default_rng(3)
    Q = np.array([panda.sample_q(rng) for _ in range(60)])
    exact = [checker.is_valid_exact(q) for q in Q]
    model = world.geometry_model

    assert model is checker.geometry_model is world.geometry_model
    assert len(world.body_names) + len(world.obstacle_names) == len(model.geometryObjects)
    assert world.n_pairs == len(model.collisionPairs)
    assert [g.name for g in model.geometryObjects][-2:] == list(world.obstacle_names)
    np.testing.assert_array_equal(np.array(exact), checker.is_valid_batch(Q))
    assert 0 < sum(exact) < len(exact)  # both verdicts met
