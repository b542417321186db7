"""Collision checking: known free and colliding states, attached objects, motions, distances,
and the sphere filter against the exact reference."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker, checker_for, kernels
from tamp.core.kinematics import attach_object, frame_pose
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder, Mesh, Sphere
from tamp.core.state import RobotState
from tamp.core.transforms import make_pose
from tamp.errors import InputError


def _box(name: str, size, xyz) -> WorldObject:
    return WorldObject(name, Box(tuple(size)), make_pose(xyz))


def test_ready_pose_is_free_in_an_empty_scene(panda: RobotModel) -> None:
    """The `ready` pose has no self-collision."""
    checker = CollisionChecker(panda, Scene())
    assert checker.is_valid(panda.named_pose("ready"))
    assert [] == checker.colliding_pairs(panda.named_pose("ready"))


def test_link_entirely_inside_a_box_collides(panda: RobotModel) -> None:
    """A link wholly inside a box (no surface contact) is in collision, and the pair is named."""
    q = panda.named_pose("ready")
    p_W4 = frame_pose(panda, q, "panda_link4")[:3, 3]
    scene = Scene([_box("crate", (0.5, 0.5, 0.5), p_W4)])
    checker = CollisionChecker(panda, scene)
    assert not checker.is_valid(q)
    assert not checker.is_valid_exact(q)
    assert ("panda_link4", "crate") in checker.colliding_pairs(q)


def test_self_collision_is_detected(panda: RobotModel) -> None:
    """Folding the hand onto the base is a self-collision between named links."""
    q = panda.named_pose("ready")
    q[1], q[3] = 1.8, -3.0  # shoulder forward, elbow folded: the hand dives into the base
    checker = CollisionChecker(panda, Scene())
    pairs = checker.colliding_pairs(q)
    assert pairs, "expected a self-collision"
    assert not checker.is_valid(q)
    assert all(a.startswith("panda_") and b.startswith("panda_") for a, b in pairs)


def test_attached_object_moves_with_its_link(panda: RobotModel) -> None:
    """An object attached to the hand collides where its link takes it, and not elsewhere."""
    q = panda.named_pose("ready")
    X_WT = frame_pose(panda, q, "panda_tool")
    # A 30 cm bar held by the fingers, sticking out along the tool's z axis (down at `ready`).
    bar = WorldObject(
        "bar", Box((0.02, 0.02, 0.3)), X_WT @ make_pose((0, 0, 0.15)), movable=True, mass=0.2
    )
    state = RobotState(Scene([bar]), q)
    scene = attach_object(panda, state, "bar", "panda_hand")
    # A plate that the bare arm clears at `ready` but the bar (reaching 0.3 m below the tool)
    # hits.
    wall_z = X_WT[2, 3] - 0.25
    wall = _box("wall", (0.1, 0.1, 0.02), (X_WT[0, 3], X_WT[1, 3], wall_z))
    bare = CollisionChecker(panda, Scene([wall]))
    carrying = CollisionChecker(panda, scene.with_object(wall))
    assert bare.is_valid(q)
    assert not carrying.is_valid(q)
    assert ("bar", "wall") in carrying.colliding_pairs(q)
    # Turning the base moves the bar away from the wall.
    q_away = q.copy()
    q_away[0] += 1.2
    assert carrying.is_valid(q_away)


def test_held_object_may_touch_the_fingers(panda: RobotModel) -> None:
    """An attached object between the fingers does not count as colliding with them."""
    q = panda.named_pose("ready")
    q[7] = q[8] = 0.02
    X_WT = frame_pose(panda, q, "panda_tool")
    block = WorldObject("block", Box((0.02, 0.045, 0.02)), X_WT, movable=True, mass=0.1)
    scene = attach_object(panda, RobotState(Scene([block]), q), "block", "panda_hand")
    checker = CollisionChecker(panda, scene)
    assert checker.is_valid(q)


def test_filter_agrees_with_the_exact_check(builtin_robot: RobotModel, clutter: Scene) -> None:
    """On 3,000 random states in clutter, the sphere filter and the coal reference agree, for
    every built-in robot."""
    robot = builtin_robot
    checker = CollisionChecker(robot, clutter)
    Q = robot.sample_q(np.random.default_rng(11), size=3000)
    fast = checker.is_valid_batch(Q)
    exact = np.array([checker.is_valid_exact(q) for q in Q])
    assert 0.2 < fast.mean() < 0.95  # a mix of free and colliding states
    assert np.array_equal(exact, fast)
    single = np.array([checker.is_valid(q) for q in Q[:500]])
    assert np.array_equal(exact[:500], single)


def test_filter_agrees_on_every_obstacle_kind(panda: RobotModel, tmp_path) -> None:
    """Cylinders, spheres and convex meshes are checked exactly, like boxes."""
    import trimesh

    mesh_path = tmp_path / "rock.stl"
    trimesh.creation.icosphere(subdivisions=1, radius=0.12).export(mesh_path)
    scene = Scene(
        [
            WorldObject("pillar", Cylinder(0.06, 0.8), make_pose((0.45, 0.2, 0.4))),
            WorldObject("ball", Sphere(0.1), make_pose((0.3, -0.4, 0.5))),
            WorldObject("rock", Mesh(str(mesh_path)), make_pose((-0.4, 0.3, 0.4))),
            _box("table", (1.0, 1.0, 0.05), (0.6, 0.0, -0.03)),
        ]
    )
    checker = CollisionChecker(panda, scene)
    Q = panda.sample_q(np.random.default_rng(5), size=2000)
    fast = checker.is_valid_batch(Q)
    exact = np.array([checker.is_valid_exact(q) for q in Q])
    assert np.array_equal(exact, fast)
    hit = {name for q in Q[~exact][:300] for pair in checker.colliding_pairs(q) for name in pair}
    assert {"pillar", "ball", "rock"} <= hit


def test_motion_through_a_thin_obstacle_is_caught(panda: RobotModel) -> None:
    """A motion whose ends are free but whose middle sweeps through a thin plate is invalid."""
    q0 = panda.named_pose("ready")
    q0[0] = -0.8
    q1 = q0.copy()
    q1[0] = 0.8
    X_mid = frame_pose(panda, panda.named_pose("ready"), "panda_tool")
    plate = _box("plate", (0.15, 0.005, 0.15), X_mid[:3, 3])
    checker = CollisionChecker(panda, Scene([plate]))
    assert checker.is_valid(q0) and checker.is_valid(q1)
    result = checker.check_motion(q0, q1, name_pair=True)
    assert not result
    assert result.pair is not None and "plate" in result.pair
    assert f"in collision: {result.pair[0]} - {result.pair[1]}" == result.reason
    assert "in collision" == checker.check_motion(q0, q1).reason
    ordered = checker.check_motion(q0, q1, ordered=True)
    assert 0.2 < ordered.last_valid < 0.5


def _dense_free(checker: CollisionChecker, q0: np.ndarray, q1: np.ndarray) -> bool:
    """Exact (coal) check of every state of the motion, no robot point moving over 2 mm."""
    return all(checker.is_valid_exact(q) for q in checker.motion_states(q0, q1, resolution=0.002))


@pytest.mark.parametrize("continuous", [False, True])
def test_motions_called_free_are_free_under_a_dense_exact_check(
    builtin_robot: RobotModel, clutter: Scene, continuous: bool
) -> None:
    """Among random motions between free states in clutter, with folded arms that bring links
    near each other (the Panda's elbow and wrist), every motion the checker calls free is
    free at every 2 mm state (the discrete check may only miss contacts thinner than its 1 cm
    grid, which this scene lacks); and some motions are called colliding, so the check is not
    vacuous. For every built-in robot."""
    robot = builtin_robot
    checker = CollisionChecker(robot, clutter, continuous=continuous)
    rng = np.random.default_rng(5)
    free = colliding = 0
    while free + colliding < 120:
        q0 = robot.sample_q(rng)
        if robot.name == "panda" and rng.random() < 0.5:  # self-collision territory
            q0[3] = rng.uniform(-3.0, -2.4)
            q0[5] = rng.uniform(2.8, 3.7)
        q1 = q0 + rng.normal(0.0, 0.4, robot.nq)
        q1 = robot.apply_mimic(np.clip(q1, robot.lower, robot.upper))
        if not (checker.is_valid_exact(q0) and checker.is_valid_exact(q1)):
            continue
        if checker.motion_is_free(q0, q1, 0.01):
            free += 1
            assert _dense_free(checker, q0, q1), (q0, q1)
        else:
            colliding += 1
    assert free > 20 and colliding >= 8


def _sphere_surface_points(checker: CollisionChecker, rng: np.random.Generator) -> list:
    """Per body, points (n, 3) in its joint frame: 8 on the surface of each outer sphere."""
    local = []
    model, _ = checker.world.kernel_models()
    for b in range(checker.world.n_bodies):
        rows = model.outer[model.b_outer[b] : model.b_outer[b + 1]]
        u = rng.normal(size=(len(rows), 8, 3))
        u /= np.linalg.norm(u, axis=2, keepdims=True)
        local.append((rows[:, None, :3] + rows[:, None, 3:] * u).reshape(-1, 3))
    return local


def _world_points(checker: CollisionChecker, local: list, q: np.ndarray) -> list[np.ndarray]:
    """The points of :func:`_sphere_surface_points` in the world frame at ``q``."""
    T = np.empty((len(q), 4, 4))
    kernels.joint_poses(q, *checker.robot.kernel_arrays, T)
    model, _ = checker.world.kernel_models()
    return [
        pts if j < 0 else pts @ T[j, :3, :3].T + T[j, :3, 3]
        for j, pts in zip(model.b_joint, local, strict=True)
    ]


def test_pair_travel_bounds_hold_along_motions(builtin_robot: RobotModel, clutter: Scene) -> None:
    """Conservative advancement's premise: between any two states of a motion, the distance
    of two points on the two bodies of a checked pair (or of a body point and a fixed world
    point) changes by at most that pair's travel bound times the fraction of the motion
    between them. Points are sampled on the bodies' bounding-sphere surfaces. For every
    built-in robot."""
    panda = builtin_robot
    checker = CollisionChecker(panda, clutter)
    rng = np.random.default_rng(3)
    local = _sphere_surface_points(checker, rng)

    def world(q: np.ndarray) -> list[np.ndarray]:
        return _world_points(checker, local, q)

    rates = np.zeros(checker.world.n_pairs)
    for _ in range(25):
        q0 = panda.sample_q(rng)
        q1 = np.clip(q0 + rng.normal(0.0, 0.6, panda.nq), panda.lower, panda.upper)
        kernels.pair_travel(
            q0,
            q1,
            checker.world.levers,
            checker.world.filter_floats,
            checker.world.filter_ints,
            rates,
        )
        t1, t2 = np.sort(rng.random(2))
        P1, P2 = world(q0 + t1 * (q1 - q0)), world(q0 + t2 * (q1 - q0))
        for p, (a, b, kind) in enumerate(
            zip(checker.world.pair_a, checker.world.pair_b, checker.world.pair_kind, strict=True)
        ):
            if kind == 0:  # a world obstacle: the body's points move at most the bound
                change = np.linalg.norm(P2[a] - P1[a], axis=1).max()
            else:
                d1 = np.linalg.norm(P1[a][:, None] - P1[b][None], axis=2)
                d2 = np.linalg.norm(P2[a][:, None] - P2[b][None], axis=2)
                change = np.abs(d2 - d1).max()
            assert change <= rates[p] * (t2 - t1) + 1e-9, checker.pair_names[p]


def test_motion_resolution_bounds_workspace_steps(panda: RobotModel) -> None:
    """Between neighbouring checked states no sampled robot point moves more than the
    resolution (measured on link origins and the tool frame)."""
    checker = CollisionChecker(panda, Scene())
    rng = np.random.default_rng(2)
    frames = [*panda.geometry_links, "panda_tool"]
    for _ in range(20):
        q0, q1 = panda.sample_q(rng), panda.sample_q(rng)
        Q = checker.motion_states(q0, q1, resolution=0.01)
        P = np.array([[frame_pose(panda, q, f)[:3, 3] for f in frames] for q in Q])
        assert np.linalg.norm(np.diff(P, axis=0), axis=2).max() <= 0.01 + 1e-12


def test_distance_names_the_closest_pair(panda: RobotModel) -> None:
    """The smallest distance is to the nearest obstacle, with the right names and value."""
    q = panda.named_pose("ready")
    X_WT = frame_pose(panda, q, "panda_tool")
    ball = WorldObject("ball", Sphere(0.05), make_pose(X_WT[:3, 3] + [0.0, 0.0, -0.25]))
    checker = CollisionChecker(panda, Scene([ball]))
    report = checker.distance(q, include_self=False)
    assert "ball" == report.name_b
    assert report.name_a in ("panda_leftfinger", "panda_rightfinger", "panda_hand")
    assert 0.05 < report.distance < 0.25
    assert report.distance == pytest.approx(np.linalg.norm(report.p_WA - report.p_WB), abs=1e-6)


def test_a_continuous_check_names_the_pair_within_its_margin(panda: RobotModel) -> None:
    """A motion that ends 0.5 mm from a ball (free, but within the continuous check's 1 mm
    contact tolerance) passes the discrete check and fails the continuous one, whose reason
    names the closest pair and its distance."""
    q = panda.named_pose("ready")
    X_WT = frame_pose(panda, q, "panda_tool")
    p_WC = X_WT[:3, 3] + [0.0, 0.0, -0.25]
    first = CollisionChecker(panda, Scene([WorldObject("ball", Sphere(0.05), make_pose(p_WC))]))
    report = first.distance(q, include_self=False)
    # moving the ball towards the robot along the closest points' line closes the gap by as much
    n = (report.p_WB - report.p_WA) / np.linalg.norm(report.p_WB - report.p_WA)
    p_WC = p_WC - (report.distance - 0.0005) * n
    checker = CollisionChecker(panda, Scene([WorldObject("ball", Sphere(0.05), make_pose(p_WC))]))
    q0 = q.copy()
    q0[1] -= 0.2  # the shoulder tilted back: the motion brings the hand down to the ball

    result = checker.check_motion(q0, q, continuous=True, name_pair=True)

    assert checker.check_motion(q0, q)
    assert not result
    assert "ball" in result.pair
    assert result.reason.startswith("not proven free: closest pair ")
    assert result.reason.endswith("ball at 0.0005 m")


def test_allowed_collision_pairs_are_skipped(panda: RobotModel) -> None:
    """Allowing a link-object pair makes a state that only collides through it free."""
    q = panda.named_pose("ready")
    p = frame_pose(panda, q, "panda_link4")[:3, 3]
    scene = Scene([_box("crate", (0.3, 0.3, 0.3), p)])
    pairs = set(CollisionChecker(panda, scene).colliding_pairs(q))
    for a, b in pairs:
        scene = scene.allowing(a, b)
    assert CollisionChecker(panda, scene).is_valid(q)


def test_checkers_are_cached_by_collision_signature(panda: RobotModel, clutter: Scene) -> None:
    """Equal scenes share a checker; a moved object gets a new one."""
    a = checker_for(panda, clutter)
    assert a is checker_for(panda, Scene(list(clutter)))
    moved = clutter.moved("box0", make_pose((2.0, 2.0, 2.0)))
    assert a is not checker_for(panda, moved)


def test_bad_input_is_refused(panda: RobotModel) -> None:
    """Wrong lengths, NaN and object names that shadow links raise InputError."""
    checker = CollisionChecker(panda, Scene())
    with pytest.raises(InputError):
        checker.is_valid(np.zeros(3))
    with pytest.raises(InputError):
        checker.is_valid_batch(np.full((2, panda.nq), np.nan))
    with pytest.raises(InputError, match="name of a robot link"):
        CollisionChecker(panda, Scene([_box("panda_hand", (0.1, 0.1, 0.1), (1, 1, 1))]))
    with pytest.raises(InputError, match="resolution"):
        checker.check_motion(panda.neutral(), panda.neutral(), resolution=0.0)


def test_body_speed_bounds_hold_along_motions(panda: RobotModel, clutter: Scene) -> None:
    """The tighter travel bound the motion checks use against world obstacles: within ``s``
    of a state, no sampled point of a body (on its outer spheres' surfaces) moves farther
    than ``s V + s^2 C / 2`` from where it is at the state, V and C from
    ``kernels.body_speed_bounds``; and the bound is tighter than the lever-arm bound for most
    bodies (else it would not be worth computing)."""
    checker = CollisionChecker(panda, clutter)
    rng = np.random.default_rng(5)
    n_bodies = checker.world.n_bodies
    b_joint = np.array(checker.world.body_joint) - 1
    local = _sphere_surface_points(checker, rng)

    def world(q: np.ndarray) -> list[np.ndarray]:
        return _world_points(checker, local, q)

    bounds = np.zeros((n_bodies, 2))
    travel = np.zeros(checker.world.n_pairs)
    tighter = checked = 0
    for _ in range(25):
        q0 = panda.sample_q(rng)
        q1 = np.clip(q0 + rng.normal(0.0, 0.6, panda.nq), panda.lower, panda.upper)
        t = rng.random()
        kernels.body_speed_bounds(
            q0,
            q1,
            t,
            checker.world.levers,
            checker.world.filter_floats,
            checker.world.filter_ints,
            bounds,
        )
        kernels.pair_travel(
            q0,
            q1,
            checker.world.levers,
            checker.world.filter_floats,
            checker.world.filter_ints,
            travel,
        )
        here = world(q0 + t * (q1 - q0))
        for s in np.linspace(-t, 1.0 - t, 21):
            there = world(q0 + (t + s) * (q1 - q0))
            for b in range(n_bodies):
                if b_joint[b] < 0:
                    continue
                V, C = bounds[b]
                moved = np.linalg.norm(there[b] - here[b], axis=1).max()
                assert moved <= abs(s) * V + 0.5 * s * s * C + 1e-9, (b, s)
        for b in range(n_bodies):
            against_world = (checker.world.pair_a == b) & (checker.world.pair_kind == 0)
            if b_joint[b] >= 0 and against_world.any():
                checked += 1
                tighter += bounds[b, 0] < travel[against_world][0]
    assert tighter > checked / 2


@pytest.mark.parametrize("continuous", [False, True])
def test_a_path_check_agrees_with_checking_its_segments_one_by_one(
    builtin_robot: RobotModel, clutter: Scene, continuous: bool
) -> None:
    """check_path checks the segments after the first in one compiled call: on random
    piecewise-linear paths of many short segments in clutter (a timed path's fine samples),
    some free and some colliding, its verdict, the segment it names and the state it gives are
    those of checking every segment with check_motion; and a path of segments all checked
    free passes the dense exact check. For every built-in robot."""
    robot = builtin_robot
    checker = CollisionChecker(robot, clutter, continuous=continuous)
    rng = np.random.default_rng(11)
    verdicts = {True: 0, False: 0}
    while min(verdicts.values()) < 6 or sum(verdicts.values()) < 24:
        q0 = robot.sample_q(rng)
        if not checker.is_valid_exact(q0):
            continue
        q1 = robot.apply_mimic(
            np.clip(q0 + rng.normal(0.0, 0.5, robot.nq), robot.lower, robot.upper)
        )
        bend = rng.normal(0.0, 0.05, (40, robot.nq)) * np.sin(np.linspace(0, np.pi, 40))[:, None]
        path = np.linspace(q0, q1, 40) + bend
        path = np.array([robot.apply_mimic(np.clip(q, robot.lower, robot.upper)) for q in path])
        result = checker.check_path(path)
        expected = None
        for k in range(len(path) - 1):
            one = checker.check_motion(path[k], path[k + 1], check_start=k == 0, limits=False)
            if not one:
                expected = (k, one)
                break
        assert bool(result) == (expected is None)
        verdicts[bool(result)] += 1
        if expected is None:
            assert all(_dense_free(checker, path[k], path[k + 1]) for k in range(len(path) - 1))
        else:
            k, one = expected
            assert result.reason.startswith(f"segment {k}: ")
            assert result.last_valid == pytest.approx(k / (len(path) - 1))
            np.testing.assert_allclose(result.q_invalid, one.q_invalid)
