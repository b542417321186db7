"""Tests of trajectory optimisation and its signed distances (tamp.motion.trajopt,
tamp.core.collision.signed_distance)."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.collision.signed_distance import distance_model_for
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box, Cylinder
from tamp.core.transforms import make_pose
from tamp.errors import InputError
from tamp.motion.costs import joint_path_length
from tamp.motion.trajopt import optimize_path

#: An arm configuration high above a pillar in front of the robot (rad, joints 1-7).
VIA = (0.28, -1.83, -1.06, -1.29, 0.84, 2.62, -0.05)
MARGIN = 0.03


@pytest.fixture(scope="module")
def pillar_checker(panda: RobotModel) -> CollisionChecker:
    pillar = WorldObject("pillar", Box((0.08, 0.08, 0.6)), make_pose([0.33, 0.0, 0.3]))
    post = WorldObject("post", Cylinder(0.05, 0.5), make_pose([-0.1, 0.5, 0.25]))
    return CollisionChecker(panda, Scene([pillar, post]))


def _ends(panda: RobotModel) -> tuple[np.ndarray, np.ndarray]:
    q0 = panda.named_pose("ready")
    q0[0] = -0.9
    q1 = panda.named_pose("ready")
    q1[0] = 0.9
    return q0, q1


def _through(q0: np.ndarray, via: np.ndarray, q1: np.ndarray, n: int = 10) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    return np.vstack([q0 + t * (via - q0), (via + t * (q1 - via))[1:]])


@pytest.fixture(scope="module")
def detour(panda, pillar_checker) -> np.ndarray:
    """A collision-free 21-waypoint path around the pillar by way of VIA (a long detour)."""
    q0, q1 = _ends(panda)
    via = panda.named_pose("ready")
    via[:7] = VIA
    path = _through(q0, via, q1)
    assert not pillar_checker.check_motion(q0, q1), "the direct motion must hit the pillar"
    assert pillar_checker.check_path(path)
    return path


def _clearance_by_checker(checker: CollisionChecker, path: np.ndarray) -> float:
    """The smallest distance along the path from the checker's own (pinocchio) distances."""
    states = np.vstack(
        [checker.motion_states(path[k], path[k + 1], 0.01) for k in range(len(path) - 1)]
    )
    return min(checker.distance(q).distance for q in states)


def test_trajopt_shortens_a_detour_and_keeps_the_margin(panda, pillar_checker, detour) -> None:
    """The optimised detour is collision-free, keeps its ends, is shorter, and keeps at least
    the margin from every obstacle (checked independently with the checker's distances)."""
    result = optimize_path(detour, pillar_checker, margin=MARGIN)

    assert result, result.reason
    assert pillar_checker.check_path(result.path)
    np.testing.assert_array_equal(detour[0], result.path[0])
    np.testing.assert_array_equal(detour[-1], result.path[-1])
    assert detour.shape == result.path.shape
    assert joint_path_length(result.path) < 0.85 * joint_path_length(detour)
    assert _clearance_by_checker(pillar_checker, result.path) >= MARGIN
    np.testing.assert_array_equal(detour[:, 7:], result.path[:, 7:])
    assert all(panda.within_limits(q) for q in result.path)


def test_acceleration_weight_smooths_the_path(pillar_checker, detour) -> None:
    """With an acceleration term, the summed squared second differences go down too."""

    def roughness(path: np.ndarray) -> float:
        return float(np.sum(np.diff(path, n=2, axis=0) ** 2))

    result = optimize_path(detour, pillar_checker, margin=MARGIN, acceleration_weight=5.0)

    assert result, result.reason
    assert pillar_checker.check_path(result.path)
    assert roughness(result.path) < roughness(detour)


def test_trajopt_never_returns_a_colliding_path(panda, pillar_checker) -> None:
    """From an input that passes through the pillar, the result is collision-free, or it is
    the input itself with the reason."""
    q0, q1 = _ends(panda)
    path = _through(q0, 0.5 * (q0 + q1), q1, n=5)
    assert not pillar_checker.check_path(path)

    result = optimize_path(path, pillar_checker, margin=MARGIN)

    if result:
        assert pillar_checker.check_path(result.path)
        np.testing.assert_array_equal(path[[0, -1]], result.path[[0, -1]])
    else:
        np.testing.assert_array_equal(path, result.path)
        assert result.reason


def test_a_straight_free_path_stays_straight(panda, pillar_checker) -> None:
    """An evenly spaced free straight line is already optimal: nothing gets longer."""
    q0, _ = _ends(panda)
    q1 = q0.copy()
    q1[1] -= 0.3
    path = q0 + np.linspace(0.0, 1.0, 8)[:, None] * (q1 - q0)
    assert pillar_checker.check_path(path)

    result = optimize_path(path, pillar_checker, margin=0.01)

    assert pillar_checker.check_path(result.path)
    assert joint_path_length(path) == pytest.approx(joint_path_length(result.path), abs=1e-6)


