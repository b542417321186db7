"""Tests of shortcutting, B-spline smoothing and perturbation (tamp.motion.smoothing)."""

from __future__ import annotations

import numpy as np
import pytest

from tamp.core.collision import CollisionChecker
from tamp.core.robot_model import RobotModel
from tamp.core.scene import Scene, WorldObject
from tamp.core.shapes import Box
from tamp.core.transforms import make_pose
from tamp.errors import InputError
from tamp.motion.costs import joint_path_length
from tamp.motion.smoothing import perturb, reduce_vertices, shortcut, simplify, smooth_bspline

#: An arm configuration high above a pillar in front of the robot (rad, joints 1-7).
VIA = (0.28, -1.83, -1.06, -1.29, 0.84, 2.62, -0.05)


@pytest.fixture(scope="module")
def pillar_checker(panda: RobotModel) -> CollisionChecker:
    pillar = WorldObject("pillar", Box((0.08, 0.08, 0.6)), make_pose([0.33, 0.0, 0.3]))
    return CollisionChecker(panda, Scene([pillar]))


@pytest.fixture(scope="module")
def detour(panda, pillar_checker) -> np.ndarray:
    """A collision-free 21-waypoint path around the pillar by way of VIA (a long detour)."""
    q0 = panda.named_pose("ready")
    q0[0] = -0.9
    q1 = panda.named_pose("ready")
    q1[0] = 0.9
    via = panda.named_pose("ready")
    via[:7] = VIA
    t = np.linspace(0.0, 1.0, 11)[:, None]
    path = np.vstack([q0 + t * (via - q0), (via + t * (q1 - via))[1:]])
    assert not pillar_checker.check_motion(q0, q1), "the direct motion must hit the pillar"
    assert pillar_checker.check_path(path)
    return path


def _assert_valid_and_not_longer(path, result, checker) -> None:
    assert checker.check_path(result)
    np.testing.assert_array_equal(path[0], result[0])
    np.testing.assert_array_equal(path[-1], result[-1])
    assert joint_path_length(result) <= joint_path_length(path) + 1e-12


def test_shortcut_shortens_and_stays_free(detour, pillar_checker) -> None:
    """Shortcutting keeps the ends, stays collision-free and shortens the detour."""
    result, stats = shortcut(detour, pillar_checker, np.random.default_rng(1))

    _assert_valid_and_not_longer(detour, result, pillar_checker)
    assert stats.length_after < 0.9 * stats.length_before
    assert joint_path_length(detour) == pytest.approx(stats.length_before)
    assert joint_path_length(result) == pytest.approx(stats.length_after)
    assert stats.accepted > 0


def test_shortcut_is_deterministic_for_a_seed(detour, pillar_checker) -> None:
    """The same seed gives the same path."""
    a, _ = shortcut(detour, pillar_checker, 7, max_iterations=50)
    b, _ = shortcut(detour, pillar_checker, np.random.default_rng(7), max_iterations=50)

    np.testing.assert_array_equal(a, b)


def test_bspline_smoothing_cuts_corners_without_collision(detour, pillar_checker) -> None:
    """Chaikin corner cutting keeps the ends, stays free and does not lengthen the path."""
    short, _ = reduce_vertices(detour, pillar_checker)

    result, stats = smooth_bspline(short, pillar_checker, passes=3)

    _assert_valid_and_not_longer(short, result, pillar_checker)
    assert stats.accepted > 0
    assert stats.length_after < stats.length_before


def test_perturbation_keeps_held_joints(detour, pillar_checker) -> None:
    """Perturbing waypoints stays free, never lengthens, and leaves the fingers alone."""
    result, stats = perturb(detour, pillar_checker, np.random.default_rng(3), max_iterations=100)

    _assert_valid_and_not_longer(detour, result, pillar_checker)
    np.testing.assert_array_equal(detour[:, 7:], result[:, 7:])
    assert stats.length_after <= stats.length_before


def test_reduce_vertices_drops_waypoints(detour, pillar_checker) -> None:
    """Greedy vertex reduction keeps the ends, stays free, with fewer waypoints."""
    result, stats = reduce_vertices(detour, pillar_checker)

    _assert_valid_and_not_longer(detour, result, pillar_checker)
    assert len(result) < len(detour)
    assert len(result) == stats.waypoints_after


def test_simplify_is_the_planner_pipeline(detour, pillar_checker) -> None:
    """simplify reduces, shortcuts and smooths, reporting each step's lengths."""
    result, stats = simplify(detour, pillar_checker, 0)

    _assert_valid_and_not_longer(detour, result, pillar_checker)
    assert ["reduce_vertices", "shortcut", "reduce_vertices", "smooth_bspline"] == [
        s.method for s in stats
    ]
    assert stats[-1].length_after == pytest.approx(joint_path_length(result))


def test_a_two_waypoint_path_is_returned_unchanged(detour, pillar_checker) -> None:
    """Nothing to simplify in a single segment."""
    path = detour[:2]

    result, stats = shortcut(path, pillar_checker, 0)

    np.testing.assert_array_equal(path, result)
    assert 0 == stats.accepted


def test_bad_input_raises(detour, pillar_checker) -> None:
    """A non-generator rng, an empty path or a bad step raise InputError."""
    with pytest.raises(InputError):
        shortcut(detour, pillar_checker, "seed")
    with pytest.raises(InputError):
        shortcut(np.zeros((0, 9)), pillar_checker, 0)
    with pytest.raises(InputError):
        perturb(detour, pillar_checker, 0, step_size=0.0)
    with pytest.raises(InputError):
        smooth_bspline(detour, pillar_checker, resolution=-1.0)