def test_too_close_ends_lower_the_required_clearance(panda, pillar_checker, detour) -> None:
    """A margin larger than the ends' own clearance cannot hold at the ends: the result
    keeps the ends' clearance instead and says so."""
    ends = distance_model_for(pillar_checker)
    end_clearance = min(ends.min_distance(q).distance for q in detour[[0, -1]])

    result = optimize_path(detour, pillar_checker, margin=end_clearance + 0.1)

    assert result.required_clearance <= end_clearance + 1e-12
    assert pillar_checker.check_path(result.path)


def test_signed_distance_gradients_match_finite_differences(panda, pillar_checker) -> None:
    """For separated pairs, ∂d/∂q from the point Jacobians matches central differences, for
    the arm's joints (trajopt's variables; the fingers are one degree of freedom, so a
    finger joint alone cannot be perturbed)."""
    model = distance_model_for(pillar_checker)
    rng = np.random.default_rng(0)
    Q = panda.sample_q(rng, group="arm", base=panda.named_pose("ready"), size=40)
    Q = Q[pillar_checker.is_valid_batch(Q)][:15]
    found = model.contacts(Q, cutoff=0.15)
    found = found.subset(found.distance > 0.005)
    G = model.gradients(Q, found)
    eps = 1e-5  # coal's GJK tolerance (1e-8 m) makes smaller steps noisy
    errors = []
    for i in range(len(found)):
        q = Q[found.state[i]]
        arm = panda.group_indices("arm")
        fd = np.zeros(panda.nq)
        for j in arm:
            dq = np.zeros(panda.nq)
            dq[j] = eps
            up = model.pair_distance(q + dq, int(found.pair[i])).distance
            down = model.pair_distance(q - dq, int(found.pair[i])).distance
            fd[j] = (up - down) / (2 * eps)
        errors.append(np.abs(fd - G[i])[arm].max())

    assert len(found) >= 5
    assert np.median(errors) < 1e-6
    assert max(errors) < 1e-3


def test_point_jacobian_moves_the_nearest_point(panda, pillar_checker) -> None:
    """The nearest point's Jacobian predicts how the point fixed to the body moves."""
    from tamp.core.kinematics import frame_pose

    model = distance_model_for(pillar_checker)
    q, _ = _ends(panda)
    contact = model.min_distance(q, include_self=False)
    link = contact.name_a
    X0 = frame_pose(panda, q, link)
    p_L = np.linalg.solve(X0, np.append(contact.p_WA, 1.0))
    dq = np.zeros(panda.nq)
    dq[:7] = 1e-6 * np.arange(1, 8)

    J = model.point_jacobian(q, contact, "a")
    moved = (frame_pose(panda, q + dq, link) @ p_L)[:3] - contact.p_WA

    np.testing.assert_allclose(moved, J @ dq, atol=1e-10)


def test_distance_bounds_are_lower_bounds(panda, pillar_checker) -> None:
    """The cheap per-pair bounds never exceed coal's signed distance, penetrations included."""
    model = distance_model_for(pillar_checker)
    Q = panda.sample_q(np.random.default_rng(2), group="arm", size=60)
    bounds = model.lower_bounds(Q)

    for s, q in enumerate(Q):
        for d in model.distances(q):
            assert bounds[s, d.pair] <= d.distance + 1e-9


def test_mbm_problem_path_is_shortened(panda) -> None:
    """On a MotionBenchMaker bookshelf problem, a raw RRT-Connect path gets shorter and stays
    collision-free (needs the shared benchmark data)."""
    from tamp.bench.local import input_path
    from tamp.bench.mbm_data import benchmarks_dir, load_mbm_sets, mbm_robot

    if not (benchmarks_dir() / "mbm").is_dir():
        pytest.skip(f"MotionBenchMaker data not found in {benchmarks_dir() / 'mbm'}")
    robot = mbm_robot()
    problem = load_mbm_sets(sets=["bookshelf_small"])["bookshelf_small"][0]
    checker = CollisionChecker(robot, problem.scene())
    q0 = problem.full_q(robot, problem.start)
    q1 = problem.full_q(robot, problem.goals[0])
    path = input_path(checker, q0, q1, seed=1, count=30)
    assert path is not None

    result = optimize_path(path, checker, margin=0.01)

    assert result, result.reason
    assert checker.check_path(result.path)
    assert result.length_after < result.length_before
    np.testing.assert_array_equal(path[[0, -1]], result.path[[0, -1]])


def test_bad_input_raises(pillar_checker, detour) -> None:
    """Too few waypoints, unknown or bad options raise InputError."""
    with pytest.raises(InputError):
        optimize_path(detour[:1], pillar_checker)
    with pytest.raises(InputError):
        optimize_path(detour, pillar_checker, margins=0.1)
    with pytest.raises(InputError):
        optimize_path(detour, pillar_checker, margin=-0.1)
    with pytest.raises(InputError):
        optimize_path(detour, pillar_checker, solver="gurobi")
    with pytest.raises(InputError):
        optimize_path(detour, pillar_checker, group="legs")
